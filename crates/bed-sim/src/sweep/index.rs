//! The sweep folder's index: `cases.toml` (the sweep itself, its base scene and every
//! case) and `cases.csv` (one row per case), written once and checked on every later
//! command, so that a changed command is refused before it mixes two sweeps in one
//! folder.

use super::{Case, SweepError, SweepKey, SweepSpec};
use crate::io::io_err;
use crate::{Scene, SimError};
use std::path::Path;

/// The sweep's description and case list.
pub const INDEX_TOML: &str = "cases.toml";
/// One row per case: `index,folder,setting,replica,seed,<key>...`.
pub const INDEX_CSV: &str = "cases.csv";

/// Whether `dir` holds a sweep (its `cases.toml`).
#[must_use]
pub fn is_sweep(dir: &Path) -> bool {
    dir.join(INDEX_TOML).is_file()
}

/// What `cases.toml` holds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepIndex {
    /// Number of cases.
    pub cases: usize,
    /// Number of settings.
    pub settings: usize,
    /// Replicas per setting.
    pub replicas: usize,
    /// `--t-end` (s), if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_end: Option<f64>,
    /// `--t-startup` (s), if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_startup: Option<f64>,
    /// The swept keys and their values.
    #[serde(default)]
    pub keys: Vec<SweepKey>,
    /// Every case.
    pub case: Vec<CaseRow>,
    /// The base scene.
    pub scene: Scene,
}

/// One case as listed.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseRow {
    /// Its index.
    pub index: usize,
    /// Its folder in the sweep's folder.
    pub folder: String,
    /// Its setting.
    pub setting: usize,
    /// Its replica.
    pub replica: usize,
    /// Its lattice jitter seed.
    pub seed: u64,
    /// The setting's values, one per swept key in the sweep's order.
    pub values: Vec<String>,
}

impl SweepIndex {
    /// The index of `spec` and its `cases`.
    #[must_use]
    pub fn new(spec: &SweepSpec, cases: &[Case]) -> Self {
        Self {
            cases: cases.len(),
            settings: cases.len() / spec.replicas.max(1),
            replicas: spec.replicas,
            t_end: spec.t_end,
            t_startup: spec.t_startup,
            keys: spec.keys.clone(),
            case: cases
                .iter()
                .map(|c| CaseRow {
                    index: c.index,
                    folder: c.folder.clone(),
                    setting: c.setting,
                    replica: c.replica,
                    seed: c.seed,
                    values: c.keys.iter().map(|(_, v)| v.clone()).collect(),
                })
                .collect(),
            scene: spec.scene.clone(),
        }
    }

    /// The sweep it describes.
    #[must_use]
    pub fn spec(&self) -> SweepSpec {
        SweepSpec {
            scene: self.scene.clone(),
            keys: self.keys.clone(),
            replicas: self.replicas,
            t_end: self.t_end,
            t_startup: self.t_startup,
        }
    }

    /// Reads `DIR/cases.toml` (the base scene validated).
    pub fn read(dir: &Path) -> Result<Self, SimError> {
        let path = dir.join(INDEX_TOML);
        let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
        let bad = |why: String| SimError::RunFolder {
            path: path.display().to_string(),
            why,
        };
        let index: SweepIndex =
            toml::from_str(&text).map_err(|e| bad(format!("not a sweep's index: {e}")))?;
        index
            .scene
            .validate()
            .map_err(|e| bad(format!("its scene: {e}")))?;
        if index.case.len() != index.cases || index.settings * index.replicas != index.cases {
            return Err(bad(format!(
                "lists {} cases, not its {} settings x {} replicas",
                index.case.len(),
                index.settings,
                index.replicas
            )));
        }
        Ok(index)
    }

    /// The text of `cases.toml`.
    #[must_use]
    pub fn to_toml(&self) -> String {
        format!(
            "# fluidbed sweep: {} settings x {} replicas = {} cases. Each case's folder is a\n\
             # `fluidbed run` of [scene] with the case's values of [[keys]] and its seed as\n\
             # particles.seed (and t_end, t_startup when given).\n{}",
            self.settings,
            self.replicas,
            self.cases,
            toml::to_string(self).expect("an index serialises")
        )
    }

