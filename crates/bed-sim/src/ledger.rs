//! The ledger of a run, `summary.json`'s `ledger`: how fast it went and where its wall
//! time went, how close it came to each stability limit, which parts of the model were
//! active, and a warning for every documented limit it passed. The limits are the
//! constants of this module (docs/bed-sim.md, "The ledger").
//!
//! What is observed when: the gas Courant number, the particle Courant number, the
//! ratio of the fluid step to the particle relaxation time and the cells at the porosity
//! floor after every fluid step (one pass over the particles and one over the cells);
//! the particle–particle overlaps at every `diagnostics.csv` row (every
//! `output.diagnostics_every` fluid steps, whether or not the file is written), pooled
//! over those rows. None of it changes a result: it only reads the simulation.

use crate::io::Summary;
use crate::{Diagnostics, PhaseSeconds, Scene, Simulation};
use dem_contact::{Dimension, World};
use drag_correlations::DragModel;
use serde::{Deserialize, Serialize};

/// Largest particle–particle overlap over the smaller diameter of the pair without a
/// warning: 1 %. Beyond it the springs are soft for the impacts they take, and the
/// bed's packing and expansion start to depend on `contact.k_n`.
pub const OVERLAP_LIMIT: f64 = 0.01;
/// Fewest DEM steps per binary collision time (`t_c / dt_dem`) without a warning: 10.
/// Validation refuses fewer than 5 (`dem.steps_per_collision`, the integrator's
/// stability limit); between 5 and 10 a collision is resolved coarsely (the restitution
/// a collision gives drifts from the scene's).
pub const T_C_OVER_DT_DEM_LIMIT: f64 = 10.0;
/// Largest particle Courant number `|v_p| fluid_dt / h` (h the smallest gas cell size)
/// without a warning: 1. A particle crossing more than a cell in one fluid step skips
/// the coupling of the cells between.
pub const PARTICLE_COURANT_LIMIT: f64 = 1.0;
/// Largest ratio of the fluid step to the shortest particle relaxation time
/// `tau_p = m_p / K_p` without a warning: 1. The drag is held over a fluid step (seed
/// §2.4), an explicit step of the relaxation `dv/dt = (u_g − v) / tau_p`: it overshoots
/// beyond 1 and diverges beyond 2 (validation refuses a scene whose relaxation time at
/// the porosity floor and zero slip is below half the fluid step).
pub const FLUID_DT_OVER_TAU_P_LIMIT: f64 = 1.0;
/// Largest fraction of the gas cells at the porosity floor `coupling.eps_min` without a
/// warning: 1 %. A cell at the floor carries less solid volume than its particles have.
pub const POROSITY_FLOOR_FRACTION_LIMIT: f64 = 0.01;

/// Overlap histogram bins per decade of overlap / d_p.
const BINS_PER_DECADE: f64 = 50.0;
/// Decades below 1 the histogram spans: from 1e-7 of d_p.
const DECADES: f64 = 7.0;
/// Bins: one below 1e-7, then 50 per decade up to 1 (and above, in the last one).
const BINS: usize = 1 + (DECADES * BINS_PER_DECADE) as usize;

/// The bin of an overlap over d_p `x`.
fn bin(x: f64) -> usize {
    if x >= 10f64.powf(-DECADES) {
        (1 + ((x.log10() + DECADES) * BINS_PER_DECADE).floor() as usize).min(BINS - 1)
    } else {
        0
    }
}

/// The upper edge of bin `b` (overlap / d_p).
fn upper_edge(b: usize) -> f64 {
    10f64.powf(b as f64 / BINS_PER_DECADE - DECADES)
}

/// Bed times (s) at which each warned-about limit was first passed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct FirstPassed {
    pub overlap: Option<f64>,
    pub particle_courant: Option<f64>,
    pub relaxation: Option<f64>,
    pub porosity_floor: Option<f64>,
}

/// What the ledger has observed so far; kept in the checkpoint, so that a resumed run
/// has the ledger of a run never stopped (its wall times aside).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Tally {
    /// Wall time of the phases up to the last checkpoint (s).
    pub phases: PhaseSeconds,
    pub gas_courant_max: f64,
    pub gas_substeps_max: usize,
    pub particle_courant_max: f64,
    pub fluid_dt_over_tau_p_max: f64,
    pub porosity_floor_fraction_max: f64,
    pub overlap_max_over_d: f64,
    /// Contacts per bin of overlap / d_p (see [`bin`]).
    pub overlap_bins: Vec<u64>,
    pub overlap_rows: u64,
    pub first: FirstPassed,
}

