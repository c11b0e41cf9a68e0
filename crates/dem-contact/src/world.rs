//! The DEM world: particles, walls, a contact model, the neighbour list and the time
//! integrator.

// Per-particle loops index several parallel arrays with one index.
#![allow(clippy::needless_range_loop)]

mod contacts;
mod energy;
mod partition;
mod schedule;
mod settings;
mod state;

use crate::kernel::{DriftCheck, Kick, Records};
use crate::law::ContactModel;
use crate::neighbours::{NeighbourList, RebuildSpare};
use crate::slot::{coef::Coef, planar, spatial};
use crate::species::PairTable;
use crate::{ContactTerms, DemError, Par, Particles, SpeciesContacts, Wall};
use partition::Partition;
use schedule::Plan;
pub use settings::{Dimension, Integrator, WorldSettings};
pub use state::WorldState;

/// Particles, walls and contact model, advanced in time by [`World::step`].
#[derive(Debug, Clone)]
pub struct World {
    p: Particles,
    walls: Vec<Wall>,
    model: ContactModel,
    /// The laws of the pairs of species, in a world built with species
    /// ([`World::try_new_with_species`]); `None`: `model` for every contact.
    pairs: Option<PairTable>,
    /// With `pairs`, the friction coefficient of each neighbour pair (in the list's
    /// order) and of each particle against the walls; empty without.
    pair_mu: Vec<f64>,
    wall_mu: Vec<f64>,
    /// The terms of the law the kernels compute (see [`ContactTerms`]).
    terms: ContactTerms,
    settings: WorldSettings,
    nl: NeighbourList,
    /// Tangential history of particle `i` on active wall `w` at `i * stride + w`, with
    /// `stride = max(n_walls, 1)`.
    wall_hist: Vec<[f64; 3]>,
    /// The buffer `wall_hist` is permuted through at a rebuild.
    wall_hist_spare: Vec<[f64; 3]>,
    /// Work buffers of the neighbour-list rebuilds.
    rebuild_spare: RebuildSpare,
    /// Walls within reach (radius + skin) of each particle at the last build, as bits.
    wall_mask: Vec<u64>,
    /// Packed contact state the force kernels read, one record per particle (slots in
    /// `slot::planar` and `slot::spatial`): position, velocity, angular velocity and
    /// radius. Velocities are the predicted end-of-step ones for velocity Verlet.
    kin2: Records<{ planar::LEN }>,
    kin3: Records<{ spatial::LEN }>,
    /// The records a section writes for the next one (swapped in after it).
    kin2_next: Records<{ planar::LEN }>,
    kin3_next: Records<{ spatial::LEN }>,
    /// Set when the caller changed velocities, so the packed state must be refilled.
    kin_stale: bool,
    /// Contact constants of each particle against a wall (`m* = m`, `R* = R`).
    wall_coef: Vec<Coef>,
    inv_mass: Vec<f64>,
    inv_inertia: Vec<f64>,
    /// Pair forces and `Σ n × F_t` summed per particle (see `kernel::forces`).
    sum_f: Vec<[f64; 3]>,
    sum_t: Vec<[f64; 3]>,
    /// The blocks of the last parallel section.
    part: Partition,
    /// Acceleration and angular acceleration at the last force evaluation (gravity and
    /// `f_ext` included); consumed before any reordering, so never permuted.
    accel: Vec<[f64; 3]>,
    alpha: Vec<[f64; 3]>,
    /// Set when the caller may have changed `f_ext` since `accel` was computed.
    accel_stale: bool,
    dt: f64,
    steps: u64,
    t_c: f64,
}

/// Walls are tracked per particle in a 64-bit mask.
const MAX_WALLS: usize = 64;

impl World {
    /// Checks the settings and particles (at least one, with arrays of equal length,
    /// none more than 10 % of its radius inside a wall), builds the neighbour list and
    /// computes the initial forces. The time step starts at
    /// [`World::suggested_dt`]`(20)`.
    pub fn try_new(
        p: Particles,
        walls: Vec<Wall>,
        settings: WorldSettings,
    ) -> Result<Self, DemError> {
        Self::build(p, walls, settings, None)
    }

