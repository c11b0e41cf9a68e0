//! The particle–particle contacts of a [`World`] as a caller sees them: their overlaps,
//! for diagnostics (how deep the soft spheres press into each other).

use super::World;

impl World {
    /// Calls `f(delta, r_i, r_j)` for every particle–particle contact of the neighbour
    /// list: each pair whose overlap `delta = R_i + R_j − |x_j − x_i|` (m; in the plane for
    /// planar mode) is positive, with the two radii (m). Walls are not included. Reads
    /// the positions as they are now; allocates nothing.
    pub fn for_each_contact_overlap(&self, mut f: impl FnMut(f64, f64, f64)) {
        for &[i, j] in &self.nl.pairs {
            let (i, j) = (i as usize, j as usize);
            let delta = self.pair_overlap(i, j);
            if delta > 0.0 {
                f(delta, self.p.radius[i], self.p.radius[j]);
            }
        }
    }
}
