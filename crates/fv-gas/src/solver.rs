//! The staggered-grid PISO solver: its state, construction and one step. The parts of
//! a step live in the child modules, one job each: `boundary` (classification of the
//! boundary patches into per-face arrays), `lattice` (unknown and fixed faces, pressure
//! links), `porosity` (face and edge caches), `convection`, `diffusion` and `stress`
//! (each with its stencils, found once from the classified boundary), `momentum`
//! (assembly and predictor), `piso` (corrector and pressure equation), `adaptive`
//! (Courant limit and sub-stepping).

mod adaptive;
mod boundary;
mod convection;
mod density;
mod diffusion;
mod lattice;
mod momentum;
mod piso;
mod porosity;
mod stress;

use crate::pressure::PressureSystem;
use crate::{Boundaries, DensityModel, Exchange, GasError, GasSettings, Grid, PressureCounts, Top};
use boundary::{Boundary, FaceKind};
use convection::{ConvectionScratch, ConvectionStencils};
use density::Density;
use diffusion::DiffusionStencils;
use lattice::{FixedFace, Unknown};
use porosity::Porosity;
use stress::StressStencils;

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Largest cell mass imbalance after the last corrector, relative to the largest
    /// face volume flux through that cell (0 for a cell with no flux); for the ideal
    /// gas, relative to the largest face mass flux or stored mass `V eps_g rho / dt`
    /// of the cell.
    pub mass_residual: f64,
    /// Gauss–Seidel sweeps of the momentum predictor.
    pub predictor_sweeps: usize,
    /// Convective Courant number of the step (the largest of its sub-steps).
    pub courant: f64,
    /// Sub-steps taken: 1 for [`GasSolver::step`]; for [`GasSolver::step_adaptive`]
    /// the number of equal pieces the step was cut into to respect the Courant limit.
    pub substeps: usize,
    /// Net gas mass that left through the boundary over the step (kg): through the
    /// outlets minus through the inlets, `dt Σ_f rho_f eps_f A_f u_f` with the face
    /// densities of the step. With the change of the gas mass `Σ_cells eps_g rho V`
    /// it closes the step's mass balance.
    pub boundary_outflow: f64,
    /// Conjugate-gradient iterations of the step's pressure solves, over its correctors
    /// and sub-steps (0 for [`crate::PressureSolver::Direct`]); a solve that fell back
    /// to the direct solver counts its `max_iters`.
    pub pressure_iterations: u64,
}

/// Everything of a [`GasSolver`] that carries from one step to the next — face
/// velocities, pressure (the predictor's first guess, and for the ideal gas the cell
/// densities `psi (p_ref + p)`, recomputed from it), porosity, step count — so that
/// [`GasSolver::restore`] on a solver built with the same grid, settings and boundaries
/// continues bit for bit (checkpoint and restart; the pressure factorisation is redone
/// from the same coefficients, which gives the same factor). Serialisable with the
/// `serde` feature.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GasState {
    u: [Vec<f64>; 3],
    p: Vec<f64>,
    eps: Vec<f64>,
    steps: u64,
    /// The velocity of each inlet (m/s), as set by [`GasSolver::set_inlet_velocity`]
    /// (empty in a state written before inlets could change: the solver's own kept).
    #[cfg_attr(feature = "serde", serde(default))]
    inlet_velocity: Vec<f64>,
    /// The matrix values of the lagged Cholesky preconditioner's factor (empty for the
    /// direct solver and Jacobi): refactorised on restore, the same factor.
    #[cfg_attr(feature = "serde", serde(default))]
    pressure_factor: Vec<f64>,
}

/// Most sub-steps [`GasSolver::step_adaptive`] cuts a step into before giving up.
pub const MAX_SUBSTEPS: usize = 256;