    /// As [`World::try_new`], for particles of several species whose pairs have their
    /// own contact laws (`species`, see [`SpeciesContacts`]): the contact of a particle
    /// of species `a` with one of `b` follows the law of the pair `(a, b)`, and its
    /// contact with a wall that of `(a, a)`. The time step limits come from the
    /// shortest collision time over every pair of species present and their walls.
    /// Refuses, besides what `try_new` refuses, a particle id without a species, a pair
    /// given twice, and a pair law of another kind than `settings.law` or out of range
    /// ([`DemError::SpeciesPair`]).
    pub fn try_new_with_species(
        p: Particles,
        walls: Vec<Wall>,
        settings: WorldSettings,
        species: &SpeciesContacts,
    ) -> Result<Self, DemError> {
        let table = PairTable::new(&settings.law, species, &p)?;
        Self::build(p, walls, settings, Some(table))
    }

    fn build(
        p: Particles,
        walls: Vec<Wall>,
        settings: WorldSettings,
        pairs: Option<PairTable>,
    ) -> Result<Self, DemError> {
        let model = settings.law.prepare()?;
        check_settings(&settings)?;
        check_particles(&p)?;
        let walls = active_walls(walls, settings.dimension)?;
        check_outside_walls(&p, &walls)?;
        let mut world = Self::assemble(p, walls, model, settings, pairs);
        world.dt = world.suggested_dt(20.0);
        world.fill_kin();
        world.rebuild();
        world.compute_forces(Par::Seq);
        Ok(world)
    }

    /// The world with empty derived buffers, before its first neighbour build.
    fn assemble(
        p: Particles,
        walls: Vec<Wall>,
        model: ContactModel,
        settings: WorldSettings,
        pairs: Option<PairTable>,
    ) -> Self {
        let r_max = p.radius.iter().copied().fold(0.0, f64::max);
        let (t_c, terms) = match &pairs {
            None => (
                shortest_collision_time(&model, &p),
                ContactTerms::needed(&model, settings.dimension),
            ),
            Some(t) => (
                t.shortest_collision_time(&p),
                t.needed_terms(settings.dimension),
            ),
        };
        Self {
            wall_hist: vec![[0.0; 3]; p.len() * walls.len().max(1)],
            wall_hist_spare: Vec::new(),
            rebuild_spare: RebuildSpare::default(),
            wall_mask: Vec::new(),
            p,
            walls,
            model,
            pairs,
            pair_mu: Vec::new(),
            wall_mu: Vec::new(),
            terms,
            settings,
            nl: NeighbourList::new(settings.skin_fraction * 2.0 * r_max),
            kin2: Records::default(),
            kin3: Records::default(),
            kin2_next: Records::default(),
            kin3_next: Records::default(),
            kin_stale: true,
            wall_coef: Vec::new(),
            inv_mass: Vec::new(),
            inv_inertia: Vec::new(),
            sum_f: Vec::new(),
            sum_t: Vec::new(),
            part: Partition::default(),
            accel: Vec::new(),
            alpha: Vec::new(),
            accel_stale: true,
            dt: 0.0,
            steps: 0,
            t_c,
        }
    }

    /// The particles (in the world's current order; see [`Particles::id`]).
    #[must_use]
    pub fn particles(&self) -> &Particles {
        &self.p
    }

    /// Mutable access to the external forces `f_ext` (N), e.g. to set the gas drag
    /// before a series of sub-steps. Indexed like [`World::particles`].
    pub fn external_forces_mut(&mut self) -> &mut [[f64; 3]] {
        self.accel_stale = true;
        &mut self.p.f_ext
    }

    /// Velocities, for a caller that changes them (e.g. to set an initial state).
    /// Indexed like [`World::particles`].
    pub fn velocities_mut(&mut self) -> &mut [[f64; 3]] {
        self.kin_stale = true;
        &mut self.p.vel
    }

    /// Angular velocities. Indexed like [`World::particles`].
    pub fn angular_velocities_mut(&mut self) -> &mut [[f64; 3]] {
        self.kin_stale = true;
        &mut self.p.omega
    }

