//! Particle species (`[[particles.species]]`): name, diameter or size distribution,
//! density and amount, as a scene file gives them, and resolved into samplers of the
//! diameter with their mean particle volume and mass.

use crate::{Scene, SceneError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One species of `[[particles.species]]` (as LIGGGHTS's `particletemplate/sphere` or
/// an MFIX solids phase): exactly one of `diameter` and `size`, a density and exactly
/// one of `count`, `number_fraction` and `mass_fraction` (every species of a scene
/// giving the same one of the three).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeciesSpec {
    /// Name (letters, digits, `_`, `-`): labels the species in errors and outputs.
    pub name: String,
    /// One diameter for every particle of the species (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter: Option<f64>,
    /// A distribution of diameters instead of one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<SizeDistribution>,
    /// Material density (kg/m³).
    pub density: f64,
    /// Number of particles of this species; the counts of all species add up to the
    /// fill's number of particles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u64>,
    /// Fraction of the fill's particles, by number; the fractions add up to 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub number_fraction: Option<f64>,
    /// Fraction of the fill's mass (expected, from the mean particle mass); the
    /// fractions add up to 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_fraction: Option<f64>,
}

/// A distribution of particle diameters (m), by number unless said otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "distribution", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SizeDistribution {
    /// Uniform in `[min, max]`.
    Uniform {
        /// Smallest diameter (m).
        min: f64,
        /// Largest diameter (m).
        max: f64,
    },
    /// Normal of `mean` and standard deviation `std`, truncated to `[min, max]`.
    Normal {
        /// Mean of the untruncated distribution (m).
        mean: f64,
        /// Standard deviation (m); 0 gives `mean` exactly.
        std: f64,
        /// Smallest diameter (m).
        min: f64,
        /// Largest diameter (m).
        max: f64,
    },
    /// Log-normal whose untruncated mean and standard deviation (of the diameter, as
    /// MFIX's log-normal PSD takes them) are `mean` and `std`, truncated to
    /// `[min, max]`.
    LogNormal {
        /// Mean diameter of the untruncated distribution (m).
        mean: f64,
        /// Standard deviation of the diameter (m); 0 gives `mean` exactly.
        std: f64,
        /// Smallest diameter (m).
        min: f64,
        /// Largest diameter (m).
        max: f64,
    },
    /// Size classes, each a diameter and its fraction of the species' mass (a sieve
    /// analysis, as LIGGGHTS's `particledistribution/discrete`).
    Discrete {
        /// The classes.
        classes: Vec<SizeClass>,
    },
}

/// A size class of [`SizeDistribution::Discrete`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizeClass {
    /// Diameter (m).
    pub diameter: f64,
    /// Fraction of the species' mass in this class; the fractions add up to 1.
    pub mass_fraction: f64,
}

/// Intervals of the tabulated inverse distribution of a truncated normal or log-normal.
const TABLE_INTERVALS: usize = 4096;

/// How a species' diameters are drawn from a uniform number `u` in [0, 1).
#[derive(Debug, Clone, PartialEq)]
enum Sampler {
    /// Every particle the same diameter (m).
    Fixed(f64),
    /// Uniform in [min, max] (m).
    Uniform { min: f64, max: f64 },
    /// Tabulated: diameters `d` at the nodes and the cumulative weight `cdf` at each,
    /// linear in between (a truncated normal or log-normal).
    Table { d: Vec<f64>, cdf: Vec<f64> },
    /// Classes: diameters and their cumulative number fractions.
    Classes { d: Vec<f64>, cum: Vec<f64> },
}

/// A species resolved from its [`SpeciesSpec`]: how its diameters are drawn, its
/// density and its mean particle volume.
#[derive(Debug, Clone, PartialEq)]
pub struct Species {
    /// Name.
    pub name: String,
    /// Density (kg/m³).
    pub density: f64,
    sampler: Sampler,
}

/// Why a species cannot be resolved: the field and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SpeciesProblem {
    /// The field under the species, e.g. `size.std`.
    pub field: &'static str,
    /// The value given.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

fn sphere_volume(d: f64) -> f64 {
    PI / 6.0 * d * d * d
}

impl Species {
    /// A species whose particles all have diameter `d` (m) and density `density`.
    #[must_use]
    pub fn fixed(name: &str, d: f64, density: f64) -> Self {
        Self {
            name: name.to_string(),
            density,
            sampler: Sampler::Fixed(d),
        }
    }

