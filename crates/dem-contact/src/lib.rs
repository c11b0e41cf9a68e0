//! Soft-sphere discrete element method (DEM) for the particle phase of a CFD–DEM
//! fluidized bed, usable alone for granular flows: spheres, walls, contact laws, a
//! neighbour list and the time integrators (the seed paper, Ku, Li & Løvås 2013, §2.1,
//! eqs. 1–2, Fig. 1; Cundall & Strack 1979; Tsuji et al. 1992).
//!
//! Each particle obeys `m dv/dt = f_c + f_ext + m g` (eq. 1) and `I dω/dt = T`
//! (eq. 2, `I = 2/5 m R²`), where `f_c` and `T` come from overlapping neighbours and
//! walls through a [`ContactLaw`] and `f_ext` is a per-particle force held over sub-steps
//! (the gas drag, in CFD–DEM).
//!
//! Main types: [`Particles`] (the spheres, structure of arrays), [`Wall`] (fixed planes),
//! [`ContactLaw`] (a law as written in a scene file; [`ContactLaw::seed`] is the seed
//! paper's) prepared into a [`ContactModel`], [`WorldSettings`] ([`Dimension`],
//! [`Integrator`], gravity, skin), and [`World`], which owns them all and advances them
//! ([`World::step`], [`World::advance`]; [`World::state`] for checkpoints). Particles of
//! several species may have a contact law per pair of species ([`SpeciesContacts`],
//! [`World::try_new_with_species`]; LIGGGHTS's per-atom-type-pair properties). [`bed`]
//! prepares and measures the seed's packed bed. Errors are [`DemError`]s.
//!
//! ```
//! use dem_contact::{ContactLaw, Dimension, Integrator, Particles, Wall, World, WorldSettings};
//! let mut p = Particles::default();
//! p.push([0.01, 0.01, 0.002], 0.002, 2700.0)?;
//! let settings = WorldSettings::new(ContactLaw::seed(), Dimension::Planar);
//! let walls = Wall::boxed([0.0; 3], [0.15, 0.9, 0.004]);
//! let mut world = World::try_new(p, walls, settings)?;
//! let dt = world.suggested_dt(20.0);
//! world.set_dt(dt)?;
//! for _ in 0..1000 {
//!     world.step(dem_contact::Par::Seq)?;
//! }
//! assert!(world.particles().pos[0][1] < 0.01); // it fell
//! # Ok::<(), dem_contact::DemError>(())
//! ```
//!
//! # Adding a contact law
//! 1. In `law.rs`, add a parameter struct and a [`ContactLaw`] variant for it (the
//!    scene-file form, serde-tagged by `law`), validate it in [`ContactLaw::prepare`],
//!    and add the [`ContactModel`] variant `prepare` returns.
//! 2. Give the new model its arms in `ContactModel`'s methods: `pair_coefficients`
//!    (the four per-contact constants, slots `K_N, C_N, K_T, C_T` of `slot::coef`,
//!    computed once per neighbour build from `m*` and `R*`), `respond` (normal force,
//!    tangential stiffness and damping, friction at overlap `δ` and rate `δ'`: the one
//!    place the force kernels dispatch on the law, called from `kernel/contact.rs` for
//!    pairs and walls alike), [`ContactModel::normal_energy`] and
//!    [`ContactModel::collision_time`] (which sets the time step).
//! 3. Tests: a binary impact against the law's analytic solution in
//!    `tests/collisions.rs` (through `tests/support/collision.rs`), the law in the
//!    dissipation property test of `tests/granular_gas.rs`, and a new variant in
//!    `tests/golden.rs` (a new pinned hash; the existing ones must not change).
//!
//! Design (see `docs/dem-contact.md`): particles are arrays of `[f64; 3]`; the neighbour
//! list is a linked-cell Verlet list with a skin, rebuilt only when a particle has moved
//! more than half the skin, with particles re-sorted by cell so that pairs come in memory
//! order. In parallel the particles are cut into contiguous blocks, one per thread; a
//! pair crossing a boundary is computed by both blocks (same inputs, same bits), and each
//! particle sums its terms in pair order, so results are bit-identical for any thread
//! count. [`World::advance`] runs many steps in one parallel region.
//! Planar mode (pseudo-2D beds one particle thick) is a compile-time specialisation: x–y
//! motion, rotation about z only, 2D arithmetic.

pub mod bed;
mod kernel;
mod law;
mod neighbours;
mod particles;
mod slot;
mod species;
mod terms;
mod wall;
mod world;

pub use law::{ContactLaw, ContactModel, HertzMindlin, LinearSpringDashpot, damping_ratio};
pub use particles::Particles;
pub use species::{PairLaw, SpeciesContacts};
pub use terms::ContactTerms;
pub use wall::Wall;
pub use world::{Dimension, Integrator, World, WorldSettings, WorldState};

/// How a hot loop may use threads. Results are bit-identical either way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Par {
    /// On the calling thread.
    #[default]
    Seq,
    /// On rayon's current thread pool (install a pool to choose the thread count). The
    /// DEM's parallel steps take whichever of the pool's threads are free; they never
    /// wait for a busy one.
    Rayon,
}

/// Errors of the DEM crate: each names the field, the value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemError {
    /// A scalar parameter out of range.
    #[error("{field} = {value} is out of range; allowed: {allowed}")]
    Parameter {
        /// The parameter.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A particle property out of range.
    #[error("particle {index}: {field} = {value} is out of range; allowed: {allowed}")]
    Particle {
        /// Index of the particle.
        index: usize,
        /// The property.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A particle starts more than 10 % of its radius inside a wall.
    #[error(
        "particle {index} at {pos:?} (radius {radius} m) starts inside wall {wall} (overlap {overlap} m)"
    )]
    InsideWall {
        /// Index of the particle.
        index: usize,
        /// Its centre.
        pos: [f64; 3],
        /// Its radius.
        radius: f64,
        /// Index of the wall.
        wall: usize,
        /// Overlap with the wall.
        overlap: f64,
    },
    /// The time step is above the stable limit of the contact law.
    #[error(
        "time step {dt} s is above the stable limit {limit} s (collision time {t_c} s / 5: a dense packing stiffens the stiffest mode about 2.5x over a binary contact, and the Verlet bound is 2/omega)"
    )]
    TimeStep {
        /// The requested step.
        dt: f64,
        /// The largest accepted step.
        limit: f64,
        /// The shortest binary collision time.
        t_c: f64,
    },
    /// A contact law of a pair of species that cannot be used.
    #[error("species pair {species:?}: {problem}")]
    SpeciesPair {
        /// The two species.
        species: [u16; 2],
        /// What is wrong.
        problem: String,
    },
    /// A particle's state became non-finite.
    #[error("particle {index} (id {id}) has a non-finite {what} at step {step}")]
    NonFinite {
        /// Index of the particle.
        index: usize,
        /// Its id.
        id: u32,
        /// Which quantity.
        what: &'static str,
        /// Step count.
        step: u64,
    },
}
