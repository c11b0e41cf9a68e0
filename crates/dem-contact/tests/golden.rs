//! Golden hashes: the seed's lattice falling into its box until its lower rows have
//! landed and press on each other, for both dimensions, both contact laws and both
//! integrators, sequentially and on 2 and 3 threads, through `step` and through
//! `advance`. Every refactor of the crate must leave these bits unchanged.
//!
//! Each variant runs the fall once to `LANDING` steps, then from a clone of that world
//! the last `TAIL` steps through each of the six paths, which costs less than six whole
//! runs; all six must give the pinned hash.

use dem_contact::bed::Lattice;
use dem_contact::{
    ContactLaw, Dimension, HertzMindlin, Integrator, Par, Wall, World, WorldSettings,
};

use crate::Law::{Hertz, Linear};
use Dimension::{Planar, Spatial};
use Integrator::{Euler, VelocityVerlet as Verlet};

mod support;
use support::state::state_hash;

/// Steps to the clone: 0.055 s (linear) and 0.098 s (Hertz–Mindlin) of fall at
/// `t_c / 20`, by which the bottom rows have landed.
const LANDING: u64 = 18_500;
/// Steps after the clone, through each path: a few neighbour rebuilds.
const TAIL: u64 = 1_500;

/// The contact laws of the golden runs.
#[derive(Debug, Clone, Copy)]
enum Law {
    /// `ContactLaw::seed()`: linear, k_n = 1.28e5 N/m, e = 0.9, μ = 0.3.
    Linear,
    /// Hertz–Mindlin, E = 1e8 Pa, ν = 0.3, e = 0.9, μ = 0.3.
    Hertz,
}

impl Law {
    fn contact_law(self) -> ContactLaw {
        match self {
            Law::Linear => ContactLaw::seed(),
            Law::Hertz => ContactLaw::HertzMindlin(HertzMindlin {
                youngs_modulus: 1e8,
                poisson_ratio: 0.3,
                restitution: 0.9,
                friction: 0.3,
            }),
        }
    }
}

/// The hash of each variant after `LANDING + TAIL` steps (see `state_hash`).
///
/// Re-mint only when the physics is meant to change, and say so in the commit message;
/// a refactor must leave every hash as it is.
const GOLDEN: [(Dimension, Law, Integrator, u64); 8] = [
    (Planar, Linear, Euler, 0x4211e991a0b360dd),
    (Planar, Linear, Verlet, 0x26bd023564c76030),
    (Planar, Hertz, Euler, 0x17edb475bd8207cf),
    (Planar, Hertz, Verlet, 0x86d6dc9559713b52),
    (Spatial, Linear, Euler, 0xe10602ea6301460a),
    (Spatial, Linear, Verlet, 0x010c408eb3b80344),
    (Spatial, Hertz, Euler, 0x20a3b52f022f1eb8),
    (Spatial, Hertz, Verlet, 0x32011578ac4bf210),
];

/// The seed's lattice in the seed's box, `dt = t_c / 20`.
fn lattice_world(dim: Dimension, law: Law, integrator: Integrator) -> World {
    let p = Lattice::seed_bed().build().unwrap();
    let walls = Wall::boxed([0.0; 3], [0.15, 0.9, 0.004]);
    let settings = WorldSettings::new(law.contact_law(), dim).with_integrator(integrator);
    let mut w = World::try_new(p, walls, settings).unwrap();
    let dt = w.suggested_dt(20.0);
    w.set_dt(dt).unwrap();
    w
}

/// How a run is driven.
#[derive(Debug, Clone, Copy)]
enum Drive {
    /// One `step` call per step.
    Step,
    /// `advance` in uneven chunks.
    Advance,
}

/// `n` steps (`n` > 1000) driven by `drive`.
fn run(w: &mut World, n: u64, drive: Drive, par: Par) {
    match drive {
        Drive::Step => {
            for _ in 0..n {
                w.step(par).unwrap();
            }
        }
        Drive::Advance => {
            for chunk in [1, 2, 997, n - 1000] {
                w.advance(chunk, par).unwrap();
            }
        }
    }
}

/// `world` advanced `TAIL` steps on `threads` threads (`None`: `Par::Seq`).
fn tail(world: &World, threads: Option<usize>, drive: Drive) -> World {
    let mut w = world.clone();
    match threads {
        None => run(&mut w, TAIL, drive, Par::Seq),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap();
            pool.install(|| run(&mut w, TAIL, drive, Par::Rayon));
        }
    }
    w
}

/// Particles pressed by a contact (a non-zero contact force).
fn touching(w: &World) -> usize {
    let p = w.particles();
    p.f_contact
        .iter()
        .filter(|f| f.iter().any(|&c| c != 0.0))
        .count()
}

fn check(variant: usize) {
    let (dim, law, integrator, golden) = GOLDEN[variant];
    let mut landed = lattice_world(dim, law, integrator);
    run(&mut landed, LANDING, Drive::Advance, Par::Seq);
    for threads in [None, Some(2), Some(3)] {
        for drive in [Drive::Step, Drive::Advance] {
            let w = tail(&landed, threads, drive);
            let what =
                format!("{dim:?} {law:?} {integrator:?} on {threads:?} threads by {drive:?}");
            assert_eq!(w.steps(), LANDING + TAIL);
            assert!(
                w.neighbour_builds() > landed.neighbour_builds(),
                "{what}: the tail must cross a neighbour rebuild"
            );
            // A row of the lattice is 30 particles.
            assert!(touching(&w) >= 30, "{what}: {} in contact", touching(&w));
            let hash = state_hash(&w);
            assert_eq!(hash, golden, "{what}: {hash:#018x}");
        }
    }
}

#[test]
fn planar_linear_euler() {
    check(0);
}

#[test]
fn planar_linear_verlet() {
    check(1);
}

#[test]
fn planar_hertz_euler() {
    check(2);
}

#[test]
fn planar_hertz_verlet() {
    check(3);
}

#[test]
fn spatial_linear_euler() {
    check(4);
}

#[test]
fn spatial_linear_verlet() {
    check(5);
}

#[test]
fn spatial_hertz_euler() {
    check(6);
}

#[test]
fn spatial_hertz_verlet() {
    check(7);
}
