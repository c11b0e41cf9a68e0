//! Volume-averaged finite-volume gas solver (the seed's §2.2, eqs. 3–5, and §2.4: a
//! pressure-based PISO solver): the gas phase of the CFD–DEM fluidized bed, usable alone
//! for single-phase or porous-media flow. The caller supplies the porosity `eps_g` and
//! the interphase exchange per cell each step; the solver returns face velocities and
//! cell pressures.
//!
//! ```text
//! ∂(eps_g rho)/∂t + ∇·(eps_g rho u) = 0                                             (eq. 3)
//! ∂(eps_g rho u)/∂t + ∇·(eps_g rho u u) = −G ∇p + ∇·(eps_g tau) + eps_g rho g − S_p   (eq. 4)
//! S_p = A u − b     (interphase exchange: implicit coefficient A, explicit part b, per cell)
//! ```
//!
//! with `G = 1` (the seed's form, [`PressureForm::Gradient`]) or `G = eps_g`
//! ([`PressureForm::PorosityWeighted`]), and `tau = mu (∇u + ∇uᵀ) − 2/3 mu (∇·u) I`
//! (eq. 5 with zero bulk viscosity); `p` is a gauge pressure. The density is
//! [`GasSettings::density`]: [`DensityModel::Constant`] (eq. 3 becomes
//! `∂eps_g/∂t + ∇·(eps_g u) = 0`; [`GasSettings::air`] takes it from the ideal gas law
//! at 293 K and 101325 Pa, [`ideal_gas_density`]: pressure differences in a bed are a
//! few kPa against 101 kPa, a few per cent of density, and the Mach number is below
//! 0.15), or [`DensityModel::IdealGas`], `rho = psi (p_ref + p)` per cell with
//! `psi = M/(R T)`: the seed's Table 2 (density from the ideal gas law) and §2.4 (PISO
//! "for variable density flow"), isothermal. Its pressure equation carries the
//! compressibility term `V eps_g psi ∂p/∂t` of OpenFOAM's rhoPimpleFoam (see
//! src/solver/piso.rs); the face densities of a step are the cell densities at its
//! start, interpolated (src/solver/density.rs).
//!
//! Discretisation: a staggered (MAC) grid — velocities on faces, pressure and porosity in
//! cells. The staggered arrangement needs no Rhie–Chow interpolation to avoid
//! pressure–velocity decoupling, and its face velocities are the mass fluxes themselves,
//! so continuity holds to the pressure solver's precision. Convection is explicit with a
//! van Leer TVD reconstruction (or first-order upwind), the Laplacian part of the viscous
//! stress and the exchange coefficient `A` are implicit, the rest of eq. 5
//! (`∇·(eps mu (∇u)ᵀ) − 2/3 ∇(eps mu ∇·u)`) explicit. Each
//! step: a momentum predictor (Gauss–Seidel on the implicit system), then PISO correctors,
//! each recomputing the explicit neighbour sum `H(u)` and solving the pressure equation
//! with faer's sparse Cholesky (symbolic factorisation once per grid) or, as
//! [`GasSettings::pressure_solver`] chooses, faer's preconditioned conjugate gradient
//! ([`PressureSolver`]).
//!
//! # Main types
//!
//! - [`Grid`]: the uniform box of cells (pseudo-2D [`Grid::planar`] or [`Grid::spatial`])
//!   and its cell and face indexing.
//! - [`GasSolver`]: the state and the step ([`GasSolver::step`], or
//!   [`GasSolver::step_adaptive`] to sub-step under the Courant limit), with
//!   [`GasState`] for checkpoints.
//! - [`GasSettings`] (gas properties, schemes), [`Boundaries`] ([`Inlet`]s on the bottom,
//!   a [`Top`] outlet or moving wall; walls elsewhere), [`Exchange`] (the `A`, `b` above),
//!   [`GasError`] for everything refused.
//!
//! # Adding a boundary condition
//!
//! Boundaries are data. `boundary::patches` (src/solver/boundary.rs) turns
//! [`Boundaries`] into a list of patches — a side of the box, the part of it covered,
//! and a condition (wall, inlet, outlet) — and `Boundary::classify` walks every boundary
//! point once, by the first patch covering it (walls at rest where none does), filling
//! `kinds` (per face: interior, outlet with its pressure, or fixed normal velocity and
//! porosity), `beyond` (per face and direction: the tangential condition of the side
//! where the face's lattice line ends) and `inlet_faces` (which faces each inlet sets,
//! for [`GasSolver::set_inlet_velocity`]). The step reads only these arrays and the
//! stencils built from them once (src/solver/{lattice, convection, diffusion,
//! stress}.rs), which follow whatever the classification says. A side
//! inlet, a second outlet on a high side or a wall moving elsewhere is one more patch in
//! `patches` (and a field in [`Boundaries`]); a new kind of condition is one more
//! `Condition` variant, with its face kind and tangential condition. An outlet on a
//! low side or a periodic pair would also need the stencil builders to reach across
//! the boundary. Add a test in tests/validation.rs that checks the new
//! condition against something it must satisfy (a flux balance, an analytic profile),
//! and keep tests/golden.rs unchanged.
//!
//! ```
//! use fv_gas::{Boundaries, Exchange, GasSettings, GasSolver, Grid, Inlet, Top};
//! let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004)?;
//! let bc = Boundaries { inlets: vec![Inlet::new(0.0, 0.15, 0.01)], top: Top::Outlet { pressure: 0.0 } };
//! let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc)?;
//! let eps = vec![1.0; grid.cells()];
//! let none = Exchange::none(grid.cells());
//! for _ in 0..10 {
//!     let report = gas.step(1e-3, &eps, &none)?;
//!     assert!(report.mass_residual < 1e-10);
//! }
//! # Ok::<(), fv_gas::GasError>(())
//! ```

