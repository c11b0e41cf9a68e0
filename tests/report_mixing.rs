//! `fluidbed report` on a tiny run: Lacey's mixing index per particle snapshot
//! (report/mixing.csv, mixing.png) and the particle pictures at chosen times, coloured
//! by initial height and by speed.

mod support;

use fluidbed::sim::vtk::{read_array, read_pvd};
use support::{fluidbed, is_png, run_tiny, stderr, temp};

/// The rows of `report/mixing.csv` under its header, as numbers.
fn mixing_rows(out: &std::path::Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(out.join("report/mixing.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,lacey_index,lower_fraction,particles_per_cell,cells_used,particles_left_out")
    );
    lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn report_writes_the_mixing_index_of_every_snapshot_and_pictures_at_chosen_times() {
    let dir = temp("mixing");
    let out = dir.join("run");
    // Snapshots every 0.01 s of the 0.05 s run: six, at 0, 0.01, ..., 0.05 s.
    run_tiny(&dir, &out, &["--set", "output.vtk_every=0.01"]);
    let entries = read_pvd(&out.join("particles.pvd")).unwrap();
    assert_eq!(entries.len(), 6);

    // Each snapshot carries every particle's initial height by its id: at t = 0 the
    // packed bed's centres, and the same id has the same one at the end.
    let (first, last) = (out.join(&entries[0].1), out.join(&entries[5].1));
    let (pts0, h0_first, id_first) = (
        read_array(&first, "Points").unwrap(),
        read_array(&first, "initial_height").unwrap(),
        read_array(&first, "id").unwrap(),
    );
    for (i, h) in h0_first.iter().enumerate() {
        assert_eq!(*h, pts0[3 * i + 1], "particle {i}");
    }
    let (h0_last, id_last) = (
        read_array(&last, "initial_height").unwrap(),
        read_array(&last, "id").unwrap(),
    );
    let by_id = |ids: &[f64], h: &[f64]| {
        let mut v: Vec<(u64, u64)> = ids
            .iter()
            .zip(h)
            .map(|(i, h)| (*i as u64, h.to_bits()))
            .collect();
        v.sort_unstable();
        v
    };
    assert_eq!(by_id(&id_first, &h0_first), by_id(&id_last, &h0_last));

    let o = fluidbed(&[
        "report",
        out.to_str().unwrap(),
        "--times",
        "0.02,0.05",
        "--colour-by",
        "initial-height,speed",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rep: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = mixing_rows(&out);
    assert_eq!(rows.len(), entries.len());
    for (row, (t, _)) in rows.iter().zip(&entries) {
        assert!((row[0] - t).abs() < 1e-9, "{row:?}");
        let (m, p, n, cells, left_out) = (row[1], row[2], row[3], row[4], row[5]);
        // 0 ≤ M ≤ n / (n − 1), the bounds of a count-weighted variance.
        assert!(m >= 0.0 && m <= n / (n - 1.0), "{row:?}");
        assert!(p > 0.0 && p < 1.0 && cells >= 1.0, "{row:?}");
        assert!((n * cells + left_out - 300.0).abs() < 1e-9, "{row:?}");
    }
    // The packed bed at t = 0: half the particles in each layer, hardly mixed on the
    // 6 x 15 gas grid (only the cell row the median height crosses holds both).
    assert_eq!(rows[0][2], 0.5);
    assert!(rows[0][1] < 0.1, "{:?}", rows[0]);
    assert_eq!(rep["lacey_index_last"].as_f64(), Some(rows[5][1]));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("Lacey mixing index at 0.05"), "{md}");
    for png in ["mixing", "snapshot_0", "snapshot_1", "speed_0", "speed_1"] {
        assert!(is_png(&out.join(format!("report/{png}.png"))), "{png}");
        assert!(md.contains(&format!("report/{png}.png")), "{png}: {md}");
    }
    assert!(!md.contains("snapshot_2"), "two times drawn: {md}");

    // A coarser sampling grid: at most its 3 x 5 cells kept.
    let o = fluidbed(&["report", out.to_str().unwrap(), "--mixing-cells", "3x5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let coarse = mixing_rows(&out);
    assert_eq!(coarse.len(), 6);
    assert!(coarse.iter().all(|r| r[4] <= 15.0), "{coarse:?}");
    assert!(coarse.iter().zip(&rows).any(|(c, r)| c[1] != r[1]));

    // Cells no snapshot fills: the report is written, the index is not, and says why.
    let o = fluidbed(&[
        "report",
        out.to_str().unwrap(),
        "--mixing-min-particles",
        "100",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rep: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let note = rep["mixing_note"].as_str().unwrap();
    assert!(note.contains("min_particles = 100"), "{note}");
    assert!(rep["lacey_index_last"].is_null());
    assert!(!out.join("report/mixing.csv").exists());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("Lacey mixing index | not computed"), "{md}");
    assert!(!md.contains("report/mixing.png"), "{md}");

    // Bad options are refused by name.
    for (args, option) in [
        (["--mixing-min-particles", "1"], "--mixing-min-particles"),
        (["--mixing-cells", "0x4"], "--mixing-cells"),
        (["--times", "3"], "--times"),
        (["--colour-by", "mass"], "--colour-by"),
    ] {
        let mut a = vec!["report", out.to_str().unwrap()];
        a.extend_from_slice(&args);
        let o = fluidbed(&a);
        assert!(!o.status.success(), "{args:?}");
        assert!(stderr(&o).contains(option), "{args:?}: {}", stderr(&o));
    }
    std::fs::remove_dir_all(&dir).ok();
}
