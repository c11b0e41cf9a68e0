//! `fluidbed run`, `fluidbed prepare`, `fluidbed scene`: parse, call bed-sim, print.

use super::CliError;
use bed_sim::{Overrides, PackedBed, Par, Scene, bed_from_file, prepared_bed, run_scene};
use std::path::{Path, PathBuf};

/// The scene file and the contact overrides, shared by `run` and `prepare`.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// Scene file (TOML); the seed's Tsuji bed when omitted (see `fluidbed scene`).
    scene: Option<PathBuf>,
    #[command(flatten)]
    preset: PresetArg,
    /// Coefficient of restitution e (-), particle-particle and particle-wall.
    #[arg(long, visible_alias = "e")]
    restitution: Option<f64>,
    /// Coulomb friction coefficient (-) of the contacts (not the gas viscosity).
    #[arg(long, visible_alias = "mu")]
    friction: Option<f64>,
    /// Normal spring stiffness k_n in N/m (linear contact law only).
    #[arg(long)]
    kn: Option<f64>,
    /// Any scene key by its dotted name, e.g. --set contact.k_n=1.28e6 --set
    /// time.fluid_dt=2e-5 (repeatable; an unknown key lists the valid ones).
    #[arg(long, value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Folder of prepared beds, shared between runs.
    #[arg(long, default_value = "runs/beds")]
    pub(super) beds: PathBuf,
    /// Threads (results are identical for any count), at most the machine's cores.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Run even when the cost estimate is over its limits (a day of wall time, 20 GB,
    /// 20 000 files), and let `run` overwrite a folder that holds a run.
    #[arg(long)]
    pub(super) force: bool,
}

/// The run-only overrides.
#[derive(Debug, clap::Args)]
pub struct RunOverrides {
    /// Drag model, overriding the scene's [coupling.drag] model (gidaspow,
    /// gidaspow-blend, di-felice, ehkl, ergun, wen-yu, beetstra, tenneti).
    #[arg(long)]
    drag: Option<String>,
    /// End of the fluidization run in seconds of bed time.
    #[arg(long = "t-end")]
    t_end: Option<f64>,
    /// Start of the statistics window in seconds of bed time (the start-up before it
    /// is left out of the mean, std and frequency).
    #[arg(long = "t-startup")]
    t_startup: Option<f64>,
    /// Porosity scheme: centre-count (the seed's eq. 6) or cloud-in-cell.
    #[arg(long)]
    porosity: Option<String>,
    /// Start from this packed bed file (as written by `fluidbed prepare`) instead of
    /// the scene's own, e.g. to fluidize the realistic packed bed with e = 1, mu = 0.
    #[arg(long)]
    bed: Option<PathBuf>,
}

impl SceneArgs {
    pub(super) fn load(&self, run: Option<&RunOverrides>) -> Result<Scene, CliError> {
        let (base, label) = load_scene_file(self.scene.as_deref())?;
        let base = self.preset.apply(base)?;
        let mut o = Overrides {
            restitution: self.restitution,
            friction: self.friction,
            k_n: self.kn,
            ..Overrides::default()
        };
        for kv in &self.set {
            let (k, v) = kv.split_once('=').ok_or_else(|| CliError::BadOption {
                option: "--set",
                message: format!("'{kv}' is not KEY=VALUE"),
            })?;
            o.set.push((k.trim().to_string(), v.to_string()));
        }
        if let Some(r) = run {
            o.drag.clone_from(&r.drag);
            o.t_end = r.t_end;
            o.t_startup = r.t_startup;
            o.porosity.clone_from(&r.porosity);
        }
        base.with_overrides(&o).map_err(|e| CliError::Scene {
            path: label,
            message: e.to_string(),
        })
    }

    pub(super) fn par(&self) -> Result<(Par, rayon::ThreadPool), CliError> {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        if self.threads == 0 || self.threads > cores {
            return Err(CliError::BadOption {
                option: "--threads",
                message: format!(
                    "{} threads: 1 to {cores} (this machine's cores; more only wait for each other)",
                    self.threads
                ),
            });
        }
        let pool = thread_pool(self.threads)?;
        let par = if self.threads > 1 {
            Par::Rayon
        } else {
            Par::Seq
        };
        Ok((par, pool))
    }

    /// Prints the cost estimate and refuses one over the limits unless `--force`.
    pub(super) fn check_cost(
        &self,
        scene: &Scene,
        preparation_only: bool,
        quiet: bool,
    ) -> Result<(), CliError> {
        let mut e = scene.cost();
        if preparation_only {
            e.run_seconds = 0.0;
            e.output_bytes = 0.0;
            e.files = 0;
        }
        if !quiet {
            let line = if preparation_only {
                e.describe_preparation()
            } else {
                e.describe()
            };
            eprintln!("{line}");
        }
        if self.force {
            return Ok(());
        }
        e.check(&bed_sim::cost::LIMITS).map_err(CliError::Sim)
    }
}

