//! What a scene will cost before it runs: steps, files, bytes and an estimate of the
//! wall time, checked against documented limits so that a typo (`t_end = 1e5`,
//! `k_n = 1e12`, `vtk_every = 1e-9`) is refused before hours or disks are spent. The
//! command line prints the estimate and refuses a scene over a limit unless `--force`.

use crate::{Scene, SimError};
use dem_contact::Dimension;

/// Cost per unit of work on one core of the project machine (2 cores, Rust 1.95,
/// measured on the seed's bed, 2026-12-14; docs/performance.md): the estimate is good
/// to a factor of about 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// DEM, planar (s per particle-step).
    pub dem_planar: f64,
    /// DEM, 3D (s per particle-step).
    pub dem_spatial: f64,
    /// Gas step (s per cell and fluid step).
    pub gas_cell: f64,
    /// Coupling (s per particle and fluid step).
    pub coupling_particle: f64,
    /// Bytes per ParaView snapshot and particle (ASCII).
    pub snapshot_particle_bytes: f64,
    /// Bytes per ParaView snapshot and gas cell.
    pub snapshot_cell_bytes: f64,
}

/// The rates measured for the seed's bed.
pub const RATES: Rates = Rates {
    dem_planar: 26e-9,
    dem_spatial: 65e-9,
    gas_cell: 0.9e-6,
    coupling_particle: 0.2e-6,
    snapshot_particle_bytes: 170.0,
    snapshot_cell_bytes: 70.0,
};

/// Limits over which a run is refused unless forced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Estimated wall time of the preparation plus the run on one core (s).
    pub wall_seconds: f64,
    /// Bytes written.
    pub output_bytes: f64,
    /// Files written.
    pub files: u64,
}

impl Limits {
    /// The first limit that `wall` seconds of wall time on one core, `bytes` written
    /// and `files` written break, said for `what` ("run", "sweep"); `None` within all.
    #[must_use]
    pub fn exceeded(&self, what: &str, wall: f64, bytes: f64, files: u64) -> Option<String> {
        if wall.is_nan() || wall > self.wall_seconds {
            return Some(format!(
                "the {what} would take about {} of wall time on one core, over the limit of {}",
                hours(wall),
                hours(self.wall_seconds)
            ));
        }
        if bytes.is_nan() || bytes > self.output_bytes {
            return Some(format!(
                "the {what} would write {:.1} GB, over the limit of {:.0} GB",
                bytes / 1e9,
                self.output_bytes / 1e9
            ));
        }
        (files > self.files).then(|| {
            format!(
                "the {what} would write {files} files, over the limit of {}",
                self.files
            )
        })
    }
}

/// The default limits: a day of wall time, 20 GB, 20 000 files.
pub const LIMITS: Limits = Limits {
    wall_seconds: 86_400.0,
    output_bytes: 20e9,
    files: 20_000,
};

/// The work and output of a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Fluid steps of the run.
    pub fluid_steps: u64,
    /// DEM sub-steps per fluid step.
    pub dem_substeps: u64,
    /// Particles.
    pub particles: u64,
    /// Gas cells.
    pub cells: u64,
    /// DEM particle-steps of the preparation (at most `preparation.t_max`).
    pub preparation_particle_steps: f64,
    /// DEM particle-steps of the run.
    pub run_particle_steps: f64,
    /// ParaView snapshots (each a particle and a gas file).
    pub snapshots: u64,
    /// Bytes written (CSV, snapshots, one checkpoint).
    pub output_bytes: f64,
    /// Files written.
    pub files: u64,
    /// Estimated wall time of the preparation (s, one core, at most).
    pub preparation_seconds: f64,
    /// Estimated wall time of the run (s, one core).
    pub run_seconds: f64,
}

impl Scene {
    /// The estimated work, output and wall time of this scene (preparation included,
    /// as if no prepared bed existed).
    #[must_use]
    pub fn cost(&self) -> Estimate {
        let r = RATES;
        let particles = self.particle_count();
        let cells = self.gas_cells();
        let dt = self.time.fluid_dt;
        let fluid_steps = (self.time.t_end / dt).round() as u64;
        let dt_dem = self.dem_dt_target();
        let dem_substeps = (dt / dt_dem).ceil().max(1.0) as u64;
        let n = particles as f64;
        let per_dem = match self.dem.dimension {
            Dimension::Planar => r.dem_planar,
            Dimension::Spatial => r.dem_spatial,
        };
        let preparation_particle_steps = n * self.preparation.t_max / (dt / dem_substeps as f64);
        let run_particle_steps = n * fluid_steps as f64 * dem_substeps as f64;
        let snapshots = if self.output.vtk_every > 0.0 {
            (self.time.t_end / self.output.vtk_every).floor() as u64 + 1
        } else {
            0
        };
        let snapshot_bytes = n * r.snapshot_particle_bytes + cells as f64 * r.snapshot_cell_bytes;
        let csv =
            fluid_steps as f64 * 24.0 + (fluid_steps / self.output.diagnostics_every) as f64 * 90.0;
        let checkpoint = n * 700.0 + cells as f64 * 60.0;
        Estimate {
            fluid_steps,
            dem_substeps,
            particles,
            cells,
            preparation_particle_steps,
            run_particle_steps,
            snapshots,
            output_bytes: csv + snapshots as f64 * snapshot_bytes + checkpoint,
            files: 2 * snapshots + 10,
            preparation_seconds: preparation_particle_steps * per_dem,
            run_seconds: run_particle_steps * per_dem
                + fluid_steps as f64 * (cells as f64 * r.gas_cell + n * r.coupling_particle),
        }
    }

