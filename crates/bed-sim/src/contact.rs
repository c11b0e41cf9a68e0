//! The scene's contact law (`[contact]`) with its pairs of species
//! (`[[contact.pairs]]`, as LIGGGHTS's `coefficientRestitution peratomtypepair`):
//! parsed, validated, and turned into the DEM world's species pairs.

use crate::{Scene, SceneError, SimError};
use dem_contact::{
    ContactLaw, DemError, PairLaw, Particles, SpeciesContacts, Wall, World, WorldSettings,
};
use serde::{Deserialize, Serialize};

/// `[contact]`: the law of every contact (particle–particle and particle–wall), and the
/// pairs of species whose parameters differ from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactSpec {
    /// The law and its parameters (`law = "linear"` or `"hertz-mindlin"` and its keys).
    #[serde(flatten)]
    pub law: ContactLaw,
    /// Pairs of species with their own parameters (`[[contact.pairs]]`); every pair
    /// not listed has `law`'s. A particle meets a wall with its own species' pair.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pairs: Vec<ContactPair>,
}

impl From<ContactLaw> for ContactSpec {
    /// The law alone, no pairs.
    fn from(law: ContactLaw) -> Self {
        Self {
            law,
            pairs: Vec::new(),
        }
    }
}

/// One `[[contact.pairs]]` entry: two species by name and the parameters of the law
/// their contacts have instead of `[contact]`'s; a parameter left out is
/// `[contact]`'s. The linear law allows all five per pair; Hertz–Mindlin restitution
/// and friction only (its `E` and `ν` are the material's, one for the scene).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactPair {
    /// The two species (names of `[[particles.species]]`, or `particles` for a scene of
    /// one species given by `particles.diameter`), in either order; the same name twice
    /// is the pair of a species with itself, and with the walls.
    pub species: [String; 2],
    /// Normal spring stiffness (N/m; linear law).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_n: Option<f64>,
    /// Coefficient of restitution, (0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f64>,
    /// Coulomb friction coefficient, ≥ 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// `k_t / k_n` (linear law).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_t_ratio: Option<f64>,
    /// Whether the tangential dashpot is on (linear law).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangential_damping: Option<bool>,
}

/// The pair-parameter keys the Hertz–Mindlin law does not have per pair.
const LINEAR_ONLY: &str = "no such key per pair: the law is hertz-mindlin, whose pairs may set restitution and friction (E and nu are the one material's)";

impl ContactPair {
    /// `base` with this pair's parameters in place of its own; refuses a parameter the
    /// law does not have per pair.
    pub fn law(&self, base: &ContactLaw) -> Result<ContactLaw, SceneError> {
        match *base {
            ContactLaw::Linear(mut l) => {
                l.k_n = self.k_n.unwrap_or(l.k_n);
                l.restitution = self.restitution.unwrap_or(l.restitution);
                l.friction = self.friction.unwrap_or(l.friction);
                l.k_t_ratio = self.k_t_ratio.unwrap_or(l.k_t_ratio);
                l.tangential_damping = self.tangential_damping.unwrap_or(l.tangential_damping);
                Ok(ContactLaw::Linear(l))
            }
            ContactLaw::HertzMindlin(mut h) => {
                let linear_only = [
                    ("contact.pairs.k_n", self.k_n.map(|v| v.to_string())),
                    (
                        "contact.pairs.k_t_ratio",
                        self.k_t_ratio.map(|v| v.to_string()),
                    ),
                    (
                        "contact.pairs.tangential_damping",
                        self.tangential_damping.map(|v| v.to_string()),
                    ),
                ];
                if let Some((key, Some(value))) = linear_only.into_iter().find(|(_, v)| v.is_some())
                {
                    return Err(SceneError::Range {
                        key,
                        value: format!("{value} (pair {:?})", self.species),
                        allowed: LINEAR_ONLY.into(),
                    });
                }
                h.restitution = self.restitution.unwrap_or(h.restitution);
                h.friction = self.friction.unwrap_or(h.friction);
                Ok(ContactLaw::HertzMindlin(h))
            }
        }
    }
}