/// `--preset`, shared by the commands that read a scene.
#[derive(Debug, clap::Args)]
pub struct PresetArg {
    /// Speed-accuracy preset set over the scene (its keys win over the scene file's;
    /// `--set` and the other options over both). One of the presets of `fluidbed scene
    /// --preset`; costs and effects: docs/performance.md.
    #[arg(long = "preset", value_name = "NAME")]
    preset: Option<String>,
}

impl PresetArg {
    /// `scene` with the preset's keys over it, if one was given.
    pub(super) fn apply(&self, scene: Scene) -> Result<Scene, CliError> {
        let Some(p) = self.preset.as_deref() else {
            return Ok(scene);
        };
        scene.with_preset(p).map_err(|e| CliError::BadOption {
            option: "--preset",
            message: e.to_string(),
        })
    }
}

/// The scene of `path` (TOML), or the built-in one; with a label for errors.
pub(super) fn load_scene_file(path: Option<&Path>) -> Result<(Scene, String), CliError> {
    let Some(path) = path else {
        return Ok((Scene::default(), "the built-in scene".to_string()));
    };
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let scene = Scene::from_toml(&text).map_err(|e| CliError::Scene {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok((scene, path.display().to_string()))
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    run: RunOverrides,
    /// Output folder: scene.toml, pressure_drop.csv (t,dp), diagnostics.csv, vtk/ with
    /// particles.pvd and gas.pvd (ParaView), checkpoint.bin, final_particles.csv,
    /// summary.json.
    #[arg(long, required_unless_present = "resume")]
    out: Option<PathBuf>,
    /// Continue the stopped or killed run in this folder from its checkpoint.bin, bit
    /// for bit as if it had never stopped; with --t-end, extend a finished run. The
    /// scene is the one saved in the checkpoint: no scene file or other overrides.
    #[arg(
        long,
        value_name = "DIR",
        conflicts_with_all = ["out", "scene", "drag", "restitution", "friction", "kn", "porosity", "bed", "set", "t_startup", "preset"]
    )]
    resume: Option<PathBuf>,
    /// No progress output (errors and the final JSON line only).
    #[arg(long, short)]
    quiet: bool,
}

/// Progress of a run: a bar with bed time, speed, ETA and the current Delta p when
/// standard error is a terminal; otherwise a plain line every 0.1 s of bed time.
struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    quiet: bool,
    t_end: f64,
    next_line: f64,
    started: std::time::Instant,
    t_start: f64,
}

impl Reporter {
    fn new(quiet: bool, t_start: f64, t_end: f64) -> Self {
        use std::io::IsTerminal;
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = indicatif::ProgressBar::new(1000);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:30} t = {msg} | elapsed {elapsed} | ETA {eta}",
                )
                .expect("a valid template"),
            );
            bar
        });
        Self {
            bar,
            quiet,
            t_end,
            next_line: t_start + 0.1,
            started: std::time::Instant::now(),
            t_start,
        }
    }

    fn update(&mut self, d: &bed_sim::Diagnostics, steps: u64) {
        if self.quiet {
            return;
        }
        let wall = self.started.elapsed().as_secs_f64().max(1e-9);
        let speed = (d.t - self.t_start) / wall;
        match &self.bar {
            Some(bar) if steps.is_multiple_of(100) => {
                bar.set_position((1000.0 * d.t / self.t_end) as u64);
                bar.set_message(format!(
                    "{:.3} / {} s | dp = {:.0} Pa | {:.2e} bed s per wall s",
                    d.t, self.t_end, d.dp, speed
                ));
            }
            None if d.t >= self.next_line => {
                eprintln!(
                    "t = {:.2} s  dp = {:.0} Pa  speed {:.2e} bed s/wall s  ETA {:.0} s",
                    d.t,
                    d.dp,
                    speed,
                    (self.t_end - d.t) / speed.max(1e-12)
                );
                self.next_line += 0.1;
            }
            _ => {}
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, CliError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::BadOption {
            option: "--threads",
            message: e.to_string(),
        })
}

/// The ledger's warnings on standard error, one line each, then the summary line.
fn print_summary(summary: &bed_sim::io::Summary, out: &Path, quiet: bool) {
    if !quiet {
        for w in bed_sim::ledger::warnings(summary) {
            eprintln!("warning: {w}");
        }
    }
    println!(
        "{}",
        serde_json::json!({
            "dp_mean_pa": summary.dp_mean_pa,
            "dp_std_pa": summary.dp_std_pa,
            "frequency_hz": summary.frequency_hz,
            "frequency_resolution_hz": summary.frequency_resolution_hz,
            "frequency_note": summary.frequency_note,
            "t_end": summary.t_end,
            "wall_seconds": summary.wall_seconds,
            "out": out.display().to_string(),
        })
    );
}

