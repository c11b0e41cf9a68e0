//! Helpers shared by the command-line tests: the binary, the tiny scene, temporary
//! folders and a tiny run.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `fluidbed` binary with `args`.
pub fn fluidbed(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fluidbed"))
        .args(args)
        .output()
        .expect("the fluidbed binary runs")
}

/// The tiny scene (tests/data/tiny.toml): 300 of the seed's particles in a 6 cm bed,
/// a jet, 0.05 s.
pub fn tiny_scene() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tiny.toml"))
        .expect("the test scene")
}

/// A fresh temporary folder for one test.
pub fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fluidbed-cli-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The standard error of a finished command, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs the tiny scene into `out` (its bed prepared in `dir/beds`) with extra
/// arguments; asserts it succeeded.
pub fn run_tiny(dir: &Path, out: &Path, extra: &[&str]) {
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, tiny_scene()).unwrap();
    let o = run_file(&scene, out, &dir.join("beds"), extra);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// `fluidbed run SCENE --out OUT --beds BEDS --quiet` with extra arguments.
pub fn run_file(scene: &Path, out: &Path, beds: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--beds",
        beds.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    fluidbed(&args)
}

/// Whether `path` holds a PNG image of some size.
pub fn is_png(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|b| b.starts_with(b"\x89PNG\r\n\x1a\n") && b.len() > 1000)
}