    /// The walls that act (in planar mode, only those with in-plane normals).
    #[must_use]
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The terms of the contact law this world computes: those its law needs in its
    /// dimension ([`ContactTerms::needed`]) unless [`World::compute_every_term`] was
    /// called.
    #[must_use]
    pub fn contact_terms(&self) -> ContactTerms {
        self.terms
    }

    /// Computes every term of the contact law from now on, even those the law's
    /// parameters make vanish (μ = 0, e = 1): the reference path that tests and
    /// benches compare the lean one with. Results are the same bits either way.
    pub fn compute_every_term(&mut self) {
        self.terms = ContactTerms::ALL;
    }

    /// The prepared contact model.
    #[must_use]
    pub fn model(&self) -> &ContactModel {
        &self.model
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    /// Shortest binary collision time over the particle sizes present and walls (s):
    /// the linear law's damped half period, or the Hertz duration at 10 m/s impact.
    /// With species, the shortest over every pair of species present.
    #[must_use]
    pub fn collision_time(&self) -> f64 {
        self.t_c
    }

    /// `t_c / n`: the collision resolved in `n` steps (20 or more is usual; `n` below 5
    /// gives a step that [`World::set_dt`] refuses).
    #[must_use]
    pub fn suggested_dt(&self, n: f64) -> f64 {
        self.t_c / n
    }

    /// The largest accepted time step, `t_c / 5`: below the velocity Verlet stability
    /// bound `2/ω` for the stiffest mode of a dense packing, about 2.5 times the binary
    /// contact frequency.
    #[must_use]
    pub fn max_dt(&self) -> f64 {
        self.t_c / 5.0
    }

    /// Sets the time step (s), refusing one that is not finite and positive, or above
    /// [`World::max_dt`].
    pub fn set_dt(&mut self, dt: f64) -> Result<(), DemError> {
        self.check_dt(dt)?;
        self.dt = dt;
        Ok(())
    }

    /// Refuses a time step that is not finite and positive, or above the limit.
    fn check_dt(&self, dt: f64) -> Result<(), DemError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DemError::Parameter {
                field: "dt",
                value: dt,
                allowed: "finite and > 0 s",
            });
        }
        if dt > self.max_dt() {
            return Err(DemError::TimeStep {
                dt,
                limit: self.max_dt(),
                t_c: self.t_c,
            });
        }
        Ok(())
    }

    /// The time step (s).
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Neighbour-list builds so far.
    #[must_use]
    pub fn neighbour_builds(&self) -> u64 {
        self.nl.builds
    }

    /// Number of pairs in the neighbour list.
    #[must_use]
    pub fn neighbour_pairs(&self) -> usize {
        self.nl.pairs.len()
    }

    /// Advances one time step: [`World::advance`]`(1, par)`.
    pub fn step(&mut self, par: Par) -> Result<(), DemError> {
        self.advance(1, par)
    }

    /// Advances `n` time steps with `f_ext` held, bit-identical to `n` calls of
    /// [`World::step`] but faster: between steps inside the call, the closing half kick
    /// of one step, the next step's opening kick and drift and the packing of the next
    /// contact records are one pass over the particles, so that a step is one parallel
    /// section (pairs, walls, kicks) instead of two. Stops with
    /// [`DemError::NonFinite`] (state left as it was computed, for inspection) if a
    /// velocity or position turns non-finite.
    pub fn advance(&mut self, n: u64, par: Par) -> Result<(), DemError> {
        if n == 0 {
            return Ok(());
        }
        if self.kin_stale {
            self.fill_kin();
        }
        if self.accel_stale {
            self.refresh_accel();
        }
        match self.settings.dimension {
            Dimension::Planar => self.advance_dim::<false>(n, par),
            Dimension::Spatial => self.advance_dim::<true>(n, par),
        }
    }

    fn advance_dim<const D3: bool>(&mut self, n: u64, par: Par) -> Result<(), DemError> {
        let dt = self.dt;
        let verlet = self.settings.integrator == Integrator::VelocityVerlet;
        // Velocity Verlet: kick Δt/2, drift Δt, forces, kick Δt/2. Euler (§2.4):
        // forces, then v += a Δt and x += v Δt.
        let open = Kick {
            h_v: if verlet { 0.5 * dt } else { dt },
            h_x: dt,
            h_pred: if verlet { 0.5 * dt } else { 0.0 },
        };
        let plan = Plan::Advance {
            verlet,
            n,
            h_close: if verlet { 0.5 * dt } else { 0.0 },
            open,
        };
        let steps0 = self.steps;
        let mut g = 0;
        while g < plan.sections() {
            let (ran, last) = self.region::<D3>(par, plan, g);
            g += ran;
            self.steps = steps0 + plan.steps_in(g);
            if plan.phase(g - 1).drifts() {
                // The drift of section g − 1 belongs to step g of this call.
                self.after_drift(last, steps0 + g)?;
            }
        }
        Ok(())
    }

    /// After a drift: stops if a state is not finite, and rebuilds the neighbour list if
    /// some particle has moved more than half the skin since the last build.
    fn after_drift(&mut self, check: DriftCheck, step: u64) -> Result<(), DemError> {
        if let Some(i) = check.non_finite() {
            return Err(self.non_finite(i, step));
        }
        if check.max_disp2 > 0.25 * self.nl.skin * self.nl.skin {
            self.rebuild();
        }
        Ok(())
    }
    fn non_finite(&self, i: usize, step: u64) -> DemError {
        // Report by position, the state as it is now.
        let i = (0..self.p.len())
            .find(|&k| {
                !self.p.pos[k]
                    .iter()
                    .chain(&self.p.vel[k])
                    .all(|c| c.is_finite())
            })
            .unwrap_or(i.min(self.p.len().saturating_sub(1)));
        let what = if self.p.pos[i].iter().all(|c| c.is_finite()) {
            "velocity"
        } else {
            "position"
        };
        DemError::NonFinite {
            index: i,
            id: self.p.id[i],
            what,
            step,
        }
    }

    /// Fills the packed contact state from the particles' current state.
    fn fill_kin(&mut self) {
        let p = &self.p;
        let n = p.len();
        let (x, v, w, r) = (&p.pos, &p.vel, &p.omega, &p.radius);
        if self.settings.dimension == Dimension::Spatial {
            let rec = |i: usize| spatial::record(x[i], v[i], w[i], r[i]);
            self.kin3 = (0..n).map(rec).collect::<Vec<_>>().into();
        } else {
            let rec = |i: usize| planar::record(x[i], v[i], w[i], r[i]);
            self.kin2 = (0..n).map(rec).collect::<Vec<_>>().into();
        }
        self.kin_stale = false;
    }

    /// Recomputes the accelerations from the stored contact forces, after the caller
    /// changed `f_ext`.
    fn refresh_accel(&mut self) {
        let g = self.settings.gravity;
        let p = &self.p;
        let n = p.len();
        self.accel.resize(n, [0.0; 3]);
        self.alpha.resize(n, [0.0; 3]);
        for i in 0..n {
            for k in 0..3 {
                self.accel[i][k] = (p.f_contact[i][k] + p.f_ext[i][k]) * self.inv_mass[i] + g[k];
                self.alpha[i][k] = p.torque[i][k] * self.inv_inertia[i];
            }
        }
        self.accel_stale = false;
    }

    /// Rebuilds the neighbour list, reorders the per-particle state with the
    /// particles, and refreshes the constants and wall masks.
    /// The kernels' `kin*_next` buffers serve as the spare of the records' permutation:
    /// every section writes them in full before reading them.
    fn rebuild(&mut self) {
        let n_w = self.walls.len().max(1);
        let (wall_hist, wall_spare) = (&mut self.wall_hist, &mut self.wall_hist_spare);
        let (k2, k2n) = (&mut self.kin2, &mut self.kin2_next);
        let (k3, k3n) = (&mut self.kin3, &mut self.kin3_next);
        let d3 = self.settings.dimension == Dimension::Spatial;
        let permute = |order: &[u32]| {
            wall_spare.clear();
            for &o in order {
                let o = o as usize;
                wall_spare.extend_from_slice(&wall_hist[o * n_w..(o + 1) * n_w]);
            }
            std::mem::swap(wall_hist, wall_spare);
            if d3 {
                k3.permute(order, k3n);
            } else {
                k2.permute(order, k2n);
            }
        };
        let spare = &mut self.rebuild_spare;
        if d3 {
            self.nl.rebuild::<true>(&mut self.p, spare, permute);
        } else {
            self.nl.rebuild::<false>(&mut self.p, spare, permute);
        }
        self.refresh_constants();
        self.refresh_wall_mask();
    }

    /// Per-pair and per-particle constants, in the order of the last build.
    fn refresh_constants(&mut self) {
        if self.pairs.is_some() {
            self.refresh_pair_constants();
        } else {
            self.refresh_one_law_constants();
        }
        self.inv_mass.clear();
        self.inv_mass.extend(self.p.mass.iter().map(|m| 1.0 / m));
        self.inv_inertia.clear();
        self.inv_inertia
            .extend((0..self.p.len()).map(|i| 1.0 / self.p.inertia(i)));
    }

    /// The contact constants of a world of one law.
    fn refresh_one_law_constants(&mut self) {
        let p = &self.p;
        let model = self.model;
        self.nl.coef.clear();
        self.nl.coef.extend(self.nl.pairs.iter().map(|&[i, j]| {
            let (i, j) = (i as usize, j as usize);
            let m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
            let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
            model.pair_coefficients(m_eff, r_eff)
        }));
        self.wall_coef.clear();
        self.wall_coef
            .extend((0..p.len()).map(|i| model.pair_coefficients(p.mass[i], p.radius[i])));
    }

    /// The contact constants of a world with species: each pair's and each wall
    /// contact's from its own law, with their friction coefficients.
    fn refresh_pair_constants(&mut self) {
        let (p, Some(table)) = (&self.p, &self.pairs) else {
            return;
        };
        self.nl.coef.clear();
        self.nl.coef.extend(self.nl.pairs.iter().map(|&[i, j]| {
            let (i, j) = (i as usize, j as usize);
            let m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
            let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
            table.pair_model(p, i, j).pair_coefficients(m_eff, r_eff)
        }));
        self.wall_coef.clear();
        self.wall_coef.extend((0..p.len()).map(|i| {
            table
                .wall_model(p, i)
                .pair_coefficients(p.mass[i], p.radius[i])
        }));
        self.refresh_friction();
    }

    /// With species, the friction coefficient of each pair and wall contact, in the
    /// order of the last build.
    fn refresh_friction(&mut self) {
        let (p, Some(table)) = (&self.p, &self.pairs) else {
            return;
        };
        self.pair_mu.clear();
        self.pair_mu.extend(
            self.nl
                .pairs
                .iter()
                .map(|&[i, j]| table.pair_model(p, i as usize, j as usize).friction()),
        );
        self.wall_mu.clear();
        self.wall_mu
            .extend((0..p.len()).map(|i| table.wall_model(p, i).friction()));
    }

    /// The law between particles `i` and `j` (indices in the world's current order).
    fn pair_model(&self, i: usize, j: usize) -> &ContactModel {
        match &self.pairs {
            None => &self.model,
            Some(t) => t.pair_model(&self.p, i, j),
        }
    }

    /// The law of particle `i` against the walls.
    fn wall_model(&self, i: usize) -> &ContactModel {
        match &self.pairs {
            None => &self.model,
            Some(t) => t.wall_model(&self.p, i),
        }
    }

    /// The walls each particle may touch before the next build.
    fn refresh_wall_mask(&mut self) {
        // A particle moves less than half the skin before the next build, so a wall
        // farther than R + skin now cannot be touched before then.
        let p = &self.p;
        let skin = self.nl.skin;
        self.wall_mask.clear();
        self.wall_mask.extend((0..p.len()).map(|i| {
            self.walls
                .iter()
                .enumerate()
                .filter(|(_, w)| w.distance(p.pos[i]) < p.radius[i] + skin)
                .fold(0u64, |m, (wi, _)| m | (1u64 << wi))
        }));
    }

    /// Computes contact forces and torques at the current state (no integration).
    pub fn compute_forces(&mut self, par: Par) {
        if self.kin_stale {
            self.fill_kin();
        }
        match self.settings.dimension {
            Dimension::Planar => self.region::<false>(par, Plan::Forces, 0),
            Dimension::Spatial => self.region::<true>(par, Plan::Forces, 0),
        };
    }
}