pub fn run(a: RunArgs) -> Result<(), CliError> {
    if let Some(dir) = &a.resume {
        return resume(&a, dir);
    }
    let out = a.out.clone().ok_or_else(|| CliError::BadOption {
        option: "--out",
        message: "an output folder is needed without --resume".into(),
    })?;
    let scene = a.scene.load(Some(&a.run))?;
    let (par, pool) = a.scene.par()?;
    a.scene.check_cost(&scene, false, a.quiet)?;
    bed_sim::layout::prepare_out_dir(&out, a.scene.force).map_err(CliError::Sim)?;
    pool.install(|| {
        let (bed, fresh): (PackedBed, bool) = match &a.run.bed {
            Some(path) => (bed_from_file(path, &scene).map_err(CliError::Sim)?, false),
            None => prepared_bed(&scene, &a.scene.beds, par).map_err(CliError::Sim)?,
        };
        if !a.quiet {
            eprintln!(
                "bed {} ({}): {} particles; running {} s of bed time with {}",
                if fresh { "prepared" } else { "reused" },
                bed.source,
                bed.particles.len(),
                scene.time.t_end,
                scene.coupling.drag
            );
        }
        let mut rep = Reporter::new(a.quiet, 0.0, scene.time.t_end);
        let summary = run_scene(&scene, bed, Some(&out), par, |d, sim| {
            rep.update(d, sim.steps());
        });
        rep.finish();
        print_summary(&summary.map_err(CliError::Sim)?, &out, a.quiet);
        Ok(())
    })
}

fn resume(a: &RunArgs, dir: &Path) -> Result<(), CliError> {
    let (par, pool) = a.scene.par()?;
    pool.install(|| {
        let mut rep: Option<Reporter> = None;
        let summary = bed_sim::resume_run(dir, a.run.t_end, par, |d, sim| {
            let r = rep.get_or_insert_with(|| {
                if !a.quiet {
                    eprintln!("resumed at t = {:.4} s", d.t);
                }
                Reporter::new(a.quiet, d.t, sim.scene().time.t_end)
            });
            r.update(d, sim.steps());
        });
        if let Some(r) = &rep {
            r.finish();
        }
        print_summary(&summary.map_err(CliError::Sim)?, dir, a.quiet);
        Ok(())
    })
}

#[derive(Debug, clap::Args)]
pub struct PrepareArgs {
    #[command(flatten)]
    scene: SceneArgs,
}

pub fn prepare(a: PrepareArgs) -> Result<(), CliError> {
    let scene = a.scene.load(None)?;
    let (par, pool) = a.scene.par()?;
    a.scene.check_cost(&scene, true, false)?;
    let path = a.scene.beds.join(format!("bed-{}.csv", scene.bed_key()));
    let (bed, fresh) = pool
        .install(|| prepared_bed(&scene, &a.scene.beds, par))
        .map_err(CliError::Sim)?;
    let m = bed_sim::bed::measure(&bed.particles, scene.bed.width, scene.bed.thickness)
        .map_err(CliError::Sim)?;
    println!(
        "{}",
        serde_json::json!({
            "bed": path.display().to_string(),
            "prepared_now": fresh,
            "particles": bed.particles.len(),
            "bed_height": m.height_surface,
            "porosity": m.porosity_bulk,
        })
    );
    Ok(())
}

#[derive(Debug, clap::Args)]
pub struct SceneCmdArgs {
    /// Speed-accuracy preset: fast (fluid step 1e-4 s with the adaptive gas step, k_n
    /// 1.28e4 N/m, 10 DEM steps per collision), quick (fluid step 2e-5 s with the
    /// adaptive gas step, 10 DEM steps per collision, Euler), seed (the seed's
    /// settings), fine (fluid step 5e-6 s, 40 DEM steps per collision, 30 x 90 cells).
    /// Costs and effects: docs/performance.md. The printed scene is complete; a file
    /// holding only `preset = "NAME"` and the keys to change is the short form.
    #[arg(long, default_value = "seed")]
    preset: String,
}

/// `fluidbed scene`: the seed's Tsuji bed as TOML, the starting point of a scene file.
pub fn scene(a: SceneCmdArgs) -> Result<(), CliError> {
    let s = Scene::preset(&a.preset).map_err(|e| CliError::BadOption {
        option: "--preset",
        message: e.to_string(),
    })?;
    print!("{}", s.to_toml());
    Ok(())
}
