//! The ledger's `active` parts name what the run computed: the contact law's terms the
//! DEM kept, the dimension, the gas and the outputs.

use bed_sim::io::Summary;
mod support;

use bed_sim::{ContactLaw, Dimension, Par};
use dem_contact::LinearSpringDashpot;

/// A small bed of the seed's particles (12 × 6 touching rows from the floor in a
/// 0.06 × 0.3 m bed of 6 × 15 cells, a 10 mm jet of 20 m/s), `law`, 5 ms, no folder.
fn run(law: ContactLaw) -> Summary {
    let mut s = support::small_jet_bed(12, 6, 20.0);
    s.particles.spacing = s.particles.diameter.expect("one species");
    s.particles.jitter = 0.0;
    s.time.t_end = 0.005;
    s.time.t_startup = 0.0;
    s.contact = law.into();
    let bed = bed_sim::PackedBed {
        particles: s.lattice().build().expect("the lattice"),
        source: "test".into(),
        contacts: None,
    };
    bed_sim::run_scene(&s, bed, None, Par::Seq, |_, _| {}).expect("the run")
}

#[test]
fn a_frictionless_elastic_planar_scene_runs_without_the_tangential_terms_and_dashpots() {
    let s = run(ContactLaw::Linear(LinearSpringDashpot::new(
        1.28e5, 1.0, 0.0,
    )));
    let active = &s.ledger.as_ref().expect("a ledger").active;
    assert!(!active.tangential_history, "{active:?}");
    assert!(!active.dashpot, "{active:?}");
    assert_eq!(active.dimension, Dimension::Planar);
    assert!(active.gas, "{active:?}");
    assert!(active.outputs.is_empty(), "no folder, no files: {active:?}");
}

#[test]
fn the_seed_law_runs_with_every_term() {
    let s = run(ContactLaw::seed());
    let active = &s.ledger.as_ref().expect("a ledger").active;
    assert!(active.tangential_history && active.dashpot, "{active:?}");
}
