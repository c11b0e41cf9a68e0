//! What a fluidized-bed run is: the scene, the bed's preparation and measures, the
//! coupled CFD–DEM time loop (the seed's §2.4, §3.1, §3.4), the run folder with its
//! outputs, checkpoints and resumes, the cost of a run, and the statistics of its
//! pressure drop. "The seed" is the paper this workspace reproduces (Ku et al.,
//! "Influence of drag force correlations on periodic fluidization behavior in
//! Eulerian-Lagrangian simulation of a bubbling fluidized bed"); `Scene::default()` is
//! its bed (Tables 2–3).
//!
//! Main types and functions:
//! - [`Scene`] (TOML, validated by tables of key/value/range rows), [`Scene::set`] for
//!   any dotted key, [`Overrides`], [`Scene::cost`] with [`cost::LIMITS`];
//! - [`prepare`] / [`prepared_bed`] / [`bed_from_file`] give a [`PackedBed`];
//!   [`bed::measure`] its height and porosity;
//! - [`Simulation`]: one coupled step at a time, [`SimState`] for checkpoints;
//! - [`run_scene`] / [`resume_run`]: a whole run into a folder ([`layout`] lists its
//!   files), resumable bit for bit;
//! - [`analysis`]: mean, standard deviation and the dominant frequency (or why there is
//!   none) of Δp;
//! - [`sweep`]: a grid of key values times replicas (lattice seeds), each case a run in
//!   its own folder; [`ensemble`]: means over replicas with 95 % intervals (Student's t)
//!   and Welch's test of a difference.
//!
//! It re-exports what its API takes and returns ([`Par`], [`Particles`],
//! [`ContactLaw`], [`DragModel`], [`Inlet`], …), so a program running scenes needs
//! bed-sim alone.
//!
//! ```no_run
//! use bed_sim::{Par, Scene, Simulation, prepare};
//! let scene = Scene::default();               // the seed's Tsuji bed
//! let bed = prepare(&scene, Par::Seq)?;       // §3.1: settle with no gas
//! let mut sim = Simulation::try_new(&scene, bed.particles, Par::Seq)?;
//! for _ in 0..1000 {
//!     let d = sim.step()?;
//!     println!("{} {}", d.t, d.dp);
//! }
//! # Ok::<(), bed_sim::SimError>(())
//! ```
//!
//! How to add an output: write it from `run.rs` (the `drive` loop, or at the end)
//! through `io::write_atomic` or a `CsvLog`; add its file name to
//! [`layout::RUN_FILES`]; if a resumed run must continue it, record what it holds in the
//! checkpoint's progress (and bump the checkpoint version) and check it in
//! [`resume_run`] before anything is changed; give its interval an `[output]` key with a
//! validation row; test it in `tests/cli.rs` from a real run. docs/bed-sim.md has the
//! details.

pub mod analysis;
mod averages;
pub mod bed;
mod checkpoint;
mod contact;
pub mod cost;
pub mod defluidization;
pub mod ensemble;
mod fill;
mod inlet;
pub mod io;
mod keys;
pub mod layout;
pub mod ledger;
pub mod mixing;
mod overrides;
mod preset;
mod run;
mod scene;
mod sim;
mod species;
mod species_log;
mod stability;
pub mod sweep;
pub mod timing;
pub mod umf;
mod validate;
pub mod vtk;

pub use averages::{FieldAverages, FieldMeans};
pub use contact::{ContactPair, ContactSpec};
pub use coupling::{
    CouplingError, CouplingSettings, Formulation, Interpolation, PolydisperseDrag, PorosityScheme,
};
pub use dem_contact::{ContactLaw, DemError, Dimension, Integrator, Par, Particles, World};
pub use drag_correlations::DragModel;
pub use fill::{
    DEFAULT_MAX_ATTEMPTS, InitialFill, InsertSpec, RANDOM_FILL_LIMIT_3D, RANDOM_FILL_LIMIT_PLANAR,
    Region,
};
pub use fv_gas::{Convection, DensityModel, GasError, GasSolver, Grid, Inlet, PressureForm};
pub use inlet::{
    InletSpec, InletVelocity, Schedule, ScheduleInterpolation, SchedulePoint, VelocityProfile,
};
pub use layout::CHECKPOINT;
pub use overrides::Overrides;
pub use preset::PRESETS;
pub use run::{PackedBed, bed_from_file, prepared_bed, resume_run, run_scene};
pub use scene::{
    BedSpec, DEFAULT_GRAVITY, DemSpec, DragUpdate, GasDensityModel, GasSpec, GridSpec, OutputSpec,
    ParticleSpec, PreparationSpec, Probe, SCENE_FORMAT, Scene, SceneError, TimeSpec,
};
pub use sim::{Diagnostics, PhaseSeconds, PreparedBed, SimState, Simulation, in_id_order, prepare};
pub use species::{SizeClass, SizeDistribution, Species, SpeciesSpec};
pub use stability::MAX_FLUID_DT_OVER_TAU_P;
pub use validate::{
    MAX_CELLS, MAX_INLET_VELOCITY, MAX_INLETS, MAX_PARTICLES, MAX_SCHEDULE_POINTS, MAX_SPECIES,
};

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
    /// A state turned non-finite or impossible (a particle outside the bed).
    #[error("{what} at fluid step {step} (t = {t:.6} s); likely cause: {cause}")]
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
    /// A run folder that cannot be used as asked (it holds another run, its files do
    /// not belong to its checkpoint, it is a file).
    #[error("{path}: {why}")]
    RunFolder {
        /// The folder or file.
        path: String,
        /// What is wrong, and what to do.
        why: String,
    },
    /// The estimated cost of a run is over a limit (see [`cost`]).
    #[error("{0}")]
    TooCostly(String),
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