/// The gas phase on a grid: face velocities, cell pressure, density and porosity.
#[derive(Debug, Clone)]
pub struct GasSolver {
    grid: Grid,
    settings: GasSettings,
    bc: Boundaries,
    /// What every face is and what lies beyond it, classified once.
    bnd: Boundary,
    unknown: [Vec<Unknown>; 3],
    /// The fixed faces, per component.
    fixed: [Vec<FixedFace>; 3],
    /// Per cell and component: its low and high face.
    cell_faces: Vec<[[usize; 2]; 3]>,
    /// Interstitial face velocities (m/s), one array per component.
    u: [Vec<f64>; 3],
    /// Cell pressure (Pa, gauge).
    p: Vec<f64>,
    por: Porosity,
    density: Density,
    /// Link index of each interior face (pressure matrix), per component.
    face_link: [Vec<usize>; 3],
    pressure: PressureSystem,
    // The momentum equations, per component and unknown face (in unknown order).
    a_p: [Vec<f64>; 3],
    b: [Vec<f64>; 3],
    nb: [Vec<[f64; 6]>; 3],
    conv: Vec<f64>,
    /// Where each control volume's convective fluxes come from, found once.
    stencils: ConvectionStencils,
    /// The velocities and ghost values the stencils index, and the control-volume
    /// face fluxes (convection scratch).
    conv_scratch: ConvectionScratch,
    /// Where each unknown face's diffusion coefficients come from, found once.
    diffusion: DiffusionStencils,
    /// What each unknown face's explicit stress reads, found once.
    stress: StressStencils,
    /// The pressure coefficient of each unknown face: its link's `c_f`, or at an
    /// outlet its Dirichlet diagonal.
    p_coef: [Vec<f64>; 3],
    /// `H / a_P` per unknown face (PISO corrector scratch).
    hs: [Vec<f64>; 3],
    link_coef: Vec<f64>,
    diag_extra: Vec<f64>,
    /// The flux of every face (mass residual scratch), per component.
    face_flux: [Vec<f64>; 3],
    rhs: Vec<f64>,
    steps: u64,
}

/// One array of `v` per face for each component of `grid` (empty beyond its dims).
fn per_face<T: Clone>(grid: &Grid, v: T) -> [Vec<T>; 3] {
    std::array::from_fn(|d| {
        if d < grid.dims {
            vec![v.clone(); grid.faces(d)]
        } else {
            Vec::new()
        }
    })
}

/// One array of `v` per unknown face of each component.
fn per_unknown<T: Clone>(unknown: &[Vec<Unknown>; 3], v: T) -> [Vec<T>; 3] {
    std::array::from_fn(|d| vec![v.clone(); unknown[d].len()])
}

impl GasSolver {
    /// A solver at rest (zero velocity, zero gauge pressure, porosity 1).
    pub fn try_new(grid: Grid, settings: GasSettings, bc: Boundaries) -> Result<Self, GasError> {
        check_settings(&settings)?;
        check_outlet_density(&settings, &bc)?;
        boundary::check_inlets(&grid, &bc)?;
        let bnd = Boundary::classify(&grid, &boundary::patches(&bc), bc.inlets.len())?;
        let unknown = std::array::from_fn(|d| lattice::unknowns(&grid, &bnd.kinds[d], d));
        let fixed = std::array::from_fn(|d| lattice::fixed_faces(&grid, &bnd.kinds[d], d));
        let (links, face_link) = lattice::links(&grid, &bnd.kinds);
        let por = Porosity::new(&grid, &fixed);
        let density = Density::new(settings.density, &grid, &por);
        let stencils = ConvectionStencils::new(&grid, &bnd, &por, &unknown)?;
        let diffusion = DiffusionStencils::new(&grid, &bnd, &por, &unknown);
        let stress = StressStencils::new(&grid, &por, &unknown);
        let n = grid.cells();
        let pressure = PressureSystem::new(n, links, settings.pressure_solver)?;
        let n_links = pressure.links.len();
        let (a_p, b, hs) = (
            per_unknown(&unknown, 0.0),
            per_unknown(&unknown, 0.0),
            per_unknown(&unknown, 0.0),
        );
        let nb = per_unknown(&unknown, [0.0; 6]);
        let p_coef = per_unknown(&unknown, 0.0);
        let mut gas = Self {
            grid,
            settings,
            bc,
            bnd,
            unknown,
            fixed,
            cell_faces: lattice::cell_faces(&grid),
            u: per_face(&grid, 0.0),
            p: vec![0.0; n],
            por,
            density,
            face_link,
            pressure,
            a_p,
            b,
            nb,
            conv: Vec::new(),
            stencils,
            conv_scratch: ConvectionScratch::default(),
            diffusion,
            stress,
            p_coef,
            hs,
            link_coef: vec![0.0; n_links],
            diag_extra: vec![0.0; n],
            face_flux: per_face(&grid, 0.0),
            rhs: vec![0.0; n],
            steps: 0,
        };
        gas.impose_fixed_velocities();
        Ok(gas)
    }

    /// Sets the velocity of every fixed face (walls, inlets) to its boundary value.
    fn impose_fixed_velocities(&mut self) {
        for d in 0..self.grid.dims {
            for x in &self.fixed[d] {
                if let FaceKind::Fixed { u, .. } = self.bnd.kinds[d][x.f] {
                    self.u[d][x.f] = u;
                }
            }
        }
    }

