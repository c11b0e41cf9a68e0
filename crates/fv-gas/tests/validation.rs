//! fv-gas against analytic solutions and benchmarks (quick sizes; the full sizes are
//! `#[ignore]`d and their results in docs/validation.md).

// Cell loops index the porosity, exchange and velocity fields together.
#![allow(clippy::needless_range_loop)]

mod support;

use fv_gas::{Boundaries, Exchange, GasError, GasSettings, GasSolver, Grid, Inlet, Top};
use support::cavity;

fn bed(nx: usize, ny: usize, inlets: Vec<Inlet>) -> GasSolver {
    let grid = Grid::planar(nx, ny, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets,
        top: Top::Outlet { pressure: 0.0 },
    };
    GasSolver::try_new(grid, GasSettings::air(), bc).unwrap()
}

/// Ergun's beta in the seed's convention for particles at rest (interstitial speed u).
fn ergun_beta(eps: f64, u: f64) -> f64 {
    let (mu, rho, d) = (1.8e-5, GasSettings::air().density.density_at(0.0), 0.004);
    let ep = 1.0 - eps;
    150.0 * ep * ep * mu / (eps * eps * d * d) + 1.75 * ep * rho * u.abs() / (eps * d)
}

#[test]
fn mass_is_conserved_to_solver_precision_with_moving_porosity() {
    let mut gas = bed(15, 45, vec![Inlet::new(0.07, 0.08, 48.0)]);
    let n = gas.grid().cells();
    // A porosity wave moving up at 0.5 m/s: d(eps)/dt is non-zero everywhere.
    let wave = |t: f64, gas: &GasSolver| -> Vec<f64> {
        (0..n)
            .map(|c| 0.7 + 0.25 * (40.0 * (gas.grid().cell_centre(c)[1] - 0.5 * t)).sin())
            .collect()
    };
    let eps0 = wave(0.0, &gas);
    gas.set_porosity(&eps0).unwrap();
    for step in 1..=400 {
        let eps = wave(step as f64 * 1e-5, &gas);
        let rep = gas.step(1e-5, &eps, &Exchange::none(n)).unwrap();
        assert!(
            rep.mass_residual < 1e-10,
            "step {step}: {}",
            rep.mass_residual
        );
    }
}

#[test]
fn channel_exit_profile_converges_to_poiseuille() {
    // The seed's Fig. 3 check on its two coarsest grids and its chosen one (the 5x10 mm
    // grid is in docs/validation.md): a uniform 0.01 m/s inflow, the exit profile
    // against u = 1.5 U (1 - (2x/W - 1)^2).
    let mut errors = Vec::new();
    for (nx, ny) in [(6, 20), (10, 30), (15, 45)] {
        let mut gas = bed(nx, ny, vec![Inlet::new(0.0, 0.15, 0.01)]);
        let grid = *gas.grid();
        let n = grid.cells();
        let (eps, none) = (vec![1.0; n], Exchange::none(n));
        let dt = 0.4 * grid.h[0] / 0.02;
        let steps = (250.0 / dt) as usize;
        for _ in 0..steps {
            gas.step(dt, &eps, &none).unwrap();
        }
        let err = (0..nx)
            .map(|i| {
                let x = (i as f64 + 0.5) * grid.h[0];
                let analytic = 0.015 * (1.0 - (2.0 * x / 0.15 - 1.0).powi(2));
                (gas.cell_velocity(grid.cell(i, ny - 1, 0))[1] - analytic).abs()
            })
            .fold(0.0, f64::max)
            / 0.015;
        errors.push(err);
    }
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 0.01, "{errors:?}");
}

/// Both centrelines within 2 % of the lid speed of Ghia, Ghia & Shin (1982).
fn assert_matches_ghia(re: f64, n: usize) {
    let r = cavity::run(re, n).unwrap();
    assert!(
        r.max_error.0 < 0.02 && r.max_error.1 < 0.02,
        "Re {re}, {n}^2: {:?}",
        r.max_error
    );
}

#[test]
fn lid_cavity_re100_matches_ghia() {
    assert_matches_ghia(100.0, 64);
}

#[test]
#[ignore = "about 7.5 minutes: run with --ignored; result in docs/validation.md"]
fn lid_cavity_re1000_matches_ghia() {
    assert_matches_ghia(1000.0, 128);
}

