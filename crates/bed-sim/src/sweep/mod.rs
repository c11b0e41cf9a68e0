//! Sweeps: the grid (Cartesian product) of values of any scene keys, times replicas that
//! differ only in the lattice jitter seed. Each case is a run of the scene with the
//! case's keys set, exactly as `fluidbed run SCENE --set KEY=VALUE ... --set
//! particles.seed=SEED` would make it, in its own folder of the sweep's folder; the
//! folder's `cases.toml` and `cases.csv` list the cases ([`index`]). [`case`] runs one
//! case (or skips or resumes it); [`crate::ensemble`] gives the statistics over replicas.

pub mod case;
pub mod index;

use crate::{Overrides, Scene, SceneError, SimError};

/// Most cases a sweep may have (settings × replicas).
pub const MAX_CASES: usize = 10_000;
/// Most replicas per setting.
pub const MAX_REPLICAS: usize = 1000;
/// Longest value text kept in a case's folder name (characters).
const MAX_NAME_VALUE: usize = 40;

/// One swept key and its values, as given: `--set contact.k_n=1.28e5,1.28e6`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepKey {
    /// The dotted scene key, e.g. `contact.k_n`.
    pub key: String,
    /// Its values, each as written in a scene file.
    pub values: Vec<String>,
}

impl SweepKey {
    /// Parses `KEY=V1,V2,...`; refuses a missing `=`, an empty key, an empty list or
    /// value, and a value given twice.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bad = |why: String| SweepError::BadSet {
            text: text.to_string(),
            why,
        };
        let (key, list) = text
            .split_once('=')
            .ok_or_else(|| bad("not KEY=V1,V2,...".into()))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(bad("no key before '='".into()));
        }
        if list.trim().is_empty() {
            return Err(bad(format!("no values for {key}: give at least one")));
        }
        let values: Vec<String> = list.split(',').map(|v| v.trim().to_string()).collect();
        if let Some(k) = values.iter().position(String::is_empty) {
            return Err(bad(format!(
                "value {} of {key} is empty (a stray comma?)",
                k + 1
            )));
        }
        for (k, v) in values.iter().enumerate() {
            if values[..k].contains(v) {
                return Err(bad(format!("{key}: the value {v} is given twice")));
            }
        }
        Ok(Self {
            key: key.to_string(),
            values,
        })
    }
}

/// A sweep: the base scene, the swept keys, the replicas and the run-wide times.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The scene every case starts from.
    pub scene: Scene,
    /// The swept keys, the first varying slowest.
    pub keys: Vec<SweepKey>,
    /// Replicas per setting (each its own lattice jitter seed).
    pub replicas: usize,
    /// `time.t_end` of every case (s), as `--t-end`; the scene's when `None`.
    pub t_end: Option<f64>,
    /// `time.t_startup` of every case (s), as `--t-startup`; the scene's when `None`.
    pub t_startup: Option<f64>,
}

/// One case of a sweep: a setting (one value of each key) and a replica.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Index in the sweep (the Slurm array index): `setting * replicas + replica`.
    pub index: usize,
    /// Index of its setting (the combination of key values).
    pub setting: usize,
    /// Replica within the setting; replica 0 keeps the setting's own seed.
    pub replica: usize,
    /// Its lattice jitter seed (`particles.seed`), see [`replica_seed`].
    pub seed: u64,
    /// The setting's `(key, value)` pairs, in the sweep's key order.
    pub keys: Vec<(String, String)>,
    /// Its folder's name inside the sweep's folder.
    pub folder: String,
    /// The scene it runs.
    pub scene: Scene,
}

impl Case {
    /// The overrides that make this case's scene from the base scene, as `fluidbed
    /// run` applies them: `--t-end`, `--t-startup`, every key, then `particles.seed`.
    #[must_use]
    pub fn overrides(&self, spec: &SweepSpec) -> Overrides {
        let mut set = self.keys.clone();
        set.push(("particles.seed".into(), self.seed.to_string()));
        Overrides {
            t_end: spec.t_end,
            t_startup: spec.t_startup,
            set,
            ..Overrides::default()
        }
    }
}