impl Default for Tally {
    fn default() -> Self {
        Self {
            phases: PhaseSeconds::default(),
            gas_courant_max: 0.0,
            gas_substeps_max: 0,
            particle_courant_max: 0.0,
            fluid_dt_over_tau_p_max: 0.0,
            porosity_floor_fraction_max: 0.0,
            overlap_max_over_d: 0.0,
            overlap_bins: vec![0; BINS],
            overlap_rows: 0,
            first: FirstPassed::default(),
        }
    }
}

/// Sets `first` to `t` when `value` passes `limit` for the first time.
fn note(first: &mut Option<f64>, value: f64, limit: f64, t: f64) {
    if value > limit && first.is_none() {
        *first = Some(t);
    }
}

impl Tally {
    /// Observes the fluid step `d` that `sim` just took.
    pub fn observe_step(&mut self, sim: &Simulation, d: &Diagnostics) {
        let dt = sim.scene().time.fluid_dt;
        self.gas_courant_max = self.gas_courant_max.max(d.gas_courant);
        self.gas_substeps_max = self.gas_substeps_max.max(d.gas_substeps);
        // The rest measures the coupling to the gas grid: nothing without gas.
        let (Some(gas), Some(eps)) = (sim.gas(), sim.porosity()) else {
            return;
        };
        let g = gas.grid();
        let h = (0..g.dims).map(|k| g.h[k]).fold(f64::INFINITY, f64::min);
        let p = sim.world().particles();
        let speed2 = p
            .vel
            .iter()
            .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        let courant = speed2.fold(0.0, f64::max).sqrt() * dt / h;
        self.particle_courant_max = self.particle_courant_max.max(courant);
        note(
            &mut self.first.particle_courant,
            courant,
            PARTICLE_COURANT_LIMIT,
            d.t,
        );
        // dt / tau_p = dt K_p / m_p, the largest over the particles.
        let k = sim.drag_coefficients();
        let ratio = k
            .iter()
            .zip(&p.mass)
            .map(|(k, m)| dt * k / m)
            .fold(0.0, f64::max);
        self.fluid_dt_over_tau_p_max = self.fluid_dt_over_tau_p_max.max(ratio);
        note(
            &mut self.first.relaxation,
            ratio,
            FLUID_DT_OVER_TAU_P_LIMIT,
            d.t,
        );
        let eps_min = sim.scene().coupling.eps_min;
        let floor = eps.iter().filter(|&&e| e <= eps_min).count() as f64 / eps.len() as f64;
        self.porosity_floor_fraction_max = self.porosity_floor_fraction_max.max(floor);
        note(
            &mut self.first.porosity_floor,
            floor,
            POROSITY_FLOOR_FRACTION_LIMIT,
            d.t,
        );
    }

    /// Samples the particle–particle overlaps of `world` at bed time `t`.
    pub fn observe_overlaps(&mut self, world: &World, t: f64) {
        let bins = &mut self.overlap_bins;
        let mut worst = 0.0f64;
        world.for_each_contact_overlap(|delta, r_i, r_j| {
            let x = delta / (2.0 * r_i.min(r_j));
            bins[bin(x)] += 1;
            worst = worst.max(x);
        });
        self.overlap_rows += 1;
        self.overlap_max_over_d = self.overlap_max_over_d.max(worst);
        note(&mut self.first.overlap, worst, OVERLAP_LIMIT, t);
    }

    /// The 99th percentile of the sampled overlaps over d_p: the upper edge of the
    /// histogram bin it falls in (at most 4.7 % above it), capped at the largest
    /// overlap; 0 with no contact sampled.
    fn overlap_p99(&self) -> f64 {
        let total: u64 = self.overlap_bins.iter().sum();
        if total == 0 {
            return 0.0;
        }
        let want = (0.99 * total as f64).ceil() as u64;
        let mut seen = 0;
        for (b, &n) in self.overlap_bins.iter().enumerate() {
            seen += n;
            if seen >= want {
                return upper_edge(b).min(self.overlap_max_over_d);
            }
        }
        self.overlap_max_over_d
    }
}

