//! The PISO corrector: the pressure equation from continuity, and the velocity update.

use super::GasSolver;
use super::momentum::{grad_p, neighbour_sum};
use crate::{GasError, PressureForm};

impl GasSolver {
    /// One PISO corrector: `H = b + Σ nb u_nb` from the current velocities, the pressure
    /// equation, then `u = (H − G ∂p)/a_P`.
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
            for x in &self.unknown[d] {
                hs[x.f] = (b[x.f] + neighbour_sum(&nb[x.f], u, x, g.dims == 3)) / a_p[x.f];
            }
        }
        self.assemble_pressure(dt);
        self.pressure.set(&self.link_coef, &self.diag_extra)?;
        self.p.copy_from_slice(&self.rhs);
        self.pressure.solve(&mut self.p);
        let form = self.settings.pressure_form;
        for d in 0..g.dims {
            let (u, hs, a_p) = (&mut self.u[d], &self.hs[d], &self.a_p[d]);
            for x in &self.unknown[d] {
                let gp = grad_p(&self.p, self.por.face(d, x.f), x, g.h[d], form);
                u[x.f] = hs[x.f] - gp / a_p[x.f];
            }
        }
        Ok(())
    }

    /// The pressure equation from continuity with `u = H/a_P − G ∂p/a_P` on the unknown
    /// faces: link coefficients, the outlets' extra diagonal, and the right-hand side
    /// (porosity change, prescribed and `H` fluxes).
    fn assemble_pressure(&mut self, dt: f64) {
        let g = self.grid;
        let vol = g.cell_volume();
        self.link_coef.iter_mut().for_each(|c| *c = 0.0);
        self.diag_extra.iter_mut().for_each(|c| *c = 0.0);
        for c in 0..g.cells() {
            self.rhs[c] = -vol * (self.por.eps[c] - self.por.eps_old[c]) / dt;
        }
        for d in 0..g.dims {
            self.add_prescribed_fluxes(d);
            self.add_unknown_fluxes(d);
        }
        if !self.bnd.has_outlet {
            // A closed domain: pin the first cell to 0 as the pressure reference.
            let mean = self.link_coef.iter().sum::<f64>() / self.link_coef.len().max(1) as f64;
            self.diag_extra[0] += mean;
        }
    }

    /// The fluxes through the fixed `d`-faces (walls, inlets) into the right-hand side.
    fn add_prescribed_fluxes(&mut self, d: usize) {
        let area = self.grid.face_area(d);
        for face in &self.fixed[d] {
            let flux = face.eps * area * self.u[d][face.f];
            if let Some(c) = face.below {
                self.rhs[c] -= flux;
            }
            if let Some(c) = face.above {
                self.rhs[c] += flux;
            }
        }
    }

    /// The `H` fluxes of the unknown `d`-faces into the right-hand side, and their
    /// pressure coefficients (links, or the outlet's Dirichlet diagonal).
    fn add_unknown_fluxes(&mut self, d: usize) {
        let g = self.grid;
        let area = g.face_area(d);
        for k in 0..self.unknown[d].len() {
            let x = self.unknown[d][k];
            let eps_f = self.por.face(d, x.f);
            let gform = match self.settings.pressure_form {
                PressureForm::Gradient => 1.0,
                PressureForm::PorosityWeighted => eps_f,
            };
            let flux_h = eps_f * area * self.hs[d][x.f];
            self.rhs[x.lo] -= flux_h;
            if x.hi == usize::MAX {
                let c_o = eps_f * area * gform / (self.a_p[d][x.f] * 0.5 * g.h[d]);
                self.diag_extra[x.lo] += c_o;
                self.rhs[x.lo] += c_o * x.p_out;
            } else {
                self.rhs[x.hi] += flux_h;
                self.link_coef[self.face_link[d][x.f]] =
                    eps_f * area * gform / (self.a_p[d][x.f] * g.h[d]);
            }
        }
    }

    /// Largest relative mass imbalance `|Σ_f eps_f A_f u_f + V ∂eps/∂t|` over cells.
    pub(super) fn mass_residual(&self, dt: f64) -> f64 {
        let g = &self.grid;
        let vol = g.cell_volume();
        let mut worst = 0.0f64;
        for c in 0..g.cells() {
            let [i, j, k] = g.ijk(c);
            let mut net = vol * (self.por.eps[c] - self.por.eps_old[c]) / dt;
            let mut scale = net.abs();
            for d in 0..g.dims {
                let area = g.face_area(d);
                let mut hi = [i, j, k];
                hi[d] += 1;
                let fl = g.face(d, i, j, k);
                let fh = g.face(d, hi[0], hi[1], hi[2]);
                let out = self.por.face(d, fh) * area * self.u[d][fh];
                let inn = self.por.face(d, fl) * area * self.u[d][fl];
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
