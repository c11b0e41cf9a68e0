//! Running a scene to its end with output files.

use crate::analysis::{dominant_frequency, mean_std};
use crate::io::{
    CsvLog, Summary, io_err, read_pressure_drop, write_atomic, write_particles, write_summary,
};
use crate::vtk::{write_gas_vti, write_particles_vtp, write_pvd};
use crate::{Diagnostics, Scene, SimError, SimState, Simulation, in_id_order};
use dem_contact::{Par, Particles};
use std::path::Path;
use std::time::Instant;

/// Name of the checkpoint file in a run's folder.
pub const CHECKPOINT: &str = "checkpoint.bin";
const MAGIC: &str = "fluidbed-checkpoint";
/// 2: the DEM state lost its per-pair force buffer and incidence list.
const VERSION: u32 = 2;

/// Where a run stands besides the simulation state: what its outputs hold.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct Progress {
    h0: f64,
    h_02: Option<f64>,
    wall_before: f64,
    /// Bytes of `pressure_drop.csv` and `diagnostics.csv` at the checkpoint.
    csv_len: [u64; 2],
    /// `(t, file)` of the ParaView snapshots so far.
    particle_snapshots: Vec<(f64, String)>,
    gas_snapshots: Vec<(f64, String)>,
    /// Height at t = 0 of each particle, by id.
    initial_height: Vec<f64>,
}

/// The leading fields of every version of [`Checkpoint`], read first so that another
/// version is named as such rather than reported unreadable.
#[derive(serde::Deserialize)]
struct Header {
    magic: String,
    version: u32,
}

#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct Checkpoint {
    magic: String,
    version: u32,
    /// The scene as TOML (its tagged enums are not postcard-friendly).
    scene: String,
    sim: SimState,
    progress: Progress,
}

struct Logs {
    dp: CsvLog,
    diag: CsvLog,
}

impl Logs {
    fn flush(&mut self) -> Result<(), SimError> {
        self.dp.flush()?;
        self.diag.flush()
    }
}

/// Fluid steps per interval of `every` seconds (0: never).
fn every_steps(every: f64, dt: f64) -> u64 {
    if every > 0.0 {
        ((every / dt).round() as u64).max(1)
    } else {
        u64::MAX
    }
}

/// Runs `scene` from the `packed` bed to `scene.time.t_end`. With `out`, writes
/// `pressure_drop.csv` (`t,dp`, every fluid step), `diagnostics.csv`
/// (`t,dp,bed_height,kinetic_energy,mass_residual`), ParaView snapshots (`vtk/`,
/// `particles.pvd`, `gas.pvd`), checkpoints (`checkpoint.bin`), `final_particles.csv`
/// and `summary.json` there; rows are flushed whole as the run goes and on an error.
/// `progress` sees every step.
pub fn run_scene(
    scene: &Scene,
    packed: Particles,
    out: Option<&Path>,
    par: Par,
    progress: impl FnMut(&Diagnostics, &Simulation),
) -> Result<Summary, SimError> {
    let mut initial_height =
        vec![f64::NAN; packed.id.iter().map(|&i| i as usize + 1).max().unwrap_or(0)];
    for (i, &id) in packed.id.iter().enumerate() {
        initial_height[id as usize] = packed.pos[i][1];
    }
    let sim = Simulation::try_new(scene, packed, par)?;
    let logs = match out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(io_err(dir))?;
            Some(Logs {
                dp: CsvLog::create(&dir.join("pressure_drop.csv"), "t,dp")?,
                diag: CsvLog::create(
                    &dir.join("diagnostics.csv"),
                    "t,dp,bed_height,kinetic_energy,mass_residual",
                )?,
            })
        }
        None => None,
    };
    let prog = Progress {
        h0: sim.bed_height(),
        h_02: None,
        wall_before: 0.0,
        csv_len: [0, 0],
        particle_snapshots: Vec::new(),
        gas_snapshots: Vec::new(),
        initial_height,
    };
    drive(scene, sim, out, logs, prog, Vec::new(), progress)
}

