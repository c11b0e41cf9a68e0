//! The implicit Laplacian `∇·(eps mu ∇u_d)` of each unknown face: where its six
//! neighbour coefficients come from, found once from the classified boundary
//! ([`DiffusionStencils::new`]), and their assembly each step.

use super::GasSolver;
use super::boundary::{Boundary, Tangential};
use super::lattice::Unknown;
use super::porosity::Porosity;
use crate::Grid;

/// One neighbour of an unknown face's diffusion stencil.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Neighbour {
    /// None: beyond a boundary normal to the component (zero gradient at an outlet).
    Nothing,
    /// Along the component: the coefficient from the porosity of `cell`; the neighbour
    /// `face` is solved for, or `fixed` (its known velocity goes to the source).
    Along {
        cell: usize,
        face: usize,
        fixed: bool,
    },
    /// Across the component: the coefficient from the porosity of edge `edge`; the
    /// neighbour is solved for (`Inside`), or lies beyond a side with that condition.
    Across { edge: usize, beyond: Beyond },
}

/// What lies across an edge.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Beyond {
    Inside,
    Wall(f64),
    ZeroGradient,
}

/// The diffusion stencils of every unknown face, per component.
#[derive(Debug, Clone)]
pub(crate) struct DiffusionStencils {
    /// Per component: `2 dims` neighbours per unknown face (slot `2 e + side`), in
    /// unknown order.
    slots: [Vec<Neighbour>; 3],
}

impl DiffusionStencils {
    /// The stencils of every unknown face of `grid` (classified by `bnd`).
    pub fn new(grid: &Grid, bnd: &Boundary, por: &Porosity, unknown: &[Vec<Unknown>; 3]) -> Self {
        let mut slots: [Vec<Neighbour>; 3] = Default::default();
        for d in 0..grid.dims {
            for x in &unknown[d] {
                let p = lattice_point(grid, d, x.f);
                for e in 0..grid.dims {
                    for s in [-1isize, 1] {
                        slots[d].push(neighbour(grid, bnd, por, d, e, p, x.f, s));
                    }
                }
            }
        }
        Self { slots }
    }
}

fn lattice_point(grid: &Grid, d: usize, f: usize) -> [usize; 3] {
    let nf = grid.face_dims(d);
    [f % nf[0], (f / nf[0]) % nf[1], f / (nf[0] * nf[1])]
}

/// The neighbour on side `s` along `e` of the `d`-face `f` at `p`.
#[allow(clippy::too_many_arguments)]
fn neighbour(
    g: &Grid,
    bnd: &Boundary,
    por: &Porosity,
    d: usize,
    e: usize,
    p: [usize; 3],
    f: usize,
    s: isize,
) -> Neighbour {
    let q = p[e] as isize + s;
    if e == d {
        if q < 0 || q >= g.face_dims(d)[e] as isize {
            return Neighbour::Nothing;
        }
        let mut c = p;
        c[e] = if s < 0 { q as usize } else { p[e] };
        let mut r = p;
        r[e] = q as usize;
        let face = g.face(d, r[0], r[1], r[2]);
        return Neighbour::Along {
            cell: g.index(c[0], c[1], c[2]),
            face,
            fixed: bnd.kinds[d][face].is_fixed(),
        };
    }
    let lo_row = if s < 0 {
        p[e] as isize - 1
    } else {
        p[e] as isize
    };
    let beyond = if q >= 0 && q < g.n[e] as isize {
        Beyond::Inside
    } else {
        match bnd.beyond[d][f][2 * e + usize::from(s > 0)] {
            Tangential::Value(v) => Beyond::Wall(v),
            Tangential::ZeroGradient => Beyond::ZeroGradient,
        }
    };
    Neighbour::Across {
        edge: por.edge_index(d, e, p, lo_row).1,
        beyond,
    }
}

impl GasSolver {
    /// Adds the implicit Laplacian of the `k`-th unknown `d`-face to `a_P`, `b` (known
    /// boundary values) and the neighbour coefficients.
    #[inline]
    pub(super) fn add_diffusion(
        &self,
        d: usize,
        k: usize,
        a_p: &mut f64,
        b: &mut f64,
        nb: &mut [f64; 6],
    ) {
        let g = &self.grid;
        let mu = self.settings.mu;
        let per_face = 2 * g.dims;
        let slots = &self.diffusion.slots[d][k * per_face..(k + 1) * per_face];
        for (slot, neighbour) in slots.iter().enumerate() {
            let e = slot / 2;
            let h2 = g.h[e] * g.h[e];
            match *neighbour {
                Neighbour::Nothing => {}
                Neighbour::Along { cell, face, fixed } => {
                    let coef = self.por.eps[cell] * mu / h2;
                    *a_p += coef;
                    if fixed {
                        *b += coef * self.u[d][face];
                    } else {
                        nb[slot] = coef;
                    }
                }
                Neighbour::Across { edge, beyond } => {
                    let coef = self.por.edges(d, e)[edge] * mu / h2;
                    match beyond {
                        Beyond::Inside => {
                            *a_p += coef;
                            nb[slot] = coef;
                        }
                        Beyond::Wall(v) => {
                            *a_p += 2.0 * coef;
                            *b += 2.0 * coef * v;
                        }
                        Beyond::ZeroGradient => {}
                    }
                }
            }
        }
    }
}
