//! `fluidbed report DIR` on a sweep's folder: one row per setting, each statistic the
//! mean over its finished replicas with a 95 % interval (Student's t), the differences
//! between settings that differ in one key (Welch), and one plot per statistic.

use super::{CliError, plot};
use bed_sim::ensemble::{Difference, Interval, frequency_ensemble, interval, welch_difference};
use bed_sim::sweep::index::SweepIndex;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One finished replica's statistics over its window.
pub(super) struct CaseStats {
    /// Mean Δp (Pa).
    pub mean: f64,
    /// Standard deviation of Δp (Pa).
    pub std: f64,
    /// Dominant frequency (Hz), if it has one.
    pub freq: Option<f64>,
    /// Average cycle frequency (Hz), if it has one.
    pub cycles: Option<f64>,
    /// Mean bed height over the window (m), from diagnostics.csv.
    pub height: Option<f64>,
    /// The expansion at 0.2 s (summary.json), a fraction of the packed bed's height.
    pub expansion: Option<f64>,
    /// Wall time per second of bed time of the whole run (s/s).
    pub wall_per_bed_s: f64,
    /// The case's run folder.
    pub folder: PathBuf,
}

/// A setting with its finished replicas.
pub(super) struct Setting {
    pub values: Vec<String>,
    pub replicas: usize,
    pub done: Vec<CaseStats>,
}

/// A sweep's index and its settings with their finished replicas' statistics.
pub(super) struct SweepData {
    pub index: SweepIndex,
    pub settings: Vec<Setting>,
    /// Each setting's label (`k_n=1.28e5, model=ehkl`).
    pub labels: Vec<String>,
}

impl SweepData {
    /// Reads the sweep in `dir`: every finished case over its window (`t_startup`
    /// overrides each case's own start, `t_end` ends it early).
    pub(super) fn read(
        dir: &Path,
        t_startup: Option<f64>,
        t_end: Option<f64>,
    ) -> Result<Self, CliError> {
        let index = SweepIndex::read(dir).map_err(CliError::Sim)?;
        let mut settings: Vec<Setting> = (0..index.settings)
            .map(|_| Setting {
                values: Vec::new(),
                replicas: index.replicas,
                done: Vec::new(),
            })
            .collect();
        for row in &index.case {
            let s = &mut settings[row.setting];
            s.values.clone_from(&row.values);
            if let Some(c) = case_stats(&dir.join(&row.folder), t_startup, t_end)? {
                s.done.push(c);
            }
        }
        let names = bed_sim::sweep::short_names(&index.keys);
        let preset = index.scene.matching_preset();
        let labels = settings
            .iter()
            .map(|s| label(preset, &names, &s.values))
            .collect();
        Ok(Self {
            index,
            settings,
            labels,
        })
    }
}

/// The statistics tabulated, each with its name in files, its title and unit.
struct Stat {
    file: &'static str,
    title: &'static str,
    unit: &'static str,
    decimals: usize,
    of: fn(&CaseStats) -> Option<f64>,
}

const STATS: [Stat; 5] = [
    Stat {
        file: "dp_mean",
        title: "mean dp",
        unit: "Pa",
        decimals: 1,
        of: |c| Some(c.mean),
    },
    Stat {
        file: "dp_std",
        title: "std dp",
        unit: "Pa",
        decimals: 1,
        of: |c| Some(c.std),
    },
    Stat {
        file: "frequency",
        title: "dominant frequency",
        unit: "Hz",
        decimals: 3,
        of: |c| c.freq,
    },
    Stat {
        file: "cycle_frequency",
        title: "cycle frequency",
        unit: "Hz",
        decimals: 3,
        of: |c| c.cycles,
    },
    Stat {
        file: "bed_height",
        title: "mean bed height",
        unit: "m",
        decimals: 4,
        of: |c| c.height,
    },
];

/// What the sweep report wrote.
pub(super) struct SweepReport {
    pub md: PathBuf,
    pub csv: PathBuf,
    pub settings: usize,
    pub finished: usize,
    pub cases: usize,
}

