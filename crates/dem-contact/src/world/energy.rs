//! Energy diagnostics of a [`World`]: the elastic store of the normal and tangential
//! springs, and the gravitational potential.

use super::{Dimension, World};
use crate::slot::coef::Coef;

impl World {
    /// Elastic energy stored in the normal springs of all contacts, walls included (J).
    /// (Tangential springs: [`tangential_energy`](Self::tangential_energy).)
    #[must_use]
    pub fn elastic_energy(&self) -> f64 {
        let p = &self.p;
        let mut e = 0.0;
        for &[i, j] in &self.nl.pairs {
            let (i, j) = (i as usize, j as usize);
            let delta = self.pair_overlap(i, j);
            if delta > 0.0 {
                let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
                e += self.pair_model(i, j).normal_energy(delta, r_eff);
            }
        }
        for i in 0..p.len() {
            for w in &self.walls {
                let delta = p.radius[i] - w.distance(p.pos[i]);
                if delta > 0.0 {
                    e += self.wall_model(i).normal_energy(delta, p.radius[i]);
                }
            }
        }
        e
    }

    /// Overlap `R_i + R_j − |x_j − x_i|` of particles `i` and `j` (m; negative apart),
    /// in the plane for planar mode.
    pub(super) fn pair_overlap(&self, i: usize, j: usize) -> f64 {
        let p = &self.p;
        let dk = if self.settings.dimension == Dimension::Spatial {
            3
        } else {
            2
        };
        let mut d2 = 0.0;
        for k in 0..dk {
            let d = p.pos[j][k] - p.pos[i][k];
            d2 += d * d;
        }
        p.radius[i] + p.radius[j] - d2.sqrt()
    }

    /// Elastic energy stored in the tangential springs of all contacts, walls included
    /// (J): `k_t |s|²/2` with `s` the contact's tangential history and `k_t` its
    /// stiffness at the current overlap (Hertz–Mindlin: `k_t0 √δ`). With friction, a
    /// contact's sliding is bounded by this store, so the mechanical energy that can
    /// only decrease is kinetic + [`elastic_energy`](Self::elastic_energy) + this.
    #[must_use]
    pub fn tangential_energy(&self) -> f64 {
        let p = &self.p;
        let spring = |coef: &Coef, delta: f64, h: &[f64; 3]| {
            let k_t = self.model.respond::<true>(coef, delta, 0.0).k_t;
            0.5 * k_t * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
        };
        let mut e = 0.0;
        for ((&[i, j], coef), h) in self.nl.pairs.iter().zip(&self.nl.coef).zip(&self.nl.hist) {
            let delta = self.pair_overlap(i as usize, j as usize);
            if delta > 0.0 {
                e += spring(coef, delta, h);
            }
        }
        let stride = self.walls.len().max(1);
        for i in 0..p.len() {
            for (wi, w) in self.walls.iter().enumerate() {
                let delta = p.radius[i] - w.distance(p.pos[i]);
                if delta > 0.0 {
                    e += spring(&self.wall_coef[i], delta, &self.wall_hist[i * stride + wi]);
                }
            }
        }
        e
    }

    /// Gravitational potential energy relative to the origin (J).
    #[must_use]
    pub fn potential_energy(&self) -> f64 {
        let g = self.settings.gravity;
        (0..self.p.len())
            .map(|i| {
                let x = self.p.pos[i];
                -self.p.mass[i] * (g[0] * x[0] + g[1] * x[1] + g[2] * x[2])
            })
            .sum()
    }
}
