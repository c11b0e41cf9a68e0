//! `bed_sim::timing::Timer`: it runs the scene's own steps (the state after a warm-up
//! and a timing is that of the same number of plain steps, bit for bit), counts the bed
//! time it timed, restores a run from its checkpoint, and refuses stretches of bed time
//! it cannot time.

mod support;

use bed_sim::timing::{MAX_TIMED_BED_SECONDS, Timer};
use bed_sim::{PackedBed, Par, SceneError, SimError, Simulation, in_id_order};

fn scene() -> bed_sim::Scene {
    let mut s = support::small_jet_bed(12, 10, 48.0);
    s.time.t_end = 2e-3;
    s.time.t_startup = 0.0;
    s.output.checkpoint_every = 1e-3;
    s.output.vtk_every = 0.0;
    s
}

fn bed(s: &bed_sim::Scene) -> PackedBed {
    PackedBed {
        particles: s.initial_fill().expect("the fill").particles,
        source: "the start lattice".into(),
        contacts: None,
    }
}

#[test]
fn a_timer_runs_the_scene_s_own_steps_and_counts_its_bed_time() {
    let s = scene();
    let dt = s.time.fluid_dt;
    let mut timer = Timer::from_prepared_bed(&s, bed(&s), 30.0 * dt, Par::Seq).unwrap();
    assert_eq!(timer.simulation().steps(), 30);
    let t = timer.time(20.0 * dt).unwrap();
    assert_eq!(t.steps, 20);
    assert_eq!(t.bed_seconds, 20.0 * dt);
    assert!(
        t.wall_seconds > 0.0 && t.wall_per_bed_second() > 0.0,
        "{t:?}"
    );
    // Less than a step still times one.
    assert_eq!(timer.time(0.1 * dt).unwrap().steps, 1);
    assert_eq!(timer.simulation().steps(), 51);

    let mut plain = Simulation::try_new(&s, bed(&s).particles, Par::Seq).unwrap();
    for _ in 0..51 {
        plain.step().unwrap();
    }
    let (a, b) = (
        in_id_order(timer.simulation().world().particles()),
        in_id_order(plain.world().particles()),
    );
    assert_eq!(a.pos, b.pos);
    assert_eq!(a.vel, b.vel);
    assert_eq!(
        timer.simulation().pressure_drop().to_bits(),
        plain.pressure_drop().to_bits()
    );
}

#[test]
fn a_timer_continues_a_run_from_its_checkpoint() {
    let s = scene();
    let dir = std::env::temp_dir().join(format!("fluidbed-timing-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    bed_sim::run_scene(&s, bed(&s), Some(&dir), Par::Seq, |_, _| {}).unwrap();
    let mut timer = Timer::from_checkpoint(&dir, Par::Seq).unwrap();
    let at = timer.simulation().steps();
    assert_eq!(at, 200, "the run's last checkpoint is at its end");
    let t = timer.time(5.0 * s.time.fluid_dt).unwrap();
    assert_eq!((t.steps, timer.simulation().steps()), (5, at + 5));
    // A folder without a checkpoint is refused with its path.
    std::fs::remove_file(dir.join(bed_sim::CHECKPOINT)).unwrap();
    let e = Timer::from_checkpoint(&dir, Par::Seq)
        .unwrap_err()
        .to_string();
    assert!(e.contains("checkpoint.bin"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn stretches_a_timer_cannot_time_are_refused_with_the_range() {
    let s = scene();
    let mut timer = Timer::from_prepared_bed(&s, bed(&s), 0.0, Par::Seq).unwrap();
    for t in [0.0, -1e-3, f64::NAN, MAX_TIMED_BED_SECONDS * 1.01] {
        match timer.time(t) {
            Err(SimError::Scene(SceneError::Range { key, allowed, .. })) => {
                assert_eq!(key, "timing bed seconds");
                assert!(allowed.contains("more than 0"), "{allowed}");
            }
            other => panic!("{t}: {other:?}"),
        }
    }
    for w in [-1e-3, f64::INFINITY] {
        match Timer::from_prepared_bed(&s, bed(&s), w, Par::Seq) {
            Err(SimError::Scene(SceneError::Range { key, .. })) => {
                assert_eq!(key, "timing warm-up");
            }
            other => panic!("{w}: {other:?}"),
        }
    }
    assert_eq!(timer.simulation().steps(), 0, "nothing ran");
}