/// Continues the run in `dir` from its checkpoint: the CSV files are cut back to where
/// the checkpoint was taken, and the run goes on to the scene's `t_end` (or `t_end`,
/// to extend a finished run), giving bit for bit what a run never stopped would have.
pub fn resume_run(
    dir: &Path,
    t_end: Option<f64>,
    par: Par,
    progress: impl FnMut(&Diagnostics, &Simulation),
) -> Result<Summary, SimError> {
    let path = dir.join(CHECKPOINT);
    let bytes = std::fs::read(&path).map_err(io_err(&path))?;
    let bad = |what: String| SimError::Io {
        path: path.display().to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, what),
    };
    let unreadable = |e: postcard::Error| bad(format!("not a readable checkpoint: {e}"));
    let (head, _) = postcard::take_from_bytes::<Header>(&bytes).map_err(unreadable)?;
    if head.magic != MAGIC || head.version != VERSION {
        return Err(bad(format!(
            "checkpoint format {} v{}, this build reads {MAGIC} v{VERSION}",
            head.magic, head.version
        )));
    }
    let ck: Checkpoint = postcard::from_bytes(&bytes).map_err(unreadable)?;
    let mut scene = Scene::from_toml(&ck.scene)?;
    if let Some(t) = t_end {
        scene.time.t_end = t;
        scene.validate()?;
    }
    let sim = Simulation::restore(&scene, ck.sim, par)?;
    let logs = Logs {
        dp: CsvLog::resume(&dir.join("pressure_drop.csv"), ck.progress.csv_len[0])?,
        diag: CsvLog::resume(&dir.join("diagnostics.csv"), ck.progress.csv_len[1])?,
    };
    let dp = read_pressure_drop(&dir.join("pressure_drop.csv"))?;
    if dp.len() as u64 != sim.steps() {
        return Err(bad(format!(
            "pressure_drop.csv holds {} rows at the checkpoint's step {}",
            dp.len(),
            sim.steps()
        )));
    }
    std::fs::remove_file(dir.join("summary.json")).ok();
    drive(
        &scene,
        sim,
        Some(dir),
        Some(logs),
        ck.progress,
        dp,
        progress,
    )
}

fn snapshot(dir: &Path, sim: &Simulation, prog: &mut Progress) -> Result<(), SimError> {
    let vtk = dir.join("vtk");
    std::fs::create_dir_all(&vtk).map_err(io_err(&vtk))?;
    let k = sim.steps();
    let (pf, gf) = (
        format!("vtk/particles_{k:09}.vtp"),
        format!("vtk/gas_{k:09}.vti"),
    );
    write_particles_vtp(
        &dir.join(&pf),
        sim.world().particles(),
        &prog.initial_height,
    )?;
    write_gas_vti(&dir.join(&gf), sim.gas())?;
    prog.particle_snapshots.push((sim.time(), pf));
    prog.gas_snapshots.push((sim.time(), gf));
    write_pvd(&dir.join("particles.pvd"), &prog.particle_snapshots)?;
    write_pvd(&dir.join("gas.pvd"), &prog.gas_snapshots)
}

fn checkpoint(
    dir: &Path,
    scene: &Scene,
    sim: &Simulation,
    logs: &mut Logs,
    prog: &mut Progress,
    wall: f64,
) -> Result<(), SimError> {
    logs.flush()?;
    prog.csv_len = [logs.dp.written(), logs.diag.written()];
    prog.wall_before = wall;
    let ck = Checkpoint {
        magic: MAGIC.into(),
        version: VERSION,
        scene: scene.to_toml(),
        sim: sim.state(),
        progress: prog.clone(),
    };
    let bytes = postcard::to_allocvec(&ck).expect("a checkpoint serialises");
    write_atomic(&dir.join(CHECKPOINT), bytes)
}