/// Errors of a sweep, naming the option, the key and value, and what is allowed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A `--set` that is not `KEY=V1,V2,...`.
    #[error("--set {text}: {why}")]
    BadSet {
        /// The option's text.
        text: String,
        /// What is wrong.
        why: String,
    },
    /// A key given by two `--set`s.
    #[error(
        "--set {key}: the key is swept twice; give all its values in one --set {key}=V1,V2,..."
    )]
    DuplicateKey {
        /// The key.
        key: String,
    },
    /// An unknown key, or a value that does not parse as the key's type.
    #[error("--set {key}={value}: {why}")]
    BadValue {
        /// The key.
        key: String,
        /// The value.
        value: String,
        /// What is wrong and what is allowed.
        why: String,
    },
    /// A combination of values the scene refuses, each value being valid alone.
    #[error("the setting {setting}: {source}")]
    BadSetting {
        /// The setting, `key=value, ...`.
        setting: String,
        /// The scene's reason.
        source: SceneError,
    },
    /// A replica count out of range.
    #[error("--replicas {0}: 1 to {MAX_REPLICAS}")]
    Replicas(usize),
    /// More cases than [`MAX_CASES`].
    #[error(
        "{settings} settings x {replicas} replicas = {cases} cases, more than the limit of {MAX_CASES}: sweep fewer values or replicas"
    )]
    TooManyCases {
        /// Settings (product of the value counts; saturated).
        settings: usize,
        /// Replicas.
        replicas: usize,
        /// Cases (saturated).
        cases: usize,
    },
    /// A case index out of range.
    #[error("--case {index}: the sweep has cases 0 to {last}")]
    NoCase {
        /// The index given.
        index: usize,
        /// The last case's index.
        last: usize,
    },
    /// The sweep folder holds another sweep.
    #[error(
        "{path} holds another sweep: {}; nothing was changed. Repeat the command that made it, or use another --out",
        differences.join("; ")
    )]
    Changed {
        /// Its `cases.toml`.
        path: String,
        /// What differs, each naming the option or key and both values.
        differences: Vec<String>,
    },
    /// A run's error (a folder, a file, the simulation).
    #[error(transparent)]
    Sim(#[from] SimError),
}

impl SweepSpec {
    /// Every case, in index order (the first key varying slowest, replicas innermost),
    /// each scene built and validated. Refused, before any scene is built: a replica
    /// count out of range, a key given twice and too many cases; then, naming the key and
    /// value, a value the scene refuses alone; then a combination it refuses.
    pub fn cases(&self) -> Result<Vec<Case>, SweepError> {
        if self.replicas == 0 || self.replicas > MAX_REPLICAS {
            return Err(SweepError::Replicas(self.replicas));
        }
        for (k, key) in self.keys.iter().enumerate() {
            if self.keys[..k].iter().any(|o| o.key == key.key) {
                return Err(SweepError::DuplicateKey {
                    key: key.key.clone(),
                });
            }
        }
        let settings = self.settings_count()?;
        self.check_values()?;
        let names = short_names(&self.keys);
        let width = (settings * self.replicas - 1).to_string().len().max(3);
        let mut cases = Vec::with_capacity(settings * self.replicas);
        for setting in 0..settings {
            let keys = self.setting_keys(setting);
            let described = describe(&keys);
            let own = self
                .scene
                .with_overrides(&self.overrides(keys.clone()))
                .map_err(|source| SweepError::BadSetting {
                    setting: described.clone(),
                    source,
                })?;
            for replica in 0..self.replicas {
                let index = setting * self.replicas + replica;
                let mut case = Case {
                    index,
                    setting,
                    replica,
                    seed: replica_seed(own.particles.seed, replica),
                    folder: folder_name(index, width, &names, &keys, replica),
                    keys: keys.clone(),
                    scene: own.clone(),
                };
                case.scene =
                    self.scene
                        .with_overrides(&case.overrides(self))
                        .map_err(|source| SweepError::BadSetting {
                            setting: format!("{described}, particles.seed={}", case.seed),
                            source,
                        })?;
                cases.push(case);
            }
        }
        Ok(cases)
    }

    /// The number of settings, refused over [`MAX_CASES`] cases (counted without
    /// overflow).
    fn settings_count(&self) -> Result<usize, SweepError> {
        let settings = self
            .keys
            .iter()
            .try_fold(1usize, |n, k| n.checked_mul(k.values.len()));
        let cases = settings.and_then(|s| s.checked_mul(self.replicas));
        match (settings, cases) {
            (Some(s), Some(c)) if c <= MAX_CASES => Ok(s),
            _ => Err(SweepError::TooManyCases {
                settings: settings.unwrap_or(usize::MAX),
                replicas: self.replicas,
                cases: cases.unwrap_or(usize::MAX),
            }),
        }
    }

