//! The DEM world: particles, walls, a contact model, the neighbour list and the time
//! integrator.

// The kernels index several parallel arrays with one index; iterator zips would hide
// which particle each access belongs to.
#![allow(clippy::needless_range_loop)]

use crate::law::ContactModel;
use crate::neighbours::NeighbourList;
use crate::{ContactLaw, DemError, Par, Particles, Wall};
use rayon::prelude::*;

/// Planar (pseudo-2D, motion in x–y, rotation about z) or full 3D.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Dimension {
    /// x–y motion only, rotation about z only; walls whose normal has a z component
    /// are inactive. For beds one particle thick, like the seed's.
    #[default]
    Planar,
    /// Full 3D, with front and back walls.
    Spatial,
}

/// Time integration of eqs. 1–2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Integrator {
    /// First-order Euler as DEM codes use it (the seed's §2.4): forces at `t_n`, then
    /// `v_{n+1} = v_n + a_n Δt`, `x_{n+1} = x_n + v_{n+1} Δt` (semi-implicit: the
    /// fully explicit update of `x` with `v_n` is unstable for an undamped spring).
    Euler,
    /// Second-order velocity Verlet: half kick, drift, forces, half kick. Dashpots and
    /// the tangential spring see the predicted end-of-step velocity
    /// `v_{n+1/2} + a_n Δt/2`, so that velocity-dependent forces are second-order too
    /// (LIGGGHTS's `nve/sphere` uses `v_{n+1/2}`, first order in the damping: 1.7 % off
    /// in `e` at e = 0.05 with 200 steps per collision).
    #[default]
    VelocityVerlet,
}

/// Settings of a [`World`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct WorldSettings {
    /// The contact law (particle–particle and particle–wall).
    pub law: ContactLaw,
    /// Planar or 3D.
    pub dimension: Dimension,
    /// Time integrator.
    pub integrator: Integrator,
    /// Gravity (m/s²).
    pub gravity: [f64; 3],
    /// Verlet skin as a fraction of the largest particle diameter (default 0.25, the
    /// LIGGGHTS peer's 1 mm for 4 mm spheres).
    pub skin_fraction: f64,
}

impl WorldSettings {
    /// Velocity Verlet, gravity 9.81 m/s² along −y, skin d/4.
    #[must_use]
    pub fn new(law: ContactLaw, dimension: Dimension) -> Self {
        Self {
            law,
            dimension,
            integrator: Integrator::VelocityVerlet,
            gravity: [0.0, -9.81, 0.0],
            skin_fraction: 0.25,
        }
    }

    /// The same settings with another integrator.
    #[must_use]
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }

    /// The same settings with another gravity vector.
    #[must_use]
    pub fn with_gravity(mut self, gravity: [f64; 3]) -> Self {
        self.gravity = gravity;
        self
    }
}

/// Particles, walls and contact model, advanced in time by [`World::step`].
#[derive(Debug, Clone)]
pub struct World {
    p: Particles,
    walls: Vec<Wall>,
    model: ContactModel,
    settings: WorldSettings,
    nl: NeighbourList,
    /// Tangential history of particle `i` on active wall `w` at `i * stride + w`, with
    /// `stride = max(n_walls, 1)`.
    wall_hist: Vec<[f64; 3]>,
    /// Walls within reach (radius + skin) of each particle at the last build, as bits.
    wall_mask: Vec<u64>,
    /// Packed contact state the force kernels read, one record per particle: planar
    /// `[x, y, v_x, v_y, ω_z, R]`, 3D `[x, y, z, v_x, v_y, v_z, ω_x, ω_y, ω_z, R]`.
    /// Velocities are the predicted end-of-step ones for velocity Verlet.
    kin2: Vec<[f64; 6]>,
    kin3: Vec<[f64; 10]>,
    /// Set when the caller changed velocities, so the packed state must be refilled.
    kin_stale: bool,
    /// Contact constants of each particle against a wall (`m* = m`, `R* = R`).
    wall_coef: Vec<[f64; 4]>,
    inv_mass: Vec<f64>,
    inv_inertia: Vec<f64>,
    /// Sequential path: pair forces and `Σ n × F_t` summed per particle directly, in
    /// pair order (which is the gather's order, so the result is bit-identical).
    sum_f: Vec<[f64; 3]>,
    sum_t: Vec<[f64; 3]>,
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

/// Everything of a [`World`] that changes as it steps — particles in the world's internal
/// order, neighbour list with contact history, wall histories, the accelerations velocity
/// Verlet carries between steps, the step count — so that
/// [`World::restore`] on a world built from the same particles, walls and settings
/// continues bit for bit as the original would have (checkpoint and restart). Opaque;
/// serialisable with the `serde` feature.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WorldState {
    p: Particles,
    nl: NeighbourList,
    wall_hist: Vec<[f64; 3]>,
    wall_mask: Vec<u64>,
    kin2: Vec<[f64; 6]>,
    kin3: Vec<[f64; 10]>,
    kin_stale: bool,
    wall_coef: Vec<[f64; 4]>,
    inv_mass: Vec<f64>,
    inv_inertia: Vec<f64>,
    accel: Vec<[f64; 3]>,
    alpha: Vec<[f64; 3]>,
    accel_stale: bool,
    dt: f64,
    steps: u64,
}