/// The report of the sweep in `dir`: `report.md`, `report.csv` and `report/<stat>.png`.
/// `t_startup` overrides each case's own statistics window start.
pub(super) fn sweep_report(
    dir: &Path,
    t_startup: Option<f64>,
    t_end: Option<f64>,
) -> Result<SweepReport, CliError> {
    let SweepData {
        index,
        settings,
        labels,
    } = SweepData::read(dir, t_startup, t_end)?;
    let finished = settings.iter().map(|s| s.done.len()).sum();
    let plots = dir.join(bed_sim::layout::REPORT_DIR);
    std::fs::create_dir_all(&plots).map_err(io(&plots))?;
    for st in &STATS {
        let points: Vec<(f64, Option<f64>)> = settings
            .iter()
            .map(|s| {
                let i = interval(&values(s, st.of));
                (i.mean, i.half_width)
            })
            .collect();
        plot::intervals(
            &plots.join(format!("{}.png", st.file)),
            &format!("{} over replicas, 95 % intervals", st.title),
            &format!("{} ({})", st.title, st.unit),
            &labels,
            &points,
        )?;
    }
    let csv = dir.join("report.csv");
    std::fs::write(&csv, table_csv(&index, &settings)).map_err(io(&csv))?;
    let md = dir.join(bed_sim::layout::REPORT_MD);
    let text = markdown(dir, &index, &settings, &labels, finished);
    std::fs::write(&md, text).map_err(io(&md))?;
    Ok(SweepReport {
        md,
        csv,
        settings: settings.len(),
        finished,
        cases: index.cases,
    })
}

pub(super) fn io(path: &Path) -> impl Fn(std::io::Error) -> CliError + '_ {
    move |source| CliError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// `k_n=1.28e5, model=ehkl`, after the base scene's preset where it is one other than
/// the seed's (`preset fast, steps_per_collision=6`); for a sweep of replicas alone the
/// preset (`preset seed`) or `the scene`.
fn label(preset: Option<&str>, names: &[String], values: &[String]) -> String {
    let pairs: Vec<(String, String)> = names.iter().cloned().zip(values.iter().cloned()).collect();
    match preset {
        Some(p) if pairs.is_empty() => format!("preset {p}"),
        Some(p) if p != "seed" => format!("preset {p}, {}", bed_sim::sweep::describe(&pairs)),
        _ => bed_sim::sweep::describe(&pairs),
    }
}

/// A finished case's statistics, `None` for one not finished (no `summary.json`).
fn case_stats(
    dir: &Path,
    t_startup: Option<f64>,
    t_end: Option<f64>,
) -> Result<Option<CaseStats>, CliError> {
    let Ok(text) = std::fs::read_to_string(dir.join(bed_sim::layout::SUMMARY)) else {
        return Ok(None);
    };
    let summary: bed_sim::io::Summary =
        serde_json::from_str(&text).map_err(|e| CliError::BadOption {
            option: "DIR",
            message: format!("{}: summary.json: {e}", dir.display()),
        })?;
    let path = dir.join(bed_sim::layout::PRESSURE_DROP);
    let mut series = bed_sim::io::read_pressure_drop(&path).map_err(CliError::Sim)?;
    let t0 = t_startup.unwrap_or(summary.t_startup);
    super::report::clip_series(&mut series, t0, t_end)?;
    let ws =
        bed_sim::analysis::window_stats(&series, t0).map_err(|message| CliError::BadOption {
            option: "--t-startup",
            message: format!("{}: {message}", path.display()),
        })?;
    let diag = dir.join(bed_sim::layout::DIAGNOSTICS);
    let heights: Vec<f64> = if diag.exists() {
        bed_sim::io::read_diagnostics_column(&diag, 2)
            .map_err(CliError::Sim)?
            .into_iter()
            .filter(|&(t, _)| t >= t0 && t_end.is_none_or(|e| t <= e))
            .map(|(_, h)| h)
            .collect()
    } else {
        Vec::new()
    };
    Ok(Some(CaseStats {
        mean: ws.mean,
        std: ws.std,
        freq: ws.frequency.frequency_hz,
        cycles: ws.frequency_cycles_hz,
        height: (!heights.is_empty()).then(|| bed_sim::analysis::mean_std(&heights).0),
        expansion: summary.expansion_at_0_2_s,
        wall_per_bed_s: if summary.t_end > 0.0 {
            summary.wall_seconds / summary.t_end
        } else {
            f64::NAN
        },
        folder: dir.to_path_buf(),
    }))
}