    /// The text of `cases.csv`.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut s = String::from("index,folder,setting,replica,seed");
        for k in &self.keys {
            s.push(',');
            s.push_str(&k.key);
        }
        s.push('\n');
        for c in &self.case {
            s.push_str(&format!(
                "{},{},{},{},{}",
                c.index, c.folder, c.setting, c.replica, c.seed
            ));
            for v in &c.values {
                s.push(',');
                s.push_str(v);
            }
            s.push('\n');
        }
        s
    }
}

/// Writes `DIR/cases.toml` and `DIR/cases.csv` for `spec`, or checks that those already
/// there are this sweep's: a folder of another sweep is refused, naming each
/// difference, and a folder holding a run is refused. Files already right are left as
/// they are (same bytes, same times). Safe when several processes (Slurm tasks) do it at
/// once: each writes a temporary file of its own and renames it.
pub fn write_or_check(dir: &Path, spec: &SweepSpec, cases: &[Case]) -> Result<(), SweepError> {
    let index = SweepIndex::new(spec, cases);
    let toml_path = dir.join(INDEX_TOML);
    let text = index.to_toml();
    if toml_path.exists() {
        let old = std::fs::read_to_string(&toml_path).map_err(io_err(&toml_path))?;
        if old != text {
            let stored = SweepIndex::read(dir)?;
            let mut differences = differences(&stored.spec(), spec);
            if differences.is_empty() {
                differences.push(
                    "the same sweep, its cases listed by another version of fluidbed (other folders or seeds)".into(),
                );
            }
            return Err(SweepError::Changed {
                path: toml_path.display().to_string(),
                differences,
            });
        }
    } else {
        if dir.exists() && !dir.is_dir() {
            return Err(folder(dir, "is a file, not a folder".into()));
        }
        if let Some(f) = crate::layout::run_file_in(dir) {
            return Err(folder(
                dir,
                format!("holds a run ({f}), not a sweep: use another --out"),
            ));
        }
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        write_own_tmp(&toml_path, &text)?;
    }
    let csv_path = dir.join(INDEX_CSV);
    let csv = index.to_csv();
    if std::fs::read_to_string(&csv_path).ok().as_deref() != Some(csv.as_str()) {
        write_own_tmp(&csv_path, &csv)?;
    }
    Ok(())
}

fn folder(dir: &Path, why: String) -> SweepError {
    SweepError::Sim(SimError::RunFolder {
        path: dir.display().to_string(),
        why,
    })
}

