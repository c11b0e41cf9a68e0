//! The coupled step of the seed's bed and its coupling pass, from the seed's prepared
//! packed bed (`Scene::default()`: 2400 particles, 15 × 45 cells, the 48 m/s jet, fluid
//! step 1e-5 s with its DEM sub-steps) after 0.05 s of fluidization, so that the jet
//! has opened a channel and the porosity changes every step:
//!
//! - `coupled_step`: one `Simulation::step` (porosity, exchange, one gas step, the
//!   drag, the DEM sub-steps) on 1 and 2 threads;
//! - `coupling_pass`: the five coupling calls of a fluid step (porosity, the particle
//!   fluid state, the exchange, the particle fluid state again and the forces) on one
//!   thread, the positions alternating between two states a fluid step apart so that
//!   the stencils are rebuilt once per iteration, as in a step;
//! - `dem_only`: a scene without gas (`gas.enabled = false`, no inlet) from the same
//!   packed bed, one `Simulation::step` against the bare `dem_contact::World` of the
//!   same settings advanced by the same sub-steps: what a scene without gas pays on
//!   top of the DEM.
//!
//! ```text
//! cargo bench --bench coupled
//! ```

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use fluidbed::coupling::{Coupler, Exchange, ParticleFluid, Stencils};
use fluidbed::dem::{Wall, World, WorldSettings};
use fluidbed::sim::{Par, Scene, SimState, Simulation, prepare};

/// The seed's scene and its state after 0.05 s of fluidization from the prepared bed.
fn fluidized() -> (Scene, SimState) {
    let scene = Scene::default();
    let bed = prepare(&scene, Par::Rayon).expect("the seed's bed prepares");
    let mut sim = Simulation::try_new(&scene, bed.particles, Par::Rayon).expect("the scene");
    for _ in 0..5000 {
        sim.step().expect("the step runs");
    }
    (scene, sim.state())
}

fn bench(c: &mut Criterion) {
    let (scene, state) = fluidized();
    let mut g = c.benchmark_group("coupled_step");
    g.sample_size(20);
    g.throughput(Throughput::Elements(1));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool");
        let par = if threads == 1 { Par::Seq } else { Par::Rayon };
        let mut sim = Simulation::restore(&scene, state.clone(), par).expect("the state");
        g.bench_function(BenchmarkId::new("seed_bed", format!("{threads}t")), |b| {
            pool.install(|| b.iter(|| sim.step().expect("the step runs")));
        });
    }
    g.finish();

    let mut sim = Simulation::restore(&scene, state, Par::Seq).expect("the state");
    let before = sim.world().particles().clone();
    sim.step().expect("the step runs");
    let after = sim.world().particles().clone();
    let gas = sim.gas().expect("a scene with gas");
    let coupler = Coupler::try_new(*gas.grid(), scene.coupling).expect("the coupler");
    let (mut st, mut pf, mut ex) = (
        Stencils::new(),
        ParticleFluid::default(),
        Exchange::none(gas.grid().cells()),
    );
    let mut eps = vec![1.0; gas.grid().cells()];
    let mut forces = vec![[0.0; 3]; before.len()];
    let mut g = c.benchmark_group("coupling_pass");
    g.sample_size(30);
    g.throughput(Throughput::Elements(before.len() as u64));
    let mut flip = false;
    g.bench_function("seed_bed_1t", |b| {
        b.iter(|| {
            flip = !flip;
            let p = if flip { &after } else { &before };
            coupler
                .porosity_par(&mut st, p, &mut eps, Par::Seq)
                .unwrap();
            coupler
                .particle_fluid_par(&mut st, gas, &eps, p, &mut pf, Par::Seq)
                .unwrap();
            coupler
                .exchange_par(&mut st, gas, &pf, p, &mut ex, Par::Seq)
                .unwrap();
            coupler
                .particle_fluid_par(&mut st, gas, &eps, p, &mut pf, Par::Seq)
                .unwrap();
            coupler
                .forces_par(&mut st, gas, &pf, p, &mut forces, Par::Seq)
                .unwrap();
        });
    });
    g.finish();
}

/// The seed's packed bed without gas: its `Simulation::step` against the bare world.
fn bench_dem_only(c: &mut Criterion) {
    let mut scene = Scene::default();
    scene.gas.enabled = false;
    scene.inlets.clear();
    let bed = prepare(&scene, Par::Rayon).expect("the seed's bed prepares");
    let mut sim = Simulation::try_new(&scene, bed.particles.clone(), Par::Seq).expect("the scene");
    let n = sim.substeps() as u64;
    let mut settings = WorldSettings::new(scene.contact.law, scene.dem.dimension)
        .with_integrator(scene.dem.integrator)
        .with_gravity(scene.gravity);
    settings.skin_fraction = scene.dem.skin_fraction;
    let b = scene.bed;
    let walls = Wall::boxed([0.0; 3], [b.width, b.height, b.thickness]);
    let mut world = World::try_new(bed.particles, walls, settings).expect("the world");
    world
        .set_dt(scene.time.fluid_dt / n as f64)
        .expect("the step");
    let mut g = c.benchmark_group("dem_only");
    g.sample_size(30);
    g.throughput(Throughput::Elements(1));
    g.bench_function("simulation_step", |b| {
        b.iter(|| sim.step().expect("the step runs"));
    });
    g.bench_function("world_advance", |b| {
        b.iter(|| world.advance(n, Par::Seq).expect("the step runs"));
    });
    g.finish();
}

criterion_group!(benches, bench, bench_dem_only);
criterion_main!(benches);
