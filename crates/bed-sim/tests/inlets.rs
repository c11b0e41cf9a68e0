//! Inlet schedules through the coupled loop: the velocity the gas sees at each step is
//! the schedule's, a restored run continues bit for bit, a constant written as a
//! one-point schedule gives the constant's bits, and the scene's new keys (format,
//! gravity, superficial) read, print and validate.

use bed_sim::{
    InletVelocity, Par, Scene, Schedule, ScheduleInterpolation, SchedulePoint, Simulation,
    VelocityProfile,
};

fn small_bed() -> Scene {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/small_bed.toml"
    ))
    .unwrap();
    Scene::from_toml(&text).unwrap()
}

fn with_schedule(mut s: Scene, interpolation: ScheduleInterpolation, pts: &[(f64, f64)]) -> Scene {
    s.inlets[0].velocity = InletVelocity::Face(VelocityProfile::Schedule(Schedule {
        interpolation,
        points: pts.iter().map(|&(t, v)| SchedulePoint { t, v }).collect(),
    }));
    s.validate().unwrap();
    s
}

/// The simulation of `scene` from its start lattice (no preparation: seconds).
fn start(scene: &Scene) -> Simulation {
    Simulation::try_new(scene, scene.lattice().build().unwrap(), Par::Seq).unwrap()
}

/// Upward velocity of the bottom faces under the inlet (m/s), as the gas holds them.
fn inlet_faces(sim: &Simulation, scene: &Scene) -> Vec<f64> {
    let g = sim.gas().expect("a scene with gas").grid();
    let dx = scene.bed.width / scene.grid.nx as f64;
    let i = &scene.inlets[0];
    (0..scene.grid.nx)
        .filter(|&c| {
            let x = (c as f64 + 0.5) * dx;
            x >= i.x_min && x <= i.x_max
        })
        .map(|c| sim.gas().expect("a scene with gas").velocity(1)[g.face(1, c, 0, 0)])
        .collect()
}

#[test]
fn the_gas_sees_the_schedule_at_every_step() {
    let pts = [(0.0, 20.0), (0.0005, 40.0), (0.001, 10.0)];
    for interp in [ScheduleInterpolation::Steps, ScheduleInterpolation::Linear] {
        let scene = with_schedule(small_bed(), interp, &pts);
        let mut sim = start(&scene);
        for _ in 0..150 {
            let d = sim.step().unwrap();
            let want = match (interp, d.t) {
                (ScheduleInterpolation::Steps, t) if t < 0.0005 => 20.0,
                (ScheduleInterpolation::Steps, t) if t < 0.001 => 40.0,
                (ScheduleInterpolation::Linear, t) if t < 0.0005 => 20.0 + 20.0 * t / 0.0005,
                (ScheduleInterpolation::Linear, t) if t < 0.001 => {
                    40.0 - 30.0 * (t - 0.0005) / 0.0005
                }
                _ => 10.0,
            };
            assert!(
                (sim.gas().expect("a scene with gas").boundaries().inlets[0].velocity - want).abs()
                    < 1e-6,
                "{interp:?} at t = {}: inlet {} m/s, schedule {want}",
                d.t,
                sim.gas().expect("a scene with gas").boundaries().inlets[0].velocity
            );
            for u in inlet_faces(&sim, &scene) {
                assert!(
                    (u - want).abs() < 1e-6,
                    "{interp:?} at t = {}: face {u}",
                    d.t
                );
            }
        }
    }
}

#[test]
fn a_restored_scheduled_run_continues_bit_for_bit_and_a_constant_keeps_its_bits() {
    let scene = with_schedule(
        small_bed(),
        ScheduleInterpolation::Linear,
        &[(0.0, 48.0), (0.0008, 10.0), (0.0012, 30.0)],
    );
    let mut a = start(&scene);
    let mut state = None;
    for k in 1..=160 {
        a.step().unwrap();
        if k == 70 {
            state = Some(a.state());
        }
    }
    let mut b = Simulation::restore(&scene, state.unwrap(), Par::Seq).unwrap();
    for _ in 71..=160 {
        b.step().unwrap();
    }
    assert_eq!(a.state(), b.state(), "the restored run drifted");
    // A one-point schedule of 48 m/s is the constant 48 m/s, bit for bit.
    let constant = small_bed();
    let one_point = with_schedule(
        constant.clone(),
        ScheduleInterpolation::Steps,
        &[(0.0, 48.0)],
    );
    let (mut c, mut d) = (start(&constant), start(&one_point));
    for _ in 0..40 {
        c.step().unwrap();
        d.step().unwrap();
    }
    assert_eq!(c.state(), d.state());
}

