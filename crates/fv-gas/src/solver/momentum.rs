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
        self.stress.refresh(&g, &self.u);
        for d in 0..g.dims {
            let mut conv = std::mem::take(&mut self.conv);
            let mut scratch = std::mem::take(&mut self.conv_scratch);
            self.convection_field(d, &mut conv, &mut scratch);
            self.conv_scratch = scratch;
            for k in 0..self.unknown[d].len() {
                let f = self.unknown[d][k].f;
                self.assemble_face(d, k, conv[f], dt, ex);
            }
            self.conv = conv;
        }
    }

    /// The momentum equation of the `k`-th unknown `d`-face, whose net convective
    /// outflow is `conv`.
    /// The density is the face's, from the start of the step, in the new momentum as
    /// in the old one (`eps_f rho_f (u − u_old)/dt` with the porosity's change).
    fn assemble_face(&mut self, d: usize, k: usize, conv: f64, dt: f64, ex: &Exchange) {
        let f = self.unknown[d][k].f;
        let rho = self.density.face[d][f];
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
        self.a_p[d][k] = a_p;
        self.b[d][k] = b;
        self.nb[d][k] = nb;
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

    /// Gauss–Seidel on `a_P u − Σ nb u_nb = b − G ∂p` (old pressure), in face order,
    /// to a relative change of 1e-10 (the correctors re-evaluate the neighbour sums).
    pub(super) fn predictor(&mut self) -> usize {
        let g = self.grid;
        // `b − G ∂p` is fixed over the sweeps; `hs` is free until the first corrector.
        for d in 0..g.dims {
            let (hs, b) = (&mut self.hs[d], &self.b[d]);
            for ((x, hs), &b) in self.unknown[d].iter().zip(hs.iter_mut()).zip(b) {
                let eps_f = self.por.face(d, x.f);
                let gp = grad_p(&self.p, eps_f, x, g.h[d], self.settings.pressure_form);
                *hs = b - gp;
            }
        }
        let mut sweeps = 0;
        for sweep in 1..=200 {
            sweeps = sweep;
            let mut change = 0.0f64;
            let mut scale = 1e-30f64;
            for d in 0..g.dims {
                let (hs, a_p, nb, u) = (&self.hs[d], &self.a_p[d], &self.nb[d], &mut self.u[d]);
                let equations = self.unknown[d].iter().zip(hs).zip(a_p).zip(nb);
                for (((x, &hs), &a_p), nb) in equations {
                    let new = (hs + neighbour_sum(nb, u, x, g.dims == 3)) / a_p;
                    change = change.max((new - u[x.f]).abs());
                    scale = scale.max(new.abs());
                    u[x.f] = new;
                }
            }
            if change <= 1e-10 * scale {
                break;
            }
        }
        sweeps
    }
}

/// `Σ nb u_nb` of the unknown face `x` with neighbour coefficients `nb`, over the
/// velocities `u` of its component (six neighbours in 3D, four in 2D).
#[inline]
pub(super) fn neighbour_sum(nb: &[f64; 6], u: &[f64], x: &Unknown, spatial: bool) -> f64 {
    let mut s = nb[0] * u[x.nbf[0]] + nb[1] * u[x.nbf[1]];
    s += nb[2] * u[x.nbf[2]] + nb[3] * u[x.nbf[3]];
    if spatial {
        s += nb[4] * u[x.nbf[4]] + nb[5] * u[x.nbf[5]];
    }
    s
}

/// The pressure-gradient term `G (p_hi − p_lo)/δ` at the unknown face `x` of a
/// component with cell size `h` (m) and face porosity `eps_f`, for the cell pressures
/// `p`: `δ = h`, or `h/2` to the boundary pressure at an outlet.
#[inline]
pub(super) fn grad_p(p: &[f64], eps_f: f64, x: &Unknown, h: f64, form: PressureForm) -> f64 {
    let gp = if x.hi == usize::MAX {
        (x.p_out - p[x.lo]) / (0.5 * h)
    } else {
        (p[x.hi] - p[x.lo]) / h
    };
    match form {
        PressureForm::Gradient => gp,
        PressureForm::PorosityWeighted => eps_f * gp,
    }
}
