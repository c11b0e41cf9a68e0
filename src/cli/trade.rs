//! `fluidbed trade`: the speed–accuracy trade of sweeps against a reference setting.
//! Per setting: its wall time per bed second, each statistic's deviation from the
//! reference with Welch's 95 % interval, that deviation over the statistic's tolerance,
//! and a Pareto plot of wall time against the largest of those ratios.
//!
//! A statistic's tolerance is the larger of the reference's own 95 % half-width and the
//! seed's model-to-model scatter where the seed gives one (docs/performance.md,
//! "The speed–accuracy trade").

use super::sweep_report::{CaseStats, Setting, SweepData, exact, io, values};
use super::trade_timing::{TimingPlan, time_settings};
use super::{CliError, plot};
use bed_sim::ensemble::{Difference, interval, welch_difference};
use clap::Args;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `fluidbed trade`.
#[derive(Debug, Args)]
pub struct TradeArgs {
    /// The reference setting: a sweep folder, with `:N` for its setting N (the row of
    /// its report.md, from 0; default 0), e.g. `runs/ens:0`.
    #[arg(long)]
    reference: String,
    /// Sweep folders whose every setting is compared with the reference (the
    /// reference's own folder may be one of them).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder: trade.md, trade.csv and trade.png.
    #[arg(long)]
    out: PathBuf,
    /// Start of every case's statistics window in seconds of bed time (default: each
    /// case's own `time.t_startup`).
    #[arg(long)]
    t_startup: Option<f64>,
    /// End of every case's statistics window (default: the run's end).
    #[arg(long)]
    t_end: Option<f64>,
    /// Time every setting again over this many seconds of bed time (e.g. 0.01): the
    /// scene of its first finished replica from its prepared bed, after an untimed
    /// `--time-warmup`, one setting after another on one thread; the settings are then
    /// ranked by these times instead of their runs' own wall times (which carry
    /// whatever else the machine ran). Nothing is written to the sweeps' folders. Run it
    /// with nothing else busy on the machine.
    #[arg(long, value_name = "BED_S")]
    time: Option<f64>,
    /// Rounds of `--time`, each over every setting in turn; the median is kept.
    #[arg(long, default_value_t = 3)]
    time_rounds: usize,
    /// Bed time run untimed before `--time` (s): the jet's start-up left behind.
    #[arg(long, default_value_t = 0.3)]
    time_warmup: f64,
    /// Folder of prepared beds for `--time` (a missing bed is prepared there).
    #[arg(long, default_value = "runs/beds")]
    beds: PathBuf,
}

/// A statistic of the trade, with its tolerance from the seed where it gives one.
struct TradeStat {
    file: &'static str,
    title: &'static str,
    unit: &'static str,
    decimals: usize,
    of: fn(&CaseStats) -> Option<f64>,
    /// The seed's scatter for this statistic, from the reference mean, if any.
    seed_scatter: fn(f64) -> Option<f64>,
}

/// The statistics compared. The seed's scatter: its three models' mean Δp 2.51–2.54
/// kPa (±1.5 % of the mean), their frequencies 2.45–2.90 Hz (±0.45 Hz, the issue's
/// figure; the same for the average cycle frequency, the seed giving only spectra), their expansions at 0.2 s +40 to +70 % (±15 points); it gives no figure for
/// the std of Δp or the bed height, which are held to the reference's interval.
const STATS: [TradeStat; 6] = [
    TradeStat {
        file: "dp_mean",
        title: "mean dp",
        unit: "Pa",
        decimals: 1,
        of: |c| Some(c.mean),
        seed_scatter: |m| Some(0.015 * m.abs()),
    },
    TradeStat {
        file: "dp_std",
        title: "std dp",
        unit: "Pa",
        decimals: 1,
        of: |c| Some(c.std),
        seed_scatter: |_| None,
    },
    TradeStat {
        file: "frequency",
        title: "frequency",
        unit: "Hz",
        decimals: 3,
        of: |c| c.freq,
        seed_scatter: |_| Some(0.45),
    },
    TradeStat {
        file: "cycle_frequency",
        title: "cycle frequency",
        unit: "Hz",
        decimals: 3,
        of: |c| c.cycles,
        seed_scatter: |_| Some(0.45),
    },
    TradeStat {
        file: "expansion",
        title: "expansion at 0.2 s",
        unit: "-",
        decimals: 3,
        of: |c| c.expansion,
        seed_scatter: |_| Some(0.15),
    },
    TradeStat {
        file: "bed_height",
        title: "mean bed height",
        unit: "m",
        decimals: 4,
        of: |c| c.height,
        seed_scatter: |_| None,
    },
];

