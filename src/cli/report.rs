//! `fluidbed report DIR`: statistics of a run's pressure-drop series, its plots and a
//! short Markdown summary.

use super::mixing::{Cells, MixingOptions, MixingOutcome, mixing_outcome, parse_cells};
use super::snapshots::{Colouring, Pictures};
use super::{CliError, plot};
use bed_sim::analysis::spectrum;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Run output folders (each holding pressure_drop.csv; diagnostics.csv,
    /// summary.json, scene.toml and particles.pvd are used when present). Each gets its
    /// own report; two or more are also compared in one table and plot (--compare). A
    /// sweep's folder (holding cases.toml) gets one table of its settings over their
    /// replicas (report.md, report.csv) and one plot per statistic (report/).
    #[arg(required = true, num_args = 1..)]
    dirs: Vec<PathBuf>,
    /// Folder of the comparison of several runs (compare.md, compare_dp.png,
    /// compare_spectrum.png).
    #[arg(long, default_value = "report-compare")]
    compare: PathBuf,
    /// Start of the statistics window (s of bed time); by default the run's own
    /// time.t_startup (from summary.json or scene.toml).
    #[arg(long)]
    t_startup: Option<f64>,
    /// End of the statistics window (s of bed time); by default the end of the run's
    /// series. With --t-startup it cuts any window out of a run, e.g. to see how a
    /// statistic settles with the window's length.
    #[arg(long)]
    t_end: Option<f64>,
    /// Particle snapshots to draw, evenly spread over the run's ParaView snapshots.
    #[arg(long, default_value_t = 4)]
    snapshots: usize,
    /// Bed times (s) of the particle pictures instead, each drawn from the snapshot
    /// nearest it, e.g. --times 0.1,0.2,10,20.
    #[arg(long, value_delimiter = ',', num_args = 1..)]
    times: Vec<f64>,
    /// What colours the particles of the pictures: initial-height (the mixing of the
    /// layers, the seed's Fig. 10) or speed (m/s, one scale for all times); both as
    /// initial-height,speed (one picture each).
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "initial-height"
    )]
    colour_by: Vec<Colouring>,
    /// Sampling cells of Lacey's mixing index, NXxNY over the bed's width and height;
    /// by default the run's gas grid.
    #[arg(long, value_parser = parse_cells)]
    mixing_cells: Option<Cells>,
    /// Sampling cells holding fewer particles than this are left out of the mixing
    /// index (at least 2).
    #[arg(long, default_value_t = bed_sim::mixing::DEFAULT_MIN_PARTICLES)]
    mixing_min_particles: usize,
}

/// The run's own statistics window start, from its summary or its scene.
fn run_t_startup(dir: &Path) -> Option<f64> {
    let summary: Option<bed_sim::io::Summary> =
        std::fs::read_to_string(dir.join(bed_sim::layout::SUMMARY))
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok());
    summary.map(|s| s.t_startup).or_else(|| {
        let text = std::fs::read_to_string(dir.join(bed_sim::layout::SCENE)).ok()?;
        Some(bed_sim::Scene::from_toml(&text).ok()?.time.t_startup)
    })
}

/// The run's ledger from its summary (null without one, or for a summary written
/// before the ledger existed).
fn run_ledger(dir: &Path) -> Option<bed_sim::ledger::Ledger> {
    let text = std::fs::read_to_string(dir.join(bed_sim::layout::SUMMARY)).ok()?;
    serde_json::from_str::<bed_sim::io::Summary>(&text)
        .ok()?
        .ledger
}

/// One run's report as the comparison needs it.
struct RunReport {
    dir: PathBuf,
    label: String,
    stats: Stats,
    /// Δp every millisecond (s, kPa).
    trace: Vec<(f64, f64)>,
    /// The normalised Welch spectrum up to 20 Hz.
    spectrum: Vec<(f64, f64)>,
}

