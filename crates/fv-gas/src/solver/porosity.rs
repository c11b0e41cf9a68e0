//! The porosity in cells, and its caches on the faces and on the lattice edges, now
//! and a step ago.

use super::lattice::{FixedFace, Unknown};
use crate::Grid;

/// The coordinate planes `(a, b)`, `a < b`, of the edge porosity caches.
const PLANES: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];

/// The plane of directions `d ≠ e`: its index and its two axes in order.
#[inline]
fn plane(d: usize, e: usize) -> (usize, usize, usize) {
    let (lo, hi) = if d < e { (d, e) } else { (e, d) };
    (lo + hi - 1, lo, hi)
}

/// The index of the edge plane of directions `d ≠ e` (0: xy, 1: xz, 2: yz).
#[inline]
pub(crate) fn plane_of(d: usize, e: usize) -> usize {
    plane(d, e).0
}

/// Node counts of the edge lattice of plane `(a, b)`: `n + 1` along `a` and `b`.
fn edge_dims(grid: &Grid, (a, b): (usize, usize)) -> [usize; 3] {
    let mut m = grid.n;
    m[a] += 1;
    m[b] += 1;
    m
}

/// Cell, face and edge porosity.
#[derive(Debug, Clone)]
pub(crate) struct Porosity {
    /// Per cell, this step and the last.
    pub eps: Vec<f64>,
    pub eps_old: Vec<f64>,
    /// On every face (the boundary value on fixed faces), now and a step ago.
    pub face: [Vec<f64>; 3],
    pub face_old: [Vec<f64>; 3],
    /// On the lattice edges of each coordinate plane (0: xy, 1: xz, 2: yz), the mean of
    /// the up to four cells around the edge, indexed by [`Grid::face`]-like node
    /// coordinates with `n + 1` nodes along both axes of the plane.
    edge: [Vec<f64>; 3],
    /// Node counts of each plane's edge lattice.
    edge_dims: [[usize; 3]; 3],
    /// The cells around each edge of each plane, found once.
    edge_cells: [Vec<EdgeCells>; 3],
}

/// The up to four cells around a lattice edge, in the order their porosities are summed.
#[derive(Debug, Clone, Copy)]
struct EdgeCells {
    cells: [usize; 4],
    count: usize,
}

impl Porosity {
    /// Porosity 1 in the cells; the fixed faces at their boundary value.
    pub fn new(grid: &Grid, fixed: &[Vec<FixedFace>; 3]) -> Self {
        let n = grid.cells();
        let per_face = || -> [Vec<f64>; 3] {
            std::array::from_fn(|d| {
                if d < grid.dims {
                    vec![1.0; grid.faces(d)]
                } else {
                    Vec::new()
                }
            })
        };
        let edge_dims = PLANES.map(|pl| edge_dims(grid, pl));
        let mut face = per_face();
        for (face_d, fixed_d) in face.iter_mut().zip(fixed) {
            for x in fixed_d {
                face_d[x.f] = x.eps;
            }
        }
        Self {
            eps: vec![1.0; n],
            eps_old: vec![1.0; n],
            face_old: face.clone(),
            face,
            edge: std::array::from_fn(|pl| {
                if PLANES[pl].1 >= grid.dims {
                    return Vec::new();
                }
                let m = edge_dims[pl];
                vec![1.0; m[0] * m[1] * m[2]]
            }),
            edge_dims,
            edge_cells: std::array::from_fn(|pl| {
                if PLANES[pl].1 >= grid.dims {
                    return Vec::new();
                }
                edge_cells(grid, pl, edge_dims[pl])
            }),
        }
    }

    /// Porosity of the face `f` of component `d`.
    #[inline]
    pub fn face(&self, d: usize, f: usize) -> f64 {
        self.face[d][f]
    }

    /// The plane and the index in it of the edge between lattice rows `a` and `a + 1`
    /// along `e` of the `d`-face at `p` (whose porosity is the mean of the up to four
    /// cells touching it).
    #[inline]
    pub fn edge_index(&self, d: usize, e: usize, p: [usize; 3], a: isize) -> (usize, usize) {
        let (pl, _, _) = plane(d, e);
        let mut q = p;
        q[e] = (a + 1) as usize;
        let m = self.edge_dims[pl];
        (pl, q[0] + m[0] * (q[1] + m[1] * q[2]))
    }

