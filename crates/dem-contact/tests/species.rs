//! Contact laws per pair of species: each pair's head-on collision rebounds with its own
//! restitution and lasts its own collision time (the linear spring–dashpot's analytic
//! solution), a particle rebounds from a wall with its own species' law, a world whose
//! pair laws are all the world's law gives the bits of a world of one law, and the
//! species' input is validated.

use dem_contact::bed::Lattice;
use dem_contact::{
    ContactLaw, DemError, Dimension, HertzMindlin, LinearSpringDashpot, PairLaw, Par, Particles,
    SpeciesContacts, Wall, World, WorldSettings,
};

mod support;
use support::collision::linear_analytic;
use support::state::{Rng, state_hash};

/// The two species: radius (m) and density (kg/m³).
const SPECIES: [(f64, f64); 2] = [(0.002, 2700.0), (0.0015, 1200.0)];

fn linear(k_n: f64, e: f64, mu: f64) -> ContactLaw {
    ContactLaw::Linear(LinearSpringDashpot::new(k_n, e, mu))
}

/// The laws of the pairs (0, 0), (0, 1) and (1, 1): stiffness and restitution of each.
fn pair_laws() -> Vec<PairLaw> {
    vec![
        PairLaw {
            species: [0, 0],
            law: linear(1.28e5, 0.9, 0.3),
        },
        PairLaw {
            species: [1, 0],
            law: linear(5e4, 0.6, 0.1),
        },
        PairLaw {
            species: [1, 1],
            law: linear(2e4, 0.3, 0.5),
        },
    ]
}

fn law_of(pairs: &[PairLaw], a: u16, b: u16) -> LinearSpringDashpot {
    let found = pairs
        .iter()
        .find(|p| p.species == [a, b] || p.species == [b, a])
        .expect("a pair law");
    match found.law {
        ContactLaw::Linear(l) => l,
        ContactLaw::HertzMindlin(_) => unreachable!("linear laws only"),
    }
}

fn mass(s: u16) -> f64 {
    let (r, rho) = SPECIES[s as usize];
    rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
}

/// Measured restitution and contact duration (s) of a head-on impact at `v` (m/s): of
/// a particle of species `a` on one of `b`, or on a wall (`b = None`), in a world of
/// the two species with the laws of [`pair_laws`] (the world's own law another one).
fn impact(a: u16, b: Option<u16>, v: f64) -> (f64, f64) {
    let (ra, rho_a) = SPECIES[a as usize];
    let mut p = Particles::default();
    let mut species_of_id = vec![a];
    let walls = match b {
        Some(b) => {
            let (rb, rho_b) = SPECIES[b as usize];
            p.push([0.0, ra + rb + 1e-12, 0.0], ra, rho_a).unwrap();
            p.push([0.0, 0.0, 0.0], rb, rho_b).unwrap();
            species_of_id.push(b);
            Vec::new()
        }
        None => {
            p.push([0.0, ra + 1e-12, 0.0], ra, rho_a).unwrap();
            vec![Wall::plane([0.0; 3], [0.0, 1.0, 0.0]).unwrap()]
        }
    };
    let settings =
        WorldSettings::new(linear(1e6, 0.99, 0.0), Dimension::Spatial).with_gravity([0.0; 3]);
    let contacts = SpeciesContacts {
        species_of_id,
        pairs: pair_laws(),
    };
    let mut w = World::try_new_with_species(p, walls, settings, &contacts).unwrap();
    let dt = w.suggested_dt(500.0);
    w.set_dt(dt).unwrap();
    // Equal and opposite momenta: the centre of mass at rest.
    let share = |k: usize| match b {
        Some(b) => [mass(b), mass(a)][k] / (mass(a) + mass(b)),
        None => 1.0,
    };
    let ids = w.particles().id.clone();
    for (&id, vel) in ids.iter().zip(w.velocities_mut()) {
        let id = id as usize;
        let sign = if id == 0 { -1.0 } else { 1.0 };
        *vel = [0.0, sign * share(id) * v, 0.0];
    }
    let relative = |w: &World| {
        let p = w.particles();
        let of = |id: u32| p.id.iter().position(|&i| i == id).unwrap();
        match b {
            Some(_) => p.vel[of(0)][1] - p.vel[of(1)][1],
            None => p.vel[0][1],
        }
    };
    let (mut t, mut t0, mut touching) = (0.0, None, false);
    for _ in 0..1_000_000 {
        w.step(Par::Seq).unwrap();
        t += dt;
        let mut contact = false;
        w.for_each_contact_overlap(|_, _, _| contact = true);
        if b.is_none() {
            contact = w.particles().pos[0][1] < ra;
        }
        if contact && !touching {
            t0 = Some(t);
        }
        if touching && !contact {
            return (-relative(&w) / -v, t - t0.unwrap());
        }
        touching = contact;
    }
    panic!("the impact did not end");
}

