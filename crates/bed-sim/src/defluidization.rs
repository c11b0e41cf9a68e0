//! A defluidization run (the seed's §3.2, Fig. 5): one run of a scene whose inlets
//! follow a `steps` schedule of superficial velocities from fast (fluidized) down to
//! slow (packed), each held for the same bed time, so that every step continues from
//! the whole state the one before left. Afterwards each step's mean Δp (after a settling
//! time), its standard deviation and the mean bed height make the defluidization curve,
//! from which [`crate::umf::fit_umf`] finds u_mf.

use crate::inlet::{InletVelocity, Schedule, ScheduleInterpolation, SchedulePoint};
use crate::io::io_err;
use crate::{Scene, SceneError, SimError, VelocityProfile};
use serde::{Deserialize, Serialize};
use std::io::BufRead as _;
use std::path::Path;

/// The plan of the run, saved as [`PLAN_FILE`] in its folder.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Superficial velocity of the first step (m/s), fluidized.
    pub from: f64,
    /// Superficial velocity of the last step (m/s).
    pub to: f64,
    /// Steps, `from` and `to` included, equally spaced.
    pub steps: usize,
    /// Bed time of each step (s).
    pub hold: f64,
    /// Bed time at the start of each step left out of its statistics (s).
    pub settle: f64,
}

/// The plan file of a defluidization run folder: the plan and the prepared bed's
/// porosity (for the u_mf estimates of the drag laws).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    /// The velocity steps.
    pub plan: Plan,
    /// Bulk porosity of the packed bed the run started from (none for a bed too
    /// shallow to have a bulk, see [`crate::bed::measure`]).
    pub porosity: Option<f64>,
    /// Weight per cross-section of the bed's particles (Pa).
    pub bed_weight_pa: f64,
}

/// The plan file in a run folder.
pub const PLAN_FILE: &str = "defluidize.json";
/// The defluidization curve, one row per step.
pub const CURVE_CSV: &str = "defluidization.csv";
/// Its plot.
pub const CURVE_PNG: &str = "defluidization.png";
/// The porosity field of the step nearest u_mf, averaged over its statistics window
/// (the seed's Fig. 6).
pub const UMF_FIELD_PNG: &str = "porosity_at_u_mf.png";
/// The header of [`CURVE_CSV`].
pub const CURVE_HEADER: &str = "u_superficial_m_s,dp_mean_pa,dp_std_pa,bed_height_m";

/// One step's statistics: a point of the defluidization curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepStats {
    /// Superficial velocity of the step (m/s).
    pub u_superficial: f64,
    /// Mean Δp after the settling time (Pa).
    pub dp_mean: f64,
    /// Its (population) standard deviation (Pa).
    pub dp_std: f64,
    /// Mean bed height after the settling time (m), from `diagnostics.csv`.
    pub bed_height: f64,
    /// Δp samples in the mean.
    pub samples: u64,
}

