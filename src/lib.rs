//! fluidbed: Eulerian–Lagrangian (CFD–DEM) simulation of gas–solid fluidized beds.
//!
//! This facade re-exports the workspace's crates, each usable on its own:
//!
//! * [`drag`]: gas–particle drag correlations (`drag-correlations`);
//! * [`dem`]: soft-sphere DEM (`dem-contact`);
//! * [`gas`]: the volume-averaged finite-volume gas solver (`fv-gas`);
//! * [`coupling`]: porosity, drag forces and momentum exchange between the two;
//! * [`sim`]: scenes and the coupled time loop (`bed-sim`).

pub use bed_sim as sim;
pub use coupling;
pub use dem_contact as dem;
pub use drag_correlations as drag;
pub use fv_gas as gas;

/// The README's snippets, compiled and run as doctests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