    /// A copy of the state that carries between steps, for a checkpoint.
    #[must_use]
    pub fn state(&self) -> GasState {
        GasState {
            u: self.u.clone(),
            p: self.p.clone(),
            eps: self.por.eps.clone(),
            steps: self.steps,
            inlet_velocity: self.bc.inlets.iter().map(|i| i.velocity).collect(),
            pressure_factor: self.pressure.lagged_factor_values().to_vec(),
        }
    }

    /// Continues from `state`, taken by [`GasSolver::state`] of a solver on the same
    /// grid; refuses one of another size.
    pub fn restore(&mut self, state: GasState) -> Result<(), GasError> {
        let cells = self.grid.cells();
        check_len("state.p", state.p.len(), cells, "cell")?;
        check_len("state.eps", state.eps.len(), cells, "cell")?;
        for d in 0..3 {
            check_len("state.u", state.u[d].len(), self.u[d].len(), "face")?;
        }
        if !state.inlet_velocity.is_empty() {
            let count = self.bc.inlets.len();
            check_len(
                "state.inlet_velocity",
                state.inlet_velocity.len(),
                count,
                "inlet",
            )?;
            for (index, &v) in state.inlet_velocity.iter().enumerate() {
                self.set_inlet_velocity(index, v)?;
            }
        }
        self.set_porosity(&state.eps)?;
        if !state.pressure_factor.is_empty() {
            self.pressure
                .restore_lagged_factor(&state.pressure_factor)?;
        }
        self.u = state.u;
        self.p = state.p;
        self.density.update_cells(&self.p);
        self.steps = state.steps;
        Ok(())
    }

    /// The grid.
    #[must_use]
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The boundary conditions.
    #[must_use]
    pub fn boundaries(&self) -> &Boundaries {
        &self.bc
    }

