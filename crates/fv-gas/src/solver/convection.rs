//! Explicit convection of `rho eps u_d` through the faces of each velocity control
//! volume, with the upwind or van Leer reconstruction.

use super::GasSolver;
use super::boundary::{FaceKind, Tangential};
use crate::{Convection, Grid};

fn van_leer(r: f64) -> f64 {
    (r + r.abs()) / (1.0 + r.abs())
}

/// Lengths and strides of the lattice of one velocity component's faces, so that a
/// neighbour along an axis is one addition away.
#[derive(Debug, Clone, Copy)]
struct FaceLattice {
    len: [usize; 3],
    stride: [usize; 3],
}

impl FaceLattice {
    fn new(grid: &Grid, d: usize) -> Self {
        let len = grid.face_dims(d);
        Self {
            len,
            stride: [1, len[0], len[0] * len[1]],
        }
    }

    /// The lattice point of face `f`.
    #[inline]
    fn point(&self, f: usize) -> [usize; 3] {
        [
            f % self.len[0],
            (f / self.len[0]) % self.len[1],
            f / self.stride[2],
        ]
    }
}

/// The control volume being convected: the `d`-face `f` at lattice point `p`, and the
/// direction `e` of the two control-volume faces at hand.
#[derive(Debug, Clone, Copy)]
struct Site {
    d: usize,
    e: usize,
    p: [usize; 3],
    f: usize,
}

impl GasSolver {
    /// Net convective outflow per unit volume of every unknown `d`-face into `conv`
    /// (zero on fixed faces).
    pub(super) fn convection_field(&self, d: usize, conv: &mut Vec<f64>) {
        let g = &self.grid;
        let lattices: [FaceLattice; 3] = std::array::from_fn(|e| FaceLattice::new(g, e));
        conv.clear();
        conv.resize(g.faces(d), 0.0);
        for x in &self.unknown[d] {
            let p = lattices[d].point(x.f);
            conv[x.f] = (0..g.dims)
                .map(|e| self.convection_term(&lattices, &Site { d, e, p, f: x.f }))
                .sum();
        }
    }

    /// Net convective outflow of `rho eps u_d` from the control volume of the `d`-face at
    /// `p`, per unit volume, through its two faces normal to `e`.
    fn convection_term(&self, lat: &[FaceLattice; 3], at: &Site) -> f64 {
        let &Site { d, e, p, f } = at;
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
                if matches!(self.bnd.kinds[d][f], FaceKind::Outlet { .. }) {
                    let uo = self.u[d][f];
                    net += self.settings.rho * self.por.face(d, f) * uo.max(0.0) * uo / g.h[e];
                }
                continue;
            }
            let Some(m) = self.mass_flux(lat, at, lo_row) else {
                continue;
            };
            if let Some(phi) = self.reconstruct(&lat[d], at, s, m) {
                net += s as f64 * m * phi / g.h[e];
            }
        }
        net
    }

    /// The mass flux `rho eps u_e` (per unit area) through the control-volume face
    /// between lattice rows `lo_row` and `lo_row + 1` along `e`, or `None` where that
    /// face is on a boundary normal to `d` (no flux is convected).
    #[inline]
    fn mass_flux(&self, lat: &[FaceLattice; 3], at: &Site, lo_row: isize) -> Option<f64> {
        let &Site { d, e, p, f } = at;
        let g = &self.grid;
        let rho = self.settings.rho;
        if e == d {
            // At the centre of the cell between faces lo_row and lo_row + 1.
            let stride = lat[d].stride[d];
            let below = (f as isize + (lo_row - p[d] as isize) * stride as isize) as usize;
            let um = 0.5 * (self.u[d][below] + self.u[d][below + stride]);
            let mut c = p;
            c[d] = lo_row as usize;
            Some(rho * self.por.eps[g.index(c[0], c[1], c[2])] * um)
        } else {
            // At the e-face row lo_row + 1, between the cells p[d] - 1 and p[d].
            if p[d] == 0 || p[d] >= g.n[d] {
                return None;
            }
            let mut c1 = p;
            c1[e] = (lo_row + 1) as usize;
            let f1 = g.face(e, c1[0], c1[1], c1[2]);
            let f0 = f1 - lat[e].stride[d];
            let ue = 0.5 * (self.u[e][f0] + self.u[e][f1]);
            Some(rho * self.por.edge(d, e, p, lo_row) * ue)
        }
    }

    /// The convected `u_d` at the control-volume face on side `s` along `e` carrying the
    /// mass flux `m`: the upwind value, corrected by the van Leer limiter if chosen.
    #[inline]
    fn reconstruct(&self, lat: &FaceLattice, at: &Site, s: isize, m: f64) -> Option<f64> {
        // Points along e: the CV face lies between `left` (= lo side) and `right`.
        let (left, right) = if s < 0 { (-1isize, 0isize) } else { (0, 1) };
        let (up, down, far) = if m >= 0.0 {
            (left, right, left - 1)
        } else {
            (right, left, right + 1)
        };
        let phi_u = self.lattice_value(lat, at, up)?;
        let phi_d = self.lattice_value(lat, at, down)?;
        let mut phi = phi_u;
        if self.settings.convection == Convection::VanLeer
            && let Some(phi_uu) = self.lattice_value(lat, at, far)
        {
            let den = phi_d - phi_u;
            if den != 0.0 {
                phi += 0.5 * van_leer((phi_u - phi_uu) / den) * den;
            }
        }
        Some(phi)
    }

    /// Velocity component `d` at lattice point `p + s e_e`, if inside the lattice; else
    /// the boundary value (tangential) or `None` (beyond a normal boundary).
    #[inline]
    fn lattice_value(&self, lat: &FaceLattice, at: &Site, s: isize) -> Option<f64> {
        let &Site { d, e, p, f } = at;
        let q = p[e] as isize + s;
        if q >= 0 && q < lat.len[e] as isize {
            return Some(self.u[d][(f as isize + s * lat.stride[e] as isize) as usize]);
        }
        if e == d {
            return None;
        }
        match self.bnd.beyond[d][f][2 * e + usize::from(q >= 0)] {
            Tangential::Value(v) => Some(v),
            Tangential::ZeroGradient => Some(self.u[d][f]),
        }
    }
}
