//! A short run for instruction counts of the step kernels: the seed's lattice falls
//! until its bottom rows have landed, then `measured` advances it a few hundred steps.
//!
//! ```text
//! cargo build --release -p dem-contact --example step_cost
//! valgrind --tool=callgrind --toggle-collect='*step_cost::measured*' \
//!     target/release/examples/step_cost [-- --3d] [--hertz] [--euler] [--landing 12000] [--steps 500] \
//!     [--friction 0.3] [--restitution 0.9] [--every-term]
//! ```
//! `--settled` starts from a settled bed instead: the lattice's lowest 20 rows (600
//! spheres) settle under the seed's law (e = 0.9, μ = 0.3) until their kinetic energy is
//! below 1e-9 J a particle, then start at rest under the law asked for, which
//! `--landing` steps (e.g. 2000) load. `--friction` and `--restitution` replace the law's μ and e; `--every-term` makes the
//! world compute the terms they make vanish ([`World::compute_every_term`]), to count
//! what leaving them out saves. `--species` builds the world with two species (even and
//! odd ids) whose three pairs all have the scene's law
//! ([`World::try_new_with_species`]): the same bits through the per-pair path, to count
//! what it costs.
//! prints the state hash at the end (as the golden tests compute it), so that two builds
//! can be checked to compute the same bits.

// The example uses only the hash.
#[allow(dead_code)]
#[path = "../tests/support/state.rs"]
mod state;

use dem_contact::bed::Lattice;
use dem_contact::{
    ContactLaw, Dimension, HertzMindlin, Integrator, LinearSpringDashpot, PairLaw, Par, Particles,
    SpeciesContacts, Wall, World, WorldSettings,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let flag = |name: &str| args.iter().any(|a| a == name);
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    let count =
        |name: &str, default: u64| value(name).and_then(|v| v.parse().ok()).unwrap_or(default);
    let real =
        |name: &str, default: f64| value(name).and_then(|v| v.parse().ok()).unwrap_or(default);
    let (friction, restitution) = (real("--friction", 0.3), real("--restitution", 0.9));
    let dim = if flag("--3d") {
        Dimension::Spatial
    } else {
        Dimension::Planar
    };
    let law = if flag("--hertz") {
        ContactLaw::HertzMindlin(HertzMindlin {
            youngs_modulus: 1e8,
            poisson_ratio: 0.3,
            restitution,
            friction,
        })
    } else {
        ContactLaw::Linear(LinearSpringDashpot::new(1.28e5, restitution, friction))
    };
    let integrator = if flag("--euler") {
        Integrator::Euler
    } else {
        Integrator::VelocityVerlet
    };
    let walls = Wall::boxed([0.0; 3], [0.15, 0.9, 0.004]);
    let p = if flag("--settled") {
        settled(walls.clone(), dim)
    } else {
        Lattice::seed_bed().build().expect("lattice")
    };
    let settings = WorldSettings::new(law, dim).with_integrator(integrator);
    let mut world = if flag("--species") {
        let species = SpeciesContacts {
            species_of_id: (0..p.len()).map(|id| (id % 2) as u16).collect(),
            pairs: [[0, 0], [0, 1], [1, 1]]
                .map(|species| PairLaw { species, law })
                .to_vec(),
        };
        World::try_new_with_species(p, walls, settings, &species).expect("world")
    } else {
        World::try_new(p, walls, settings).expect("world")
    };
    if flag("--every-term") {
        world.compute_every_term();
    }
    eprintln!("terms: {:?}", world.contact_terms());
    world
        .advance(count("--landing", 12_000), Par::Seq)
        .expect("finite state");
    measured(&mut world, count("--steps", 500));
    let mut contacts = 0;
    world.for_each_contact_overlap(|_, _, _| contacts += 1);
    eprintln!(
        "{} particles, {} pairs, {contacts} in contact",
        world.particles().len(),
        world.neighbour_pairs()
    );
    println!("{:#018x}", state::state_hash(&world));
}

/// The lowest 20 rows of the seed's lattice settled under the seed's law in `dim`, at
/// rest.
fn settled(walls: Vec<Wall>, dim: Dimension) -> Particles {
    let mut lattice = Lattice::seed_bed();
    lattice.ny = 20;
    let p = lattice.build().expect("lattice");
    let settings = WorldSettings::new(ContactLaw::seed(), dim);
    let mut world = World::try_new(p, walls, settings).expect("world");
    for _ in 0..200 {
        world.advance(1000, Par::Seq).expect("finite state");
        let p = world.particles();
        if p.kinetic_energy() < 1e-9 * p.len() as f64 {
            break;
        }
    }
    let mut p = world.particles().clone();
    p.vel.fill([0.0; 3]);
    p.omega.fill([0.0; 3]);
    p
}

/// The counted part.
#[inline(never)]
fn measured(world: &mut World, steps: u64) {
    world.advance(steps, Par::Seq).expect("finite state");
}
