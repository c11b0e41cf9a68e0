//! The polydisperse drag of a particle in a cell of Sauter mean diameter `<d>`, against
//! the published form of Beetstra, van der Hoef & Kuipers (2007), AIChE J. 53, 489:
//! the total fluid force on particle `i` (diameter `d_i = y <d>`) over its own Stokes
//! drag at the superficial slip is `(eps_g y + eps_p y² [+ 0.064 eps_g y³]) F(eps_p,
//! Re_<d>)` times that of the monodisperse bed, i.e. `K_i = 3 π mu d_i F (eps_g y +
//! eps_p y²)` in the seed convention (the cubic term dropped, see
//! docs/drag-correlations.md).

use approx::assert_relative_eq;
use drag_correlations::{
    Beetstra, DragCorrelation, DragModel, DragState, Formulation, polydisperse_force_coefficient,
};
use std::f64::consts::PI;

const MU: f64 = 1.8e-5;
const RHO: f64 = 1.205;

/// The state of a cell of porosity `eps_g` and mean diameter `d_mean` at `Re_<d>`.
fn mean_state(eps_g: f64, d_mean: f64, re: f64) -> DragState {
    DragState::try_new(eps_g, 0.0, d_mean, RHO, MU)
        .unwrap()
        .with_re_p(re)
}

/// Hand values of Beetstra's `F` (eq. 16 of the paper; `Beetstra::f`):
/// * phi = 0.4, Re = 0: 10 phi/eps² = 11.111111, eps² (1 + 1.5 √phi) = 0.701526;
///   F = 11.812637.
/// * phi = 0.4, Re = 10: inertial 0.413 Re/(24 eps²) = 0.478009 times
///   (1/eps + 3 eps phi + 8.4 Re^-0.343) = 6.199776 over
///   (1 + 10^(3 phi) Re^-(1+4 phi)/2) = 1.794328, i.e. 1.651621; F = 13.464258.
/// * phi = 0.2, Re = 50: 3.125 + 1.069325 + 1.344401 × 3.925496 / 1.117741 = 8.915849.
const F_HAND: [(f64, f64, f64); 3] = [
    (0.4, 0.0, 11.812637),
    (0.4, 10.0, 13.464258),
    (0.2, 50.0, 8.915849),
];

#[test]
fn beetstra_hand_values_of_f() {
    for (phi, re, f) in F_HAND {
        assert_relative_eq!(Beetstra::f(phi, re), f, max_relative = 1e-6);
    }
}

/// The published factor `eps_g y + eps_p y²` at a few points, by hand:
/// phi = 0.4: y = 0.5 gives 0.3 + 0.1 = 0.4, y = 1.5 gives 0.9 + 0.9 = 1.8;
/// phi = 0.2: y = 0.8 gives 0.64 + 0.128 = 0.768, y = 1.25 gives 1.0 + 0.3125 = 1.3125.
#[test]
fn force_coefficient_is_the_published_form() {
    let d_mean = 3e-3;
    for (phi, re, f) in F_HAND {
        let hand_factor: &[(f64, f64)] = if phi == 0.4 {
            &[(0.5, 0.4), (1.5, 1.8), (1.0, 1.0)]
        } else {
            &[(0.8, 0.768), (1.25, 1.3125), (1.0, 1.0)]
        };
        let s = mean_state(1.0 - phi, d_mean, re);
        for &(y, factor) in hand_factor {
            let d_i = y * d_mean;
            let k = polydisperse_force_coefficient(&Beetstra, &s, d_i);
            let published = 3.0 * PI * MU * d_i * f * factor;
            assert_relative_eq!(k, published, max_relative = 1e-6);
        }
    }
}

