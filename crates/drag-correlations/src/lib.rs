//! Gas–particle drag correlations for Eulerian–Lagrangian (CFD–DEM) simulation.
//!
//! Every model returns the inter-phase momentum transfer coefficient `beta`
//! (kg m⁻³ s⁻¹) **in the convention of the seed paper** (Ku et al., *Influence of drag
//! force correlations on periodic fluidization behavior in Eulerian–Lagrangian
//! simulation of a bubbling fluidized bed*, Table 1): the gas momentum equation carries
//! `−∇p` and the particle feels the total fluid force of the seed's eq. 8,
//!
//! ```text
//! f_i = V_i · beta / eps_p · (u_g − v_i)            (seed eq. 8)
//! ```
//!
//! with no separate pressure-gradient force. In this convention `beta` is the "usual"
//! coefficient (used with `−eps_g ∇p` and a separate `−V_i ∇p` on the particle) divided
//! by `eps_g`; [`Formulation`] converts between the two.
//!
//! The models (select by name, see [`DragModel`]):
//!
//! | name | source | continuous |
//! |---|---|---|
//! | `gidaspow` | Gidaspow (1994) as in the seed's Table 1 | no: jump at eps_g = 0.8 |
//! | `gidaspow-blend` | the seed's eq. 9 (Leboreiro et al. 2008 linear blend) | in eps_g yes |
//! | `di-felice` | Di Felice (1994) | yes |
//! | `ehkl` | Benyahia, Syamlal & O'Brien (2006) extended Hill–Koch–Ladd | no: jump at eps_p = 0.01 |
//! | `ergun` | Ergun (1952) | yes |
//! | `wen-yu` | Wen & Yu (1966) | yes in eps_g |
//! | `beetstra` | Beetstra, van der Hoef & Kuipers (2007) | yes |
//! | `tenneti` | Tenneti, Garg & Subramaniam (2011) | yes |
//!
//! The Wen–Yu drag coefficient (used by `gidaspow`, `gidaspow-blend` and `wen-yu`)
//! switches from Schiller–Naumann to the Newton value 0.44 at `Re_p = 1000`, where the
//! published formula jumps by 0.39 % (0.4383 → 0.44).
//!
//! In a polydisperse cell, [`DragModel::uses_mean_diameter`] says which models take the
//! cell's Sauter mean diameter, and [`Formulation::polydisperse_factor`] how the
//! monodisperse coefficient at that diameter is shared among the sizes (Beetstra, van
//! der Hoef & Kuipers 2007); [`polydisperse_force_coefficient`] is the per-particle
//! result.
//!
//! Evaluations are pure functions of a [`DragState`]: no allocation, no global state,
//! safe to call from a rayon loop. Each model also gives `beta / eps_p` directly
//! ([`DragCorrelation::beta_per_solid_fraction`]), which stays finite in the
//! single-particle limit `eps_p → 0` where `beta → 0`.
//!
//! ```
//! use drag_correlations::{DragCorrelation, DragModel, DragState};
//! let s = DragState::try_new(0.6, 1.0, 4e-3, 1.205, 1.8e-5)?;
//! let beta = DragModel::Gidaspow.beta(&s);
//! let force = DragModel::Gidaspow.force_coefficient(&s) * s.slip; // N, eq. 8
//! assert!(beta > 0.0 && force > 0.0);
//! # Ok::<(), drag_correlations::DragStateError>(())
//! ```
//!
//! How to add a drag correlation: write a unit struct in `models.rs` implementing
//! [`DragCorrelation`] (`beta_per_solid_fraction`, with the source and equation in its
//! doc comment, in the seed's convention), add a [`DragModel`] variant with its
//! kebab-case name, list it in `DragModel::ALL` and in the enum's two `match`es
//! (dispatch and name), and re-export it here; the property tests in `tests/` iterate
//! `ALL` (finite, positive, continuity where claimed), so add its expected values to
//! `tests/values.rs` from the paper. docs/drag-correlations.md has each model as
//! implemented.

mod models;
mod polydisperse;
mod state;

pub use models::{
    Beetstra, DiFelice, DragModel, Ehkl, Ergun, Gidaspow, GidaspowBlend, Tenneti,
    UnknownModelError, WenYu,
};
pub use polydisperse::polydisperse_force_coefficient;
pub use state::{DragState, DragStateError};

/// A drag correlation: the inter-phase momentum transfer coefficient `beta` as a function
/// of the local state, in the seed paper's convention (see the crate documentation).
pub trait DragCorrelation {
    /// `beta / eps_p` in kg m⁻³ s⁻¹, finite for `eps_p → 0`.
    ///
    /// This is the primitive every model implements: `beta` itself vanishes in the
    /// single-particle limit while the force on the particle does not.
    fn beta_per_solid_fraction(&self, s: &DragState) -> f64;

    /// The inter-phase momentum transfer coefficient `beta` (kg m⁻³ s⁻¹), seed Table 1.
    #[inline]
    fn beta(&self, s: &DragState) -> f64 {
        s.eps_p() * self.beta_per_solid_fraction(s)
    }

    /// The per-particle force coefficient `V_p · beta / eps_p` (N s m⁻¹): the fluid
    /// force on one particle is this times `u_g − v_p` (seed eq. 8). With
    /// `V_p = π d_p³ / 6`. Finite at `eps_g = 1` (an isolated particle).
    #[inline]
    fn force_coefficient(&self, s: &DragState) -> f64 {
        s.particle_volume() * self.beta_per_solid_fraction(s)
    }

    /// The model's name as used in scene files and on the command line.
    fn name(&self) -> &'static str;
}

/// Which gas momentum equation (and particle force) `beta` is written for.
///
/// * [`Formulation::Seed`]: the seed's eqs. 4 and 8. Gas: `−∇p`; particle: the total
///   fluid force `V beta/eps_p (u_g − v)` only. This is what every model here returns.
/// * [`Formulation::PressureGradient`]: the common "model B/A" form of Kafui et al.
///   (2002), used by MFIX-DEM and CFDEMcoupling: gas `−eps_g ∇p`, particle
///   `−V ∇p + V beta'/eps_p (u_g − v)` with `beta' = eps_g · beta`.
///
/// For a homogeneous suspension both give the same total force on a particle, since the
/// mean pressure gradient then equals the drag per unit volume divided by `eps_g`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Formulation {
    /// Seed eq. 4 with `−∇p`, eq. 8 as the total fluid force (the default).
    #[default]
    Seed,
    /// Gas with `−eps_g ∇p`, particles with `−V ∇p` plus drag with `beta' = eps_g beta`.
    PressureGradient,
}

impl Formulation {
    /// Converts a seed-convention `beta` (or `beta/eps_p`) to this formulation's.
    #[inline]
    #[must_use]
    pub fn from_seed(self, beta_seed: f64, eps_g: f64) -> f64 {
        match self {
            Formulation::Seed => beta_seed,
            Formulation::PressureGradient => beta_seed * eps_g,
        }
    }
}
