//! The `fluidbed` binary, run as a user would: runs killed at any moment resume bit for
//! bit, and a folder holding a run, a damaged checkpoint or another run's is refused.

mod support;

use std::process::Command;
use support::{fluidbed, run_tiny, stderr, temp, tiny_scene};

/// Data rows of a CSV, each checked whole: the right number of fields, all numbers.
fn whole_rows(path: &std::path::Path, fields: usize) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(
        text.is_empty() || text.ends_with('\n'),
        "{}: a cut row",
        path.display()
    );
    let rows: Vec<&str> = text.lines().skip(1).collect();
    for r in &rows {
        let v: Vec<f64> = r.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v.len(), fields, "{}: '{r}'", path.display());
    }
    rows.len()
}

/// `fluidbed run SCENE --out OUT --beds BEDS --quiet` with `--set` for each of `sets`,
/// as owned arguments (for [`kill_after_checkpoints`] as for a whole run).
fn run_args(
    scene: &std::path::Path,
    out: &std::path::Path,
    beds: &std::path::Path,
    sets: &[&str],
) -> Vec<String> {
    let mut args: Vec<String> = [
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--beds",
        beds.to_str().unwrap(),
        "--quiet",
    ]
    .map(String::from)
    .to_vec();
    for set in sets {
        args.extend(["--set".to_string(), set.to_string()]);
    }
    args
}

