//! Inlets limited through the depth (`z_min`, `z_max`) on a 3D gas grid: the gas gets a
//! rectangular patch on the bottom, `superficial` is over the patch's area, the keys
//! read, print and validate with key, value and range, and a planar grid refuses a
//! range that does not cover its whole thickness.

mod support;

use bed_sim::{InletSpec, InletVelocity, Par, Scene, Simulation, VelocityProfile};
use support::column_3d;

/// The centre column's jet, 10 × 10 mm in the middle of the bottom.
fn square_jet(velocity: InletVelocity) -> InletSpec {
    InletSpec {
        x_min: 0.01,
        x_max: 0.02,
        z_min: Some(0.01),
        z_max: Some(0.02),
        velocity,
    }
}

/// Upward velocity of every bottom face `(i, k)` as the gas holds it (m/s).
fn bottom(s: &Scene) -> Vec<((usize, usize), f64)> {
    let fill = s.initial_fill().expect("fills").particles;
    let sim = Simulation::try_new(s, fill, Par::Seq).unwrap();
    let g = *sim.gas().expect("a scene with gas").grid();
    (0..g.n[2])
        .flat_map(|k| (0..g.n[0]).map(move |i| (i, k)))
        .map(|(i, k)| {
            (
                (i, k),
                sim.gas().expect("a scene with gas").velocity(1)[g.face(1, i, 0, k)],
            )
        })
        .collect()
}

#[test]
fn a_square_jet_blows_through_its_patch_only() {
    let s = column_3d(square_jet(InletVelocity::Face(VelocityProfile::Constant(
        20.0,
    ))));
    s.validate().unwrap();
    for ((i, k), v) in bottom(&s) {
        let expected = if (i, k) == (1, 1) { 20.0 } else { 0.0 };
        assert_eq!(v, expected, "face ({i}, {k})");
    }
}

/// `superficial = 0.5` over the 30 × 30 mm cross-section through the 10 × 10 mm patch
/// is a face velocity of 0.5 × 9 = 4.5 m/s; through a full-depth 10 mm strip it is
/// 0.5 × 3 = 1.5 m/s.
#[test]
fn superficial_is_over_the_patch_area() {
    let sup = || InletVelocity::Superficial(VelocityProfile::Constant(0.5));
    let s = column_3d(square_jet(sup()));
    s.validate().unwrap();
    assert!((s.inlet_face_velocity(0, 0.0) - 4.5).abs() < 1e-12);
    let strip = column_3d(InletSpec {
        velocity: sup(),
        ..InletSpec::constant(0.01, 0.02, 0.0)
    });
    assert!((strip.inlet_face_velocity(0, 0.0) - 1.5).abs() < 1e-12);
    // The volume flow is the superficial velocity times the cross-section.
    let flow: f64 = bottom(&s).iter().map(|(_, v)| v * 0.01 * 0.01).sum();
    assert!((flow / (0.5 * 0.03 * 0.03) - 1.0).abs() < 1e-12, "{flow}");
}

/// A z range of the whole thickness is the inlet without z keys, face for face.
#[test]
fn the_whole_thickness_is_the_default() {
    let v = || InletVelocity::Face(VelocityProfile::Constant(3.0));
    let plain = column_3d(InletSpec {
        velocity: v(),
        ..InletSpec::constant(0.0, 0.03, 0.0)
    });
    let whole = column_3d(InletSpec {
        z_min: Some(0.0),
        z_max: Some(0.03),
        velocity: v(),
        ..InletSpec::constant(0.0, 0.03, 0.0)
    });
    assert_eq!(bottom(&plain), bottom(&whole));
    assert_eq!(plain.inlet_face_velocity(0, 0.0), 3.0);
}

#[test]
fn the_keys_read_and_print() {
    let s = column_3d(square_jet(InletVelocity::Face(VelocityProfile::Constant(
        20.0,
    ))));
    let text = s.to_toml();
    assert!(
        text.contains("z_min = 0.01") && text.contains("z_max = 0.02"),
        "{text}"
    );
    assert_eq!(Scene::from_toml(&text).unwrap(), s);
    let plain = column_3d(InletSpec::constant(0.0, 0.03, 1.0)).to_toml();
    assert!(!plain.contains("z_min"), "no z keys unless given");
}

fn error_of(edit: impl FnOnce(&mut InletSpec), planar: bool) -> String {
    let mut s = if planar {
        Scene::default()
    } else {
        column_3d(InletSpec::constant(0.01, 0.02, 1.0))
    };
    edit(&mut s.inlets[0]);
    s.validate().expect_err("refused").to_string()
}

#[test]
fn bad_depth_ranges_are_refused_naming_the_key_value_and_range() {
    let e = error_of(|i| i.z_min = Some(-0.001), false);
    assert!(
        e.contains("inlets.z_min = -0.001") && e.contains(">= 0"),
        "{e}"
    );
    let e = error_of(|i| i.z_max = Some(0.04), false);
    assert!(
        e.contains("inlets.z_max = 0.04") && e.contains("<= 0.03"),
        "{e}"
    );
    let e = error_of(
        |i| {
            i.z_min = Some(0.02);
            i.z_max = Some(0.01);
        },
        false,
    );
    assert!(e.contains("inlets.z_min/z_max = [0.02, 0.01]"), "{e}");
    // Between the layers' centres (5, 15, 25 mm): no face.
    let e = error_of(
        |i| {
            i.z_min = Some(0.016);
            i.z_max = Some(0.024);
        },
        false,
    );
    assert!(
        e.contains("at least one cell centre through the depth"),
        "{e}"
    );
    // The seed's planar grid: one cell through the 4 mm thickness.
    let e = error_of(|i| i.z_max = Some(0.002), true);
    assert!(
        e.contains("inlets.z_min/z_max = [0, 0.002]") && e.contains("grid.nz > 1"),
        "{e}"
    );
    let mut whole = Scene::default();
    (whole.inlets[0].z_min, whole.inlets[0].z_max) = (Some(0.0), Some(whole.bed.thickness));
    whole.validate().unwrap();
}

/// Two jets over the same columns at different depths are two patches; overlapping
/// depths share faces and are refused.
#[test]
fn jets_side_by_side_through_the_depth() {
    let jet = |z: (f64, f64)| InletSpec {
        z_min: Some(z.0),
        z_max: Some(z.1),
        ..InletSpec::constant(0.01, 0.02, 10.0)
    };
    let mut s = column_3d(jet((0.0, 0.01)));
    s.inlets.push(jet((0.02, 0.03)));
    s.validate().unwrap();
    let faces = bottom(&s);
    for ((i, k), v) in faces {
        let inside = i == 1 && k != 1;
        assert_eq!(v, if inside { 10.0 } else { 0.0 }, "face ({i}, {k})");
    }
    s.inlets[1] = jet((0.0, 0.02));
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("do not share a bottom cell face"), "{e}");
}
