//! The conjugate-gradient pressure solver against the direct one on the seed's jet: the
//! same pressures and velocities to within its tolerance, mass conserved as well, the
//! direct answer when it falls back, the lagged preconditioner renewed only when it
//! needs to be; and its settings checked.

mod support;

use fv_gas::{
    Exchange, GasError, GasSettings, GasSolver, Preconditioner, PressureSolver, StepReport,
};
use support::jet::{ergun_exchange, fingerprint, seed_grid, seed_jet_boundaries, wave};

/// Steps of 1e-5 s of each comparison.
const STEPS: usize = 100;
/// How far above `rel_tol` the worst cell's mass residual may lie: the solver's residual
/// is relative to the 2-norm of the whole right-hand side, the mass residual to the
/// largest flux of one cell.
const MASS_RESIDUAL_PER_TOL: f64 = 10.0;

/// The seed's jet with `solver` on the porosity wave's start.
fn jet(solver: PressureSolver) -> GasSolver {
    let grid = seed_grid();
    let settings = GasSettings {
        pressure_solver: solver,
        ..GasSettings::air()
    };
    let mut gas = GasSolver::try_new(grid, settings, seed_jet_boundaries()).unwrap();
    gas.set_porosity(&wave(&grid, 0.0)).unwrap();
    gas
}

/// Step `step` of 1e-5 s of the jet on the porosity wave with the Ergun-like exchange.
fn jet_step(gas: &mut GasSolver, step: usize, ex: &mut Exchange) -> StepReport {
    let eps = wave(gas.grid(), step as f64 * 1e-5);
    ergun_exchange(gas, &eps, ex);
    gas.step(1e-5, &eps, ex).unwrap()
}

/// The seed's jet with `solver` after `STEPS` steps, and every step's report.
fn jet_run(solver: PressureSolver) -> (GasSolver, Vec<StepReport>) {
    let mut gas = jet(solver);
    let mut ex = Exchange::none(gas.grid().cells());
    let reports = (1..=STEPS)
        .map(|step| jet_step(&mut gas, step, &mut ex))
        .collect();
    (gas, reports)
}

