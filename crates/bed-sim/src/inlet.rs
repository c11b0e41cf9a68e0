//! The scene's inlets: where on the bottom wall, and how fast the gas comes in, either
//! constant or following a schedule in bed time. The speed is given under one of two
//! names, never guessed from its size:
//!
//! - `velocity`: the **face velocity**, the gas speed through the orifice (upward volume
//!   flux per orifice area, m/s); the seed's jet is `velocity = 48.0`;
//! - `superficial`: the bed's **superficial velocity** this inlet gives, its volume flow
//!   over the bed's whole cross-section (m/s): `superficial = velocity × w / bed.width`,
//!   `w` the width of the bottom faces the inlet covers (the faces whose centres lie in
//!   `[x_min, x_max]`); the seed's jet is `superficial = 3.2` (48 × 0.01 / 0.15). An
//!   inlet limited through the depth (`z_min`, `z_max`) gives `velocity × (w × t_c) /
//!   (bed.width × bed.thickness)`, `t_c` the depth of the faces it covers: its patch
//!   area over the cross-section.
//!
//! Either is a number (constant) or a schedule table:
//!
//! ```toml
//! [[inlets]]
//! x_min = 0.07
//! x_max = 0.08
//! superficial = { interpolation = "steps", points = [{ t = 0.0, v = 3.2 }, { t = 10.0, v = 3.0 }] }
//! ```
//!
//! `linear` interpolates between the points, `steps` holds each point's value until the
//! next point's time; before the first point and after the last the end value holds.

use serde::{Deserialize, Serialize};

/// An inlet on the bottom wall: the faces whose centres lie in `[x_min, x_max]` (m)
/// and, through the depth, in `[z_min, z_max]` (m; the whole `bed.thickness` when not
/// given) blow gas upwards at `velocity`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawInlet", into = "RawInlet")]
pub struct InletSpec {
    /// Left end (m).
    pub x_min: f64,
    /// Right end (m).
    pub x_max: f64,
    /// Front end through the depth (m); `None`: z = 0 (scene key `z_min`, optional).
    pub z_min: Option<f64>,
    /// Back end through the depth (m); `None`: z = `bed.thickness` (scene key `z_max`,
    /// optional).
    pub z_max: Option<f64>,
    /// How fast, and under which meaning (face or superficial).
    pub velocity: InletVelocity,
}

/// An inlet's speed, by its meaning (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub enum InletVelocity {
    /// Scene key `velocity`: the face (jet) velocity through the orifice (m/s).
    Face(VelocityProfile),
    /// Scene key `superficial`: the inlet's volume flow over the bed's cross-section
    /// (m/s).
    Superficial(VelocityProfile),
}

/// A speed constant in time or following a schedule (m/s).
#[derive(Debug, Clone, PartialEq)]
pub enum VelocityProfile {
    /// The same speed at all times.
    Constant(f64),
    /// A speed that changes with bed time.
    Schedule(Schedule),
}

/// Points `(t, v)` in bed time and how to go between them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// Between the points: straight lines or held steps.
    pub interpolation: ScheduleInterpolation,
    /// The points, times strictly increasing (at least one).
    pub points: Vec<SchedulePoint>,
}

/// One point of a [`Schedule`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SchedulePoint {
    /// Bed time (s).
    pub t: f64,
    /// Speed from this time on (m/s), in the meaning of the key it is under.
    pub v: f64,
}

/// How a [`Schedule`] goes from one point to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScheduleInterpolation {
    /// Linear between neighbouring points.
    Linear,
    /// Each point's value held until the next point's time.
    Steps,
}

impl Schedule {
    /// The speed at bed time `t` (m/s): the end values beyond the ends; 0 for a
    /// schedule with no points (which validation refuses).
    #[must_use]
    pub fn at(&self, t: f64) -> f64 {
        let p = &self.points;
        // Points at or before t.
        let k = p.partition_point(|q| q.t <= t);
        match (k, p.len()) {
            (_, 0) => 0.0,
            (0, _) => p[0].v,
            (k, n) if k == n => p[n - 1].v,
            (k, _) => {
                let (a, b) = (p[k - 1], p[k]);
                match self.interpolation {
                    ScheduleInterpolation::Steps => a.v,
                    ScheduleInterpolation::Linear => a.v + (b.v - a.v) * (t - a.t) / (b.t - a.t),
                }
            }
        }
    }
}

