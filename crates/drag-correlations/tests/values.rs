//! Point values against hand calculations.
//!
//! Every expected number below was computed by hand from the formula printed in the cited
//! source (the seed's Table 1, Beetstra et al. 2007 eq. 9 / Table, Tenneti et al. 2011
//! eq. 11), with the intermediate values written out so that each can be rechecked on a
//! calculator. Air at 293 K: mu_g = 1.8e-5 Pa s, rho_g = 1.205 kg/m^3; d_p = 4 mm.

use approx::assert_relative_eq;
use drag_correlations::{
    Beetstra, DiFelice, DragCorrelation, DragModel, DragState, Ehkl, Ergun, Gidaspow,
    GidaspowBlend, Tenneti, WenYu,
};
use std::f64::consts::PI;

const MU: f64 = 1.8e-5;
const RHO: f64 = 1.205;
const D: f64 = 4e-3;

fn st(eps_g: f64, slip: f64) -> DragState {
    DragState::try_new(eps_g, slip, D, RHO, MU).unwrap()
}

#[test]
fn ergun_viscous_limit_at_zero_slip() {
    // 150 * 0.5^2 * 1.8e-5 / (0.5^2 * 0.004^2) = 150 * 1.8e-5 / 1.6e-5 = 168.75
    assert_relative_eq!(Ergun.beta(&st(0.5, 0.0)), 168.75, max_relative = 1e-12);
    assert_relative_eq!(Gidaspow.beta(&st(0.5, 0.0)), 168.75, max_relative = 1e-12);
}

#[test]
fn ergun_packed_bed_at_one_metre_per_second() {
    // eps_g = 0.42, eps_p = 0.58, |u| = 1 m/s:
    // viscous 150*0.3364*1.8e-5/(0.1764*1.6e-5) = 321.8537; inertial
    // 1.75*0.58*1.205/(0.42*0.004) = 727.9784; sum 1049.832
    assert_relative_eq!(Ergun.beta(&st(0.42, 1.0)), 1049.832, max_relative = 1e-6);
}

#[test]
fn wen_yu_schiller_naumann_branch() {
    // eps_g = 0.9, |u| = 1: Re = 0.9*1.205*0.004/1.8e-5 = 241.0,
    // C_d = 24/241 (1 + 0.15*241^0.687 (= 43.295794)) = 0.746327,
    // beta = 0.75*0.746327*0.1*1.205*1/0.004 * 0.9^-2.65 (= 1.322079) = 22.29333
    assert_relative_eq!(WenYu.beta(&st(0.9, 1.0)), 22.29333, max_relative = 1e-5);
    assert_relative_eq!(Gidaspow.beta(&st(0.9, 1.0)), 22.29333, max_relative = 1e-5);
}

#[test]
fn wen_yu_newton_branch() {
    // Re = 2000 at eps_g = 0.9: |u| = 2000*1.8e-5/(0.9*1.205*0.004) = 8.29876 m/s,
    // beta = 0.75*0.44*0.1*1.205*8.29876/0.004 * 1.322079 = 109.0715
    let s = st(0.9, 1.0).with_re_p(2000.0);
    assert_relative_eq!(WenYu.beta(&s), 109.0715, max_relative = 1e-5);
}

#[test]
fn di_felice_points() {
    // eps_g = 0.5, |u| = 1: Re = 133.889, C_d = (0.63 + 4.8/11.571037)^2 = 1.091667,
    // chi = 3.7 - 0.65 exp(-(1.5 - log10 133.889)^2/2) = 3.165908,
    // beta = 0.75*1.091667*0.25*0.5*1.205/0.004 * 0.5^-3.165908 (= 8.974976) = 553.416
    assert_relative_eq!(DiFelice.beta(&st(0.5, 1.0)), 553.4163, max_relative = 1e-5);
    // eps_g = 0.9, |u| = 0.1: Re = 24.1, C_d = (0.63 + 4.8/4.909175)^2 = 2.584895,
    // chi = 3.7 - 0.65 exp(-(1.5 - 1.382017)^2/2) = 3.054508,
    // beta = 0.75*2.584895*0.1*0.9*1.205*0.1/0.004 * 0.9^-3.054508 = 7.251710
    assert_relative_eq!(DiFelice.beta(&st(0.9, 0.1)), 7.251710, max_relative = 1e-5);
}

#[test]
fn ehkl_dense_point() {
    // phi = 0.4 (w = 1, so F0 = F2 = 10*0.4/0.6^3 = 18.518519),
    // F1 = 0.11 + 0.00051 e^4.64 = 0.162807, F3 = 0.0673 + 0.0848 + 0.0232/0.6^5 = 0.450346,
    // Re_trans2 = F3/F1 = 2.766; at Re = 1 < Re_trans2, F = F0 + F1 = 18.681326.
    assert_relative_eq!(Ehkl::f(0.4, 1.0), 18.681326, max_relative = 1e-6);
    // beta = 18*1.8e-5*0.6*0.4*18.681326/0.004^2 = 90.79125 at radius Re = 1,
    // i.e. diameter Re_p = 2.
    let s = st(0.6, 1.0).with_re_p(2.0);
    assert_relative_eq!(Ehkl.beta(&s), 90.79125, max_relative = 1e-6);
}