mod grid;
mod pressure;
mod pressure_solver;
mod solver;

pub use grid::Grid;
pub use pressure_solver::{
    DEFAULT_CG_MAX_ITERS, DEFAULT_CG_REL_TOL, DEFAULT_REFACTOR_AFTER, MAX_CG_REL_TOL,
    Preconditioner, PressureCounts, PressureSolver,
};
pub use solver::{GasSolver, GasState, MAX_SUBSTEPS, StepReport};

/// Molar mass of dry air (kg/mol).
pub const AIR_MOLAR_MASS: f64 = 0.028_964_7;
/// Universal gas constant (J/(mol K)).
pub const GAS_CONSTANT: f64 = 8.314_462_618;

/// Ideal gas density `rho = p M / (R T)` (kg/m³) at absolute pressure `p` (Pa) and
/// temperature `t` (K), for molar mass `m` (kg/mol). Air at 101325 Pa and 293 K: 1.2047.
#[must_use]
pub fn ideal_gas_density(p: f64, t: f64, m: f64) -> f64 {
    p * m / (GAS_CONSTANT * t)
}

/// How the gas density follows from the state: the equation of state of the solver.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)
)]
pub enum DensityModel {
    /// The same density everywhere and always: the continuity equation is that of
    /// volume, `∂eps_g/∂t + ∇·(eps_g u) = 0`.
    Constant {
        /// Density (kg/m³).
        rho: f64,
    },
    /// An isothermal ideal gas: `rho = (p_ref + p) M / (R T)` per cell (the seed's
    /// Table 2, "rho_g is determined using the ideal gas law"), `p` the solver's gauge
    /// pressure, and the continuity equation of mass,
    /// `∂(eps_g rho)/∂t + ∇·(eps_g rho u) = 0` (the seed's eq. 3).
    IdealGas {
        /// Absolute pressure at zero gauge pressure (Pa): the gauge pressures the
        /// solver works in are relative to it.
        p_ref: f64,
        /// Temperature (K), the same everywhere.
        temperature: f64,
        /// Molar mass (kg/mol).
        molar_mass: f64,
    },
}

