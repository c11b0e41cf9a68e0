//! The seed's jet on its 15 × 45 grid with a travelling porosity wave and an Ergun-like
//! exchange, and the FNV-1a 64 fingerprint of a solver's fields.

// Cell loops index the porosity, exchange and velocity fields together.
#![allow(clippy::needless_range_loop)]

use fv_gas::{Boundaries, Exchange, GasSolver, Grid, Inlet, Top};

/// FNV-1a 64 offset basis.
pub const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a 64 step over the 8 bytes of `bits`.
pub fn fnv(mut h: u64, bits: u64) -> u64 {
    for byte in bits.to_le_bytes() {
        h ^= u64::from(byte);
        h = h.wrapping_mul(PRIME);
    }
    h
}

/// FNV-1a 64 of every face velocity (components in order) and then every cell pressure.
pub fn fingerprint(gas: &GasSolver) -> u64 {
    let values = (0..3)
        .flat_map(|d| gas.velocity(d).iter())
        .chain(gas.pressure());
    values.fold(OFFSET, |h, v| fnv(h, v.to_bits()))
}

/// The seed's grid: 15 × 45 cells of 10 × 20 mm, 4 mm thick.
pub fn seed_grid() -> Grid {
    Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap()
}

/// The seed's 10 mm central jet of 48 m/s under an outlet at gauge pressure 0.
pub fn seed_jet_boundaries() -> Boundaries {
    Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, 48.0)],
        top: Top::Outlet { pressure: 0.0 },
    }
}

/// A porosity wave between 0.4 and 0.95 travelling up at 0.5 m/s.
pub fn wave(grid: &Grid, t: f64) -> Vec<f64> {
    (0..grid.cells())
        .map(|c| 0.675 + 0.275 * (40.0 * (grid.cell_centre(c)[1] - 0.5 * t)).sin())
        .collect()
}

/// An Ergun-like implicit exchange coefficient (kg m⁻³ s⁻¹) in the cells denser than
/// 0.7, on the current cell speed; zero elsewhere.
pub fn ergun_exchange(gas: &GasSolver, eps: &[f64], ex: &mut Exchange) {
    let (mu, rho, d) = (1.8e-5, gas.settings().density.density_at(0.0), 0.004);
    for c in 0..eps.len() {
        ex.implicit[c] = if eps[c] < 0.7 {
            let u = gas.cell_velocity(c);
            let speed = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
            let ep = 1.0 - eps[c];
            150.0 * ep * ep * mu / (eps[c] * eps[c] * d * d)
                + 1.75 * ep * rho * speed / (eps[c] * d)
        } else {
            0.0
        };
    }
}