    /// The species of `spec`; refuses a size distribution that cannot be drawn from.
    pub(crate) fn resolve(spec: &SpeciesSpec) -> Result<Self, SpeciesProblem> {
        let sampler = match (&spec.diameter, &spec.size) {
            (Some(d), None) => Sampler::Fixed(*d),
            (None, Some(size)) => sampler_of(size)?,
            _ => {
                return Err(SpeciesProblem {
                    field: "diameter/size",
                    value: format!(
                        "diameter {}, size {}",
                        given(spec.diameter.is_some()),
                        given(spec.size.is_some())
                    ),
                    allowed: "exactly one of diameter (m) and size (a distribution)".into(),
                });
            }
        };
        Ok(Self {
            name: spec.name.clone(),
            density: spec.density,
            sampler,
        })
    }

    /// The diameter (m) for a uniform number `u` in [0, 1).
    #[must_use]
    pub fn diameter(&self, u: f64) -> f64 {
        match &self.sampler {
            Sampler::Fixed(d) => *d,
            Sampler::Uniform { min, max } => min + (max - min) * u,
            Sampler::Table { d, cdf } => {
                let target = u * cdf[cdf.len() - 1];
                let k = cdf
                    .partition_point(|&c| c <= target)
                    .clamp(1, cdf.len() - 1);
                let (c0, c1) = (cdf[k - 1], cdf[k]);
                let s = if c1 > c0 {
                    (target - c0) / (c1 - c0)
                } else {
                    0.0
                };
                d[k - 1] + s * (d[k] - d[k - 1])
            }
            Sampler::Classes { d, cum } => {
                let k = cum.partition_point(|&c| c <= u).min(d.len() - 1);
                d[k]
            }
        }
    }

    /// Smallest diameter it draws (m).
    #[must_use]
    pub fn d_min(&self) -> f64 {
        match &self.sampler {
            Sampler::Fixed(d) => *d,
            Sampler::Uniform { min, .. } => *min,
            Sampler::Table { d, .. } | Sampler::Classes { d, .. } => {
                d.iter().copied().fold(f64::INFINITY, f64::min)
            }
        }
    }

    /// Largest diameter it draws (m).
    #[must_use]
    pub fn d_max(&self) -> f64 {
        match &self.sampler {
            Sampler::Fixed(d) => *d,
            Sampler::Uniform { max, .. } => *max,
            Sampler::Table { d, .. } | Sampler::Classes { d, .. } => {
                d.iter().copied().fold(0.0, f64::max)
            }
        }
    }

    /// Expected volume of one particle (m³).
    #[must_use]
    pub fn mean_volume(&self) -> f64 {
        self.mean_of(sphere_volume)
    }

    /// Expected cross-section area of one particle (m²), for the planar fill fraction.
    #[must_use]
    pub fn mean_area(&self) -> f64 {
        self.mean_of(|d| 0.25 * PI * d * d)
    }

    /// Expected mass of one particle (kg).
    #[must_use]
    pub fn mean_mass(&self) -> f64 {
        self.density * self.mean_volume()
    }

    /// Whether every particle has the same diameter.
    #[must_use]
    pub fn is_monodisperse(&self) -> bool {
        self.d_min() == self.d_max()
    }

    /// The expected value of `f(d)` over the species' diameters.
    fn mean_of(&self, f: impl Fn(f64) -> f64) -> f64 {
        match &self.sampler {
            Sampler::Fixed(d) => f(*d),
            Sampler::Uniform { min, max } => {
                let n = TABLE_INTERVALS;
                let h = (max - min) / n as f64;
                (0..n).map(|k| f(min + (k as f64 + 0.5) * h)).sum::<f64>() / n as f64
            }
            Sampler::Table { d, cdf } => {
                let total = cdf[cdf.len() - 1];
                (1..d.len())
                    .map(|k| (cdf[k] - cdf[k - 1]) * f(0.5 * (d[k - 1] + d[k])))
                    .sum::<f64>()
                    / total
            }
            Sampler::Classes { d, cum } => (0..d.len())
                .map(|k| (cum[k] - if k == 0 { 0.0 } else { cum[k - 1] }) * f(d[k]))
                .sum(),
        }
    }
}