/// The time loop shared by fresh and resumed runs.
fn drive(
    scene: &Scene,
    mut sim: Simulation,
    out: Option<&Path>,
    mut logs: Option<Logs>,
    mut prog: Progress,
    mut dp: Vec<f64>,
    mut progress: impl FnMut(&Diagnostics, &Simulation),
) -> Result<Summary, SimError> {
    let started = Instant::now();
    let dt = scene.time.fluid_dt;
    let n_steps = (scene.time.t_end / dt).round() as u64;
    let vtk_every = every_steps(scene.output.vtk_every, dt);
    let ck_every = every_steps(scene.output.checkpoint_every, dt);
    let wall_start = prog.wall_before;
    let wall = || wall_start + started.elapsed().as_secs_f64();
    if let Some(dir) = out
        && sim.steps() == 0
        && vtk_every != u64::MAX
    {
        snapshot(dir, &sim, &mut prog)?;
    }
    let mut result = Ok(());
    for k in sim.steps() + 1..=n_steps {
        let d = match sim.step() {
            Ok(d) => d,
            Err(e) => {
                result = Err(e);
                break;
            }
        };
        dp.push(d.dp);
        if prog.h_02.is_none() && d.t >= 0.2 - 0.5 * dt {
            prog.h_02 = Some(sim.bed_height() / prog.h0 - 1.0);
        }
        if let (Some(dir), Some(l)) = (out, logs.as_mut()) {
            l.dp.row(format_args!("{:.6},{}", d.t, d.dp));
            if k % scene.output.diagnostics_every == 0 {
                l.diag.row(format_args!(
                    "{:.6},{},{},{},{:e}",
                    d.t,
                    d.dp,
                    sim.bed_height(),
                    sim.kinetic_energy(),
                    d.mass_residual
                ));
            }
            if k % scene.output.flush_every == 0 {
                l.flush()?;
            }
            if k % vtk_every == 0 {
                snapshot(dir, &sim, &mut prog)?;
            }
            if k % ck_every == 0 {
                checkpoint(dir, scene, &sim, l, &mut prog, wall())?;
            }
        }
        progress(&d, &sim);
    }
    if let Some(l) = logs.as_mut() {
        l.flush()?;
    }
    result?;
    let wall_seconds = wall();
    if let (Some(dir), Some(l)) = (out, logs.as_mut()) {
        checkpoint(dir, scene, &sim, l, &mut prog, wall_seconds)?;
    }
    let skip = (scene.time.t_startup / dt).round() as usize;
    let window = &dp[skip.min(dp.len())..];
    let (dp_mean_pa, dp_std_pa) = mean_std(window);
    let p = sim.world().particles();
    let weight: f64 = p.mass.iter().sum::<f64>() * 9.81 / (scene.bed.width * scene.bed.thickness);
    let summary = Summary {
        dp_mean_pa,
        dp_std_pa,
        frequency_hz: dominant_frequency(window, dt, 0.5, 20.0),
        t_startup: scene.time.t_startup,
        t_end: sim.time(),
        wall_seconds,
        bed_height_initial: prog.h0,
        expansion_at_0_2_s: prog.h_02,
        bed_weight_pa: weight,
        dem_substeps: sim.substeps(),
        scene: scene.clone(),
    };
    if let Some(dir) = out {
        write_particles(&dir.join("final_particles.csv"), &in_id_order(p))?;
        write_summary(&dir.join("summary.json"), &summary)?;
    }
    Ok(summary)
}

/// The prepared bed of `scene` from `beds_dir`, or prepared now and saved there as
/// `bed-<key>.csv`, keyed by [`Scene::bed_key`]: every run of that scene starts from the
/// same bed. Returns the particles and whether they were prepared now.
pub fn prepared_bed(
    scene: &Scene,
    beds_dir: &Path,
    par: Par,
) -> Result<(Particles, bool), SimError> {
    let path = beds_dir.join(format!("bed-{}.csv", scene.bed_key()));
    if path.exists() {
        return Ok((
            crate::io::read_particles(&path, scene.particles.density)?,
            false,
        ));
    }
    let bed = crate::prepare(scene, par)?;
    write_particles(&path, &bed.particles)?;
    Ok((bed.particles, true))
}