#[test]
fn each_pair_rebounds_with_its_own_restitution_and_collision_time() {
    let pairs = pair_laws();
    for (a, b) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
        let law = law_of(&pairs, a, b);
        let m_eff = mass(a) * mass(b) / (mass(a) + mass(b));
        let (t_c, _) = linear_analytic(law.k_n, law.restitution, m_eff, 1.0);
        let (e, duration) = impact(a, Some(b), 1.0);
        assert!(
            (e / law.restitution - 1.0).abs() < 0.01,
            "pair ({a}, {b}): restitution {e}, the pair's {}",
            law.restitution
        );
        // Contact onset and end are found to a step, t_c / 500 or less.
        assert!(
            (duration / t_c - 1.0).abs() < 0.01,
            "pair ({a}, {b}): contact {duration} s, analytic {t_c} s"
        );
    }
}

#[test]
fn a_particle_rebounds_from_a_wall_with_its_own_species_law() {
    let pairs = pair_laws();
    for a in [0, 1] {
        let law = law_of(&pairs, a, a);
        let (t_c, _) = linear_analytic(law.k_n, law.restitution, mass(a), 1.0);
        let (e, duration) = impact(a, None, 1.0);
        assert!(
            (e / law.restitution - 1.0).abs() < 0.01,
            "species {a} on a wall: restitution {e}, its law's {}",
            law.restitution
        );
        assert!((duration / t_c - 1.0).abs() < 0.01, "{duration} vs {t_c}");
    }
}

#[test]
fn the_time_step_limit_is_the_shortest_pair_collision_time() {
    let pairs = pair_laws();
    let (r, rho) = SPECIES[1];
    let mut p = Particles::default();
    p.push([0.01, 0.01, 0.01], r, rho).unwrap();
    p.push([0.02, 0.01, 0.01], 0.002, 2700.0).unwrap();
    let settings = WorldSettings::new(linear(1e3, 0.9, 0.3), Dimension::Spatial);
    let contacts = SpeciesContacts {
        species_of_id: vec![1, 0],
        pairs,
    };
    let w = World::try_new_with_species(p, Vec::new(), settings, &contacts).unwrap();
    // Every pair's and wall's collision time, the lightest particle of each species.
    let pairs = pair_laws();
    let t = |a: u16, b: u16, m_eff: f64| {
        let l = law_of(&pairs, a, b);
        linear_analytic(l.k_n, l.restitution, m_eff, 1.0).0
    };
    let (m0, m1) = (mass(0), mass(1));
    let shortest = [
        t(0, 0, 0.5 * m0),
        t(0, 0, m0),
        t(1, 1, 0.5 * m1),
        t(1, 1, m1),
        t(0, 1, m0 * m1 / (m0 + m1)),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min);
    assert!(
        (w.collision_time() / shortest - 1.0).abs() < 1e-12,
        "{} vs {shortest}",
        w.collision_time()
    );
}

