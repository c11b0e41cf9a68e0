//! `fluidbed run` and `report` on a scene without gas (`gas.enabled = false`).

mod support;

use support::{fluidbed, run_file, stderr, temp, tiny_scene};

#[test]
fn a_scene_without_gas_runs_and_report_says_why_it_has_no_pressure_drop() {
    let dir = temp("gas-free");
    let beds = dir.join("beds");
    let short = ["--t-end", "0.002", "--t-startup", "0"];
    // The tiny scene's jet cannot blow without gas: refused, naming the key.
    let with_inlet = dir.join("jet.toml");
    std::fs::write(&with_inlet, tiny_scene()).unwrap();
    let mut extra = short.to_vec();
    extra.extend(["--set", "gas.enabled=false"]);
    let o = run_file(&with_inlet, &dir.join("refused"), &beds, &extra);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("inlets") && e.contains("gas.enabled = false"),
        "{e}"
    );
    // Without its inlet it runs, the DEM alone.
    let text = tiny_scene()
        .replace(
            "[[inlets]]\nx_min = 0.025\nx_max = 0.035\nvelocity = 48.0\n",
            "",
        )
        .replace("[gas]\n", "[gas]\nenabled = false\n");
    assert!(!text.contains("[[inlets]]"), "{text}");
    let scene = dir.join("dem_only.toml");
    std::fs::write(&scene, text).unwrap();
    let out = dir.join("dem");
    let o = run_file(&scene, &out, &beds, &short);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("final_particles.csv").exists());
    assert!(!out.join("pressure_drop.csv").exists());
    let o = fluidbed(&["report", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("without gas") && e.contains("DIR"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
