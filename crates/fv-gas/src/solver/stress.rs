//! The explicit part of the viscous stress divergence (eq. 5 less its Laplacian, which
//! the momentum matrix carries implicitly).

use super::GasSolver;

impl GasSolver {
    /// The explicit part of eq. 5's stress divergence at an interior `d`-face:
    /// `Σ_e ∂/∂x_e (eps mu ∂u_e/∂x_d) − 2/3 ∂/∂x_d (eps mu ∇·u)` (the Laplacian part
    /// `∇·(eps mu ∇u_d)` is implicit). On the staggered grid the first sum is the
    /// discrete `∂/∂x_d` of the divergence when `eps` is uniform, so for uniform porosity
    /// and divergence-free flow the whole term vanishes to round-off.
    pub(super) fn explicit_stress(&self, d: usize, p: [usize; 3]) -> f64 {
        let g = &self.grid;
        let mu = self.settings.mu;
        if p[d] == 0 || p[d] >= g.n[d] {
            return 0.0;
        }
        let mut lo = p;
        lo[d] -= 1;
        let (clo, chi) = (g.index(lo[0], lo[1], lo[2]), g.index(p[0], p[1], p[2]));
        let div = |c: [usize; 3]| -> f64 {
            (0..g.dims)
                .map(|e| {
                    let mut h = c;
                    h[e] += 1;
                    (self.u[e][g.face(e, h[0], h[1], h[2])]
                        - self.u[e][g.face(e, c[0], c[1], c[2])])
                        / g.h[e]
                })
                .sum()
        };
        let d_dd = |c: [usize; 3]| -> f64 {
            let mut h = c;
            h[d] += 1;
            (self.u[d][g.face(d, h[0], h[1], h[2])] - self.u[d][g.face(d, c[0], c[1], c[2])])
                / g.h[d]
        };
        let (ehi, elo) = (self.por.eps[chi], self.por.eps[clo]);
        let mut t = mu * (ehi * d_dd(p) - elo * d_dd(lo)) / g.h[d];
        t -= 2.0 / 3.0 * mu * (ehi * div(p) - elo * div(lo)) / g.h[d];
        for e in 0..g.dims {
            if e == d {
                continue;
            }
            // ∂u_e/∂x_d on the e-face rows p_e (below) and p_e + 1 (above) of this face.
            let grad = |row: usize| -> f64 {
                let mut a = lo;
                a[e] = row;
                let mut b = p;
                b[e] = row;
                (self.u[e][g.face(e, b[0], b[1], b[2])] - self.u[e][g.face(e, a[0], a[1], a[2])])
                    / g.h[d]
            };
            let up = self.por.edge(d, e, p, p[e] as isize) * grad(p[e] + 1);
            let down = self.por.edge(d, e, p, p[e] as isize - 1) * grad(p[e]);
            t += mu * (up - down) / g.h[e];
        }
        t
    }
}
