//! Property tests over the whole documented domain: eps_g in [0.2, 1], Re_p from 1e-12
//! to 1e6 and zero slip, 4 mm particles in air.

use drag_correlations::{DragCorrelation, DragModel, DragState, Ehkl};
use proptest::prelude::*;
use std::f64::consts::PI;

const MU: f64 = 1.8e-5;
const RHO: f64 = 1.205;
const D: f64 = 4e-3;
/// Relative step of the continuity probe.
const H: f64 = 1e-9;
/// Largest relative change allowed across a step of H for a continuous model.
const JUMP_TOL: f64 = 2e-3;

fn state(eps_g: f64, re_p: f64) -> DragState {
    DragState::try_new(eps_g, 0.0, D, RHO, MU)
        .unwrap()
        .with_re_p(re_p)
}

/// Relative difference, with an absolute floor of 1e-3 kg m^-3 s^-1 (negligible next to
/// the Stokes value 18 mu/d^2 = 20 that bounds beta/eps_p below elsewhere) so that a coefficient that tends linearly to
/// zero (Ergun's viscous term at eps_g -> 1, zero slip) is not reported as a jump.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-3)
}

/// The two states a continuity probe compares: a step of H in eps_g (downwards at 1)
/// or in slip.
fn probe(s: DragState, in_slip: bool) -> (DragState, DragState) {
    let mut t = s;
    if in_slip {
        t.slip = if s.slip > 0.0 {
            s.slip * (1.0 + H)
        } else {
            1e-12
        };
    } else if s.eps_g * (1.0 + H) <= 1.0 {
        t.eps_g = s.eps_g * (1.0 + H);
    } else {
        t.eps_g = s.eps_g * (1.0 - H);
    }
    (s, t)
}

/// Whether the pair straddles a discontinuity that the crate documents.
fn documented_jump(m: DragModel, a: &DragState, b: &DragState) -> bool {
    let across = |x: f64, y: f64, at: f64| (x < at) != (y < at);
    let wen_yu_used = |s: &DragState| match m {
        DragModel::Gidaspow => s.eps_g >= 0.8,
        DragModel::GidaspowBlend => s.eps_g > 0.7,
        DragModel::WenYu => true,
        _ => false,
    };
    let newton = wen_yu_used(a) && wen_yu_used(b) && across(a.re_p(), b.re_p(), 1000.0);
    match m {
        DragModel::Gidaspow => newton || across(a.eps_g, b.eps_g, 0.8),
        DragModel::Ehkl => (a.eps_p() <= 0.01) != (b.eps_p() <= 0.01),
        _ => newton,
    }
}

/// eps_g: anywhere in the domain, or on one of the models' internal switches.
fn eps_strategy() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => 0.2..=1.0f64,
        1 => prop::sample::select(vec![
            0.7, 0.8, 1.0 - 0.0953, 0.9, 0.6, 0.99, 1.0 - 0.01, 1.0, 0.2
        ]).prop_flat_map(|e: f64| prop::sample::select(vec![e, e * (1.0 - H), e * (1.0 + H)]))
          .prop_map(|e: f64| e.min(1.0)),
    ]
}

/// Re_p: log-uniform over [1e-12, 1e6], exactly 0, the Wen–Yu switch, or EHKL's
/// transition Reynolds number at this porosity.
fn re_strategy(eps_g: f64) -> impl Strategy<Value = f64> {
    let ehkl_switch = 2.0 * Ehkl::transition_re(1.0 - eps_g);
    prop_oneof![
        6 => (-12.0..=6.0f64).prop_map(|e| 10f64.powf(e)),
        1 => Just(0.0),
        1 => Just(1000.0),
        2 => Just(ehkl_switch).prop_filter("finite", |r| r.is_finite() && *r >= 0.0),
    ]
}

