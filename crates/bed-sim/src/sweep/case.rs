//! Running one case of a sweep (or skipping a finished one, or resuming a stopped one),
//! its packed bed shared safely between processes, the cost of a whole sweep, and the
//! comparison of two run folders with wall-time fields aside.

use super::{Case, SweepError};
use crate::cost::Limits;
use crate::io::{Summary, io_err};
use crate::layout::{self, CHECKPOINT, SCENE, SUMMARY};
use crate::{Diagnostics, Par, Scene, SimError, Simulation};
use std::path::{Path, PathBuf};

/// Where a case's folder stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CaseState {
    /// Its `summary.json` is written: the run ended.
    Finished,
    /// It has a `checkpoint.bin` and no summary: stopped or killed, resumable.
    Stopped,
    /// Nothing to resume (no folder, or killed before its first checkpoint).
    Fresh,
}

/// The state of the case folder `dir`.
#[must_use]
pub fn case_state(dir: &Path) -> CaseState {
    if dir.join(SUMMARY).is_file() {
        CaseState::Finished
    } else if dir.join(CHECKPOINT).is_file() {
        CaseState::Stopped
    } else {
        CaseState::Fresh
    }
}

/// What [`run_case`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseOutcome {
    /// It was finished already; nothing was touched.
    Finished,
    /// It ran from its packed bed.
    Ran(Box<Summary>),
    /// It resumed from its checkpoint.
    Resumed(Box<Summary>),
}

/// Runs `case` into `out/<case.folder>` as `fluidbed run` would, its packed bed from
/// (or prepared into) `beds`: a finished case is left untouched, a stopped one resumes
/// from its `checkpoint.bin` bit for bit, a fresh one runs (the files of one killed
/// before its first checkpoint are replaced). A folder whose `scene.toml` is not the
/// case's is refused, naming the keys that differ.
pub fn run_case(
    out: &Path,
    case: &Case,
    beds: &Path,
    par: Par,
    progress: impl FnMut(&Diagnostics, &Simulation),
) -> Result<CaseOutcome, SimError> {
    let dir = out.join(&case.folder);
    match case_state(&dir) {
        CaseState::Finished => {
            check_case_scene(&dir, case)?;
            Ok(CaseOutcome::Finished)
        }
        CaseState::Stopped => {
            check_case_scene(&dir, case)?;
            let s = crate::resume_run(&dir, None, par, progress)?;
            Ok(CaseOutcome::Resumed(Box::new(s)))
        }
        CaseState::Fresh => {
            layout::prepare_out_dir(&dir, true)?;
            let (bed, _) = crate::prepared_bed(&case.scene, beds, par)?;
            let s = crate::run_scene(&case.scene, bed, Some(&dir), par, progress)?;
            Ok(CaseOutcome::Ran(Box::new(s)))
        }
    }
}

/// Refuses a case folder whose `scene.toml` is not the case's scene.
fn check_case_scene(dir: &Path, case: &Case) -> Result<(), SimError> {
    let path = dir.join(SCENE);
    let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
    let folder = Scene::from_toml(&text)?;
    if folder == case.scene {
        return Ok(());
    }
    Err(SimError::RunFolder {
        path: dir.display().to_string(),
        why: format!(
            "holds another run: its scene.toml differs from case {}'s scene in {}; nothing was changed (move the folder away to run the case)",
            case.index,
            crate::keys::differing_keys(&folder, &case.scene).join(", ")
        ),
    })
}

/// The path of `scene`'s prepared bed in `beds` (as [`crate::prepared_bed`] names it).
#[must_use]
pub fn bed_path(scene: &Scene, beds: &Path) -> PathBuf {
    beds.join(format!("bed-{}.csv", scene.bed_key()))
}

/// The estimated cost of a whole sweep (one core).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepCost {
    /// Cases.
    pub cases: usize,
    /// Distinct packed beds (by [`Scene::bed_key`]).
    pub beds: usize,
    /// Estimated wall time of every case's run on one core, added (s).
    pub run_seconds: f64,
    /// Estimated wall time of every distinct bed's preparation on one core, at most (s).
    pub preparation_seconds: f64,
    /// Bytes written.
    pub output_bytes: f64,
    /// Files written.
    pub files: u64,
}

