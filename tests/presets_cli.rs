//! `--preset` on the command line: the preset's keys over a scene file, the rest kept.

mod support;
use support::{fluidbed, run_file, stderr, temp, tiny_scene};

#[test]
fn a_preset_sets_its_keys_over_the_scene_and_a_bad_one_is_refused() {
    let dir = temp("preset");
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, tiny_scene()).unwrap();
    let out = dir.join("quick");
    let beds = dir.join("beds");
    let o = run_file(
        &scene,
        &out,
        &beds,
        &["--preset", "quick", "--t-end", "0.02"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let ran = bed_sim::Scene::from_toml(&std::fs::read_to_string(out.join("scene.toml")).unwrap())
        .unwrap();
    let tiny = bed_sim::Scene::from_toml(&tiny_scene()).unwrap();
    let want = tiny.with_preset("quick").unwrap();
    assert_eq!(ran.time.fluid_dt, 2e-5);
    assert_eq!(ran.dem, want.dem);
    assert_eq!(ran.grid, tiny.grid, "quick keeps the scene's own grid");
    assert_eq!(ran.particles, tiny.particles);

    let o = run_file(&scene, &dir.join("bad"), &beds, &["--preset", "fastest"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("--preset") && e.contains("fastest") && e.contains("quick"),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
    let o = fluidbed(&["scene", "--preset", "fine"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fine = bed_sim::Scene::from_toml(&String::from_utf8_lossy(&o.stdout)).unwrap();
    assert_eq!(fine, bed_sim::Scene::preset("fine").unwrap());
    std::fs::remove_dir_all(&dir).ok();
}
