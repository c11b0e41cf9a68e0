//! A fluidized-bed scene and its coupled time loop (seed §2.4, §3.1).
//!
//! Will hold: the `Scene` (serde, TOML), the loop of porosity and drag, one gas step and
//! DEM sub-steps, bed preparation, diagnostics (pressure drop, bed height) and analysis
//! (mean, standard deviation and dominant frequency of the pressure drop).