/// A granular gas in a box: a lattice of `law`'s spheres with random velocities, every
/// particle colliding with others and the walls within the run.
fn gas(dim: Dimension, law: ContactLaw, species: Option<&SpeciesContacts>) -> World {
    let lattice = Lattice {
        nx: 8,
        ny: 8,
        spacing: 0.0045,
        spacing_y: None,
        jitter: 0.0002,
        ..Lattice::seed_bed()
    };
    let p = lattice.build().unwrap();
    let walls = Wall::boxed([0.0; 3], [0.04, 0.04, 0.004]);
    let settings = WorldSettings::new(law, dim);
    let mut w = match species {
        Some(s) => World::try_new_with_species(p, walls, settings, s).unwrap(),
        None => World::try_new(p, walls, settings).unwrap(),
    };
    let mut rng = Rng(7);
    let planar = dim == Dimension::Planar;
    for v in w.velocities_mut() {
        for (k, c) in v.iter_mut().enumerate() {
            if !(planar && k == 2) {
                *c = rng.next() - 0.5;
            }
        }
    }
    w
}

fn run(mut w: World, steps: u64, par: Par) -> u64 {
    w.advance(steps, par).unwrap();
    let mut contacts = 0;
    w.for_each_contact_overlap(|_, _, _| contacts += 1);
    assert!(contacts > 0 || w.neighbour_builds() > 1, "nothing happened");
    state_hash(&w)
}

#[test]
fn pair_laws_equal_to_the_worlds_law_give_the_bits_of_one_law() {
    let hertz = ContactLaw::HertzMindlin(HertzMindlin {
        youngs_modulus: 1e8,
        poisson_ratio: 0.3,
        restitution: 0.9,
        friction: 0.3,
    });
    for dim in [Dimension::Planar, Dimension::Spatial] {
        for law in [ContactLaw::seed(), hertz, linear(1.28e5, 1.0, 0.0)] {
            let n = gas(dim, law, None).particles().len();
            let one = SpeciesContacts {
                species_of_id: vec![0; n],
                pairs: vec![PairLaw {
                    species: [0, 0],
                    law,
                }],
            };
            let two = SpeciesContacts {
                species_of_id: (0..n).map(|id| (id % 2) as u16).collect(),
                pairs: [[0, 0], [0, 1], [1, 1]]
                    .map(|species| PairLaw { species, law })
                    .to_vec(),
            };
            let reference = run(gas(dim, law, None), 3000, Par::Seq);
            for s in [&one, &two] {
                let w = gas(dim, law, Some(s));
                assert_eq!(w.contact_terms(), gas(dim, law, None).contact_terms());
                assert_eq!(run(w, 3000, Par::Seq), reference, "{dim:?} {law:?}");
            }
        }
    }
}

#[test]
fn a_world_of_several_laws_is_the_same_on_one_thread_and_on_three() {
    for dim in [Dimension::Planar, Dimension::Spatial] {
        let n = gas(dim, ContactLaw::seed(), None).particles().len();
        let s = SpeciesContacts {
            species_of_id: (0..n).map(|id| (id % 2) as u16).collect(),
            pairs: pair_laws(),
        };
        let one = run(gas(dim, ContactLaw::seed(), Some(&s)), 3000, Par::Seq);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let three = pool.install(|| run(gas(dim, ContactLaw::seed(), Some(&s)), 3000, Par::Rayon));
        assert_eq!(one, three, "{dim:?}");
        // And not the bits of the world's one law.
        assert_ne!(one, run(gas(dim, ContactLaw::seed(), None), 3000, Par::Seq));
    }
}