#[test]
fn ehkl_dilute_branches() {
    // phi = 0.005 <= 0.01: F2 = (1 + 3*0.05 + 135/64*0.005 ln 0.005 + 17.89*0.005)
    //   / (1 + 0.003405 - 0.00027575 + 0.0000019) = 1.183569/1.003131 = 1.179875 (w ~ 0),
    // F3 = 0.9351*0.005 + 0.03667 = 0.041346, Re_trans1 = 0.179875/0.333655 = 0.539104.
    // Re = 0.5: F = 1 + 3/8*0.5 = 1.1875; Re = 10: F = F2 + 10 F3 = 1.593330.
    assert_relative_eq!(Ehkl::f(0.005, 0.5), 1.1875, max_relative = 1e-12);
    assert_relative_eq!(Ehkl::f(0.005, 10.0), 1.59333, max_relative = 1e-5);
    // phi = 0.2, Re = 5 (upper branch F2 + F3 Re since Re_trans2 < 5): 6.826670
    assert_relative_eq!(Ehkl::f(0.2, 5.0), 6.826670, max_relative = 1e-6);
}

#[test]
fn beetstra_points() {
    // phi = 0.4, Re = 10: 10*0.4/0.36 = 11.1111; 0.36*(1+1.5*0.632456) = 0.701526;
    // inertial 0.413*10/(24*0.36) (= 0.478009) * (1.666667 + 0.72 + 8.4*10^-0.343 (= 3.813110))
    //   / (1 + 10^1.2 * 10^-1.3 (= 0.794328)) = 0.478009*6.199776/1.794328 = 1.651621;
    // sum 11.111111 + 0.701526 + 1.651621 = 13.464258
    assert_relative_eq!(Beetstra::f(0.4, 10.0), 13.46426, max_relative = 1e-5);
    assert_relative_eq!(Beetstra::f(0.1, 100.0), 8.553746, max_relative = 1e-5);
    // Seed-convention beta = 18 mu eps_p F / d^2 at phi = 0.4, Re = 10.
    let s = st(0.6, 1.0).with_re_p(10.0);
    assert_relative_eq!(
        Beetstra.beta(&s),
        18.0 * MU * 0.4 * 13.46426 / (D * D),
        max_relative = 1e-5
    );
}

#[test]
fn tenneti_points() {
    // phi = 0.4, Re = 10: (1 + 0.15*10^0.687 (= 0.729611))/0.216 = 8.007457;
    // 5.81*0.4/0.216 = 10.759259; 0.48*0.4^(1/3) (= 0.353771)/0.1296 = 2.728912;
    // 0.064*10*(0.95 + 0.61*0.064/0.36) = 0.677404; sum 22.173033
    assert_relative_eq!(Tenneti::f(0.4, 10.0), 22.17303, max_relative = 1e-5);
    assert_relative_eq!(Tenneti::f(0.1, 100.0), 7.471524, max_relative = 1e-5);
}

#[test]
fn blend_is_linear_between_ergun_and_wen_yu() {
    // Eq. 9 at eps_g = 0.75: the mean of the two end models.
    let s = st(0.75, 1.0);
    let expected = 0.5 * Ergun.beta(&s) + 0.5 * WenYu.beta(&s);
    assert_relative_eq!(GidaspowBlend.beta(&s), expected, max_relative = 1e-12);
}

#[test]
fn force_coefficient_is_volume_times_beta_over_eps_p() {
    let s = st(0.6, 1.3);
    let vp = PI * D.powi(3) / 6.0;
    for m in DragModel::ALL {
        assert_relative_eq!(
            m.force_coefficient(&s),
            vp * m.beta(&s) / 0.4,
            max_relative = 1e-12
        );
    }
}

#[test]
fn isolated_particle_has_zero_beta_and_finite_force() {
    let s = st(1.0, 1.0);
    for m in DragModel::ALL {
        assert_eq!(m.beta(&s), 0.0, "{m}");
        let k = m.force_coefficient(&s);
        assert!(k.is_finite() && k > 0.0, "{m}: {k}");
    }
}

#[test]
fn names_round_trip_and_unknown_lists_valid_names() {
    for m in DragModel::ALL {
        assert_eq!(m.name().parse::<DragModel>().unwrap(), m);
    }
    let err = "gidaspoww".parse::<DragModel>().unwrap_err().to_string();
    assert!(err.contains("gidaspoww") && err.contains("di-felice") && err.contains("tenneti"));
}

#[test]
fn checked_constructor_refuses_bad_input() {
    use drag_correlations::DragStateError as E;
    let e = |r: Result<DragState, E>| r.unwrap_err();
    assert_eq!(
        e(DragState::try_new(0.0, 1.0, D, RHO, MU)),
        E::Porosity(0.0)
    );
    assert_eq!(
        e(DragState::try_new(1.01, 1.0, D, RHO, MU)),
        E::Porosity(1.01)
    );
    assert!(matches!(
        e(DragState::try_new(f64::NAN, 1.0, D, RHO, MU)),
        E::Porosity(_)
    ));
    assert_eq!(e(DragState::try_new(0.5, -1.0, D, RHO, MU)), E::Slip(-1.0));
    assert_eq!(
        e(DragState::try_new(0.5, f64::INFINITY, D, RHO, MU)),
        E::Slip(f64::INFINITY)
    );
    assert_eq!(
        e(DragState::try_new(0.5, 1.0, 0.0, RHO, MU)),
        E::Diameter(0.0)
    );
    assert_eq!(
        e(DragState::try_new(0.5, 1.0, D, -1.0, MU)),
        E::Density(-1.0)
    );
    assert_eq!(
        e(DragState::try_new(0.5, 1.0, D, RHO, 0.0)),
        E::Viscosity(0.0)
    );
    let msg = E::Porosity(1.5).to_string();
    assert!(msg.contains("eps_g") && msg.contains("1.5") && msg.contains("(0, 1]"));
}
