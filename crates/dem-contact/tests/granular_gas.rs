//! Dense granular gases in a box: energy conservation, dissipation, determinism,
//! and input validation.

use dem_contact::{
    ContactLaw, DemError, Dimension, Integrator, LinearSpringDashpot, Par, Particles, Wall, World,
    WorldSettings,
};
use proptest::prelude::*;

mod support;
use support::state::{Rng, state_hash};

/// n^3 spheres of 4 mm on a jittered lattice at solid fraction ~0.3 in a closed box,
/// random velocities of about `speed`.
fn gas(n: usize, law: ContactLaw, integrator: Integrator, speed: f64, seed: u64) -> World {
    let spacing = 0.0052;
    let side = spacing * n as f64;
    let mut rng = Rng(seed);
    let mut p = Particles::default();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let c =
                    |q: usize, r: &mut Rng| (q as f64 + 0.5) * spacing + 0.0002 * (r.next() - 0.5);
                let pos = [c(i, &mut rng), c(j, &mut rng), c(k, &mut rng)];
                p.push(pos, 0.002, 2700.0).unwrap();
            }
        }
    }
    for v in &mut p.vel {
        *v = [0, 1, 2].map(|_| speed * (2.0 * rng.next() - 1.0));
    }
    let settings = WorldSettings::new(law, Dimension::Spatial)
        .with_gravity([0.0; 3])
        .with_integrator(integrator);
    let mut w = World::try_new(p, Wall::boxed([0.0; 3], [side; 3]), settings).unwrap();
    let dt = w.suggested_dt(50.0);
    w.set_dt(dt).unwrap();
    w
}

fn energy(w: &World) -> f64 {
    w.particles().kinetic_energy() + w.elastic_energy()
}

#[test]
fn elastic_frictionless_gas_conserves_energy() {
    // e = 1, mu = 0: kinetic plus normal-spring energy is conserved by velocity Verlet.
    let law = ContactLaw::Linear(LinearSpringDashpot::new(1.28e5, 1.0, 0.0));
    let mut w = gas(7, law, Integrator::VelocityVerlet, 0.5, 1);
    let e0 = energy(&w);
    let mut worst = 0.0f64;
    for _ in 0..10_000 {
        w.step(Par::Seq).unwrap();
        worst = worst.max((energy(&w) / e0 - 1.0).abs());
    }
    assert!(w.particles().len() == 343);
    eprintln!(
        "verlet: largest relative energy error {worst}, pairs {}",
        w.neighbour_pairs()
    );
    assert!(worst < 1e-3, "largest relative energy error {worst}");
}

#[test]
fn first_order_euler_drift_is_bounded() {
    // Reported in docs/dem-contact.md; symplectic Euler keeps the energy bounded too,
    // with a larger O(dt) error.
    let law = ContactLaw::Linear(LinearSpringDashpot::new(1.28e5, 1.0, 0.0));
    let mut w = gas(7, law, Integrator::Euler, 0.5, 1);
    let e0 = energy(&w);
    let mut worst = 0.0f64;
    for _ in 0..10_000 {
        w.step(Par::Seq).unwrap();
        worst = worst.max((energy(&w) / e0 - 1.0).abs());
    }
    eprintln!("euler: largest relative energy error {worst}");
    assert!(worst < 0.05, "largest relative energy error {worst}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// With dissipation (e < 1 or mu > 0), the mechanical energy (kinetic and both
    /// springs' energy) never rises above its
    /// value 200 steps earlier, sampled every 200 steps (a step's own O((omega dt)^2)
    /// exchange between kinetic and spring energy is below 1e-3 of the total).
    #[test]
    fn dissipative_gas_never_gains_energy(e in 0.3..1.0f64, mu in 0.0..0.6f64, seed in 0u64..1000) {
        let e = if mu < 0.05 { e.min(0.95) } else { e };
        let law = ContactLaw::Linear(LinearSpringDashpot::new(1.28e5, e, mu));
        let mut w = gas(5, law, Integrator::VelocityVerlet, 0.5, seed);
        // The tangential springs store energy that friction can hand back to the motion
        // (found by this test at e = 0.998, mu = 0.395): the non-increasing quantity is
        // kinetic plus normal plus tangential spring energy.
        let mechanical = |w: &World| energy(w) + w.tangential_energy();
        let mut prev = mechanical(&w);
        for _ in 0..10 {
            for _ in 0..200 {
                w.step(Par::Seq).unwrap();
            }
            let now = mechanical(&w);
            prop_assert!(now <= prev * (1.0 + 1e-3), "{prev} -> {now}");
            prev = now;
        }
    }
}

fn dense_bed(dim: Dimension) -> World {
    dense_bed_with(dim, Integrator::VelocityVerlet)
}

fn dense_bed_with(dim: Dimension, integrator: Integrator) -> World {
    // 600 spheres settling under gravity into a 6 cm wide bed: many lasting contacts.
    let mut rng = Rng(7);
    let mut p = Particles::default();
    for row in 0..40 {
        for col in 0..15 {
            let x = 0.0025 + col as f64 * 0.004 + 0.0004 * (rng.next() - 0.5);
            let y = 0.0025 + row as f64 * 0.0045 + 0.0004 * (rng.next() - 0.5);
            p.push([x, y, 0.002], 0.0019, 2700.0).unwrap();
        }
    }
    let settings = WorldSettings::new(ContactLaw::seed(), dim).with_integrator(integrator);
    World::try_new(p, Wall::boxed([0.0; 3], [0.061, 0.3, 0.004]), settings).unwrap()
}

#[test]
fn identical_for_one_and_two_threads() {
    for dim in [Dimension::Planar, Dimension::Spatial] {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut w = dense_bed(dim);
                for _ in 0..1000 {
                    w.step(Par::Rayon).unwrap();
                }
                (state_hash(&w), w.neighbour_builds())
            })
        };
        let seq = {
            let mut w = dense_bed(dim);
            for _ in 0..1000 {
                w.step(Par::Seq).unwrap();
            }
            state_hash(&w)
        };
        let (one, builds) = run(1);
        let (two, _) = run(2);
        let (three, _) = run(3);
        // Blocks of ~85 particles, a few rows each: many boundaries and halos.
        let (seven, _) = run(7);
        assert!(builds > 1, "the test must cross neighbour-list rebuilds");
        assert_eq!(one, two, "{dim:?}");
        assert_eq!(one, three, "{dim:?}");
        assert_eq!(one, seven, "{dim:?}");
        assert_eq!(one, seq, "{dim:?}");
    }
}

