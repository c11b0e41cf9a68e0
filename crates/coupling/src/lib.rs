//! CFD–DEM coupling: the only crate that knows both phases (the seed's §2.2–2.4).
//!
//! - Porosity per cell (eq. 6): `eps_g = 1 − Σ V_i / V_cell`, by particle centre
//!   ([`PorosityScheme::CentreCount`], the seed's) or by a bilinear cloud-in-cell kernel
//!   ([`PorosityScheme::CloudInCell`]) that spreads each particle's volume over the four
//!   cells nearest its centre, continuous in the particle's position; then floored at
//!   `eps_min`.
//! - Gas velocity at a particle: the cell value (the seed's) or linear interpolation of
//!   the staggered face velocities ([`Interpolation`]).
//! - The fluid force on each particle (eq. 8), `f_i = K_i (u_g − v_i)` with
//!   `K_i = V_i beta / eps_p` from any drag correlation, evaluated with the particle's
//!   own diameter `d_p = 2 r_i` and volume `V_i` ([`PolydisperseDrag::OwnDiameter`],
//!   the default), or, for the models of [`DragModel::uses_mean_diameter`] in a bed
//!   whose particles are not all of one size, from the local Sauter mean diameter
//!   `d_32 = Σ w_i d_i³ / Σ w_i d_i²` deposited with the porosity's weights
//!   ([`PolydisperseDrag::SauterMean`], [`Coupler::sauter_diameter`]), and the momentum exchange
//!   `S_p = Σ f_i / V_cell` (eq. 7) per cell with the same kernel as the porosity,
//!   handed to the gas as `S_p = A u − b`: `A = Σ w K_i / V` implicit, and `b` chosen so
//!   that at the current gas velocity the sink is exactly eq. 7. So the cell sum of the
//!   gas source equals the sum of the particle forces to round-off.
//! - The seed's formulation (gas `−∇p`, eq. 8 the total fluid force) or the other one
//!   ([`Formulation::PressureGradient`]: gas `−eps_g ∇p`, particles `−V_i ∇p` plus drag
//!   with `eps_g beta`).
//!
//! Main types: [`Coupler`] (built for a gas [`Grid`] with [`CouplingSettings`]) with
//! [`Coupler::porosity`], [`Coupler::particle_fluid`] (filling [`ParticleFluid`]),
//! [`Coupler::forces`] and [`Coupler::exchange`] (filling the gas solver's
//! [`Exchange`]). Each has a `*_with` form ([`Coupler::porosity_with`], …) taking a
//! [`Stencils`]: every particle's cells and faces with their weights, built once at the
//! particles' positions and reused by all calls at those positions, rebuilt by the first
//! call that finds the positions changed. A time loop keeps one [`Stencils`] and calls
//! the `*_with` forms; the plain forms build fresh stencils per call. The `*_par` forms
//! ([`Coupler::porosity_par`], …) take a [`Par`] besides: under [`Par::Rayon`] the
//! stencil build, the particle fluid state and the forces run in fixed chunks of
//! particles on rayon's pool, with the same bits as [`Par::Seq`] (which the `*_with`
//! forms use); the deposition onto cells stays serial in particle order. Every call checks
//! its slices' lengths ([`CouplingError::Length`]) and returns a [`CouplingReport`]
//! counting the particles outside the gas grid (coupled to the nearest edge cell).
//!
//! "The seed" is the paper this workspace reproduces (Ku et al.); its choices are
//! [`PorosityScheme::CentreCount`], [`Interpolation::Cell`] and [`Formulation::Seed`].
//! It re-exports the types of the other crates its API takes.
//!
//! How to add a porosity or interpolation scheme: add a variant to
//! [`PorosityScheme`] (its cell weights in `Coupler::bin`, used by both the porosity
//! and the exchange so that eq. 7 stays the exact counterpart of the particle forces)
//! or to [`Interpolation`] (`Coupler::gas_velocity_of` and `Coupler::porosity_of`,
//! with the weights they need built in `Stencils::build`; the particle fluid loop of
//! `coupler/fluid.rs` reads the cell and linear schemes directly and any other
//! through those two), and extend
//! `tests/identities.rs`, which checks volume conservation and Newton's third law for
//! every scheme.

// Particle and cell loops index several parallel arrays with one index.
#![allow(clippy::needless_range_loop)]

mod coupler;
mod error;
mod porosity_at;
mod sizes;
mod stencil;

pub use coupler::Coupler;
pub use dem_contact::{Par, Particles};
pub use drag_correlations::{DragModel, Formulation};
pub use error::CouplingError;
pub use fv_gas::{Exchange, GasSolver, Grid};
pub use stencil::Stencils;