/// The arguments of one run's report.
struct One<'a> {
    dir: &'a Path,
    t_startup: Option<f64>,
    t_end: Option<f64>,
    snapshots: usize,
    times: &'a [f64],
    colour_by: &'a [Colouring],
    mixing: MixingOptions,
}

pub fn report(a: ReportArgs) -> Result<(), CliError> {
    let mut runs = Vec::new();
    for dir in &a.dirs {
        if bed_sim::sweep::index::is_sweep(dir) {
            let r = super::sweep_report::sweep_report(dir, a.t_startup, a.t_end)?;
            println!(
                "{}",
                serde_json::json!({
                    "report": r.md.display().to_string(),
                    "table": r.csv.display().to_string(),
                    "settings": r.settings,
                    "cases": r.cases,
                    "cases_finished": r.finished,
                })
            );
            continue;
        }
        let one = One {
            dir,
            t_startup: a.t_startup,
            t_end: a.t_end,
            snapshots: a.snapshots,
            times: &a.times,
            colour_by: &a.colour_by,
            mixing: MixingOptions {
                cells: a.mixing_cells,
                min_particles: a.mixing_min_particles,
            },
        };
        runs.push(report_one(&one)?);
    }
    if runs.len() > 1 {
        let md = compare(&a.compare, &runs)?;
        println!(
            "{}",
            serde_json::json!({ "comparison": md.display().to_string() })
        );
    }
    Ok(())
}

/// Whether the run in `dir` is of a scene without gas (by its `scene.toml`).
fn gas_free(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join(bed_sim::layout::SCENE))
        .ok()
        .and_then(|t| bed_sim::Scene::from_toml(&t).ok())
        .is_some_and(|s| !s.gas.enabled)
}

fn report_one(a: &One<'_>) -> Result<RunReport, CliError> {
    let path = a.dir.join(bed_sim::layout::PRESSURE_DROP);
    if !path.exists() && gas_free(a.dir) {
        return Err(CliError::BadOption {
            option: "DIR",
            message: format!(
                "{} is a run without gas (gas.enabled = false): it has no pressure drop to report; its particles are in particles.pvd and final_particles.csv, the bed height and kinetic energy in diagnostics.csv",
                a.dir.display()
            ),
        });
    }
    let mut series = bed_sim::io::read_pressure_drop(&path).map_err(CliError::Sim)?;
    let t_startup = a.t_startup.or_else(|| run_t_startup(a.dir)).unwrap_or(0.0);
    clip_series(&mut series, t_startup, a.t_end)?;
    let (t, dp) = (&series.t, &series.dp);
    let ws = bed_sim::analysis::window_stats(&series, t_startup).map_err(|message| {
        CliError::BadOption {
            option: if t.len() < 2 { "DIR" } else { "--t-startup" },
            message: format!("{}: {message}", path.display()),
        }
    })?;
    let dt = t[1] - t[0];
    let w = &dp[ws.first_row..];
    let stats = Stats {
        t_end: ws.t_end,
        t_startup,
        mean: ws.mean,
        std: ws.std,
        freq: ws.frequency.clone(),
        freq_acf: ws.frequency_autocorrelation_hz,
        freq_cycles: ws.frequency_cycles_hz,
        jump: ws.largest_jump,
        // A window too short to halve has no halves; it is refused nowhere else.
        halves: bed_sim::analysis::window_halves(&series, t_startup).ok(),
    };
    let bubbles = probe_bubbles(a.dir, t_startup, a.t_end)?;
    if let Some(plan) = bed_sim::defluidization::read_plan(a.dir).map_err(CliError::Sim)? {
        super::defluidize::analyse(a.dir, &plan)?;
    }
    let Drawn {
        md,
        trace,
        spectrum: spec,
        mixing,
    } = draw(a, t, dp, w, dt, &stats)?;
    let series = mixing.as_ref().and_then(MixingOutcome::series);
    let last_mixing = series.and_then(|m| m.rows.last());
    let mixing_note = match &mixing {
        Some(MixingOutcome::NotComputed(why)) => Some(why.as_str()),
        _ => None,
    };
    let ledger = run_ledger(a.dir);
    println!(
        "{}",
        serde_json::json!({
            "report": md.display().to_string(),
            "rows": t.len(),
            "t_end": ws.t_end,
            "t_startup": t_startup,
            "dp_mean_pa": ws.mean,
            "dp_std_pa": ws.std,
            "dp_min_pa": ws.min,
            "dp_max_pa": ws.max,
            "frequency_hz": ws.frequency.frequency_hz,
            "frequency_resolution_hz": ws.frequency.resolution_hz,
            "frequency_periods": ws.frequency.periods,
            "frequency_note": ws.frequency.note,
            "frequency_autocorrelation_hz": ws.frequency_autocorrelation_hz,
            "frequency_cycles_hz": ws.frequency_cycles_hz,
            "window_halves": stats.halves.map(|h| h.map(|x| serde_json::json!({
                "t_from": x.t_from,
                "t_to": x.t_to,
                "dp_mean_pa": x.mean,
                "dp_std_pa": x.std,
                "frequency_cycles_hz": x.frequency_cycles_hz,
            }))),
            "bubbles_per_second": bubbles,
            "largest_one_step_jump_pa": ws.largest_jump,
            "mean_one_step_jump_pa": ws.mean_jump,
            "lacey_index_last": last_mixing.map(|r| r.1.index),
            "lacey_index_last_t_s": last_mixing.map(|r| r.0),
            "mixing_csv": series.map(|m| m.csv.display().to_string()),
            "mixing_note": mixing_note,
            "ledger": ledger,
        })
    );
    Ok(RunReport {
        dir: a.dir.to_path_buf(),
        label: run_label(a.dir),
        stats,
        trace,
        spectrum: spec,
    })
}

