//! How the coupled step's cost grows with the bed: the seed's bed (`Scene::default()`)
//! widened `k` times and heightened `m` times at the same fill and cell size: width
//! 0.15·k m, height 0.9·m m, `15k × 45m` gas cells of 10 × 20 mm, a `30k × 80m` lattice
//! of 4 mm spheres (5 mm columns, rows at 11.25 mm: the seed's lattice, repeated), and
//! one 48 m/s jet of 10 mm at the middle of each 0.15 m of width (`k` jets, so the gas
//! flow per bed width is the seed's).
//!
//! The run starts from the lattice itself, without the seed's settling (§3.1): a settled
//! bed of 240 000 particles would take far too long to prepare here. The lattice is
//! loose (no two spheres touch), so the DEM's contact forces are fewer than in a packed
//! bed. `--warmup` fluid steps are taken first, then `--steps` more; run it twice under
//! callgrind with `S` and `2S` steps (same warm-up) and divide the difference by `S` for
//! the instructions of one fluid step.
//!
//! ```text
//! cargo build --release --example scaling
//! target/release/examples/scaling --width 10 --height 10 --warmup 200 --steps 3
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cg_scale.%p \
//!     target/release/examples/scaling --width 1 --height 1 --warmup 200 --steps 100
//! ```
//! prints one JSON line: the factors, particles, gas cells, DEM sub-steps per fluid
//! step, steps taken, the final pressure drop (Pa) and the peak resident memory
//! (`VmHWM` of /proc/self/status, KiB; not meaningful under valgrind).

use bed_sim::{InletSpec, Par, Scene, Simulation};

/// The seed's bed width (m), the span one jet serves.
const SEED_WIDTH: f64 = 0.15;
/// The seed's bed height (m).
const SEED_HEIGHT: f64 = 0.9;
/// The jet's width (m), one gas cell.
const JET_WIDTH: f64 = 0.01;
/// The jet's face velocity (m/s).
const JET_VELOCITY: f64 = 48.0;

/// The command line: width and height factors, warm-up and measured fluid steps.
struct Args {
    width_factor: usize,
    height_factor: usize,
    warmup: u64,
    steps: u64,
}

fn parse_args() -> Args {
    let args: Vec<String> = std::env::args().collect();
    let number = |name: &str, default: u64| -> u64 {
        match args.iter().position(|a| a == name) {
            None => default,
            Some(i) => args
                .get(i + 1)
                .and_then(|v| v.parse::<u64>().ok())
                .unwrap_or_else(|| {
                    eprintln!("error: {name} needs a whole number after it");
                    std::process::exit(2)
                }),
        }
    };
    let factor = |name: &str| -> usize {
        let k = number(name, 1);
        if k == 0 {
            eprintln!("error: {name} = 0; expected a factor of at least 1");
            std::process::exit(2)
        }
        k as usize
    };
    Args {
        width_factor: factor("--width"),
        height_factor: factor("--height"),
        warmup: number("--warmup", 200),
        steps: number("--steps", 100),
    }
}

/// The seed's scene scaled `k` times in width and `m` times in height.
fn scaled_scene(k: usize, m: usize) -> Scene {
    let mut scene = Scene::default();
    scene.bed.width = SEED_WIDTH * k as f64;
    scene.bed.height = SEED_HEIGHT * m as f64;
    scene.grid.nx *= k;
    scene.grid.ny *= m;
    scene.particles.nx *= k;
    scene.particles.ny *= m;
    scene.inlets = (0..k)
        .map(|i| {
            let centre = SEED_WIDTH * (i as f64 + 0.5);
            InletSpec::constant(
                centre - 0.5 * JET_WIDTH,
                centre + 0.5 * JET_WIDTH,
                JET_VELOCITY,
            )
        })
        .collect();
    scene
}

/// The peak resident set size (KiB), `VmHWM` of /proc/self/status; `None` where
/// that file is not there.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn main() {
    let args = parse_args();
    let scene = scaled_scene(args.width_factor, args.height_factor);
    let fill = scene.initial_fill().unwrap_or_else(|e| {
        eprintln!("error: scene: {e}");
        std::process::exit(1)
    });
    let particles = fill.particles.len();
    let mut sim = Simulation::try_new(&scene, fill.particles, Par::Seq).unwrap_or_else(|e| {
        eprintln!("error: simulation: {e}");
        std::process::exit(1)
    });
    let mut dp = f64::NAN;
    for _ in 0..args.warmup + args.steps {
        dp = sim
            .step()
            .unwrap_or_else(|e| {
                eprintln!("error: step {}: {e}", sim.steps() + 1);
                std::process::exit(1)
            })
            .dp;
    }
    let rss = peak_rss_kib().map_or("null".to_string(), |k| k.to_string());
    println!(
        "{{\"width_factor\": {}, \"height_factor\": {}, \"particles\": {}, \"cells\": {}, \
         \"substeps\": {}, \"steps\": {}, \"dp\": {}, \"vm_hwm_kib\": {}}}",
        args.width_factor,
        args.height_factor,
        particles,
        scene.gas_cells(),
        sim.substeps(),
        sim.steps(),
        dp,
        rss
    );
}
