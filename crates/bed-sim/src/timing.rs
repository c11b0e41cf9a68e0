//! The cost of a scene's step, timed apart from its run: a [`Timer`] holds a simulation
//! past its start (a prepared bed after a warm-up, or a run's checkpoint) and times the
//! fluid steps of short stretches of bed time, nothing written. A run's own
//! `wall_seconds` depends on what else the machine ran during its hours; timing every
//! setting of a comparison this way, one after another in one sitting, gives wall times
//! that compare (`fluidbed trade --time`).

use crate::{PackedBed, Par, Scene, SimError, Simulation, checkpoint, layout::CHECKPOINT};
use std::path::Path;
use std::time::Instant;

/// Longest stretch of bed time one timing, or one warm-up, may cover (s).
pub const MAX_TIMED_BED_SECONDS: f64 = 10.0;

/// What one timing measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTiming {
    /// Fluid steps timed.
    pub steps: u64,
    /// Bed time they covered (s).
    pub bed_seconds: f64,
    /// Wall time they took (s).
    pub wall_seconds: f64,
}

impl StepTiming {
    /// Wall seconds per second of bed time.
    #[must_use]
    pub fn wall_per_bed_second(&self) -> f64 {
        self.wall_seconds / self.bed_seconds
    }
}

/// A simulation kept for timing its steps.
#[derive(Debug)]
pub struct Timer {
    sim: Simulation,
}

impl Timer {
    /// `scene` started from `bed` and run, untimed, over `warm_up` seconds of bed time
    /// (0 to [`MAX_TIMED_BED_SECONDS`]), so that the timed steps see the fluidized bed
    /// rather than the jet's first steps.
    pub fn from_prepared_bed(
        scene: &Scene,
        bed: PackedBed,
        warm_up: f64,
        par: Par,
    ) -> Result<Self, SimError> {
        check_bed_seconds("timing warm-up", warm_up, true)?;
        let (sim, _) = bed.into_simulation(scene, par)?;
        let mut timer = Self { sim };
        timer.advance(warm_up)?;
        Ok(timer)
    }

    /// The run in `dir` restored from its `checkpoint.bin` (which this build must read).
    pub fn from_checkpoint(dir: &Path, par: Par) -> Result<Self, SimError> {
        let body = checkpoint::read(&dir.join(CHECKPOINT))?;
        let scene = Scene::from_toml(&body.scene)?;
        Ok(Self {
            sim: Simulation::restore(&scene, body.sim, par)?,
        })
    }

    /// The simulation as it stands.
    #[must_use]
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Times the fluid steps that cover `bed_seconds` of bed time (at least one step;
    /// more than 0, at most [`MAX_TIMED_BED_SECONDS`]). A step's error is returned as a
    /// run would return it.
    pub fn time(&mut self, bed_seconds: f64) -> Result<StepTiming, SimError> {
        check_bed_seconds("timing bed seconds", bed_seconds, false)?;
        let clock = Instant::now();
        let steps = self.advance(bed_seconds)?;
        let wall_seconds = clock.elapsed().as_secs_f64();
        Ok(StepTiming {
            steps,
            bed_seconds: steps as f64 * self.sim.scene().time.fluid_dt,
            wall_seconds,
        })
    }

    /// Runs the fluid steps of `bed_seconds` (at least one when it is positive).
    fn advance(&mut self, bed_seconds: f64) -> Result<u64, SimError> {
        let dt = self.sim.scene().time.fluid_dt;
        let steps = if bed_seconds > 0.0 {
            ((bed_seconds / dt).round() as u64).max(1)
        } else {
            0
        };
        for _ in 0..steps {
            self.sim.step()?;
        }
        Ok(steps)
    }
}

fn check_bed_seconds(key: &'static str, t: f64, zero_allowed: bool) -> Result<(), SimError> {
    let low_ok = if zero_allowed { t >= 0.0 } else { t > 0.0 };
    if low_ok && t <= MAX_TIMED_BED_SECONDS {
        return Ok(());
    }
    let low = if zero_allowed {
        "from 0"
    } else {
        "more than 0"
    };
    Err(SimError::Scene(crate::SceneError::Range {
        key,
        value: t.to_string(),
        allowed: format!("{low} to {MAX_TIMED_BED_SECONDS} s of bed time"),
    }))
}