impl DensityModel {
    /// Dry air at 293 K as an ideal gas, gauge pressures relative to 101325 Pa.
    #[must_use]
    pub fn ideal_gas_air() -> Self {
        Self::IdealGas {
            p_ref: 101_325.0,
            temperature: 293.0,
            molar_mass: AIR_MOLAR_MASS,
        }
    }

    /// The compressibility `psi = ∂rho/∂p` (s²/m²): `M / (R T)` for the ideal gas,
    /// 0 for a constant density.
    #[must_use]
    pub fn compressibility(&self) -> f64 {
        match *self {
            Self::Constant { .. } => 0.0,
            Self::IdealGas {
                temperature,
                molar_mass,
                ..
            } => molar_mass / (GAS_CONSTANT * temperature),
        }
    }

    /// The density (kg/m³) at gauge pressure `p` (Pa): `rho`, or
    /// `psi (p_ref + p)` for the ideal gas.
    #[must_use]
    pub fn density_at(&self, p: f64) -> f64 {
        match *self {
            Self::Constant { rho } => rho,
            Self::IdealGas { p_ref, .. } => self.compressibility() * (p_ref + p),
        }
    }
}

/// Which pressure-gradient term the momentum equation carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum PressureForm {
    /// `−∇p`, the seed's eq. 4 (particles then feel the total fluid force through drag).
    #[default]
    Gradient,
    /// `−eps_g ∇p` (Kafui et al. 2002 "model A"; MFIX, CFDEM), for use with a separate
    /// `−V ∇p` force on the particles.
    PorosityWeighted,
}

/// Reconstruction of the convected velocity at control-volume faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Convection {
    /// First-order upwind: robust, diffusive.
    Upwind,
    /// Second-order TVD with the van Leer limiter (default).
    #[default]
    VanLeer,
}

/// Gas properties and numerical settings.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct GasSettings {
    /// The gas density: constant, or the ideal gas law per cell.
    pub density: DensityModel,
    /// Dynamic viscosity (Pa s).
    pub mu: f64,
    /// Gravity (m/s²).
    pub gravity: [f64; 3],
    /// Pressure-gradient form.
    pub pressure_form: PressureForm,
    /// Convection scheme.
    pub convection: Convection,
    /// PISO correctors per step (≥ 1; the seed's PISO uses 2).
    pub correctors: usize,
    /// Largest convective Courant number accepted (explicit convection: ≤ 0.5 for the
    /// TVD scheme's stability in 3D, 1 in 1D).
    pub max_courant: f64,
    /// The linear solver of the pressure equation (default [`PressureSolver::Direct`],
    /// faer's sparse Cholesky).
    #[cfg_attr(feature = "serde", serde(default))]
    pub pressure_solver: PressureSolver,
}

impl GasSettings {
    /// Air at 293 K and 101325 Pa (the seed's Table 2): a constant density from the
    /// ideal gas law, mu = 1.8e-5 Pa s, gravity 9.81 m/s² along −y, 2 correctors, van
    /// Leer, Co ≤ 0.5, the direct pressure solver. With `density:`
    /// [`DensityModel::ideal_gas_air`], the same air compressible.
    #[must_use]
    pub fn air() -> Self {
        Self {
            density: DensityModel::Constant {
                rho: ideal_gas_density(101_325.0, 293.0, AIR_MOLAR_MASS),
            },
            mu: 1.8e-5,
            gravity: [0.0, -9.81, 0.0],
            pressure_form: PressureForm::Gradient,
            convection: Convection::VanLeer,
            correctors: 2,
            max_courant: 0.5,
            pressure_solver: PressureSolver::Direct,
        }
    }
}

