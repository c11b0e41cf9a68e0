//! The start of the particles: a lattice of `nx × ny × nz` sites or a random insertion
//! of `count` particles in a box (as LIGGGHTS's `insert/pack` or MFIX's initial
//! fill), each particle of a species drawn by the scene's seed. Deterministic: the
//! same scene gives the same bits.

use crate::species::Species;
use crate::{Scene, SceneError};
use dem_contact::{Dimension, Particles};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// A random insertion (`[particles.insert]`): `count` non-overlapping particles, each
/// wholly inside `region`, placed one after the other (largest first) at uniformly
/// random centres; a centre that overlaps a placed particle is drawn again, at most
/// `max_attempts` times per particle. In a planar scene every centre is at mid
/// thickness.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InsertSpec {
    /// Number of particles.
    pub count: u64,
    /// The box they go into (m).
    pub region: Region,
    /// Draws of a centre per particle before the insertion gives up.
    #[serde(default = "default_max_attempts")]
    pub max_attempts: u64,
}

/// An axis-aligned box inside the bed (m). `z_min`/`z_max` only for `dem.dimension =
/// "spatial"` (the whole thickness when missing).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// Lower x (m).
    pub x_min: f64,
    /// Upper x (m).
    pub x_max: f64,
    /// Lower y (m).
    pub y_min: f64,
    /// Upper y (m).
    pub y_max: f64,
    /// Lower z (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z_min: Option<f64>,
    /// Upper z (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z_max: Option<f64>,
}

/// Default [`InsertSpec::max_attempts`].
pub const DEFAULT_MAX_ATTEMPTS: u64 = 1000;

fn default_max_attempts() -> u64 {
    DEFAULT_MAX_ATTEMPTS
}

/// Solid fraction at which random sequential insertion of equal spheres jams (about
/// 0.38); a random insertion asked for more is refused before it starts.
pub const RANDOM_FILL_LIMIT_3D: f64 = 0.38;
/// The same for discs in a plane (about 0.547), for a planar scene's area fraction.
pub const RANDOM_FILL_LIMIT_PLANAR: f64 = 0.547;

/// The particles a scene starts from, with each one's species.
#[derive(Debug, Clone, PartialEq)]
pub struct InitialFill {
    /// The particles at rest, in id order.
    pub particles: Particles,
    /// Index into [`Scene::species`] of each particle, by id.
    pub species: Vec<usize>,
}

impl InitialFill {
    /// The mean centre height (m) of each species' particles in `p` (the same
    /// particles, in any order: matched by id), `n_species` values, NaN for a species
    /// with none; a bed's segregation over time.
    #[must_use]
    pub fn mean_heights(&self, p: &Particles, n_species: usize) -> Vec<f64> {
        let mut mean = vec![0.0; n_species];
        let mut count = vec![0usize; n_species];
        crate::species_log::mean_heights(p, &self.species, &mut mean, &mut count);
        mean
    }
}

/// SplitMix64 as uniform numbers in [0, 1), the generator of
/// `dem_contact::bed::Lattice`'s jitter: the streams of the species, sizes and insertion.
struct Uniform(u64);

impl Uniform {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Offsets of the seed for the streams after the positions', so that adding species
/// leaves the lattice positions of a seed unchanged.
const SPECIES_STREAM: u64 = 0x5bd1_e995_0000_0001;
const SIZE_STREAM: u64 = 0x27d4_eb2f_0000_0002;

impl Scene {
    /// The number of particles the fill places: `nx · ny · nz`, or `insert.count`.
    #[must_use]
    pub fn particle_count(&self) -> u64 {
        let p = &self.particles;
        match &p.insert {
            Some(ins) => ins.count,
            None => (p.nx as u64)
                .saturating_mul(p.ny as u64)
                .saturating_mul(p.nz as u64),
        }
    }

    /// The particles the scene starts from: positions from the lattice or the random
    /// insertion, species and diameters from `particles.seed`. A single-species
    /// lattice with `nz = 1` gives the bits `Scene::lattice().build()` gives. A
    /// random insertion that finds no place for a particle is refused, naming
    /// `particles.insert.count`; so is a scene that does not validate.
    pub fn initial_fill(&self) -> Result<InitialFill, SceneError> {
        self.validate()?;
        let species = self.species()?;
        let n = self.particle_count() as usize;
        let seed = self.particles.seed;
        let of = self.species_of(&species)?;
        let mut sizes = Uniform(seed ^ SIZE_STREAM);
        let diameters: Vec<f64> = of
            .iter()
            .map(|&k| species[k].diameter(sizes.next()))
            .collect();
        let pos = match &self.particles.insert {
            None => self.lattice().sites(),
            Some(ins) => self.insert(ins, &diameters, &of, &species)?,
        };
        let mut particles = Particles::default();
        for i in 0..n {
            particles
                .push(pos[i], 0.5 * diameters[i], species[of[i]].density)
                .map_err(|e| SceneError::Range {
                    key: "particles",
                    value: format!("particle {i}"),
                    allowed: e.to_string(),
                })?;
        }
        Ok(InitialFill {
            particles,
            species: of,
        })
    }

    /// The species of each particle of the fill, by id: indices into
    /// [`Scene::species`], drawn from `particles.seed` as [`Scene::initial_fill`] draws
    /// them ([`InitialFill::species`]), without placing the particles.
    pub fn particle_species(&self) -> Result<Vec<usize>, SceneError> {
        self.species_of(&self.species()?)
    }

