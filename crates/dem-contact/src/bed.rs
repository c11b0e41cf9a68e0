//! The seed's bed preparation (§3.1): spheres on a lattice, released at rest, settled
//! under gravity; and the measures of a packed bed.

use crate::{DemError, Par, Particles, World};
use std::f64::consts::PI;

/// A lattice of `nx × ny` spheres at `spacing` (m), the first centre at
/// `(spacing/2, spacing/2)`, all at `z`, each displaced in x and y by a uniform random
/// offset in `[−jitter, jitter]` (SplitMix64 from `seed`, deterministic). An exact
/// lattice released at rest falls as rigid columns and stacks into towers; the jitter
/// breaks that symmetry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    /// Columns (along x).
    pub nx: usize,
    /// Rows (along y).
    pub ny: usize,
    /// Centre spacing (m).
    pub spacing: f64,
    /// Height of the centres through the thickness (m).
    pub z: f64,
    /// Sphere radius (m).
    pub radius: f64,
    /// Density (kg/m³).
    pub density: f64,
    /// Largest random offset in x and y (m).
    pub jitter: f64,
    /// Seed of the offsets.
    pub seed: u64,
}

impl Lattice {
    /// The seed's bed (§3.1): 30 × 80 at 5 mm, 4 mm spheres of 2700 kg/m³ at mid
    /// thickness of the 4 mm bed, jittered by ±0.4 mm as the LIGGGHTS peer is.
    #[must_use]
    pub fn seed_bed() -> Self {
        Self {
            nx: 30,
            ny: 80,
            spacing: 0.005,
            z: 0.002,
            radius: 0.002,
            density: 2700.0,
            jitter: 0.0004,
            seed: 15_485_863,
        }
    }

    /// The particles at rest.
    pub fn build(&self) -> Result<Particles, DemError> {
        let mut state = self.seed;
        let mut next = move || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut p = Particles::default();
        for j in 0..self.ny {
            for i in 0..self.nx {
                let x = (i as f64 + 0.5) * self.spacing + self.jitter * (2.0 * next() - 1.0);
                let y = (j as f64 + 0.5) * self.spacing + self.jitter * (2.0 * next() - 1.0);
                p.push([x, y, self.z], self.radius, self.density)?;
            }
        }
        Ok(p)
    }
}

/// Steps `world` until the translational kinetic energy is below `ke_threshold` (J) at
/// a check after `t_min` (s), checking every `check_every` steps, or until `t_max`.
/// Returns the settle time (s) and whether the threshold was reached.
pub fn settle(
    world: &mut World,
    ke_threshold: f64,
    t_min: f64,
    t_max: f64,
    check_every: u64,
    par: Par,
) -> Result<(f64, bool), DemError> {
    let dt = world.dt();
    let mut t = 0.0;
    loop {
        world.advance(check_every, par)?;
        t += check_every as f64 * dt;
        let ke = world.particles().translational_energy();
        if t >= t_min && ke < ke_threshold {
            return Ok((t, true));
        }
        if t >= t_max {
            return Ok((t, false));
        }
    }
}

/// Height and porosity of a packed bed in a box `width × depth` (m), measured as the
/// LIGGGHTS peer script does: `height_max` = top of the highest sphere; `height_surface`
/// = mean over columns of width d (as many as fit) of the top of the highest sphere in
/// each; `porosity_bulk` = 1 − solid fraction of the slab from 0.02 m to
/// `height_surface − 0.02` m (spheres cut exactly by the slab planes), away from floor
/// and free surface; `porosity_surface` = the same over [0, `height_surface`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BedMeasures {
    /// Top of the highest sphere (m).
    pub height_max: f64,
    /// Mean column top (m).
    pub height_surface: f64,
    /// Porosity of the bulk slab.
    pub porosity_bulk: f64,
    /// Porosity of [0, `height_surface`].
    pub porosity_surface: f64,
}

/// Volume of a sphere of radius `r` centred at height `yc` between heights `a` and `b`.
fn slab_volume(yc: f64, r: f64, a: f64, b: f64) -> f64 {
    let (lo, hi) = ((yc - r).max(a), (yc + r).min(b));
    if hi <= lo {
        return 0.0;
    }
    let f = |y: f64| PI * (r * r * (y - yc) - (y - yc).powi(3) / 3.0);
    f(hi) - f(lo)
}

/// Measures a bed (see [`BedMeasures`]).
#[must_use]
pub fn measure(p: &Particles, width: f64, depth: f64) -> BedMeasures {
    let d = 2.0 * p.radius.iter().copied().fold(0.0, f64::max);
    let n_col = ((width / d) as usize).max(1);
    let mut tops = vec![0.0f64; n_col];
    let mut height_max = 0.0f64;
    for (x, r) in p.pos.iter().zip(&p.radius) {
        let top = x[1] + r;
        height_max = height_max.max(top);
        let k = ((x[0] / (width / n_col as f64)) as usize).min(n_col - 1);
        tops[k] = tops[k].max(top);
    }
    let height_surface = tops.iter().sum::<f64>() / n_col as f64;
    let solid = |a: f64, b: f64| -> f64 {
        p.pos
            .iter()
            .zip(&p.radius)
            .map(|(x, &r)| slab_volume(x[1], r, a, b))
            .sum()
    };
    let (a, b) = (0.02, height_surface - 0.02);
    BedMeasures {
        height_max,
        height_surface,
        porosity_bulk: 1.0 - solid(a, b) / (width * depth * (b - a)),
        porosity_surface: 1.0 - solid(0.0, height_surface) / (width * depth * height_surface),
    }
}