/// A fixed-velocity inlet on part of the bottom wall: a rectangular patch, the faces
/// whose centre lies in `[x_min, x_max]` (m) and, through the depth, in `[z_min,
/// z_max]` (m), blow `velocity` (m/s) upwards, imposed as the superficial velocity
/// (volume flux per area) with the inlet porosity boundary value 1 — so the inlet
/// delivers its full flux whatever the porosity above it. A face is in or out by its
/// centre along z as along x (a cell the range only partly overlaps counts whole if
/// its centre is inside). Without `z_min`/`z_max` the inlet spans the whole depth; a
/// grid of one cell through the depth refuses a z range that does not cover it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Inlet {
    /// Left end (m).
    pub x_min: f64,
    /// Right end (m).
    pub x_max: f64,
    /// Front end through the depth (m); `None`: the front wall, z = 0.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub z_min: Option<f64>,
    /// Back end through the depth (m); `None`: the back wall, z = the grid's depth.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub z_max: Option<f64>,
    /// Upward superficial velocity (m/s).
    pub velocity: f64,
}

impl Inlet {
    /// An inlet from `x_min` to `x_max`, through the whole depth, blowing `velocity`
    /// upwards.
    #[must_use]
    pub fn new(x_min: f64, x_max: f64, velocity: f64) -> Self {
        Self {
            x_min,
            x_max,
            z_min: None,
            z_max: None,
            velocity,
        }
    }

    /// The inlet limited through the depth to `[z_min, z_max]` (m).
    #[must_use]
    pub fn with_depth(mut self, z_min: f64, z_max: f64) -> Self {
        self.z_min = Some(z_min);
        self.z_max = Some(z_max);
        self
    }

    /// The patch's z range (m): `[z_min, z_max]`, an unset end unbounded.
    #[must_use]
    pub fn z_range(&self) -> [f64; 2] {
        [
            self.z_min.unwrap_or(f64::NEG_INFINITY),
            self.z_max.unwrap_or(f64::INFINITY),
        ]
    }
}

/// The top boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)
)]
pub enum Top {
    /// Fixed (gauge) pressure, zero-gradient velocity and porosity (the seed's Table 3).
    Outlet {
        /// Pressure (Pa).
        pressure: f64,
    },
    /// A no-slip wall sliding along x (a lid-driven cavity's lid).
    MovingWall {
        /// Wall velocity along x (m/s).
        velocity: f64,
    },
}

/// Boundary conditions (the seed's Table 3): walls no-slip with zero-gradient pressure
/// and porosity everywhere except the inlets and the top.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Boundaries {
    /// Inlets on the bottom wall.
    pub inlets: Vec<Inlet>,
    /// The top boundary.
    pub top: Top,
}

/// Interphase momentum exchange per cell, `S_p = A u − b` (N/m³): `implicit` is `A`
/// (kg m⁻³ s⁻¹, ≥ 0), `explicit` is `b`. From particles: `A = Σ K_i / V_cell`,
/// `b = Σ K_i v_i / V_cell` with `K_i` the per-particle drag coefficient (seed eq. 7).
#[derive(Debug, Clone, PartialEq)]
pub struct Exchange {
    /// `A` per cell.
    pub implicit: Vec<f64>,
    /// `b` per cell.
    pub explicit: Vec<[f64; 3]>,
}

impl Exchange {
    /// No exchange (single-phase flow).
    #[must_use]
    pub fn none(cells: usize) -> Self {
        Self {
            implicit: vec![0.0; cells],
            explicit: vec![[0.0; 3]; cells],
        }
    }
}

