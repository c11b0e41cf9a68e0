//! `[gas.pressure_solver]`: the direct solver when a scene has no such table, a
//! conjugate gradient chosen by key (`--set gas.pressure_solver.kind=cg`) that
//! round-trips through the scene file, bad values refused with the key named, and a
//! coupled bed run with it.

mod support;

use bed_sim::{Par, Scene, Simulation, prepare};
use fv_gas::{DEFAULT_CG_MAX_ITERS, DEFAULT_CG_REL_TOL, Preconditioner, PressureSolver};

/// `text` without its `[gas.pressure_solver]` table: a scene file written before the key.
fn without_pressure_solver(text: &str) -> String {
    let mut doc: toml::Table = toml::from_str(text).unwrap();
    let gas = doc
        .get_mut("gas")
        .and_then(toml::Value::as_table_mut)
        .unwrap();
    assert!(
        gas.remove("pressure_solver").is_some(),
        "the table is written"
    );
    toml::to_string(&doc).unwrap()
}

#[test]
fn a_scene_without_the_key_has_the_direct_solver() {
    let s = Scene::default();
    assert_eq!(s.gas.pressure_solver, PressureSolver::Direct);
    let text = s.to_toml();
    assert!(text.contains("[gas.pressure_solver]"), "{text}");
    let old = Scene::from_toml(&without_pressure_solver(&text)).unwrap();
    assert_eq!(old, s);
}

#[test]
fn the_conjugate_gradient_is_chosen_by_key_and_round_trips() {
    let mut s = Scene::default();
    s.set("gas.pressure_solver.kind", "cg").unwrap();
    assert_eq!(
        s.gas.pressure_solver,
        PressureSolver::Cg {
            rel_tol: DEFAULT_CG_REL_TOL,
            max_iters: DEFAULT_CG_MAX_ITERS,
            preconditioner: Preconditioner::Jacobi,
        }
    );
    s.set("gas.pressure_solver.preconditioner.kind", "lagged-cholesky")
        .unwrap();
    s.set("gas.pressure_solver.rel_tol", "1e-8").unwrap();
    s.set("gas.pressure_solver.preconditioner.refactor_after", "4")
        .unwrap();
    let lagged = PressureSolver::Cg {
        rel_tol: 1e-8,
        max_iters: DEFAULT_CG_MAX_ITERS,
        preconditioner: Preconditioner::LaggedCholesky { refactor_after: 4 },
    };
    assert_eq!(s.gas.pressure_solver, lagged);
    let text = s.to_toml();
    assert_eq!(Scene::from_toml(&text).unwrap(), s, "{text}");
    // Back to the direct solver: the conjugate gradient's keys go with it.
    s.set("gas.pressure_solver.kind", "direct").unwrap();
    assert_eq!(s.gas.pressure_solver, PressureSolver::Direct);
}

#[test]
fn a_scene_file_table_gives_the_solver() {
    let table = "[gas.pressure_solver]\nkind = \"cg\"\nrel_tol = 1e-9\nmax_iters = 50\n\n[gas.pressure_solver.preconditioner]\nkind = \"lagged-cholesky\"\n";
    let text = format!(
        "{}\n{table}",
        without_pressure_solver(&Scene::default().to_toml())
    );
    let s = Scene::from_toml(&text).unwrap();
    assert_eq!(
        s.gas.pressure_solver,
        PressureSolver::Cg {
            rel_tol: 1e-9,
            max_iters: 50,
            preconditioner: Preconditioner::LaggedCholesky {
                refactor_after: fv_gas::DEFAULT_REFACTOR_AFTER
            },
        }
    );
}

/// The message of the error `keys` give on the default scene.
fn refusal(keys: &[(&str, &str)]) -> String {
    let keys: Vec<(String, String)> = keys
        .iter()
        .map(|&(k, v)| (k.to_string(), v.to_string()))
        .collect();
    Scene::default().with_keys(&keys).unwrap_err().to_string()
}

fn assert_has(msg: &str, parts: &[&str]) {
    for part in parts {
        assert!(msg.contains(part), "{part:?} missing from: {msg}");
    }
}

#[test]
fn bad_values_are_refused_with_the_key_named() {
    let cg = ("gas.pressure_solver.kind", "cg");
    assert_has(
        &refusal(&[("gas.pressure_solver.kind", "gmres")]),
        &["gas.pressure_solver.kind=gmres", "direct", "cg"],
    );
    assert_has(
        &refusal(&[cg, ("gas.pressure_solver.rel_tol", "0.5")]),
        &["gas.pressure_solver.rel_tol", "0.5", "(0, 1e-2]"],
    );
    assert_has(
        &refusal(&[cg, ("gas.pressure_solver.max_iters", "0")]),
        &["gas.pressure_solver.max_iters", ">= 1"],
    );
    let lagged = ("gas.pressure_solver.preconditioner.kind", "lagged-cholesky");
    assert_has(
        &refusal(&[
            cg,
            lagged,
            ("gas.pressure_solver.preconditioner.refactor_after", "0"),
        ]),
        &["gas.pressure_solver.refactor_after", ">= 1"],
    );
    assert_has(
        &refusal(&[cg, ("gas.pressure_solver.preconditioner.kind", "ilu")]),
        &[
            "gas.pressure_solver.preconditioner.kind=ilu",
            "jacobi",
            "lagged-cholesky",
        ],
    );
    // `refactor_after` belongs to the lagged preconditioner: not a key of Jacobi's.
    assert_has(
        &refusal(&[
            cg,
            ("gas.pressure_solver.preconditioner.refactor_after", "3"),
        ]),
        &["gas.pressure_solver.preconditioner.refactor_after"],
    );
    let misspelt = format!(
        "{}\n[gas.pressure_solver]\nkind = \"cg\"\nrel_tolerance = 1e-8\n",
        without_pressure_solver(&Scene::default().to_toml())
    );
    let err = Scene::from_toml(&misspelt).unwrap_err().to_string();
    assert_has(&err, &["rel_tolerance", "unknown field", "rel_tol"]);
}

#[test]
fn a_coupled_bed_runs_with_the_lagged_conjugate_gradient() {
    let mut direct = support::small_jet_bed(12, 12, 30.0);
    direct.time.t_startup = 0.0;
    let mut lagged = direct.clone();
    lagged.set("gas.pressure_solver.kind", "cg").unwrap();
    lagged
        .set("gas.pressure_solver.preconditioner.kind", "lagged-cholesky")
        .unwrap();
    let bed = prepare(&direct, Par::Seq).unwrap();
    let mut a = Simulation::try_new(&direct, bed.particles.clone(), Par::Seq).unwrap();
    let mut b = Simulation::try_new(&lagged, bed.particles, Par::Seq).unwrap();
    let steps = 200;
    for _ in 0..steps {
        let (da, db) = (a.step().unwrap(), b.step().unwrap());
        // fv-gas's tests: within 10 rel_tol (the solver's residual is relative to the
        // whole right-hand side, the mass residual to one cell's largest flux).
        let bound = da.mass_residual.max(10.0 * DEFAULT_CG_REL_TOL);
        assert!(db.mass_residual <= bound, "{db:?} against {da:?}");
    }
    let counts = b.gas().unwrap().pressure_counts();
    assert_eq!(counts.fallbacks, 0, "{counts:?}");
    assert!(counts.cg_iterations > 0, "{counts:?}");
    // The particles move the porosity every step; the factor is renewed less often.
    assert_eq!(a.gas().unwrap().refactorizations(), steps);
    assert!(counts.refactorizations < steps, "{counts:?}");
}