/// How particles are binned into cells for the porosity and the exchange.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum PorosityScheme {
    /// The seed's eq. 6: a particle's whole volume in the cell holding its centre.
    CentreCount,
    /// Bilinear (cloud-in-cell) weights to the four nearest cell centres in x–y (and
    /// the eight nearest in 3D), weights beyond a wall folded back into the wall cell so
    /// that volume is conserved. Continuous in particle position: no jumps of
    /// `eps_g` (nor spikes of `∂eps_g/∂t`) when a centre crosses a face.
    #[default]
    CloudInCell,
}

/// How the gas velocity and porosity are read at a particle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Interpolation {
    /// The value of the cell holding the centre (the seed's).
    Cell,
    /// Linear interpolation: face velocities along their own lattice, porosity between
    /// cell centres (clamped at the walls). Exact for linear fields.
    #[default]
    Linear,
}

/// Which diameter the drag of a particle in a polydisperse bed is evaluated with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum PolydisperseDrag {
    /// Every model with the particle's own diameter `2 r_i`, as if in a bed of its own
    /// size at the local porosity (exact for a monodisperse bed).
    OwnDiameter,
    /// The models of [`DragModel::uses_mean_diameter`] (Beetstra, Tenneti, the
    /// Gidaspow blend) with the local Sauter mean diameter `<d>` (its `Re` and `beta`)
    /// shared among the sizes by [`Formulation::polydisperse_factor`] (Beetstra, van
    /// der Hoef & Kuipers 2007); the other models as [`PolydisperseDrag::OwnDiameter`].
    /// The mean at a particle is the ratio of the moments `Σ w d³` and `Σ w d²`
    /// deposited with the porosity's weights, read as the porosity is (the particle's
    /// cell, or interpolated). A bed whose radii are all equal (bit for bit) is coupled
    /// as [`PolydisperseDrag::OwnDiameter`], the same bits and no deposition. The
    /// default: the models defined on a mean diameter get one.
    #[default]
    SauterMean,
}

/// Settings of the coupling.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CouplingSettings {
    /// The drag correlation.
    pub drag: DragModel,
    /// Porosity and exchange binning.
    pub porosity: PorosityScheme,
    /// Floor of the porosity (a cell over-full by round-off or a centre-count spike).
    pub eps_min: f64,
    /// Gas velocity and porosity at particles.
    pub interpolation: Interpolation,
    /// Which momentum formulation.
    pub formulation: Formulation,
    /// Which diameter the drag takes in a polydisperse bed (scene key
    /// `coupling.polydisperse_drag`, default `sauter-mean`: the same bits as
    /// `own-diameter` for a monodisperse bed and for the models that keep their own
    /// diameter).
    #[cfg_attr(feature = "serde", serde(default))]
    pub polydisperse_drag: PolydisperseDrag,
}

impl Default for CouplingSettings {
    fn default() -> Self {
        Self {
            drag: DragModel::Gidaspow,
            porosity: PorosityScheme::CloudInCell,
            eps_min: 0.3,
            interpolation: Interpolation::Linear,
            formulation: Formulation::Seed,
            polydisperse_drag: PolydisperseDrag::SauterMean,
        }
    }
}

/// Per-particle coupling state of one fluid step, indexed like the particles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParticleFluid {
    /// `K_i = V_i beta / eps_p` (N s/m).
    pub k: Vec<f64>,
    /// Gas velocity at the particle (m/s).
    pub u_g: Vec<[f64; 3]>,
    /// Porosity at the particle.
    pub eps: Vec<f64>,
}

/// What a coupling call found besides its results.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CouplingReport {
    /// Particles whose centre lies outside the gas grid's box `[0, n h]` along some
    /// axis (or is not a number). Each is coupled to the nearest edge cell (its weights
    /// clamped to the grid), so its porosity, drag and exchange are those of a particle
    /// at the wall; a non-zero count means particles left the bed the gas sees.
    pub outside: usize,
}

/// The gas momentum source of an exchange at the gas cell velocities,
/// `Σ_c V_c (A_c u_c − b_c)` (N): equal to the sum of the particle drag forces.
/// Refuses an exchange or a gas solver not of `grid`'s cells.
pub fn total_exchange(
    grid: &Grid,
    gas: &GasSolver,
    ex: &Exchange,
) -> Result<[f64; 3], CouplingError> {
    error::same_grid(gas.grid(), grid)?;
    error::length("exchange.implicit", ex.implicit.len(), grid.cells())?;
    error::length("exchange.explicit", ex.explicit.len(), grid.cells())?;
    let v = grid.cell_volume();
    let mut s = [0.0; 3];
    for c in 0..grid.cells() {
        let uc = gas.cell_velocity(c);
        for d in 0..3 {
            s[d] += v * (ex.implicit[c] * uc[d] - ex.explicit[c][d]);
        }
    }
    Ok(s)
}
