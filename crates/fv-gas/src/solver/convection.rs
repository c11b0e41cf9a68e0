//! Explicit convection of `rho eps u_d` through the faces of each velocity control
//! volume, with the upwind or van Leer reconstruction.

use super::GasSolver;
use super::boundary::Tangential;
use crate::Convection;

fn van_leer(r: f64) -> f64 {
    (r + r.abs()) / (1.0 + r.abs())
}

impl GasSolver {
    /// Net convective outflow per unit volume of every unknown `d`-face into `conv`
    /// (zero on fixed faces).
    pub(super) fn convection_field(&self, d: usize, conv: &mut Vec<f64>) {
        let g = &self.grid;
        let nf = g.face_dims(d);
        conv.clear();
        conv.resize(g.faces(d), 0.0);
        for k in 0..nf[2] {
            for j in 0..nf[1] {
                for i in 0..nf[0] {
                    let f = g.face(d, i, j, k);
                    if self.bnd.kinds[d][f].is_fixed() {
                        continue;
                    }
                    let p = [i, j, k];
                    conv[f] = (0..g.dims).map(|e| self.convection_term(d, e, p, f)).sum();
                }
            }
        }
    }

    /// Velocity component `d` at lattice point `p + s e_e`, if inside the lattice; else
    /// the boundary value (tangential) or `None` (beyond a normal boundary).
    fn lattice_value(&self, d: usize, e: usize, p: [usize; 3], f: usize, s: isize) -> Option<f64> {
        let nf = self.grid.face_dims(d);
        let q = p[e] as isize + s;
        if q >= 0 && q < nf[e] as isize {
            let mut r = p;
            r[e] = q as usize;
            return Some(self.u[d][self.grid.face(d, r[0], r[1], r[2])]);
        }
        if e == d {
            return None;
        }
        match self.bnd.beyond[d][f][2 * e + usize::from(q >= 0)] {
            Tangential::Value(v) => Some(v),
            Tangential::ZeroGradient => Some(self.u[d][f]),
        }
    }

    /// The mass flux `rho eps u_e` (per unit area) through the control-volume face of
    /// the `d`-face at `p` between lattice rows `lo_row` and `lo_row + 1` along `e`, or
    /// `None` where that face is on a boundary normal to `d` (no flux is convected).
    fn mass_flux(&self, d: usize, e: usize, p: [usize; 3], lo_row: isize) -> Option<f64> {
        let g = &self.grid;
        let rho = self.settings.rho;
        if e == d {
            // At the centre of the cell between faces lo_row and lo_row + 1.
            let mut c = p;
            c[d] = lo_row as usize;
            let mut hi = c;
            hi[d] += 1;
            let um = 0.5
                * (self.u[d][g.face(d, c[0], c[1], c[2])]
                    + self.u[d][g.face(d, hi[0], hi[1], hi[2])]);
            Some(rho * self.por.eps[g.index(c[0], c[1], c[2])] * um)
        } else {
            // At the e-face row lo_row + 1, between the cells p[d] - 1 and p[d].
            if p[d] == 0 || p[d] >= g.n[d] {
                return None;
            }
            let row = (lo_row + 1) as usize;
            let mut c0 = p;
            c0[d] = p[d] - 1;
            c0[e] = row;
            let mut c1 = p;
            c1[e] = row;
            let ue = 0.5
                * (self.u[e][g.face(e, c0[0], c0[1], c0[2])]
                    + self.u[e][g.face(e, c1[0], c1[1], c1[2])]);
            Some(rho * self.por.edge(d, e, p, lo_row) * ue)
        }
    }

    /// Net convective outflow of `rho eps u_d` from the control volume of the `d`-face at
    /// `p`, per unit volume, through its two faces normal to `e`.
    fn convection_term(&self, d: usize, e: usize, p: [usize; 3], f: usize) -> f64 {
        let g = &self.grid;
        let mut net = 0.0;
        for s in [-1isize, 1] {
            // CV face between lattice points p and p + s e_e; `lo_row` is the lower one.
            let lo_row = if s < 0 {
                p[e] as isize - 1
            } else {
                p[e] as isize
            };
            if e == d && lo_row < 0 {
                continue;
            }
            if e == d && lo_row as usize >= g.n[d] {
                // Beyond an outlet: zero gradient, the face's own momentum leaves.
                if matches!(
                    self.bnd.kinds[d][f],
                    super::boundary::FaceKind::Outlet { .. }
                ) {
                    let uo = self.u[d][f];
                    net += self.settings.rho * self.por.face(d, f) * uo.max(0.0) * uo / g.h[e];
                }
                continue;
            }
            let Some(m) = self.mass_flux(d, e, p, lo_row) else {
                continue;
            };
            if let Some(phi) = self.reconstruct(d, e, p, f, s, m) {
                net += s as f64 * m * phi / g.h[e];
            }
        }
        net
    }

    /// The convected `u_d` at the control-volume face on side `s` along `e` carrying the
    /// mass flux `m`: the upwind value, corrected by the van Leer limiter if chosen.
    fn reconstruct(
        &self,
        d: usize,
        e: usize,
        p: [usize; 3],
        f: usize,
        s: isize,
        m: f64,
    ) -> Option<f64> {
        // Points along e: the CV face lies between `left` (= lo side) and `right`.
        let (left, right) = if s < 0 { (-1isize, 0isize) } else { (0, 1) };
        let (up, down, far) = if m >= 0.0 {
            (left, right, left - 1)
        } else {
            (right, left, right + 1)
        };
        let phi_u = self.lattice_value(d, e, p, f, up)?;
        let phi_d = self.lattice_value(d, e, p, f, down)?;
        let mut phi = phi_u;
        if self.settings.convection == Convection::VanLeer
            && let Some(phi_uu) = self.lattice_value(d, e, p, f, far)
        {
            let den = phi_d - phi_u;
            if den != 0.0 {
                phi += 0.5 * van_leer((phi_u - phi_uu) / den) * den;
            }
        }
        Some(phi)
    }
}