/// Errors of the gas solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GasError {
    /// A parameter out of range.
    #[error("{field} = {value} is out of range; allowed: {allowed}")]
    Parameter {
        /// The parameter.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// The time step breaks the convective stability limit.
    #[error(
        "gas time step {dt} s breaks the convective limit {limit} s (Courant number {courant:.3} > {max_courant} at |u| = {speed} m/s in cell {cell})"
    )]
    TimeStep {
        /// Requested step.
        dt: f64,
        /// Largest stable step.
        limit: f64,
        /// Courant number at `dt`.
        courant: f64,
        /// The settings' limit.
        max_courant: f64,
        /// The fastest speed.
        speed: f64,
        /// Where.
        cell: usize,
    },
    /// An input field has a bad value.
    #[error("{field}[{index}] = {value}: {allowed}")]
    Field {
        /// Which field.
        field: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// An input slice of the wrong length.
    #[error("{field} has {len} entries; expected {expected} (one per {per})")]
    Length {
        /// Which input.
        field: &'static str,
        /// Its length.
        len: usize,
        /// The length expected.
        expected: usize,
        /// What one entry stands for (cell, face).
        per: &'static str,
    },
    /// Cell coordinates outside the grid.
    #[error(
        "cell (i, j, k) = ({i}, {j}, {k}) is outside the grid of {nx} x {ny} x {nz} cells; expected i < {nx}, j < {ny}, k < {nz}",
        i = ijk[0], j = ijk[1], k = ijk[2], nx = n[0], ny = n[1], nz = n[2]
    )]
    CellOutside {
        /// The coordinates asked for.
        ijk: [usize; 3],
        /// Cells along x, y, z.
        n: [usize; 3],
    },
    /// A point outside the grid.
    #[error("point x = {x:?} m is outside the grid; expected 0 <= x <= {size:?} m per axis")]
    PointOutside {
        /// The point (m).
        x: [f64; 3],
        /// The grid's extent along x, y, z (m).
        size: [f64; 3],
    },
    /// Two inlets cover the same face.
    #[error(
        "inlets[{second}] overlaps inlets[{first}]: both cover the face centred at {at:?} m; expected inlets on disjoint faces"
    )]
    InletOverlap {
        /// The earlier inlet.
        first: usize,
        /// The later inlet.
        second: usize,
        /// Centre of a face both cover (m).
        at: [f64; 3],
    },
    /// An inlet between two face centres covers no face.
    #[error(
        "inlets[{inlet}] from x = {x_min} to {x_max} m covers no face centre (faces are centred at (i + 1/2) x {spacing} m); expected an inlet covering at least one"
    )]
    InletNoFace {
        /// The inlet.
        inlet: usize,
        /// Its left end (m).
        x_min: f64,
        /// Its right end (m).
        x_max: f64,
        /// The face spacing along x (m).
        spacing: f64,
    },
    /// An inlet whose x range covers face centres but whose z range covers none.
    #[error(
        "inlets[{inlet}] from z = {z_min} to {z_max} m covers no face centre through the depth (faces are centred at (k + 1/2) x {spacing} m); expected a z range covering at least one"
    )]
    InletNoFaceInDepth {
        /// The inlet.
        inlet: usize,
        /// Its front end (m).
        z_min: f64,
        /// Its back end (m).
        z_max: f64,
        /// The face spacing along z (m).
        spacing: f64,
    },
    /// An inlet blowing into a domain with no outlet.
    #[error(
        "inlets[{inlet}].velocity = {velocity} m/s blows into a closed domain (no outlet): no mass can leave; expected 0 m/s, or an outlet"
    )]
    ClosedInflow {
        /// The inlet.
        inlet: usize,
        /// Its velocity (m/s).
        velocity: f64,
    },
    /// An inlet index out of range.
    #[error("inlet index {index} is out of range; expected < {count} (the number of inlets)")]
    InletIndex {
        /// The index asked for.
        index: usize,
        /// The number of inlets.
        count: usize,
    },
    /// The solution turned non-finite.
    #[error("gas {what} is not finite at cell {cell} after step {step}")]
    NonFinite {
        /// Velocity or pressure.
        what: &'static str,
        /// Where.
        cell: usize,
        /// Step count.
        step: u64,
    },
    /// The linear solver failed.
    #[error("linear solver: {0}")]
    Solver(String),
}
