//! A fluidized-bed scene and its coupled time loop (the seed's §2.4, §3.1, §3.4).
//!
//! ```no_run
//! use bed_sim::{Scene, Simulation, prepare};
//! let scene = Scene::default();                       // the seed's Tsuji bed
//! let bed = prepare(&scene, dem_contact::Par::Seq)?;  // §3.1: settle with no gas
//! let mut sim = Simulation::try_new(&scene, bed.particles, dem_contact::Par::Seq)?;
//! for _ in 0..1000 {
//!     let d = sim.step()?;
//!     println!("{} {}", d.t, d.dp);
//! }
//! # Ok::<(), bed_sim::SimError>(())
//! ```

pub mod analysis;
pub mod io;
mod run;
mod scene;
mod sim;
pub mod vtk;

pub use run::{CHECKPOINT, prepared_bed, resume_run, run_scene};
pub use scene::{
    BedSpec, DemSpec, GasSpec, GridSpec, PRESETS, ParticleSpec, PreparationSpec, Scene, SceneError,
    TimeSpec,
};
pub use sim::{Diagnostics, PreparedBed, SimState, Simulation, in_id_order, prepare};

/// Errors of a simulation, with the context a user needs.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The DEM refused a setting or blew up.
    #[error("particles: {0}")]
    Dem(#[from] dem_contact::DemError),
    /// The gas solver refused a setting or blew up.
    #[error("gas: {0}")]
    Gas(#[from] fv_gas::GasError),
    /// The coupling refused a setting.
    #[error("coupling: {0}")]
    Coupling(#[from] coupling::CouplingError),
    /// An error inside the time loop, with when it happened.
    #[error("at fluid step {step} (t = {t:.6} s): {source}")]
    Step {
        /// Fluid step.
        step: u64,
        /// Bed time (s).
        t: f64,
        /// The error.
        source: Box<SimError>,
    },
    /// A state turned non-finite.
    #[error("non-finite {what} at fluid step {step} (t = {t:.6} s); likely cause: {cause}")]
    NonFinite {
        /// Fluid step.
        step: u64,
        /// Bed time (s).
        t: f64,
        /// What, and where.
        what: String,
        /// The likely cause.
        cause: &'static str,
    },
    /// Reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

impl SimError {
    fn at(step: u64, t: f64, e: SimError) -> Self {
        SimError::Step {
            step,
            t,
            source: Box::new(e),
        }
    }
}