    /// The DEM step target `t_c / steps_per_collision` (s), `t_c` the shortest binary
    /// collision time at 10 m/s (for Hertz–Mindlin, which depends on the speed) over the
    /// pairs of species, each with its own law (`[[contact.pairs]]`), of the lightest
    /// particle of each species, and of those particles against a wall.
    pub(crate) fn dem_dt_target(&self) -> f64 {
        let Ok(species) = self.species() else {
            return f64::NAN;
        };
        let smallest: Vec<(f64, f64)> = species
            .iter()
            .map(|s| {
                let r = 0.5 * s.d_min();
                (s.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3), r)
            })
            .collect();
        let mut t_c = f64::INFINITY;
        for (a, &(m, r)) in smallest.iter().enumerate() {
            for (b, &(mb, rb)) in smallest.iter().enumerate().skip(a) {
                let Some(model) = self.pair_law(a, b).ok().and_then(|l| l.prepare().ok()) else {
                    return f64::NAN;
                };
                t_c = t_c.min(if a == b {
                    model
                        .collision_time(0.5 * m, 0.5 * r, 10.0)
                        .min(model.collision_time(m, r, 10.0))
                } else {
                    model.collision_time(m * mb / (m + mb), r * rb / (r + rb), 10.0)
                });
            }
        }
        t_c / self.dem.steps_per_collision
    }
}

/// A wall time for the user: seconds, minutes or hours.
pub(crate) fn hours(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

impl Estimate {
    /// One line for the user of a preparation alone (`fluidbed prepare`): particles and
    /// the preparation's wall time; no fluid steps, snapshots or output.
    #[must_use]
    pub fn describe_preparation(&self) -> String {
        format!(
            "estimate: preparing {} particles with {} DEM sub-steps per fluid step: at most {} of wall time on one core",
            self.particles,
            self.dem_substeps,
            hours(self.preparation_seconds),
        )
    }

    /// One line for the user: steps, wall time, output.
    #[must_use]
    pub fn describe(&self) -> String {
        format!(
            "estimate: {} fluid steps x {} DEM sub-steps x {} particles on {} cells: about {} of wall time on one core (preparation at most {} more), {} snapshots, {:.2} GB written",
            self.fluid_steps,
            self.dem_substeps,
            self.particles,
            self.cells,
            hours(self.run_seconds),
            hours(self.preparation_seconds),
            self.snapshots,
            self.output_bytes / 1e9
        )
    }

    /// Refuses an estimate over `limits`, saying which limit, by how much, and what to
    /// change.
    pub fn check(&self, limits: &Limits) -> Result<(), SimError> {
        let wall = self.preparation_seconds + self.run_seconds;
        match limits.exceeded("run", wall, self.output_bytes, self.files) {
            None => Ok(()),
            Some(what) => Err(SimError::TooCostly(format!(
                "{what}; {}. Shorten time.t_end, raise time.fluid_dt or output intervals, soften contact.k_n or lower dem.steps_per_collision, or pass --force to run it anyway",
                self.describe()
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seed_bed_is_within_the_limits_and_typos_are_not() {
        let s = Scene::default();
        let e = s.cost();
        assert_eq!(
            (e.fluid_steps, e.dem_substeps, e.particles),
            (300_000, 4, 2400)
        );
        e.check(&LIMITS).unwrap();
        // 1e5 s of bed time: hundreds of days.
        let mut t = s.clone();
        t.time.t_end = 1e5;
        let msg = t.cost().check(&LIMITS).unwrap_err().to_string();
        assert!(
            msg.contains("wall time") && msg.contains("--force"),
            "{msg}"
        );
        // A stiff spring: a thousand times more DEM steps.
        let mut k = s.clone();
        if let dem_contact::ContactLaw::Linear(l) = &mut k.contact.law {
            l.k_n = 1e12;
        }
        assert!(k.cost().check(&LIMITS).is_err());
        // Snapshots every fluid step of 3 s.
        let mut v = s.clone();
        v.output.vtk_every = 1e-5;
        let msg = v.cost().check(&LIMITS).unwrap_err().to_string();
        assert!(msg.contains("GB") || msg.contains("files"), "{msg}");
    }
}