#[test]
fn packed_block_pressure_drop_is_ergun() {
    packed_block(fv_gas::PressureForm::Gradient);
}

#[test]
fn packed_block_pressure_drop_is_ergun_with_eps_grad_p() {
    // -eps grad p with the usual beta' = eps beta gives the same gradient.
    packed_block(fv_gas::PressureForm::PorosityWeighted);
}

fn packed_block(form: fv_gas::PressureForm) {
    // eps_g = 0.42 in rows 10..30 of the seed's grid, particles at rest (exchange
    // coefficient A = beta, the seed's Ergun; eps beta for -eps grad p), superficial
    // 1 m/s over the whole bottom.
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.0, 0.15, 1.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let settings = GasSettings {
        pressure_form: form,
        ..GasSettings::air()
    };
    let mut gas = GasSolver::try_new(grid, settings, bc).unwrap();
    let weight = if form == fv_gas::PressureForm::Gradient {
        1.0
    } else {
        0.42
    };
    let grid = *gas.grid();
    let n = grid.cells();
    let in_block = |c: usize| (10..30).contains(&grid.ijk(c)[1]);
    let eps: Vec<f64> = (0..n)
        .map(|c| if in_block(c) { 0.42 } else { 1.0 })
        .collect();
    gas.set_porosity(&eps).unwrap();
    let mut ex = Exchange::none(n);
    for _ in 0..3000 {
        for c in 0..n {
            ex.implicit[c] = if in_block(c) {
                let u = gas.cell_velocity(c);
                weight * ergun_beta(0.42, (u[0] * u[0] + u[1] * u[1]).sqrt())
            } else {
                0.0
            };
        }
        gas.step(2e-4, &eps, &ex).unwrap();
    }
    let row_mean = |j: usize| {
        (0..15)
            .map(|i| gas.pressure()[grid.cell(i, j, 0)])
            .sum::<f64>()
            / 15.0
    };
    // The gradient inside the block, minus the gas's own weight (rho g).
    let gradient = (row_mean(12) - row_mean(27)) / (15.0 * grid.h[1])
        - GasSettings::air().density.density_at(0.0) * 9.81;
    let u = 1.0 / 0.42;
    let ergun = ergun_beta(0.42, u) * u;
    assert!(
        (gradient / ergun - 1.0).abs() < 0.01,
        "{gradient} vs Ergun {ergun} Pa/m"
    );
}

#[test]
fn porosity_jump_and_jet_stay_finite_and_bounded() {
    // eps_g jumps from 0.36 to 1 between neighbouring cells (a packed bed below y = 0.23
    // with a loose column above the orifice), drag from Ergun/Wen-Yu-like Ergun on the
    // current gas velocity, the 48 m/s jet, the seed's grid and time step, 1e4 steps.
    let mut gas = bed(15, 45, vec![Inlet::new(0.07, 0.08, 48.0)]);
    let grid = *gas.grid();
    let n = grid.cells();
    let eps: Vec<f64> = (0..n)
        .map(|c| {
            let [i, j, _] = grid.ijk(c);
            if j < 12 && (i + j).is_multiple_of(2) {
                0.36
            } else {
                1.0
            }
        })
        .collect();
    gas.set_porosity(&eps).unwrap();
    let mut ex = Exchange::none(n);
    let mut vmax = 0.0f64;
    for _ in 0..10_000 {
        for c in 0..n {
            ex.implicit[c] = if eps[c] < 1.0 {
                let u = gas.cell_velocity(c);
                ergun_beta(eps[c], (u[0] * u[0] + u[1] * u[1]).sqrt())
            } else {
                0.0
            };
        }
        let rep = gas.step(1e-5, &eps, &ex).unwrap();
        assert!(rep.mass_residual < 1e-9);
        for d in 0..2 {
            vmax = gas.velocity(d).iter().fold(vmax, |m, v| m.max(v.abs()));
        }
    }
    // Continuity caps the interstitial speed at the jet speed over the smallest
    // porosity; anything beyond that is an instability.
    assert!(vmax < 48.0 / 0.36 * 1.5, "max |u| = {vmax}");
}

