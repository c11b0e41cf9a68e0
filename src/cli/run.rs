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
    /// Output folder: pressure_drop.csv (t,dp), diagnostics.csv, final_particles.csv,
    /// summary.json.
    #[arg(long)]
    out: PathBuf,
    /// Overwrite an output folder that already holds a run.
    #[arg(long)]
    force: bool,
}

pub fn run(a: RunArgs) -> Result<(), CliError> {
    let scene = a.scene.scene()?;
    if a.out.join("summary.json").exists() && !a.force {
        return Err(CliError::BadOption {
            option: "--out",
            message: format!(
                "{} already holds a run (summary.json); use --force to overwrite",
                a.out.display()
            ),
        });
    }
    let (par, threads) = a.scene.par()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::BadOption {
            option: "--threads",
            message: e.to_string(),
        })?;
    pool.install(|| {
        let (bed, fresh) = match &a.scene.bed {
            Some(path) => (
                bed_sim::io::read_particles(path, scene.particles.density)
                    .map_err(CliError::Sim)?,
                false,
            ),
            None => prepared_bed(&scene, &a.scene.beds, par).map_err(CliError::Sim)?,
        };
        eprintln!(
            "bed {}: {} particles; running {} s of bed time with {}",
            if fresh { "prepared" } else { "reused" },
            bed.len(),
            scene.time.t_end,
            scene.coupling.drag
        );
        let mut next = 0.1f64;
        let summary = run_scene(&scene, bed, Some(&a.out), par, |d, _| {
            if d.t >= next {
                eprintln!("t = {:.2} s  dp = {:.0} Pa", d.t, d.dp);
                next += 0.1;
            }
        })
        .map_err(CliError::Sim)?;
        println!(
            "{}",
            serde_json::json!({
                "dp_mean_pa": summary.dp_mean_pa,
                "dp_std_pa": summary.dp_std_pa,
                "frequency_hz": summary.frequency_hz,
                "t_end": summary.t_end,
                "wall_seconds": summary.wall_seconds,
                "out": a.out.display().to_string(),
            })
        );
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

/// `fluidbed scene`: the seed's Tsuji bed as TOML, the starting point of a scene file.
pub fn scene() -> Result<(), CliError> {
    print!("{}", Scene::default().to_toml());
    Ok(())
}