/// Bubbles per second passing each gas probe over the window (its porosity rising
/// above 0.8 after having been below 0.6), from `probes.csv` when the run has one.
/// Cuts the series after `t_end` (s), which must lie after `t_startup`; nothing without
/// one.
pub(super) fn clip_series(
    series: &mut bed_sim::io::Series,
    t_startup: f64,
    t_end: Option<f64>,
) -> Result<(), CliError> {
    let Some(t_end) = t_end else {
        return Ok(());
    };
    if !(t_end.is_finite() && t_end > t_startup) {
        return Err(CliError::BadOption {
            option: "--t-end",
            message: format!(
                "{t_end} s: the end of the statistics window must be a number after its start, {t_startup} s"
            ),
        });
    }
    let last = series.t.partition_point(|&x| x <= t_end);
    series.t.truncate(last);
    series.dp.truncate(last);
    Ok(())
}

fn probe_bubbles(
    dir: &Path,
    t_startup: f64,
    t_end: Option<f64>,
) -> Result<serde_json::Value, CliError> {
    let path = dir.join(bed_sim::layout::PROBES);
    if !path.exists() {
        return Ok(serde_json::Value::Null);
    }
    let (names, cols) = bed_sim::io::read_columns(&path).map_err(CliError::Sim)?;
    let Some(t) = cols.first() else {
        return Ok(serde_json::Value::Null);
    };
    let first = t.partition_point(|&x| x < t_startup);
    let last = t_end.map_or(t.len(), |e| t.partition_point(|&x| x <= e));
    let dt = if t.len() > 1 { t[1] - t[0] } else { 0.0 };
    let mut out = serde_json::Map::new();
    for (name, col) in names.iter().zip(&cols) {
        if let Some(probe) = name.strip_suffix("_eps_g") {
            let f = bed_sim::analysis::bubble_frequency(&col[first..last.max(first)], dt, 0.6, 0.8);
            out.insert(probe.to_string(), serde_json::json!(f));
        }
    }
    Ok(serde_json::Value::Object(out))
}