fn domain() -> impl Strategy<Value = DragState> {
    eps_strategy().prop_flat_map(|e| re_strategy(e).prop_map(move |r| state(e, r)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// (a) Continuity: away from the documented discontinuities, a relative step of
    /// 1e-9 in eps_g or in slip changes beta by less than 2e-3. Compared as
    /// beta/eps_p, which is equivalent for eps_p > 0 and stays meaningful at eps_g = 1,
    /// where beta itself is 0.
    #[test]
    fn continuous_except_where_documented(s in domain(), in_slip in any::<bool>()) {
        let (a, b) = probe(s, in_slip);
        for m in DragModel::ALL {
            if documented_jump(m, &a, &b) {
                continue;
            }
            let j = rel(m.beta_per_solid_fraction(&a), m.beta_per_solid_fraction(&b));
            prop_assert!(j < JUMP_TOL, "{m}: jump {j} between {a:?} and {b:?}");
        }
    }

    /// (b) beta and the force coefficient are finite and non-negative; beta > 0 in any
    /// suspension (eps_g < 1).
    #[test]
    fn positive_and_finite(s in domain()) {
        for m in DragModel::ALL {
            let beta = m.beta(&s);
            let k = m.force_coefficient(&s);
            prop_assert!(beta.is_finite() && beta >= 0.0, "{m}: beta {beta} at {s:?}");
            prop_assert!(k.is_finite() && k >= 0.0, "{m}: k {k} at {s:?}");
            if s.eps_g < 1.0 {
                prop_assert!(beta > 0.0, "{m}: beta {beta} at {s:?}");
            }
        }
    }

    /// (c) beta does not decrease with slip at fixed eps_g. Di Felice is the exception
    /// below eps_g ~ 0.43 (see `di_felice_decreases_with_slip_in_dense_beds`).
    #[test]
    fn non_decreasing_in_slip(s in domain(), factor in 1.0..4.0f64) {
        let mut t = s;
        t.slip = if s.slip > 0.0 { s.slip * factor } else { 1e-9 * factor };
        for m in DragModel::ALL {
            if m == DragModel::DiFelice && s.eps_g < 0.45 {
                continue;
            }
            let (b0, b1) = (m.beta(&s), m.beta(&t));
            prop_assert!(b1 >= b0 * (1.0 - 1e-12), "{m}: {b0} -> {b1} from {s:?} to {t:?}");
        }
    }

    /// (d) As eps_g -> 1 the force on one particle tends to the model's isolated-sphere
    /// drag. Independent formulas: Wen–Yu family and Tenneti, Schiller–Naumann
    /// `3 pi mu d (1 + 0.15 Re^0.687)` (Newton's 0.44 above Re = 1000 for Wen–Yu);
    /// Di Felice, Dallavalle `pi/8 mu d (0.63 sqrt(Re) + 4.8)^2`; Beetstra, its own
    /// single-sphere fit `F(0, Re)`. (Ergun has no such limit; EHKL's tends to Stokes only
    /// as Re -> 0, see `ehkl_dilute_limit_is_not_an_isolated_sphere_law`.)
    #[test]
    fn isolated_sphere_limit(log_re in -12.0..6.0f64) {
        let re = 10f64.powf(log_re);
        // Tenneti's 0.48 phi^(1/3) term makes the approach slow: 5e-6 at eps_p = 1e-15.
        let s = state(1.0 - 1e-15, re);
        let sn = 3.0 * PI * MU * D * (1.0 + 0.15 * re.powf(0.687));
        let newton = PI * D * D / 8.0 * 0.44 * RHO * s.slip;
        let wen_yu = if re < 1000.0 { sn } else { newton };
        let a = 0.63 * re.sqrt() + 4.8;
        let dallavalle = PI / 8.0 * MU * D * a * a;
        let bvk_f = 1.0 + 0.413 * re / 24.0 * (1.0 + 8.4 * re.powf(-0.343))
            / (1.0 + re.powf(-0.5));
        let bvk = 3.0 * PI * MU * D * bvk_f;
        for (m, expected) in [
            (DragModel::Gidaspow, wen_yu),
            (DragModel::GidaspowBlend, wen_yu),
            (DragModel::WenYu, wen_yu),
            (DragModel::Tenneti, sn),
            (DragModel::DiFelice, dallavalle),
            (DragModel::Beetstra, bvk),
        ] {
            let k = m.force_coefficient(&s);
            prop_assert!(rel(k, expected) < 1e-5, "{m}: {k} vs {expected} at Re {re}");
        }
    }
}

#[test]
fn continuity_probe_finds_the_gidaspow_step_at_0_8() {
    // At 1 m/s the Ergun side gives about 2.2x the Wen-Yu side at eps_g = 0.8. The seed's
    // `>=` puts 0.8 itself on the Wen-Yu side.
    let at = DragState::try_new(0.8, 1.0, D, RHO, MU).unwrap();
    let below = DragState {
        eps_g: 0.8 * (1.0 - H),
        ..at
    };
    let ratio = DragModel::Gidaspow.beta(&below) / DragModel::Gidaspow.beta(&at);
    assert!(ratio > 2.0 && ratio < 2.5, "ratio {ratio}");
    assert!(
        rel(
            DragModel::Gidaspow.beta(&below),
            DragModel::Gidaspow.beta(&at)
        ) > JUMP_TOL
    );
    // The blend has no such step at either of its ends.
    for e in [0.7, 0.8] {
        let a = DragState { eps_g: e, ..at };
        let b = DragState {
            eps_g: e * (1.0 + H),
            ..at
        };
        let m = DragModel::GidaspowBlend;
        assert!(rel(m.beta(&a), m.beta(&b)) < 1e-6);
    }
}

#[test]
fn continuity_probe_finds_the_ehkl_step_at_eps_p_0_01() {
    // Re (radius) = 0.05: on the dilute side F = 1 + 3/8 Re = 1.019; just above
    // eps_p = 0.01 F = F0 + F1 Re^2 = 1.279.
    let dilute = Ehkl::f(0.01, 0.05);
    let dense = Ehkl::f(0.01 * (1.0 + H), 0.05);
    assert!((dilute - 1.01875).abs() < 1e-12);
    assert!((dense - 1.279).abs() < 2e-3, "{dense}");
    // 1 - 0.99 rounds to 0.010000000000000009: step just inside the dilute side.
    let a = state(0.99 + 1e-12, 0.1);
    assert!(a.eps_p() <= 0.01);
    let b = DragState {
        eps_g: 1.0 - 0.01 * (1.0 + H),
        ..a
    };
    assert!(rel(DragModel::Ehkl.beta(&a), DragModel::Ehkl.beta(&b)) > 0.15);
    // Above Re_trans the two sides meet (both F2 + F3 Re): no jump.
    let hi = state(0.99 + 1e-12, 50.0);
    let hi2 = DragState {
        eps_g: 1.0 - 0.01 * (1.0 + H),
        ..hi
    };
    assert!(rel(DragModel::Ehkl.beta(&hi), DragModel::Ehkl.beta(&hi2)) < 1e-5);
}

#[test]
fn ehkl_small_published_jumps_are_below_tolerance() {
    // F1's two forms at eps_p = 0.1: sqrt(20)/40 = 0.111803 vs 0.11 + 0.00051 e^1.16 =
    // 0.111627; F3's at 0.0953 (`phi < 0.0953` is the first form, so probe from below).
    // Probed at a Re where F1 (resp. F3) matters.
    for (phi, re, lo, hi) in [(0.1, 1.0, 1e-5, JUMP_TOL), (0.0953, 100.0, 1e-7, 1e-4)] {
        let j = rel(Ehkl::f(phi * (1.0 - H), re), Ehkl::f(phi * (1.0 + H), re));
        assert!(j > lo && j < hi, "phi {phi}: jump {j}");
    }
}

#[test]
fn wen_yu_newton_switch_is_a_documented_small_jump() {
    // C_d = 24/1000 (1 + 0.15 * 1000^0.687) = 0.438294 below, 0.44 at and above Re = 1000:
    // a relative jump of 0.39 %.
    let a = state(0.9, 1000.0 * (1.0 - H));
    let b = state(0.9, 1000.0);
    let j = rel(DragModel::WenYu.beta(&a), DragModel::WenYu.beta(&b));
    assert!(j > 3.8e-3 && j < 4.0e-3, "{j}");
}

#[test]
fn di_felice_decreases_with_slip_in_dense_beds() {
    // chi(Re) falls from 3.7 towards 3.05 as Re rises to ~32, so eps_g^-chi falls faster
    // than C_d |u| rises for Re ~ 0.1 to 6 in dense beds: a property of the published
    // correlation, not of this implementation.
    let m = DragModel::DiFelice;
    assert!(m.beta(&state(0.3, 1.0)) < m.beta(&state(0.3, 0.5)));
    assert!(m.beta(&state(0.4, 1.0)) < m.beta(&state(0.4, 0.5)));
}

#[test]
fn ehkl_dilute_limit_is_not_an_isolated_sphere_law() {
    // As eps_p -> 0, Re_trans1 -> 0, so F -> F2 + F3 Re = 1 + 0.03667 Re (radius Re):
    // Stokes at Re -> 0, but well below Schiller-Naumann at Re = 50.
    assert!((Ehkl::f(0.0, 0.0) - 1.0).abs() < 1e-12);
    assert!((Ehkl::f(0.0, 50.0) - (1.0 + 0.03667 * 50.0)).abs() < 1e-12);
}

#[test]
fn zero_slip_is_the_stokes_limit() {
    for m in DragModel::ALL {
        for e in [0.2, 0.42, 0.8, 0.95, 1.0] {
            let s0 = state(e, 0.0);
            let s1 = state(e, 1e-10);
            let (b0, b1) = (
                m.beta_per_solid_fraction(&s0),
                m.beta_per_solid_fraction(&s1),
            );
            if m == DragModel::Ergun && e == 1.0 {
                assert_eq!(b0, 0.0);
                continue;
            }
            assert!(b0.is_finite() && b0 > 0.0, "{m} at {e}");
            assert!(rel(b0, b1) < 1e-4, "{m} at {e}: {b0} vs {b1}");
        }
    }
}