fn option(key: &'static str, value: f64, allowed: &str) -> SceneError {
    SceneError::Range {
        key,
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

impl Plan {
    /// Refuses anything but `from > to > 0`, `steps >= 2`, `hold > settle > 0`, all
    /// finite, the option named.
    pub fn validate(&self) -> Result<(), SceneError> {
        // All finite first: the comparisons below then see no NaN.
        let finite = [self.from, self.to, self.hold, self.settle]
            .iter()
            .all(|x| x.is_finite());
        if !finite || self.to <= 0.0 {
            return Err(option(
                "--to",
                self.to,
                "finite and > 0 m/s (with finite --from, --hold, --settle)",
            ));
        }
        if self.from <= self.to {
            return Err(option(
                "--from",
                self.from,
                &format!(
                    "> --to = {} m/s: the run goes from fluidized down to packed",
                    self.to
                ),
            ));
        }
        if self.steps < 2 {
            return Err(option(
                "--steps",
                self.steps as f64,
                ">= 2 velocities, --from and --to included",
            ));
        }
        if self.settle <= 0.0 {
            return Err(option("--settle", self.settle, "> 0 s"));
        }
        if self.hold <= self.settle {
            return Err(option(
                "--hold",
                self.hold,
                &format!(
                    "> --settle = {} s, so that each step has time to average",
                    self.settle
                ),
            ));
        }
        Ok(())
    }

    /// The superficial velocity of step `k` (m/s): `from` down to `to` in equal steps.
    #[must_use]
    pub fn velocity(&self, k: usize) -> f64 {
        if k + 1 == self.steps {
            self.to
        } else {
            self.from - (self.from - self.to) * k as f64 / (self.steps - 1) as f64
        }
    }

    /// Bed time of the whole run (s).
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.steps as f64 * self.hold
    }

    /// `base` with every inlet on a `steps` schedule of superficial velocities, the
    /// plan's velocity shared between the inlets in proportion to the area each covers
    /// (so all blow the same face velocity), `time.t_end` the plan's duration and
    /// `time.t_startup` its settling time (the run summary's own statistics then skip
    /// the first step's start-up); validated.
    pub fn scene(&self, base: &Scene) -> Result<Scene, SceneError> {
        self.validate()?;
        if base.inlets.is_empty() {
            return Err(SceneError::Range {
                key: "inlets",
                value: "none".into(),
                allowed: "at least one inlet to defluidize through".into(),
            });
        }
        let mut s = base.clone();
        // Each inlet's covered width times the share of the depth it covers (exactly
        // the width for an inlet through the whole depth): its share of the flow.
        let covered: Vec<f64> = (0..s.inlets.len())
            .map(|k| s.inlet_covered_width(k) / s.inlet_depth_factor(k))
            .collect();
        let total: f64 = covered.iter().sum();
        let single = covered.len() == 1;
        for (inlet, w) in s.inlets.iter_mut().zip(&covered) {
            let share = if single { 1.0 } else { w / total };
            let points = (0..self.steps)
                .map(|k| SchedulePoint {
                    t: k as f64 * self.hold,
                    v: self.velocity(k) * share,
                })
                .collect();
            inlet.velocity = InletVelocity::Superficial(VelocityProfile::Schedule(Schedule {
                interpolation: ScheduleInterpolation::Steps,
                points,
            }));
        }
        s.time.t_end = self.duration();
        s.time.t_startup = self.settle;
        s.validate()?;
        Ok(s)
    }

    /// The step of bed time `t` (a row at the end of a step belongs to it) and the
    /// time since the step began (s).
    fn locate(&self, t: f64) -> (usize, f64) {
        // Rows are stamped with the time after their fluid step: a row exactly at the
        // end of a step belongs to it.
        let k = ((t / self.hold) * (1.0 - 1e-12)).floor().max(0.0) as usize;
        let k = k.min(self.steps - 1);
        (k, t - k as f64 * self.hold)
    }
}

/// Running mean and variance (Welford), allocation-free.
#[derive(Debug, Clone, Copy, Default)]
struct Running {
    n: u64,
    mean: f64,
    m2: f64,
}

impl Running {
    fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }
    fn std(&self) -> f64 {
        (self.m2 / self.n as f64).sqrt()
    }
}

/// Adds column `col` of each row of the CSV at `path` whose time (column 0) lies after
/// the settling time of its step to that step's accumulator; read line by line (a
/// 200 s run's `pressure_drop.csv` has 20 million rows).
fn accumulate(path: &Path, col: usize, plan: &Plan, acc: &mut [Running]) -> Result<(), SimError> {
    let file = std::fs::File::open(path).map_err(io_err(path))?;
    for (n, line) in std::io::BufReader::new(file).lines().enumerate().skip(1) {
        let line = line.map_err(io_err(path))?;
        let mut fields = line.split(',').map(str::parse::<f64>);
        let t = fields.next().and_then(Result::ok);
        let v = fields.nth(col - 1).and_then(Result::ok);
        let (Some(t), Some(v)) = (t, v) else {
            return Err(SimError::Io {
                path: path.display().to_string(),
                source: std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("line {}: not numbers in columns 1 and {}", n + 1, col + 1),
                ),
            });
        };
        let (k, since) = plan.locate(t);
        if since > plan.settle * (1.0 + 1e-12) && v.is_finite() {
            acc[k].push(v);
        }
    }
    Ok(())
}

