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
    assert_eq!(
        lines.next(),
        Some("model,eps_g,slip_m_s,re_p,beta_kg_m3_s,force_n")
    );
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

/// A tiny scene (tests/data/tiny.toml): 300 of the seed's particles in a 6 cm bed, a
/// jet, 0.05 s.
fn tiny_scene() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tiny.toml"))
        .expect("the test scene")
}

/// A fresh temporary folder for one test.
fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fluidbed-cli-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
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
    // The ledger: 300 particles x 5000 fluid steps x the DEM sub-steps; the phases'
    // shares of the wall time add up to at most 1; the limits' measures are finite.
    let ledger = &summary["ledger"];
    let substeps = summary["dem_substeps"].as_u64().unwrap();
    assert_eq!(
        ledger["particle_steps"].as_u64(),
        Some(300 * 5000 * substeps)
    );
    let share = |k: &str| ledger["wall"][k].as_f64().unwrap();
    let shares = share("share_dem") + share("share_coupling") + share("share_gas");
    assert!(share("share_dem") > 0.0 && shares <= 1.0 + 1e-9, "{ledger}");
    assert!(share("particle_steps_per_second") > 0.0, "{ledger}");
    let t_c_over_dt = ledger["t_c_over_dt_dem"].as_f64().unwrap();
    assert!(t_c_over_dt >= 20.0 * (1.0 - 1e-12), "{ledger}");
    let overlap = ledger["overlap_max_over_d"].as_f64().unwrap();
    let p99 = ledger["overlap_p99_over_d"].as_f64().unwrap();
    assert!(overlap > 0.0 && p99 > 0.0 && p99 <= overlap, "{ledger}");
    assert_eq!(ledger["overlap_rows_sampled"].as_u64(), Some(50));
    for k in [
        "gas_courant_max",
        "particle_courant_max",
        "fluid_dt_over_tau_p_max",
        "porosity_floor_fraction_max",
    ] {
        let v = ledger[k].as_f64().unwrap();
        assert!(v.is_finite() && v >= 0.0, "{k}: {ledger}");
    }
    assert!(ledger["gas_courant_max"].as_f64().unwrap() > 0.0);
    assert_eq!(ledger["active"]["drag_model"]["model"], "gidaspow");
    assert_eq!(ledger["active"]["dimension"], "planar");
    let outputs = ledger["active"]["outputs"].as_array().unwrap();
    for f in ["pressure_drop.csv", "averages.vti", "summary.json"] {
        assert!(outputs.iter().any(|o| o == f), "{f}: {ledger}");
    }
    assert!(!outputs.iter().any(|o| o == "probes.csv"), "{ledger}");
    let dp = std::fs::read_to_string(out.join("pressure_drop.csv")).unwrap();
    let rows: Vec<&str> = dp.lines().collect();
    assert_eq!(rows[0], "t_s,dp_pa");
    assert_eq!(rows.len(), 1 + 5000);
    for r in &rows[1..] {
        let v: Vec<f64> = r.split(',').map(|x| x.parse().unwrap()).collect();
        assert!(v.len() == 2 && v[1].is_finite());
    }
    let diag = std::fs::read_to_string(out.join("diagnostics.csv")).unwrap();
    assert!(diag.starts_with(
        "t_s,dp_pa,bed_height_m,kinetic_energy_j,mass_residual,particles_outside_grid\n"
    ));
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
    // The time-averaged fields over 0.01-0.05 s: a porosity in (0, 1] everywhere, the
    // jet's cells the fastest gas, and particle velocities where particles were.
    let avg = out.join("averages.vti");
    let get = |name| fluidbed::sim::vtk::read_array(&avg, name).unwrap();
    let (eps, u_g, u_p, n_p) = (
        get("eps_g"),
        get("u_g"),
        get("u_p"),
        get("particle_samples"),
    );
    assert_eq!(
        (eps.len(), u_g.len(), u_p.len(), n_p.len()),
        (90, 270, 270, 90)
    );
    assert!(eps.iter().all(|&e| e > 0.0 && e <= 1.0), "{eps:?}");
    // 401 samples (every 10 steps from step 1000 at 0.01 s to 5000) of 300 particles.
    assert_eq!(n_p.iter().sum::<f64>(), 401.0 * 300.0);
    let fastest = (0..90).max_by(|&a, &b| u_g[3 * a + 1].total_cmp(&u_g[3 * b + 1]));
    // The inlet (x 0.025-0.035 m) covers the bottom faces centred at 0.025 and 0.035 m:
    // the two columns 2 and 3 carry the jet, equally fast to a fraction of a per cent.
    assert!(
        matches!(fastest.map(|c| c % 6), Some(2 | 3)),
        "the fastest mean gas is in column {:?}, not one of the jet's (2, 3)",
        fastest.map(|c| c % 6)
    );
    for c in 0..90 {
        assert_eq!(u_p[3 * c].is_nan(), n_p[c] == 0.0, "cell {c}");
    }
    assert!(out.join("checkpoint.bin").exists());
    // The prepared bed was saved, with its DEM state, and is reused by the next run.
    let mut saved: Vec<_> = std::fs::read_dir(&beds)
        .unwrap()
        .map(|e| e.unwrap().path().extension().unwrap().to_owned())
        .collect();
    saved.sort();
    assert_eq!(saved, ["csv", "state"]);
    // A folder holding a run is not overwritten without --force.
    let o = fluidbed(&args);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    // The report uses the run's own statistics window (time.t_startup = 0.01 s).
    let r = fluidbed(&["report", out.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let rep: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(rep["rows"].as_u64(), Some(5000));
    assert_eq!(
        rep["ledger"], summary["ledger"],
        "report prints the run's ledger"
    );
    assert_eq!(rep["t_startup"].as_f64(), Some(0.01));
    assert!(rep["frequency_resolution_hz"].as_f64().unwrap() > 40.0);
    assert!(
        rep["frequency_note"].as_str().unwrap().contains("periods")
            || rep["frequency_hz"].is_null()
    );
    assert!(
        summary["bed_source"]
            .as_str()
            .unwrap()
            .starts_with("prepared "),
        "{summary}"
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("mean dp") && md.contains("gidaspow"), "{md}");
    for png in [
        "pressure_drop",
        "spectrum",
        "bed_height",
        "snapshot_0",
        "snapshot_1",
        "averages",
    ] {
        let bytes = std::fs::read(out.join(format!("report/{png}.png"))).unwrap();
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 1000);
        assert!(md.contains(&format!("report/{png}.png")));
    }
    assert!(
        out.join("report/gas_0.png").exists(),
        "a porosity and gas velocity picture"
    );
    // Several runs compared in one table and plot.
    let cmp = dir.join("cmp");
    let r = fluidbed(&[
        "report",
        out.to_str().unwrap(),
        out.to_str().unwrap(),
        "--compare",
        cmp.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let md = std::fs::read_to_string(cmp.join("compare.md")).unwrap();
    assert_eq!(md.matches("(gidaspow)").count(), 2, "{md}");
    for png in ["compare_dp.png", "compare_spectrum.png"] {
        assert!(
            std::fs::read(cmp.join(png))
                .unwrap()
                .starts_with(b"\x89PNG")
        );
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
        err.contains("v1, this build reads fluidbed-checkpoint v8"),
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
    // With two gas probes, whose log must resume too.
    let probes = "\n[[output.probes]]\nname = \"jet\"\nx = 0.03\ny = 0.05\n\n[[output.probes]]\nname = \"top\"\nx = 0.03\ny = 0.28\n";
    std::fs::write(&scene, tiny_scene() + probes).unwrap();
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
            "--set",
            "time.t_end=0.25",
            "--set",
            "output.checkpoint_every=0.01",
            "--set",
            "output.vtk_every=0.02",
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

/// Runs the tiny scene into `out` with extra arguments; asserts it succeeded.
fn run_tiny(dir: &std::path::Path, out: &std::path::Path, extra: &[&str]) {
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, tiny_scene()).unwrap();
    let beds = dir.join("beds");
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
    let o = fluidbed(&args);
    assert!(o.status.success(), "{}", stderr(&o));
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
fn bad_input_is_refused_with_the_key_and_never_panics() {
    let dir = temp("badin");
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, tiny_scene()).unwrap();
    let out = dir.join("out");
    let s = scene.to_str().unwrap();
    let o_ = out.to_str().unwrap();
    let refused = |args: &[&str], want: &[&str]| {
        let o = fluidbed(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        for w in want {
            assert!(err.contains(w), "{args:?}: '{w}' not in {err}");
        }
        assert!(!out.join("checkpoint.bin").exists(), "{args:?} wrote a run");
    };
    refused(
        &[
            "run",
            s,
            "--out",
            o_,
            "--set",
            "dem.steps_per_collision=inf",
        ],
        &["dem.steps_per_collision", "inf"],
    );
    refused(
        &[
            "run",
            s,
            "--out",
            o_,
            "--set",
            "dem.steps_per_collision=1e30",
        ],
        &["dem.steps_per_collision", "1000"],
    );
    refused(&["run", s, "--out", o_, "--t-end", "inf"], &["time.t_end"]);
    refused(
        &["run", s, "--out", o_, "--set", "time.fluid_dt=1e-20"],
        &["time.fluid_dt"],
    );
    refused(
        &["run", s, "--out", o_, "--threads", "1000"],
        &["--threads", "1000"],
    );
    // The seed's bed with a stiff spring: days of preparation and run, refused before
    // they start (the tiny bed's few hours are announced by the estimate instead).
    refused(
        &["run", "--out", o_, "--kn", "1e12"],
        &["wall time", "--force"],
    );
    refused(
        &["run", s, "--out", o_, "--set", "output.vtk_every=1e-9"],
        &["output.vtk_every"],
    );
    refused(
        &["run", s, "--out", o_, "--set", "gas.viscosity=inf"],
        &["gas.viscosity", "inf"],
    );
    refused(
        &["run", s, "--out", o_, "--set", "particles.nx=4294967296"],
        &["particles.nx", "4294967296"],
    );
    refused(
        &["run", s, "--out", o_, "--set", "nonsense.key=1"],
        &["nonsense.key", "contact.k_n"],
    );
    refused(
        &["run", s, "--out", o_, "--t-end", "0.005"],
        &["time.t_end", "t_startup", "--t-startup"],
    );
    refused(
        &["run", s, "--out", o_, "--set", "inlets.0.velocity=1e300"],
        &["inlets.velocity"],
    );
    // Two overlapping inlets.
    let two = tiny_scene() + "\n[[inlets]]\nx_min = 0.02\nx_max = 0.04\nvelocity = 10.0\n";
    let p2 = dir.join("two.toml");
    std::fs::write(&p2, two).unwrap();
    refused(
        &["run", p2.to_str().unwrap(), "--out", o_],
        &["inlets", "share"],
    );
    // A bed file with a header and no rows.
    let empty = dir.join("empty.csv");
    std::fs::write(
        &empty,
        "id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,radius_m\n",
    )
    .unwrap();
    refused(
        &["run", s, "--out", o_, "--bed", empty.to_str().unwrap()],
        &["no particles"],
    );
    // A 10 MB line is not echoed back whole.
    let long = dir.join("long.toml");
    std::fs::write(
        &long,
        format!(
            "{}\n[bed]\nwidth = {}\n",
            tiny_scene(),
            "9".repeat(10_000_000)
        ),
    )
    .unwrap();
    let o = fluidbed(&["run", long.to_str().unwrap(), "--out", o_]);
    assert!(
        !o.status.success() && o.stderr.len() < 5000,
        "{} bytes of error",
        o.stderr.len()
    );
    // Options a command does not use are errors, not silently ignored.
    for opt in [
        ["--bed", "x.csv"],
        ["--drag", "ehkl"],
        ["--t-end", "1"],
        ["--porosity", "centre-count"],
    ] {
        let o = fluidbed(&["prepare", s, opt[0], opt[1]]);
        assert_eq!(o.status.code(), Some(2), "prepare {opt:?}: {}", stderr(&o));
    }
    // A drag table of 40e9 rows is refused at once.
    let o = fluidbed(&[
        "drag",
        "--models",
        "gidaspow,ehkl,di-felice,ergun,wen-yu,beetstra,tenneti,gidaspow-blend",
        "--eps-g",
        "0.4:1.0:0.000012",
        "--slip",
        "0:10:0.0001",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("rows"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn report_refuses_nan_rows_and_a_window_outside_the_run() {
    let dir = temp("report-bad");
    std::fs::write(
        dir.join("pressure_drop.csv"),
        "t_s,dp_pa\n0.00001,1\n0.00002,NaN\n0.00003,2\n",
    )
    .unwrap();
    let d = dir.to_str().unwrap();
    let o = fluidbed(&["report", d]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("line 3"), "{}", stderr(&o));
    let rows: String = (1..=2000)
        .map(|k| format!("{:.6},{}\n", k as f64 * 1e-5, 1000.0))
        .collect();
    std::fs::write(dir.join("pressure_drop.csv"), format!("t_s,dp_pa\n{rows}")).unwrap();
    for t in ["NaN", "5", "-1"] {
        let o = fluidbed(&["report", d, &format!("--t-startup={t}")]);
        assert_eq!(o.status.code(), Some(1), "{t}");
        assert!(stderr(&o).contains("--t-startup"), "{}", stderr(&o));
    }
    // A flat series has no dominant frequency.
    let o = fluidbed(&["report", d, "--t-startup", "0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rep: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(rep["frequency_hz"].is_null(), "{rep}");
    assert!(
        rep["frequency_note"].as_str().unwrap().contains("flat"),
        "{rep}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn report_t_end_cuts_the_window_and_refuses_one_before_its_start() {
    let dir = temp("report-t-end");
    // 0.02 s of a 100 Hz sine around 1000 Pa, one row per 1e-5 s.
    let rows: String = (1..=2000)
        .map(|k| {
            let t = k as f64 * 1e-5;
            format!(
                "{t:.6},{}\n",
                1000.0 + 10.0 * (2.0 * std::f64::consts::PI * 100.0 * t).sin()
            )
        })
        .collect();
    std::fs::write(dir.join("pressure_drop.csv"), format!("t_s,dp_pa\n{rows}")).unwrap();
    let d = dir.to_str().unwrap();
    let whole = fluidbed(&["report", d, "--t-startup", "0"]);
    assert!(whole.status.success(), "{}", stderr(&whole));
    let whole: serde_json::Value = serde_json::from_slice(&whole.stdout).unwrap();
    let cut = fluidbed(&["report", d, "--t-startup", "0", "--t-end", "0.01"]);
    assert!(cut.status.success(), "{}", stderr(&cut));
    let cut: serde_json::Value = serde_json::from_slice(&cut.stdout).unwrap();
    assert_eq!(whole["rows"], 2000, "{whole}");
    assert_eq!(cut["rows"], 1000, "{cut}");
    assert!(cut["t_end"].as_f64().unwrap() <= 0.01, "{cut}");
    for t in ["0", "-1", "NaN"] {
        let o = fluidbed(&["report", d, "--t-startup", "0", &format!("--t-end={t}")]);
        assert_eq!(o.status.code(), Some(1), "{t}");
        assert!(stderr(&o).contains("--t-end"), "{}", stderr(&o));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_run_killed_before_its_first_checkpoint_or_during_a_checkpoint_write_resumes_bit_for_bit() {
    let dir = temp("kill2");
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, tiny_scene()).unwrap();
    let beds = dir.join("beds");
    let args = |out: &std::path::Path| -> Vec<String> {
        [
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--beds",
            beds.to_str().unwrap(),
            "--quiet",
            "--set",
            "time.t_end=0.1",
            "--set",
            "output.checkpoint_every=0.02",
        ]
        .map(String::from)
        .to_vec()
    };
    let whole = dir.join("whole");
    let o = Command::new(env!("CARGO_BIN_EXE_fluidbed"))
        .args(args(&whole))
        .output()
        .unwrap();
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

/// The arguments of `fluidbed defluidize SCENE` with the plan's five options and
/// `extra`, beds in `dir/beds`, output in `dir/out`, quiet.
fn defluidize_args(
    scene: &str,
    dir: &std::path::Path,
    plan: [(&str, &str); 5],
    extra: &[&str],
) -> Vec<String> {
    let (beds, out) = (dir.join("beds"), dir.join("out"));
    let mut args = vec!["defluidize".to_string(), scene.to_string(), "--beds".into()];
    args.push(beds.to_str().unwrap().into());
    for (k, v) in plan {
        args.extend([k.to_string(), v.to_string()]);
    }
    args.extend(extra.iter().map(|a| a.to_string()));
    args.extend([
        "--out".into(),
        out.to_str().unwrap().into(),
        "--quiet".into(),
    ]);
    args
}

/// Runs `fluidbed` with `args`, which must succeed, and returns its JSON line.
fn defluidize_json(args: &[String]) -> serde_json::Value {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = fluidbed(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap()
}

/// The seed's study in small (#17): 300 of its beads on a uniform distributor, 11 steps
/// of 0.6 s from 3.0 down to 0.5 m/s (6.6 s of bed time at the `fast` settings, about
/// 15 s of wall time): u_mf where Ergun's packed branch meets the plateau lies within
/// 15 % of Ergun's equation for the prepared bed's porosity. (On 10 x 20 mm cells the
/// 75 mm bed is under four cells deep and its surface row, half empty, drags less than
/// the bulk: u_mf then reads 15 % higher.)
#[test]
fn a_small_bed_defluidizes_near_ergun_s_u_mf() {
    let dir = temp("defluidize-small");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/defluid_small.toml");
    let json = defluidize_json(&defluidize_args(
        scene,
        &dir,
        [
            ("--from", "3.0"),
            ("--to", "0.5"),
            ("--steps", "11"),
            ("--hold", "0.6"),
            ("--settle", "0.2"),
        ],
        &[],
    ));
    let eps = json["porosity"].as_f64().unwrap();
    assert!(eps > 0.38 && eps < 0.5, "{json}");
    let ergun = json["u_mf_ergun_m_s"].as_f64().unwrap();
    let u_mf = json["u_mf_m_s"].as_f64().unwrap_or(f64::NAN);
    let std = json["u_mf_std_m_s"].as_f64().unwrap_or(f64::NAN);
    assert!(
        (u_mf / ergun - 1.0).abs() < 0.15 && std > 0.0 && std < 0.1 * u_mf,
        "u_mf {u_mf} +- {std} m/s against Ergun's {ergun} m/s: {json}"
    );
    // The seed's Fig. 6: the porosity field of the step nearest u_mf (0.25 m/s apart),
    // averaged over its gas snapshots after the settling time (every 0.05 s: 8).
    let step = json["porosity_at_u_mf_step_m_s"].as_f64().unwrap();
    assert!((step - u_mf).abs() <= 0.125 + 1e-9, "{json}");
    assert_eq!(json["porosity_at_u_mf_snapshots"], 8, "{json}");
    let png = json["porosity_at_u_mf_png"].as_str().unwrap();
    assert!(std::fs::metadata(png).unwrap().len() > 1000, "{png}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn defluidize_writes_one_row_per_step_and_a_plot_and_report_repeats_it() {
    let dir = temp("defluidize");
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, tiny_scene()).unwrap();
    let out = dir.join("out");
    let args = defluidize_args(
        scene.to_str().unwrap(),
        &dir,
        [
            ("--from", "3.2"),
            ("--to", "1.2"),
            ("--steps", "3"),
            ("--hold", "0.004"),
            ("--settle", "0.001"),
        ],
        &["--set", "output.diagnostics_every=10"],
    );
    let json = defluidize_json(&args);
    assert_eq!(json["steps"], 3);
    // Three points are too few for two lines and their uncertainty: no number.
    assert!(json["u_mf_m_s"].is_null());
    assert!(
        json["u_mf_note"].as_str().unwrap().contains("at least 5"),
        "{json}"
    );
    assert_eq!(json["u_mf_seed_table_4_m_s"]["gidaspow"], 1.7);
    // The drag laws' u_mf for the packed bed's porosity, when the bed has a bulk.
    match json["porosity"].as_f64() {
        Some(eps) => {
            assert!(eps > 0.3 && eps < 0.6, "{eps}");
            let ergun = json["u_mf_ergun_m_s"].as_f64().unwrap();
            assert!(ergun > 0.5 && ergun < 5.0, "{ergun}");
        }
        None => assert!(json["u_mf_ergun_m_s"].is_null()),
    }
    let csv = std::fs::read_to_string(out.join("defluidization.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "u_superficial_m_s,dp_mean_pa,dp_std_pa,bed_height_m"
    );
    assert_eq!(lines.len(), 4, "{csv}");
    let u: Vec<f64> = lines[1..]
        .iter()
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    for (got, want) in u.iter().zip([3.2, 2.2, 1.2]) {
        assert!((got - want).abs() < 1e-12, "{u:?}");
    }
    for l in &lines[1..] {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert!(v.iter().all(|x| x.is_finite()) && v[3] > 0.0, "{l}");
    }
    assert!(out.join("defluidization.png").exists());
    // The run's scene steps the jet: 3.2 m/s superficial over the 6 cm bed through one
    // 10 mm face is 19.2 m/s, written as the superficial schedule.
    let s = std::fs::read_to_string(out.join("scene.toml")).unwrap();
    assert!(
        s.contains("superficial") && s.contains("interpolation = \"steps\""),
        "{s}"
    );
    // The report of the folder writes the same curve again.
    std::fs::remove_file(out.join("defluidization.csv")).unwrap();
    let o = fluidbed(&["report", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(out.join("defluidization.csv")).unwrap(),
        csv
    );
    // Bad options are refused by name before anything runs.
    for (opt, val, key) in [
        ("--to", "4", "--from"),
        ("--steps", "1", "--steps"),
        ("--settle", "0.004", "--hold"),
        ("--to", "0", "--to"),
    ] {
        let mut bad: Vec<&str> = args.iter().map(String::as_str).collect();
        let i = bad.iter().position(|a| *a == opt).unwrap();
        bad[i + 1] = val;
        let o = fluidbed(&bad);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(key), "{opt} {val}: {}", stderr(&o));
    }
}
