//! The `fluidbed` binary, run as a user would: the drag table, a run and its report,
//! and bad input refused with the key.

mod support;

use support::{fluidbed, stderr, temp, tiny_scene};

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
    // The window's two halves meet in its middle and hold the window's own rows.
    let halves = rep["window_halves"].as_array().expect("two halves");
    let at = |h: usize, k: &str| halves[h][k].as_f64().unwrap();
    assert_eq!(halves.len(), 2);
    assert_eq!(at(0, "t_from"), 0.01);
    assert_eq!(at(0, "t_to"), at(1, "t_from"));
    assert_eq!(at(1, "t_to"), rep["t_end"].as_f64().unwrap());
    let mean_of_halves = 0.5 * (at(0, "dp_mean_pa") + at(1, "dp_mean_pa"));
    let mean = rep["dp_mean_pa"].as_f64().unwrap();
    assert!(
        (mean_of_halves - mean).abs() < 1e-3 * mean.abs(),
        "{halves:?}"
    );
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
