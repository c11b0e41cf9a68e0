//! Running a scene to its end with output files.

use crate::analysis::{dominant_frequency, mean_std};
use crate::io::{CsvLog, Summary, write_particles, write_summary};
use crate::{Diagnostics, Scene, SimError, Simulation, in_id_order};
use dem_contact::{Par, Particles};
use std::path::Path;
use std::time::Instant;

/// Runs `scene` from the `packed` bed to `scene.time.t_end`. With `out`, writes
/// `pressure_drop.csv` (`t,dp`, every fluid step), `diagnostics.csv`
/// (`t,dp,bed_height,kinetic_energy,mass_residual`), `final_particles.csv` and
/// `summary.json` there; rows are flushed whole as the run goes and on an error.
/// `progress` sees every step.
pub fn run_scene(
    scene: &Scene,
    packed: Particles,
    out: Option<&Path>,
    par: Par,
    mut progress: impl FnMut(&Diagnostics, &Simulation),
) -> Result<Summary, SimError> {
    let mut sim = Simulation::try_new(scene, packed, par)?;
    let mut logs = match out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|source| SimError::Io {
                path: dir.display().to_string(),
                source,
            })?;
            Some((
                CsvLog::create(&dir.join("pressure_drop.csv"), "t,dp")?,
                CsvLog::create(
                    &dir.join("diagnostics.csv"),
                    "t,dp,bed_height,kinetic_energy,mass_residual",
                )?,
            ))
        }
        None => None,
    };
    let h0 = sim.bed_height();
    let mut h_02 = None;
    let mut dp = Vec::new();
    let started = Instant::now();
    let n_steps = (scene.time.t_end / scene.time.fluid_dt).round() as u64;
    let mut result = Ok(());
    for k in 1..=n_steps {
        let d = match sim.step() {
            Ok(d) => d,
            Err(e) => {
                result = Err(e);
                break;
            }
        };
        dp.push(d.dp);
        if h_02.is_none() && d.t >= 0.2 - 0.5 * scene.time.fluid_dt {
            h_02 = Some(sim.bed_height() / h0 - 1.0);
        }
        if let Some((p, diag)) = logs.as_mut() {
            p.row(format_args!("{:.6},{}", d.t, d.dp));
            if k % scene.output.diagnostics_every == 0 {
                diag.row(format_args!(
                    "{:.6},{},{},{},{:e}",
                    d.t,
                    d.dp,
                    sim.bed_height(),
                    sim.kinetic_energy(),
                    d.mass_residual
                ));
            }
            if k % scene.output.flush_every == 0 {
                p.flush()?;
                diag.flush()?;
            }
        }
        progress(&d, &sim);
    }
    if let Some((p, diag)) = logs.as_mut() {
        p.flush()?;
        diag.flush()?;
    }
    result?;
    let wall_seconds = started.elapsed().as_secs_f64();
    let skip = (scene.time.t_startup / scene.time.fluid_dt).round() as usize;
    let window = &dp[skip.min(dp.len())..];
    let (dp_mean_pa, dp_std_pa) = mean_std(window);
    let p = sim.world().particles();
    let weight: f64 = p.mass.iter().sum::<f64>() * 9.81 / (scene.bed.width * scene.bed.thickness);
    let summary = Summary {
        dp_mean_pa,
        dp_std_pa,
        frequency_hz: dominant_frequency(window, scene.time.fluid_dt, 0.5, 20.0),
        t_startup: scene.time.t_startup,
        t_end: sim.time(),
        wall_seconds,
        bed_height_initial: h0,
        expansion_at_0_2_s: h_02,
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
