//! Bed preparation (the seed's §3.1: the lattice falls with no gas until it rests) and
//! the measures of a packed bed: its height and porosity.

use crate::SimError;
use dem_contact::{DemError, Par, Particles, World};
use std::f64::consts::PI;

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
/// LIGGGHTS comparison does: `height_max` = top of the highest sphere; `height_surface`
/// = mean over columns of width d (as many as fit) of the top of the highest sphere in
/// each; `porosity_bulk` = 1 − solid fraction of the slab from 5 d above the floor to
/// 5 d below `height_surface` (spheres cut exactly by the slab planes; 0.02 m for the
/// seed's 4 mm spheres), away from floor and free surface, `None` for a bed too shallow
/// to hold such a slab 2 d thick; `porosity_surface` = the same over
/// [0, `height_surface`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BedMeasures {
    /// Top of the highest sphere (m).
    pub height_max: f64,
    /// Mean column top (m).
    pub height_surface: f64,
    /// Porosity of the bulk slab, if the bed is deep enough for one.
    pub porosity_bulk: Option<f64>,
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

/// Measures a bed (see [`BedMeasures`]); refuses an empty one and a box of no size.
pub fn measure(p: &Particles, width: f64, depth: f64) -> Result<BedMeasures, SimError> {
    let refuse = |why: String| SimError::RunFolder {
        path: "bed".into(),
        why,
    };
    if p.is_empty() {
        return Err(refuse("no particles to measure".into()));
    }
    if !(width > 0.0 && depth > 0.0 && width.is_finite() && depth.is_finite()) {
        return Err(refuse(format!(
            "a box {width} x {depth} m cannot be measured"
        )));
    }
    let d = 2.0 * p.radius.iter().copied().fold(0.0, f64::max);
    let n_col = ((width / d) as usize).max(1);
    let mut tops = vec![0.0f64; n_col];
    let mut height_max = 0.0f64;
    for (x, r) in p.pos.iter().zip(&p.radius) {
        let top = x[1] + r;
        height_max = height_max.max(top);
        let k = ((x[0] / (width / n_col as f64)).max(0.0) as usize).min(n_col - 1);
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
    let (a, b) = (5.0 * d, height_surface - 5.0 * d);
    Ok(BedMeasures {
        height_max,
        height_surface,
        porosity_bulk: (b - a >= 2.0 * d).then(|| 1.0 - solid(a, b) / (width * depth * (b - a))),
        porosity_surface: 1.0 - solid(0.0, height_surface) / (width * depth * height_surface),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shallow_bed_has_no_bulk_porosity_and_an_empty_one_is_refused() {
        assert!(measure(&Particles::default(), 0.15, 0.004).is_err());
        let mut p = Particles::default();
        for i in 0..10 {
            p.push([0.002 + 0.004 * i as f64, 0.002, 0.002], 0.002, 2700.0)
                .unwrap();
        }
        let m = measure(&p, 0.04, 0.004).unwrap();
        assert_eq!(m.porosity_bulk, None);
        assert!((m.height_surface - 0.004).abs() < 1e-12);
        // One row of touching spheres in a 4 mm cube each: 1 - pi/6.
        assert!((m.porosity_surface - (1.0 - PI / 6.0)).abs() < 1e-12);
    }
}