/// The folder's last component, with the run's drag model when known.
fn run_label(dir: &Path) -> String {
    let name = dir.file_name().map_or_else(
        || dir.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    match read_scene(dir) {
        Some(sc) => format!("{name} ({})", sc.coupling.drag),
        None => name,
    }
}

fn read_scene(dir: &Path) -> Option<bed_sim::Scene> {
    let text = std::fs::read_to_string(dir.join(bed_sim::layout::SCENE)).ok()?;
    bed_sim::Scene::from_toml(&text).ok()
}

/// The comparison of several runs: one table, Δp traces and spectra in one plot each.
fn compare(out: &Path, runs: &[RunReport]) -> Result<PathBuf, CliError> {
    std::fs::create_dir_all(out).map_err(read_io(out))?;
    let traces: Vec<(&str, &[(f64, f64)])> = runs
        .iter()
        .map(|r| (r.label.as_str(), r.trace.as_slice()))
        .collect();
    plot::lines(
        &out.join("compare_dp.png"),
        "Bed pressure drop",
        "t (s)",
        "dp (kPa)",
        &traces,
    )?;
    let spectra: Vec<(&str, &[(f64, f64)])> = runs
        .iter()
        .map(|r| (r.label.as_str(), r.spectrum.as_slice()))
        .collect();
    plot::lines(
        &out.join("compare_spectrum.png"),
        "Welch spectra of dp over each run's statistics window",
        "f (Hz)",
        "power (normalised)",
        &spectra,
    )?;
    let mut s = String::from("# Comparison of runs\n\n");
    let _ = writeln!(
        s,
        "| run | folder | window (s) | mean dp (Pa) | std dp (Pa) | frequency | resolution (Hz) |\n|---|---|---|---|---|---|---|"
    );
    for r in runs {
        let st = &r.stats;
        let f = st.freq.frequency_hz.map_or_else(
            || format!("none: {}", st.freq.note),
            |f| format!("{f:.3} Hz"),
        );
        let res = st
            .freq
            .resolution_hz
            .map_or("-".into(), |x| format!("{x:.3}"));
        let _ = writeln!(
            s,
            "| {} | {} | {}–{} | {:.1} | {:.1} | {f} | {res} |",
            r.label,
            r.dir.display(),
            st.t_startup,
            st.t_end,
            st.mean,
            st.std
        );
    }
    s.push_str("\nOne run of a bubbling bed is one sample: a difference between runs counts only beyond the run-to-run scatter of replicas.\n\n![dp](compare_dp.png)\n\n![spectra](compare_spectrum.png)\n");
    let md = out.join("compare.md");
    std::fs::write(&md, s).map_err(read_io(&md))?;
    Ok(md)
}

struct Stats {
    t_end: f64,
    t_startup: f64,
    mean: f64,
    std: f64,
    freq: bed_sim::analysis::FrequencyEstimate,
    freq_acf: Option<f64>,
    freq_cycles: Option<f64>,
    jump: f64,
    /// The window's two halves (a start-up shows as a first half unlike the second).
    halves: Option<[bed_sim::analysis::HalfStats; 2]>,
}

fn read_io(path: &Path) -> impl Fn(std::io::Error) -> CliError + '_ {
    move |source| CliError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// The gas snapshot of the run at `time`, if its collection lists one.
pub(super) fn gas_file(dir: &Path, time: f64) -> Result<Option<PathBuf>, CliError> {
    let pvd = dir.join(bed_sim::layout::GAS_PVD);
    if !pvd.exists() {
        return Ok(None);
    }
    let entries = bed_sim::vtk::read_pvd(&pvd).map_err(CliError::Sim)?;
    Ok(entries
        .iter()
        .find(|(t, _)| (t - time).abs() < 1e-9)
        .map(|(_, f)| dir.join(f)))
}

/// The gas cells of `g` as `nx x ny`, and `nx x ny x nz` on a 3D grid.
fn grid_cells(g: &bed_sim::GridSpec) -> String {
    if g.nz == 1 {
        format!("{} x {}", g.nx, g.ny)
    } else {
        format!("{} x {} x {}", g.nx, g.ny, g.nz)
    }
}

/// The porosity field with gas velocity arrows of a gas snapshot or of the time-averaged
/// fields (as the seed's Fig. 6), titled by `when`; of a 3D grid, its middle layer of
/// cells through the thickness (`k = nz / 2`).
pub(super) fn gas_picture(
    png: &Path,
    vti: &Path,
    when: &str,
    sc: &bed_sim::Scene,
) -> Result<(), CliError> {
    let (eps, u) = read_gas_fields(vti, sc)?;
    gas_fields_picture(png, &eps, &u, when, sc)
}

/// The porosity `eps_g` and gas velocity `u_g` (3 per cell) of a gas snapshot or of the
/// time-averaged fields `vti` of the run of `sc`, checked against its grid.
pub(super) fn read_gas_fields(
    vti: &Path,
    sc: &bed_sim::Scene,
) -> Result<(Vec<f64>, Vec<f64>), CliError> {
    let get = |name| bed_sim::vtk::read_array(vti, name).map_err(CliError::Sim);
    let (eps, u) = (get("eps_g")?, get("u_g")?);
    let cells = sc.grid.nx * sc.grid.ny * sc.grid.nz;
    if eps.len() != cells || u.len() != 3 * cells {
        return Err(CliError::BadOption {
            option: "DIR",
            message: format!(
                "{}: not a gas snapshot of the run's {} grid",
                vti.display(),
                grid_cells(&sc.grid)
            ),
        });
    }
    Ok((eps, u))
}

/// [`gas_picture`] of the fields `eps` and `u` (as [`read_gas_fields`] gives them).
pub(super) fn gas_fields_picture(
    png: &Path,
    eps: &[f64],
    u: &[f64],
    when: &str,
    sc: &bed_sim::Scene,
) -> Result<(), CliError> {
    let (nx, ny, nz) = (sc.grid.nx, sc.grid.ny, sc.grid.nz);
    // The cells of one layer are contiguous (x fastest, then y, then z).
    let layer = (nz / 2) * nx * ny..(nz / 2 + 1) * nx * ny;
    let eps = &eps[layer.clone()];
    let arrows: Vec<(f64, f64)> = layer.map(|c| (u[3 * c], u[3 * c + 1])).collect();
    let top = arrows.iter().map(|&(a, b)| a.hypot(b)).fold(0.0, f64::max);
    plot::cell_field(
        png,
        &format!("eps_g, u_g (max {top:.1} m/s), {when}"),
        (nx, ny),
        (sc.bed.width, sc.bed.height),
        eps,
        (sc.coupling.eps_min.min(0.35), 1.0),
        "porosity eps_g",
        Some(&arrows),
    )
}

/// What [`draw`] made for the rest of the report.
struct Drawn {
    /// `DIR/report.md`.
    md: PathBuf,
    /// Δp every millisecond (s, kPa).
    trace: Vec<(f64, f64)>,
    /// The normalised Welch spectrum up to 20 Hz.
    spectrum: Vec<(f64, f64)>,
    /// The mixing index, when the run has particle snapshots.
    mixing: Option<MixingOutcome>,
}

/// Draws the plots into `DIR/report/` and writes `DIR/report.md`.
fn draw(
    a: &One<'_>,
    t: &[f64],
    dp: &[f64],
    window: &[f64],
    dt: f64,
    st: &Stats,
) -> Result<Drawn, CliError> {
    let dir = a.dir.join("report");
    std::fs::create_dir_all(&dir).map_err(read_io(&dir))?;
    // One point per millisecond is plenty for the eye and keeps the PNG quick.
    let stride = ((1e-3 / dt).round() as usize).max(1);
    let series: Vec<(f64, f64)> = t
        .iter()
        .zip(dp)
        .step_by(stride)
        .map(|(&t, &p)| (t, p / 1000.0))
        .collect();
    let summary: Option<bed_sim::io::Summary> = std::fs::read_to_string(a.dir.join("summary.json"))
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok());
    let marks = plot::DpMarks {
        t_startup: st.t_startup,
        mean: st.mean / 1000.0,
        weight: summary.as_ref().map(|s| s.bed_weight_pa / 1000.0),
    };
    plot::pressure_drop(&dir.join("pressure_drop.png"), &series, &marks)?;
    let mut figures = vec![("Pressure drop", "report/pressure_drop.png".to_string())];
    let mut spec = Vec::new();
    if let Some((df, power, _)) = spectrum(window, dt) {
        let top = power.iter().copied().fold(0.0, f64::max).max(1e-300);
        let pts: Vec<(f64, f64)> = power
            .iter()
            .enumerate()
            .map(|(k, &p)| (k as f64 * df, p / top))
            .take_while(|p| p.0 <= 20.0)
            .collect();
        spec.clone_from(&pts);
        plot::line(
            &dir.join("spectrum.png"),
            &format!("Power spectrum of dp from t = {} s", st.t_startup),
            "f (Hz)",
            "power (normalised)",
            &pts,
        )?;
        figures.push(("Spectrum", "report/spectrum.png".into()));
    }
    let diag = a.dir.join("diagnostics.csv");
    if diag.exists() {
        let h = bed_sim::io::read_diagnostics_column(&diag, 2).map_err(CliError::Sim)?;
        if h.len() >= 2 {
            plot::line(
                &dir.join("bed_height.png"),
                "Bed height (mean column top)",
                "t (s)",
                "height (m)",
                &h,
            )?;
            figures.push(("Bed height", "report/bed_height.png".into()));
        }
    }
    let averages = a.dir.join(bed_sim::layout::AVERAGES);
    if let (true, Some(sm)) = (averages.exists(), summary.as_ref()) {
        let when = format!(
            "mean over {:.2}-{:.2} s",
            sm.scene.time.t_startup, sm.scene.time.t_end
        );
        gas_picture(&dir.join("averages.png"), &averages, &when, &sm.scene)?;
        figures.push(("Time-averaged gas", "report/averages.png".into()));
    }
    let pvd = a.dir.join(bed_sim::layout::PARTICLES_PVD);
    let mut mixing = None;
    if let (Some(sm), true) = (&summary, pvd.exists()) {
        let entries = bed_sim::vtk::read_pvd(&pvd).map_err(CliError::Sim)?;
        let outcome = mixing_outcome(a.dir, &dir, &sm.scene, &entries, &a.mixing)?;
        if let MixingOutcome::Series(_) = outcome {
            figures.push(("Mixing index", "report/mixing.png".into()));
        }
        mixing = Some(outcome);
        let picks = super::snapshots::chosen(&entries, a.times, a.snapshots)?;
        let pictures = Pictures {
            run: a.dir,
            out: &dir,
            scene: &sm.scene,
            colourings: a.colour_by,
        };
        figures.extend(super::snapshots::draw(&pictures, &entries, &picks)?);
    }
    let md = a.dir.join("report.md");
    let text = markdown(a, st, summary.as_ref(), mixing.as_ref(), &figures);
    std::fs::write(&md, text).map_err(read_io(&md))?;
    Ok(Drawn {
        md,
        trace: series,
        spectrum: spec,
        mixing,
    })
}