/// Where the wall time went. Measured with `std::time::Instant`: it changes from run to
/// run (and `fluidbed sweep` leaves it out when it compares two runs of a case).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WallLedger {
    /// Particles × DEM steps of the run over its wall time (`wall_seconds`), 1/s.
    pub particle_steps_per_second: f64,
    /// Wall time of the DEM sub-steps (s).
    pub dem_seconds: f64,
    /// Wall time of the coupling: porosity, drag and exchange (s).
    pub coupling_seconds: f64,
    /// Wall time of the gas steps (s).
    pub gas_seconds: f64,
    /// `dem_seconds / wall_seconds`.
    pub share_dem: f64,
    /// `coupling_seconds / wall_seconds`.
    pub share_coupling: f64,
    /// `gas_seconds / wall_seconds`.
    pub share_gas: f64,
    /// The rest: outputs, checkpoints, inlet schedules, this ledger's own observations
    /// (at least 0: with `time.drag_update = "before-gas"` on two threads the gas and
    /// the DEM overlap, and the three shares may sum past 1).
    pub share_other: f64,
}

/// Which parts of the model the run used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActiveParts {
    /// The gas was solved, every fluid step (`gas.enabled`; without gas nothing of
    /// the gas or the coupling is computed).
    pub gas: bool,
    /// `time.adaptive_gas_dt`: a gas step over its Courant limit was cut into sub-steps.
    pub gas_substepping: bool,
    /// The drag correlation (`None` without gas).
    pub drag_model: Option<DragModel>,
    /// The DEM computed the tangential spring, slider and history: friction μ > 0, or a
    /// 3D bed (see `dem_contact::ContactTerms`). With μ = 0 in planar mode the Coulomb
    /// slider holds the tangential force at zero and the kernels leave it out.
    pub tangential_history: bool,
    /// The DEM computed the normal and tangential dashpots: restitution e < 1 (at e = 1
    /// both damping coefficients are zero and the kernels leave them out).
    pub dashpot: bool,
    /// Planar or 3D particle motion.
    pub dimension: Dimension,
    /// The files written into the run folder (empty for a run without one).
    pub outputs: Vec<String>,
}

/// The ledger of a run; see the module documentation for when each value is observed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ledger {
    /// Where the wall time went.
    pub wall: WallLedger,
    /// Particles × DEM steps of the run.
    pub particle_steps: u64,
    /// Shortest binary collision time of the contact law (s).
    pub t_c_s: f64,
    /// DEM time step (s).
    pub dt_dem_s: f64,
    /// `t_c_s / dt_dem_s`: DEM steps per collision (limit [`T_C_OVER_DT_DEM_LIMIT`]).
    pub t_c_over_dt_dem: f64,
    /// Largest particle–particle overlap over the smaller diameter of the pair at the
    /// sampled rows (limit [`OVERLAP_LIMIT`]).
    pub overlap_max_over_d: f64,
    /// 99th percentile of the overlaps over d of every contact at the sampled rows (the
    /// upper edge of its histogram bin, 50 bins per decade: at most 4.7 % high).
    pub overlap_p99_over_d: f64,
    /// Rows at which the overlaps were sampled (every `output.diagnostics_every` steps).
    pub overlap_rows_sampled: u64,
    /// Contacts counted in those samples.
    pub overlap_contacts_sampled: u64,
    /// Largest gas Courant number of the gas steps taken (`Diagnostics::gas_courant`;
    /// the gas solver refuses a step above 0.5, or sub-steps it with
    /// `time.adaptive_gas_dt`, so it never passes that).
    pub gas_courant_max: f64,
    /// Most gas sub-steps of a fluid step.
    pub gas_substeps_max: usize,
    /// Largest particle Courant number `|v_p| fluid_dt / h`, h the smallest gas cell
    /// size (limit [`PARTICLE_COURANT_LIMIT`]).
    pub particle_courant_max: f64,
    /// Largest `fluid_dt / tau_p` over particles and steps, with `tau_p = m_p / K_p`
    /// from the drag coefficient the run used (the drag law at the particle's porosity
    /// and slip; limit [`FLUID_DT_OVER_TAU_P_LIMIT`]).
    pub fluid_dt_over_tau_p_max: f64,
    /// The Stokes relaxation time of the scene's smallest particle in its gas,
    /// `rho_p d_p² / (18 mu)` (s), for comparison.
    pub tau_p_stokes_s: f64,
    /// The porosity floor `coupling.eps_min`.
    pub porosity_floor: f64,
    /// Largest fraction of the gas cells at the porosity floor in a fluid step (limit
    /// [`POROSITY_FLOOR_FRACTION_LIMIT`]).
    pub porosity_floor_fraction_max: f64,
    /// Which parts of the model were active.
    pub active: ActiveParts,
    /// One sentence for each limit passed, with when and what to change.
    pub warnings: Vec<String>,
}