/// One statistic of one setting against the reference.
struct Deviation {
    /// The setting's mean (NaN without values).
    mean: f64,
    /// Setting minus reference, with Welch's interval.
    diff: Difference,
    /// The tolerance (same unit), `None` where neither the reference's interval nor
    /// the seed gives one.
    tolerance: Option<f64>,
    /// `|Δ| / tolerance`.
    ratio: Option<f64>,
}

/// One setting of one sweep in the trade.
struct Point {
    sweep: String,
    setting: usize,
    label: String,
    finished: usize,
    wall: bed_sim::ensemble::Interval,
    /// The wall time per bed second timed by `--time` (median over the rounds).
    timed: Option<f64>,
    deviations: Vec<Deviation>,
    /// The largest ratio over the statistics that have one.
    error: Option<f64>,
    pareto: bool,
}

/// The tolerance of a statistic: the larger of the reference's half-width and the
/// seed's scatter, where either exists.
fn tolerance(ref_half_width: Option<f64>, seed: Option<f64>) -> Option<f64> {
    match (ref_half_width.filter(|h| *h > 0.0), seed) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

impl Point {
    /// The wall time per bed second the trade ranks by: the timed one where there is
    /// one, else the mean of the runs' own.
    fn cost(&self) -> f64 {
        self.timed.unwrap_or(self.wall.mean)
    }
}

/// Marks the points on the Pareto front: no other point is both as fast or faster and
/// as accurate or more, and strictly better in one of the two.
fn mark_pareto(points: &mut [Point]) {
    let key: Vec<Option<(f64, f64)>> = points
        .iter()
        .map(|p| p.error.map(|e| (p.cost(), e)))
        .collect();
    for i in 0..points.len() {
        let Some((wi, ei)) = key[i] else { continue };
        let dominated = key
            .iter()
            .flatten()
            .any(|&(w, e)| (w <= wi && e <= ei) && (w < wi || e < ei));
        points[i].pareto = wi.is_finite() && !dominated;
    }
}

/// `DIR` or `DIR:N`.
fn parse_reference(text: &str) -> Result<(PathBuf, usize), CliError> {
    let bad = |message: String| CliError::BadOption {
        option: "--reference",
        message,
    };
    match text.rsplit_once(':') {
        Some((dir, n)) if !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()) => {
            let n = n
                .parse::<usize>()
                .map_err(|_| bad(format!("'{n}' is not a setting index")))?;
            Ok((PathBuf::from(dir), n))
        }
        _ => Ok((PathBuf::from(text), 0)),
    }
}