/// The step of `plan` whose velocity is nearest `u` (m/s).
#[must_use]
pub fn nearest_step(plan: &Plan, u: f64) -> usize {
    (0..plan.steps)
        .min_by(|&a, &b| {
            (plan.velocity(a) - u)
                .abs()
                .total_cmp(&(plan.velocity(b) - u).abs())
        })
        .unwrap_or(0)
}

/// The gas snapshots (`gas.pvd`) of step `k` of `plan` after its settling time, as
/// `(bed time, file)`; none when the run wrote no gas fields then.
pub fn step_gas_snapshots(
    dir: &Path,
    plan: &Plan,
    k: usize,
) -> Result<Vec<(f64, std::path::PathBuf)>, SimError> {
    let pvd = dir.join(crate::layout::GAS_PVD);
    if !pvd.exists() {
        return Ok(Vec::new());
    }
    let t0 = k as f64 * plan.hold + plan.settle;
    let t1 = (k + 1) as f64 * plan.hold;
    let slack = 1e-9 * t1.max(1.0);
    Ok(crate::vtk::read_pvd(&pvd)?
        .into_iter()
        .filter(|(t, _)| *t > t0 + slack && *t <= t1 + slack)
        .map(|(t, f)| (t, dir.join(f)))
        .collect())
}

/// The defluidization curve of the run in `dir`: per step of `plan`, the mean and
/// standard deviation of Δp (`pressure_drop.csv`, every fluid step) and the mean bed
/// height (`diagnostics.csv`) after the settling time. Refuses a run that has not
/// reached the end of every step's settling time with a sample of both.
pub fn step_stats(dir: &Path, plan: &Plan) -> Result<Vec<StepStats>, SimError> {
    let mut dp = vec![Running::default(); plan.steps];
    let mut height = vec![Running::default(); plan.steps];
    accumulate(&dir.join(crate::layout::PRESSURE_DROP), 1, plan, &mut dp)?;
    accumulate(&dir.join(crate::layout::DIAGNOSTICS), 2, plan, &mut height)?;
    (0..plan.steps)
        .map(|k| {
            if dp[k].n == 0 || height[k].n == 0 {
                return Err(SimError::RunFolder {
                    path: dir.display().to_string(),
                    why: format!(
                        "step {} of {} (U = {} m/s, from t = {} s) has {} pressure-drop and {} diagnostics rows after its settling time: finish the run (fluidbed run --resume) or write diagnostics more often than --hold - --settle",
                        k + 1,
                        plan.steps,
                        plan.velocity(k),
                        k as f64 * plan.hold,
                        dp[k].n,
                        height[k].n
                    ),
                });
            }
            Ok(StepStats {
                u_superficial: plan.velocity(k),
                dp_mean: dp[k].mean,
                dp_std: dp[k].std(),
                bed_height: height[k].mean,
                samples: dp[k].n,
            })
        })
        .collect()
}

/// Writes the curve as [`CURVE_CSV`] ([`CURVE_HEADER`], one row per step) into `dir`.
pub fn write_curve(dir: &Path, curve: &[StepStats]) -> Result<(), SimError> {
    let mut text = format!("{CURVE_HEADER}\n");
    for s in curve {
        text += &format!(
            "{},{},{},{}\n",
            s.u_superficial, s.dp_mean, s.dp_std, s.bed_height
        );
    }
    crate::io::write_atomic(&dir.join(CURVE_CSV), text)
}

/// Writes the plan file into `dir`.
pub fn write_plan(dir: &Path, plan: &PlanFile) -> Result<(), SimError> {
    let text = serde_json::to_string_pretty(plan).expect("a plan serialises");
    crate::io::write_atomic(&dir.join(PLAN_FILE), text)
}

