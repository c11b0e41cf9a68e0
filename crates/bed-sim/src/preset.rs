//! The speed–accuracy presets: bundles of scene keys (the fluid step, the DEM step, the
//! integrator, the grid) chosen for speed or for accuracy on the seed's bed
//! (docs/performance.md, "Speed–accuracy presets", has their measured cost and
//! effect). A preset is a whole scene ([`Scene::preset`]), the base of a scene file
//! (`preset = "NAME"`: the file's own keys win), or applied over any scene
//! ([`Scene::with_preset`], the CLI's `--preset`: the preset's keys win).

use crate::scene::{Scene, SceneError};

/// Names of the speed–accuracy presets of [`Scene::preset`].
pub const PRESETS: [&str; 5] = ["fast", "quick", "seed", "accurate", "fine"];

/// The keys a preset sets, as dotted scene keys with their values.
fn preset_keys(name: &str) -> Result<&'static [(&'static str, &'static str)], SceneError> {
    Ok(match name {
        "seed" => &[],
        "fast" => &[
            ("time.fluid_dt", "1e-4"),
            ("time.adaptive_gas_dt", "true"),
            ("contact.k_n", "1.28e4"),
            ("dem.steps_per_collision", "10"),
        ],
        "quick" => &[
            ("time.fluid_dt", "2e-5"),
            ("time.adaptive_gas_dt", "true"),
            ("dem.steps_per_collision", "10"),
            ("dem.integrator", "euler"),
        ],
        "accurate" => &[("time.fluid_dt", "5e-6"), ("dem.steps_per_collision", "40")],
        "fine" => &[
            ("time.fluid_dt", "5e-6"),
            ("dem.steps_per_collision", "40"),
            ("grid.nx", "30"),
            ("grid.ny", "90"),
        ],
        other => {
            return Err(SceneError::Range {
                key: "preset",
                value: other.to_string(),
                allowed: format!("one of {}", PRESETS.join(", ")),
            });
        }
    })
}

impl Scene {
    /// The seed's bed with one of the speed–accuracy presets (docs/performance.md has
    /// their measured cost and effect):
    /// - `seed`: the seed's settings ([`Scene::default`]);
    /// - `fast`: fluid step 1e-4 s with the adaptive gas step, soft springs (k_n 1.28e4
    ///   N/m, a tenth of the seed's), 10 DEM steps per collision time;
    /// - `quick`: fluid step 2e-5 s with the adaptive gas step, 10 DEM steps per collision
    ///   time, first-order Euler (the seed's integrator);
    /// - `accurate`: the seed's bed, grid and models with both time steps halved: fluid
    ///   step 5e-6 s, 40 DEM steps per collision time;
    /// - `fine`: fluid step 5e-6 s, 40 DEM steps per collision time, a 30 × 90 grid
    ///   (5 × 10 mm cells, still wider than a particle).
    ///
    /// Presets that change DEM settings change the bed key: each prepares (and caches)
    /// its own packed bed with its own settings.
    pub fn preset(name: &str) -> Result<Self, SceneError> {
        Self::default().with_preset(name)
    }

    /// This scene with the keys of preset `name` set over it (validated), every other
    /// key kept. The grid sizes of `fine` are the seed's bed's: on another bed, set
    /// `grid.nx`/`grid.ny` after it.
    pub fn with_preset(&self, name: &str) -> Result<Self, SceneError> {
        let keys: Vec<(String, String)> = preset_keys(name)?
            .iter()
            .map(|(k, v)| ((*k).to_string(), (*v).to_string()))
            .collect();
        self.with_keys(&keys)
    }

    /// The preset this scene is, key for key (`seed` for [`Scene::default`]), if any:
    /// how a sweep over a preset names its base scene.
    #[must_use]
    pub fn matching_preset(&self) -> Option<&'static str> {
        PRESETS
            .into_iter()
            .find(|p| Self::preset(p).is_ok_and(|s| s == *self))
    }
}

/// Takes the `preset` key out of a scene file's table `doc` and returns the scene the
/// file's keys apply to: `None` when the file names none (it is read as it is, its
/// missing keys from serde's defaults), otherwise the preset's scene, which the file's
/// keys overlay table by table (so such a file may give a table in part).
pub(crate) fn base_preset(doc: &mut toml::Table) -> Result<Option<Scene>, SceneError> {
    match doc.remove("preset") {
        None => Ok(None),
        Some(toml::Value::String(name)) => Scene::preset(&name).map(Some),
        Some(other) => Err(SceneError::Range {
            key: "preset",
            value: other.to_string(),
            allowed: format!("a string, one of {}", PRESETS.join(", ")),
        }),
    }
}
