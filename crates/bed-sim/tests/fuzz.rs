//! No input the command line accepts may panic, hang or compute non-finite values:
//! mutated scene files and bed files either run a few coupled steps with finite values
//! or are refused with an error. A bounded number of random cases runs in CI.

use bed_sim::{Par, Scene, Simulation};
use proptest::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

fn small_scene() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/small_bed.toml"
    ))
    .expect("the test scene")
}

/// Values that break naive code: signs, zero, huge, tiny, non-finite, overflowing
/// integers, wrong types, long text.
const NASTY: [&str; 16] = [
    "0",
    "-1",
    "1e300",
    "-1e300",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "4294967296",
    "9223372036854775807",
    "\"x\"",
    "true",
    "[]",
    "0.5",
    "2",
    "1e12",
];

/// A cheap upper bound on what one case may run: a case over it must be refused by
/// the cost check the command line applies (or by these bounds) rather than run.
fn affordable(s: &Scene) -> bool {
    let e = s.cost();
    e.check(&bed_sim::cost::LIMITS).is_ok()
        && e.particles <= 20_000
        && e.cells <= 20_000
        && e.dem_substeps <= 1000
}

/// Runs `scene` from its start lattice for a few fluid steps; every value finite.
fn run_a_few_steps(scene: &Scene, particles: bed_sim::Particles) -> Result<(), String> {
    let mut sim = Simulation::try_new(scene, particles, Par::Seq).map_err(|e| e.to_string())?;
    for _ in 0..3 {
        let d = sim.step().map_err(|e| e.to_string())?;
        if !(d.dp.is_finite() && d.mass_residual.is_finite()) {
            return Err(format!("a step gave dp = {} without an error", d.dp));
        }
    }
    let p = sim.world().particles();
    assert!(
        p.pos
            .iter()
            .flatten()
            .chain(p.vel.iter().flatten())
            .all(|x| x.is_finite()),
        "particles turned non-finite without an error"
    );
    Ok(())
}

fn lattice(scene: &Scene) -> bed_sim::Particles {
    scene.lattice().build().expect("a validated lattice builds")
}

/// The text with line `line` (of the `key = value` lines) changed by `how`.
fn mutate(text: &str, picks: &[(usize, usize, usize)]) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for &(line, how, value) in picks {
        let kv: Vec<usize> = (0..lines.len())
            .filter(|&i| lines[i].contains(" = "))
            .collect();
        if kv.is_empty() {
            break;
        }
        let i = kv[line % kv.len()];
        let key = lines[i].split(" = ").next().unwrap_or("").to_string();
        match how % 4 {
            0 | 1 => lines[i] = format!("{key} = {}", NASTY[value % NASTY.len()]),
            2 => {
                lines.remove(i);
            }
            _ => lines[i] = format!("{key} = {}", "9".repeat(1 + value * 97)),
        }
    }
    lines.join("\n")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, .. ProptestConfig::default() })]

    #[test]
    fn a_mutated_scene_runs_or_is_refused(picks in prop::collection::vec((0usize..200, 0usize..4, 0usize..32), 1..4)) {
        let text = mutate(&small_scene(), &picks);
        let outcome = catch_unwind(AssertUnwindSafe(|| match Scene::from_toml(&text) {
            Err(e) => {
                let msg = e.to_string();
                assert!(!msg.is_empty() && msg.len() < 4000, "a message of {} bytes", msg.len());
            }
            Ok(scene) if !affordable(&scene) => {}
            Ok(scene) => {
                let _ = run_a_few_steps(&scene, lattice(&scene));
            }
        }));
        prop_assert!(outcome.is_ok(), "panicked on:\n{text}");
    }

    #[test]
    fn a_mutated_bed_file_runs_or_is_refused(
        row in 0usize..60, field in 0usize..11, value in 0usize..16, drop_rows in any::<bool>()
    ) {
        let scene = Scene::from_toml(&small_scene()).expect("the test scene");
        let dir = std::env::temp_dir().join(format!("fluidbed-fuzz-bed-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join(format!("bed-{row}-{field}-{value}-{drop_rows}.csv"));
        bed_sim::io::write_particles(&path, &lattice(&scene)).expect("written");
        let text = std::fs::read_to_string(&path).expect("read back");
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        if drop_rows {
            lines.truncate(1 + row % 3);
        } else {
            let i = 1 + row % (lines.len() - 1);
            let mut cols: Vec<String> = lines[i].split(',').map(String::from).collect();
            cols[field] = NASTY[value].to_string();
            lines[i] = cols.join(",");
        }
        std::fs::write(&path, lines.join("\n") + "\n").expect("written");
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            if let Ok(bed) = bed_sim::bed_from_file(&path, &scene) {
                let _ = run_a_few_steps(&scene, bed.particles);
            }
        }));
        std::fs::remove_file(&path).ok();
        prop_assert!(outcome.is_ok(), "panicked on a bed file with row {row} field {field} = {}", NASTY[value]);
    }
}
