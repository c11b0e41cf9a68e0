//! Set-ups shared by the coupling's integration tests: a reproducible scatter and a
//! developed gas field.

#![allow(dead_code)]

use fv_gas::{Boundaries, Exchange, GasSettings, GasSolver, Grid, Inlet, Top};

/// Uniform deviates in [0, 1) from a 64-bit linear congruential generator (Knuth's
/// MMIX constants, the top 53 bits) started at `seed`: the tests' reproducible scatter.
pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The gas on `grid` after `steps` steps of 1e-5 s at porosity 1 from a 20 m/s inlet
/// over `x0..x1` (m), so that the face velocities and pressures differ.
pub fn developed_gas(grid: Grid, (x0, x1): (f64, f64), steps: usize) -> GasSolver {
    let bc = Boundaries {
        inlets: vec![Inlet::new(x0, x1, 20.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
    let n = grid.cells();
    for _ in 0..steps {
        gas.step(1e-5, &vec![1.0; n], &Exchange::none(n)).unwrap();
    }
    gas
}