impl WorldState {
    /// The particles, in the world's internal order.
    #[must_use]
    pub fn particles(&self) -> &Particles {
        &self.p
    }
}

const PARTICLE_CHUNK: usize = 256;
const PAIR_CHUNK: usize = 1024;
/// Walls are tracked per particle in a 64-bit mask.
const MAX_WALLS: usize = 64;

impl World {
    /// Checks the settings and particles (none may start more than 10 % of its radius
    /// inside a wall), builds the
    /// neighbour list and computes the initial forces. The time step starts at
    /// [`World::suggested_dt`]`(20)`.
    pub fn try_new(
        p: Particles,
        walls: Vec<Wall>,
        settings: WorldSettings,
    ) -> Result<Self, DemError> {
        let model = settings.law.prepare()?;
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
        let planar = settings.dimension == Dimension::Planar;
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
        let r_max = p.radius.iter().copied().fold(0.0, f64::max);
        let t_c = shortest_collision_time(&model, &p);
        let mut world = Self {
            wall_hist: vec![[0.0; 3]; p.len() * walls.len().max(1)],
            wall_mask: Vec::new(),
            p,
            walls,
            model,
            settings,
            nl: NeighbourList::new(sf * 2.0 * r_max),
            kin2: Vec::new(),
            kin3: Vec::new(),
            kin_stale: true,
            wall_coef: Vec::new(),
            inv_mass: Vec::new(),
            inv_inertia: Vec::new(),
            sum_f: Vec::new(),
            sum_t: Vec::new(),
            accel: Vec::new(),
            alpha: Vec::new(),
            accel_stale: true,
            dt: 0.0,
            steps: 0,
            t_c,
        };
        world.dt = world.suggested_dt(20.0);
        world.fill_kin();
        world.rebuild();
        world.compute_forces(Par::Seq);
        Ok(world)
    }

    /// A copy of the changing state, for a checkpoint.
    #[must_use]
    pub fn state(&self) -> WorldState {
        WorldState {
            p: self.p.clone(),
            nl: self.nl.clone(),
            wall_hist: self.wall_hist.clone(),
            wall_mask: self.wall_mask.clone(),
            kin2: self.kin2.clone(),
            kin3: self.kin3.clone(),
            kin_stale: self.kin_stale,
            wall_coef: self.wall_coef.clone(),
            inv_mass: self.inv_mass.clone(),
            inv_inertia: self.inv_inertia.clone(),
            accel: self.accel.clone(),
            alpha: self.alpha.clone(),
            accel_stale: self.accel_stale,
            dt: self.dt,
            steps: self.steps,
        }
    }