    /// Each value alone, so that an unknown key or a value that does not parse as the
    /// key's type is named as such; a value out of range is left to its settings (it
    /// may be valid only together with another key, as `t_end` with `t_startup`).
    fn check_values(&self) -> Result<(), SweepError> {
        for k in &self.keys {
            for v in &k.values {
                let o = self.overrides(vec![(k.key.clone(), v.clone())]);
                let why = match self.scene.with_overrides(&o) {
                    Err(e @ SceneError::UnknownKey { .. }) => e.to_string(),
                    Err(SceneError::Range {
                        key: "--set",
                        allowed,
                        ..
                    }) => allowed,
                    _ => continue,
                };
                return Err(SweepError::BadValue {
                    key: k.key.clone(),
                    value: v.clone(),
                    why,
                });
            }
        }
        Ok(())
    }

    fn overrides(&self, set: Vec<(String, String)>) -> Overrides {
        Overrides {
            t_end: self.t_end,
            t_startup: self.t_startup,
            set,
            ..Overrides::default()
        }
    }

    /// The `(key, value)` pairs of setting `s` (mixed radix, the last key fastest).
    fn setting_keys(&self, mut s: usize) -> Vec<(String, String)> {
        let mut out = vec![(String::new(), String::new()); self.keys.len()];
        for (slot, k) in out.iter_mut().zip(&self.keys).rev() {
            let n = k.values.len();
            *slot = (k.key.clone(), k.values[s % n].clone());
            s /= n;
        }
        out
    }
}