impl VelocityProfile {
    /// The speed at bed time `t` (m/s).
    #[must_use]
    pub fn at(&self, t: f64) -> f64 {
        match self {
            VelocityProfile::Constant(v) => *v,
            VelocityProfile::Schedule(s) => s.at(t),
        }
    }

    /// Every value the profile takes at a point (the constant, or each point's `v`).
    pub(crate) fn values(&self) -> Vec<f64> {
        match self {
            VelocityProfile::Constant(v) => vec![*v],
            VelocityProfile::Schedule(s) => s.points.iter().map(|p| p.v).collect(),
        }
    }
}

impl InletVelocity {
    /// The profile, whichever its meaning.
    #[must_use]
    pub fn profile(&self) -> &VelocityProfile {
        match self {
            InletVelocity::Face(p) | InletVelocity::Superficial(p) => p,
        }
    }

    /// The scene key it is written under: `velocity` or `superficial`.
    #[must_use]
    pub fn key(&self) -> &'static str {
        match self {
            InletVelocity::Face(_) => "velocity",
            InletVelocity::Superficial(_) => "superficial",
        }
    }

    /// Face velocity per unit of this profile's value: 1 for `velocity`,
    /// `bed_width / covered_width × depth_factor` for `superficial` (m/s per m/s), with
    /// `depth_factor` the bed's thickness over the depth the inlet covers (1 for an
    /// inlet through the whole depth): the cross-section over the patch area.
    #[must_use]
    pub fn face_factor(&self, bed_width: f64, covered_width: f64, depth_factor: f64) -> f64 {
        match self {
            InletVelocity::Face(_) => 1.0,
            InletVelocity::Superficial(_) => bed_width / covered_width * depth_factor,
        }
    }
}

impl InletSpec {
    /// An inlet from `x_min` to `x_max` with the constant face (jet) velocity
    /// `velocity` (m/s), as the seed's `velocity = 48.0`.
    #[must_use]
    pub fn constant(x_min: f64, x_max: f64, velocity: f64) -> Self {
        Self {
            x_min,
            x_max,
            z_min: None,
            z_max: None,
            velocity: InletVelocity::Face(VelocityProfile::Constant(velocity)),
        }
    }
}

/// The scene-file form of an inlet: exactly one of `velocity` and `superficial`, each a
/// number or a schedule table.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInlet {
    x_min: f64,
    x_max: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    z_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    z_max: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    velocity: Option<toml::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    superficial: Option<toml::Value>,
}

/// A profile from its scene-file value, the key named in the error.
fn profile_from(key: &str, v: toml::Value) -> Result<VelocityProfile, String> {
    match v {
        toml::Value::Float(x) => Ok(VelocityProfile::Constant(x)),
        toml::Value::Integer(i) => Ok(VelocityProfile::Constant(i as f64)),
        toml::Value::Table(_) => v
            .try_into::<Schedule>()
            .map(VelocityProfile::Schedule)
            .map_err(|e| {
                format!(
                    "inlets.{key}: {}; a schedule is {{ interpolation = \"linear\" or \"steps\", points = [{{ t = <s>, v = <m/s> }}, ...] }}",
                    e.to_string().trim()
                )
            }),
        other => Err(format!(
            "inlets.{key} = {other}: a number (m/s) or a schedule table {{ interpolation, points }}"
        )),
    }
}

impl TryFrom<RawInlet> for InletSpec {
    type Error = String;

