//! A short fixed run of the gas alone, for instruction counts and peak memory: the seed's
//! 48 m/s jet of 10 mm and a porosity wave travelling up, `--steps` steps of 1e-5 s
//! (default 200), on `--nx × --ny` cells of the seed's 10 × 20 mm (default 15 × 45, the
//! seed's grid), in a bed `NX · 10 mm` wide and `NY · 20 mm` tall, one jet per 15 cells
//! of width (per 0.15 m, the seed's bed width), each at the middle of its span.
//!
//! ```text
//! cargo build --release -p fv-gas --example jet_steps
//! valgrind --tool=callgrind target/release/examples/jet_steps --steps 200
//! valgrind --tool=callgrind target/release/examples/jet_steps --nx 60 --ny 180 --steps 20
//! valgrind --tool=callgrind target/release/examples/jet_steps --pressure-solver cg-lagged
//! ```
//! prints one JSON line: nx, ny, cells, steps, the FNV-1a 64 hash of the final face
//! velocities and pressures (so that two builds can be checked to give the same bits),
//! and the peak resident memory (`VmHWM` of /proc/self/status, KiB; not meaningful
//! under valgrind). `--pressure-solver` chooses the pressure solver: `direct` (the
//! default, faer's sparse Cholesky), `cg-jacobi` or `cg-lagged` (faer's conjugate
//! gradient with the Jacobi or the lagged Cholesky preconditioner, at the default
//! tolerance and refactorisation threshold, and at most `--cg-max-iters` iterations,
//! default 500); with a conjugate gradient the line also has its solver's
//! name, the mean iterations per pressure solve, the factorisations and the direct
//! fallbacks.

use fv_gas::{
    Boundaries, DEFAULT_CG_MAX_ITERS, DEFAULT_CG_REL_TOL, DEFAULT_REFACTOR_AFTER, Exchange,
    GasSettings, GasSolver, Grid, Inlet, Preconditioner, PressureSolver, Top,
};

/// Cell width (m), the seed's.
const CELL_DX: f64 = 0.01;
/// Cell height (m), the seed's.
const CELL_DY: f64 = 0.02;
/// Bed thickness (m), the seed's pseudo-2D bed.
const THICKNESS: f64 = 0.004;
/// Cells of width one jet serves (the seed's 0.15 m bed).
const CELLS_PER_JET: usize = 15;
/// The jet's face velocity (m/s).
const JET_VELOCITY: f64 = 48.0;
/// Fluid step (s).
const DT: f64 = 1e-5;

fn number(args: &[String], name: &str, default: usize) -> usize {
    match args.iter().position(|a| a == name) {
        None => default,
        Some(i) => args
            .get(i + 1)
            .and_then(|v| v.parse::<usize>().ok())
            .unwrap_or_else(|| {
                eprintln!("error: {name} needs a whole number after it");
                std::process::exit(2)
            }),
    }
}

/// The pressure solver named by `--pressure-solver` (default `direct`), a conjugate
/// gradient's iteration limit `--cg-max-iters` (default [`DEFAULT_CG_MAX_ITERS`]).
fn pressure_solver(args: &[String]) -> (&str, PressureSolver) {
    let max_iters = number(args, "--cg-max-iters", DEFAULT_CG_MAX_ITERS);
    let name = match args.iter().position(|a| a == "--pressure-solver") {
        None => "direct",
        Some(i) => args.get(i + 1).map_or("", String::as_str),
    };
    let solver = match name {
        "direct" => Ok(PressureSolver::Direct),
        "cg-jacobi" => {
            PressureSolver::try_cg(DEFAULT_CG_REL_TOL, max_iters, Preconditioner::Jacobi)
        }
        "cg-lagged" => PressureSolver::try_cg(
            DEFAULT_CG_REL_TOL,
            max_iters,
            Preconditioner::LaggedCholesky {
                refactor_after: DEFAULT_REFACTOR_AFTER,
            },
        ),
        other => {
            eprintln!(
                "error: --pressure-solver '{other}': expected direct, cg-jacobi or cg-lagged"
            );
            std::process::exit(2)
        }
    };
    let solver = solver.unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    (name, solver)
}

/// The peak resident set size (KiB), `VmHWM` of /proc/self/status.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let nx = number(&args, "--nx", 15);
    let ny = number(&args, "--ny", 45);
    let steps = number(&args, "--steps", 200);
    let (solver_name, pressure_solver) = pressure_solver(&args);
    let width = CELL_DX * nx as f64;
    let height = CELL_DY * ny as f64;
    let grid = Grid::planar(nx, ny, width, height, THICKNESS).unwrap_or_else(|e| {
        eprintln!("error: grid: {e}");
        std::process::exit(2)
    });
    let jets = nx.div_ceil(CELLS_PER_JET);
    let inlets = (0..jets)
        .map(|i| {
            let centre_cell = (i * CELLS_PER_JET + CELLS_PER_JET / 2).min(nx - 1);
            let x_min = CELL_DX * centre_cell as f64;
            Inlet::new(x_min, x_min + CELL_DX, JET_VELOCITY)
        })
        .collect();
    let bc = Boundaries {
        inlets,
        top: Top::Outlet { pressure: 0.0 },
    };
    let settings = GasSettings {
        pressure_solver,
        ..GasSettings::air()
    };
    let mut gas = GasSolver::try_new(grid, settings, bc).expect("solver");
    // The wave is in bed height (m): the same field on the taller beds.
    let mut eps_g = vec![0.0; grid.cells()];
    let wave = |t: f64, eps_g: &mut [f64]| {
        for (c, e) in eps_g.iter_mut().enumerate() {
            *e = 0.675 + 0.275 * (40.0 * (grid.cell_centre(c)[1] - 0.5 * t)).sin();
        }
    };
    wave(0.0, &mut eps_g);
    gas.set_porosity(&eps_g).expect("porosity");
    let none = Exchange::none(grid.cells());
    for step in 1..=steps {
        wave(step as f64 * DT, &mut eps_g);
        gas.step(DT, &eps_g, &none).expect("step");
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
    let rss = peak_rss_kib().map_or("null".to_string(), |k| k.to_string());
    let counts = gas.pressure_counts();
    let cg = match pressure_solver {
        PressureSolver::Direct => String::new(),
        PressureSolver::Cg { .. } => format!(
            ", \"pressure_solver\": \"{solver_name}\", \"cg_iterations_per_solve\": {:.2}, \"refactorizations\": {}, \"fallbacks\": {}",
            counts.cg_iterations as f64 / counts.solves.max(1) as f64,
            counts.refactorizations,
            counts.fallbacks
        ),
    };
    println!(
        "{{\"nx\": {nx}, \"ny\": {ny}, \"cells\": {}, \"steps\": {steps}, \"hash\": \"{h:#018x}\", \"vm_hwm_kib\": {rss}{cg}}}",
        grid.cells()
    );
}