#[test]
fn a_killed_run_resumes_bit_for_bit() {
    let dir = temp("kill");
    let scene = dir.join("tiny.toml");
    // With two gas probes, whose log must resume too.
    let probes = "\n[[output.probes]]\nname = \"jet\"\nx = 0.03\ny = 0.05\n\n[[output.probes]]\nname = \"top\"\nx = 0.03\ny = 0.28\n";
    std::fs::write(&scene, tiny_scene() + probes).unwrap();
    let beds = dir.join("beds");
    let sets = [
        "time.t_end=0.25",
        "output.checkpoint_every=0.01",
        "output.vtk_every=0.02",
    ];
    let args = |out: &std::path::Path| run_args(&scene, out, &beds, &sets);
    let whole = dir.join("whole");
    let whole_args = args(&whole);
    let o = fluidbed(&whole_args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        o.stderr.is_empty(),
        "--quiet: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    // The same run, killed (SIGKILL) some time after its second checkpoint, then
    // resumed and killed again at another moment: each time only whole CSV rows and a
    // readable checkpoint may remain.
    let killed = dir.join("killed");
    let ck = killed.join("checkpoint.bin");
    kill_after_checkpoints(&args(&killed), &ck, 2, 137);
    assert!(
        !killed.join("summary.json").exists(),
        "killed before the end"
    );
    let rows_at_kill = whole_rows(&killed.join("pressure_drop.csv"), 2);
    whole_rows(&killed.join("diagnostics.csv"), 6);
    assert!(rows_at_kill < 25_000);
    let resume = ["run", "--resume", killed.to_str().unwrap(), "--quiet"].map(String::from);
    kill_after_checkpoints(&resume, &ck, 3, 61);
    let rows_at_second_kill = whole_rows(&killed.join("pressure_drop.csv"), 2);
    whole_rows(&killed.join("diagnostics.csv"), 6);
    assert!(
        rows_at_second_kill > rows_at_kill && rows_at_second_kill < 25_000,
        "{rows_at_kill} then {rows_at_second_kill} rows"
    );
    // Not overwritten by accident; resumed on request.
    let o = fluidbed(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        killed.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    let o = fluidbed(&["run", "--resume", killed.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let probe_text = std::fs::read_to_string(whole.join("probes.csv")).unwrap();
    let mut lines = probe_text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "t_s,jet_p_pa,jet_eps_g,jet_ux_m_s,jet_uy_m_s,top_p_pa,top_eps_g,top_ux_m_s,top_uy_m_s"
        )
    );
    assert_eq!(
        lines.count(),
        25_000 / 10,
        "a row every output.probe_every = 10 steps"
    );
    assert_eq!(whole_rows(&whole.join("probes.csv"), 9), 2500);
    let r = fluidbed(&["report", whole.to_str().unwrap(), "--snapshots", "1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let rep: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    for probe in ["jet", "top"] {
        let f = rep["bubbles_per_second"][probe].as_f64().unwrap();
        assert!(f.is_finite() && f >= 0.0, "{rep}");
    }
    for f in [
        "pressure_drop.csv",
        "diagnostics.csv",
        "probes.csv",
        "final_particles.csv",
        "particles.pvd",
        "averages.vti",
    ] {
        let (a, b) = (
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(killed.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs after the resume");
    }
    for k in [0, 10_000, 24_000] {
        let f = format!("vtk/particles_{k:09}.vtp");
        assert_eq!(
            std::fs::read(whole.join(&f)).unwrap(),
            std::fs::read(killed.join(&f)).unwrap()
        );
    }
    assert_eq!(whole_rows(&killed.join("pressure_drop.csv"), 2), 25_000);
    std::fs::remove_dir_all(&dir).ok();
}

/// Runs `args`, waits until `ck` has been (re)written `n` times, waits `ms` more and
/// kills the process (SIGKILL), asserting that it was still running.
fn kill_after_checkpoints(args: &[String], ck: &std::path::Path, n: usize, ms: u64) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fluidbed"))
        .args(args)
        .spawn()
        .unwrap();
    let mut last = std::fs::metadata(ck).and_then(|m| m.modified()).ok();
    let mut seen = 0;
    while seen < n {
        let t = std::fs::metadata(ck).and_then(|m| m.modified()).ok();
        if t.is_some() && t != last {
            seen += 1;
            last = t;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before the kill"
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    std::thread::sleep(std::time::Duration::from_millis(ms));
    child.kill().unwrap();
    child.wait().unwrap();
}

/// Every file of a folder, by name, with its bytes.
fn snapshot_of(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}

#[test]
fn a_checkpoint_of_another_run_or_a_damaged_one_is_refused_and_nothing_changes() {
    let dir = temp("mismatch");
    let (a, b) = (dir.join("a"), dir.join("b"));
    run_tiny(&dir, &a, &[]);
    run_tiny(&dir, &b, &["--drag", "ehkl", "--set", "time.t_end=0.03"]);
    // b with a's checkpoint: refused, b's files byte for byte as they were.
    std::fs::copy(a.join("checkpoint.bin"), b.join("checkpoint.bin")).unwrap();
    let before = snapshot_of(&b);
    let o = fluidbed(&["run", "--resume", b.to_str().unwrap(), "--t-end", "0.06"]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("another run") && err.contains("coupling.drag.model"),
        "{err}"
    );
    assert_eq!(
        snapshot_of(&b),
        before,
        "a refused resume changed the folder"
    );
    // A checkpoint whose CSV files were cut shorter than it recorded: refused too.
    let c = dir.join("c");
    run_tiny(&dir, &c, &[]);
    let dp = c.join("pressure_drop.csv");
    let text = std::fs::read_to_string(&dp).unwrap();
    let keep: Vec<&str> = text.lines().take(1000).collect();
    std::fs::write(&dp, keep.join("\n") + "\n").unwrap();
    let before = snapshot_of(&c);
    let o = fluidbed(&["run", "--resume", c.to_str().unwrap(), "--t-end", "0.06"]);
    assert!(
        !o.status.success() && stderr(&o).contains("pressure_drop.csv"),
        "{}",
        stderr(&o)
    );
    assert_eq!(snapshot_of(&c), before);
    // Single-bit flips anywhere in a's checkpoint are refused as damaged (or, in the
    // header, as another format), never resumed.
    let ck = std::fs::read(a.join("checkpoint.bin")).unwrap();
    for offset in [40, ck.len() / 3, ck.len() / 2, ck.len() - 9, ck.len() - 1] {
        let mut bad = ck.clone();
        bad[offset] ^= 0x10;
        std::fs::write(a.join("checkpoint.bin"), &bad).unwrap();
        let o = fluidbed(&["run", "--resume", a.to_str().unwrap(), "--t-end", "0.06"]);
        assert!(!o.status.success(), "a flip at byte {offset} resumed");
        let err = stderr(&o);
        assert!(err.contains("checkpoint.bin"), "{err}");
        assert_eq!(err.matches("error:").count(), 1, "printed once: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_folder_holding_any_run_file_is_not_overwritten_and_a_file_is_not_a_folder() {
    let dir = temp("holds");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("pressure_drop.csv"), "t_s,dp_pa\n0.000010,1\n").unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, tiny_scene()).unwrap();
    let o = fluidbed(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("already holds a run (pressure_drop.csv)"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("pressure_drop.csv")).unwrap(),
        "t_s,dp_pa\n0.000010,1\n"
    );
    // With --force only the run's files go; the user's file stays.
    run_tiny(&dir, &out, &["--force"]);
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    let o = fluidbed(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        scene.to_str().unwrap(),
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("is a file"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_run_killed_before_its_first_checkpoint_or_during_a_checkpoint_write_resumes_bit_for_bit() {
    let dir = temp("kill2");
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, tiny_scene()).unwrap();
    let beds = dir.join("beds");
    let sets = ["time.t_end=0.1", "output.checkpoint_every=0.02"];
    let args = |out: &std::path::Path| run_args(&scene, out, &beds, &sets);
    let whole = dir.join("whole");
    let whole_args = args(&whole);
    let o = fluidbed(&whole_args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    // Killed right after the t = 0 checkpoint, before any later one.
    let early = dir.join("early");
    kill_after_checkpoints(&args(&early), &early.join("checkpoint.bin"), 1, 5);
    // Killed while a checkpoint is being written (the test hook holds the write open
    // between the temporary file and the rename).
    let mid = dir.join("mid");
    let mut child = Command::new(env!("CARGO_BIN_EXE_fluidbed"))
        .args(args(&mid))
        .env("FLUIDBED_TEST_CHECKPOINT_PAUSE_MS", "400")
        .spawn()
        .unwrap();
    let tmp = mid.join("checkpoint.tmp");
    let mut seen = 0;
    while seen < 2 {
        if tmp.exists() {
            seen += 1;
            while tmp.exists() && seen < 2 {
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before the kill"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    std::thread::sleep(std::time::Duration::from_millis(100));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(tmp.exists(), "killed in the middle of a checkpoint write");
    for killed in [&early, &mid] {
        let o = fluidbed(&["run", "--resume", killed.to_str().unwrap(), "--quiet"]);
        assert!(o.status.success(), "{}", stderr(&o));
        for f in [
            "pressure_drop.csv",
            "diagnostics.csv",
            "final_particles.csv",
        ] {
            assert!(
                std::fs::read(whole.join(f)).unwrap() == std::fs::read(killed.join(f)).unwrap(),
                "{f} differs after the resume of {}",
                killed.display()
            );
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The tiny scene with its jet on a `steps` schedule: 48 m/s, then 30 m/s from 0.02 s.
fn scheduled_tiny_scene() -> String {
    let s = tiny_scene().replace(
        "velocity = 48.0",
        "velocity = { interpolation = \"steps\", points = [{ t = 0.0, v = 48.0 }, { t = 0.02, v = 30.0 }] }",
    );
    assert!(s.contains("interpolation"), "the tiny scene has its jet");
    s
}

#[test]
fn a_scheduled_run_stopped_and_resumed_is_the_run_never_stopped() {
    let dir = temp("schedule-resume");
    let scene = dir.join("scheduled.toml");
    std::fs::write(&scene, scheduled_tiny_scene()).unwrap();
    let beds = dir.join("beds");
    let run = |out: &std::path::Path, t_end: &str| {
        let o = fluidbed(&[
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--beds",
            beds.to_str().unwrap(),
            "--t-end",
            t_end,
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    let (whole, parts) = (dir.join("whole"), dir.join("parts"));
    run(&whole, "0.03");
    // Stopped before the schedule's change, resumed across it.
    run(&parts, "0.015");
    let o = fluidbed(&[
        "run",
        "--resume",
        parts.to_str().unwrap(),
        "--t-end",
        "0.03",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "pressure_drop.csv",
        "diagnostics.csv",
        "final_particles.csv",
    ] {
        let (a, b) = (
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(parts.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs after the resume");
    }
    let dp = std::fs::read_to_string(whole.join("pressure_drop.csv")).unwrap();
    assert_eq!(
        dp.lines().count(),
        1 + 3000,
        "one row per fluid step to 0.03 s"
    );
    let scene_out = std::fs::read_to_string(whole.join("scene.toml")).unwrap();
    assert!(
        scene_out.contains("interpolation = \"steps\"") && scene_out.contains("format = 1"),
        "{scene_out}"
    );
}