/// Runs `fluidbed trade`.
pub fn trade(a: TradeArgs) -> Result<(), CliError> {
    let (ref_dir, ref_setting) = parse_reference(&a.reference)?;
    let reference = SweepData::read(&ref_dir, a.t_startup, a.t_end)?;
    let Some(base) = reference.settings.get(ref_setting) else {
        return Err(CliError::BadOption {
            option: "--reference",
            message: format!(
                "{} has {} settings (0 to {}); {ref_setting} asked",
                ref_dir.display(),
                reference.settings.len(),
                reference.settings.len().saturating_sub(1)
            ),
        });
    };
    if base.done.is_empty() {
        return Err(CliError::BadOption {
            option: "--reference",
            message: format!(
                "setting {ref_setting} of {} has no finished replica",
                ref_dir.display()
            ),
        });
    }
    let plan = a
        .time
        .map(|t| TimingPlan::new(t, a.time_rounds, a.time_warmup, a.beds.clone()))
        .transpose()?;
    let mut points = Vec::new();
    // Each setting's first finished replica: the scene `--time` times.
    let mut first_finished = Vec::new();
    for dir in &a.dirs {
        let sweep = SweepData::read(dir, a.t_startup, a.t_end)?;
        for (k, s) in sweep.settings.iter().enumerate() {
            points.push(point(dir, k, &sweep.labels[k], s, base));
            first_finished.push(s.done.first().map(|c| c.folder.clone()));
        }
    }
    if let Some(plan) = &plan {
        let timed = time_settings(&first_finished, plan)?;
        for (p, t) in points.iter_mut().zip(timed) {
            p.timed = t;
        }
    }
    mark_pareto(&mut points);
    std::fs::create_dir_all(&a.out).map_err(io(&a.out))?;
    let ref_label = format!(
        "{} setting {ref_setting} ({})",
        ref_dir.display(),
        reference.labels[ref_setting]
    );
    let csv = a.out.join("trade.csv");
    std::fs::write(&csv, trade_csv(&points)).map_err(io(&csv))?;
    let png = a.out.join("trade.png");
    pareto_plot(&png, &points)?;
    let md = a.out.join("trade.md");
    std::fs::write(&md, trade_md(&ref_label, base, &points, plan.as_ref())).map_err(io(&md))?;
    println!(
        "{}",
        serde_json::json!({
            "trade": md.display().to_string(),
            "csv": csv.display().to_string(),
            "plot": png.display().to_string(),
            "settings": points.len(),
        })
    );
    Ok(())
}

fn point(dir: &Path, setting: usize, label: &str, s: &Setting, base: &Setting) -> Point {
    let deviations: Vec<Deviation> = STATS
        .iter()
        .map(|st| {
            let (b, v) = (values(base, st.of), values(s, st.of));
            let rb = interval(&b);
            let diff = welch_difference(&b, &v);
            let tol = tolerance(rb.half_width, (st.seed_scatter)(rb.mean));
            let ratio = tol
                .filter(|_| diff.delta.is_finite())
                .map(|t| diff.delta.abs() / t);
            Deviation {
                mean: interval(&v).mean,
                diff,
                tolerance: tol,
                ratio,
            }
        })
        .collect();
    let error = deviations
        .iter()
        .filter_map(|d| d.ratio)
        .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r))));
    let wall: Vec<f64> = s
        .done
        .iter()
        .map(|c| c.wall_per_bed_s)
        .filter(|x| x.is_finite())
        .collect();
    Point {
        sweep: dir.display().to_string(),
        setting,
        label: label.to_string(),
        finished: s.done.len(),
        wall: interval(&wall),
        timed: None,
        deviations,
        error,
        pareto: false,
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or(String::new(), exact)
}

/// `trade.csv`: one row per setting.
fn trade_csv(points: &[Point]) -> String {
    let mut s = String::from(
        "sweep,setting,label,finished,wall_s_per_bed_s,wall_hw95_s_per_bed_s,timed_wall_s_per_bed_s",
    );
    for st in &STATS {
        let f = st.file;
        let _ = write!(
            s,
            ",{f},{f}_delta,{f}_delta_hw95,{f}_differs,{f}_tolerance,{f}_ratio"
        );
    }
    s.push_str(",error_ratio,pareto\n");
    for p in points {
        let _ = write!(
            s,
            "{},{},{},{},{},{},{}",
            p.sweep,
            p.setting,
            // One key per `;` (a label's own commas would split the column).
            p.label.replace(',', ";"),
            p.finished,
            exact(p.wall.mean),
            opt(p.wall.half_width),
            opt(p.timed)
        );
        for d in &p.deviations {
            let differs = d.diff.differs.map_or(String::new(), |b| b.to_string());
            let _ = write!(
                s,
                ",{},{},{},{differs},{},{}",
                exact(d.mean),
                exact(d.diff.delta),
                opt(d.diff.half_width),
                opt(d.tolerance),
                opt(d.ratio)
            );
        }
        let _ = writeln!(s, ",{},{}", opt(p.error), p.pareto);
    }
    s
}