#[test]
fn bad_species_input_is_refused_with_the_pair_named() {
    let p = Lattice {
        nx: 2,
        ny: 1,
        ..Lattice::seed_bed()
    }
    .build()
    .unwrap();
    let walls = Wall::boxed([0.0; 3], [0.15, 0.9, 0.004]);
    let settings = WorldSettings::new(ContactLaw::seed(), Dimension::Planar);
    let build = |s: &SpeciesContacts| {
        World::try_new_with_species(p.clone(), walls.clone(), settings, s).unwrap_err()
    };
    let with = |pairs: Vec<PairLaw>| SpeciesContacts {
        species_of_id: vec![0, 1],
        pairs,
    };
    let twice = build(&with(vec![
        PairLaw {
            species: [0, 1],
            law: ContactLaw::seed(),
        },
        PairLaw {
            species: [1, 0],
            law: ContactLaw::seed(),
        },
    ]));
    assert!(
        matches!(&twice, DemError::SpeciesPair { species: [1, 0], problem } if problem.contains("twice")),
        "{twice}"
    );
    let hertz = ContactLaw::HertzMindlin(HertzMindlin {
        youngs_modulus: 1e8,
        poisson_ratio: 0.3,
        restitution: 0.9,
        friction: 0.3,
    });
    let kind = build(&with(vec![PairLaw {
        species: [0, 1],
        law: hertz,
    }]));
    assert!(kind.to_string().contains("another kind"), "{kind}");
    let range = build(&with(vec![PairLaw {
        species: [1, 1],
        law: linear(1e5, 1.5, 0.3),
    }]));
    assert!(
        range.to_string().contains("[1, 1]") && range.to_string().contains("restitution"),
        "{range}"
    );
    let short = build(&SpeciesContacts {
        species_of_id: vec![0],
        pairs: Vec::new(),
    });
    assert!(
        matches!(short, DemError::Particle { index: 1, .. }),
        "{short}"
    );
}

#[test]
fn an_elastic_world_of_several_stiffnesses_conserves_its_energy() {
    // e = 1 and mu = 0 for every pair, each of its own stiffness: kinetic, normal-spring
    // (each contact's own k_n) and gravitational energy are conserved by velocity Verlet.
    let elastic = |species: [u16; 2], k_n: f64| PairLaw {
        species,
        law: linear(k_n, 1.0, 0.0),
    };
    for dim in [Dimension::Planar, Dimension::Spatial] {
        let base = linear(1e6, 1.0, 0.0);
        let n = gas(dim, base, None).particles().len();
        let s = SpeciesContacts {
            species_of_id: (0..n).map(|id| (id % 2) as u16).collect(),
            pairs: vec![
                elastic([0, 0], 1.28e5),
                elastic([0, 1], 5e4),
                elastic([1, 1], 2e4),
            ],
        };
        let mut w = gas(dim, base, Some(&s));
        let energy =
            |w: &World| w.particles().kinetic_energy() + w.elastic_energy() + w.potential_energy();
        let e0 = energy(&w);
        let (mut worst, mut contacts) = (0.0f64, 0);
        for _ in 0..30 {
            w.advance(100, Par::Seq).unwrap();
            worst = worst.max((energy(&w) / e0 - 1.0).abs());
            w.for_each_contact_overlap(|_, _, _| contacts += 1);
        }
        assert!(contacts > 0, "{dim:?}: no contact sampled");
        assert!(
            worst < 1e-3,
            "{dim:?}: largest relative energy error {worst}"
        );
    }
}

#[test]
fn a_world_of_several_laws_restored_from_its_state_continues_bit_for_bit() {
    for dim in [Dimension::Planar, Dimension::Spatial] {
        let n = gas(dim, ContactLaw::seed(), None).particles().len();
        let s = SpeciesContacts {
            species_of_id: (0..n).map(|id| (id % 2) as u16).collect(),
            pairs: pair_laws(),
        };
        let mut original = gas(dim, ContactLaw::seed(), Some(&s));
        original.advance(1500, Par::Seq).unwrap();
        let mut restored = gas(dim, ContactLaw::seed(), Some(&s));
        restored.restore(original.state()).unwrap();
        assert_eq!(run(restored, 1500, Par::Seq), run(original, 1500, Par::Seq));
    }
}
