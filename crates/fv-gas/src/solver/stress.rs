//! The explicit part of the viscous stress divergence (eq. 5 less its Laplacian, which
//! the momentum matrix carries implicitly). The faces, cells and edges each unknown
//! face's term reads are found once ([`StressStencils::new`]); the velocity jumps
//! across every cell, which the faces on either side of it share, once per step
//! ([`StressStencils::refresh`]).

use super::GasSolver;
use super::lattice::Unknown;
use super::porosity::Porosity;
use crate::Grid;

/// What the stress term of one interior face reads.
#[derive(Debug, Clone, Copy)]
struct StressStencil {
    /// The cells below and above the face.
    cells: [usize; 2],
    /// Per axis `e ≠ d` (in axis order; the first `dims − 1`): what `∂/∂x_e (eps mu
    /// ∂u_e/∂x_d)` reads.
    cross: [Cross; 2],
}

/// The `e`-faces and edges of one cross term of a face's stress.
#[derive(Debug, Clone, Copy, Default)]
struct Cross {
    /// The axis `e`.
    e: usize,
    /// The `e`-faces on the low side of the cells below and above the face, on the
    /// `e`-face rows `p_e` (`[0]`, `[1]`) and `p_e + 1` (`[2]`, `[3]`).
    faces: [usize; 4],
    /// The edges (in the plane of `d` and `e`) of the face's control volume below and
    /// above along `e`.
    edges: [usize; 2],
}

/// The stress stencils of every unknown face, per component (`None` at an outlet).
#[derive(Debug, Clone)]
pub(crate) struct StressStencils {
    faces: [Vec<Option<StressStencil>>; 3],
    /// Per axis `e`: the stride of the `e`-face lattice along `e`.
    stride: [usize; 3],
    /// Per cell and axis `e`: its `e`-face on the low side.
    cell_low_face: Vec<[usize; 3]>,
    /// Per cell and axis `e`: `∂u_e/∂x_e` across it (1/s), of the current velocities.
    jump: Vec<[f64; 3]>,
    /// Per cell: `∇·u`, the sum of its jumps in axis order (1/s).
    div: Vec<f64>,
}

impl StressStencils {
    /// The stencils of every unknown face of `grid`.
    pub fn new(grid: &Grid, por: &Porosity, unknown: &[Vec<Unknown>; 3]) -> Self {
        let stride = std::array::from_fn(|e| {
            let nf = grid.face_dims(e);
            [1, nf[0], nf[0] * nf[1]][e]
        });
        let faces = std::array::from_fn(|d| {
            unknown[d]
                .iter()
                .map(|x| stencil(grid, por, d, x.f))
                .collect()
        });
        let cell_low_face = (0..grid.cells())
            .map(|c| {
                let [i, j, k] = grid.ijk(c);
                std::array::from_fn(|e| {
                    if e < grid.dims {
                        grid.face(e, i, j, k)
                    } else {
                        0
                    }
                })
            })
            .collect();
        Self {
            faces,
            stride,
            cell_low_face,
            jump: vec![[0.0; 3]; grid.cells()],
            div: vec![0.0; grid.cells()],
        }
    }

    /// The jumps and divergence of every cell for the velocities `u`.
    pub fn refresh(&mut self, grid: &Grid, u: &[Vec<f64>; 3]) {
        let stride = &self.stride;
        for ((jump, div), low_face) in self
            .jump
            .iter_mut()
            .zip(&mut self.div)
            .zip(&self.cell_low_face)
        {
            for e in 0..grid.dims {
                let low = low_face[e];
                jump[e] = (u[e][low + stride[e]] - u[e][low]) / grid.h[e];
            }
            *div = (0..grid.dims).map(|e| jump[e]).sum();
        }
    }
}

fn stencil(g: &Grid, por: &Porosity, d: usize, f: usize) -> Option<StressStencil> {
    let nf = g.face_dims(d);
    let p = [f % nf[0], (f / nf[0]) % nf[1], f / (nf[0] * nf[1])];
    if p[d] == 0 || p[d] >= g.n[d] {
        return None;
    }
    let mut lo = p;
    lo[d] -= 1;
    let low_face = [lo, p].map(|c| {
        std::array::from_fn(|e| {
            if e < g.dims {
                g.face(e, c[0], c[1], c[2])
            } else {
                0
            }
        })
    });
    let mut cross = [Cross::default(); 2];
    for (slot, e) in (0..g.dims).filter(|&e| e != d).enumerate() {
        let stride = {
            let nf = g.face_dims(e);
            [1, nf[0], nf[0] * nf[1]][e]
        };
        let [below, above]: [[usize; 3]; 2] = low_face;
        cross[slot] = Cross {
            e,
            faces: [below[e], above[e], below[e] + stride, above[e] + stride],
            edges: [p[e] as isize - 1, p[e] as isize].map(|a| por.edge_index(d, e, p, a).1),
        };
    }
    Some(StressStencil {
        cells: [g.index(lo[0], lo[1], lo[2]), g.index(p[0], p[1], p[2])],
        cross,
    })
}

impl GasSolver {
    /// The explicit part of eq. 5's stress divergence at the `k`-th unknown `d`-face:
    /// `Σ_e ∂/∂x_e (eps mu ∂u_e/∂x_d) − 2/3 ∂/∂x_d (eps mu ∇·u)` (the Laplacian part
    /// `∇·(eps mu ∇u_d)` is implicit); 0 at an outlet. On the staggered grid the first
    /// sum is the discrete `∂/∂x_d` of the divergence when `eps` is uniform, so for
    /// uniform porosity and divergence-free flow the whole term vanishes to round-off.
    /// Reads the cell jumps of the last [`StressStencils::refresh`].
    pub(super) fn explicit_stress(&self, d: usize, k: usize) -> f64 {
        let Some(st) = &self.stress.faces[d][k] else {
            return 0.0;
        };
        let g = &self.grid;
        let mu = self.settings.mu;
        let [clo, chi] = st.cells;
        let (jump, div) = (&self.stress.jump, &self.stress.div);
        let (ehi, elo) = (self.por.eps[chi], self.por.eps[clo]);
        let mut t = mu * (ehi * jump[chi][d] - elo * jump[clo][d]) / g.h[d];
        t -= 2.0 / 3.0 * mu * (ehi * div[chi] - elo * div[clo]) / g.h[d];
        for c in &st.cross[..g.dims - 1] {
            // ∂u_e/∂x_d on the e-face rows p_e and p_e + 1 of this face.
            let u = &self.u[c.e];
            let grad0 = (u[c.faces[1]] - u[c.faces[0]]) / g.h[d];
            let grad1 = (u[c.faces[3]] - u[c.faces[2]]) / g.h[d];
            let edges = self.por.edges(d, c.e);
            let up = edges[c.edges[1]] * grad1;
            let down = edges[c.edges[0]] * grad0;
            t += mu * (up - down) / g.h[c.e];
        }
        t
    }
}