fn trade_md(
    ref_label: &str,
    base: &Setting,
    points: &[Point],
    plan: Option<&TimingPlan>,
) -> String {
    let mut s = String::from("# Speed–accuracy trade\n\n");
    let _ = writeln!(
        s,
        "Reference: {ref_label}, {} finished replicas. Each setting: its wall time per \
         second of bed time (mean over its finished replicas ± the 95 % half-width), and \
         per statistic the setting's mean minus the reference's ± the half-width of \
         Welch's 95 % interval (**differs** when it excludes zero), with that difference \
         over the statistic's tolerance in brackets (the larger of the reference's \
         half-width and the seed's model-to-model scatter: mean dp ±1.5 %, frequency \
         and cycle frequency ±0.45 Hz, expansion ±0.15). The error is the largest bracket; 1 is at the \
         tolerance. Pareto: no other setting is both faster and closer.",
        base.done.len()
    );
    match plan {
        Some(p) => {
            let _ = writeln!(
                s,
                "The runs' own wall times are as measured, on whatever else the machine ran; \
                 the settings are ranked by the timed column: the scene of each setting's \
                 first finished replica from its prepared bed, {} s of bed time untimed, \
                 then {} s timed on one thread, the settings one after another, {} rounds, \
                 the median kept.\n",
                p.warm_up, p.bed_seconds, p.rounds
            );
        }
        None => s.push_str(
            "Wall times are as measured, on whatever else the machine ran (`--time` times \
             every setting again in one sitting).\n\n",
        ),
    }
    s.push_str("| sweep | setting | n | wall s per bed s |");
    if plan.is_some() {
        s.push_str(" timed wall s per bed s |");
    }
    for st in &STATS {
        let _ = write!(s, " Δ {} ({}) |", st.title, st.unit);
    }
    s.push_str(" error | Pareto |\n|---|---|---|---|");
    let timed_columns = usize::from(plan.is_some());
    s.push_str(&"---|".repeat(STATS.len() + 2 + timed_columns));
    s.push('\n');
    for p in points {
        let wall = match p.wall.half_width {
            _ if p.wall.n == 0 => "none".to_string(),
            Some(h) => format!("{:.1} ± {:.1}", p.wall.mean, h),
            None => format!("{:.1}", p.wall.mean),
        };
        let _ = write!(s, "| {} | {} | {} | {wall} |", p.sweep, p.label, p.finished);
        if plan.is_some() {
            let t = p.timed.map_or("none".into(), |t| format!("{t:.1}"));
            let _ = write!(s, " {t} |");
        }
        for (d, st) in p.deviations.iter().zip(&STATS) {
            let _ = write!(s, " {} |", deviation_cell(d, st.decimals));
        }
        let error = p.error.map_or("none".into(), |e| format!("{e:.2}"));
        let _ = writeln!(s, " {error} | {} |", if p.pareto { "yes" } else { "" });
    }
    s.push_str("\n![Pareto](trade.png)\n");
    s
}

fn deviation_cell(d: &Deviation, decimals: usize) -> String {
    if !d.diff.delta.is_finite() {
        return "none".into();
    }
    let mut c = format!("{:+.decimals$}", d.diff.delta);
    if let Some(h) = d.diff.half_width {
        let _ = write!(c, " ± {h:.decimals$}");
    }
    if d.diff.differs == Some(true) {
        c.push_str(" **differs**");
    }
    if let Some(r) = d.ratio {
        let _ = write!(c, " [{r:.2}]");
    }
    c
}

