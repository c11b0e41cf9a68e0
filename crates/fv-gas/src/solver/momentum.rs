//! The momentum equation of every unknown face — `a_P u − Σ nb u_nb = b − G ∂p` — its
//! assembly and the predictor that solves it with the old pressure.

use super::GasSolver;
use super::lattice::Unknown;
use crate::{Exchange, PressureForm};

impl GasSolver {
    /// Diagonal `a_P`, source `b` (without the pressure gradient) and implicit
    /// neighbour coefficients of every unknown face, per unit volume.
    pub(super) fn assemble_momentum(&mut self, dt: f64, ex: &Exchange) {
        let g = self.grid;
        for d in 0..g.dims {
            let mut conv = std::mem::take(&mut self.conv);
            let mut ext = std::mem::take(&mut self.ext);
            self.convection_field(d, &mut conv, &mut ext);
            self.ext = ext;
            for k in 0..self.unknown[d].len() {
                let f = self.unknown[d][k].f;
                self.assemble_face(d, k, conv[f], dt, ex);
            }
            self.conv = conv;
        }
    }

    /// The momentum equation of the `k`-th unknown `d`-face, whose net convective
    /// outflow is `conv`.
    fn assemble_face(&mut self, d: usize, k: usize, conv: f64, dt: f64, ex: &Exchange) {
        let rho = self.settings.rho;
        let f = self.unknown[d][k].f;
        let eps_f = self.por.face(d, f);
        let eps_f_old = self.por.face_old[d][f];
        let (a_ex, b_ex) = self.face_exchange(d, k, ex);
        let mut a_p = eps_f * rho / dt + a_ex;
        let mut b = eps_f_old * rho * self.u[d][f] / dt - conv
            + eps_f * rho * self.settings.gravity[d]
            + b_ex
            + self.explicit_stress(d, k);
        let mut nb = [0.0; 6];
        self.add_diffusion(d, k, &mut a_p, &mut b, &mut nb);
        self.a_p[d][f] = a_p;
        self.b[d][f] = b;
        self.nb[d][f] = nb;
    }

    /// The exchange `(A, b_d)` at the `k`-th unknown `d`-face: the mean of its two
    /// cells, or the cell below at an outlet.
    fn face_exchange(&self, d: usize, k: usize, ex: &Exchange) -> (f64, f64) {
        let x = &self.unknown[d][k];
        if x.hi == usize::MAX {
            (ex.implicit[x.lo], ex.explicit[x.lo][d])
        } else {
            (
                0.5 * (ex.implicit[x.lo] + ex.implicit[x.hi]),
                0.5 * (ex.explicit[x.lo][d] + ex.explicit[x.hi][d]),
            )
        }
    }

    /// `Σ nb u_nb` of an unknown face of component `d`.
    #[inline]
    pub(super) fn neighbour_sum(&self, d: usize, x: &Unknown) -> f64 {
        let nb = &self.nb[d][x.f];
        let u = &self.u[d];
        let mut s = nb[0] * u[x.nbf[0]] + nb[1] * u[x.nbf[1]];
        s += nb[2] * u[x.nbf[2]] + nb[3] * u[x.nbf[3]];
        if self.grid.dims == 3 {
            s += nb[4] * u[x.nbf[4]] + nb[5] * u[x.nbf[5]];
        }
        s
    }

    /// The pressure-gradient term `G (p_hi − p_lo)/δ` at an unknown face.
    #[inline]
    pub(super) fn grad_p(&self, d: usize, x: &Unknown) -> f64 {
        let gp = if x.hi == usize::MAX {
            (x.p_out - self.p[x.lo]) / (0.5 * self.grid.h[d])
        } else {
            (self.p[x.hi] - self.p[x.lo]) / self.grid.h[d]
        };
        match self.settings.pressure_form {
            PressureForm::Gradient => gp,
            PressureForm::PorosityWeighted => self.por.face(d, x.f) * gp,
        }
    }

    /// Gauss–Seidel on `a_P u − Σ nb u_nb = b − G ∂p` (old pressure), in face order,
    /// to a relative change of 1e-10 (the correctors re-evaluate the neighbour sums).
    pub(super) fn predictor(&mut self) -> usize {
        let g = self.grid;
        // `b − G ∂p` is fixed over the sweeps; `hs` is free until the first corrector.
        for d in 0..g.dims {
            for k in 0..self.unknown[d].len() {
                let x = self.unknown[d][k];
                self.hs[d][x.f] = self.b[d][x.f] - self.grad_p(d, &x);
            }
        }
        let mut sweeps = 0;
        for sweep in 1..=200 {
            sweeps = sweep;
            let mut change = 0.0f64;
            let mut scale = 1e-30f64;
            for d in 0..g.dims {
                for k in 0..self.unknown[d].len() {
                    let x = self.unknown[d][k];
                    let new = (self.hs[d][x.f] + self.neighbour_sum(d, &x)) / self.a_p[d][x.f];
                    change = change.max((new - self.u[d][x.f]).abs());
                    scale = scale.max(new.abs());
                    self.u[d][x.f] = new;
                }
            }
            if change <= 1e-10 * scale {
                break;
            }
        }
        sweeps
    }
}
