//! `fluidbed run`, `fluidbed prepare`, `fluidbed scene`.

use super::CliError;
use bed_sim::{Scene, prepared_bed, run_scene};
use drag_correlations::DragModel;
use std::path::PathBuf;

/// Options shared by `run` and `prepare`: the scene and the overrides.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// Scene file (TOML); the seed's Tsuji bed when omitted (see `fluidbed scene`).
    scene: Option<PathBuf>,
    /// Drag model, overriding the scene's [coupling.drag] model (gidaspow,
    /// gidaspow-blend, di-felice, ehkl, ergun, wen-yu, beetstra, tenneti).
    #[arg(long)]
    drag: Option<String>,
    /// End of the fluidization run in seconds of bed time.
    #[arg(long = "t-end")]
    t_end: Option<f64>,
    /// Coefficient of restitution e (-), particle-particle and particle-wall.
    #[arg(long)]
    e: Option<f64>,
    /// Coulomb friction coefficient mu (-).
    #[arg(long)]
    mu: Option<f64>,
    /// Normal spring stiffness k_n in N/m (linear contact law only).
    #[arg(long)]
    kn: Option<f64>,
    /// Porosity scheme, overriding the scene's: centre-count (the seed's eq. 6) or
    /// cloud-in-cell.
    #[arg(long)]
    porosity: Option<String>,
    /// Folder of prepared beds, shared between runs.
    #[arg(long, default_value = "runs/beds")]
    beds: PathBuf,
    /// Start from this prepared bed file (as written by `fluidbed prepare`) instead of
    /// the scene's own, e.g. to fluidize the realistic packed bed with e = 1, mu = 0.
    #[arg(long)]
    bed: Option<PathBuf>,
    /// Threads for the particle phase (results are identical for any count).
    #[arg(long, default_value_t = 1)]
    threads: usize,
}

impl SceneArgs {
    pub fn scene(&self) -> Result<Scene, CliError> {
        let mut scene = match &self.scene {
            Some(path) => {
                let text = std::fs::read_to_string(path).map_err(|source| CliError::Io {
                    path: path.display().to_string(),
                    source,
                })?;
                Scene::from_toml(&text).map_err(|e| CliError::Scene {
                    path: path.display().to_string(),
                    message: e.to_string(),
                })?
            }
            None => Scene::default(),
        };
        let bad = |option, message: String| CliError::BadOption { option, message };
        if let Some(d) = &self.drag {
            scene.coupling.drag = d
                .parse::<DragModel>()
                .map_err(|e| bad("--drag", e.to_string()))?;
        }
        if let Some(t) = self.t_end {
            scene.time.t_end = t;
        }
        if let Some(p) = &self.porosity {
            scene.coupling.porosity = match p.as_str() {
                "centre-count" => coupling::PorosityScheme::CentreCount,
                "cloud-in-cell" => coupling::PorosityScheme::CloudInCell,
                other => {
                    return Err(bad(
                        "--porosity",
                        format!("'{other}': expected centre-count or cloud-in-cell"),
                    ));
                }
            };
        }
        use dem_contact::ContactLaw;
        match &mut scene.contact {
            ContactLaw::Linear(l) => {
                if let Some(e) = self.e {
                    l.restitution = e;
                }
                if let Some(mu) = self.mu {
                    l.friction = mu;
                }
                if let Some(kn) = self.kn {
                    l.k_n = kn;
                }
            }
            ContactLaw::HertzMindlin(h) => {
                if let Some(e) = self.e {
                    h.restitution = e;
                }
                if let Some(mu) = self.mu {
                    h.friction = mu;
                }
                if self.kn.is_some() {
                    return Err(bad(
                        "--kn",
                        "the scene's contact law is hertz-mindlin, which has no k_n".into(),
                    ));
                }
            }
        }
        scene.validate().map_err(|e| bad("scene", e.to_string()))?;
        Ok(scene)
    }

    fn par(&self) -> Result<(dem_contact::Par, rayon_pool::Pool), CliError> {
        if self.threads == 0 {
            return Err(CliError::BadOption {
                option: "--threads",
                message: "0 threads: at least 1 is needed".into(),
            });
        }
        Ok(rayon_pool::pool(self.threads))
    }
}