/// The plan file of `dir`, `None` when the folder holds no defluidization run.
pub fn read_plan(dir: &Path) -> Result<Option<PlanFile>, SimError> {
    let path = dir.join(PLAN_FILE);
    match std::fs::read_to_string(&path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(io_err(&path)(e)),
        Ok(text) => {
            let plan: PlanFile = serde_json::from_str(&text).map_err(|e| SimError::Io {
                path: path.display().to_string(),
                source: std::io::Error::new(std::io::ErrorKind::InvalidData, e.to_string()),
            })?;
            plan.plan.validate()?;
            Ok(Some(plan))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> Plan {
        Plan {
            from: 3.2,
            to: 0.2,
            steps: 20,
            hold: 10.0,
            settle: 2.0,
        }
    }

    #[test]
    fn the_plan_steps_down_in_equal_steps_and_refuses_bad_options() {
        let p = plan();
        p.validate().unwrap();
        assert_eq!((p.velocity(0), p.velocity(19)), (3.2, 0.2));
        assert!((p.velocity(1) - (3.2 - 3.0 / 19.0)).abs() < 1e-12);
        assert_eq!(p.duration(), 200.0);
        for (bad, key) in [
            (Plan { to: 0.0, ..p }, "--to"),
            (Plan { from: 0.1, ..p }, "--from"),
            (Plan { steps: 1, ..p }, "--steps"),
            (Plan { settle: 0.0, ..p }, "--settle"),
            (Plan { hold: 2.0, ..p }, "--hold"),
            (
                Plan {
                    hold: f64::NAN,
                    ..p
                },
                "--to",
            ),
        ] {
            let e = bad.validate().unwrap_err().to_string();
            assert!(e.starts_with(key), "{key}: {e}");
        }
    }

    #[test]
    fn the_step_nearest_a_velocity_and_its_snapshots() {
        let p = plan();
        // 3.2 down to 0.2 m/s in 20 steps: 1.75 lies nearest step 9 (1.7789 m/s).
        assert_eq!(nearest_step(&p, 1.75), 9);
        assert_eq!(nearest_step(&p, 9.0), 0);
        assert_eq!(nearest_step(&p, 0.0), 19);
        let dir = std::env::temp_dir().join(format!("fb-defl-snaps-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(step_gas_snapshots(&dir, &p, 9).unwrap().is_empty());
        // Snapshots every 1 s: step 9 spans 90-100 s, settled after 92 s.
        let entries: Vec<(f64, String)> = (0..=200)
            .map(|i| (f64::from(i), format!("vtk/gas_{i}.vti")))
            .collect();
        crate::vtk::write_pvd(&dir.join(crate::layout::GAS_PVD), &entries).unwrap();
        let got = step_gas_snapshots(&dir, &p, 9).unwrap();
        let times: Vec<f64> = got.iter().map(|(t, _)| *t).collect();
        assert_eq!(times, (93..=100).map(f64::from).collect::<Vec<_>>());
        assert_eq!(got[0].1, dir.join("vtk/gas_93.vti"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_scene_follows_the_plan_and_rows_find_their_step() {
        let p = plan();
        let s = p.scene(&Scene::default()).unwrap();
        assert_eq!(s.time.t_end, 200.0);
        // The seed's jet: 3.2 m/s superficial is 48 m/s through the 10 mm orifice.
        assert!((s.inlet_face_velocity(0, 0.0) - 48.0).abs() < 1e-12);
        assert!((s.inlet_face_velocity(0, 195.0) - 3.0).abs() < 1e-12);
        assert_eq!(
            s.inlet_face_velocity(0, 10.5),
            s.inlet_face_velocity(0, 19.9)
        );
        assert_eq!(p.locate(10.0).0, 0, "a row at a step's end belongs to it");
        assert_eq!(p.locate(10.00001).0, 1);
        assert_eq!(p.locate(250.0).0, 19);
    }

    #[test]
    fn the_seed_s_defluidization_is_costed_as_one_run_within_the_limits() {
        let e = plan().scene(&Scene::default()).unwrap().cost();
        assert_eq!(e.fluid_steps, 20_000_000);
        let hours = (e.run_seconds + e.preparation_seconds) / 3600.0;
        assert!((4.0..12.0).contains(&hours), "{hours} h");
        e.check(&crate::cost::LIMITS).unwrap();
    }
}