    /// The edge porosities of the plane of directions `d ≠ e`.
    #[inline]
    pub fn edges(&self, d: usize, e: usize) -> &[f64] {
        &self.edge[plane(d, e).0]
    }

    /// Sets the porosity with no time derivative (old = new).
    pub fn set(&mut self, grid: &Grid, unknown: &[Vec<Unknown>; 3], eps: &[f64]) {
        self.eps.copy_from_slice(eps);
        self.eps_old.copy_from_slice(eps);
        self.refresh(grid, unknown);
        self.face_old.clone_from(&self.face);
    }

    /// Moves to `eps_new`: the current values become the old ones.
    pub fn advance(&mut self, grid: &Grid, unknown: &[Vec<Unknown>; 3], eps_new: &[f64]) {
        std::mem::swap(&mut self.eps, &mut self.eps_old);
        std::mem::swap(&mut self.face, &mut self.face_old);
        self.eps.copy_from_slice(eps_new);
        self.refresh(grid, unknown);
    }

    /// Recomputes the porosity of the unknown faces (the fixed ones keep their boundary
    /// value) and of the edges from `eps`.
    fn refresh(&mut self, grid: &Grid, unknown: &[Vec<Unknown>; 3]) {
        for (d, unknown_d) in unknown.iter().enumerate().take(grid.dims) {
            let (src, out) = (&self.eps, &mut self.face[d]);
            for x in unknown_d {
                // At an outlet (no cell above), the cell below's: zero gradient.
                out[x.f] = if x.hi == usize::MAX {
                    src[x.lo]
                } else {
                    0.5 * (src[x.lo] + src[x.hi])
                };
            }
        }
        for (pl, &(_, b)) in PLANES.iter().enumerate() {
            if b < grid.dims {
                self.refresh_edges(pl);
            }
        }
    }

    fn refresh_edges(&mut self, pl: usize) {
        for (out, around) in self.edge[pl].iter_mut().zip(&self.edge_cells[pl]) {
            *out = around.mean(&self.eps).unwrap_or(1.0);
        }
    }

    /// Edges of plane `pl` (0 for a plane the grid does not have).
    pub fn edge_len(&self, pl: usize) -> usize {
        self.edge[pl].len()
    }

    /// Into `out`, per edge of plane `pl`, the mean of the cell `values` around it, as
    /// the edge porosity is of the cell porosity (unchanged where no cell is).
    pub fn average_over_edges(&self, pl: usize, values: &[f64], out: &mut [f64]) {
        for (out, around) in out.iter_mut().zip(&self.edge_cells[pl]) {
            if let Some(mean) = around.mean(values) {
                *out = mean;
            }
        }
    }
}

impl EdgeCells {
    /// The mean of `values` over the cells around the edge (`None` for no cell).
    #[inline]
    fn mean(&self, values: &[f64]) -> Option<f64> {
        let (mut sum, mut cnt) = (0.0, 0.0);
        for &c in &self.cells[..self.count] {
            sum += values[c];
            cnt += 1.0;
        }
        (cnt > 0.0).then(|| sum / cnt)
    }
}

/// The cells around every edge node of plane `pl` (node counts `m`), in node order.
fn edge_cells(g: &Grid, pl: usize, m: [usize; 3]) -> Vec<EdgeCells> {
    let (a, b) = PLANES[pl];
    let mut list = Vec::with_capacity(m[0] * m[1] * m[2]);
    for k in 0..m[2] {
        for j in 0..m[1] {
            for i in 0..m[0] {
                let q = [i, j, k];
                let mut around = EdgeCells {
                    cells: [0; 4],
                    count: 0,
                };
                for ca in [q[a] as isize - 1, q[a] as isize] {
                    for cb in [q[b] as isize - 1, q[b] as isize] {
                        if ca < 0 || cb < 0 || ca >= g.n[a] as isize || cb >= g.n[b] as isize {
                            continue;
                        }
                        let mut c = q;
                        c[a] = ca as usize;
                        c[b] = cb as usize;
                        around.cells[around.count] = g.index(c[0], c[1], c[2]);
                        around.count += 1;
                    }
                }
                list.push(around);
            }
        }
    }
    list
}