mod rayon_pool {
    /// The thread count as a parallelism choice (one thread: the sequential kernels).
    pub type Pool = usize;
    pub fn pool(threads: usize) -> (dem_contact::Par, Pool) {
        if threads > 1 {
            (dem_contact::Par::Rayon, threads)
        } else {
            (dem_contact::Par::Seq, 1)
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output folder: pressure_drop.csv (t,dp), diagnostics.csv, vtk/ with
    /// particles.pvd and gas.pvd (ParaView), checkpoint.bin, final_particles.csv,
    /// summary.json.
    #[arg(long, required_unless_present = "resume")]
    out: Option<PathBuf>,
    /// Overwrite an output folder that already holds a run (its snapshots and
    /// checkpoint are removed first).
    #[arg(long)]
    force: bool,
    /// Continue the stopped or killed run in this folder from its checkpoint.bin, bit
    /// for bit as if it had never stopped; with --t-end, extend a finished run. The
    /// scene is the one saved in the checkpoint: no scene file or other overrides.
    #[arg(
        long,
        value_name = "DIR",
        conflicts_with_all = ["out", "scene", "drag", "e", "mu", "kn", "porosity", "bed", "force"]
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
            Some(bar) if steps % 100 == 0 => {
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

fn print_summary(summary: &bed_sim::io::Summary, out: &std::path::Path) {
    println!(
        "{}",
        serde_json::json!({
            "dp_mean_pa": summary.dp_mean_pa,
            "dp_std_pa": summary.dp_std_pa,
            "frequency_hz": summary.frequency_hz,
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
    let out = a.out.clone().expect("clap requires --out without --resume");
    let scene = a.scene.scene()?;
    if out.join("summary.json").exists() || out.join(bed_sim::CHECKPOINT).exists() {
        if !a.force {
            return Err(CliError::BadOption {
                option: "--out",
                message: format!(
                    "{} already holds a run; use --force to overwrite it, or --resume {} to continue it",
                    out.display(),
                    out.display()
                ),
            });
        }
        for old in [
            "vtk",
            "particles.pvd",
            "gas.pvd",
            bed_sim::CHECKPOINT,
            "summary.json",
        ] {
            let p = out.join(old);
            let _ = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
        }
    }
    let (par, threads) = a.scene.par()?;
    thread_pool(threads)?.install(|| {
        let (bed, fresh) = match &a.scene.bed {
            Some(path) => (
                bed_sim::io::read_particles(path, scene.particles.density)
                    .map_err(CliError::Sim)?,
                false,
            ),
            None => prepared_bed(&scene, &a.scene.beds, par).map_err(CliError::Sim)?,
        };
        if !a.quiet {
            eprintln!(
                "bed {}: {} particles; running {} s of bed time with {}",
                if fresh { "prepared" } else { "reused" },
                bed.len(),
                scene.time.t_end,
                scene.coupling.drag
            );
        }
        let mut rep = Reporter::new(a.quiet, 0.0, scene.time.t_end);
        let summary = run_scene(&scene, bed, Some(&out), par, |d, sim| {
            rep.update(d, sim.steps());
        });
        rep.finish();
        print_summary(&summary.map_err(CliError::Sim)?, &out);
        Ok(())
    })
}

fn resume(a: &RunArgs, dir: &std::path::Path) -> Result<(), CliError> {
    let (par, threads) = a.scene.par()?;
    thread_pool(threads)?.install(|| {
        let mut rep: Option<Reporter> = None;
        let t_end = a.scene.t_end;
        let summary = bed_sim::resume_run(dir, t_end, par, |d, sim| {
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
        print_summary(&summary.map_err(CliError::Sim)?, dir);
        Ok(())
    })
}

#[derive(Debug, clap::Args)]
pub struct PrepareArgs {
    #[command(flatten)]
    scene: SceneArgs,
}

pub fn prepare(a: PrepareArgs) -> Result<(), CliError> {
    let scene = a.scene.scene()?;
    let (par, _) = a.scene.par()?;
    let path = a.scene.beds.join(format!("bed-{}.csv", scene.bed_key()));
    let (bed, fresh) = prepared_bed(&scene, &a.scene.beds, par).map_err(CliError::Sim)?;
    let m = dem_contact::bed::measure(&bed, scene.bed.width, scene.bed.thickness);
    println!(
        "{}",
        serde_json::json!({
            "bed": path.display().to_string(),
            "prepared_now": fresh,
            "particles": bed.len(),
            "bed_height": m.height_surface,
            "porosity": m.porosity_bulk,
        })
    );
    Ok(())
}

#[derive(Debug, clap::Args)]
pub struct SceneCmdArgs {
    /// Speed-accuracy preset: quick (fluid step 2e-5 s with the adaptive gas step, 10
    /// DEM steps per collision, Euler), seed (the seed's settings), fine (fluid step
    /// 5e-6 s, 40 DEM steps per collision, 30 x 90 cells). Costs and effects:
    /// docs/performance.md.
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
