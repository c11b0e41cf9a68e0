//! Binary collisions against analytic solutions, property-tested over the range:
//! e in [0.05, 1], k_n in [1e3, 1e8] N/m, impact speed 0.01-10 m/s, particle-particle and
//! particle-wall.

use dem_contact::{ContactLaw, HertzMindlin, Integrator, LinearSpringDashpot};
use proptest::prelude::*;
use std::f64::consts::PI;

mod support;
use support::collision::{Impact, hertz_analytic, linear_analytic};

const R: f64 = 0.002;
const RHO: f64 = 2700.0;

fn mass() -> f64 {
    RHO * 4.0 / 3.0 * PI * R.powi(3)
}

fn linear(k_n: f64, e: f64, mu: f64) -> ContactLaw {
    ContactLaw::Linear(LinearSpringDashpot::new(k_n, e, mu))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn linear_head_on_matches_analytic(
        e in 0.05..=1.0f64,
        log_k in 3.0..=8.0f64,
        log_v in -2.0..=1.0f64,
        wall in any::<bool>(),
    ) {
        let (k_n, v) = (10f64.powf(log_k), 10f64.powf(log_v));
        let mut imp = Impact::new(linear(k_n, e, 0.3), v);
        imp.wall = wall;
        let rep = imp.run().unwrap();
        let m_eff = if wall { mass() } else { 0.5 * mass() };
        let (t_c, x_max) = linear_analytic(k_n, e, m_eff, v);
        prop_assert!((rep.restitution / e - 1.0).abs() < 0.01, "e {e}: measured {}", rep.restitution);
        prop_assert!((rep.contact_time / t_c - 1.0).abs() < 0.02, "t_c {t_c}: {}", rep.contact_time);
        prop_assert!((rep.max_overlap / x_max - 1.0).abs() < 0.02, "x {x_max}: {}", rep.max_overlap);
    }

    #[test]
    fn hertz_head_on_restitution_is_e(
        e in 0.05..=1.0f64,
        log_v in -2.0..=1.0f64,
        wall in any::<bool>(),
    ) {
        let law = ContactLaw::HertzMindlin(HertzMindlin {
            youngs_modulus: 1e8, poisson_ratio: 0.3, restitution: e, friction: 0.3,
        });
        let mut imp = Impact::new(law, 10f64.powf(log_v));
        imp.wall = wall;
        let rep = imp.run().unwrap();
        prop_assert!((rep.restitution / e - 1.0).abs() < 0.01, "e {e}: measured {}", rep.restitution);
    }
}

#[test]
fn undamped_hertz_matches_hertz_theory() {
    // E = 1e8 Pa, nu = 0.3: E* = E / (2 (1 - nu^2)) between two spheres and a wall of
    // the same material.
    let e_star = 1e8 / (2.0 * (1.0 - 0.09));
    for wall in [false, true] {
        for v in [0.01, 0.1, 1.0, 10.0] {
            let law = ContactLaw::HertzMindlin(HertzMindlin {
                youngs_modulus: 1e8,
                poisson_ratio: 0.3,
                restitution: 1.0,
                friction: 0.0,
            });
            let mut imp = Impact::new(law, v);
            imp.wall = wall;
            imp.steps_per_collision = 400.0;
            let rep = imp.run().unwrap();
            let (m_eff, r_eff) = if wall {
                (mass(), R)
            } else {
                (0.5 * mass(), 0.5 * R)
            };
            let (t, x) = hertz_analytic(e_star, r_eff, m_eff, v);
            assert!(
                (rep.contact_time / t - 1.0).abs() < 0.02,
                "v {v}: {} vs {t}",
                rep.contact_time
            );
            assert!(
                (rep.max_overlap / x - 1.0).abs() < 0.02,
                "v {v}: {} vs {x}",
                rep.max_overlap
            );
            assert!((rep.restitution - 1.0).abs() < 0.01);
        }
    }
}

#[test]
fn first_order_euler_restitution_error_is_reported() {
    // The seed's first-order Euler at the default 500 steps per collision: its error in
    // e is what docs/dem-contact.md reports; here it must at least stay within 5 %.
    let mut imp = Impact::new(linear(1.28e5, 0.9, 0.3), 1.0);
    imp.integrator = Integrator::Euler;
    let rep = imp.run().unwrap();
    assert!(
        (rep.restitution / 0.9 - 1.0).abs() < 0.05,
        "{}",
        rep.restitution
    );
}
