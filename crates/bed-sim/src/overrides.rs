//! Changes to a scene given on the command line (or by a study): the common physics
//! knobs by name, and any key by its dotted name.

use crate::{Scene, SceneError};
use dem_contact::ContactLaw;

/// The common overrides of a run; `None` keeps the scene's value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// Drag model name (`coupling.drag.model`).
    pub drag: Option<String>,
    /// Coefficient of restitution (`contact.restitution`).
    pub restitution: Option<f64>,
    /// Coulomb friction coefficient (`contact.friction`).
    pub friction: Option<f64>,
    /// Normal spring stiffness (N/m, `contact.k_n`, linear law only).
    pub k_n: Option<f64>,
    /// Porosity scheme name (`coupling.porosity`).
    pub porosity: Option<String>,
    /// End of the run (s, `time.t_end`).
    pub t_end: Option<f64>,
    /// Start of the statistics window (s, `time.t_startup`).
    pub t_startup: Option<f64>,
    /// Any other keys, `(dotted key, value)`, applied last.
    pub set: Vec<(String, String)>,
}

impl Scene {
    /// The scene with `o` applied, validated as a whole at the end (so `t_end` and
    /// `t_startup` may move together, given by name or by key). An error names the key and what is allowed.
    pub fn with_overrides(&self, o: &Overrides) -> Result<Scene, SceneError> {
        let mut doc = self.clone();
        if let Some(d) = &o.drag {
            doc.coupling.drag =
                d.parse().map_err(
                    |e: drag_correlations::UnknownModelError| SceneError::Range {
                        key: "coupling.drag.model",
                        value: d.clone(),
                        allowed: e.to_string(),
                    },
                )?;
        }
        if let Some(p) = &o.porosity {
            doc.coupling.porosity = match p.as_str() {
                "centre-count" => coupling::PorosityScheme::CentreCount,
                "cloud-in-cell" => coupling::PorosityScheme::CloudInCell,
                other => {
                    return Err(SceneError::Range {
                        key: "coupling.porosity",
                        value: other.to_string(),
                        allowed: "centre-count or cloud-in-cell".into(),
                    });
                }
            };
        }
        if let Some(t) = o.t_end {
            doc.time.t_end = t;
            let startup_given =
                o.t_startup.is_some() || o.set.iter().any(|(k, _)| k == "time.t_startup");
            if !startup_given && t > 0.0 && doc.time.t_startup >= t {
                return Err(SceneError::Range {
                    key: "time.t_end",
                    value: t.to_string(),
                    allowed: format!(
                        "after time.t_startup = {} s, where the statistics window starts: give a later t_end, or an earlier t_startup (--t-startup) with it",
                        doc.time.t_startup
                    ),
                });
            }
        }
        if let Some(t) = o.t_startup {
            doc.time.t_startup = t;
        }
        set_contact(&mut doc.contact.law, o)?;
        // Validated once, with the named overrides and the keys together.
        doc.with_keys(&o.set)
    }
}

fn set_contact(law: &mut ContactLaw, o: &Overrides) -> Result<(), SceneError> {
    match law {
        ContactLaw::Linear(l) => {
            l.restitution = o.restitution.unwrap_or(l.restitution);
            l.friction = o.friction.unwrap_or(l.friction);
            l.k_n = o.k_n.unwrap_or(l.k_n);
        }
        ContactLaw::HertzMindlin(h) => {
            h.restitution = o.restitution.unwrap_or(h.restitution);
            h.friction = o.friction.unwrap_or(h.friction);
            if let Some(k) = o.k_n {
                return Err(SceneError::Range {
                    key: "contact.k_n",
                    value: k.to_string(),
                    allowed: "no k_n: the scene's contact law is hertz-mindlin (set contact.youngs_modulus instead)".into(),
                });
            }
        }
    }
    Ok(())
}
