//! The PISO corrector: the pressure equation from continuity, and the velocity update.
//!
//! Continuity of cell `P` with `u_f = H_f/a_P − G ∂p/a_P` on the unknown faces,
//! `F_f = eps_f A_f u_f` the volume flux out through face `f` and `rho_f` its density:
//!
//! ```text
//! constant:  Σ_f c_f (p_P − p_nb) = −V (eps_P − eps_P,old)/dt − Σ_f eps_f A_f H_f/a_P
//! ideal gas: V eps_P psi p_P / dt + Σ_f rho_f c_f (p_P − p_nb)
//!              = −V (eps_P psi p_ref − eps_P,old rho_P,old)/dt − Σ_f rho_f eps_f A_f H_f/a_P
//! ```
//!
//! with `c_f = eps_f A_f G/(a_P δ)` (known fluxes through inlets counted with `H`). The
//! ideal gas's is `V ∂(eps rho)/∂t + Σ_f rho_f F_f = 0` (the seed's eq. 3) with
//! `rho_P = psi (p_ref + p_P)` implicit in the new pressure and `rho_f` of the start of
//! the step — the compressible pressure equation of OpenFOAM's rhoPimpleFoam (its
//! `psi correction(ddt(p))` term is exact here: `rho` is linear in `p`), whose face
//! densities OpenFOAM re-interpolates before each corrector; here they are held over
//! the step, which keeps one factorisation per step. Its compressibility term is one
//! more positive diagonal: the matrix stays symmetric positive definite on the same
//! pattern (no reference cell is pinned in a closed domain: the diagonal fixes the
//! pressure level, as the gas mass in the box does).

use super::GasSolver;
use super::momentum::{grad_p, neighbour_sum};
use crate::{DensityModel, GasError, PressureForm};

impl GasSolver {
    /// The pressure matrix of the step, factorised (or its preconditioner renewed): it
    /// depends on `a_P` and the porosity and density of the step, not on the
    /// velocities, so all correctors share it (and it is refactorised only when a
    /// coefficient changed).
    pub(super) fn assemble_pressure_matrix(&mut self, dt: f64) -> Result<(), GasError> {
        let vol = self.grid.cell_volume();
        if self.density.compressible() {
            let psi = self.density.psi;
            for (diag, &eps) in self.diag_extra.iter_mut().zip(&self.por.eps) {
                *diag = vol * eps * psi / dt;
            }
        } else {
            self.diag_extra.fill(0.0);
        }
        for d in 0..self.grid.dims {
            self.add_unknown_coefficients(d);
        }
        if !self.bnd.has_outlet && !self.density.compressible() {
            // A closed domain: pin the first cell to 0 as the pressure reference.
            let mean = self.link_coef.iter().sum::<f64>() / self.link_coef.len().max(1) as f64;
            self.diag_extra[0] += mean;
        }
        self.pressure.set(&self.link_coef, &self.diag_extra)
    }

    /// The pressure coefficients of the unknown `d`-faces: `c_f` of each link (every
    /// link is an interior face, so each is written), the outlets' Dirichlet diagonal.
    fn add_unknown_coefficients(&mut self, d: usize) {
        let g = self.grid;
        let area = g.face_area(d);
        for k in 0..self.unknown[d].len() {
            let x = self.unknown[d][k];
            let eps_f = self.por.face(d, x.f);
            let gform = match self.settings.pressure_form {
                PressureForm::Gradient => 1.0,
                PressureForm::PorosityWeighted => eps_f,
            };
            let w = self.flux_weight(d, x.f);
            if x.hi == usize::MAX {
                let c_o = w * (eps_f * area * gform / (self.a_p[d][k] * 0.5 * g.h[d]));
                self.diag_extra[x.lo] += c_o;
                self.p_coef[d][k] = c_o;
            } else {
                let c = w * (eps_f * area * gform / (self.a_p[d][k] * g.h[d]));
                self.link_coef[self.face_link[d][x.f]] = c;
                self.p_coef[d][k] = c;
            }
        }
    }

