//! A stability limit that relates several keys, checked with the scene: the fluid step
//! against the particle relaxation time. (The DEM step is derived under its limit from
//! `dem.steps_per_collision`, and the gas refuses or sub-steps a step over its Courant
//! limit as it goes.)

use crate::{Scene, SceneError};
use drag_correlations::{DragCorrelation, DragState};

/// Porosities at which [`Scene::shortest_relaxation_time`] evaluates the drag law,
/// evenly from `coupling.eps_min` to 1.
const POROSITY_SAMPLES: usize = 64;

/// Largest fluid step over the shortest particle relaxation time a scene may have: 2,
/// where the drag held explicit over a fluid step (`v ← v + dt/tau_p (u_g − v)`)
/// stops damping the slip and amplifies it.
pub const MAX_FLUID_DT_OVER_TAU_P: f64 = 2.0;

impl Scene {
    /// The shortest relaxation time `tau_p = m_p / K_p` (s) the coupling can give the
    /// scene's particles: its drag law at zero slip for the smallest sphere of each
    /// species (the relaxation time grows with the diameter), at the porosity in
    /// [`coupling.eps_min`, 1] (65 evenly spaced values) where `K_p` is largest, with the
    /// porosity there. Slip only adds drag, so a moving particle relaxes faster still:
    /// the run's ledger reports the relaxation times it met.
    #[must_use]
    pub fn shortest_relaxation_time(&self) -> (f64, f64) {
        self.smallest_spheres()
            .into_iter()
            .map(|(d, rho)| self.relaxation_time_of(d, rho))
            .fold((f64::INFINITY, 1.0), |a, b| if b.0 < a.0 { b } else { a })
    }

    /// `(diameter, density)` of the smallest sphere of each species (none if the
    /// species do not resolve: the scene's validation names why).
    pub(crate) fn smallest_spheres(&self) -> Vec<(f64, f64)> {
        self.species()
            .map(|all| all.iter().map(|s| (s.d_min(), s.density)).collect())
            .unwrap_or_default()
    }

    /// The shortest relaxation time of a sphere of diameter `d` (m) and density `rho`
    /// (kg/m³) over the porosities, with the porosity where it is reached.
    fn relaxation_time_of(&self, d: f64, rho: f64) -> (f64, f64) {
        let c = &self.coupling;
        let mass = rho * std::f64::consts::PI / 6.0 * d.powi(3);
        let k_at = |eps_g: f64| {
            let s = DragState {
                eps_g,
                slip: 0.0,
                d_p: d,
                rho_g: self.gas_density(),
                mu_g: self.gas.viscosity,
            };
            c.formulation.from_seed(c.drag.force_coefficient(&s), eps_g)
        };
        (0..=POROSITY_SAMPLES)
            .map(|i| c.eps_min + (1.0 - c.eps_min) * i as f64 / POROSITY_SAMPLES as f64)
            .map(|eps| (mass / k_at(eps), eps))
            .fold((f64::INFINITY, 1.0), |a, b| if b.0 < a.0 { b } else { a })
    }

    /// Refuses a fluid step above [`MAX_FLUID_DT_OVER_TAU_P`] times the shortest
    /// relaxation time, naming `time.fluid_dt`.
    pub(crate) fn validate_relaxation(&self) -> Result<(), SceneError> {
        let (tau, eps) = self.shortest_relaxation_time();
        let dt = self.time.fluid_dt;
        if dt <= MAX_FLUID_DT_OVER_TAU_P * tau {
            return Ok(());
        }
        Err(SceneError::Range {
            key: "time.fluid_dt",
            value: format!("{dt} s"),
            allowed: format!(
                "<= {MAX_FLUID_DT_OVER_TAU_P} tau_p = {:.4e} s, tau_p = m_p/K_p = {tau:.4e} s the shortest particle relaxation time ({} drag at zero slip and porosity {eps:.3}; coupling.eps_min = {}): the drag is held over a fluid step, an explicit step of the relaxation that diverges beyond 2 tau_p",
                MAX_FLUID_DT_OVER_TAU_P * tau,
                self.coupling.drag,
                self.coupling.eps_min
            ),
        })
    }
}