/// The cost of `cases` from [`Scene::cost`]: every run, each distinct bed's
/// preparation once, their files and bytes.
#[must_use]
pub fn sweep_cost(cases: &[Case]) -> SweepCost {
    let mut keys: Vec<String> = Vec::new();
    let mut c = SweepCost {
        cases: cases.len(),
        beds: 0,
        run_seconds: 0.0,
        preparation_seconds: 0.0,
        output_bytes: 0.0,
        files: 2,
    };
    for case in cases {
        let e = case.scene.cost();
        c.run_seconds += e.run_seconds;
        c.output_bytes += e.output_bytes;
        c.files += e.files;
        let key = case.scene.bed_key();
        if !keys.contains(&key) {
            keys.push(key);
            c.preparation_seconds += e.preparation_seconds;
        }
    }
    c.beds = keys.len();
    c
}

impl SweepCost {
    /// One line for the user, with the wall time spread over `jobs` cases at a time.
    #[must_use]
    pub fn describe(&self, jobs: usize) -> String {
        let wall = self.run_seconds + self.preparation_seconds;
        format!(
            "sweep estimate: {} cases, {} packed beds: about {} on one core in all (runs {}, preparations at most {}), about {} with {} at a time; {} files, {:.2} GB written",
            self.cases,
            self.beds,
            crate::cost::hours(wall),
            crate::cost::hours(self.run_seconds),
            crate::cost::hours(self.preparation_seconds),
            crate::cost::hours(wall / jobs.clamp(1, self.cases.max(1)) as f64),
            jobs.clamp(1, self.cases.max(1)),
            self.files,
            self.output_bytes / 1e9
        )
    }

    /// Refuses a sweep over `limits` (core time, bytes, files), naming the limit.
    pub fn check(&self, limits: &Limits) -> Result<(), SweepError> {
        let wall = self.run_seconds + self.preparation_seconds;
        match limits.exceeded("sweep", wall, self.output_bytes, self.files) {
            None => Ok(()),
            Some(what) => Err(SweepError::Sim(SimError::TooCostly(format!(
                "{what}; {}. Sweep fewer values or replicas, shorten --t-end, raise output intervals, or pass --force to run it anyway",
                self.describe(1)
            )))),
        }
    }
}

/// The files (paths relative to the folders) that differ between run folders `a` and
/// `b`, or that only one has, with the wall-time fields aside: `wall_seconds` and
/// `ledger.wall` of `summary.json`, and the wall times recorded in `checkpoint.bin`
/// (the run's and its phases'). Every other byte
/// counts. Empty for two runs of the same case.
pub fn differing_run_files(a: &Path, b: &Path) -> Result<Vec<String>, SimError> {
    let (fa, fb) = (files_under(a, a)?, files_under(b, b)?);
    let mut out: Vec<String> = fa
        .iter()
        .filter(|f| !fb.contains(f))
        .chain(fb.iter().filter(|f| !fa.contains(f)))
        .cloned()
        .collect();
    for f in fa.iter().filter(|f| fb.contains(f)) {
        let (pa, pb) = (a.join(f), b.join(f));
        let same = match f.as_str() {
            SUMMARY => summary_sans_wall(&pa)? == summary_sans_wall(&pb)?,
            CHECKPOINT => checkpoint_sans_wall(&pa)? == checkpoint_sans_wall(&pb)?,
            _ => {
                std::fs::read(&pa).map_err(io_err(&pa))?
                    == std::fs::read(&pb).map_err(io_err(&pb))?
            }
        };
        if !same {
            out.push(f.clone());
        }
    }
    out.sort();
    Ok(out)
}

/// Every file under `dir`, relative to `root`, `/`-separated, sorted.
fn files_under(root: &Path, dir: &Path) -> Result<Vec<String>, SimError> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).map_err(io_err(dir))? {
        let p = e.map_err(io_err(dir))?.path();
        if p.is_dir() {
            out.extend(files_under(root, &p)?);
        } else {
            let rel = p.strip_prefix(root).unwrap_or(&p);
            let parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            out.push(parts.join("/"));
        }
    }
    out.sort();
    Ok(out)
}

fn summary_sans_wall(path: &Path) -> Result<serde_json::Value, SimError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    let mut v: serde_json::Value = serde_json::from_str(&text).map_err(|e| SimError::Io {
        path: path.display().to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e),
    })?;
    if let Some(m) = v.as_object_mut() {
        m.remove("wall_seconds");
    }
    if let Some(m) = v.get_mut("ledger").and_then(|l| l.as_object_mut()) {
        m.remove("wall");
    }
    Ok(v)
}

fn checkpoint_sans_wall(path: &Path) -> Result<Vec<u8>, SimError> {
    let mut body = crate::checkpoint::read(path)?;
    body.progress.wall_before = 0.0;
    body.progress.ledger.phases = crate::PhaseSeconds::default();
    Ok(postcard::to_allocvec(&body).expect("a checkpoint serialises"))
}