/// Wall time per bed second against the error ratio, every setting a point, the
/// Pareto front joined, the tolerance (ratio 1) marked.
fn pareto_plot(path: &Path, points: &[Point]) -> Result<(), CliError> {
    let xy: Vec<(f64, f64, &str, bool)> = points
        .iter()
        .filter_map(|p| {
            let e = p.error?;
            (p.cost().is_finite() && p.cost() > 0.0).then_some((
                p.cost(),
                e,
                p.label.as_str(),
                p.pareto,
            ))
        })
        .collect();
    let mut front: Vec<(f64, f64)> = xy.iter().filter(|p| p.3).map(|p| (p.0, p.1)).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let labelled: Vec<(String, Vec<(f64, f64)>)> = xy
        .iter()
        .map(|&(w, e, l, _)| (l.to_string(), vec![(w, e)]))
        .collect();
    let timed = points.iter().any(|p| p.timed.is_some());
    plot::scatter(
        path,
        "Speed-accuracy trade: wall time against the error",
        if timed {
            "wall s per bed s (timed in one sitting)"
        } else {
            "wall s per bed s (as run)"
        },
        "error / tolerance (largest over the statistics)",
        &labelled,
        &front,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use bed_sim::ensemble::Interval;

    fn p(wall: f64, error: Option<f64>) -> Point {
        Point {
            sweep: String::new(),
            setting: 0,
            label: String::new(),
            finished: 3,
            wall: Interval {
                n: 3,
                mean: wall,
                std: None,
                half_width: None,
            },
            timed: None,
            deviations: Vec::new(),
            error,
            pareto: false,
        }
    }

    #[test]
    fn the_pareto_front_keeps_only_the_undominated() {
        let mut pts = vec![
            p(100.0, Some(0.0)),
            p(50.0, Some(0.5)),
            p(60.0, Some(0.8)),
            p(10.0, Some(3.0)),
            p(10.0, Some(4.0)),
            p(5.0, None),
        ];
        mark_pareto(&mut pts);
        let front: Vec<bool> = pts.iter().map(|p| p.pareto).collect();
        assert_eq!(front, [true, true, false, true, false, false]);
    }

    #[test]
    fn a_timed_wall_time_ranks_before_the_run_s_own() {
        // As run, the second is slower and less accurate: dominated. Timed in one
        // sitting it is the faster, so both are on the front.
        let mut pts = vec![p(100.0, Some(0.5)), p(120.0, Some(1.0))];
        mark_pareto(&mut pts);
        assert_eq!([pts[0].pareto, pts[1].pareto], [true, false]);
        pts[0].timed = Some(90.0);
        pts[1].timed = Some(60.0);
        mark_pareto(&mut pts);
        assert_eq!([pts[0].pareto, pts[1].pareto], [true, true]);
        assert_eq!(pts[1].cost(), 60.0);
    }

    #[test]
    fn the_tolerance_is_the_larger_of_the_interval_and_the_seed() {
        assert_eq!(tolerance(Some(0.2), Some(0.45)), Some(0.45));
        assert_eq!(tolerance(Some(0.9), Some(0.45)), Some(0.9));
        assert_eq!(tolerance(None, Some(0.45)), Some(0.45));
        assert_eq!(tolerance(Some(3.0), None), Some(3.0));
        assert_eq!(tolerance(Some(0.0), None), None);
        assert_eq!(tolerance(None, None), None);
    }

    #[test]
    fn a_reference_names_a_folder_and_optionally_a_setting() {
        assert_eq!(parse_reference("runs/a:2").unwrap(), ("runs/a".into(), 2));
        assert_eq!(parse_reference("runs/a").unwrap(), ("runs/a".into(), 0));
        assert_eq!(parse_reference("C:/x").unwrap(), ("C:/x".into(), 0));
    }
}