/// The files a run with a folder writes, by the scene's output settings; `averaged`
/// says whether `averages.vti` was written.
fn outputs_written(scene: &Scene, averaged: bool) -> Vec<String> {
    use crate::layout::*;
    let o = &scene.output;
    let gas = scene.gas.enabled;
    let mut files = vec![SCENE];
    if gas {
        files.push(PRESSURE_DROP);
    }
    files.push(DIAGNOSTICS);
    if !o.probes.is_empty() {
        files.push(PROBES);
    }
    if o.vtk_every > 0.0 {
        files.extend([VTK_DIR, PARTICLES_PVD]);
        if gas {
            files.push(GAS_PVD);
        }
    }
    files.extend([CHECKPOINT, FINAL_PARTICLES]);
    if averaged {
        files.push(AVERAGES);
    }
    files.push(SUMMARY);
    files.into_iter().map(String::from).collect()
}

/// What `fluidbed run` wrote and how the run went, for [`Ledger::new`].
pub(crate) struct RunRecord<'a> {
    pub tally: &'a Tally,
    /// Wall time of the phases over the whole run (s).
    pub phases: PhaseSeconds,
    /// Wall time of the whole run (s).
    pub wall_seconds: f64,
    /// The run had a folder.
    pub folder: bool,
    /// It wrote `averages.vti`.
    pub averaged: bool,
}

impl Ledger {
    /// The ledger of the run `sim` at its end.
    pub(crate) fn new(scene: &Scene, sim: &Simulation, run: &RunRecord<'_>) -> Self {
        let tally = run.tally;
        let world = sim.world();
        let n = world.particles().len() as u64;
        let particle_steps = n * sim.steps() * sim.substeps() as u64;
        let wall = run.wall_seconds;
        let share = |s: f64| if wall > 0.0 { s / wall } else { 0.0 };
        let ph = run.phases;
        let terms = world.contact_terms();
        let mut ledger = Self {
            wall: WallLedger {
                particle_steps_per_second: share(particle_steps as f64),
                dem_seconds: ph.dem,
                coupling_seconds: ph.coupling,
                gas_seconds: ph.gas,
                share_dem: share(ph.dem),
                share_coupling: share(ph.coupling),
                share_gas: share(ph.gas),
                share_other: share((wall - ph.dem - ph.coupling - ph.gas).max(0.0)),
            },
            particle_steps,
            t_c_s: world.collision_time(),
            dt_dem_s: world.dt(),
            t_c_over_dt_dem: world.collision_time() / world.dt(),
            overlap_max_over_d: tally.overlap_max_over_d,
            overlap_p99_over_d: tally.overlap_p99(),
            overlap_rows_sampled: tally.overlap_rows,
            overlap_contacts_sampled: tally.overlap_bins.iter().sum(),
            gas_courant_max: tally.gas_courant_max,
            gas_substeps_max: tally.gas_substeps_max,
            particle_courant_max: tally.particle_courant_max,
            fluid_dt_over_tau_p_max: tally.fluid_dt_over_tau_p_max,
            tau_p_stokes_s: scene
                .smallest_spheres()
                .into_iter()
                .map(|(d, rho)| rho * d * d / (18.0 * scene.gas.viscosity))
                .fold(f64::INFINITY, f64::min),
            porosity_floor: scene.coupling.eps_min,
            porosity_floor_fraction_max: tally.porosity_floor_fraction_max,
            active: ActiveParts {
                gas: scene.gas.enabled,
                gas_substepping: scene.gas.enabled && scene.time.adaptive_gas_dt,
                drag_model: scene.gas.enabled.then_some(scene.coupling.drag),
                tangential_history: terms.tangential,
                dashpot: terms.dashpot,
                dimension: scene.dem.dimension,
                outputs: if run.folder {
                    outputs_written(scene, run.averaged)
                } else {
                    Vec::new()
                },
            },
            warnings: Vec::new(),
        };
        ledger.warnings = ledger.warnings_of(scene, &tally.first);
        ledger
    }