    /// [`Scene::particle_species`] for the scene's resolved `species`.
    fn species_of(&self, species: &[Species]) -> Result<Vec<usize>, SceneError> {
        let counts = self.species_counts(species)?;
        let mut of = Vec::with_capacity(self.particle_count() as usize);
        for (k, &c) in counts.iter().enumerate() {
            of.extend(std::iter::repeat_n(k, c as usize));
        }
        if species.len() > 1 {
            shuffle(&mut of, &mut Uniform(self.particles.seed ^ SPECIES_STREAM));
        }
        Ok(of)
    }

    /// Particles per species: the counts, or the fractions of the fill (by number, or
    /// by mass through each species' mean particle mass), rounded by largest remainder
    /// so that they add up to the fill's number.
    pub(crate) fn species_counts(&self, species: &[Species]) -> Result<Vec<u64>, SceneError> {
        let n = self.particle_count();
        let specs = &self.particles.species;
        if specs.is_empty() {
            return Ok(vec![n]);
        }
        if specs.iter().all(|s| s.count.is_some()) {
            return Ok(specs.iter().map(|s| s.count.unwrap_or(0)).collect());
        }
        let weights: Vec<f64> = specs
            .iter()
            .zip(species)
            .map(|(s, sp)| match (s.number_fraction, s.mass_fraction) {
                (Some(f), _) => f,
                (None, Some(w)) => w / sp.mean_mass(),
                (None, None) => 0.0,
            })
            .collect();
        let total: f64 = weights.iter().sum();
        let exact: Vec<f64> = weights.iter().map(|w| w / total * n as f64).collect();
        let mut counts: Vec<u64> = exact.iter().map(|x| x.floor() as u64).collect();
        let mut left = n - counts.iter().sum::<u64>().min(n);
        let mut order: Vec<usize> = (0..counts.len()).collect();
        order.sort_by(|&a, &b| {
            let (ra, rb) = (exact[a] - exact[a].floor(), exact[b] - exact[b].floor());
            rb.total_cmp(&ra).then(a.cmp(&b))
        });
        for &k in order.iter().cycle() {
            if left == 0 {
                break;
            }
            counts[k] += 1;
            left -= 1;
        }
        Ok(counts)
    }

    /// The centres of a random insertion of particles of `diameters` (their species
    /// `of`), largest first, in `ins.region`.
    fn insert(
        &self,
        ins: &InsertSpec,
        diameters: &[f64],
        of: &[usize],
        species: &[Species],
    ) -> Result<Vec<[f64; 3]>, SceneError> {
        let planar = self.dem.dimension == Dimension::Planar;
        let r = &ins.region;
        let lo = [r.x_min, r.y_min, r.z_min.unwrap_or(0.0)];
        let hi = [r.x_max, r.y_max, r.z_max.unwrap_or(self.bed.thickness)];
        let d_max = diameters.iter().copied().fold(0.0, f64::max);
        let cell = |x: [f64; 3]| x.map(|c| (c / d_max).floor() as i64);
        let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        let mut order: Vec<usize> = (0..diameters.len()).collect();
        order.sort_by(|&a, &b| diameters[b].total_cmp(&diameters[a]).then(a.cmp(&b)));
        let mut pos = vec![[0.0; 3]; diameters.len()];
        let mut rng = Uniform(self.particles.seed);
        for (placed, &i) in order.iter().enumerate() {
            let radius = 0.5 * diameters[i];
            let mut found = None;
            for _ in 0..ins.max_attempts {
                let mut x = [0.0; 3];
                for d in 0..3 {
                    x[d] = lo[d] + radius + (hi[d] - lo[d] - 2.0 * radius) * rng.next();
                }
                if planar {
                    x[2] = 0.5 * self.bed.thickness;
                }
                if is_free(&grid, &pos, diameters, x, radius, cell(x)) {
                    found = Some(x);
                    break;
                }
            }
            let Some(x) = found else {
                return Err(over_full(ins, placed, &species[of[i]].name, diameters[i]));
            };
            pos[i] = x;
            grid.entry(cell(x)).or_default().push(i);
        }
        Ok(pos)
    }
}

/// Whether a sphere of `radius` at `x` (in grid cell `c`) overlaps none placed.
fn is_free(
    grid: &HashMap<[i64; 3], Vec<usize>>,
    pos: &[[f64; 3]],
    diameters: &[f64],
    x: [f64; 3],
    radius: f64,
    c: [i64; 3],
) -> bool {
    for dx in -1..=1 {
        for dy in -1..=1 {
            for dz in -1..=1 {
                let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                    continue;
                };
                for &j in list {
                    let reach = radius + 0.5 * diameters[j];
                    let d2: f64 = (0..3).map(|d| (x[d] - pos[j][d]).powi(2)).sum();
                    if d2 < reach * reach {
                        return false;
                    }
                }
            }
        }
    }
    true
}

fn over_full(ins: &InsertSpec, placed: usize, name: &str, d: f64) -> SceneError {
    let r = &ins.region;
    SceneError::Range {
        key: "particles.insert.count",
        value: ins.count.to_string(),
        allowed: format!(
            "what the region x [{}, {}], y [{}, {}] m holds: {placed} particles were placed, \
             then one of species '{name}' (d = {d} m) found no free place in {} attempts \
             (particles.insert.max_attempts); enlarge particles.insert.region or lower the count",
            r.x_min, r.x_max, r.y_min, r.y_max, ins.max_attempts
        ),
    }
}

/// Fisher–Yates, deterministic from the stream.
fn shuffle(v: &mut [usize], rng: &mut Uniform) {
    for i in (1..v.len()).rev() {
        let j = ((rng.next() * (i + 1) as f64) as usize).min(i);
        v.swap(i, j);
    }
}