/// Largest `|a − b|` over two fields, relative to the largest `|a|`.
fn relative_difference<'a>(
    a: impl Iterator<Item = &'a f64> + Clone,
    b: impl Iterator<Item = &'a f64>,
) -> f64 {
    let scale = a.clone().fold(0.0f64, |m, v| m.max(v.abs()));
    a.zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

fn velocities(gas: &GasSolver) -> impl Iterator<Item = &f64> + Clone {
    (0..3).flat_map(|d| gas.velocity(d).iter())
}

fn worst_mass_residual(reports: &[StepReport]) -> f64 {
    reports.iter().fold(0.0f64, |m, r| m.max(r.mass_residual))
}

fn preconditioners() -> [Preconditioner; 2] {
    [
        Preconditioner::Jacobi,
        Preconditioner::LaggedCholesky { refactor_after: 10 },
    ]
}

#[test]
fn cg_gives_the_direct_pressures_and_velocities_to_within_its_tolerance() {
    let (direct, _) = jet_run(PressureSolver::Direct);
    let rel_tol = 1e-8;
    for preconditioner in preconditioners() {
        let (cg, reports) = jet_run(PressureSolver::try_cg(rel_tol, 500, preconditioner).unwrap());
        let dp = relative_difference(direct.pressure().iter(), cg.pressure().iter());
        let du = relative_difference(velocities(&direct), velocities(&cg));
        assert!(
            dp <= rel_tol,
            "{preconditioner:?}: pressures differ by {dp:e}"
        );
        assert!(
            du <= rel_tol,
            "{preconditioner:?}: velocities differ by {du:e}"
        );
        let counts = cg.pressure_counts();
        assert_eq!(counts.fallbacks, 0, "{preconditioner:?}: {counts:?}");
        assert_eq!(counts.solves, 2 * STEPS as u64, "two correctors a step");
        let reported: u64 = reports.iter().map(|r| r.pressure_iterations).sum();
        assert_eq!(reported, counts.cg_iterations, "{preconditioner:?}");
        assert!(counts.cg_iterations >= counts.solves, "{counts:?}");
    }
}

#[test]
fn cg_conserves_mass_as_well_as_direct_at_a_tight_tolerance() {
    let (_, direct) = jet_run(PressureSolver::Direct);
    let direct_worst = worst_mass_residual(&direct);
    let rel_tol = 1e-12;
    for preconditioner in preconditioners() {
        let (_, cg) = jet_run(PressureSolver::try_cg(rel_tol, 500, preconditioner).unwrap());
        let worst = worst_mass_residual(&cg);
        let bound = direct_worst.max(MASS_RESIDUAL_PER_TOL * rel_tol);
        assert!(
            worst <= bound,
            "{preconditioner:?}: mass residual {worst:e} against direct {direct_worst:e}"
        );
    }
}

#[test]
fn a_cg_that_cannot_converge_falls_back_to_the_direct_answer() {
    let (direct, direct_reports) = jet_run(PressureSolver::Direct);
    let stuck = PressureSolver::try_cg(1e-12, 1, Preconditioner::Jacobi).unwrap();
    let (cg, reports) = jet_run(stuck);
    let counts = cg.pressure_counts();
    assert_eq!(counts.fallbacks, counts.solves, "{counts:?}");
    assert_eq!(counts.refactorizations, counts.solves, "{counts:?}");
    assert_eq!(fingerprint(&cg), fingerprint(&direct));
    let residuals = |r: &[StepReport]| r.iter().map(|r| r.mass_residual).collect::<Vec<_>>();
    assert_eq!(residuals(&reports), residuals(&direct_reports));
}

#[test]
fn the_lagged_factor_is_renewed_only_when_the_iterations_exceed_the_threshold() {
    let refactor_after = 3;
    let lagged = PressureSolver::try_cg(
        1e-10,
        500,
        Preconditioner::LaggedCholesky { refactor_after },
    )
    .unwrap();
    let mut gas = jet(lagged);
    let mut ex = Exchange::none(gas.grid().cells());
    for step in 1..=STEPS {
        let before = gas.pressure_counts().refactorizations;
        let report = jet_step(&mut gas, step, &mut ex);
        let renewed = gas.pressure_counts().refactorizations - before;
        // The first step factorises; later ones only after a solve of more than
        // `refactor_after` iterations (two solves a step).
        if step > 1 && renewed > 0 {
            assert!(
                report.pressure_iterations > refactor_after as u64,
                "step {step}: renewed after {report:?}"
            );
        }
    }
    // The wave moves the matrix slowly: most steps keep the old factor.
    let renewals = gas.pressure_counts().refactorizations;
    assert!(renewals <= STEPS as u64 / 10, "{renewals} in {STEPS} steps");
    // A strong drag switched on everywhere changes every coefficient: the old factor
    // is a poor preconditioner.
    let cells = gas.grid().cells();
    let drag = Exchange {
        implicit: vec![5e4; cells],
        explicit: vec![[0.0; 3]; cells],
    };
    let jump = gas
        .step(1e-5, &wave(gas.grid(), (STEPS + 1) as f64 * 1e-5), &drag)
        .unwrap();
    assert!(jump.pressure_iterations > refactor_after as u64, "{jump:?}");
    assert_eq!(gas.pressure_counts().refactorizations, renewals + 1);
    // Renewed on the new matrix: the next step needs few iterations again.
    let next = gas
        .step(1e-5, &wave(gas.grid(), (STEPS + 2) as f64 * 1e-5), &drag)
        .unwrap();
    assert!(
        next.pressure_iterations <= refactor_after as u64,
        "{next:?}"
    );
    assert_eq!(gas.pressure_counts().fallbacks, 0);
}

#[test]
fn the_default_is_the_direct_solver() {
    assert_eq!(GasSettings::air().pressure_solver, PressureSolver::Direct);
    let (gas, reports) = jet_run(PressureSolver::default());
    assert!(reports.iter().all(|r| r.pressure_iterations == 0));
    assert_eq!(gas.pressure_counts().cg_iterations, 0);
    assert_eq!(gas.pressure_counts().refactorizations, STEPS as u64);
}

/// The field of a `GasError::Parameter`, and that its message names the field, the
/// value and the range.
fn refused_field(solver: PressureSolver, value: &str, allowed: &str) -> &'static str {
    let err = solver.validate().unwrap_err();
    let settings = GasSettings {
        pressure_solver: solver,
        ..GasSettings::air()
    };
    let from_new = match GasSolver::try_new(seed_grid(), settings, seed_jet_boundaries()) {
        Ok(_) => panic!("{solver:?} accepted"),
        Err(e) => e,
    };
    // By message: a NaN value is not equal to itself.
    assert_eq!(from_new.to_string(), err.to_string());
    let msg = err.to_string();
    for part in [value, allowed] {
        assert!(msg.contains(part), "{msg:?} lacks {part:?}");
    }
    match err {
        GasError::Parameter { field, .. } => {
            assert!(msg.contains(field), "{msg:?}");
            field
        }
        other => panic!("not a parameter error: {other:?}"),
    }
}