fn given(yes: bool) -> &'static str {
    if yes { "given" } else { "missing" }
}

fn problem(
    field: &'static str,
    value: impl ToString,
    allowed: impl Into<String>,
) -> SpeciesProblem {
    SpeciesProblem {
        field,
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

/// The bounds `[min, max]` of a distribution: finite, `0 < min <= max <= 1` m.
fn check_bounds(min: f64, max: f64) -> Result<(), SpeciesProblem> {
    if !(min.is_finite() && min > 0.0 && min <= 1.0) {
        return Err(problem("size.min", min, "(0, 1] m"));
    }
    if !(max.is_finite() && max >= min && max <= 1.0) {
        return Err(problem("size.max", max, format!("[size.min = {min}, 1] m")));
    }
    Ok(())
}

fn sampler_of(size: &SizeDistribution) -> Result<Sampler, SpeciesProblem> {
    match *size {
        SizeDistribution::Uniform { min, max } => {
            check_bounds(min, max)?;
            Ok(if min == max {
                Sampler::Fixed(min)
            } else {
                Sampler::Uniform { min, max }
            })
        }
        SizeDistribution::Normal {
            mean,
            std,
            min,
            max,
        } => truncated(mean, std, min, max, |d| {
            let z = (d - mean) / std;
            (-0.5 * z * z).exp()
        }),
        SizeDistribution::LogNormal {
            mean,
            std,
            min,
            max,
        } => {
            let s2 = (1.0 + (std / mean).powi(2)).ln();
            let mu = mean.ln() - 0.5 * s2;
            truncated(mean, std, min, max, |d| {
                let z = d.ln() - mu;
                (-0.5 * z * z / s2).exp() / d
            })
        }
        SizeDistribution::Discrete { ref classes } => classes_sampler(classes),
    }
}

/// A truncated distribution of density `pdf` (unnormalised) on `[min, max]`, or the
/// fixed `mean` when `std` is 0.
fn truncated(
    mean: f64,
    std: f64,
    min: f64,
    max: f64,
    pdf: impl Fn(f64) -> f64,
) -> Result<Sampler, SpeciesProblem> {
    check_bounds(min, max)?;
    if !(mean.is_finite() && mean > 0.0 && mean <= 1.0) {
        return Err(problem("size.mean", mean, "(0, 1] m"));
    }
    if !(std.is_finite() && std >= 0.0) {
        return Err(problem(
            "size.std",
            std,
            ">= 0 m (0: every particle of size.mean)",
        ));
    }
    if std == 0.0 {
        if !(min..=max).contains(&mean) {
            return Err(problem(
                "size.mean",
                mean,
                format!("within [size.min, size.max] = [{min}, {max}] m when size.std = 0"),
            ));
        }
        return Ok(Sampler::Fixed(mean));
    }
    if min == max {
        return Ok(Sampler::Fixed(min));
    }
    let n = TABLE_INTERVALS;
    let h = (max - min) / n as f64;
    let d: Vec<f64> = (0..=n).map(|k| min + k as f64 * h).collect();
    let mut cdf = Vec::with_capacity(n + 1);
    cdf.push(0.0);
    for k in 1..=n {
        let w = 0.5 * (pdf(d[k - 1]) + pdf(d[k])) * h;
        cdf.push(cdf[k - 1] + w);
    }
    let total = cdf[n];
    // The bounds must hold a share of the distribution a table can resolve.
    let whole = 12.0 * std * pdf(mean).max(pdf(min)).max(pdf(max));
    if !(total.is_finite() && total > 1e-9 * whole && total > 0.0) {
        return Err(problem(
            "size.min/max",
            format!("[{min}, {max}]"),
            format!(
                "bounds holding some of the distribution of mean {mean} m and std {std} m (these hold none)"
            ),
        ));
    }
    Ok(Sampler::Table { d, cdf })
}

fn classes_sampler(classes: &[SizeClass]) -> Result<Sampler, SpeciesProblem> {
    if classes.is_empty() || classes.len() > 1000 {
        return Err(problem(
            "size.classes",
            format!("{} classes", classes.len()),
            "1 to 1000 classes",
        ));
    }
    for c in classes {
        if !(c.diameter.is_finite() && c.diameter > 0.0 && c.diameter <= 1.0) {
            return Err(problem("size.classes.diameter", c.diameter, "(0, 1] m"));
        }
        if !(c.mass_fraction.is_finite() && (0.0..=1.0).contains(&c.mass_fraction)) {
            return Err(problem(
                "size.classes.mass_fraction",
                c.mass_fraction,
                "[0, 1]",
            ));
        }
    }
    let sum: f64 = classes.iter().map(|c| c.mass_fraction).sum();
    if (sum - 1.0).abs() > 1e-6 {
        return Err(problem(
            "size.classes.mass_fraction",
            format!("a sum of {sum}"),
            "fractions adding up to 1 (within 1e-6)",
        ));
    }
    // By number: a class's share of the particles is its mass share over its particle mass.
    let by_number: Vec<f64> = classes
        .iter()
        .map(|c| c.mass_fraction / sphere_volume(c.diameter))
        .collect();
    let n_total: f64 = by_number.iter().sum();
    let mut cum = Vec::with_capacity(classes.len());
    let mut acc = 0.0;
    for w in &by_number {
        acc += w / n_total;
        cum.push(acc);
    }
    *cum.last_mut().expect("one class at least") = 1.0;
    Ok(Sampler::Classes {
        d: classes.iter().map(|c| c.diameter).collect(),
        cum,
    })
}

/// The full dotted key of a species field.
pub(crate) fn species_key(field: &str) -> &'static str {
    match field {
        "name" => "particles.species.name",
        "diameter" => "particles.species.diameter",
        "density" => "particles.species.density",
        "diameter/size" => "particles.species.diameter/size",
        "size.min" => "particles.species.size.min",
        "size.max" => "particles.species.size.max",
        "size.mean" => "particles.species.size.mean",
        "size.std" => "particles.species.size.std",
        "size.min/max" => "particles.species.size.min/max",
        "size.classes" => "particles.species.size.classes",
        "size.classes.diameter" => "particles.species.size.classes.diameter",
        "size.classes.mass_fraction" => "particles.species.size.classes.mass_fraction",
        "count" => "particles.species.count",
        "number_fraction" => "particles.species.number_fraction",
        "mass_fraction" => "particles.species.mass_fraction",
        _ => "particles.species",
    }
}

impl Scene {
    /// The species of the particles: the one of `particles.diameter` and
    /// `particles.density` (named `particles`), or each of `[[particles.species]]`.
    /// Refuses a species whose size cannot be drawn from, naming the key and the
    /// species.
    pub fn species(&self) -> Result<Vec<Species>, SceneError> {
        let p = &self.particles;
        if p.species.is_empty() {
            let missing = |key| SceneError::Range {
                key,
                value: "missing".into(),
                allowed: "a value, or [[particles.species]] entries instead".into(),
            };
            let d = p.diameter.ok_or_else(|| missing("particles.diameter"))?;
            let rho = p.density.ok_or_else(|| missing("particles.density"))?;
            return Ok(vec![Species::fixed("particles", d, rho)]);
        }
        p.species
            .iter()
            .map(|s| {
                Species::resolve(s).map_err(|e| SceneError::Range {
                    key: species_key(e.field),
                    value: format!("{} (species '{}')", e.value, s.name),
                    allowed: e.allowed,
                })
            })
            .collect()
    }

    /// The largest diameter of any species (m); NaN when a species cannot be resolved.
    #[must_use]
    pub fn largest_diameter(&self) -> f64 {
        self.species().map_or(f64::NAN, |s| {
            s.iter().map(Species::d_max).fold(0.0, f64::max)
        })
    }

    /// The Sauter mean diameter `d_32 = Σ n d³ / Σ n d²` (m) of the expected fill, the
    /// one diameter of a single monodisperse species exactly; NaN when a species cannot
    /// be resolved.
    #[must_use]
    pub fn sauter_diameter(&self) -> f64 {
        let Ok(species) = self.species() else {
            return f64::NAN;
        };
        if let [one] = &species[..]
            && one.is_monodisperse()
        {
            return one.d_max();
        }
        let Ok(counts) = self.species_counts(&species) else {
            return f64::NAN;
        };
        let (mut v, mut a) = (0.0, 0.0);
        for (s, &n) in species.iter().zip(&counts) {
            v += n as f64 * s.mean_volume();
            a += n as f64 * s.mean_area();
        }
        // d_32 = 6 V / S with S = 4 A for spheres.
        1.5 * v / a
    }

    /// The mean material density of the expected fill, its mass over its volume
    /// (kg/m³), the one density of a single species exactly; NaN when a species
    /// cannot be resolved.
    #[must_use]
    pub fn mean_density(&self) -> f64 {
        let Ok(species) = self.species() else {
            return f64::NAN;
        };
        if let [one] = &species[..] {
            return one.density;
        }
        let Ok(counts) = self.species_counts(&species) else {
            return f64::NAN;
        };
        let (mut m, mut v) = (0.0, 0.0);
        for (s, &n) in species.iter().zip(&counts) {
            m += n as f64 * s.mean_mass();
            v += n as f64 * s.mean_volume();
        }
        m / v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(size: SizeDistribution) -> SpeciesSpec {
        SpeciesSpec {
            name: "s".into(),
            diameter: None,
            size: Some(size),
            density: 2500.0,
            count: None,
            number_fraction: Some(1.0),
            mass_fraction: None,
        }
    }

    #[test]
    fn distributions_of_width_zero_give_their_diameter_exactly() {
        for size in [
            SizeDistribution::Uniform {
                min: 0.004,
                max: 0.004,
            },
            SizeDistribution::Normal {
                mean: 0.004,
                std: 0.0,
                min: 0.003,
                max: 0.005,
            },
            SizeDistribution::LogNormal {
                mean: 0.004,
                std: 0.0,
                min: 0.003,
                max: 0.005,
            },
            SizeDistribution::Discrete {
                classes: vec![SizeClass {
                    diameter: 0.004,
                    mass_fraction: 1.0,
                }],
            },
        ] {
            let s = Species::resolve(&spec(size)).unwrap();
            for u in [0.0, 0.3, 0.999_999] {
                assert_eq!(s.diameter(u).to_bits(), 0.004f64.to_bits());
            }
        }
    }

    #[test]
    fn truncated_draws_stay_within_bounds_and_follow_the_mean() {
        let s = Species::resolve(&spec(SizeDistribution::Normal {
            mean: 0.004,
            std: 0.0005,
            min: 0.003,
            max: 0.005,
        }))
        .unwrap();
        let n = 10_000;
        let mut sum = 0.0;
        for k in 0..n {
            let d = s.diameter((k as f64 + 0.5) / n as f64);
            assert!((0.003..=0.005).contains(&d), "{d}");
            sum += d;
        }
        // Symmetric truncation: the mean stays at 4 mm.
        assert!((sum / n as f64 - 0.004).abs() < 1e-6, "{}", sum / n as f64);
        let lo = Species::resolve(&spec(SizeDistribution::LogNormal {
            mean: 0.002,
            std: 0.0005,
            min: 0.001,
            max: 0.004,
        }))
        .unwrap();
        let d_med = lo.diameter(0.5);
        // A log-normal's median lies below its mean.
        assert!(d_med < 0.002 && d_med > 0.0015, "{d_med}");
    }

    #[test]
    fn mass_classes_are_drawn_by_number() {
        // Equal masses of 2 and 4 mm: eight small particles per large one.
        let s = Species::resolve(&spec(SizeDistribution::Discrete {
            classes: vec![
                SizeClass {
                    diameter: 0.002,
                    mass_fraction: 0.5,
                },
                SizeClass {
                    diameter: 0.004,
                    mass_fraction: 0.5,
                },
            ],
        }))
        .unwrap();
        assert_eq!(s.diameter(8.0 / 9.0 - 1e-9), 0.002);
        assert_eq!(s.diameter(8.0 / 9.0 + 1e-9), 0.004);
        let v = s.mean_volume();
        let expect = (8.0 * sphere_volume(0.002) + sphere_volume(0.004)) / 9.0;
        assert!((v / expect - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bounds_without_probability_are_refused() {
        let e = Species::resolve(&spec(SizeDistribution::Normal {
            mean: 0.004,
            std: 1e-5,
            min: 0.001,
            max: 0.002,
        }))
        .unwrap_err();
        assert_eq!(e.field, "size.min/max");
        let e = Species::resolve(&spec(SizeDistribution::Uniform {
            min: 0.004,
            max: 0.003,
        }))
        .unwrap_err();
        assert_eq!(e.field, "size.max");
    }
}
