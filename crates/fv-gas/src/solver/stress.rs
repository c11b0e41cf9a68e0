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
    /// Per cell (below, above) and axis `e`: the `e`-face on the cell's low side.
    low_face: [[usize; 3]; 2],
    /// Per axis `e ≠ d`: the edges (in the plane of `d` and `e`) of the face's control
    /// volume below and above along `e`.
    edges: [[usize; 2]; 3],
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
    let edges = std::array::from_fn(|e| {
        if e == d || e >= g.dims {
            return [0; 2];
        }
        [p[e] as isize - 1, p[e] as isize].map(|a| por.edge_index(d, e, p, a).1)
    });
    Some(StressStencil {
        cells: [g.index(lo[0], lo[1], lo[2]), g.index(p[0], p[1], p[2])],
        low_face,
        edges,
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
        let stride = &self.stress.stride;
        let [clo, chi] = st.cells;
        let (jump, div) = (&self.stress.jump, &self.stress.div);
        let (ehi, elo) = (self.por.eps[chi], self.por.eps[clo]);
        let mut t = mu * (ehi * jump[chi][d] - elo * jump[clo][d]) / g.h[d];
        t -= 2.0 / 3.0 * mu * (ehi * div[chi] - elo * div[clo]) / g.h[d];
        for e in 0..g.dims {
            if e == d {
                continue;
            }
            // ∂u_e/∂x_d on the e-face rows p_e (row 0) and p_e + 1 (row 1) of this face.
            let grad = |row: usize| -> f64 {
                let shift = row * stride[e];
                (self.u[e][st.low_face[1][e] + shift] - self.u[e][st.low_face[0][e] + shift])
                    / g.h[d]
            };
            let edges = self.por.edges(d, e);
            let up = edges[st.edges[e][1]] * grad(1);
            let down = edges[st.edges[e][0]] * grad(0);
            t += mu * (up - down) / g.h[e];
        }
        t
    }
}
