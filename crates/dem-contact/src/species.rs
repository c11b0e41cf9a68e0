//! Contact parameters per pair of particle species (as LIGGGHTS's per-atom-type-pair
//! properties): each particle has a species, and the contact of a particle of species
//! `a` with one of species `b` follows the law of the pair `(a, b)`.

use crate::law::ContactModel;
use crate::world::Dimension;
use crate::{ContactLaw, ContactTerms, DemError, Particles};

/// The contact law of one pair of species, in place of the world's law for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairLaw {
    /// The two species (in either order; `[a, a]` is the law among particles of `a`,
    /// and of a particle of `a` against a wall).
    pub species: [u16; 2],
    /// The law of the pair: of the same kind (linear or Hertz–Mindlin) as the world's.
    pub law: ContactLaw,
}

/// The species of the particles and the contact laws of their pairs, for
/// [`World::try_new_with_species`](crate::World::try_new_with_species).
///
/// Every pair not listed in `pairs` follows the world's law
/// ([`WorldSettings::law`](crate::WorldSettings::law)). A particle of species `a`
/// touches a wall with the law of the pair `(a, a)`: the walls are of the particle's
/// own material, as in a world of one species.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SpeciesContacts {
    /// The species of each particle, by id ([`Particles::id`]): particle `id` is of
    /// species `species_of_id[id]`.
    pub species_of_id: Vec<u16>,
    /// The pairs whose law is not the world's, each pair at most once.
    pub pairs: Vec<PairLaw>,
}

/// The prepared laws of every pair of species, `n × n`, symmetric, and the species of
/// each particle by id.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PairTable {
    n: usize,
    models: Vec<ContactModel>,
    species_of_id: Vec<u16>,
}

fn pair_error(species: [u16; 2], problem: String) -> DemError {
    DemError::SpeciesPair { species, problem }
}

impl PairTable {
    /// The table of `contacts` over the world's law `base`, for particles `p`:
    /// refuses a species list that does not cover every particle id, a pair given
    /// twice, a pair law of another kind than `base` and a pair law out of range.
    pub fn new(
        base: &ContactLaw,
        contacts: &SpeciesContacts,
        p: &Particles,
    ) -> Result<Self, DemError> {
        let species_of_id = contacts.species_of_id.clone();
        if let Some(index) =
            p.id.iter()
                .position(|&id| id as usize >= species_of_id.len())
        {
            return Err(DemError::Particle {
                index,
                field: "id (in species_of_id)",
                value: f64::from(p.id[index]),
                allowed: "an id below the length of species_of_id (every id has a species)",
            });
        }
        let largest = species_of_id
            .iter()
            .chain(contacts.pairs.iter().flat_map(|pl| pl.species.iter()))
            .copied()
            .max()
            .unwrap_or(0);
        let n = largest as usize + 1;
        let base_model = base.prepare()?;
        let mut models = vec![base_model; n * n];
        let mut given = vec![false; n * n];
        for pl in &contacts.pairs {
            let [a, b] = pl.species.map(usize::from);
            if given[a * n + b] {
                return Err(pair_error(pl.species, "given twice".into()));
            }
            if std::mem::discriminant(&pl.law) != std::mem::discriminant(base) {
                return Err(pair_error(
                    pl.species,
                    "a law of another kind than the world's (linear and Hertz-Mindlin do not mix)"
                        .into(),
                ));
            }
            let model = pl
                .law
                .prepare()
                .map_err(|e| pair_error(pl.species, e.to_string()))?;
            for k in [a * n + b, b * n + a] {
                models[k] = model;
                given[k] = true;
            }
        }
        Ok(Self {
            n,
            models,
            species_of_id,
        })
    }

    /// The law of species `a` against species `b`.
    #[inline]
    pub fn model(&self, a: u16, b: u16) -> &ContactModel {
        &self.models[a as usize * self.n + b as usize]
    }

    /// The species of particle `id`.
    #[inline]
    pub fn species(&self, id: u32) -> u16 {
        self.species_of_id[id as usize]
    }

    /// The law between particles `i` and `j` of `p`.
    #[inline]
    pub fn pair_model(&self, p: &Particles, i: usize, j: usize) -> &ContactModel {
        self.model(self.species(p.id[i]), self.species(p.id[j]))
    }

    /// The law of particle `i` of `p` against a wall: its own species' pair.
    #[inline]
    pub fn wall_model(&self, p: &Particles, i: usize) -> &ContactModel {
        let s = self.species(p.id[i]);
        self.model(s, s)
    }

    /// The terms some pair's law needs in `dimension`.
    pub fn needed_terms(&self, dimension: Dimension) -> ContactTerms {
        self.models.iter().fold(
            ContactTerms {
                tangential: false,
                dashpot: false,
            },
            |t, m| {
                let need = ContactTerms::needed(m, dimension);
                ContactTerms {
                    tangential: t.tangential || need.tangential,
                    dashpot: t.dashpot || need.dashpot,
                }
            },
        )
    }

    /// Shortest binary collision time over the pairs of species present in `p` and
    /// their walls (s): for each pair, the lightest particle of each of the two
    /// species, at 10 m/s (Hertz–Mindlin).
    pub fn shortest_collision_time(&self, p: &Particles) -> f64 {
        let mut lightest: Vec<Option<usize>> = vec![None; self.n];
        for i in 0..p.len() {
            let s = self.species(p.id[i]) as usize;
            if lightest[s].is_none_or(|k| p.mass[i] < p.mass[k]) {
                lightest[s] = Some(i);
            }
        }
        let present: Vec<(u16, usize)> = lightest
            .iter()
            .enumerate()
            .filter_map(|(s, k)| k.map(|k| (s as u16, k)))
            .collect();
        let mut t_c = f64::INFINITY;
        for &(a, i) in &present {
            let (m, r) = (p.mass[i], p.radius[i]);
            let own = self.model(a, a);
            t_c = t_c
                .min(own.collision_time(0.5 * m, 0.5 * r, 10.0))
                .min(own.collision_time(m, r, 10.0));
            for &(b, j) in present.iter().filter(|&&(b, _)| b > a) {
                let (mj, rj) = (p.mass[j], p.radius[j]);
                let m_eff = m * mj / (m + mj);
                let r_eff = r * rj / (r + rj);
                t_c = t_c.min(self.model(a, b).collision_time(m_eff, r_eff, 10.0));
            }
        }
        t_c
    }
}