/// At `y = 1` the factor is 1 (to round-off) and the coefficient is the monodisperse
/// one, in both formulations; the published cubic term would give `1 + 0.064 eps_g`
/// there instead (3.8 % at eps_g = 0.6), which is why it is dropped.
#[test]
fn one_size_is_the_monodisperse_correlation() {
    for eps_g in [0.35, 0.5, 0.6, 0.8, 0.99] {
        for form in [Formulation::Seed, Formulation::PressureGradient] {
            assert_relative_eq!(
                form.polydisperse_factor(1.0, eps_g),
                1.0,
                max_relative = 1e-15
            );
        }
        let s = mean_state(eps_g, 2e-3, 20.0);
        for m in DragModel::ALL {
            assert_relative_eq!(
                polydisperse_force_coefficient(&m, &s, 2e-3),
                m.force_coefficient(&s),
                max_relative = 1e-15
            );
        }
        let cubic_at_one = eps_g + (1.0 - eps_g) + 0.064 * eps_g;
        assert!(cubic_at_one - 1.0 > 0.02, "{cubic_at_one}");
    }
}

/// A bidisperse cell (number densities `n_s`, `n_l` of diameters `d_s`, `d_l`) carries
/// in total the monodisperse drag of its Sauter mean diameter: `Σ n_i K_i = beta(<d>)`
/// (seed convention) and `eps_g beta(<d>)` (pressure-gradient), with `<d> = Σ n d³ /
/// Σ n d²` — van der Hoef et al. (2005)'s result that the permeability of a
/// polydisperse array is the monodisperse one at the Sauter mean.
#[test]
fn a_bidisperse_cell_carries_the_drag_of_its_sauter_mean() {
    let (d_s, d_l) = (1e-3, 2.5e-3);
    for (n_s, n_l) in [(1.0e8, 1.0e7), (3.0e7, 3.0e7), (1.0e6, 2.0e7)] {
        let vol = |d: f64| PI * d * d * d / 6.0;
        let phi = n_s * vol(d_s) + n_l * vol(d_l);
        let d_mean =
            (n_s * d_s.powi(3) + n_l * d_l.powi(3)) / (n_s * d_s.powi(2) + n_l * d_l.powi(2));
        for re in [0.0, 5.0, 80.0] {
            let s = mean_state(1.0 - phi, d_mean, re);
            for m in [
                DragModel::Beetstra,
                DragModel::Tenneti,
                DragModel::GidaspowBlend,
            ] {
                for form in [Formulation::Seed, Formulation::PressureGradient] {
                    let k = |d: f64| {
                        vol(d)
                            * m.beta_per_solid_fraction(&s)
                            * form.polydisperse_factor(d / d_mean, s.eps_g)
                    };
                    let total = form.from_seed(n_s * k(d_s) + n_l * k(d_l), s.eps_g);
                    let mono = form.from_seed(m.beta(&s), s.eps_g);
                    assert_relative_eq!(total, mono, max_relative = 1e-12);
                }
            }
        }
    }
}

/// The larger particles carry more drag per particle and less per unit volume:
/// `K_i / V_i` falls with `y` in the seed convention (`eps_p + eps_g/y`).
#[test]
fn drag_per_volume_falls_with_size() {
    let s = mean_state(0.6, 2e-3, 10.0);
    let per_volume =
        |d: f64| polydisperse_force_coefficient(&Beetstra, &s, d) / (PI * d * d * d / 6.0);
    let k = |d: f64| polydisperse_force_coefficient(&Beetstra, &s, d);
    assert!(per_volume(1e-3) > per_volume(2e-3) && per_volume(2e-3) > per_volume(4e-3));
    assert!(k(1e-3) < k(2e-3) && k(2e-3) < k(4e-3));
}

#[test]
fn which_models_take_the_mean() {
    let mean: Vec<_> = DragModel::ALL
        .into_iter()
        .filter(|m| m.uses_mean_diameter())
        .collect();
    assert_eq!(
        mean,
        [
            DragModel::GidaspowBlend,
            DragModel::Beetstra,
            DragModel::Tenneti
        ]
    );
}
