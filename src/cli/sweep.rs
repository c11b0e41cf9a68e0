//! `fluidbed sweep`: the grid of values of scene keys times replicas, each case a
//! `fluidbed run` in its own folder; run here `--jobs` at a time, one case alone
//! (`--case I`), or exported for Slurm and GNU parallel (`--plan`).

use super::CliError;
use super::run::load_scene_file;
use bed_sim::Par;
use bed_sim::sweep::case::{CaseOutcome, CaseState, case_state, run_case, sweep_cost};
use bed_sim::sweep::{Case, SweepKey, SweepSpec, describe, index};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// Scene file (TOML); the seed's Tsuji bed when omitted (see `fluidbed scene`).
    scene: Option<PathBuf>,
    #[command(flatten)]
    preset: super::run::PresetArg,
    /// A swept scene key by its dotted name with its values, e.g. --set
    /// contact.k_n=1.28e5,1.28e6 --set coupling.drag.model=gidaspow,ehkl (repeatable: the
    /// cases are the product of the lists, the first key varying slowest; a key with
    /// one value is set for every case).
    #[arg(long, value_name = "KEY=V1,V2,...")]
    set: Vec<String>,
    /// Replicas per setting, differing only in the lattice jitter seed (particles.seed):
    /// replica 0 keeps the scene's seed, the others get seeds derived from it (1 to 1000).
    #[arg(long, default_value_t = 1)]
    replicas: usize,
    /// End of every case's run in seconds of bed time.
    #[arg(long = "t-end")]
    t_end: Option<f64>,
    /// Start of every case's statistics window in seconds of bed time.
    #[arg(long = "t-startup")]
    t_startup: Option<f64>,
    /// Cases run at once, each on one thread (default: the machine's cores).
    #[arg(long, conflicts_with_all = ["case", "plan"])]
    jobs: Option<usize>,
    /// Folder of prepared beds, shared between runs and sweeps.
    #[arg(long, default_value = "runs/beds")]
    beds: PathBuf,
    /// The sweep's folder: cases.toml and cases.csv (the case list), one folder per
    /// case (a run folder, as `fluidbed run` writes it).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Write the case list, DIR/slurm.sh (a Slurm job array, one task per case) and
    /// DIR/parallel.txt (one command per case, for GNU parallel), and run nothing.
    #[arg(long, conflicts_with = "case")]
    plan: bool,
    /// Run only case I (its index in DIR/cases.csv), as a Slurm array task does.
    #[arg(long, value_name = "I")]
    case: Option<usize>,
    /// Run (or plan) even when the estimate of the whole sweep is over the limits (a
    /// day of wall time on one core, 20 GB, 20 000 files).
    #[arg(long)]
    force: bool,
    /// No progress output (errors and the final JSON line only).
    #[arg(long, short)]
    quiet: bool,
}

pub fn sweep(a: SweepArgs) -> Result<(), CliError> {
    let (scene, _) = load_scene_file(a.scene.as_deref())?;
    let scene = a.preset.apply(scene)?;
    let keys = a
        .set
        .iter()
        .map(|s| SweepKey::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    let spec = SweepSpec {
        scene,
        keys,
        replicas: a.replicas,
        t_end: a.t_end,
        t_startup: a.t_startup,
    };
    let cases = spec.cases()?;
    let jobs = jobs(a.jobs)?;
    let cost = sweep_cost(&cases);
    if !a.quiet {
        eprintln!("{}", cost.describe(jobs));
    }
    if !a.force {
        cost.check(&bed_sim::cost::LIMITS)?;
    }
    if let Some(i) = a.case
        && i >= cases.len()
    {
        return Err(bed_sim::sweep::SweepError::NoCase {
            index: i,
            last: cases.len() - 1,
        }
        .into());
    }
    index::write_or_check(&a.out, &spec, &cases)?;
    if a.plan {
        return plan(&a, &cases);
    }
    let mine: Vec<&Case> = match a.case {
        Some(i) => vec![&cases[i]],
        None => cases.iter().collect(),
    };
    run_cases(&a, &mine, jobs)
}

/// `--jobs`, by default the machine's cores; 1 to the cores.
fn jobs(given: Option<usize>) -> Result<usize, CliError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let j = given.unwrap_or(cores);
    if j == 0 || j > cores {
        return Err(CliError::BadOption {
            option: "--jobs",
            message: format!(
                "{j} cases at once: 1 to {cores} (this machine's cores; each case runs on one thread)"
            ),
        });
    }
    Ok(j)
}

