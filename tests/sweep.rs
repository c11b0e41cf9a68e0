//! `fluidbed sweep` run as a user would: the grid of cases, a killed case resumed with the
//! finished ones untouched, the Slurm / GNU parallel export run case by case, the
//! report over replicas, and bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;

fn fluidbed(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fluidbed"))
        .args(args)
        .output()
        .expect("the fluidbed binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh temporary folder for one test.
fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fluidbed-sweep-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The tiny scene (tests/data/tiny.toml) with a checkpoint every 2 ms and snapshots
/// every 10 ms, written into `dir`.
fn tiny_scene(dir: &Path) -> PathBuf {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tiny.toml"))
            .unwrap()
            .replace("checkpoint_every = 0.1", "checkpoint_every = 0.002")
            .replace("vtk_every = 0.05", "vtk_every = 0.01");
    let path = dir.join("tiny.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Every file under `dir` (relative path), with its bytes and modification time.
fn files_with_times(dir: &Path) -> Vec<(String, Vec<u8>, SystemTime)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files_with_times(&p));
        } else {
            let t = std::fs::metadata(&p).unwrap().modified().unwrap();
            out.push((p.display().to_string(), std::fs::read(&p).unwrap(), t));
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// The case folders of a sweep folder, sorted.
fn case_folders(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir() && p.file_name().unwrap() != "report")
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn mtime(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

/// Runs `args`, and kills the process (SIGKILL) once one case has finished and another
/// has rewritten its checkpoint twice after its first: that case is stopped part-way.
fn kill_in_a_case(args: &[String], out: &Path) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fluidbed"))
        .args(args)
        .spawn()
        .unwrap();
    let mut seen: Vec<(String, Option<SystemTime>, usize)> = Vec::new();
    loop {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before the kill"
        );
        let folders = if out.join("cases.toml").exists() {
            case_folders(out)
        } else {
            Vec::new()
        };
        let finished = folders
            .iter()
            .filter(|f| out.join(f).join("summary.json").exists())
            .count();
        for f in folders
            .iter()
            .filter(|f| !out.join(f).join("summary.json").exists())
        {
            let t = mtime(&out.join(f).join("checkpoint.bin"));
            match seen.iter_mut().find(|s| s.0 == *f) {
                Some(s) if t.is_some() && t != s.1 => {
                    s.1 = t;
                    s.2 += 1;
                }
                Some(_) => {}
                None => seen.push((f.clone(), t, 0)),
            }
        }
        let running_on = seen
            .iter()
            .any(|s| s.2 >= 2 && !out.join(&s.0).join("summary.json").exists());
        if finished >= 1 && running_on {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    let text = String::from_utf8_lossy(&o.stdout);
    serde_json::from_str(text.lines().last().unwrap()).unwrap()
}

#[test]
fn a_killed_sweep_resumes_its_stopped_case_and_equals_its_cases_run_one_by_one() {
    let dir = temp("grid");
    let scene = tiny_scene(&dir);
    let (local, planned, beds) = (dir.join("local"), dir.join("planned"), dir.join("beds"));
    let args = |out: &Path, extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = [
            "sweep",
            scene.to_str().unwrap(),
            "--set",
            "coupling.drag.model=gidaspow,ehkl",
            "--replicas",
            "2",
            "--t-end",
            "0.02",
            "--t-startup",
            "0.005",
            "--beds",
            beds.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]
        .map(String::from)
        .to_vec();
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    // Killed part-way through a case, one case at a time.
    kill_in_a_case(&args(&local, &["--jobs", "1"]), &local);
    let folders = case_folders(&local);
    let finished: Vec<&String> = folders
        .iter()
        .filter(|f| local.join(f).join("summary.json").exists())
        .collect();
    let stopped: Vec<&String> = folders
        .iter()
        .filter(|f| {
            !local.join(f).join("summary.json").exists()
                && local.join(f).join("checkpoint.bin").exists()
        })
        .collect();
    assert!(!finished.is_empty() && stopped.len() == 1, "{folders:?}");
    let before: Vec<_> = finished
        .iter()
        .map(|f| files_with_times(&local.join(f)))
        .collect();
    // Repeated: the stopped case resumes, the finished ones are left as they were.
    let argv = args(&local, &["--jobs", "1"]);
    let argv: Vec<&str> = argv.iter().map(String::as_str).collect();
    let rep = json(&fluidbed(&argv));
    assert_eq!(rep["cases"], 4);
    assert_eq!(
        rep["finished_before"].as_u64().unwrap() as usize,
        finished.len()
    );
    assert_eq!(rep["resumed"], 1, "{rep}");
    for (f, b) in finished.iter().zip(&before) {
        assert!(files_with_times(&local.join(f)) == *b, "{f} was touched");
    }
    assert_eq!(
        case_folders(&local),
        [
            "000-model=gidaspow-r0",
            "001-model=gidaspow-r1",
            "002-model=ehkl-r0",
            "003-model=ehkl-r1"
        ]
    );
    let csv = std::fs::read_to_string(local.join("cases.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4);
    // Replicas differ in their seed only; replica 0 keeps the scene's.
    assert_eq!(rows[0][4], "15485863");
    assert_eq!(rows[2][4], "15485863");
    assert_eq!(rows[1][4], rows[3][4]);
    assert_ne!(rows[1][4], rows[0][4]);
    // Two settings share their beds: one per seed, each with its DEM state.
    let beds_saved = std::fs::read_dir(&beds).unwrap().count();
    assert_eq!(beds_saved, 2 * 2, "a bed file and a state per seed");

    // The same sweep planned, and every case run alone from parallel.txt's lines.
    let plan = args(&planned, &["--plan"]);
    let plan: Vec<&str> = plan.iter().map(String::as_str).collect();
    let p = json(&fluidbed(&plan));
    assert_eq!(p["cases"], 4);
    assert_eq!(
        case_folders(&planned),
        Vec::<String>::new(),
        "--plan ran a case"
    );
    let slurm = std::fs::read_to_string(planned.join("slurm.sh")).unwrap();
    assert!(
        slurm.contains("#SBATCH --array=0-3") && slurm.contains("--case \"$SLURM_ARRAY_TASK_ID\""),
        "{slurm}"
    );
    let lines = std::fs::read_to_string(planned.join("parallel.txt")).unwrap();
    assert_eq!(lines.lines().count(), 4);
    for (i, line) in lines.lines().enumerate() {
        assert!(line.ends_with(&format!("--case {i}")), "{line}");
        let o = Command::new("sh").arg("-c").arg(line).output().unwrap();
        assert!(o.status.success(), "{line}: {}", stderr(&o));
    }
    assert_eq!(
        std::fs::read(local.join("cases.toml")).unwrap(),
        std::fs::read(planned.join("cases.toml")).unwrap()
    );
    for f in case_folders(&local) {
        let (a, b) = (local.join(&f), planned.join(&f));
        let differ = fluidbed::sim::sweep::case::differing_run_files(&a, &b).unwrap();
        assert!(differ.is_empty(), "{f}: {differ:?}");
        // Byte for byte, checked here too: every file but the two with wall times.
        let (fa, fb) = (files_with_times(&a), files_with_times(&b));
        assert_eq!(fa.len(), fb.len());
        for (x, y) in fa.iter().zip(&fb) {
            let name = Path::new(&x.0).file_name().unwrap().to_str().unwrap();
            if name != "summary.json" && name != "checkpoint.bin" {
                assert!(x.1 == y.1, "{} differs", x.0);
            }
        }
        let summary = |d: &Path| {
            let mut v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                    .unwrap();
            v.as_object_mut().unwrap().remove("wall_seconds");
            v["ledger"].as_object_mut().unwrap().remove("wall");
            v
        };
        assert_eq!(summary(&a), summary(&b));
    }
    // A case is exactly `fluidbed run` with its keys and seed.
    let run = dir.join("run");
    let seed = format!("particles.seed={}", rows[3][4]);
    let o = fluidbed(&[
        "run",
        scene.to_str().unwrap(),
        "--set",
        "coupling.drag.model=ehkl",
        "--set",
        &seed,
        "--t-end",
        "0.02",
        "--t-startup",
        "0.005",
        "--beds",
        beds.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let differ =
        fluidbed::sim::sweep::case::differing_run_files(&local.join("003-model=ehkl-r1"), &run)
            .unwrap();
    assert!(differ.is_empty(), "{differ:?}");

    // The report: one row per setting over its two replicas, a plot per statistic.
    let r = json(&fluidbed(&["report", local.to_str().unwrap()]));
    assert_eq!(
        (r["settings"].as_u64(), r["cases_finished"].as_u64()),
        (Some(2), Some(4))
    );
    let table = std::fs::read_to_string(local.join("report.csv")).unwrap();
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..4],
        ["setting", "coupling.drag.model", "replicas", "finished"]
    );
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2);
    for (row, model) in rows.iter().zip(["gidaspow", "ehkl"]) {
        assert_eq!((row[1], row[2], row[3]), (model, "2", "2"));
        let mean: f64 = row[col("dp_mean_pa")].parse().unwrap();
        let hw: f64 = row[col("dp_mean_hw95_pa")].parse().unwrap();
        assert!(mean.is_finite() && hw > 0.0, "{row:?}");
        // The mean of the replicas' own means over their window (t >= t_startup, as
        // `fluidbed report` of one run takes it), from their pressure_drop.csv.
        let setting = if model == "gidaspow" { [0, 1] } else { [2, 3] };
        let own: Vec<f64> = setting
            .iter()
            .map(|&k| {
                let f = &case_folders(&local)[k];
                let text =
                    std::fs::read_to_string(local.join(f).join("pressure_drop.csv")).unwrap();
                let dp: Vec<f64> = text
                    .lines()
                    .skip(1)
                    .map(|l| l.split_once(',').unwrap())
                    .filter(|(t, _)| t.parse::<f64>().unwrap() >= 0.005)
                    .map(|(_, p)| p.parse().unwrap())
                    .collect();
                dp.iter().sum::<f64>() / dp.len() as f64
            })
            .collect();
        let want = 0.5 * (own[0] + own[1]);
        assert!((mean - want).abs() <= 1e-9 * want.abs(), "{mean} vs {want}");
        // Two replicas: t(0.975, 1) = 12.706 times |a - b| / 2.
        let want_hw = 12.706_2 * (own[0] - own[1]).abs() / 2.0;
        assert!((hw / want_hw - 1.0).abs() < 1e-4, "{hw} vs {want_hw}");
        let peaks: usize = row[col("frequency_peaks")].parse().unwrap();
        assert!(peaks <= 2);
    }
    let md = std::fs::read_to_string(local.join("report.md")).unwrap();
    assert!(
        md.contains("| model=gidaspow | 2 of 2 |") && md.contains("with a peak"),
        "{md}"
    );
    assert!(md.contains("## Differences between settings"), "{md}");
    for png in ["dp_mean", "dp_std", "frequency", "bed_height"] {
        let bytes = std::fs::read(local.join(format!("report/{png}.png"))).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 1000,
            "{png}"
        );
        assert!(md.contains(&format!("report/{png}.png")));
    }

    // The trade against the first setting: its own row deviates by exactly nothing,
    // the other's by the difference of the report's means over the tolerance (the
    // larger of the reference's half-width and 1.5 % of its mean dp).
    let trade = dir.join("trade");
    let reference = format!("{}:0", local.display());
    // `fluidbed trade --reference R LOCAL --out OUT` and `more` options.
    let trade_run = |reference: &str, out: &Path, more: &[&str]| {
        let mut args = vec![
            "trade",
            "--reference",
            reference,
            local.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(more);
        fluidbed(&args)
    };
    let o = trade_run(&reference, &trade, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(trade.join("trade.csv")).unwrap();
    let mut lines = text.lines();
    let th: Vec<&str> = lines.next().unwrap().split(',').collect();
    let tc = |name: &str| th.iter().position(|h| *h == name).unwrap();
    let trows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(trows.len(), 2);
    assert!(th.contains(&"cycle_frequency_delta"), "{th:?}");
    let num = |r: &Vec<&str>, c: &str| r[tc(c)].parse::<f64>().unwrap();
    assert_eq!(num(&trows[0], "dp_mean_delta"), 0.0);
    assert_eq!(num(&trows[0], "dp_mean_ratio"), 0.0);
    assert_eq!(trows[0][tc("dp_mean_differs")], "false");
    let mean_of = |k: usize| rows[k][col("dp_mean_pa")].parse::<f64>().unwrap();
    let ref_hw: f64 = rows[0][col("dp_mean_hw95_pa")].parse().unwrap();
    let delta = mean_of(1) - mean_of(0);
    assert!((num(&trows[1], "dp_mean_delta") - delta).abs() <= 1e-9 * delta.abs().max(1.0));
    let tol = ref_hw.max(0.015 * mean_of(0).abs());
    assert!((num(&trows[1], "dp_mean_tolerance") - tol).abs() <= 1e-9 * tol);
    assert!((num(&trows[1], "dp_mean_ratio") - delta.abs() / tol).abs() <= 1e-9);
    for r in &trows {
        assert!(num(r, "wall_s_per_bed_s") > 0.0, "{r:?}");
        assert!(num(r, "error_ratio") >= num(r, "dp_mean_ratio"), "{r:?}");
        assert!(["true", "false"].contains(&r[tc("pareto")]), "{r:?}");
    }
    let tmd = std::fs::read_to_string(trade.join("trade.md")).unwrap();
    assert!(
        tmd.contains("Reference:") && tmd.contains("trade.png"),
        "{tmd}"
    );
    let png = std::fs::read(trade.join("trade.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 1000);
    assert!(
        trows
            .iter()
            .all(|r| r[tc("timed_wall_s_per_bed_s")].is_empty())
    );

    // Timed again in one sitting: every setting gets a timed wall time, the deviations
    // stay those of the runs, and the sweeps' folders are not touched.
    let before = std::fs::read(local.join("000-model=gidaspow-r0/pressure_drop.csv")).unwrap();
    let timed_dir = dir.join("trade_timed");
    let o = trade_run(
        &reference,
        &timed_dir,
        &[
            "--time",
            "0.001",
            "--time-rounds",
            "2",
            "--time-warmup",
            "0.002",
            "--beds",
            beds.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o).matches("timing round").count(),
        4,
        "{}",
        stderr(&o)
    );
    let timed = std::fs::read_to_string(timed_dir.join("trade.csv")).unwrap();
    let mut tl = timed.lines();
    assert_eq!(tl.next().unwrap().split(',').collect::<Vec<_>>(), th);
    for (t, r) in tl.zip(&trows) {
        let t: Vec<&str> = t.split(',').collect();
        assert!(num(&t, "timed_wall_s_per_bed_s") > 0.0, "{t:?}");
        assert_eq!(t[tc("dp_mean_delta")], r[tc("dp_mean_delta")]);
    }
    let tmd = std::fs::read_to_string(timed_dir.join("trade.md")).unwrap();
    assert!(tmd.contains("timed wall s per bed s"), "{tmd}");
    let after = std::fs::read(local.join("000-model=gidaspow-r0/pressure_drop.csv")).unwrap();
    assert_eq!(before, after);
    let o = trade_run(&reference, &timed_dir, &["--time", "0"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("--time") && stderr(&o).contains("more than 0"),
        "{}",
        stderr(&o)
    );
    let o = trade_run(&format!("{}:7", local.display()), &trade, &[]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("--reference") && stderr(&o).contains("2 settings"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_sweeps_are_refused_with_the_key_value_and_range() {
    let dir = temp("bad");
    let scene = tiny_scene(&dir);
    let s = scene.to_str().unwrap();
    let out = dir.join("out");
    let o_ = out.to_str().unwrap();
    let refused = |args: &[&str], want: &[&str]| {
        let o = fluidbed(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        for w in want {
            assert!(err.contains(w), "{args:?}: '{w}' not in {err}");
        }
        assert!(!out.join("cases.toml").exists(), "{args:?} wrote a sweep");
    };
    let sweep = |extra: &[&'static str]| -> Vec<&str> {
        let mut v = vec![
            "sweep",
            s,
            "--out",
            o_,
            "--t-end",
            "0.01",
            "--t-startup",
            "0.002",
        ];
        v.extend_from_slice(extra);
        v
    };
    refused(
        &sweep(&["--set", "nonsense.key=1,2"]),
        &["nonsense.key", "contact.k_n"],
    );
    refused(
        &sweep(&["--set", "contact.k_n=1e5,abc"]),
        &["contact.k_n=abc", "not a number"],
    );
    refused(
        &sweep(&["--set", "contact.k_n="]),
        &["contact.k_n", "no values"],
    );
    refused(&sweep(&["--set", "contact.k_n=1e5,,2e5"]), &["empty"]);
    refused(
        &sweep(&["--set", "dem.steps_per_collision=20,1e9"]),
        &["dem.steps_per_collision", "1e9", "1000"],
    );
    refused(&sweep(&["--replicas", "0"]), &["--replicas 0", "1 to 1000"]);
    let many: String = (0..200).map(|k| format!("{},", 100 + k)).collect();
    let many = format!("particles.seed={}", many.trim_end_matches(','));
    let many: &'static str = Box::leak(many.into_boxed_str());
    refused(
        &sweep(&["--set", many, "--replicas", "100"]),
        &["20000 cases", "10000"],
    );
    refused(&sweep(&["--case", "4"]), &["--case 4", "0 to 0"]);
    refused(&sweep(&["--jobs", "0"]), &["--jobs", "1 to"]);
    refused(
        &["sweep", "--out", o_, "--set", "contact.k_n=1.28e5,1e12"],
        &["wall time", "--force"],
    );
    // A changed command against an existing sweep: refused, naming each difference,
    // and nothing changed.
    let plan = sweep(&[
        "--set",
        "coupling.drag.model=gidaspow,ehkl",
        "--replicas",
        "2",
        "--plan",
    ]);
    assert!(fluidbed(&plan).status.success());
    let index = std::fs::read(out.join("cases.toml")).unwrap();
    let o = fluidbed(&sweep(&[
        "--set",
        "coupling.drag.model=gidaspow,di-felice",
        "--replicas",
        "3",
        "--plan",
    ]));
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    for want in [
        "holds another sweep",
        "--replicas 2 in cases.toml, 3 now",
        "--set coupling.drag.model: gidaspow,ehkl in cases.toml, gidaspow,di-felice now",
    ] {
        assert!(err.contains(want), "'{want}' not in {err}");
    }
    assert_eq!(std::fs::read(out.join("cases.toml")).unwrap(), index);
    // A run folder is not a sweep folder.
    let run = dir.join("run");
    std::fs::create_dir_all(&run).unwrap();
    std::fs::write(run.join("pressure_drop.csv"), "t_s,dp_pa\n").unwrap();
    let o = fluidbed(&["sweep", s, "--out", run.to_str().unwrap(), "--plan"]);
    assert!(
        o.status.code() == Some(1) && stderr(&o).contains("holds a run"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).ok();
}
