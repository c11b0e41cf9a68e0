//! A short fixed run for instruction counts: the seed's 15 × 45 grid with the 48 m/s
//! jet and a porosity wave travelling up, `--steps` steps of 1e-5 s (default 200).
//!
//! ```text
//! cargo build --release -p fv-gas --example jet_steps
//! valgrind --tool=callgrind target/release/examples/jet_steps --steps 200
//! ```
//! prints the FNV-1a 64 hash of the final face velocities and pressures, so that two
//! builds can be checked to give the same bits.

use fv_gas::{Boundaries, Exchange, GasSettings, GasSolver, Grid, Inlet, Top};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps = args
        .iter()
        .position(|a| a == "--steps")
        .and_then(|i| args.get(i + 1))
        .map_or(Ok(200), |v| v.parse::<usize>())
        .unwrap_or_else(|e| {
            eprintln!("error: --steps: {e}; expected a number of steps");
            std::process::exit(2)
        });
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).expect("grid");
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, 48.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc).expect("solver");
    let wave = |t: f64| -> Vec<f64> {
        (0..grid.cells())
            .map(|c| 0.675 + 0.275 * (40.0 * (grid.cell_centre(c)[1] - 0.5 * t)).sin())
            .collect()
    };
    gas.set_porosity(&wave(0.0)).expect("porosity");
    let none = Exchange::none(grid.cells());
    for step in 1..=steps {
        gas.step(1e-5, &wave(step as f64 * 1e-5), &none)
            .expect("step");
    }
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in (0..3)
        .flat_map(|d| gas.velocity(d).iter())
        .chain(gas.pressure())
    {
        for byte in v.to_bits().to_le_bytes() {
            h ^= u64::from(byte);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    println!("{h:#018x}");
}