#[test]
fn bad_cg_settings_are_refused_naming_the_field_value_and_range() {
    let cg = |rel_tol, max_iters, preconditioner| PressureSolver::Cg {
        rel_tol,
        max_iters,
        preconditioner,
    };
    let jacobi = Preconditioner::Jacobi;
    for (rel_tol, shown) in [
        (0.0, "0"),
        (0.1, "0.1"),
        (-1e-8, "-0.00000001"),
        (f64::NAN, "NaN"),
    ] {
        let field = refused_field(cg(rel_tol, 100, jacobi), shown, "(0, 1e-2]");
        assert_eq!(field, "pressure_solver.rel_tol");
    }
    assert_eq!(
        refused_field(cg(1e-8, 0, jacobi), "= 0", ">= 1"),
        "pressure_solver.max_iters"
    );
    let never = Preconditioner::LaggedCholesky { refactor_after: 0 };
    assert_eq!(
        refused_field(cg(1e-8, 100, never), "= 0", ">= 1"),
        "pressure_solver.refactor_after"
    );
    assert!(PressureSolver::try_cg(1e-2, 1, jacobi).is_ok());
    assert_eq!(
        PressureSolver::try_cg(0.0, 1, jacobi),
        Err(cg(0.0, 1, jacobi).validate().unwrap_err())
    );
    assert_eq!(
        PressureSolver::try_cg(1e-8, 0, jacobi),
        Err(cg(1e-8, 0, jacobi).validate().unwrap_err())
    );
}

#[test]
fn a_restored_solver_continues_bit_for_bit_with_every_pressure_solver() {
    // With the lagged factor the state carries the factor's matrix values: a solver
    // refactorising the restored step's matrix instead would precondition differently,
    // and the conjugate gradient would stop at other bits within its tolerance.
    let lagged = Preconditioner::LaggedCholesky { refactor_after: 1 };
    let solvers = [
        PressureSolver::Direct,
        PressureSolver::try_cg(1e-8, 500, Preconditioner::Jacobi).unwrap(),
        PressureSolver::try_cg(1e-8, 500, lagged).unwrap(),
    ];
    for solver in solvers {
        let mut whole = jet(solver);
        let mut ex = Exchange::none(whole.grid().cells());
        let half = STEPS / 2;
        let mut state = None;
        for step in 1..=STEPS {
            jet_step(&mut whole, step, &mut ex);
            if step == half {
                state = Some(whole.state());
            }
        }
        let mut resumed = jet(solver);
        resumed.restore(state.expect("taken")).unwrap();
        for step in half + 1..=STEPS {
            jet_step(&mut resumed, step, &mut ex);
        }
        assert_eq!(fingerprint(&resumed), fingerprint(&whole), "{solver:?}");
    }
}