/// What became of each case.
#[derive(Default)]
struct Tally {
    finished_before: usize,
    ran: usize,
    resumed: usize,
    failed: Vec<(usize, String, String)>,
}

/// Runs `cases`, `jobs` at a time: first each distinct packed bed that is missing
/// (once, so that two cases never prepare the same bed), then the cases.
fn run_cases(a: &SweepArgs, cases: &[&Case], jobs: usize) -> Result<(), CliError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::BadOption {
            option: "--jobs",
            message: e.to_string(),
        })?;
    let bed_errors = pool.install(|| prepare_beds(a, cases));
    let outcomes: Vec<(&Case, Result<CaseOutcome, String>)> = pool.install(|| {
        cases
            .par_iter()
            .with_max_len(1)
            .map(|&c| (c, one_case(a, c, &bed_errors)))
            .collect()
    });
    let mut t = Tally::default();
    for (c, r) in outcomes {
        match r {
            Ok(CaseOutcome::Finished) => t.finished_before += 1,
            Ok(CaseOutcome::Ran(_)) => t.ran += 1,
            Ok(CaseOutcome::Resumed(_)) => t.resumed += 1,
            Err(e) => t.failed.push((c.index, c.folder.clone(), e)),
        }
    }
    println!(
        "{}",
        serde_json::json!({
            "out": a.out.display().to_string(),
            "cases": cases.len(),
            "finished_before": t.finished_before,
            "ran": t.ran,
            "resumed": t.resumed,
            "failed": t.failed.iter().map(|(i, f, e)| serde_json::json!({"case": i, "folder": f, "error": e})).collect::<Vec<_>>(),
        })
    );
    if t.failed.is_empty() {
        return Ok(());
    }
    Err(CliError::CasesFailed {
        failed: t.failed.len(),
        cases: cases.len(),
        details: t
            .failed
            .iter()
            .map(|(i, f, e)| format!("case {i} ({f}): {e}"))
            .collect::<Vec<_>>()
            .join("; "),
    })
}

/// Prepares, in parallel, each distinct missing bed of the cases that will start
/// fresh; returns the errors by bed key.
fn prepare_beds(a: &SweepArgs, cases: &[&Case]) -> Vec<(String, String)> {
    let mut todo: Vec<&Case> = Vec::new();
    for &c in cases {
        let fresh = case_state(&a.out.join(&c.folder)) == CaseState::Fresh;
        let key = c.scene.bed_key();
        if fresh
            && !bed_sim::sweep::case::bed_path(&c.scene, &a.beds).exists()
            && !todo.iter().any(|t| t.scene.bed_key() == key)
        {
            todo.push(c);
        }
    }
    todo.par_iter()
        .with_max_len(1)
        .filter_map(|c| {
            if !a.quiet {
                eprintln!(
                    "preparing the packed bed of case {} ({})",
                    c.index, c.folder
                );
            }
            bed_sim::prepared_bed(&c.scene, &a.beds, Par::Seq)
                .err()
                .map(|e| (c.scene.bed_key(), e.to_string()))
        })
        .collect()
}

/// Runs one case on this thread, with a line when it starts and ends.
fn one_case(
    a: &SweepArgs,
    c: &Case,
    bed_errors: &[(String, String)],
) -> Result<CaseOutcome, String> {
    let name = format!("case {} ({})", c.index, c.folder);
    let key = c.scene.bed_key();
    let state = case_state(&a.out.join(&c.folder));
    if state == CaseState::Fresh
        && let Some((_, e)) = bed_errors.iter().find(|(k, _)| *k == key)
    {
        return Err(format!("its packed bed: {e}"));
    }
    if !a.quiet && state != CaseState::Finished {
        let how = if state == CaseState::Stopped {
            "resuming from its checkpoint"
        } else {
            "running"
        };
        eprintln!("{name}: {how}, {}", describe(&c.keys));
    }
    let r = run_case(&a.out, c, &a.beds, Par::Seq, |_, _| {}).map_err(|e| e.to_string());
    if !a.quiet {
        match &r {
            Ok(CaseOutcome::Finished) => eprintln!("{name}: finished before, left as it is"),
            Ok(CaseOutcome::Ran(s) | CaseOutcome::Resumed(s)) => eprintln!(
                "{name}: done, mean dp {:.0} Pa, std {:.0} Pa, {:.1} s of wall time",
                s.dp_mean_pa, s.dp_std_pa, s.wall_seconds
            ),
            Err(e) => eprintln!("{name}: failed: {e}"),
        }
    }
    r
}

