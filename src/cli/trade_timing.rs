//! `fluidbed trade --time`: every setting's step timed again, one after another in one
//! sitting, so that the wall times of the trade compare (a run's own wall time carries
//! whatever else the machine ran during its hours). Each setting's scene is that of its
//! first finished replica (its `scene.toml`), started from its prepared bed and warmed
//! up untimed; then the settings are timed in rounds, each round over every setting in
//! turn, so that a slow spell of the machine falls on all of them, and the median over
//! the rounds is kept.

use super::CliError;
use super::run::load_scene_file;
use bed_sim::timing::{MAX_TIMED_BED_SECONDS, Timer};
use bed_sim::{Par, prepared_bed};
use std::path::{Path, PathBuf};

/// Most rounds of a timing.
pub(super) const MAX_ROUNDS: usize = 50;

/// What to time: the bed seconds per timing, the rounds, the untimed warm-up and where
/// the prepared beds are.
#[derive(Debug, Clone)]
pub(super) struct TimingPlan {
    pub bed_seconds: f64,
    pub rounds: usize,
    pub warm_up: f64,
    pub beds: PathBuf,
}

impl TimingPlan {
    /// Checks `--time`, `--time-rounds` and `--time-warmup`.
    pub(super) fn new(
        bed_seconds: f64,
        rounds: usize,
        warm_up: f64,
        beds: PathBuf,
    ) -> Result<Self, CliError> {
        let bad = |option, message| Err(CliError::BadOption { option, message });
        if !(bed_seconds > 0.0 && bed_seconds <= MAX_TIMED_BED_SECONDS) {
            return bad(
                "--time",
                format!(
                    "{bed_seconds} s of bed time per timing: give more than 0 and at most {MAX_TIMED_BED_SECONDS} s"
                ),
            );
        }
        if rounds == 0 || rounds > MAX_ROUNDS {
            return bad(
                "--time-rounds",
                format!("{rounds} rounds: give 1 to {MAX_ROUNDS}"),
            );
        }
        if !(0.0..=MAX_TIMED_BED_SECONDS).contains(&warm_up) {
            return bad(
                "--time-warmup",
                format!(
                    "{warm_up} s of bed time before timing: give 0 to {MAX_TIMED_BED_SECONDS} s"
                ),
            );
        }
        Ok(Self {
            bed_seconds,
            rounds,
            warm_up,
            beds,
        })
    }
}

/// The median wall seconds per bed second of each setting, given the folder of its first
/// finished replica (`None` for a setting without one), on one thread, progress on
/// stderr.
pub(super) fn time_settings(
    folders: &[Option<PathBuf>],
    plan: &TimingPlan,
) -> Result<Vec<Option<f64>>, CliError> {
    let mut timers = Vec::with_capacity(folders.len());
    for folder in folders {
        let Some(dir) = folder else {
            timers.push(None);
            continue;
        };
        eprintln!(
            "timing: {} warming up over {} s of bed time",
            dir.display(),
            plan.warm_up
        );
        timers.push(Some((dir, warmed_up(dir, plan)?)));
    }
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); folders.len()];
    for round in 0..plan.rounds {
        for (k, slot) in timers.iter_mut().enumerate() {
            let Some((dir, timer)) = slot else { continue };
            let t = timer.time(plan.bed_seconds).map_err(CliError::Sim)?;
            eprintln!(
                "timing round {}/{}: {} {:.1} s per bed s ({} steps in {:.2} s)",
                round + 1,
                plan.rounds,
                dir.display(),
                t.wall_per_bed_second(),
                t.steps,
                t.wall_seconds
            );
            samples[k].push(t.wall_per_bed_second());
        }
    }
    Ok(samples.into_iter().map(median).collect())
}

/// The scene of the run in `dir` from its prepared bed, warmed up.
fn warmed_up(dir: &Path, plan: &TimingPlan) -> Result<Timer, CliError> {
    let (scene, _) = load_scene_file(Some(&dir.join(bed_sim::layout::SCENE)))?;
    let (bed, _) = prepared_bed(&scene, &plan.beds, Par::Seq).map_err(CliError::Sim)?;
    Timer::from_prepared_bed(&scene, bed, plan.warm_up, Par::Seq).map_err(CliError::Sim)
}

/// The median of `x` (the mean of the middle two for an even count), `None` when empty.
fn median(mut x: Vec<f64>) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    x.sort_by(f64::total_cmp);
    let n = x.len();
    Some(if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_takes_the_middle() {
        assert_eq!(median(vec![]), None);
        assert_eq!(median(vec![3.0]), Some(3.0));
        assert_eq!(median(vec![5.0, 1.0, 3.0]), Some(3.0));
        assert_eq!(median(vec![4.0, 1.0, 2.0, 10.0]), Some(3.0));
    }

    #[test]
    fn a_timing_plan_refuses_what_it_cannot_run() {
        assert!(TimingPlan::new(0.01, 3, 0.3, "b".into()).is_ok());
        assert!(TimingPlan::new(0.01, 3, 0.0, "b".into()).is_ok());
        for (t, r, w, option) in [
            (0.0, 3, 0.3, "--time"),
            (-1.0, 3, 0.3, "--time"),
            (f64::NAN, 3, 0.3, "--time"),
            (11.0, 3, 0.3, "--time"),
            (0.01, 0, 0.3, "--time-rounds"),
            (0.01, 51, 0.3, "--time-rounds"),
            (0.01, 3, -0.1, "--time-warmup"),
            (0.01, 3, f64::NAN, "--time-warmup"),
            (0.01, 3, 11.0, "--time-warmup"),
        ] {
            match TimingPlan::new(t, r, w, "b".into()) {
                Err(CliError::BadOption { option: o, message }) => {
                    assert_eq!(o, option, "{message}");
                }
                other => panic!("{t} s, {r} rounds, {w} s: {other:?}"),
            }
        }
    }
}
