//! The coupled time loop allocates nothing once it runs: a fluid step (porosity,
//! exchange, the gas step with its pressure refactorisation and solves, the drag, the
//! DEM sub-steps with their neighbour-list rebuilds) reuses the buffers it sized on the
//! first steps. Counted by an instrumented global allocator over many steps of a small
//! jet bed, on one thread. (On two threads the DEM's parallel regions allocate their
//! bookkeeping and rayon boxes the spawned task: about four small allocations per fluid
//! step, docs/performance.md.) A buffer still grows when the bed reaches a state
//! it has not had before (more contacts than ever, say), so the count starts after a
//! warm-up long enough for the bed to have been through its range.

mod support;

use bed_sim::{Par, Scene, Simulation, prepare};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use std::alloc::System;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// A small bed of the seed's particles (12 × 12 on a 5 mm lattice) in a 0.06 × 0.3 m
/// bed of 6 × 15 gas cells with a 10 mm jet of `jet` m/s, so that particles move, the
/// neighbour lists are rebuilt and the porosity (hence the pressure matrix) changes
/// every step.
fn small_jet_bed(jet: f64) -> Scene {
    let mut s = support::small_jet_bed(12, 12, jet);
    s.time.t_end = 0.1;
    s.time.t_startup = 0.0;
    s
}

/// Allocations made by `steps` fluid steps of `sim`.
fn allocations_over(sim: &mut Simulation, steps: usize) -> usize {
    let region = Region::new(GLOBAL);
    for _ in 0..steps {
        sim.step().expect("the step runs");
    }
    let change = region.change();
    change.allocations + change.reallocations
}

/// Runs the bed for a warm-up, then counts the allocations of 500 more steps, in which
/// the pressure matrix is refactorised every step and the neighbour lists are rebuilt.
fn check_no_allocation(par: Par) {
    let scene = small_jet_bed(30.0);
    let bed = prepare(&scene, par).expect("the bed prepares");
    let mut sim = Simulation::try_new(&scene, bed.particles, par).expect("a valid scene");
    let warm = allocations_over(&mut sim, 1000);
    assert!(
        warm > 0,
        "the counter counts: {warm} allocations in the warm-up"
    );
    let refactorizations = sim.gas().expect("a scene with gas").refactorizations();
    let builds = sim.world().neighbour_builds();
    let counted = allocations_over(&mut sim, 500);
    assert_eq!(
        sim.gas().expect("a scene with gas").refactorizations(),
        refactorizations + 500,
        "the pressure matrix was refactorised every step"
    );
    let rebuilt = sim.world().neighbour_builds() - builds;
    assert!(
        rebuilt >= 5,
        "the neighbour lists were rebuilt ({rebuilt} times)"
    );
    assert_eq!(
        counted, 0,
        "allocations in 500 steps after the warm-up ({par:?})"
    );
}

#[test]
fn the_coupled_step_allocates_nothing_after_warm_up_on_one_thread() {
    check_no_allocation(Par::Seq);
}