    /// A sentence for each limit passed.
    fn warnings_of(&self, scene: &Scene, first: &FirstPassed) -> Vec<String> {
        let at = |t: Option<f64>| t.map_or(String::new(), |t| format!(", first at t = {t:.6} s"));
        let mut w = Vec::new();
        // With a tolerance for the round-off of dt = fluid_dt / n at exactly the limit
        // (the `quick` preset's 10 steps per collision).
        if self.t_c_over_dt_dem < T_C_OVER_DT_DEM_LIMIT * (1.0 - 1e-9) {
            w.push(format!(
                "t_c/dt_dem = {:.2} DEM steps per collision, below {T_C_OVER_DT_DEM_LIMIT}: collisions are resolved coarsely; raise dem.steps_per_collision",
                self.t_c_over_dt_dem
            ));
        }
        if self.overlap_max_over_d > OVERLAP_LIMIT {
            w.push(format!(
                "largest particle overlap {:.2} % of d_p (sampled every output.diagnostics_every steps{}), above {} %: the springs are soft for these impacts; raise contact.k_n",
                100.0 * self.overlap_max_over_d,
                at(first.overlap),
                100.0 * OVERLAP_LIMIT
            ));
        }
        if self.particle_courant_max > PARTICLE_COURANT_LIMIT {
            w.push(format!(
                "particle Courant number |v_p| fluid_dt / h up to {:.2}{}, above {PARTICLE_COURANT_LIMIT}: a particle crossed more than a gas cell in a fluid step; shorten time.fluid_dt",
                self.particle_courant_max,
                at(first.particle_courant)
            ));
        }
        if self.fluid_dt_over_tau_p_max > FLUID_DT_OVER_TAU_P_LIMIT {
            w.push(format!(
                "fluid step {} s up to {:.2} times the shortest particle relaxation time m_p/K_p{}, above {FLUID_DT_OVER_TAU_P_LIMIT}: the drag held over a fluid step overshoots (it diverges above 2); shorten time.fluid_dt",
                scene.time.fluid_dt,
                self.fluid_dt_over_tau_p_max,
                at(first.relaxation)
            ));
        }
        if self.porosity_floor_fraction_max > POROSITY_FLOOR_FRACTION_LIMIT {
            w.push(format!(
                "up to {:.2} % of the gas cells at the porosity floor coupling.eps_min = {}{}, above {} %: those cells carry less solid than their particles; check the bed for overlaps or lower coupling.eps_min",
                100.0 * self.porosity_floor_fraction_max,
                self.porosity_floor,
                at(first.porosity_floor),
                100.0 * POROSITY_FLOOR_FRACTION_LIMIT
            ));
        }
        w
    }
}

/// The ledger's warnings of `summary` (none for a summary written without a ledger).
#[must_use]
pub fn warnings(summary: &Summary) -> &[String] {
    summary.ledger.as_ref().map_or(&[], |l| &l.warnings)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlap_bins_bracket_their_values() {
        for x in [1.2e-7, 3.3e-5, 0.0099, 0.01, 0.0234, 0.5] {
            let b = bin(x);
            assert!(b >= 1 && x < upper_edge(b), "{x} in bin {b}");
            assert!(x >= upper_edge(b - 1) * (1.0 - 1e-12), "{x} in bin {b}");
        }
        assert_eq!(bin(0.0), 0);
        assert_eq!(bin(5e-8), 0);
        assert_eq!(bin(f64::NAN), 0);
    }

    #[test]
    fn the_99th_percentile_is_within_a_bin_of_the_sorted_value() {
        let mut t = Tally::default();
        // 1000 overlaps from 1e-5 to 1e-2 of d_p, log-uniform.
        let xs: Vec<f64> = (0..1000)
            .map(|i| 10f64.powf(-5.0 + 3.0 * i as f64 / 999.0))
            .collect();
        for &x in &xs {
            t.overlap_bins[bin(x)] += 1;
            t.overlap_max_over_d = t.overlap_max_over_d.max(x);
        }
        let exact = xs[989];
        let p99 = t.overlap_p99();
        assert!(
            p99 >= exact && p99 <= exact * 10f64.powf(1.0 / BINS_PER_DECADE),
            "p99 {p99} against the sorted {exact}"
        );
        assert_eq!(Tally::default().overlap_p99(), 0.0);
    }
}
