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
//!   `K_i = V_i beta / eps_p` from any drag correlation, and the momentum exchange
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
//! [`Exchange`]). "The seed" is the paper this workspace reproduces (Ku et al.); its
//! choices are [`PorosityScheme::CentreCount`], [`Interpolation::Cell`] and
//! [`Formulation::Seed`]. It re-exports the types of the other crates its API takes.
//!
//! How to add a porosity or interpolation scheme: add a variant to
//! [`PorosityScheme`] (its cell weights in `Coupler::weights`, used by both the
//! porosity and the exchange so that eq. 7 stays the exact counterpart of the particle
//! forces) or to [`Interpolation`] (`Coupler::gas_velocity` and
//! `Coupler::porosity_at`), and extend `tests/identities.rs`, which checks volume
//! conservation and Newton's third law for every scheme.

// Particle and cell loops index several parallel arrays with one index.
#![allow(clippy::needless_range_loop)]

pub use dem_contact::Particles;
use drag_correlations::{DragCorrelation, DragState};
pub use drag_correlations::{DragModel, Formulation};
pub use fv_gas::{Exchange, GasSolver, Grid};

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
}

impl Default for CouplingSettings {
    fn default() -> Self {
        Self {
            drag: DragModel::Gidaspow,
            porosity: PorosityScheme::CloudInCell,
            eps_min: 0.3,
            interpolation: Interpolation::Linear,
            formulation: Formulation::Seed,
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

/// Bilinear weights of a point: up to 8 `(cell, weight)` pairs.
type Weights = [(usize, f64); 8];

fn axis_weights(x: f64, h: f64, n: usize) -> [(usize, f64); 2] {
    // Position in cell-centre units; beyond the outermost centres the weight stays in
    // the wall cell (folded back), so the weights always sum to 1.
    let s = x / h - 0.5;
    // `!(s > 0)` also catches NaN; a point beyond the last centre (or infinitely far)
    // folds into the last cell without an index overflow.
    if s.is_nan() || s <= 0.0 {
        return [(0, 1.0), (0, 0.0)];
    }
    if s >= (n - 1) as f64 {
        return [(n - 1, 1.0), (n - 1, 0.0)];
    }
    let i = s as usize;
    let t = s - i as f64;
    [(i, 1.0 - t), (i + 1, t)]
}

/// The coupling between a particle set and a gas grid.
#[derive(Debug, Clone)]
pub struct Coupler {
    grid: Grid,
    settings: CouplingSettings,
}

impl Coupler {
    /// A coupler for `grid`. Refuses an `eps_min` outside (0, 1).
    pub fn try_new(grid: Grid, settings: CouplingSettings) -> Result<Self, CouplingError> {
        if !(settings.eps_min > 0.0 && settings.eps_min < 1.0) {
            return Err(CouplingError::Parameter {
                field: "eps_min",
                value: settings.eps_min,
                allowed: "(0, 1)",
            });
        }
        Ok(Self { grid, settings })
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &CouplingSettings {
        &self.settings
    }

    /// Bilinear weights of `x` to the nearest cell centres (folded back at walls).
    fn cell_weights(&self, x: [f64; 3]) -> (Weights, usize) {
        let g = &self.grid;
        let mut w = [(0usize, 0.0); 8];
        let ax = axis_weights(x[0], g.h[0], g.n[0]);
        let ay = axis_weights(x[1], g.h[1], g.n[1]);
        let az = if g.dims == 3 {
            axis_weights(x[2], g.h[2], g.n[2])
        } else {
            [(0, 1.0), (0, 0.0)]
        };
        let mut m = 0;
        for &(k, wz) in &az {
            for &(j, wy) in &ay {
                for &(i, wx) in &ax {
                    let ww = wx * wy * wz;
                    if ww != 0.0 {
                        w[m] = (g.cell(i, j, k), ww);
                        m += 1;
                    }
                }
            }
        }
        (w, m)
    }

    /// The binning weights of a particle at `x` for the porosity and the exchange.
    fn weights(&self, x: [f64; 3]) -> (Weights, usize) {
        match self.settings.porosity {
            PorosityScheme::CentreCount => {
                let mut w = [(0usize, 0.0); 8];
                w[0] = (self.grid.locate(x), 1.0);
                (w, 1)
            }
            PorosityScheme::CloudInCell => self.cell_weights(x),
        }
    }

    /// Porosity per cell from the particles (eq. 6 with the scheme's weights), floored
    /// at `eps_min`.
    pub fn porosity(&self, p: &Particles, eps: &mut [f64]) {
        let v_cell = self.grid.cell_volume();
        eps.iter_mut().for_each(|e| *e = 0.0);
        for (x, r) in p.pos.iter().zip(&p.radius) {
            let vp = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            let (w, m) = self.weights(*x);
            for &(c, ww) in &w[..m] {
                eps[c] += ww * vp;
            }
        }
        for e in eps.iter_mut() {
            *e = (1.0 - *e / v_cell).max(self.settings.eps_min);
        }
    }

    /// Gas velocity at `x` (m/s).
    #[must_use]
    pub fn gas_velocity(&self, gas: &GasSolver, x: [f64; 3]) -> [f64; 3] {
        let g = &self.grid;
        match self.settings.interpolation {
            Interpolation::Cell => gas.cell_velocity(g.locate(x)),
            Interpolation::Linear => {
                let mut u = [0.0; 3];
                for d in 0..g.dims {
                    let nf = g.face_dims(d);
                    // Lattice of d-faces: at i h along d, at cell centres along the others.
                    let mut ax = [[(0usize, 1.0), (0, 0.0)]; 3];
                    for e in 0..g.dims {
                        ax[e] = if e == d {
                            let s = (x[e] / g.h[e]).clamp(0.0, g.n[e] as f64);
                            let i = (s.floor() as usize).min(nf[e] - 2);
                            let t = s - i as f64;
                            [(i, 1.0 - t), (i + 1, t)]
                        } else {
                            axis_weights(x[e], g.h[e], g.n[e])
                        };
                    }
                    let vel = gas.velocity(d);
                    for &(k, wz) in &ax[2] {
                        for &(j, wy) in &ax[1] {
                            for &(i, wx) in &ax[0] {
                                let ww = wx * wy * wz;
                                if ww != 0.0 {
                                    u[d] += ww * vel[g.face(d, i, j, k)];
                                }
                            }
                        }
                    }
                }
                u
            }
        }
    }

    /// Porosity at `x`, from the cell values `eps`.
    #[must_use]
    pub fn porosity_at(&self, eps: &[f64], x: [f64; 3]) -> f64 {
        let g = &self.grid;
        match self.settings.interpolation {
            Interpolation::Cell => eps[g.locate(x)],
            Interpolation::Linear => {
                let (w, m) = self.cell_weights(x);
                w[..m].iter().map(|&(c, ww)| ww * eps[c]).sum()
            }
        }
    }

    /// `K_i`, the gas velocity and the porosity at every particle (eq. 8's
    /// coefficient), for gas density `rho` and viscosity `mu`. In the
    /// pressure-gradient formulation `K_i` uses `eps_g beta`.
    pub fn particle_fluid(
        &self,
        gas: &GasSolver,
        eps: &[f64],
        p: &Particles,
        out: &mut ParticleFluid,
    ) {
        let (rho, mu) = (gas.settings().rho, gas.settings().mu);
        let n = p.len();
        out.k.resize(n, 0.0);
        out.u_g.resize(n, [0.0; 3]);
        out.eps.resize(n, 1.0);
        for i in 0..n {
            let x = p.pos[i];
            let ug = self.gas_velocity(gas, x);
            let e = self.porosity_at(eps, x).clamp(self.settings.eps_min, 1.0);
            let v = p.vel[i];
            let slip =
                ((ug[0] - v[0]).powi(2) + (ug[1] - v[1]).powi(2) + (ug[2] - v[2]).powi(2)).sqrt();
            let s = DragState {
                eps_g: e,
                slip,
                d_p: 2.0 * p.radius[i],
                rho_g: rho,
                mu_g: mu,
            };
            let k = self.settings.drag.force_coefficient(&s);
            out.k[i] = self.settings.formulation.from_seed(k, e);
            out.u_g[i] = ug;
            out.eps[i] = e;
        }
    }

    /// The fluid force on each particle, eq. 8 (plus `−V_i ∇p` in the pressure-gradient
    /// formulation): `f_i = K_i (u_g − v_i)` (N).
    pub fn forces(&self, gas: &GasSolver, pf: &ParticleFluid, p: &Particles, f: &mut [[f64; 3]]) {
        for i in 0..p.len() {
            for d in 0..3 {
                f[i][d] = pf.k[i] * (pf.u_g[i][d] - p.vel[i][d]);
            }
            if self.settings.formulation == Formulation::PressureGradient {
                let gp = self.pressure_gradient(gas, p.pos[i]);
                let vp = 4.0 / 3.0 * std::f64::consts::PI * p.radius[i].powi(3);
                for d in 0..3 {
                    f[i][d] -= vp * gp[d];
                }
            }
        }
    }

    /// Pressure gradient at `x` from the cell pressures (central differences of the
    /// cell holding `x`, one-sided at walls), Pa/m.
    #[must_use]
    pub fn pressure_gradient(&self, gas: &GasSolver, x: [f64; 3]) -> [f64; 3] {
        let g = &self.grid;
        let c = g.locate(x);
        let ijk = g.ijk(c);
        let p = gas.pressure();
        let mut gp = [0.0; 3];
        for d in 0..g.dims {
            let mut lo = ijk;
            let mut hi = ijk;
            if ijk[d] > 0 {
                lo[d] -= 1;
            }
            if ijk[d] + 1 < g.n[d] {
                hi[d] += 1;
            }
            let span = (hi[d] - lo[d]) as f64 * g.h[d];
            if span > 0.0 {
                gp[d] = (p[g.cell(hi[0], hi[1], hi[2])] - p[g.cell(lo[0], lo[1], lo[2])]) / span;
            }
        }
        gp
    }

    /// The momentum exchange per cell (eq. 7), as the gas solver takes it:
    /// `S_p = Σ_i w_ic K_i (u_g,i − v_i) / V_cell`, `A = Σ_i w_ic K_i / V_cell` and
    /// `b = A u_c − S_p` with `u_c` the gas cell velocity now, so that the sink equals
    /// eq. 7 at the current gas velocity while `A` makes it implicit.
    pub fn exchange(&self, gas: &GasSolver, pf: &ParticleFluid, p: &Particles, ex: &mut Exchange) {
        let v_cell = self.grid.cell_volume();
        let n = self.grid.cells();
        ex.implicit.clear();
        ex.implicit.resize(n, 0.0);
        ex.explicit.clear();
        ex.explicit.resize(n, [0.0; 3]);
        for i in 0..p.len() {
            let (w, m) = self.weights(p.pos[i]);
            for &(c, ww) in &w[..m] {
                let kw = ww * pf.k[i] / v_cell;
                ex.implicit[c] += kw;
                for d in 0..3 {
                    // Accumulate S_p here; converted to b below.
                    ex.explicit[c][d] += kw * (pf.u_g[i][d] - p.vel[i][d]);
                }
            }
        }
        for c in 0..n {
            let uc = gas.cell_velocity(c);
            for d in 0..3 {
                ex.explicit[c][d] = ex.implicit[c] * uc[d] - ex.explicit[c][d];
            }
        }
    }
}

/// The gas momentum source of an exchange at the gas cell velocities,
/// `Σ_c V_c (A_c u_c − b_c)` (N): equal to the sum of the particle drag forces.
#[must_use]
pub fn total_exchange(grid: &Grid, gas: &GasSolver, ex: &Exchange) -> [f64; 3] {
    let v = grid.cell_volume();
    let mut s = [0.0; 3];
    for c in 0..grid.cells() {
        let uc = gas.cell_velocity(c);
        for d in 0..3 {
            s[d] += v * (ex.implicit[c] * uc[d] - ex.explicit[c][d]);
        }
    }
    s
}

/// Errors of the coupling.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CouplingError {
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
}