    /// Continues from `state`, taken by [`World::state`] of a world with the same
    /// walls and settings. Refuses a state of another particle count or wall count, or
    /// whose time step breaks this world's limit.
    pub fn restore(&mut self, state: WorldState) -> Result<(), DemError> {
        let stride = self.walls.len().max(1);
        if state.p.len() != self.p.len() || state.wall_hist.len() != state.p.len() * stride {
            return Err(DemError::Parameter {
                field: "state",
                value: state.p.len() as f64,
                allowed: "a state of a world with the same particles and walls",
            });
        }
        if !(state.dt > 0.0 && state.dt <= self.max_dt()) {
            return Err(DemError::TimeStep {
                dt: state.dt,
                limit: self.max_dt(),
                t_c: self.t_c,
            });
        }
        let WorldState {
            p,
            nl,
            wall_hist,
            wall_mask,
            kin2,
            kin3,
            kin_stale,
            wall_coef,
            inv_mass,
            inv_inertia,
            accel,
            alpha,
            accel_stale,
            dt,
            steps,
        } = state;
        self.p = p;
        self.nl = nl;
        self.wall_hist = wall_hist;
        self.wall_mask = wall_mask;
        self.kin2 = kin2;
        self.kin3 = kin3;
        self.kin_stale = kin_stale;
        self.wall_coef = wall_coef;
        self.inv_mass = inv_mass;
        self.inv_inertia = inv_inertia;
        self.accel = accel;
        self.alpha = alpha;
        self.accel_stale = accel_stale;
        self.dt = dt;
        self.steps = steps;
        Ok(())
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
    #[must_use]
    pub fn collision_time(&self) -> f64 {
        self.t_c
    }

    /// `t_c / n`: the collision resolved in `n` steps (20 or more is usual).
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

    /// Sets the time step, refusing one above [`World::max_dt`].
    pub fn set_dt(&mut self, dt: f64) -> Result<(), DemError> {
        if !(dt.is_finite() && dt > 0.0 && dt <= self.max_dt()) {
            return Err(DemError::TimeStep {
                dt,
                limit: self.max_dt(),
                t_c: self.t_c,
            });
        }
        self.dt = dt;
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

    /// Elastic energy stored in the normal springs of all contacts, walls included (J).
    /// (Tangential springs: [`tangential_energy`](Self::tangential_energy).)
    #[must_use]
    pub fn elastic_energy(&self) -> f64 {
        let p = &self.p;
        let dk = if self.settings.dimension == Dimension::Spatial {
            3
        } else {
            2
        };
        let mut e = 0.0;
        for &[i, j] in &self.nl.pairs {
            let (i, j) = (i as usize, j as usize);
            let mut d2 = 0.0;
            for k in 0..dk {
                let d = p.pos[j][k] - p.pos[i][k];
                d2 += d * d;
            }
            let delta = p.radius[i] + p.radius[j] - d2.sqrt();
            if delta > 0.0 {
                let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
                e += self.model.normal_energy(delta, r_eff);
            }
        }
        for i in 0..p.len() {
            for w in &self.walls {
                let delta = p.radius[i] - w.distance(p.pos[i]);
                if delta > 0.0 {
                    e += self.model.normal_energy(delta, p.radius[i]);
                }
            }
        }
        e
    }

    /// Elastic energy stored in the tangential springs of all contacts, walls included
    /// (J): `k_t |s|²/2` with `s` the contact's tangential history and `k_t` its
    /// stiffness at the current overlap (Hertz–Mindlin: `k_t0 √δ`). With friction, a
    /// contact's sliding is bounded by this store, so the mechanical energy that can
    /// only decrease is kinetic + [`elastic_energy`](Self::elastic_energy) + this.
    #[must_use]
    pub fn tangential_energy(&self) -> f64 {
        let p = &self.p;
        let dk = if self.settings.dimension == Dimension::Spatial {
            3
        } else {
            2
        };
        let spring = |coef: &[f64; 4], delta: f64, h: &[f64; 3]| {
            let k_t = self.model.respond(coef, delta, 0.0).k_t;
            0.5 * k_t * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
        };
        let mut e = 0.0;
        for ((&[i, j], coef), h) in self.nl.pairs.iter().zip(&self.nl.coef).zip(&self.nl.hist) {
            let (i, j) = (i as usize, j as usize);
            let mut d2 = 0.0;
            for k in 0..dk {
                let d = p.pos[j][k] - p.pos[i][k];
                d2 += d * d;
            }
            let delta = p.radius[i] + p.radius[j] - d2.sqrt();
            if delta > 0.0 {
                e += spring(coef, delta, h);
            }
        }
        let stride = self.walls.len().max(1);
        for i in 0..p.len() {
            for (wi, w) in self.walls.iter().enumerate() {
                let delta = p.radius[i] - w.distance(p.pos[i]);
                if delta > 0.0 {
                    e += spring(&self.wall_coef[i], delta, &self.wall_hist[i * stride + wi]);
                }
            }
        }
        e
    }

    /// Gravitational potential energy relative to the origin (J).
    #[must_use]
    pub fn potential_energy(&self) -> f64 {
        let g = self.settings.gravity;
        (0..self.p.len())
            .map(|i| {
                let x = self.p.pos[i];
                -self.p.mass[i] * (g[0] * x[0] + g[1] * x[1] + g[2] * x[2])
            })
            .sum()
    }

    /// Advances one time step. Stops with [`DemError::NonFinite`] (state left as it was
    /// computed, for inspection) if a velocity or position turns non-finite.
    pub fn step(&mut self, par: Par) -> Result<(), DemError> {
        if self.kin_stale {
            self.fill_kin();
        }
        match self.settings.dimension {
            Dimension::Planar => self.step_dim::<false>(par),
            Dimension::Spatial => self.step_dim::<true>(par),
        }
    }

    fn step_dim<const D3: bool>(&mut self, par: Par) -> Result<(), DemError> {
        let dt = self.dt;
        let bad = match self.settings.integrator {
            Integrator::VelocityVerlet => {
                let (moved, bad) = self.kick_drift::<D3>(par, 0.5 * dt, dt);
                if moved {
                    self.rebuild();
                }
                self.pair_forces::<D3>(par);
                self.gather::<D3>(par, 0.5 * dt);
                bad
            }
            Integrator::Euler => {
                self.pair_forces::<D3>(par);
                self.gather::<D3>(par, 0.0);
                let (moved, bad) = self.kick_drift::<D3>(par, dt, dt);
                if moved {
                    self.rebuild();
                }
                bad
            }
        };
        self.steps += 1;
        match bad {
            usize::MAX => Ok(()),
            i => Err(self.non_finite(i)),
        }
    }

    fn non_finite(&self, i: usize) -> DemError {
        // `i` indexes the order before any rebuild of this step; report by position.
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
            step: self.steps,
        }
    }

    /// Fills the packed contact state from the particles' current state.
    fn fill_kin(&mut self) {
        let p = &self.p;
        let n = p.len();
        if self.settings.dimension == Dimension::Spatial {
            self.kin3.clear();
            self.kin3.extend((0..n).map(|i| {
                let (x, v, w) = (p.pos[i], p.vel[i], p.omega[i]);
                [
                    x[0],
                    x[1],
                    x[2],
                    v[0],
                    v[1],
                    v[2],
                    w[0],
                    w[1],
                    w[2],
                    p.radius[i],
                ]
            }));
        } else {
            self.kin2.clear();
            self.kin2.extend((0..n).map(|i| {
                let (x, v, w) = (p.pos[i], p.vel[i], p.omega[i]);
                [x[0], x[1], v[0], v[1], w[2], p.radius[i]]
            }));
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

    fn rebuild(&mut self) {
        let n_w = self.walls.len().max(1);
        let (wall_hist, k2, k3) = (&mut self.wall_hist, &mut self.kin2, &mut self.kin3);
        let d3 = self.settings.dimension == Dimension::Spatial;
        let permute = |order: &[u32]| {
            let old = std::mem::take(wall_hist);
            wall_hist.reserve(old.len());
            for &o in order {
                let o = o as usize;
                wall_hist.extend_from_slice(&old[o * n_w..(o + 1) * n_w]);
            }
            if d3 {
                let old = std::mem::take(k3);
                k3.extend(order.iter().map(|&o| old[o as usize]));
            } else {
                let old = std::mem::take(k2);
                k2.extend(order.iter().map(|&o| old[o as usize]));
            }
        };
        if d3 {
            self.nl.rebuild::<true>(&mut self.p, permute);
        } else {
            self.nl.rebuild::<false>(&mut self.p, permute);
        }
        // Per-pair and per-particle constants, in the new order.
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
        self.inv_mass.clear();
        self.inv_mass.extend(p.mass.iter().map(|m| 1.0 / m));
        self.inv_inertia.clear();
        self.inv_inertia
            .extend((0..p.len()).map(|i| 1.0 / p.inertia(i)));
        // A particle moves less than half the skin before the next build, so a wall
        // farther than R + skin now cannot be touched before then.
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
            Dimension::Planar => {
                self.pair_forces::<false>(par);
                self.gather::<false>(par, 0.0);
            }
            Dimension::Spatial => {
                self.pair_forces::<true>(par);
                self.gather::<true>(par, 0.0);
            }
        }
    }

    /// `v += a h_v`, `ω += α h_v`, then `x += v h_x`, and the packed contact state
    /// (with the predicted velocity `v + a h_v` for velocity Verlet). Returns whether
    /// some particle has moved more than half the skin since the last build, and the
    /// first particle whose state is not finite (`usize::MAX` if none).
    fn kick_drift<const D3: bool>(&mut self, par: Par, h_v: f64, h_x: f64) -> (bool, usize) {
        if self.accel_stale {
            self.refresh_accel();
        }
        let half_skin2 = 0.25 * self.nl.skin * self.nl.skin;
        let h_pred = if self.settings.integrator == Integrator::VelocityVerlet {
            h_v
        } else {
            0.0
        };
        let p = &mut self.p;
        let (accel, alpha, radius) = (&self.accel, &self.alpha, &p.radius);
        let at_build = &self.nl.pos_at_build;
        let work = |c: usize,
                    pos: &mut [[f64; 3]],
                    vel: &mut [[f64; 3]],
                    omega: &mut [[f64; 3]],
                    k2: &mut [[f64; 6]],
                    k3: &mut [[f64; 10]]|
         -> (f64, usize) {
            let base = c * PARTICLE_CHUNK;
            let mut max_d2 = 0.0f64;
            let mut bad = usize::MAX;
            for l in 0..pos.len() {
                let i = base + l;
                let dims = if D3 { 3 } else { 2 };
                let mut d2 = 0.0;
                let mut vp = [0.0; 3];
                for k in 0..dims {
                    let a = accel[i][k];
                    vel[l][k] += h_v * a;
                    vp[k] = vel[l][k] + h_pred * a;
                    pos[l][k] += h_x * vel[l][k];
                    let d = pos[l][k] - at_build[i][k];
                    d2 += d * d;
                }
                let mut wp = [0.0; 3];
                let ks = if D3 { 0 } else { 2 };
                for k in ks..3 {
                    let al = alpha[i][k];
                    omega[l][k] += h_v * al;
                    wp[k] = omega[l][k] + h_pred * al;
                }
                let x = pos[l];
                if D3 {
                    k3[l] = [
                        x[0], x[1], x[2], vp[0], vp[1], vp[2], wp[0], wp[1], wp[2], radius[i],
                    ];
                } else {
                    k2[l] = [x[0], x[1], vp[0], vp[1], wp[2], radius[i]];
                }
                // A non-finite position makes d2 NaN.
                let ok = d2.is_finite() && vp.iter().all(|v| v.is_finite());
                if !ok && bad == usize::MAX {
                    bad = i;
                }
                max_d2 = max_d2.max(d2);
            }
            (max_d2, bad)
        };
        let merge = |a: (f64, usize), b: (f64, usize)| (a.0.max(b.0), a.1.min(b.1));
        const C: usize = PARTICLE_CHUNK;
        // Only one of the two packed arrays is in use; the other gets empty chunks.
        let (k2, k3) = (&mut self.kin2, &mut self.kin3);
        let (c2, c3) = if D3 { (1, C) } else { (C, 1) };
        let n_chunks = p.len().div_ceil(C);
        if D3 {
            k2.clear();
            k2.resize(n_chunks, [0.0; 6]);
        } else {
            k3.clear();
            k3.resize(n_chunks, [0.0; 10]);
        }
        let (max_d2, bad) = match par {
            Par::Seq => p
                .pos
                .chunks_mut(C)
                .zip(p.vel.chunks_mut(C))
                .zip(p.omega.chunks_mut(C))
                .zip(k2.chunks_mut(c2))
                .zip(k3.chunks_mut(c3))
                .enumerate()
                .map(|(c, ((((a, b), d), e), f))| work(c, a, b, d, e, f))
                .fold((0.0, usize::MAX), merge),
            Par::Rayon => p
                .pos
                .par_chunks_mut(C)
                .zip(p.vel.par_chunks_mut(C))
                .zip(p.omega.par_chunks_mut(C))
                .zip(k2.par_chunks_mut(c2))
                .zip(k3.par_chunks_mut(c3))
                .enumerate()
                .map(|(c, ((((a, b), d), e), f))| work(c, a, b, d, e, f))
                .reduce(|| (0.0, usize::MAX), merge),
        };
        if D3 {
            k2.clear();
        } else {
            k3.clear();
        }
        (max_d2 > half_skin2, bad)
    }

    /// Per-pair contact forces into the pair buffer, in parallel over chunks of pairs
    /// (each pair is independent). In planar mode a force record holds
    /// `(f_x, f_y, (n × F_t)_z)` and the torque-arm buffer is unused. (Accumulating
    /// each first particle's sum here instead, to halve the gather's reads, measured
    /// 27 % slower in planar mode: the per-particle inner loops are too short.)
    fn pair_forces<const D3: bool>(&mut self, par: Par) {
        if par == Par::Seq {
            self.pair_forces_direct::<D3>();
            return;
        }
        let dt = self.dt;
        let model = self.model;
        let (k2, k3) = (&self.kin2, &self.kin3);
        let nl = &mut self.nl;
        let (pairs, coef) = (&nl.pairs, &nl.coef);
        let work =
            |c: usize, hist: &mut [[f64; 3]], force: &mut [[f64; 3]], arm: &mut [[f64; 3]]| {
                let base = c * PAIR_CHUNK;
                let len = hist.len();
                // Zipped slices: only the two particle records are bounds-checked.
                let pk = &pairs[base..base + len];
                let ck = &coef[base..base + len];
                if D3 {
                    for ((((&[i, j], coef), h), f_out), a_out) in pk
                        .iter()
                        .zip(ck)
                        .zip(hist.iter_mut())
                        .zip(force.iter_mut())
                        .zip(arm.iter_mut())
                    {
                        let (a, b) = (&k3[i as usize], &k3[j as usize]);
                        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                        let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                        let rs = a[9] + b[9];
                        if r2 >= rs * rs {
                            *h = [0.0; 3];
                            *f_out = [0.0; 3];
                            *a_out = [0.0; 3];
                            continue;
                        }
                        let r = r2.sqrt();
                        let inv_r = 1.0 / r;
                        let n = [d[0] * inv_r, d[1] * inv_r, d[2] * inv_r];
                        let w = [
                            a[9] * a[6] + b[9] * b[6],
                            a[9] * a[7] + b[9] * b[7],
                            a[9] * a[8] + b[9] * b[8],
                        ];
                        let rel = [a[3] - b[3], a[4] - b[4], a[5] - b[5]];
                        let (f, t) = contact3(&model, coef, rs - r, n, rel, w, dt, h);
                        *f_out = f;
                        *a_out = t;
                    }
                } else {
                    for (((&[i, j], coef), h), f_out) in
                        pk.iter().zip(ck).zip(hist.iter_mut()).zip(force.iter_mut())
                    {
                        let (a, b) = (&k2[i as usize], &k2[j as usize]);
                        let d = [b[0] - a[0], b[1] - a[1]];
                        let r2 = d[0] * d[0] + d[1] * d[1];
                        let rs = a[5] + b[5];
                        if r2 >= rs * rs {
                            h[0] = 0.0;
                            *f_out = [0.0; 3];
                            continue;
                        }
                        let r = r2.sqrt();
                        let inv_r = 1.0 / r;
                        let n = [d[0] * inv_r, d[1] * inv_r];
                        let wz = a[5] * a[4] + b[5] * b[4];
                        let rel = [a[2] - b[2], a[3] - b[3]];
                        let (f, t) = contact2(&model, coef, rs - r, n, rel, wz, dt, &mut h[0]);
                        *f_out = [f[0], f[1], t];
                    }
                }
            };
        const C: usize = PAIR_CHUNK;
        match par {
            Par::Seq => nl
                .hist
                .chunks_mut(C)
                .zip(nl.force.chunks_mut(C))
                .zip(nl.torque_arm.chunks_mut(C))
                .enumerate()
                .for_each(|(c, ((a, b), d))| work(c, a, b, d)),
            Par::Rayon => nl
                .hist
                .par_chunks_mut(C)
                .zip(nl.force.par_chunks_mut(C))
                .zip(nl.torque_arm.par_chunks_mut(C))
                .enumerate()
                .for_each(|(c, ((a, b), d))| work(c, a, b, d)),
        }
    }

    /// (The contact geometry below repeats the parallel loop's in `pair_forces` on
    /// purpose: sharing it through an inline helper returning `Option` measured 26 %
    /// slower in 3D, 1.51e7 → 1.12e7 particle-steps/s, `cargo bench --bench dem`.)
    ///
    /// The sequential pair loop: Newton's third law applied on the spot,
    /// `f_i += F`, `f_j −= F`, in pair order. Pairs are sorted by `(i, j)`, so each
    /// particle receives its terms in increasing pair order, starting from zero: the
    /// order of [`World::gather`]'s sum over the pair buffer, hence bit-identical
    /// results without the buffer.
    fn pair_forces_direct<const D3: bool>(&mut self) {
        let dt = self.dt;
        let model = self.model;
        let n = self.p.len();
        // The gather zeroes what it reads, so the sums start clean without a pass of
        // their own; planar mode keeps the z torque in the unused z of `sum_f`.
        let (sf, st) = (&mut self.sum_f, &mut self.sum_t);
        if sf.len() != n {
            sf.clear();
            sf.resize(n, [0.0; 3]);
        }
        if D3 && st.len() != n {
            st.clear();
            st.resize(n, [0.0; 3]);
        }
        let nl = &mut self.nl;
        let (pairs, coef) = (&nl.pairs, &nl.coef);
        if D3 {
            let k3 = &self.kin3;
            for ((&[i, j], coef), h) in pairs.iter().zip(coef).zip(nl.hist.iter_mut()) {
                let (i, j) = (i as usize, j as usize);
                let (a, b) = (&k3[i], &k3[j]);
                let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                let rs = a[9] + b[9];
                if r2 >= rs * rs {
                    *h = [0.0; 3];
                    continue;
                }
                let r = r2.sqrt();
                let inv_r = 1.0 / r;
                let nv = [d[0] * inv_r, d[1] * inv_r, d[2] * inv_r];
                let w = [
                    a[9] * a[6] + b[9] * b[6],
                    a[9] * a[7] + b[9] * b[7],
                    a[9] * a[8] + b[9] * b[8],
                ];
                let rel = [a[3] - b[3], a[4] - b[4], a[5] - b[5]];
                let (f, t) = contact3(&model, coef, rs - r, nv, rel, w, dt, h);
                for q in 0..3 {
                    sf[i][q] += f[q];
                    sf[j][q] -= f[q];
                    st[i][q] += t[q];
                    st[j][q] += t[q];
                }
            }
        } else {
            let k2 = &self.kin2;
            for ((&[i, j], coef), h) in pairs.iter().zip(coef).zip(nl.hist.iter_mut()) {
                let (i, j) = (i as usize, j as usize);
                let (a, b) = (&k2[i], &k2[j]);
                let d = [b[0] - a[0], b[1] - a[1]];
                let r2 = d[0] * d[0] + d[1] * d[1];
                let rs = a[5] + b[5];
                if r2 >= rs * rs {
                    h[0] = 0.0;
                    continue;
                }
                let r = r2.sqrt();
                let inv_r = 1.0 / r;
                let nv = [d[0] * inv_r, d[1] * inv_r];
                let wz = a[5] * a[4] + b[5] * b[4];
                let rel = [a[2] - b[2], a[3] - b[3]];
                let (f, t) = contact2(&model, coef, rs - r, nv, rel, wz, dt, &mut h[0]);
                sf[i][0] += f[0];
                sf[i][1] += f[1];
                sf[i][2] += t;
                sf[j][0] -= f[0];
                sf[j][1] -= f[1];
                sf[j][2] += t;
            }
        }
    }

    /// Sums pair forces per particle in a fixed order, adds wall contacts, stores the
    /// accelerations and applies the kick `v += a h`, `ω += α h` (the closing half kick
    /// of velocity Verlet; `h = 0` for Euler).
    fn gather<const D3: bool>(&mut self, par: Par, h: f64) {
        let dt = self.dt;
        let g = self.settings.gravity;
        let n = self.p.len();
        self.accel.resize(n, [0.0; 3]);
        self.alpha.resize(n, [0.0; 3]);
        self.accel_stale = false;
        let (inv_m, inv_i) = (&self.inv_mass, &self.inv_inertia);
        let model = self.model;
        let walls = &self.walls;
        let stride = walls.len().max(1);
        let (nl, wall_coef, wall_mask) = (&self.nl, &self.wall_coef, &self.wall_mask);
        // Par::Seq summed the pairs already (see `pair_forces_direct`).
        let direct = par == Par::Seq;
        for sums in [&mut self.sum_f, &mut self.sum_t] {
            if sums.len() != n {
                sums.clear();
                sums.resize(n, [0.0; 3]);
            }
        }
        let (k2, k3) = (&self.kin2, &self.kin3);
        let Particles {
            vel: p_vel,
            omega: p_omega,
            f_contact,
            f_ext,
            torque: p_torque,
            ..
        } = &mut self.p;
        let f_ext = &*f_ext;
        let work = |c: usize,
                    f_c: &mut [[f64; 3]],
                    torque: &mut [[f64; 3]],
                    wh: &mut [[f64; 3]],
                    acc: &mut [[f64; 3]],
                    alp: &mut [[f64; 3]],
                    cur_v: &mut [[f64; 3]],
                    cur_w: &mut [[f64; 3]],
                    (sum_f, sum_t): (&mut [[f64; 3]], &mut [[f64; 3]])| {
            let base = c * PARTICLE_CHUNK;
            for l in 0..f_c.len() {
                let i = base + l;
                // Pairs in increasing pair order: a fixed order whatever the thread count.
                let (mut f, mut t) = ([0.0; 3], [0.0; 3]);
                if direct {
                    if D3 {
                        f = sum_f[l];
                        t = sum_t[l];
                        sum_t[l] = [0.0; 3];
                    } else {
                        f = [sum_f[l][0], sum_f[l][1], 0.0];
                        t[2] = sum_f[l][2];
                    }
                    sum_f[l] = [0.0; 3];
                }
                let entries = if direct {
                    &nl.inc[..0]
                } else {
                    &nl.inc[nl.inc_start[i] as usize..nl.inc_start[i + 1] as usize]
                };
                for &e in entries {
                    let k = (e >> 1) as usize;
                    let s = if e & 1 == 0 { 1.0 } else { -1.0 };
                    let pf = &nl.force[k];
                    if D3 {
                        let pa = &nl.torque_arm[k];
                        for q in 0..3 {
                            f[q] += s * pf[q];
                            t[q] += pa[q];
                        }
                    } else {
                        f[0] += s * pf[0];
                        f[1] += s * pf[1];
                        t[2] += pf[2];
                    }
                }
                let mut mask = wall_mask[i];
                let ri = if D3 { k3[i][9] } else { k2[i][5] };
                for q in 0..3 {
                    t[q] *= ri;
                }
                while mask != 0 {
                    let wi = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let wall = &walls[wi];
                    let hw = &mut wh[l * stride + wi];
                    let n = [-wall.normal[0], -wall.normal[1], -wall.normal[2]];
                    if D3 {
                        let a = &k3[i];
                        let dist = wall.distance([a[0], a[1], a[2]]);
                        if dist >= ri {
                            *hw = [0.0; 3];
                            continue;
                        }
                        let w = [ri * a[6], ri * a[7], ri * a[8]];
                        let v = [a[3], a[4], a[5]];
                        let (wf, wa) = contact3(&model, &wall_coef[i], ri - dist, n, v, w, dt, hw);
                        for q in 0..3 {
                            f[q] += wf[q];
                            t[q] += ri * wa[q];
                        }
                    } else {
                        let a = &k2[i];
                        let dist = (a[0] - wall.point[0]) * wall.normal[0]
                            + (a[1] - wall.point[1]) * wall.normal[1];
                        if dist >= ri {
                            hw[0] = 0.0;
                            continue;
                        }
                        let (wf, wa) = contact2(
                            &model,
                            &wall_coef[i],
                            ri - dist,
                            [n[0], n[1]],
                            [a[2], a[3]],
                            ri * a[4],
                            dt,
                            &mut hw[0],
                        );
                        f[0] += wf[0];
                        f[1] += wf[1];
                        t[2] += ri * wa;
                    }
                }
                f_c[l] = f;
                torque[l] = t;
                let dims = if D3 { 3 } else { 2 };
                for k in 0..dims {
                    acc[l][k] = (f[k] + f_ext[i][k]) * inv_m[i] + g[k];
                    cur_v[l][k] += h * acc[l][k];
                }
                let ks = if D3 { 0 } else { 2 };
                for k in ks..3 {
                    alp[l][k] = t[k] * inv_i[i];
                    cur_w[l][k] += h * alp[l][k];
                }
            }
        };
        let wall_chunk = PARTICLE_CHUNK * stride;
        let wh = &mut self.wall_hist;
        let (sum_f, sum_t) = (&mut self.sum_f, &mut self.sum_t);
        let (acc, alp) = (&mut self.accel, &mut self.alpha);
        const C: usize = PARTICLE_CHUNK;
        match par {
            Par::Seq => f_contact
                .chunks_mut(C)
                .zip(p_torque.chunks_mut(C))
                .zip(wh.chunks_mut(wall_chunk))
                .zip(acc.chunks_mut(C))
                .zip(alp.chunks_mut(C))
                .zip(p_vel.chunks_mut(C))
                .zip(p_omega.chunks_mut(C))
                .zip(sum_f.chunks_mut(C).zip(sum_t.chunks_mut(C)))
                .enumerate()
                .for_each(|(c, (((((((a, b), d), e), f), v), w), s))| {
                    work(c, a, b, d, e, f, v, w, s)
                }),
            Par::Rayon => f_contact
                .par_chunks_mut(C)
                .zip(p_torque.par_chunks_mut(C))
                .zip(wh.par_chunks_mut(wall_chunk))
                .zip(acc.par_chunks_mut(C))
                .zip(alp.par_chunks_mut(C))
                .zip(p_vel.par_chunks_mut(C))
                .zip(p_omega.par_chunks_mut(C))
                .zip(sum_f.par_chunks_mut(C).zip(sum_t.par_chunks_mut(C)))
                .enumerate()
                .for_each(|(c, (((((((a, b), d), e), f), v), w), s))| {
                    work(c, a, b, d, e, f, v, w, s)
                }),
        }
    }
}

/// One contact in 3D, from the side of the first body: unit normal `n` from it towards
/// the other, overlap `delta`, relative velocity of centres `rel = v_1 − v_2`,
/// `w = R_1 ω_1 + R_2 ω_2` (so the contact-point slip is `rel + w × n`). Updates the
/// tangential history `xi` (rotated into the current tangent plane, length kept) and
/// returns the force on the first body and `n × F_t`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn contact3(
    model: &ContactModel,
    coef: &[f64; 4],
    delta: f64,
    n: [f64; 3],
    rel: [f64; 3],
    w: [f64; 3],
    dt: f64,
    xi: &mut [f64; 3],
) -> ([f64; 3], [f64; 3]) {
    let v = [
        rel[0] + w[1] * n[2] - w[2] * n[1],
        rel[1] + w[2] * n[0] - w[0] * n[2],
        rel[2] + w[0] * n[1] - w[1] * n[0],
    ];
    let v_n = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
    let vt = [v[0] - v_n * n[0], v[1] - v_n * n[1], v[2] - v_n * n[2]];
    let resp = model.respond(coef, delta, v_n);
    let old2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
    if old2 > 0.0 {
        let xn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
        let mut p = [xi[0] - xn * n[0], xi[1] - xn * n[1], xi[2] - xn * n[2]];
        let new2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        if new2 > 0.0 {
            let s = (old2 / new2).sqrt();
            for c in &mut p {
                *c *= s;
            }
        }
        *xi = p;
    }
    let mut ft = [0.0; 3];
    for q in 0..3 {
        xi[q] += vt[q] * dt;
        ft[q] = -resp.k_t * xi[q] - resp.c_t * vt[q];
    }
    let ft2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
    let limit = resp.mu * resp.f_n.max(0.0);
    if ft2 > limit * limit {
        let s = limit / ft2.sqrt();
        for q in 0..3 {
            ft[q] *= s;
            xi[q] = -(ft[q] + resp.c_t * vt[q]) / resp.k_t;
        }
    }
    let f = [
        -resp.f_n * n[0] + ft[0],
        -resp.f_n * n[1] + ft[1],
        -resp.f_n * n[2] + ft[2],
    ];
    let arm = [
        n[1] * ft[2] - n[2] * ft[1],
        n[2] * ft[0] - n[0] * ft[2],
        n[0] * ft[1] - n[1] * ft[0],
    ];
    (f, arm)
}

/// The planar contact: as [`contact3`] with `n` and `rel` in the x–y plane and
/// rotation about z only (`wz = R_1 ω_1z + R_2 ω_2z`). The tangent is `t = (−n_y, n_x)`
/// and the tangential history is the scalar `s` along it, which follows the contact as
/// it rotates (the 2D form of the 3D projection). Returns the force on the first body
/// and the z component of `n × F_t`, which is `F_t` itself.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn contact2(
    model: &ContactModel,
    coef: &[f64; 4],
    delta: f64,
    n: [f64; 2],
    rel: [f64; 2],
    wz: f64,
    dt: f64,
    s: &mut f64,
) -> ([f64; 2], f64) {
    let v = [rel[0] - wz * n[1], rel[1] + wz * n[0]];
    let v_n = v[0] * n[0] + v[1] * n[1];
    let v_t = -v[0] * n[1] + v[1] * n[0];
    let resp = model.respond(coef, delta, v_n);
    *s += v_t * dt;
    let mut ft = -resp.k_t * *s - resp.c_t * v_t;
    let limit = resp.mu * resp.f_n.max(0.0);
    if ft.abs() > limit {
        ft = limit.copysign(ft);
        *s = -(ft + resp.c_t * v_t) / resp.k_t;
    }
    let f = [-resp.f_n * n[0] - ft * n[1], -resp.f_n * n[1] + ft * n[0]];
    (f, ft)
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
