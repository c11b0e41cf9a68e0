//! The speed–accuracy presets as whole scenes and as the base of a scene file.

use bed_sim::{ContactLaw, PRESETS, Scene, SceneError};

#[test]
fn every_preset_is_a_valid_scene_and_seed_is_the_default() {
    for name in PRESETS {
        let s = Scene::preset(name).unwrap();
        // Through its own TOML and back: a preset is a scene like any other.
        assert_eq!(Scene::from_toml(&s.to_toml()).unwrap(), s, "{name}");
    }
    assert_eq!(Scene::preset("seed").unwrap(), Scene::default());
    assert!(matches!(
        Scene::preset("fastest"),
        Err(SceneError::Range { key: "preset", .. })
    ));
}

#[test]
fn accurate_halves_the_seed_s_two_time_steps_and_keeps_the_rest() {
    let (seed, acc) = (Scene::default(), Scene::preset("accurate").unwrap());
    assert_eq!(acc.time.fluid_dt, 0.5 * seed.time.fluid_dt);
    assert_eq!(
        acc.dem.steps_per_collision,
        2.0 * seed.dem.steps_per_collision
    );
    let mut back = acc.clone();
    back.time.fluid_dt = seed.time.fluid_dt;
    back.dem.steps_per_collision = seed.dem.steps_per_collision;
    assert_eq!(back, seed, "only the two steps change");
}

#[test]
fn a_file_with_a_preset_takes_the_keys_it_does_not_give_from_it() {
    let quick = Scene::preset("quick").unwrap();
    let s = Scene::from_toml("preset = \"quick\"\n[contact]\nk_n = 4e4\n").unwrap();
    match s.contact.law {
        ContactLaw::Linear(p) => assert_eq!(p.k_n, 4e4),
        other => panic!("the file's law is linear, got {other:?}"),
    }
    assert_eq!(s.time, quick.time);
    assert_eq!(s.dem, quick.dem);
    assert_ne!(s, quick, "the file's k_n is kept");
    // The same file without the preset starts from the seed's settings instead.
    let plain = Scene::default()
        .with_keys(&[("contact.k_n".into(), "4e4".into())])
        .unwrap();
    assert_eq!(plain.time, Scene::default().time);
    // The preset set over a scene (`--preset`): its keys win, the others are kept.
    let over = plain.with_preset("quick").unwrap();
    assert_eq!(over, s);
    let fine_k = Scene::from_toml("preset = \"fine\"\n[time]\nfluid_dt = 1e-5\n").unwrap();
    assert_eq!(
        fine_k.time.fluid_dt, 1e-5,
        "a file's key wins over its preset"
    );
    let fine_over = fine_k.with_preset("fine").unwrap();
    assert_eq!(
        fine_over.time.fluid_dt, 5e-6,
        "a preset set over a scene wins"
    );
    assert_eq!(fine_over, Scene::preset("fine").unwrap());
    // `preset = "seed"`: the seed's settings with the file's keys over them.
    let seed = Scene::from_toml("preset = \"seed\"\n[contact]\nk_n = 4e4\n").unwrap();
    assert_eq!(seed, plain);
    // A table naming another variant replaces the preset's whole (its linear-only keys
    // would be unknown to Hertz–Mindlin).
    let hertz = Scene::from_toml(
        "preset = \"quick\"\n[contact]\nlaw = \"hertz-mindlin\"\nyoungs_modulus = 1e7\n\
         poisson_ratio = 0.3\nrestitution = 0.9\nfriction = 0.3\n",
    );
    assert!(
        matches!(
            hertz.as_ref().map(|s| &s.contact.law),
            Ok(ContactLaw::HertzMindlin(_))
        ),
        "{hertz:?}"
    );
}

#[test]
fn a_bad_or_conflicting_preset_is_refused_with_the_key_named() {
    let e = Scene::from_toml("preset = \"fastest\"\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("preset") && e.contains("fastest") && e.contains("quick"),
        "{e}"
    );
    let e = Scene::from_toml("preset = 3\n").unwrap_err().to_string();
    assert!(e.contains("preset") && e.contains("a string"), "{e}");
    let e = Scene::default()
        .with_preset("fastest")
        .unwrap_err()
        .to_string();
    assert!(e.contains("preset") && e.contains("fastest"), "{e}");
}

#[test]
fn a_scene_names_the_preset_it_is_and_no_other() {
    for p in PRESETS {
        let s = Scene::preset(p).unwrap();
        assert_eq!(s.matching_preset(), Some(p), "{p}");
        // Through a scene file, as a sweep's cases.toml holds it.
        let back = Scene::from_toml(&s.to_toml()).unwrap();
        assert_eq!(back.matching_preset(), Some(p), "{p} read back");
    }
    let mut s = Scene::preset("fast").unwrap();
    s.set("dem.steps_per_collision", "6").unwrap();
    assert_eq!(s.matching_preset(), None);
    let mut s = Scene::default();
    s.set("particles.seed", "7").unwrap();
    assert_eq!(s.matching_preset(), None);
}
