//! The unknowns of the velocity lattice and the links of the pressure matrix, built once
//! from the classified face kinds.

use super::boundary::FaceKind;
use crate::Grid;

/// An unknown face of the velocity lattice, with what its equation touches.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Unknown {
    /// Face index.
    pub f: usize,
    /// Unknown neighbour faces along −x, +x, −y, +y, −z, +z; where there is none, the
    /// face itself, whose neighbour coefficient is then 0 (a branch-free sum).
    pub nbf: [usize; 6],
    /// Cell below (along the face's normal) and above (`usize::MAX` at an outlet).
    pub lo: usize,
    pub hi: usize,
    /// The boundary pressure (Pa) at an outlet face, else 0.
    pub p_out: f64,
}

/// The unknown `d`-faces (all but the fixed ones), in face order.
pub(crate) fn unknowns(grid: &Grid, kinds: &[FaceKind], d: usize) -> Vec<Unknown> {
    if d >= grid.dims {
        return Vec::new();
    }
    let nf = grid.face_dims(d);
    let mut list = Vec::new();
    for k in 0..nf[2] {
        for j in 0..nf[1] {
            for i in 0..nf[0] {
                let f = grid.face(d, i, j, k);
                let p_out = match kinds[f] {
                    FaceKind::Fixed { .. } => continue,
                    FaceKind::Outlet { pressure } => pressure,
                    FaceKind::Interior => 0.0,
                };
                let p = [i, j, k];
                let mut lo = p;
                lo[d] -= 1;
                let hi = if p[d] < grid.n[d] {
                    grid.index(i, j, k)
                } else {
                    usize::MAX
                };
                list.push(Unknown {
                    f,
                    nbf: neighbours(grid, kinds, d, p, f),
                    lo: grid.index(lo[0], lo[1], lo[2]),
                    hi,
                    p_out,
                });
            }
        }
    }
    list
}

/// The unknown neighbours of the `d`-face `f` at lattice point `p` (see
/// [`Unknown::nbf`]).
fn neighbours(grid: &Grid, kinds: &[FaceKind], d: usize, p: [usize; 3], f: usize) -> [usize; 6] {
    let nf = grid.face_dims(d);
    let mut nbf = [f; 6];
    for e in 0..grid.dims {
        for (side, s) in [(0usize, -1isize), (1, 1)] {
            let q = p[e] as isize + s;
            if q >= 0 && q < nf[e] as isize {
                let mut r = p;
                r[e] = q as usize;
                let fq = grid.face(d, r[0], r[1], r[2]);
                if !kinds[fq].is_fixed() {
                    nbf[2 * e + side] = fq;
                }
            }
        }
    }
    nbf
}

/// A face whose velocity is prescribed (a wall or an inlet), with its boundary
/// porosity and the cells below and above it that lie inside the grid.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FixedFace {
    pub f: usize,
    pub eps: f64,
    pub below: Option<usize>,
    pub above: Option<usize>,
}

/// The fixed `d`-faces, in face order.
pub(crate) fn fixed_faces(grid: &Grid, kinds: &[FaceKind], d: usize) -> Vec<FixedFace> {
    if d >= grid.dims {
        return Vec::new();
    }
    let nf = grid.face_dims(d);
    let mut list = Vec::new();
    for k in 0..nf[2] {
        for j in 0..nf[1] {
            for i in 0..nf[0] {
                let f = grid.face(d, i, j, k);
                let FaceKind::Fixed { eps, .. } = kinds[f] else {
                    continue;
                };
                let p = [i, j, k];
                let mut q = p;
                q[d] = q[d].wrapping_sub(1);
                list.push(FixedFace {
                    f,
                    eps,
                    below: (p[d] > 0).then(|| grid.index(q[0], q[1], q[2])),
                    above: (p[d] < grid.n[d]).then(|| grid.index(i, j, k)),
                });
            }
        }
    }
    list
}

/// The pressure links `[lo, hi]`, one per interior face in component then face order,
/// and the link index of each interior face (`usize::MAX` elsewhere), per component.
pub(crate) fn links(grid: &Grid, kinds: &[Vec<FaceKind>; 3]) -> (Vec<[usize; 2]>, [Vec<usize>; 3]) {
    let mut links = Vec::new();
    let face_link = std::array::from_fn(|d| {
        if d >= grid.dims {
            return Vec::new();
        }
        let nf = grid.face_dims(d);
        let mut fl = vec![usize::MAX; grid.faces(d)];
        for k in 0..nf[2] {
            for j in 0..nf[1] {
                for i in 0..nf[0] {
                    let f = grid.face(d, i, j, k);
                    if kinds[d][f] == FaceKind::Interior {
                        let mut lo = [i, j, k];
                        lo[d] -= 1;
                        fl[f] = links.len();
                        links.push([grid.index(lo[0], lo[1], lo[2]), grid.index(i, j, k)]);
                    }
                }
            }
        }
        fl
    });
    (links, face_link)
}

/// The low and the high `d`-face of every cell, per component `d` (`[0, 0]` for a
/// component the grid does not have), in cell order.
pub(crate) fn cell_faces(grid: &Grid) -> Vec<[[usize; 2]; 3]> {
    (0..grid.cells())
        .map(|c| {
            let [i, j, k] = grid.ijk(c);
            std::array::from_fn(|d| {
                if d >= grid.dims {
                    return [0; 2];
                }
                let mut hi = [i, j, k];
                hi[d] += 1;
                [grid.face(d, i, j, k), grid.face(d, hi[0], hi[1], hi[2])]
            })
        })
        .collect()
}
