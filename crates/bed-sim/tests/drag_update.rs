//! `time.drag_update`: the drag from the gas after its step, held over the DEM
//! sub-steps (the seed's order, the default) or evaluated again every sub-step, or from
//! the gas before its step (the gas step and the DEM sub-steps side by side). Each new
//! order must give the same bits on one thread and on two, resume bit for bit, and be a
//! different scheme from the default (the physics of all three is checked against the
//! single particle's terminal velocity and hover in `extremes.rs`).

mod support;

use bed_sim::{DragUpdate, Par, Scene, Simulation};

/// FNV-1a 64 over the bits of every value.
fn fnv(h: &mut u64, values: impl IntoIterator<Item = f64>) {
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            *h = (*h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// A 12 × 20 lattice of the seed's spheres falling into a 20 m/s jet, with `order`.
fn jet_bed(order: DragUpdate) -> Scene {
    let mut s = support::small_jet_bed(12, 20, 20.0);
    s.time.drag_update = order;
    s.time.t_startup = 0.0;
    s
}

/// Hash of the particles (id order), the gas velocities and pressure, and every step's
/// pressure drop, after `steps` fluid steps of `scene` from its start fill.
fn hash_after(scene: &Scene, steps: usize, par: Par) -> u64 {
    let fill = scene.initial_fill().expect("the fill");
    let mut sim = Simulation::try_new(scene, fill.particles, par).expect("a valid scene");
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for _ in 0..steps {
        let d = sim.step().expect("the step runs");
        fnv(&mut h, [d.dp]);
    }
    let p = bed_sim::in_id_order(sim.world().particles());
    for i in 0..p.len() {
        fnv(
            &mut h,
            p.pos[i].into_iter().chain(p.vel[i]).chain(p.omega[i]),
        );
    }
    let gas = sim.gas().expect("a scene with gas");
    for d in 0..2 {
        fnv(&mut h, gas.velocity(d).iter().copied());
    }
    fnv(&mut h, gas.pressure().iter().copied());
    h
}

/// [`hash_after`] 400 steps of `scene`, asserted the same on one thread and on two.
fn same_on_one_thread_and_on_two(scene: &Scene) -> u64 {
    let one = hash_after(scene, 400, Par::Seq);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a pool");
    let two = pool.install(|| hash_after(scene, 400, Par::Rayon));
    assert_eq!(
        one, two,
        "{:?}: two threads differ from one",
        scene.time.drag_update
    );
    one
}

#[test]
fn before_gas_gives_the_same_bits_on_one_thread_and_on_two() {
    let scene = jet_bed(DragUpdate::BeforeGas);
    let one = same_on_one_thread_and_on_two(&scene);
    // A different scheme: the drag one gas step older changes the bits.
    let after = hash_after(&jet_bed(DragUpdate::AfterGas), 400, Par::Seq);
    assert_ne!(one, after, "before-gas computed the seed's order");
}

#[test]
fn every_substep_gives_the_same_bits_on_one_thread_and_on_two_and_differs_from_held() {
    let scene = jet_bed(DragUpdate::EverySubstep);
    assert!(
        Simulation::try_new(&scene, scene.initial_fill().unwrap().particles, Par::Seq)
            .unwrap()
            .substeps()
            > 1,
        "the bed has sub-steps to update between"
    );
    let one = same_on_one_thread_and_on_two(&scene);
    let held = hash_after(&jet_bed(DragUpdate::AfterGas), 400, Par::Seq);
    assert_ne!(one, held, "every-substep held the drag");
}

#[test]
fn runs_of_the_new_orders_resume_bit_for_bit() {
    for order in [DragUpdate::BeforeGas, DragUpdate::EverySubstep] {
        let mut s = jet_bed(order);
        s.time.t_end = 4e-3;
        s.output.checkpoint_every = 2e-3;
        s.output.vtk_every = 0.0;
        let dir = std::env::temp_dir().join(format!(
            "fluidbed-drag-update-{order:?}-{}",
            std::process::id()
        ));
        let half = dir.with_extension("half");
        for d in [&dir, &half] {
            let _ = std::fs::remove_dir_all(d);
        }
        let bed = || bed_sim::PackedBed {
            particles: s.initial_fill().expect("the fill").particles,
            source: "the start lattice".into(),
            contacts: None,
        };
        let whole = bed_sim::run_scene(&s, bed(), Some(&dir), Par::Seq, |_, _| {}).unwrap();
        let mut first = s.clone();
        first.time.t_end = 2e-3;
        bed_sim::run_scene(&first, bed(), Some(&half), Par::Seq, |_, _| {}).unwrap();
        let resumed = bed_sim::resume_run(&half, Some(4e-3), Par::Seq, |_, _| {}).unwrap();
        assert_eq!(
            resumed.dp_mean_pa.to_bits(),
            whole.dp_mean_pa.to_bits(),
            "{order:?}"
        );
        let dp =
            |d: &std::path::Path| std::fs::read_to_string(d.join("pressure_drop.csv")).unwrap();
        assert_eq!(dp(&half), dp(&dir), "{order:?}");
        for d in [&dir, &half] {
            std::fs::remove_dir_all(d).unwrap();
        }
    }
}

#[test]
fn the_key_is_set_by_name_and_a_bad_value_is_refused_naming_it() {
    let mut s = Scene::default();
    assert_eq!(s.time.drag_update, DragUpdate::AfterGas);
    s.set("time.drag_update", "every-substep")
        .expect("a valid value");
    assert_eq!(s.time.drag_update, DragUpdate::EverySubstep);
    s.set("time.drag_update", "before-gas")
        .expect("a valid value");
    assert_eq!(s.time.drag_update, DragUpdate::BeforeGas);
    let back = Scene::from_toml(&s.to_toml()).expect("the scene reads back");
    assert_eq!(back.time.drag_update, DragUpdate::BeforeGas);
    let e = s
        .set("time.drag_update", "sideways")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("drag_update") && e.contains("after-gas") && e.contains("before-gas"),
        "{e}"
    );
    // A scene file without the key keeps the seed's order.
    let text = Scene::default()
        .to_toml()
        .replace("drag_update = \"after-gas\"\n", "");
    assert!(!text.contains("drag_update"));
    let old = Scene::from_toml(&text).expect("a scene without the key");
    assert_eq!(old.time.drag_update, DragUpdate::AfterGas);
}
