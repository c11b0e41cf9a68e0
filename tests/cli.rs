//! The `fluidbed` binary, run as a user would.

use std::process::Command;

fn fluidbed(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fluidbed"))
        .args(args)
        .output()
        .expect("the fluidbed binary runs")
}

#[test]
fn drag_writes_the_documented_csv() {
    let dir = std::env::temp_dir().join(format!("fluidbed-cli-drag-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("drag.csv");
    let o = fluidbed(&[
        "drag",
        "--models",
        "gidaspow,gidaspow-blend,di-felice,ehkl",
        "--eps-g",
        "0.4:1.0:0.005",
        "--slip",
        "0.5,1,2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("model,eps_g,slip,re_p,beta,force"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4 * 121 * 3);
    for r in &rows {
        assert_eq!(r.len(), 6);
        for v in &r[1..] {
            let x: f64 = v.parse().unwrap();
            assert!(x.is_finite() && x >= 0.0);
        }
    }
    // eq. 8 by hand at eps_g = 0.4, 1 m/s, Gidaspow (Ergun): beta = 150*0.36*1.8e-5/
    // (0.16*1.6e-5) + 1.75*0.6*1.205/(0.4*0.004) = 379.6875 + 790.78125 = 1170.46875,
    // force = pi/6 * 0.004^3 * 1170.46875 / 0.6 * 1 = 6.53713e-5 N.
    let r = rows
        .iter()
        .find(|r| r[0] == "gidaspow" && r[1] == "0.4" && r[2] == "1")
        .unwrap();
    let beta: f64 = r[4].parse().unwrap();
    let force: f64 = r[5].parse().unwrap();
    assert!((beta - 1170.46875).abs() < 1e-9);
    assert!((force - 6.53713e-5).abs() < 1e-9);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unknown_model_fails_and_lists_valid_names() {
    let o = fluidbed(&["drag", "--models", "gidaspow,stokes"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("stokes") && err.contains("gidaspow-blend") && err.contains("tenneti"));
}

#[test]
fn out_of_range_porosity_names_the_option() {
    let o = fluidbed(&["drag", "--eps-g", "0.5,1.2"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--eps-g") && err.contains("1.2") && err.contains("(0, 1]"));
}

/// A tiny scene: 300 of the seed's particles in a 6 cm bed, a jet, 0.05 s.
fn tiny_scene() -> String {
    let o = fluidbed(&["scene"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    text.replace("width = 0.15", "width = 0.06")
        .replace("height = 0.9", "height = 0.3")
        .replace("nx = 15", "nx = 6")
        .replace("ny = 45", "ny = 15")
        .replace("nx = 30", "nx = 12")
        .replace("ny = 80", "ny = 25")
        .replace("x_min = 0.07", "x_min = 0.025")
        .replace("x_max = 0.08", "x_max = 0.035")
        .replace("t_end = 3.0", "t_end = 0.05")
        .replace("t_startup = 0.4", "t_startup = 0.01")
        .replace("t_min = 0.2", "t_min = 0.15")
}

#[test]
fn run_writes_every_output_and_report_reads_it() {
    let dir = std::env::temp_dir().join(format!("fluidbed-cli-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, tiny_scene()).unwrap();
    let out = dir.join("out");
    let beds = dir.join("beds");
    let args = [
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--beds",
        beds.to_str().unwrap(),
    ];
    let o = fluidbed(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["dp_mean_pa"].as_f64().unwrap().is_finite());
    assert!((summary["t_end"].as_f64().unwrap() - 0.05).abs() < 1e-9);
    let dp = std::fs::read_to_string(out.join("pressure_drop.csv")).unwrap();
    let rows: Vec<&str> = dp.lines().collect();
    assert_eq!(rows[0], "t,dp");
    assert_eq!(rows.len(), 1 + 5000);
    for r in &rows[1..] {
        let v: Vec<f64> = r.split(',').map(|x| x.parse().unwrap()).collect();
        assert!(v.len() == 2 && v[1].is_finite());
    }
    let diag = std::fs::read_to_string(out.join("diagnostics.csv")).unwrap();
    assert!(diag.starts_with("t,dp,bed_height,kinetic_energy,mass_residual\n"));
    assert_eq!(diag.lines().count(), 1 + 50);
    let finals = std::fs::read_to_string(out.join("final_particles.csv")).unwrap();
    assert_eq!(finals.lines().count(), 1 + 300);
    // ParaView: snapshots at t = 0 and 0.05 s, each array parsed whole (vtkio reads
    // the same files back in bed-sim's tests/vtk.rs); the collections list them.
    for k in [0, 5000] {
        let vtp = out.join(format!("vtk/particles_{k:09}.vtp"));
        let get = |name| fluidbed::sim::vtk::read_array(&vtp, name).unwrap();
        assert_eq!(get("Points").len(), 3 * 300);
        assert_eq!(get("velocity").len(), 3 * 300);
        assert_eq!(get("angular_velocity").len(), 3 * 300);
        for name in ["radius", "id", "initial_height"] {
            assert_eq!(get(name).len(), 300, "{name}");
        }
        let vti = out.join(format!("vtk/gas_{k:09}.vti"));
        let get = |name| fluidbed::sim::vtk::read_array(&vti, name).unwrap();
        assert_eq!(get("eps_g").len(), 6 * 15);
        assert_eq!(get("p").len(), 6 * 15);
        assert_eq!(get("u_g").len(), 3 * 6 * 15);
    }
    for pvd in ["particles.pvd", "gas.pvd"] {
        let text = std::fs::read_to_string(out.join(pvd)).unwrap();
        assert_eq!(text.matches("<DataSet ").count(), 2, "{text}");
    }
    assert!(out.join("checkpoint.bin").exists());
    // The prepared bed was saved and is reused by the next run.
    assert_eq!(std::fs::read_dir(&beds).unwrap().count(), 1);
    // A folder holding a run is not overwritten without --force.
    let o = fluidbed(&args);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    let r = fluidbed(&["report", out.to_str().unwrap(), "--t-startup", "0.01"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let rep: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(rep["rows"].as_u64(), Some(5000));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("mean dp") && md.contains("gidaspow"), "{md}");
    for png in [
        "pressure_drop",
        "spectrum",
        "bed_height",
        "snapshot_0",
        "snapshot_1",
    ] {
        let bytes = std::fs::read(out.join(format!("report/{png}.png"))).unwrap();
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 1000);
        assert!(md.contains(&format!("report/{png}.png")));
    }
    // A checkpoint of another format version is refused by name, not misread.
    let ck = out.join("checkpoint.bin");
    let mut bytes = std::fs::read(&ck).unwrap();
    let magic = b"fluidbed-checkpoint";
    assert_eq!(&bytes[1..1 + magic.len()], magic);
    bytes[1 + magic.len()] = 1;
    std::fs::write(&ck, bytes).unwrap();
    let o = fluidbed(&["run", "--resume", out.to_str().unwrap(), "--t-end", "0.06"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("v1, this build reads fluidbed-checkpoint v2"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bad_scene_names_the_key() {
    let dir = std::env::temp_dir().join(format!("fluidbed-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("bad.toml");
    std::fs::write(
        &scene,
        tiny_scene().replace("diameter = 0.004", "diameter = 0.03"),
    )
    .unwrap();
    let o = fluidbed(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("particles.") && err.contains("0.03"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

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

#[test]
fn a_killed_run_resumes_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("fluidbed-cli-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("tiny.toml");
    let text = tiny_scene()
        .replace("t_end = 0.05", "t_end = 0.25")
        .replace("checkpoint_every = 0.1", "checkpoint_every = 0.01")
        .replace("vtk_every = 0.05", "vtk_every = 0.02");
    std::fs::write(&scene, text).unwrap();
    let beds = dir.join("beds");
    let args = |out: &std::path::Path| -> Vec<String> {
        let (scene, out, beds) = (scene.to_str(), out.to_str(), beds.to_str());
        [
            "run",
            scene.unwrap(),
            "--out",
            out.unwrap(),
            "--beds",
            beds.unwrap(),
            "--quiet",
        ]
        .map(String::from)
        .to_vec()
    };
    let whole = dir.join("whole");
    let o = Command::new(env!("CARGO_BIN_EXE_fluidbed"))
        .args(args(&whole))
        .output()
        .unwrap();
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
    whole_rows(&killed.join("diagnostics.csv"), 5);
    assert!(rows_at_kill < 25_000);
    let resume = ["run", "--resume", killed.to_str().unwrap(), "--quiet"].map(String::from);
    kill_after_checkpoints(&resume, &ck, 3, 61);
    let rows_at_second_kill = whole_rows(&killed.join("pressure_drop.csv"), 2);
    whole_rows(&killed.join("diagnostics.csv"), 5);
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
    for f in [
        "pressure_drop.csv",
        "diagnostics.csv",
        "final_particles.csv",
        "particles.pvd",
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