/// Refuses a skin outside (0, 2] diameters and a non-finite gravity.
fn check_settings(settings: &WorldSettings) -> Result<(), DemError> {
    let sf = settings.skin_fraction;
    if !(sf.is_finite() && sf > 0.0 && sf <= 2.0) {
        return Err(DemError::Parameter {
            field: "skin_fraction",
            value: sf,
            allowed: "(0, 2] particle diameters",
        });
    }
    for (k, g) in settings.gravity.iter().enumerate() {
        if !g.is_finite() {
            return Err(DemError::Parameter {
                field: ["gravity.x", "gravity.y", "gravity.z"][k],
                value: *g,
                allowed: "finite",
            });
        }
    }
    Ok(())
}

/// Refuses an empty set of particles (it has no collision time, so no time step) and
/// one whose per-particle arrays differ in length (they are public fields).
fn check_particles(p: &Particles) -> Result<(), DemError> {
    if p.is_empty() {
        return Err(DemError::Parameter {
            field: "particles",
            value: 0.0,
            allowed: "at least one particle",
        });
    }
    let lengths = [
        ("particles.id", p.id.len()),
        ("particles.vel", p.vel.len()),
        ("particles.omega", p.omega.len()),
        ("particles.radius", p.radius.len()),
        ("particles.mass", p.mass.len()),
        ("particles.f_ext", p.f_ext.len()),
        ("particles.f_contact", p.f_contact.len()),
        ("particles.torque", p.torque.len()),
    ];
    for (field, len) in lengths {
        if len != p.len() {
            return Err(DemError::Parameter {
                field,
                value: len as f64,
                allowed: "one entry per particle (the length of particles.pos)",
            });
        }
    }
    Ok(())
}