/// The command line of case `I`: this sweep's own options (not --plan or --jobs),
/// with the absolute path of this binary.
fn case_command(a: &SweepArgs) -> Vec<String> {
    let exe =
        std::env::current_exe().map_or_else(|_| "fluidbed".into(), |p| p.display().to_string());
    let mut v = vec![exe, "sweep".into()];
    if let Some(s) = &a.scene {
        v.push(s.display().to_string());
    }
    for s in &a.set {
        v.extend(["--set".into(), s.clone()]);
    }
    v.extend(["--replicas".into(), a.replicas.to_string()]);
    if let Some(t) = a.t_end {
        v.extend(["--t-end".into(), t.to_string()]);
    }
    if let Some(t) = a.t_startup {
        v.extend(["--t-startup".into(), t.to_string()]);
    }
    v.extend(["--beds".into(), a.beds.display().to_string()]);
    v.extend(["--out".into(), a.out.display().to_string()]);
    if a.force {
        v.push("--force".into());
    }
    if a.quiet {
        v.push("--quiet".into());
    }
    v
}

/// `s` as one word for a POSIX shell.
fn shell_quote(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_./=,:+-@%".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// Writes `DIR/slurm.sh` and `DIR/parallel.txt` for `cases`; runs nothing.
fn plan(a: &SweepArgs, cases: &[Case]) -> Result<(), CliError> {
    let cwd = std::env::current_dir().map_err(|source| CliError::Io {
        path: ".".into(),
        source,
    })?;
    let cd = shell_quote(&cwd.display().to_string());
    let cmd = case_command(a)
        .iter()
        .map(|w| shell_quote(w))
        .collect::<Vec<_>>()
        .join(" ");
    let longest = cases
        .iter()
        .map(|c| {
            let e = c.scene.cost();
            e.run_seconds + e.preparation_seconds
        })
        .fold(0.0, f64::max);
    let slurm = format!(
        "#!/bin/bash\n\
         # fluidbed sweep: {n} cases, one Slurm array task each (array index = case index in\n\
         # cases.csv). Submit with `sbatch {dir}/slurm.sh`, adding --partition, --time and the\n\
         # like as the cluster needs; the longest case is estimated at {longest:.0} s on one core\n\
         # (good to a factor of about 2), its packed bed preparation included. Clusters cap\n\
         # array sizes (MaxArraySize): submit a part with `sbatch --array=0-999 ...`.\n\
         #SBATCH --job-name=fluidbed-sweep\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --chdir={cd}\n\
         #SBATCH --output={out}/slurm-%A_%a.out\n\
         set -euo pipefail\n\
         cd {cd}\n\
         exec {cmd} --case \"$SLURM_ARRAY_TASK_ID\"\n",
        n = cases.len(),
        dir = a.out.display(),
        last = cases.len() - 1,
        out = shell_quote(&cwd.join(&a.out).display().to_string()),
    );
    let parallel: String = cases
        .iter()
        .map(|c| format!("cd {cd} && {cmd} --case {}\n", c.index))
        .collect();
    let write = |name: &str, text: &str| -> Result<PathBuf, CliError> {
        let p = a.out.join(name);
        std::fs::write(&p, text).map_err(|source| CliError::Io {
            path: p.display().to_string(),
            source,
        })?;
        Ok(p)
    };
    let slurm_path = write("slurm.sh", &slurm)?;
    let parallel_path = write("parallel.txt", &parallel)?;
    set_executable(&slurm_path)?;
    println!(
        "{}",
        serde_json::json!({
            "out": a.out.display().to_string(),
            "cases": cases.len(),
            "index": a.out.join(index::INDEX_CSV).display().to_string(),
            "slurm": slurm_path.display().to_string(),
            "parallel": parallel_path.display().to_string(),
            "run_with": [
                format!("sbatch {}", slurm_path.display()),
                format!("parallel -j <jobs> < {}", parallel_path.display()),
            ],
        })
    );
    Ok(())
}

#[cfg(unix)]
fn set_executable(p: &Path) -> Result<(), CliError> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755)).map_err(|source| {
        CliError::Io {
            path: p.display().to_string(),
            source,
        }
    })
}

#[cfg(not(unix))]
fn set_executable(_: &Path) -> Result<(), CliError> {
    Ok(())
}