    fn try_from(r: RawInlet) -> Result<Self, String> {
        let velocity = match (r.velocity, r.superficial) {
            (Some(v), None) => InletVelocity::Face(profile_from("velocity", v)?),
            (None, Some(v)) => InletVelocity::Superficial(profile_from("superficial", v)?),
            (given_v, _) => {
                return Err(format!(
                    "an inlet needs exactly one of `velocity` (the face velocity through the orifice, m/s, e.g. the seed's 48.0) and `superficial` (its flow over the bed's cross-section, m/s, e.g. the seed's 3.2); {} given",
                    if given_v.is_some() { "both" } else { "neither" }
                ));
            }
        };
        Ok(Self {
            x_min: r.x_min,
            x_max: r.x_max,
            z_min: r.z_min,
            z_max: r.z_max,
            velocity,
        })
    }
}

fn profile_value(p: &VelocityProfile) -> toml::Value {
    match p {
        VelocityProfile::Constant(v) => toml::Value::Float(*v),
        VelocityProfile::Schedule(s) => toml::Value::try_from(s).expect("a schedule serialises"),
    }
}

impl From<InletSpec> for RawInlet {
    fn from(i: InletSpec) -> Self {
        let (velocity, superficial) = match &i.velocity {
            InletVelocity::Face(p) => (Some(profile_value(p)), None),
            InletVelocity::Superficial(p) => (None, Some(profile_value(p))),
        };
        Self {
            x_min: i.x_min,
            x_max: i.x_max,
            z_min: i.z_min,
            z_max: i.z_max,
            velocity,
            superficial,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn schedule(interpolation: ScheduleInterpolation) -> Schedule {
        Schedule {
            interpolation,
            points: vec![
                SchedulePoint { t: 1.0, v: 10.0 },
                SchedulePoint { t: 2.0, v: 20.0 },
                SchedulePoint { t: 4.0, v: 0.0 },
            ],
        }
    }

    #[test]
    fn steps_hold_and_linear_interpolates_with_the_ends_held() {
        let s = schedule(ScheduleInterpolation::Steps);
        let at = |t| s.at(t);
        assert_eq!(
            [
                at(0.0),
                at(1.0),
                at(1.9),
                at(2.0),
                at(3.0),
                at(4.0),
                at(9.0)
            ],
            [10.0, 10.0, 10.0, 20.0, 20.0, 0.0, 0.0]
        );
        let l = schedule(ScheduleInterpolation::Linear);
        let at = |t| l.at(t);
        assert_eq!(
            [at(0.0), at(1.5), at(2.0), at(3.0), at(5.0)],
            [10.0, 15.0, 20.0, 10.0, 0.0]
        );
    }

    #[test]
    fn exactly_one_meaning_is_read_and_written_back() {
        let one: InletSpec =
            toml::from_str("x_min = 0.0\nx_max = 0.01\nvelocity = 48.0\n").unwrap();
        assert_eq!(one, InletSpec::constant(0.0, 0.01, 48.0));
        let text = "x_min = 0.0\nx_max = 0.01\n[superficial]\ninterpolation = \"linear\"\npoints = [{ t = 0.0, v = 3.2 }, { t = 1.0, v = 1.0 }]\n";
        let sch: InletSpec = toml::from_str(text).unwrap();
        assert_eq!(sch.velocity.key(), "superficial");
        assert_eq!(sch.velocity.profile().at(0.5), 2.1);
        let back: InletSpec = toml::from_str(&toml::to_string(&sch).unwrap()).unwrap();
        assert_eq!(back, sch);
        for bad in [
            "x_min = 0.0\nx_max = 0.01\n",
            "x_min = 0.0\nx_max = 0.01\nvelocity = 48.0\nsuperficial = 3.2\n",
        ] {
            let e = toml::from_str::<InletSpec>(bad).unwrap_err().to_string();
            assert!(e.contains("exactly one of `velocity`"), "{e}");
        }
        let e = toml::from_str::<InletSpec>(
            "x_min = 0.0\nx_max = 0.01\nvelocity = { interpolation = \"cubic\", points = [] }\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("inlets.velocity") && e.contains("cubic"), "{e}");
    }
}
