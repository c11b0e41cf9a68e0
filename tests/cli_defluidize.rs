//! The `fluidbed defluidize` command, run as a user would.

mod support;

use support::{fluidbed, stderr, temp, tiny_scene};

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
