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