#[test]
fn the_superficial_spelling_is_the_face_velocity_times_the_orifice_share() {
    let mut s = Scene::default();
    s.inlets[0].velocity = InletVelocity::Superficial(VelocityProfile::Constant(3.2));
    s.validate().unwrap();
    // 3.2 m/s over the 0.15 m bed through one 10 mm face: 48 m/s.
    assert!((s.inlet_face_velocity(0, 0.0) - 48.0).abs() < 1e-12);
    let back = Scene::from_toml(&s.to_toml()).unwrap();
    assert_eq!(back, s);
    assert!(s.to_toml().contains("superficial = 3.2"));
    // Its limit is the face velocity's: 150 m/s through the orifice is 10 m/s.
    s.inlets[0].velocity = InletVelocity::Superficial(VelocityProfile::Constant(10.5));
    let e = s.validate().unwrap_err().to_string();
    assert!(
        e.contains("inlets.superficial = 10.5") && e.contains("10]"),
        "{e}"
    );
}

#[test]
fn schedules_are_validated_point_by_point_with_the_key_and_range() {
    let base = small_bed();
    let bad = |pts: &[(f64, f64)]| {
        let mut s = base.clone();
        s.inlets[0].velocity = InletVelocity::Face(VelocityProfile::Schedule(Schedule {
            interpolation: ScheduleInterpolation::Linear,
            points: pts.iter().map(|&(t, v)| SchedulePoint { t, v }).collect(),
        }));
        s.validate().unwrap_err().to_string()
    };
    let e = bad(&[(0.0, 48.0), (1.0, 200.0)]);
    assert!(
        e.contains("inlets.velocity = 200 (inlet 1, point 2)") && e.contains("[0, 150] m/s"),
        "{e}"
    );
    let e = bad(&[(0.0, 48.0), (0.0, 20.0)]);
    assert!(
        e.contains("inlets.velocity.points.t = 0 (inlet 1, point 2)") && e.contains("> 0 s"),
        "{e}"
    );
    let e = bad(&[(f64::NAN, 1.0)]);
    assert!(e.contains("inlets.velocity.points.t = NaN"), "{e}");
    let e = bad(&[(0.0, -1.0)]);
    assert!(e.contains("inlets.velocity = -1"), "{e}");
    let e = bad(&[]);
    assert!(
        e.contains("a schedule of 0 points") && e.contains("1 to"),
        "{e}"
    );
}

#[test]
fn format_and_gravity_read_print_and_validate() {
    let old = small_bed().to_toml();
    assert!(old.starts_with("format = 1\ngravity = ["), "{old}");
    let mut doc: toml::Table = toml::from_str(&old).unwrap();
    assert_eq!(
        doc.remove("gravity").unwrap().to_string(),
        "[0.0, -9.81, 0.0]"
    );
    doc.remove("format").unwrap();
    let without = toml::to_string(&doc).unwrap();
    assert_eq!(Scene::from_toml(&without).unwrap(), small_bed());
    let e = Scene::from_toml(&old.replace("format = 1", "format = 2"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("format = 2") && e.contains("format 1"), "{e}");
    let mut s = small_bed();
    s.set("gravity.1", "-3.7").unwrap();
    assert_eq!(s.gravity, [0.0, -3.7, 0.0]);
    assert_ne!(s.bed_key(), small_bed().bed_key(), "gravity shapes the bed");
    let e = s.set("gravity.0", "1e9").unwrap_err().to_string();
    assert!(e.contains("gravity.0 = 1000000000"), "{e}");
}

#[test]
fn the_spouted_ramp_example_is_the_seed_scene_with_its_jet_ramped() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/spouted_ramp.toml"
    ))
    .unwrap();
    let s = Scene::from_toml(&text).unwrap();
    s.validate().unwrap();
    let seed = Scene::default();
    assert_eq!(s.bed_key(), seed.bed_key(), "the seed's packed bed");
    for (t, v) in [(0.0, 0.0), (0.1, 24.0), (0.2, 48.0), (1.0, 48.0)] {
        let got = s.inlet_face_velocity(0, t);
        assert!((got - v).abs() < 1e-12, "jet at {t} s: {got} m/s");
    }
    let mut unramped = s.clone();
    unramped.inlets = seed.inlets.clone();
    assert_eq!(unramped, seed, "every other key is the seed's");
}