    /// One PISO corrector with the pressure matrix of the step:
    /// `H = b + Σ nb u_nb` from the current velocities, the pressure equation's
    /// right-hand side and its solution (an iterative solver starts from the last
    /// pressure), then `u = (H − G ∂p)/a_P`.
    pub(super) fn correct(&mut self, dt: f64) -> Result<(), GasError> {
        let g = self.grid;
        for d in 0..g.dims {
            let (hs, b, a_p, nb, u) = (
                &mut self.hs[d],
                &self.b[d],
                &self.a_p[d],
                &self.nb[d],
                &self.u[d],
            );
            let equations = self.unknown[d]
                .iter()
                .zip(hs.iter_mut())
                .zip(b)
                .zip(a_p)
                .zip(nb);
            for ((((x, hs), &b), &a_p), nb) in equations {
                *hs = (b + neighbour_sum(nb, u, x, g.dims == 3)) / a_p;
            }
        }
        self.assemble_pressure_rhs(dt);
        self.pressure.solve(&self.rhs, &mut self.p)?;
        let form = self.settings.pressure_form;
        for d in 0..g.dims {
            let (u, hs, a_p) = (&mut self.u[d], &self.hs[d], &self.a_p[d]);
            for ((x, &hs), &a_p) in self.unknown[d].iter().zip(hs).zip(a_p) {
                let gp = grad_p(&self.p, self.por.face(d, x.f), x, g.h[d], form);
                u[x.f] = hs - gp / a_p;
            }
        }
        Ok(())
    }

    /// The right-hand side of the pressure equation from continuity with
    /// `u = H/a_P − G ∂p/a_P` on the unknown faces: porosity change, prescribed and `H`
    /// fluxes, the outlets' boundary pressure.
    fn assemble_pressure_rhs(&mut self, dt: f64) {
        let g = self.grid;
        let vol = g.cell_volume();
        if self.density.compressible() {
            self.add_compressibility(dt);
        } else {
            for c in 0..g.cells() {
                self.rhs[c] = -vol * (self.por.eps[c] - self.por.eps_old[c]) / dt;
            }
        }
        for d in 0..g.dims {
            self.add_prescribed_fluxes(d);
            self.add_unknown_fluxes(d);
        }
    }

    /// The ideal gas's `V ∂(eps rho)/∂t` with `rho = psi (p_ref + p)`: the rest of it
    /// beside its part in the new pressure (on the diagonal), on the right-hand side.
    fn add_compressibility(&mut self, dt: f64) {
        let vol = self.grid.cell_volume();
        let DensityModel::IdealGas { p_ref, .. } = self.density.model else {
            return;
        };
        let psi = self.density.psi;
        for c in 0..self.grid.cells() {
            let (eps, eps_old) = (self.por.eps[c], self.por.eps_old[c]);
            self.rhs[c] = -vol * (eps * psi * p_ref - eps_old * self.density.cell_old[c]) / dt;
        }
    }

    /// The fluxes through the fixed `d`-faces (walls, inlets) into the right-hand side.
    fn add_prescribed_fluxes(&mut self, d: usize) {
        let area = self.grid.face_area(d);
        for face in &self.fixed[d] {
            let flux = self.flux_weight(d, face.f) * (face.eps * area * self.u[d][face.f]);
            if let Some(c) = face.below {
                self.rhs[c] -= flux;
            }
            if let Some(c) = face.above {
                self.rhs[c] += flux;
            }
        }
    }

    /// The `H` fluxes of the unknown `d`-faces into the right-hand side, and at an
    /// outlet its pressure's part (with the coefficient of the step's matrix).
    fn add_unknown_fluxes(&mut self, d: usize) {
        let area = self.grid.face_area(d);
        for k in 0..self.unknown[d].len() {
            let x = self.unknown[d][k];
            let eps_f = self.por.face(d, x.f);
            let w = self.flux_weight(d, x.f);
            let flux_h = w * (eps_f * area * self.hs[d][k]);
            self.rhs[x.lo] -= flux_h;
            if x.hi == usize::MAX {
                self.rhs[x.lo] += self.p_coef[d][k] * x.p_out;
            } else {
                self.rhs[x.hi] += flux_h;
            }
        }
    }