/// The finite values of one statistic (`of`) over the finished replicas of `s` that
/// have one.
pub(super) fn values(s: &Setting, of: fn(&CaseStats) -> Option<f64>) -> Vec<f64> {
    s.done
        .iter()
        .filter_map(of)
        .filter(|x| x.is_finite())
        .collect()
}

fn number(x: f64, decimals: usize) -> String {
    if x.is_finite() {
        format!("{x:.decimals$}")
    } else {
        String::new()
    }
}

/// `x` in its shortest round-trip form, empty when not finite.
pub(super) fn exact(x: f64) -> String {
    if x.is_finite() {
        x.to_string()
    } else {
        String::new()
    }
}

/// `report.csv`: one row per setting, each statistic's mean and 95 % half-width (empty
/// where there is none), the frequency with its count of replicas with a peak.
fn table_csv(index: &SweepIndex, settings: &[Setting]) -> String {
    let mut s = String::from("setting");
    for k in &index.keys {
        let _ = write!(s, ",{}", k.key);
    }
    s.push_str(",replicas,finished");
    for st in &STATS {
        let _ = write!(s, ",{0}_{1},{0}_hw95_{1}", st.file, unit_suffix(st.unit));
        if st.file == "frequency" {
            s.push_str(",frequency_peaks");
        }
    }
    s.push('\n');
    for (k, set) in settings.iter().enumerate() {
        let _ = write!(s, "{k}");
        for v in &set.values {
            let _ = write!(s, ",{v}");
        }
        let _ = write!(s, ",{},{}", set.replicas, set.done.len());
        for st in &STATS {
            let i = interval(&values(set, st.of));
            let hw = i.half_width.map_or(String::new(), exact);
            let _ = write!(s, ",{},{hw}", exact(i.mean));
            if st.file == "frequency" {
                let _ = write!(s, ",{}", i.n);
            }
        }
        s.push('\n');
    }
    s
}

fn unit_suffix(unit: &str) -> &str {
    match unit {
        "Pa" => "pa",
        "Hz" => "hz",
        _ => "m",
    }
}

/// `mean ± hw` (or the mean alone for one value, `-` for none).
fn cell(i: &Interval, decimals: usize) -> String {
    match (i.n, i.half_width) {
        (0, _) => "none".into(),
        (_, Some(h)) => format!("{} ± {}", number(i.mean, decimals), number(h, decimals)),
        (_, None) => number(i.mean, decimals),
    }
}