fn markdown(
    a: &One<'_>,
    st: &Stats,
    sm: Option<&bed_sim::io::Summary>,
    mixing: Option<&MixingOutcome>,
    figures: &[(&str, String)],
) -> String {
    let mut s = format!("# Run report: {}\n\n", a.dir.display());
    if let Some(sm) = sm {
        let sc = &sm.scene;
        let _ = writeln!(
            s,
            "Drag `{}`, porosity `{}`, {} cells over {} x {} x {} m, fluid step {} s \
             with {} DEM sub-steps; bed weight {:.0} Pa; {:.1} s of wall time; bed: {}.\n",
            sc.coupling.drag,
            serde_json::to_value(sc.coupling.porosity)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            grid_cells(&sc.grid),
            sc.bed.width,
            sc.bed.height,
            sc.bed.thickness,
            sc.time.fluid_dt,
            sm.dem_substeps,
            sm.bed_weight_pa,
            sm.wall_seconds,
            sm.bed_source
        );
    }
    let _ = writeln!(s, "| quantity | value |\n|---|---|");
    let _ = writeln!(s, "| bed time simulated | {:.4} s |", st.t_end);
    let _ = writeln!(s, "| statistics from | {} s |", st.t_startup);
    let _ = writeln!(s, "| mean dp | {:.1} Pa |", st.mean);
    let _ = writeln!(s, "| std dp | {:.1} Pa |", st.std);
    let f = match st.freq.frequency_hz {
        Some(f) => format!("{f:.3} Hz"),
        None => format!("none: {}", st.freq.note),
    };
    let _ = writeln!(s, "| dominant frequency | {f} |");
    if let Some(fa) = st.freq_acf {
        let _ = writeln!(
            s,
            "| frequency from the autocorrelation (cross-check) | {fa:.3} Hz |"
        );
    }
    if let Some(fc) = st.freq_cycles {
        let _ = writeln!(
            s,
            "| average cycle frequency (cycles per second, cross-check) | {fc:.3} Hz |"
        );
    }
    if let Some(r) = st.freq.resolution_hz {
        let _ = writeln!(
            s,
            "| spectral resolution | {r:.3} Hz (Welch segments of {:.2} s in a {:.2} s window) |",
            1.0 / r,
            st.t_end - st.t_startup
        );
    }
    if let Some(h) = st.halves {
        let cycles = |x: &bed_sim::analysis::HalfStats| {
            x.frequency_cycles_hz
                .map_or("no cycles".into(), |f| format!("cycles {f:.2} Hz"))
        };
        let _ = writeln!(
            s,
            "| the window's halves (a start-up shows as a first half unlike the second; one run, no interval) | {:.2}–{:.2} s: mean {:.1} Pa, std {:.1} Pa, {}; {:.2}–{:.2} s: mean {:.1} Pa, std {:.1} Pa, {} |",
            h[0].t_from,
            h[0].t_to,
            h[0].mean,
            h[0].std,
            cycles(&h[0]),
            h[1].t_from,
            h[1].t_to,
            h[1].mean,
            h[1].std,
            cycles(&h[1])
        );
    }
    let _ = writeln!(s, "| largest one-step jump | {:.1} Pa |", st.jump);
    if let Some(e) = sm.and_then(|m| m.expansion_at_0_2_s) {
        let _ = writeln!(s, "| expansion at 0.2 s | {:+.1} % |", 100.0 * e);
    }
    match mixing {
        Some(MixingOutcome::Series(m)) => {
            if let Some((t, last)) = m.rows.last() {
                let _ = writeln!(
                    s,
                    "| Lacey mixing index at {t} s | {:.3} ({} x {} cells, {} kept of at least {} particles; report/mixing.csv) |",
                    last.index, m.cells.nx, m.cells.ny, last.cells_used, a.mixing.min_particles
                );
            }
        }
        Some(MixingOutcome::NotComputed(why)) => {
            let _ = writeln!(s, "| Lacey mixing index | not computed: {why} |");
        }
        None => {}
    }
    s.push('\n');
    for (name, file) in figures {
        let _ = writeln!(s, "![{name}]({file})\n");
    }
    s
}