#[test]
fn advance_is_repeated_steps_bit_for_bit() {
    // `advance` fuses each step's closing kick with the next step's drift; the
    // arithmetic must stay that of separate steps, for either integrator, any thread
    // count, and across neighbour rebuilds.
    for dim in [Dimension::Planar, Dimension::Spatial] {
        for integrator in [Integrator::VelocityVerlet, Integrator::Euler] {
            let bed = || dense_bed_with(dim, integrator);
            let mut stepped = bed();
            for _ in 0..700 {
                stepped.step(Par::Seq).unwrap();
            }
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(2)
                .build()
                .unwrap();
            let mut advanced = bed();
            pool.install(|| {
                for n in [1, 2, 97, 300, 300] {
                    advanced.advance(n, Par::Rayon).unwrap();
                }
            });
            assert!(stepped.neighbour_builds() > 1);
            assert_eq!(stepped.steps(), advanced.steps());
            assert_eq!(
                state_hash(&stepped),
                state_hash(&advanced),
                "{dim:?} {integrator:?}"
            );
        }
    }
}

#[test]
fn worlds_advancing_at_once_on_one_pool_neither_wait_nor_differ() {
    // Two worlds stepped concurrently by tasks of the same two-thread pool: each parallel
    // region is done by whichever threads are free, so neither waits on the other (a
    // barrier per section would deadlock here), and each gives its sequential result.
    let reference = {
        let mut w = dense_bed(Dimension::Planar);
        w.advance(400, Par::Seq).unwrap();
        state_hash(&w)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let (a, b) = pool.install(|| {
        rayon::join(
            || {
                let mut w = dense_bed(Dimension::Planar);
                for _ in 0..40 {
                    w.advance(10, Par::Rayon).unwrap();
                }
                state_hash(&w)
            },
            || {
                let mut w = dense_bed(Dimension::Planar);
                w.advance(400, Par::Rayon).unwrap();
                state_hash(&w)
            },
        )
    });
    assert_eq!(a, reference);
    assert_eq!(b, reference);
}

#[test]
fn a_non_finite_state_stops_the_run_naming_the_particle() {
    // A NaN velocity set mid-run must stop `advance` at the next drift, on one thread
    // and on two, with the same diagnostic, rather than spread through the bed.
    for integrator in [Integrator::VelocityVerlet, Integrator::Euler] {
        let run = |par: Par| {
            let mut w = dense_bed_with(Dimension::Planar, integrator);
            w.advance(50, par).unwrap();
            let k = (0..w.particles().len())
                .find(|&k| w.particles().id[k] == 123)
                .unwrap();
            w.velocities_mut()[k][0] = f64::NAN;
            let err = w.advance(50, par).unwrap_err();
            (err, w.steps())
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let (seq, seq_steps) = run(Par::Seq);
        let (two, two_steps) = pool.install(|| run(Par::Rayon));
        match &seq {
            DemError::NonFinite { id, step, .. } => {
                assert_eq!(*id, 123, "{seq}");
                assert_eq!(*step, 51, "{seq}");
            }
            other => panic!("{other}"),
        }
        assert_eq!(seq, two);
        assert_eq!(seq_steps, two_steps);
        assert!(seq.to_string().contains("123"), "{seq}");
    }
}

#[test]
fn more_threads_than_particles_give_the_same_bits() {
    // Three spheres in a row, the middle one struck: most of eight blocks are empty.
    let world = |d| {
        let mut p = Particles::default();
        for x in [0.01, 0.0141, 0.0182] {
            p.push([x, 0.01, 0.002], 0.002, 2700.0).unwrap();
        }
        p.vel[0] = [1.0, 0.3, 0.0];
        let s = WorldSettings::new(ContactLaw::seed(), d).with_gravity([0.0; 3]);
        World::try_new(p, Wall::boxed([0.0; 3], [0.03, 0.02, 0.004]), s).unwrap()
    };
    for d in [Dimension::Planar, Dimension::Spatial] {
        let mut seq = world(d);
        seq.advance(3000, Par::Seq).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(8)
            .build()
            .unwrap();
        let mut par = world(d);
        pool.install(|| par.advance(3000, Par::Rayon)).unwrap();
        let p = seq.particles();
        let third = (0..3).find(|&k| p.id[k] == 2).unwrap();
        assert!(p.vel[third][0] > 0.1, "the third sphere was struck");
        assert_eq!(state_hash(&seq), state_hash(&par), "{d:?}");
    }
}

#[test]
fn invalid_input_is_refused_with_the_field_named() {
    let mut p = Particles::default();
    assert!(matches!(
        p.push([0.0; 3], 0.0, 2700.0),
        Err(DemError::Particle {
            field: "radius",
            ..
        })
    ));
    assert!(matches!(
        p.push([0.0; 3], 0.002, -1.0),
        Err(DemError::Particle {
            field: "density",
            ..
        })
    ));
    let bad_e = ContactLaw::Linear(LinearSpringDashpot::new(1.28e5, 1.2, 0.3));
    let msg = bad_e.prepare().unwrap_err().to_string();
    assert!(
        msg.contains("restitution") && msg.contains("1.2") && msg.contains("(0, 1]"),
        "{msg}"
    );
    let bad_e0 = ContactLaw::Linear(LinearSpringDashpot::new(1.28e5, 0.0, 0.3));
    assert!(bad_e0.prepare().is_err());
    let bad_mu = ContactLaw::Linear(LinearSpringDashpot::new(1.28e5, 0.9, -0.1));
    assert!(
        bad_mu
            .prepare()
            .unwrap_err()
            .to_string()
            .contains("friction")
    );
    // A particle starting inside a wall.
    let mut p = Particles::default();
    p.push([0.001, 0.01, 0.002], 0.002, 2700.0).unwrap();
    let s = WorldSettings::new(ContactLaw::seed(), Dimension::Planar);
    let err = World::try_new(p.clone(), Wall::boxed([0.0; 3], [0.15, 0.9, 0.004]), s).unwrap_err();
    assert!(
        matches!(
            err,
            DemError::InsideWall {
                index: 0,
                wall: 0,
                ..
            }
        ),
        "{err}"
    );
    // A time step above the limit, with the limit in the message.
    let mut p = Particles::default();
    p.push([0.01, 0.01, 0.002], 0.002, 2700.0).unwrap();
    let mut w = World::try_new(p, Wall::boxed([0.0; 3], [0.15, 0.9, 0.004]), s).unwrap();
    let limit = w.max_dt();
    let err = w.set_dt(2.0 * limit).unwrap_err();
    assert!(err.to_string().contains(&format!("{limit}")), "{err}");
    assert!(w.set_dt(limit).is_ok());
}

/// A world of one sphere in the seed's box.
fn one_sphere() -> (Particles, Vec<Wall>, WorldSettings) {
    let mut p = Particles::default();
    p.push([0.01, 0.01, 0.002], 0.002, 2700.0).unwrap();
    let s = WorldSettings::new(ContactLaw::seed(), Dimension::Planar);
    (p, Wall::boxed([0.0; 3], [0.15, 0.9, 0.004]), s)
}

#[test]
fn a_world_without_particles_is_refused() {
    let (_, walls, s) = one_sphere();
    let err = World::try_new(Particles::default(), walls, s).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(
            err,
            DemError::Parameter {
                field: "particles",
                ..
            }
        ),
        "{msg}"
    );
    assert!(
        msg.contains("particles = 0") && msg.contains("at least one particle"),
        "{msg}"
    );
}

#[test]
fn particle_arrays_of_unequal_length_are_refused() {
    let (mut p, walls, s) = one_sphere();
    p.vel.push([0.0; 3]);
    let msg = World::try_new(p, walls, s).unwrap_err().to_string();
    assert!(
        msg.contains("particles.vel = 2") && msg.contains("one entry per particle"),
        "{msg}"
    );
}

#[test]
fn a_non_finite_or_non_positive_time_step_is_refused() {
    let (p, walls, s) = one_sphere();
    let mut w = World::try_new(p, walls, s).unwrap();
    let dt = w.dt();
    for bad in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
        let msg = w.set_dt(bad).unwrap_err().to_string();
        assert!(
            msg.contains(&format!("dt = {bad}")) && msg.contains("finite and > 0 s"),
            "{msg}"
        );
        assert_eq!(
            w.dt().to_bits(),
            dt.to_bits(),
            "a refused step leaves dt as it was"
        );
    }
}