/// Writes `path` through a temporary file named after this process and a counter, then
/// renames it: processes writing the same file at once never mix their bytes.
pub(crate) fn write_own_tmp(path: &Path, text: &str) -> Result<(), SimError> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path
        .file_name()
        .map_or_else(String::new, |f| f.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.{}-{n}.tmp", std::process::id()));
    std::fs::write(&tmp, text).map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// What differs between the sweep `was` (in `cases.toml`) and `now`, each naming the
/// option or key and both values.
#[must_use]
pub fn differences(was: &SweepSpec, now: &SweepSpec) -> Vec<String> {
    let mut out = Vec::new();
    if was.replicas != now.replicas {
        out.push(format!(
            "--replicas {} in cases.toml, {} now",
            was.replicas, now.replicas
        ));
    }
    let opt = |t: Option<f64>| t.map_or("not given".to_string(), |t| t.to_string());
    for (name, a, b) in [
        ("--t-end", was.t_end, now.t_end),
        ("--t-startup", was.t_startup, now.t_startup),
    ] {
        if a != b {
            out.push(format!("{name} {} in cases.toml, {} now", opt(a), opt(b)));
        }
    }
    key_differences(&was.keys, &now.keys, &mut out);
    if was.scene != now.scene {
        out.push(scene_difference(&was.scene, &now.scene));
    }
    out
}

fn key_differences(was: &[SweepKey], now: &[SweepKey], out: &mut Vec<String>) {
    let names = |k: &[SweepKey]| k.iter().map(|k| k.key.clone()).collect::<Vec<_>>();
    let (wn, nn) = (names(was), names(now));
    for w in was {
        match now.iter().find(|n| n.key == w.key) {
            None => out.push(format!(
                "--set {}={} in cases.toml, not swept now",
                w.key,
                w.values.join(",")
            )),
            Some(n) if n.values != w.values => out.push(format!(
                "--set {}: {} in cases.toml, {} now",
                w.key,
                w.values.join(","),
                n.values.join(",")
            )),
            Some(_) => {}
        }
    }
    for n in now.iter().filter(|n| !wn.contains(&n.key)) {
        out.push(format!(
            "--set {}={} now, not swept in cases.toml",
            n.key,
            n.values.join(",")
        ));
    }
    let mut ws = wn.clone();
    let mut ns = nn.clone();
    ws.sort();
    ns.sort();
    if ws == ns && wn != nn {
        out.push(format!(
            "the order of the --set keys: {} in cases.toml, {} now",
            wn.join(", "),
            nn.join(", ")
        ));
    }
}

/// The base scenes' differing keys, with both values (at most five named).
fn scene_difference(was: &Scene, now: &Scene) -> String {
    let keys = crate::keys::differing_keys(was, now);
    let (mut a, mut b) = (
        toml::Value::try_from(was).expect("a scene serialises"),
        toml::Value::try_from(now).expect("a scene serialises"),
    );
    let mut shown: Vec<String> = keys
        .iter()
        .take(5)
        .map(|k| {
            let show = |v: Option<&mut toml::Value>| v.map_or("none".into(), |v| v.to_string());
            format!(
                "{k} = {} in cases.toml, {} now",
                show(crate::keys::lookup(&mut a, k)),
                show(crate::keys::lookup(&mut b, k))
            )
        })
        .collect();
    if keys.len() > 5 {
        shown.push(format!("{} more", keys.len() - 5));
    }
    format!("the scene: {}", shown.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(keys: &[&str]) -> SweepSpec {
        SweepSpec {
            scene: Scene::default(),
            keys: keys.iter().map(|k| SweepKey::parse(k).unwrap()).collect(),
            replicas: 2,
            t_end: Some(0.02),
            t_startup: Some(0.0),
        }
    }

    #[test]
    fn the_index_reads_back_as_written() {
        let s = spec(&["contact.k_n=1.28e5,1.28e6", "coupling.drag.model=ehkl"]);
        let cases = s.cases().unwrap();
        let index = SweepIndex::new(&s, &cases);
        let text = index.to_toml();
        let back: SweepIndex = toml::from_str(&text).unwrap();
        assert_eq!(back, index);
        assert_eq!(back.spec(), s);
        let csv = index.to_csv();
        let mut lines = csv.lines();
        assert_eq!(
            lines.next(),
            Some("index,folder,setting,replica,seed,contact.k_n,coupling.drag.model")
        );
        let row: Vec<&str> = lines.nth(3).unwrap().split(',').collect();
        assert_eq!(row[..4], ["3", "003-k_n=1.28e6-model=ehkl-r1", "1", "1"]);
        assert_eq!(row[4], cases[3].seed.to_string());
        assert_eq!(row[5..], ["1.28e6", "ehkl"]);
    }

    #[test]
    fn differences_name_the_option_and_both_values() {
        let a = spec(&["contact.k_n=1.28e5,1.28e6", "coupling.drag.model=ehkl"]);
        let mut b = spec(&["coupling.drag.model=ehkl", "contact.k_n=1.28e5,1.28e7"]);
        b.replicas = 3;
        b.t_end = None;
        b.t_startup = None;
        b.scene.set("gas.viscosity", "2e-5").unwrap();
        let d = differences(&a, &b).join("; ");
        for want in [
            "--replicas 2 in cases.toml, 3 now",
            "--t-end 0.02 in cases.toml, not given now",
            "--t-startup 0 in cases.toml, not given now",
            "--set contact.k_n: 1.28e5,1.28e6 in cases.toml, 1.28e5,1.28e7 now",
            "the order of the --set keys",
            "the scene: gas.viscosity = 0.000018 in cases.toml, 0.00002 now",
        ] {
            assert!(d.contains(want), "'{want}' not in {d}");
        }
        let c = spec(&["contact.k_n=1.28e5,1.28e6"]);
        let d = differences(&a, &c).join("; ");
        assert!(
            d.contains("--set coupling.drag.model=ehkl in cases.toml, not swept now"),
            "{d}"
        );
        assert!(differences(&a, &a).is_empty());
    }
}