    /// Sets the upward superficial velocity (m/s) of inlet `index` of
    /// [`Boundaries::inlets`] from the next step on (the faces show it once that step
    /// has started). The pressure matrix does not depend on it, so it is not
    /// refactorised. Refuses an index out of range, a non-finite velocity, and a
    /// non-zero one into a closed domain.
    pub fn set_inlet_velocity(&mut self, index: usize, velocity: f64) -> Result<(), GasError> {
        let count = self.bc.inlets.len();
        if index >= count {
            return Err(GasError::InletIndex { index, count });
        }
        check(velocity.is_finite(), "inlet.velocity", velocity, "finite")?;
        self.bnd.check_inflow(index, velocity)?;
        self.bc.inlets[index].velocity = velocity;
        self.bnd.set_inlet_velocity(index, velocity);
        Ok(())
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &GasSettings {
        &self.settings
    }

    /// Face velocities of component `d` (m/s, interstitial), indexed by
    /// [`Grid::face`].
    #[must_use]
    pub fn velocity(&self, d: usize) -> &[f64] {
        &self.u[d]
    }

    /// Face velocities of component `d` (m/s, interstitial) as the gas inside the
    /// domain has them, into `out` (resized to the faces; no allocation once it has
    /// the room): [`GasSolver::velocity`], except that a prescribed face (an inlet;
    /// walls are at rest) carries the value on its cell's side, `u eps_b / eps_c`,
    /// since the flux `eps u` is continuous across the face. An inlet's value is
    /// interstitial at its boundary porosity `eps_b` = 1; a particle in the cell above
    /// it sees the faster `u / eps_c` (continuity, eq. 3).
    pub fn velocity_inside(&self, d: usize, out: &mut Vec<f64>) {
        out.clear();
        out.extend_from_slice(&self.u[d]);
        if d >= self.grid.dims {
            return;
        }
        let eps = &self.por.eps;
        for x in &self.fixed[d] {
            let u = self.u[d][x.f];
            if u == 0.0 {
                continue;
            }
            // A boundary face has one cell inside the grid.
            if let Some(c) = x.above.or(x.below) {
                out[x.f] = u * x.eps / eps[c];
            }
        }
    }

    /// Mutable face velocities of component `d`, to set an initial condition. Faces on
    /// walls and inlets are reset to their boundary values at the next step.
    pub fn velocity_mut(&mut self, d: usize) -> &mut [f64] {
        &mut self.u[d]
    }

    /// Cell pressure (Pa, gauge, relative to the outlet).
    #[must_use]
    pub fn pressure(&self) -> &[f64] {
        &self.p
    }

    /// Cell gas density (kg/m³) after the last step: the constant density, or
    /// `psi (p_ref + p)` of the cell pressure for the ideal gas.
    #[must_use]
    pub fn density(&self) -> &[f64] {
        &self.density.cell
    }

    /// Cell porosity of the last step.
    #[must_use]
    pub fn porosity(&self) -> &[f64] {
        &self.por.eps
    }

    /// Sets the porosity without a time derivative (an initial condition).
    pub fn set_porosity(&mut self, eps: &[f64]) -> Result<(), GasError> {
        check_field(
            "eps_g",
            eps,
            self.grid.cells(),
            |e| e > 0.0 && e <= 1.0,
            "in (0, 1]",
        )?;
        self.por.set(&self.grid, &self.unknown, eps);
        Ok(())
    }

    /// Interstitial gas velocity at the centre of cell `c`: the mean of its two faces
    /// per component (m/s).
    #[must_use]
    pub fn cell_velocity(&self, c: usize) -> [f64; 3] {
        let [i, j, k] = self.grid.ijk(c);
        let mut v = [0.0; 3];
        for d in 0..self.grid.dims {
            let mut hi = [i, j, k];
            hi[d] += 1;
            v[d] = 0.5
                * (self.u[d][self.grid.face(d, i, j, k)]
                    + self.u[d][self.grid.face(d, hi[0], hi[1], hi[2])]);
        }
        v
    }

    /// Pressure-solver refactorisations so far (a refactorisation is skipped when the
    /// coefficients did not change; with a conjugate gradient, the lagged
    /// preconditioner's and the fallbacks' factorisations).
    #[must_use]
    pub fn refactorizations(&self) -> u64 {
        self.pressure.counts.refactorizations
    }

    /// The pressure solver's work so far: factorisations, solves, conjugate-gradient
    /// iterations and direct fallbacks.
    #[must_use]
    pub fn pressure_counts(&self) -> PressureCounts {
        self.pressure.counts
    }

    /// Turns the reuse of the symbolic factorisation off (to measure what it saves).
    pub fn set_reuse_symbolic(&mut self, reuse: bool) {
        self.pressure.reuse_symbolic = reuse;
    }
    /// Advances one step of `dt` (s) to the porosity `eps_new`, with the interphase
    /// exchange `ex` (both per cell).
    pub fn step(
        &mut self,
        dt: f64,
        eps_new: &[f64],
        ex: &Exchange,
    ) -> Result<StepReport, GasError> {
        check(dt.is_finite() && dt > 0.0, "dt", dt, "> 0 s")?;
        self.check_step_inputs(eps_new, ex)?;
        let (rate, cell, speed) = self.courant_rate();
        let courant = rate * dt;
        if courant > self.settings.max_courant {
            return Err(GasError::TimeStep {
                dt,
                limit: self.settings.max_courant / rate,
                courant,
                max_courant: self.settings.max_courant,
                speed,
                cell,
            });
        }
        self.impose_fixed_velocities();
        let cg_iterations = self.pressure.counts.cg_iterations;
        self.por.advance(&self.grid, &self.unknown, eps_new);
        self.density
            .start_step(&self.grid, &self.unknown, &self.fixed, &self.por);
        self.assemble_momentum(dt, ex);
        let sweeps = self.predictor();
        self.assemble_pressure_matrix(dt)?;
        for _ in 0..self.settings.correctors {
            self.correct(dt)?;
        }
        self.steps += 1;
        self.check_finite()?;
        self.density.update_cells(&self.p);
        self.check_density()?;
        Ok(StepReport {
            mass_residual: self.mass_residual(dt),
            predictor_sweeps: sweeps,
            courant,
            substeps: 1,
            boundary_outflow: dt * self.boundary_outflow_rate(),
            pressure_iterations: self.pressure.counts.cg_iterations - cg_iterations,
        })
    }

    /// Refuses a porosity or exchange of the wrong size or with a bad value.
    fn check_step_inputs(&self, eps_new: &[f64], ex: &Exchange) -> Result<(), GasError> {
        let n = self.grid.cells();
        check_field("eps_g", eps_new, n, |e| e > 0.0 && e <= 1.0, "in (0, 1]")?;
        check_field(
            "exchange.implicit",
            &ex.implicit,
            n,
            |a| a >= 0.0,
            "finite and >= 0",
        )?;
        check_len("exchange.explicit", ex.explicit.len(), n, "cell")
    }

    /// Refuses a pressure or velocity that turned non-finite, naming the cell.
    fn check_finite(&self) -> Result<(), GasError> {
        let g = &self.grid;
        if let Some(c) = first_failing(&self.p, f64::is_finite) {
            return Err(GasError::NonFinite {
                what: "pressure",
                cell: c,
                step: self.steps,
            });
        }
        for d in 0..g.dims {
            if let Some(f) = first_failing(&self.u[d], f64::is_finite) {
                let nf = g.face_dims(d);
                let (i, j, k) = (f % nf[0], (f / nf[0]) % nf[1], f / (nf[0] * nf[1]));
                return Err(GasError::NonFinite {
                    what: "velocity",
                    cell: g.index(i.min(g.n[0] - 1), j.min(g.n[1] - 1), k.min(g.n[2] - 1)),
                    step: self.steps,
                });
            }
        }
        Ok(())
    }

    /// Refuses a cell density that is not positive (an absolute pressure
    /// `p_ref + p <= 0`), naming the cell.
    fn check_density(&self) -> Result<(), GasError> {
        // Not `> 0` is NaN or `<= 0`.
        match first_failing(&self.density.cell, |rho| rho > 0.0) {
            Some(index) => Err(GasError::Field {
                field: "gas density",
                index,
                value: self.density.cell[index],
                allowed: "> 0 kg/m^3 (an absolute pressure p_ref + p > 0)",
            }),
            None => Ok(()),
        }
    }
}

/// Refuses an ideal gas whose outlet's absolute pressure `p_ref + p_out` is not
/// positive.
fn check_outlet_density(settings: &GasSettings, bc: &Boundaries) -> Result<(), GasError> {
    match (settings.density, bc.top) {
        (DensityModel::IdealGas { p_ref, .. }, Top::Outlet { pressure }) => check(
            p_ref + pressure > 0.0,
            "p_ref + outlet pressure",
            p_ref + pressure,
            "> 0 Pa (an absolute pressure)",
        ),
        _ => Ok(()),
    }
}

/// Refuses a density model out of range, naming the field.
fn check_density_model(model: &DensityModel) -> Result<(), GasError> {
    match *model {
        DensityModel::Constant { rho } => check(rho > 0.0, "density.rho", rho, "> 0 kg/m^3"),
        DensityModel::IdealGas {
            p_ref,
            temperature,
            molar_mass,
        } => {
            check(p_ref > 0.0, "density.p_ref", p_ref, "> 0 Pa (absolute)")?;
            check(
                temperature > 0.0,
                "density.temperature",
                temperature,
                "> 0 K",
            )?;
            check(
                molar_mass > 0.0,
                "density.molar_mass",
                molar_mass,
                "> 0 kg/mol",
            )
        }
    }
}

/// Refuses settings out of range (non-finite values included), naming the field.
fn check_settings(settings: &GasSettings) -> Result<(), GasError> {
    check_density_model(&settings.density)?;
    settings.pressure_solver.validate()?;
    check(settings.mu > 0.0, "mu", settings.mu, "> 0 Pa s")?;
    for g in settings.gravity {
        check(true, "gravity", g, "finite (m/s^2) in every component")?;
    }
    check(
        settings.correctors >= 1,
        "correctors",
        settings.correctors as f64,
        ">= 1",
    )?;
    check(
        settings.max_courant > 0.0 && settings.max_courant <= 1.0,
        "max_courant",
        settings.max_courant,
        "(0, 1]",
    )
}

fn check(ok: bool, field: &'static str, value: f64, allowed: &'static str) -> Result<(), GasError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(GasError::Parameter {
            field,
            value,
            allowed,
        })
    }
}

fn check_field(
    field: &'static str,
    v: &[f64],
    n: usize,
    ok: impl Fn(f64) -> bool,
    allowed: &'static str,
) -> Result<(), GasError> {
    check_len(field, v.len(), n, "cell")?;
    match first_failing(v, |x| x.is_finite() & ok(x)) {
        Some(index) => Err(GasError::Field {
            field,
            index,
            value: v[index],
            allowed,
        }),
        None => Ok(()),
    }
}

/// The index of the first value of `v` that fails `ok`: one pass over all of them
/// without a branch per value (they are almost always fine), the search only when one
/// is not.
fn first_failing(v: &[f64], ok: impl Fn(f64) -> bool) -> Option<usize> {
    if v.iter().fold(true, |all, &x| all & ok(x)) {
        None
    } else {
        v.iter().position(|&x| !ok(x))
    }
}

/// Refuses a slice `field` of `len` entries where `expected` (one per `per`) are needed.
fn check_len(
    field: &'static str,
    len: usize,
    expected: usize,
    per: &'static str,
) -> Result<(), GasError> {
    if len == expected {
        Ok(())
    } else {
        Err(GasError::Length {
            field,
            len,
            expected,
            per,
        })
    }
}
