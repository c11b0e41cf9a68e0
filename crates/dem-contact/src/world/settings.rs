//! The settings of a [`World`](crate::World): dimension, integrator, gravity, skin.

use crate::ContactLaw;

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

/// Settings of a [`World`](crate::World).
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
