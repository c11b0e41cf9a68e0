//! The seed's Fig. 3 grid check: air only, a uniform 0.01 m/s inlet over the whole
//! bottom of the 0.15 × 0.9 m bed, marched to steady state; the exit velocity profile
//! against the fully developed plane Poiseuille profile `u = 1.5 U (1 − (2x/W − 1)²)`.
//!
//! ```text
//! cargo run --release -p fv-gas --example channel -- --cell-mm 10x20 [--profile]
//! ```
//! prints the grid, the steady-state time, and the exit profile's error against the
//! analytic one: the largest difference relative to the analytic centreline velocity
//! (`max_error`) and the RMS difference (`rms_error`), both at the top cell centres.

use fv_gas::{Boundaries, Exchange, GasSettings, GasSolver, Grid, Inlet, Top};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cell = args
        .iter()
        .position(|a| a == "--cell-mm")
        .and_then(|i| args.get(i + 1))
        .map_or("10x20", String::as_str);
    let (dx, dy) = cell
        .split_once('x')
        .and_then(|(a, b)| Some((a.parse::<f64>().ok()?, b.parse::<f64>().ok()?)))
        .unwrap_or_else(|| {
            eprintln!("error: --cell-mm {cell}: expected DXxDY in mm, e.g. 10x20");
            std::process::exit(2)
        });
    let (w, h) = (0.15, 0.9);
    let nx = (w / (dx * 1e-3)).round() as usize;
    let ny = (h / (dy * 1e-3)).round() as usize;
    let report = run(nx, ny, w, h);
    println!(
        "{{\"cell_mm\": \"{cell}\", \"nx\": {nx}, \"ny\": {ny}, \"t_steady\": {:.1}, \"max_error\": {:.4}, \"rms_error\": {:.4}}}",
        report.0, report.1, report.2
    );
    if args.iter().any(|a| a == "--profile") {
        println!("x,u_exit,u_analytic");
        for (x, u, a) in report.3 {
            println!("{x},{u},{a}");
        }
    }
}

type Profile = Vec<(f64, f64, f64)>;

fn run(nx: usize, ny: usize, w: f64, h: f64) -> (f64, f64, f64, Profile) {
    let u0 = 0.01;
    let grid = Grid::planar(nx, ny, w, h, 0.004).expect("grid");
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.0, w, u0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut settings = GasSettings::air();
    settings.gravity = [0.0; 3];
    let mut gas = GasSolver::try_new(grid, settings, bc).expect("solver");
    let eps = vec![1.0; grid.cells()];
    let none = Exchange::none(grid.cells());
    let dt = (0.4 * grid.h[0].min(grid.h[1]) / (2.0 * u0)).min(0.5);
    let exit = |gas: &GasSolver| -> Vec<f64> {
        (0..nx)
            .map(|i| gas.cell_velocity(grid.cell(i, ny - 1, 0))[1])
            .collect()
    };
    let mut t = 0.0;
    let mut prev = exit(&gas);
    loop {
        for _ in 0..100 {
            gas.step(dt, &eps, &none).expect("step");
            t += dt;
        }
        let now = exit(&gas);
        let change = now
            .iter()
            .zip(&prev)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        prev = now;
        if change < 1e-9 * u0 || t > 20_000.0 {
            break;
        }
    }
    let mut max_e = 0.0f64;
    let mut sq = 0.0;
    let mut profile = Vec::new();
    for (i, &u) in prev.iter().enumerate() {
        let x = (i as f64 + 0.5) * grid.h[0];
        let a = 1.5 * u0 * (1.0 - (2.0 * x / w - 1.0).powi(2));
        max_e = max_e.max((u - a).abs());
        sq += (u - a).powi(2);
        profile.push((x, u, a));
    }
    (
        t,
        max_e / (1.5 * u0),
        (sq / nx as f64).sqrt() / (1.5 * u0),
        profile,
    )
}