/// The dotted key of a law parameter refused in a pair.
fn pair_key(field: &str) -> &'static str {
    match field {
        "k_n" => "contact.pairs.k_n",
        "restitution" => "contact.pairs.restitution",
        "friction" => "contact.pairs.friction",
        "k_t_ratio" => "contact.pairs.k_t_ratio",
        _ => "contact.pairs",
    }
}

impl Scene {
    /// The pairs of `[[contact.pairs]]` as species indices (into [`Scene::species`])
    /// with their laws. Refuses an unknown species name (listing the names), a pair
    /// given twice (in either order), and a parameter out of range or that the law
    /// does not have per pair, each with the key, the value and what is allowed.
    pub fn contact_pairs(&self) -> Result<Vec<([usize; 2], ContactLaw)>, SceneError> {
        let names: Vec<String> = self.species()?.into_iter().map(|s| s.name).collect();
        let index = |name: &String| {
            names
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| SceneError::Range {
                    key: "contact.pairs.species",
                    value: format!("'{name}'"),
                    allowed: format!("the name of a species: {}", names.join(", ")),
                })
        };
        let mut out: Vec<([usize; 2], ContactLaw)> = Vec::new();
        for pair in &self.contact.pairs {
            let ab = [index(&pair.species[0])?, index(&pair.species[1])?];
            if out.iter().any(|(s, _)| *s == ab || *s == [ab[1], ab[0]]) {
                return Err(SceneError::Range {
                    key: "contact.pairs.species",
                    value: format!("{:?}", pair.species),
                    allowed: "each pair of species at most once (in either order)".into(),
                });
            }
            let law = pair.law(&self.contact.law)?;
            law.prepare().map_err(|e| match e {
                DemError::Parameter {
                    field,
                    value,
                    allowed,
                } => SceneError::Range {
                    key: pair_key(field),
                    value: format!("{value} (pair {:?})", pair.species),
                    allowed: allowed.into(),
                },
                other => SceneError::Range {
                    key: "contact.pairs",
                    value: format!("{:?}", pair.species),
                    allowed: other.to_string(),
                },
            })?;
            out.push((ab, law));
        }
        Ok(out)
    }

    /// The law of species `a` against species `b` (indices into [`Scene::species`]):
    /// their `[[contact.pairs]]` entry's, else `[contact]`'s.
    pub fn pair_law(&self, a: usize, b: usize) -> Result<ContactLaw, SceneError> {
        Ok(self
            .contact_pairs()?
            .into_iter()
            .find(|(s, _)| *s == [a, b] || *s == [b, a])
            .map_or(self.contact.law, |(_, law)| law))
    }

    /// The DEM world's species and pair laws, or `None` for a scene without
    /// `[[contact.pairs]]` (every contact has `[contact]`'s law).
    pub fn species_contacts(&self) -> Result<Option<SpeciesContacts>, SceneError> {
        if self.contact.pairs.is_empty() {
            return Ok(None);
        }
        let to_u16 = |k: usize| u16::try_from(k).expect("species are fewer than MAX_SPECIES");
        let pairs = self
            .contact_pairs()?
            .into_iter()
            .map(|([a, b], law)| PairLaw {
                species: [to_u16(a), to_u16(b)],
                law,
            })
            .collect();
        Ok(Some(SpeciesContacts {
            species_of_id: self.particle_species()?.into_iter().map(to_u16).collect(),
            pairs,
        }))
    }
}

/// The DEM world of `scene` for particles `p`: with the species pairs of
/// `[[contact.pairs]]` when it has any, else of the one law.
pub(crate) fn new_world(
    scene: &Scene,
    p: Particles,
    walls: Vec<Wall>,
    settings: WorldSettings,
) -> Result<World, SimError> {
    Ok(match scene.species_contacts()? {
        None => World::try_new(p, walls, settings)?,
        Some(species) => World::try_new_with_species(p, walls, settings, &species)?,
    })
}
