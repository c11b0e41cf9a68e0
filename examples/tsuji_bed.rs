//! The seed's Tsuji-type bubbling bed (Ku et al., §2.5 and §3): the packed bed is
//! prepared once (or reused from `runs/beds/`), then fluidized by the 48 m/s jet with
//! each of the three drag models the seed compares; prints Δp mean, standard deviation
//! and dominant frequency per model beside the seed's Table 5 values.
//!
//! ```text
//! cargo run --release --example tsuji_bed               # 3 s of bed time per model
//! cargo run --release --example tsuji_bed -- --full     # the seed's 20 s
//! cargo run --release --example tsuji_bed -- --t-end 5 --out runs/tsuji
//! ```
//! Each model's run goes to `OUT/<model>/` (pressure_drop.csv, diagnostics.csv,
//! summary.json, ...), replacing that folder's previous run. The three runs go
//! concurrently, one thread each.

use fluidbed::drag::DragModel;
use fluidbed::sim::io::Summary;
use fluidbed::sim::{PackedBed, Par, Scene, prepared_bed, run_scene};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// `--full`, `--t-end S`, `--out DIR`.
fn parse_args() -> (f64, PathBuf) {
    let args: Vec<String> = std::env::args().collect();
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let t_end = if args.iter().any(|a| a == "--full") {
        20.0
    } else {
        value("--t-end").map_or(3.0, |v| {
            v.parse().unwrap_or_else(|_| {
                eprintln!("error: --t-end {v}: not a number of seconds");
                std::process::exit(2)
            })
        })
    };
    let out = PathBuf::from(value("--out").unwrap_or_else(|| "runs/tsuji_bed".into()));
    (t_end, out)
}

type Outcome = Result<Summary, fluidbed::sim::SimError>;

/// Runs one drag model from `bed` into `dir`, with a progress bar (or plain lines).
fn run_model(
    scene: &Scene,
    model: DragModel,
    bed: &PackedBed,
    dir: &Path,
    bars: Option<&indicatif::MultiProgress>,
) -> Outcome {
    let mut sc = scene.clone();
    sc.coupling.drag = model;
    let t_end = sc.time.t_end;
    let style = indicatif::ProgressStyle::with_template("{prefix:>10} {bar:28} {msg} | ETA {eta}")
        .expect("a valid template");
    let bar = bars.map(|m| {
        let b = m.add(indicatif::ProgressBar::new(1000));
        b.set_style(style);
        b.set_prefix(model.to_string());
        b
    });
    let mut next_report = 0.5;
    let start = std::time::Instant::now();
    // The main job's own folder: each run replaces the last one's files.
    let r = fluidbed::sim::layout::prepare_out_dir(dir, true).and_then(|()| {
        run_scene(&sc, bed.clone(), Some(dir), Par::Seq, |d, sim| {
            let speed = d.t / start.elapsed().as_secs_f64().max(1e-9);
            match &bar {
                Some(b) if sim.steps().is_multiple_of(200) => {
                    b.set_position((1000.0 * d.t / t_end) as u64);
                    b.set_message(format!(
                        "t = {:.2} s, dp = {:.0} Pa, {speed:.1e} bed s/wall s",
                        d.t, d.dp
                    ));
                }
                None if d.t >= next_report => {
                    eprintln!(
                        "  {model}: t = {:.1} s, dp = {:.0} Pa, {speed:.1e} bed s/wall s",
                        d.t, d.dp
                    );
                    next_report += 0.5;
                }
                _ => {}
            }
        })
    });
    if let Some(b) = bar {
        b.finish();
    }
    r
}

/// The three models' statistics beside the seed's Table 5; whether any failed.
fn print_table(scene: &Scene, mut results: Vec<(DragModel, Outcome)>, out: &Path) -> bool {
    let seed = |m: DragModel| match m {
        DragModel::Gidaspow => (2.51, 2.45),
        DragModel::DiFelice => (2.54, 2.90),
        _ => (2.53, 2.80),
    };
    println!(
        "\nSeed's Tsuji bed, {} s of bed time (statistics after {} s)",
        scene.time.t_end, scene.time.t_startup
    );
    println!(
        "{:<10} {:>10} {:>10} {:>9} {:>9} {:>10} {:>12} {:>10}",
        "model", "dp mean", "dp std", "f", "f res", "seed dp", "seed f", "wall"
    );
    println!(
        "{:<10} {:>10} {:>10} {:>9} {:>9} {:>10} {:>12} {:>10}",
        "", "(kPa)", "(kPa)", "(Hz)", "(Hz)", "(kPa)", "(Hz)", "(s)"
    );
    results.sort_by_key(|(m, _)| DragModel::SEED.iter().position(|x| x == m));
    let mut failed = false;
    for (m, r) in results {
        match r {
            Ok(s) => {
                let (sdp, sf) = seed(m);
                println!(
                    "{:<10} {:>10.3} {:>10.3} {:>9} {:>9} {:>10.2} {:>12.2} {:>10.0}",
                    m.to_string(),
                    s.dp_mean_pa / 1e3,
                    s.dp_std_pa / 1e3,
                    s.frequency_hz.map_or("none".into(), |f| format!("{f:.2}")),
                    s.frequency_resolution_hz
                        .map_or("-".into(), |r| format!("{r:.2}")),
                    sdp,
                    sf,
                    s.wall_seconds
                );
                if s.frequency_hz.is_none() {
                    println!("{:<10} frequency: {}", "", s.frequency_note);
                }
            }
            Err(e) => {
                failed = true;
                println!("{m:<10} failed: {e}");
            }
        }
    }
    println!(
        "bed weight over the cross-section: 3.55 kPa; outputs in {}",
        out.display()
    );
    if scene.time.t_end < 20.0 {
        // The seed's statistics are over its 20 s, most of them after the start-up,
        // whose bubbling is slower and whose dp fluctuates more (docs/validation.md,
        // "The seed's 20 s window, replicated").
        println!(
            "the seed's values are over 20 s; the first ~4 s are a start-up that bubbles \
             slower: `-- --full` runs the seed's 20 s"
        );
    }
    failed
}

fn main() {
    let (t_end, out) = parse_args();
    let mut scene = Scene::default();
    scene.time.t_end = t_end;
    if let Err(e) = scene.validate() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
    let started = std::time::Instant::now();
    let (bed, fresh) =
        prepared_bed(&scene, &PathBuf::from("runs/beds"), Par::Seq).unwrap_or_else(|e| {
            eprintln!("error: bed preparation: {e}");
            std::process::exit(1)
        });
    eprintln!(
        "packed bed {} ({:.1} s); fluidizing {t_end} s of bed time with each drag model...",
        if fresh {
            "prepared"
        } else {
            "reused from runs/beds"
        },
        started.elapsed().as_secs_f64()
    );
    let results = Mutex::new(Vec::new());
    let queue = Mutex::new(DragModel::SEED.to_vec());
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(3);
    // One progress bar per model on a terminal; plain lines every 0.5 s of bed time
    // otherwise (a log file, CI).
    let bars = {
        use std::io::IsTerminal;
        std::io::stderr()
            .is_terminal()
            .then(indicatif::MultiProgress::new)
    };
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    // Take the next model and release the queue before running it.
                    let next = queue.lock().unwrap().pop();
                    let Some(model) = next else { break };
                    let dir = out.join(model.to_string());
                    let r = run_model(&scene, model, &bed, &dir, bars.as_ref());
                    results.lock().unwrap().push((model, r));
                }
            });
        }
    });
    if print_table(&scene, results.into_inner().unwrap(), &out) {
        std::process::exit(1);
    }
}
