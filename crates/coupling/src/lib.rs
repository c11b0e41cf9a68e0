//! CFD–DEM coupling: the only crate that knows both phases.
//!
//! Will hold: porosity per cell (seed eq. 6 and a volume-exact option), the gas velocity
//! at a particle, the per-particle fluid force (eq. 8) from any drag correlation, and the
//! per-cell momentum exchange S_p (eq. 7) handed to the gas solver.
