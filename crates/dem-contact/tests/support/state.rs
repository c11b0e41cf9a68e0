//! A deterministic random generator and a hash of a world's state.

use dem_contact::World;

/// A deterministic pseudo-random generator (SplitMix64), so tests need no extra crate.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// FNV-1a 64 over the bits (`f64::to_bits`, little-endian bytes) of every particle's
/// position, velocity, angular velocity, contact force and contact torque, in id order.
pub fn state_hash(w: &World) -> u64 {
    let p = w.particles();
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by_key(|&i| p.id[i]);
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for i in order {
        let state = [p.pos[i], p.vel[i], p.omega[i], p.f_contact[i], p.torque[i]];
        for x in state.iter().flatten() {
            for b in x.to_bits().to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    h
}
