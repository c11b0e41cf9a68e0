//! The seed's bed preparation (§3.1, Fig. 4): 2400 spheres of 4 mm, 2700 kg/m³,
//! e = 0.9, μ = 0.3, k_n = 1.28e5 N/m, on a 30 × 80 lattice at 5 mm (jittered by
//! ±0.4 mm, seeded) in the 0.15 × 0.9 × 0.004 m box, falling with no gas until the
//! translational kinetic energy is below 1e-7 J (after t ≥ 0.2 s), dt = t_c/20: the
//! LIGGGHTS comparison's settings (scripts/liggghts). Then 30,000 further steps of the
//! settled bed are timed.
//!
//! ```text
//! cargo run --release --example deposit [-- --planar|--3d] [--kn 1.28e5] [--threads N]
//! ```
//! prints JSON: settle_time, bed_height (mean column top), porosity (bulk slab), and the
//! other measures of bed_sim::bed::measure, wall_seconds, steps, dt,
//! dense_particle_steps_per_second.

use fluidbed::dem::bed::Lattice;
use fluidbed::dem::{ContactLaw, Dimension, LinearSpringDashpot, Par, Wall, World, WorldSettings};
use fluidbed::sim::bed::{measure, settle};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    let k_n: f64 = value("--kn").and_then(|v| v.parse().ok()).unwrap_or(1.28e5);
    let threads: usize = value("--threads").and_then(|v| v.parse().ok()).unwrap_or(1);
    let dim = if args.iter().any(|a| a == "--3d") {
        Dimension::Spatial
    } else {
        Dimension::Planar
    };
    let law = ContactLaw::Linear(LinearSpringDashpot::new(k_n, 0.9, 0.3));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let par = if threads > 1 { Par::Rayon } else { Par::Seq };
    let p = Lattice::seed_bed().build().expect("lattice");
    let walls = Wall::boxed([0.0; 3], [0.15, 0.9, 0.004]);
    let mut world = World::try_new(p, walls, WorldSettings::new(law, dim)).expect("world");
    // LIGGGHTS's dt = t_c/20 uses the undamped period pi sqrt(m*/k_n); ours is damped.
    let m_eff = 0.5 * world.particles().mass[0];
    let dt = std::f64::consts::PI * (m_eff / k_n).sqrt() / 20.0;
    world.set_dt(dt).expect("dt below the limit");
    let t0 = Instant::now();
    let (settle_time, settled) = pool
        .install(|| settle(&mut world, 1e-7, 0.2, 1.5, 1000, par))
        .expect("finite state");
    let settle_wall = t0.elapsed().as_secs_f64();
    let steps_settle = world.steps();
    let m = measure(world.particles(), 0.15, 0.004).expect("a bed");
    let dense_steps = 30_000u64;
    let t1 = Instant::now();
    pool.install(|| world.advance(dense_steps, par).expect("finite state"));
    let dense_wall = t1.elapsed().as_secs_f64();
    let rate = (dense_steps as f64 * world.particles().len() as f64) / dense_wall;
    println!(
        "{{\"mode\": \"{}\", \"threads\": {threads}, \"settled\": {settled}, \"settle_time\": {settle_time:.4}, \"bed_height\": {:.4}, \"bed_height_max\": {:.4}, \"porosity\": {:.4}, \"porosity_surface\": {:.4}, \"wall_seconds\": {settle_wall:.2}, \"steps\": {steps_settle}, \"dt\": {dt:e}, \"neighbour_builds\": {}, \"neighbour_pairs\": {}, \"dense_particle_steps_per_second\": {rate:.4e}}}",
        if dim == Dimension::Planar {
            "planar"
        } else {
            "3d"
        },
        m.height_surface,
        m.height_max,
        m.porosity_bulk.unwrap_or(f64::NAN),
        m.porosity_surface,
        world.neighbour_builds(),
        world.neighbour_pairs(),
    );
}