#[test]
fn bad_input_is_refused_with_the_limit() {
    let mut gas = bed(15, 45, vec![Inlet::new(0.07, 0.08, 48.0)]);
    let n = gas.grid().cells();
    let err = gas
        .step(1e-5, &vec![1.2; n], &Exchange::none(n))
        .unwrap_err();
    assert!(
        matches!(
            err,
            GasError::Field {
                field: "eps_g",
                index: 0,
                ..
            }
        ),
        "{err}"
    );
    let eps = vec![1.0; n];
    for _ in 0..50 {
        gas.step(1e-5, &eps, &Exchange::none(n)).unwrap();
    }
    let err = gas.step(1e-2, &eps, &Exchange::none(n)).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(err, GasError::TimeStep { .. }) && msg.contains("limit"),
        "{msg}"
    );
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.10, 0.20, 1.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let err = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap_err();
    assert!(err.to_string().contains("inlet"), "{err}");
    assert!(Grid::planar(0, 45, 0.15, 0.9, 0.004).is_err());
}

#[test]
fn three_d_channel_conserves_mass_and_is_symmetric() {
    // A 3D grid (front and back walls no-slip): uniform inflow over the bottom, air.
    let grid = Grid::spatial([6, 20, 4], [0.06, 0.4, 0.04]).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.0, 0.06, 0.05)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
    let n = grid.cells();
    let (eps, none) = (vec![1.0; n], Exchange::none(n));
    for _ in 0..400 {
        let rep = gas.step(0.02, &eps, &none).unwrap();
        assert!(rep.mass_residual < 1e-10, "{}", rep.mass_residual);
    }
    // The exit flux equals the inlet flux, and the profile is symmetric in x and in z.
    let v = |i: usize, k: usize| gas.cell_velocity(grid.cell(i, 19, k))[1];
    let exit: f64 = (0..6)
        .flat_map(|i| (0..4).map(move |k| (i, k)))
        .map(|(i, k)| v(i, k))
        .sum::<f64>()
        / 24.0;
    assert!((exit / 0.05 - 1.0).abs() < 1e-9, "{exit}");
    for i in 0..3 {
        for k in 0..2 {
            assert!((v(i, k) - v(5 - i, k)).abs() < 1e-9 && (v(i, k) - v(i, 3 - k)).abs() < 1e-9);
        }
    }
    // No-slip on the front and back walls: the wall-adjacent cells are slower.
    assert!(v(2, 0) < v(2, 1));
}

#[test]
fn adaptive_step_cuts_a_step_over_the_limit_and_keeps_mass() {
    // The jet at 4e-4 s per step: 48 m/s over 1 cm cells is a Courant number of ~2,
    // which `step` refuses; `step_adaptive` cuts it into equal pieces under the limit.
    let mut gas = bed(15, 45, vec![Inlet::new(0.07, 0.08, 48.0)]);
    let n = gas.grid().cells();
    let mut twin = gas.clone();
    let eps = vec![1.0; n];
    // Below the limit the adaptive step is the plain step, bit for bit.
    for _ in 0..20 {
        let a = gas.step(1e-5, &eps, &Exchange::none(n)).unwrap();
        let b = twin.step_adaptive(1e-5, &eps, &Exchange::none(n)).unwrap();
        assert_eq!(b.substeps, 1);
        assert_eq!(a.mass_residual, b.mass_residual);
    }
    assert_eq!(gas.velocity(1), twin.velocity(1));
    assert!(matches!(
        gas.step(4e-4, &eps, &Exchange::none(n)),
        Err(GasError::TimeStep { .. })
    ));
    // A porosity change spread over the pieces still conserves mass.
    let wave: Vec<f64> = (0..n)
        .map(|c| 0.8 + 0.15 * (30.0 * gas.grid().cell_centre(c)[1]).sin())
        .collect();
    let mut most = 0;
    for step in 0..200 {
        let target = if step % 2 == 0 { &wave } else { &eps };
        let rep = gas.step_adaptive(4e-4, target, &Exchange::none(n)).unwrap();
        assert!(rep.courant <= 0.5 + 1e-12, "courant {}", rep.courant);
        assert!(rep.mass_residual < 1e-9, "{}", rep.mass_residual);
        assert_eq!(gas.porosity(), target.as_slice());
        most = most.max(rep.substeps);
    }
    assert!(most >= 2, "never cut: {most}");
    // A step needing more than MAX_SUBSTEPS pieces is refused with the limit.
    let err = gas
        .step_adaptive(1.0, &eps, &Exchange::none(n))
        .unwrap_err();
    assert!(matches!(err, GasError::TimeStep { .. }), "{err}");
}