    /// Largest relative mass imbalance over cells: `|Σ_f eps_f A_f u_f + V ∂eps/∂t|`
    /// with a constant density, relative to the largest of its terms;
    /// `|Σ_f rho_f eps_f A_f u_f + V ∂(eps rho)/∂t|` for the ideal gas (with the new
    /// cell densities), relative to the largest face mass flux or stored mass rate
    /// `V eps rho/dt` (now or a step ago).
    pub(super) fn mass_residual(&mut self, dt: f64) -> f64 {
        let mut flux = std::mem::take(&mut self.face_flux);
        self.face_fluxes(&mut flux);
        let worst = self.worst_imbalance(&flux, dt);
        self.face_flux = flux;
        worst
    }

    /// The mass (ideal gas) or volume flux `rho_f eps_f A_f u_f` of every face into
    /// `flux`, per component.
    fn face_fluxes(&self, flux: &mut [Vec<f64>; 3]) {
        let g = &self.grid;
        for (d, flux) in flux.iter_mut().enumerate().take(g.dims) {
            let area = g.face_area(d);
            let (eps, u) = (&self.por.face[d], &self.u[d]);
            flux.clear();
            if self.density.compressible() {
                let rho = &self.density.face[d];
                let faces = rho.iter().zip(eps).zip(u);
                flux.extend(faces.map(|((&w, &eps), &u)| w * (eps * area * u)));
            } else {
                // Weight 1 (volume fluxes): the product is unchanged by it.
                flux.extend(eps.iter().zip(u).map(|(&eps, &u)| eps * area * u));
            }
        }
    }

    /// [`GasSolver::mass_residual`] of the face fluxes `flux`.
    fn worst_imbalance(&self, flux: &[Vec<f64>; 3], dt: f64) -> f64 {
        let g = &self.grid;
        let vol = g.cell_volume();
        let mut worst = 0.0f64;
        let (rho, rho_old) = (&self.density.cell, &self.density.cell_old);
        for (c, faces) in self.cell_faces.iter().enumerate() {
            let (mut net, mut scale) = if self.density.compressible() {
                let (now, before) = (self.por.eps[c] * rho[c], self.por.eps_old[c] * rho_old[c]);
                // The stored masses are large against their change: what round-off
                // leaves of the balance is relative to them.
                (vol * (now - before) / dt, vol * now.max(before) / dt)
            } else {
                let net = vol * (self.por.eps[c] - self.por.eps_old[c]) / dt;
                (net, net.abs())
            };
            for (flux, &[fl, fh]) in flux.iter().zip(faces).take(g.dims) {
                let (out, inn) = (flux[fh], flux[fl]);
                net += out - inn;
                scale = scale.max(out.abs()).max(inn.abs());
            }
            if scale > 0.0 {
                worst = worst.max(net.abs() / scale);
            }
        }
        worst
    }
}

impl GasSolver {
    /// Net mass flow out through the boundary faces (kg/s): outlets and inlets, with
    /// the face densities of the step (walls carry none).
    pub(super) fn boundary_outflow_rate(&self) -> f64 {
        let g = &self.grid;
        let mut out = 0.0;
        for d in 0..g.dims {
            let area = g.face_area(d);
            for x in &self.unknown[d] {
                if x.hi == usize::MAX {
                    let rho = self.density.face[d][x.f];
                    out += rho * self.por.face(d, x.f) * area * self.u[d][x.f];
                }
            }
            for x in &self.fixed[d] {
                let rho = self.density.face[d][x.f];
                let flux = rho * x.eps * area * self.u[d][x.f];
                match (x.below, x.above) {
                    (Some(_), None) => out += flux,
                    (None, Some(_)) => out -= flux,
                    _ => {}
                }
            }
        }
        out
    }
}
