//! Checkpoint and restart: the changing state of a [`World`], taken and restored.

use super::{Partition, World};
use crate::neighbours::NeighbourList;
use crate::slot::{coef::Coef, planar, spatial};
use crate::{DemError, Particles};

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
    kin2: Vec<planar::Record>,
    kin3: Vec<spatial::Record>,
    kin_stale: bool,
    wall_coef: Vec<Coef>,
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

impl World {
    /// A copy of the changing state, for a checkpoint.
    #[must_use]
    pub fn state(&self) -> WorldState {
        WorldState {
            p: self.p.clone(),
            nl: self.nl.clone(),
            wall_hist: self.wall_hist.clone(),
            wall_mask: self.wall_mask.clone(),
            kin2: self.kin2.to_vec(),
            kin3: self.kin3.to_vec(),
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
        self.check_restorable(&state)?;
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
        self.kin2 = kin2.into();
        self.kin3 = kin3.into();
        self.kin_stale = kin_stale;
        self.wall_coef = wall_coef;
        self.inv_mass = inv_mass;
        self.inv_inertia = inv_inertia;
        self.accel = accel;
        self.alpha = alpha;
        self.accel_stale = accel_stale;
        self.dt = dt;
        self.steps = steps;
        self.part = Partition::default();
        self.refresh_friction();
        Ok(())
    }

    /// Refuses a state of another particle or wall count, or whose time step breaks
    /// this world's limit.
    fn check_restorable(&self, state: &WorldState) -> Result<(), DemError> {
        let stride = self.walls.len().max(1);
        if state.p.len() != self.p.len() || state.wall_hist.len() != state.p.len() * stride {
            return Err(DemError::Parameter {
                field: "state",
                value: state.p.len() as f64,
                allowed: "a state of a world with the same particles and walls",
            });
        }
        self.check_dt(state.dt)
    }
}