/// `key=value, key=value` (or `the scene` for none).
#[must_use]
pub fn describe(keys: &[(String, String)]) -> String {
    if keys.is_empty() {
        return "the scene".into();
    }
    keys.iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The lattice jitter seed of `replica` of a setting whose scene has `seed`: replica 0
/// keeps `seed`, replica r > 0 the SplitMix64 hash of `seed + r · φ` (φ the 64-bit
/// golden ratio) cut to 63 bits, so that it is a TOML integer. Deterministic, and
/// distinct replicas get unrelated jitters.
#[must_use]
pub fn replica_seed(seed: u64, replica: usize) -> u64 {
    if replica == 0 {
        return seed;
    }
    let mut z = seed.wrapping_add((replica as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) >> 1
}

/// The name of each key in folder names and labels: its last dotted part (`k_n`), or
/// the whole key where two swept keys share the last part (`inlets.0.velocity`).
#[must_use]
pub fn short_names(keys: &[SweepKey]) -> Vec<String> {
    let last = |k: &str| k.rsplit('.').next().unwrap_or(k).to_string();
    keys.iter()
        .map(|k| {
            let short = last(&k.key);
            let shared = keys.iter().filter(|o| last(&o.key) == short).count() > 1;
            if shared { k.key.clone() } else { short }
        })
        .collect()
}

/// `<index>-<key>=<value>-...-r<replica>`, e.g. `003-model=ehkl-r1`, with characters
/// other than letters, digits and `.+=_` replaced by `_`: readable, unique by its index,
/// and safe on any file system.
fn folder_name(
    index: usize,
    width: usize,
    names: &[String],
    keys: &[(String, String)],
    replica: usize,
) -> String {
    let safe = |s: &str| -> String {
        s.chars()
            .take(MAX_NAME_VALUE)
            .map(|c| {
                if c.is_ascii_alphanumeric() || ".+=_".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    };
    let mut name = format!("{index:0width$}");
    for (n, (_, v)) in names.iter().zip(keys) {
        name.push_str(&format!("-{}={}", safe(n), safe(v)));
    }
    name.push_str(&format!("-r{replica}"));
    name
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(keys: &[&str], replicas: usize) -> SweepSpec {
        SweepSpec {
            scene: Scene::default(),
            keys: keys.iter().map(|k| SweepKey::parse(k).unwrap()).collect(),
            replicas,
            t_end: Some(0.01),
            t_startup: Some(0.0),
        }
    }

    #[test]
    fn the_grid_is_the_product_with_replicas_innermost() {
        let s = spec(
            &[
                "contact.k_n=1.28e5,1.28e6",
                "coupling.drag.model=gidaspow,ehkl,di-felice",
            ],
            2,
        );
        let cases = s.cases().unwrap();
        assert_eq!(cases.len(), 12);
        let c = &cases[7];
        assert_eq!((c.index, c.setting, c.replica), (7, 3, 1));
        assert_eq!(c.keys[0], ("contact.k_n".into(), "1.28e6".into()));
        assert_eq!(c.keys[1], ("coupling.drag.model".into(), "gidaspow".into()));
        assert_eq!(c.folder, "007-k_n=1.28e6-model=gidaspow-r1");
        assert_eq!(c.scene.coupling.drag.to_string(), "gidaspow");
        assert_eq!(c.scene.time.t_end, 0.01);
        // The case's scene is exactly the run's: the base with its overrides.
        assert_eq!(
            c.scene,
            Scene::default().with_overrides(&c.overrides(&s)).unwrap()
        );
        // Replica 0 keeps the scene's seed; the others differ from it and each other,
        // and are the same for every setting.
        let seed = Scene::default().particles.seed;
        assert_eq!(cases[6].seed, seed);
        assert_ne!(c.seed, seed);
        assert_eq!(cases[1].seed, c.seed);
        assert_eq!(c.scene.particles.seed, c.seed);
        let seeds: std::collections::BTreeSet<u64> =
            (0..100).map(|r| replica_seed(seed, r)).collect();
        assert_eq!(seeds.len(), 100);
        assert!(seeds.iter().all(|&s| s <= i64::MAX as u64));
    }

    #[test]
    fn folder_names_are_unique_and_safe() {
        let s = spec(&["inlets.0.velocity=48,40", "bed.width=0.15"], 1);
        let cases = s.cases().unwrap();
        assert_eq!(cases[1].folder, "001-velocity=40-width=0.15-r0");
        let names = short_names(&[
            SweepKey::parse("a.v=1").unwrap(),
            SweepKey::parse("b.v=1").unwrap(),
        ]);
        assert_eq!(names, ["a.v", "b.v"]);
        let f = folder_name(3, 3, &["model".into()], &[("m".into(), "a/b c".into())], 0);
        assert_eq!(f, "003-model=a_b_c-r0");
        // No keys: replicas of the scene.
        let r = spec(&[], 3).cases().unwrap();
        assert_eq!(r[2].folder, "002-r2");
    }

    #[test]
    fn bad_input_names_the_key_value_and_range() {
        let err = |keys: &[&str], n: usize| spec(keys, n).cases().unwrap_err().to_string();
        for (text, want) in [
            ("contact.k_n", "KEY=V1"),
            ("contact.k_n=", "no values"),
            ("contact.k_n=1,,2", "value 2"),
            ("contact.k_n=1,1", "twice"),
            ("=1", "no key"),
        ] {
            let e = SweepKey::parse(text).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains("--set"), "{text}: {e}");
        }
        let e = err(&["nonsense.key=1"], 1);
        assert!(
            e.contains("nonsense.key") && e.contains("contact.k_n"),
            "{e}"
        );
        let e = err(&["contact.k_n=1e5,abc"], 1);
        assert!(
            e.contains("contact.k_n=abc") && e.contains("not a number"),
            "{e}"
        );
        let e = err(&["dem.steps_per_collision=20,1e9"], 1);
        assert!(e.contains("1e9") && e.contains("1000"), "{e}");
        assert!(err(&[], 0).contains("--replicas 0: 1 to 1000"));
        let e = err(&["contact.k_n=1,2", "contact.k_n=3"], 1);
        assert!(e.contains("twice"), "{e}");
        let many: Vec<String> = (0..200).map(|k| format!("{}", 1e5 + k as f64)).collect();
        let many = format!("contact.k_n={}", many.join(","));
        let e = err(&[&many], 100);
        assert!(e.contains("20000 cases") && e.contains("10000"), "{e}");
        // Valid alone, refused together: t_startup after t_end.
        let mut s = spec(&["time.t_end=0.01,0.2", "time.t_startup=0.005,0.1"], 1);
        s.t_end = None;
        s.t_startup = None;
        let e = s.cases().unwrap_err().to_string();
        assert!(
            e.contains("the setting time.t_end=0.01, time.t_startup=0.1"),
            "{e}"
        );
    }
}
