//! Drag of one particle in a polydisperse cell: the monodisperse correlation at the
//! cell's Sauter mean diameter, shared among the sizes as van der Hoef, Beetstra &
//! Kuipers found for bidisperse arrays. docs/drag-correlations.md ("Polydisperse
//! cells") gives the derivation and the choice about the published cubic term.

use crate::{DragCorrelation, DragModel, DragState, Formulation};
use std::f64::consts::PI;

impl DragModel {
    /// Whether the model takes the cell's Sauter mean diameter `<d>` (its `Re` and
    /// `beta`) and the size factor [`Formulation::polydisperse_factor`] in a
    /// polydisperse cell, when the coupling asks for it.
    ///
    /// * `beetstra`: the polydisperse form is the paper's own (Beetstra, van der Hoef &
    ///   Kuipers 2007, after van der Hoef et al. 2005 for Stokes flow).
    /// * `tenneti` and `gidaspow-blend`: their papers (Tenneti et al. 2011; the seed's
    ///   eq. 9) are monodisperse and give no polydisperse form; they take the same
    ///   correction, as MFIX's polydisperse-correction-factor variants (`*_PCF`, e.g.
    ///   `GIDASPOW_BLEND_PCF`) do for monodisperse laws.
    /// * the others (`gidaspow`, `di-felice`, `ehkl`, `ergun`, `wen-yu`) keep the
    ///   particle's own diameter: the seed's three models stay as the seed ran them.
    #[must_use]
    pub fn uses_mean_diameter(self) -> bool {
        matches!(
            self,
            DragModel::Beetstra | DragModel::Tenneti | DragModel::GidaspowBlend
        )
    }
}

impl Formulation {
    /// The size factor `g` of a particle of diameter `d_i = y <d>` in a cell of Sauter
    /// mean diameter `<d>` and porosity `eps_g`: its force coefficient is
    /// `V_i (beta/eps_p)(<d>) g` in the seed convention, before
    /// [`Formulation::from_seed`], with `V_i = π d_i³/6` its own volume and
    /// `(beta/eps_p)(<d>)` the monodisperse value at `d_p = <d>` (so `Re` is `<d>`'s).
    ///
    /// Beetstra et al. (2007) write the force on particle `i`, normalised by its own
    /// Stokes drag at the superficial slip, as `F_i = (eps_g y + eps_p y² + 0.064 eps_g y³)
    /// F(eps_p, Re_<d>)`. The code keeps `eps_g y + eps_p y²` and drops the cubic term
    /// (docs/drag-correlations.md says why): then
    ///
    /// * [`Formulation::Seed`] (total fluid force, the paper's form): `g = (eps_g y +
    ///   eps_p y²)/y² = eps_p + eps_g / y`;
    /// * [`Formulation::PressureGradient`] (drag alone; `−V_i ∇p` apart): the drag is
    ///   `y F` per own Stokes drag, the factor MFIX applies in its model A after the
    ///   paper's erratum, so `g = y/y² = 1/y` (and `from_seed` then gives `eps_g` times
    ///   it).
    ///
    /// Both give 1 at `y = 1` up to the round-off of `eps_p + eps_g`, and the cell's
    /// total is the monodisperse one at `<d>` (see
    /// [`polydisperse_force_coefficient`]).
    #[inline]
    #[must_use]
    pub fn polydisperse_factor(self, y: f64, eps_g: f64) -> f64 {
        match self {
            Formulation::Seed => (1.0 - eps_g) + eps_g / y,
            Formulation::PressureGradient => 1.0 / y,
        }
    }
}

/// The seed-convention force coefficient `K_i = V_i (beta/eps_p)(<d>) g` (N s/m) of a
/// particle of diameter `d_i` (m) in a cell whose state `mean` carries the cell's
/// Sauter mean diameter as `mean.d_p`, with `g` the [`Formulation::Seed`] size factor.
/// Summed over the particles of a cell, `Σ n_i K_i` equals `beta(<d>)`: the drag of
/// the cell is that of a monodisperse bed of its Sauter mean diameter, as
/// Carman–Kozeny's specific-surface mean and van der Hoef et al. (2005) have it.
#[inline]
#[must_use]
pub fn polydisperse_force_coefficient(
    model: &impl DragCorrelation,
    mean: &DragState,
    d_i: f64,
) -> f64 {
    let y = d_i / mean.d_p;
    PI * d_i * d_i * d_i / 6.0
        * model.beta_per_solid_fraction(mean)
        * Formulation::Seed.polydisperse_factor(y, mean.eps_g)
}