/// The walls that act in `dimension` (planar: those with in-plane normals), at most
/// [`MAX_WALLS`].
fn active_walls(walls: Vec<Wall>, dimension: Dimension) -> Result<Vec<Wall>, DemError> {
    let planar = dimension == Dimension::Planar;
    let walls: Vec<Wall> = walls
        .into_iter()
        .filter(|w| !planar || w.is_in_plane())
        .collect();
    if walls.len() > MAX_WALLS {
        return Err(DemError::Parameter {
            field: "walls",
            value: walls.len() as f64,
            allowed: "at most 64 active walls",
        });
    }
    Ok(walls)
}

/// Refuses a particle that starts more than 10 % of its radius inside a wall.
fn check_outside_walls(p: &Particles, walls: &[Wall]) -> Result<(), DemError> {
    // A packed bed rests on its walls with small contact overlaps (~0.03 % of R under
    // the seed's bed weight); more than 10 % of R is a particle placed inside.
    for i in 0..p.len() {
        for (wi, w) in walls.iter().enumerate() {
            let overlap = p.radius[i] - w.distance(p.pos[i]);
            if overlap > 0.1 * p.radius[i] {
                return Err(DemError::InsideWall {
                    index: i,
                    pos: p.pos[i],
                    radius: p.radius[i],
                    wall: wi,
                    overlap,
                });
            }
        }
    }
    Ok(())
}

/// Shortest binary collision time among the particle sizes present (pairs of the
/// lightest particle with itself, and with a wall).
fn shortest_collision_time(model: &ContactModel, p: &Particles) -> f64 {
    if p.is_empty() {
        return f64::INFINITY;
    }
    let i = (0..p.len())
        .min_by(|&a, &b| p.mass[a].total_cmp(&p.mass[b]))
        .unwrap_or(0);
    let (m, r) = (p.mass[i], p.radius[i]);
    model
        .collision_time(0.5 * m, 0.5 * r, 10.0)
        .min(model.collision_time(m, r, 10.0))
}
