//! ns per particle-step of the seed's settled 2400-particle bed (dem-contact), planar
//! and 3D, on 1 and 2 threads: 100 steps per iteration through `World::advance`, as
//! the coupled bed and the `deposit` example run them. The bed is prepared once per
//! mode as in `cargo run --release -p dem-contact --example deposit` (LIGGGHTS peer
//! settings).
//!
//! ```text
//! cargo bench --bench dem
//! ```

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fluidbed::dem::bed::Lattice;
use fluidbed::dem::{ContactLaw, Dimension, Par, Wall, World, WorldSettings};
use fluidbed::sim::bed::settle;

fn settled(dim: Dimension) -> World {
    let p = Lattice::seed_bed().build().unwrap();
    let walls = Wall::boxed([0.0; 3], [0.15, 0.9, 0.004]);
    let mut w = World::try_new(p, walls, WorldSettings::new(ContactLaw::seed(), dim)).unwrap();
    let m_eff = 0.5 * w.particles().mass[0];
    w.set_dt(std::f64::consts::PI * (m_eff / 1.28e5).sqrt() / 20.0)
        .unwrap();
    settle(&mut w, 1e-7, 0.2, 1.5, 1000, Par::Rayon).unwrap();
    w
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dem_settled_bed");
    const STEPS: u64 = 100;
    g.throughput(Throughput::Elements(2400 * STEPS));
    g.sample_size(30);
    for (name, dim) in [("planar", Dimension::Planar), ("3d", Dimension::Spatial)] {
        let world = settled(dim);
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let par = if threads == 1 { Par::Seq } else { Par::Rayon };
            let mut w = world.clone();
            g.bench_function(format!("{name}/{threads}-thread"), |b| {
                pool.install(|| b.iter(|| w.advance(STEPS, par).unwrap()))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