fn markdown(
    dir: &Path,
    index: &SweepIndex,
    settings: &[Setting],
    labels: &[String],
    finished: usize,
) -> String {
    let mut s = format!("# Sweep report: {}\n\n", dir.display());
    let _ = writeln!(
        s,
        "{} settings x {} replicas = {} cases ({} finished; unfinished cases are left out). \
         Replicas differ only in the lattice jitter seed. Each value is the mean over a \
         setting's finished replicas ± the half-width of its 95 % confidence interval \
         (Student's t, n − 1 degrees of freedom); a setting with one replica has no \
         interval. A replica with no dominant frequency is counted, not averaged.\n",
        index.settings, index.replicas, index.cases, finished
    );
    let _ = write!(s, "| setting | n |");
    for st in &STATS {
        let _ = write!(s, " {} ({}) |", st.title, st.unit);
    }
    s.push_str("\n|---|---|");
    s.push_str(&"---|".repeat(STATS.len()));
    s.push('\n');
    for (set, label) in settings.iter().zip(labels) {
        let _ = write!(s, "| {label} | {} of {} |", set.done.len(), set.replicas);
        for st in &STATS {
            let i = interval(&values(set, st.of));
            if st.file == "frequency" {
                let f = frequency_ensemble(&set.done.iter().map(|c| c.freq).collect::<Vec<_>>());
                let _ = write!(
                    s,
                    " {} ({} of {} with a peak) |",
                    cell(&f.interval, st.decimals),
                    f.with_peak,
                    f.replicas
                );
            } else {
                let _ = write!(s, " {} |", cell(&i, st.decimals));
            }
        }
        s.push('\n');
    }
    differences_md(&mut s, index, settings, labels);
    s.push('\n');
    for st in &STATS {
        let _ = writeln!(s, "![{}](report/{}.png)\n", st.title, st.file);
    }
    s
}

/// The differences between each two settings that differ in one key only, each
/// statistic as `Δ ± hw` of Welch's 95 % interval and whether it excludes zero.
fn differences_md(s: &mut String, index: &SweepIndex, settings: &[Setting], labels: &[String]) {
    let mut rows = Vec::new();
    for a in 0..settings.len() {
        for b in a + 1..settings.len() {
            let (va, vb) = (&settings[a].values, &settings[b].values);
            let differing: Vec<usize> = (0..va.len()).filter(|&k| va[k] != vb[k]).collect();
            if differing.len() == 1 {
                rows.push((a, b, differing[0]));
            }
        }
    }
    if rows.is_empty() {
        return;
    }
    let _ = write!(
        s,
        "\n## Differences between settings\n\nSecond minus first, ± the half-width of \
         Welch's 95 % interval of the difference: **differs** when the interval excludes \
         zero, otherwise the difference is within the replicas' scatter.\n\n| first | second | key |"
    );
    for st in &STATS {
        let _ = write!(s, " Δ {} ({}) |", st.title, st.unit);
    }
    s.push_str("\n|---|---|---|");
    s.push_str(&"---|".repeat(STATS.len()));
    s.push('\n');
    for (a, b, k) in rows {
        let _ = write!(
            s,
            "| {} | {} | {} |",
            labels[a], labels[b], index.keys[k].key
        );
        for st in &STATS {
            let d = welch_difference(&values(&settings[a], st.of), &values(&settings[b], st.of));
            let _ = write!(s, " {} |", difference_cell(&d, st.decimals));
        }
        s.push('\n');
    }
}

fn difference_cell(d: &Difference, decimals: usize) -> String {
    match (d.half_width, d.differs) {
        (Some(h), Some(true)) => format!(
            "{:+.decimals$} ± {} **differs**",
            d.delta,
            number(h, decimals)
        ),
        (Some(h), _) => format!(
            "{:+.decimals$} ± {} within scatter",
            d.delta,
            number(h, decimals)
        ),
        _ if d.delta.is_finite() => {
            format!("{:+.decimals$} (too few replicas for an interval)", d.delta)
        }
        _ => "none (a setting without values)".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::label;

    #[test]
    fn a_setting_is_labelled_by_its_preset_and_keys() {
        let (names, values) = (vec!["k_n".to_string()], vec!["1.28e6".to_string()]);
        assert_eq!(label(None, &[], &[]), "the scene");
        assert_eq!(label(Some("seed"), &[], &[]), "preset seed");
        assert_eq!(label(Some("accurate"), &[], &[]), "preset accurate");
        assert_eq!(label(Some("seed"), &names, &values), "k_n=1.28e6");
        assert_eq!(label(None, &names, &values), "k_n=1.28e6");
        assert_eq!(
            label(Some("fast"), &names, &values),
            "preset fast, k_n=1.28e6"
        );
    }
}
