//! A gas step allocates nothing once the solver is built, whichever the pressure
//! solver: the factorisation, the conjugate gradient and its preconditioners work in
//! scratch sized at construction. Counted by an instrumented global allocator over
//! steps of the seed's jet in which the matrix changes every step, and for the lagged
//! Cholesky preconditioner over a step that renews its factor.

mod support;

use fv_gas::{Exchange, GasSettings, GasSolver, Preconditioner, PressureSolver};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use std::alloc::System;
use support::jet::{ergun_exchange, seed_grid, seed_jet_boundaries, wave};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Allocations of `steps` steps of the jet with `solver` after `warm` steps, with a
/// drag switched on everywhere in the last counted step (the lagged factor is renewed),
/// and the pressure solver's counts at the end.
fn allocations(
    solver: PressureSolver,
    warm: usize,
    steps: usize,
) -> (usize, fv_gas::PressureCounts) {
    let grid = seed_grid();
    let settings = GasSettings {
        pressure_solver: solver,
        ..GasSettings::air()
    };
    let mut gas = GasSolver::try_new(grid, settings, seed_jet_boundaries()).unwrap();
    let mut eps = wave(&grid, 0.0);
    gas.set_porosity(&eps).unwrap();
    let mut ex = Exchange::none(grid.cells());
    let mut drag = Exchange::none(grid.cells());
    drag.implicit.fill(5e4);
    let mut counted = 0;
    for step in 1..=warm + steps {
        let t = step as f64 * 1e-5;
        for (c, e) in eps.iter_mut().enumerate() {
            *e = 0.675 + 0.275 * (40.0 * (grid.cell_centre(c)[1] - 0.5 * t)).sin();
        }
        let region = Region::new(GLOBAL);
        if step == warm + steps {
            gas.step(1e-5, &eps, &drag).unwrap();
        } else {
            ergun_exchange(&gas, &eps, &mut ex);
            gas.step(1e-5, &eps, &ex).unwrap();
        }
        let change = region.change();
        if step > warm {
            counted += change.allocations + change.reallocations;
        }
    }
    (counted, gas.pressure_counts())
}

#[test]
fn no_pressure_solver_allocates_in_a_step() {
    let solvers = [
        PressureSolver::Direct,
        PressureSolver::cg_jacobi(),
        PressureSolver::try_cg(
            1e-10,
            500,
            Preconditioner::LaggedCholesky { refactor_after: 3 },
        )
        .unwrap(),
    ];
    for solver in solvers {
        let (counted, counts) = allocations(solver, 5, 30);
        assert_eq!(counted, 0, "{solver:?}: {counted} allocations ({counts:?})");
        assert!(
            counts.refactorizations >= 2 || counts.cg_iterations > 0,
            "{counts:?}"
        );
    }
}
