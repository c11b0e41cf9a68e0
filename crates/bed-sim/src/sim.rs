//! The coupled time loop (seed §2.4) and bed preparation (§3.1).

use crate::bed::{measure, settle};
use crate::{DragUpdate, Scene, SimError};
use coupling::{Coupler, Formulation, ParticleFluid, Stencils};
use dem_contact::{Par, Particles, Wall, World, WorldSettings};
use fv_gas::{Boundaries, Exchange, GasSettings, GasSolver, Grid, PressureForm, Top};
use std::time::{Duration, Instant};

/// What one fluid step produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    /// Bed time after the step (s).
    pub t: f64,
    /// Bed pressure drop: mean gas pressure of the bottom row of cells minus that of the
    /// top row (Pa), as the seed defines it (§3.4); on a 3D grid a row is every cell at
    /// its height, across x and z.
    pub dp: f64,
    /// Mass imbalance of the gas step (relative).
    pub mass_residual: f64,
    /// Gas sub-steps of the fluid step (1 unless `time.adaptive_gas_dt` cut it).
    pub gas_substeps: usize,
    /// Convective Courant number of the gas step (of its largest sub-step when cut):
    /// the gas solver's `dt Σ_d max|u_d| / h_d` over the faces of the worst cell, an upper
    /// bound of every face's `|u| dt / h`.
    pub gas_courant: f64,
    /// Particles whose centre lay outside the gas grid's box when the step coupled them
    /// (each coupled to the nearest edge cell instead; a centre may stick out of the bed
    /// by less than its radius while it presses on a wall).
    pub particles_outside_grid: usize,
}

/// Wall time spent in the three phases of [`Simulation::step`] since the simulation was
/// built or restored (s): an observation of where a run's time goes (measured with
/// `std::time::Instant`, so it varies from run to run), not part of its results. With
/// `time.drag_update = "before-gas"` on two threads the gas and the DEM run at the same
/// time, each timed on its own thread, so the phases may sum past the wall time.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhaseSeconds {
    /// The DEM sub-steps, with the check that every particle stayed in the bed (s).
    pub dem: f64,
    /// The coupling: porosity, drag coefficients and exchange before the gas step, and
    /// the drag from the new gas field after it (with `time.drag_update =
    /// "every-substep"` also before each later sub-step; with `"before-gas"` all before
    /// the gas step), with their finiteness checks (s).
    pub coupling: f64,
    /// The gas step (its sub-steps included) (s).
    pub gas: f64,
}

impl std::ops::Add for PhaseSeconds {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            dem: self.dem + o.dem,
            coupling: self.coupling + o.coupling,
            gas: self.gas + o.gas,
        }
    }
}

/// The phases' times as they accumulate, in `Duration`s.
#[derive(Debug, Clone, Copy, Default)]
struct PhaseClock {
    dem: Duration,
    coupling: Duration,
    gas: Duration,
}

/// The packed bed of a scene's preparation.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedBed {
    /// The particles at rest, in id order.
    pub particles: Particles,
    /// When the kinetic energy fell below the threshold (s).
    pub settle_time: f64,
    /// Whether it did before `t_max`.
    pub settled: bool,
    /// The complete DEM state at the end (particles in the world's order with their
    /// contact and wall springs), from which [`Simulation::try_new_with_contacts`]
    /// continues.
    pub state: dem_contact::WorldState,
}

fn world_settings(scene: &Scene) -> WorldSettings {
    let mut s = WorldSettings::new(scene.contact.law, scene.dem.dimension)
        .with_integrator(scene.dem.integrator)
        .with_gravity(scene.gravity);
    s.skin_fraction = scene.dem.skin_fraction;
    s
}

fn walls(scene: &Scene) -> Vec<Wall> {
    Wall::boxed(
        [0.0; 3],
        [scene.bed.width, scene.bed.height, scene.bed.thickness],
    )
}

/// Sets the DEM step to the largest `fluid_dt / n` not above `t_c / steps_per_collision`;
/// returns `n`, the sub-steps per fluid step.
fn set_dem_dt(world: &mut World, scene: &Scene) -> Result<usize, SimError> {
    let target = world.collision_time() / scene.dem.steps_per_collision;
    let n = (scene.time.fluid_dt / target).ceil().max(1.0) as usize;
    world.set_dt(scene.time.fluid_dt / n as f64)?;
    Ok(n)
}

/// The seed's bed preparation: the start fill ([`Scene::initial_fill`]: the lattice or
/// the random insertion) falls with no gas until settled.
pub fn prepare(scene: &Scene, par: Par) -> Result<PreparedBed, SimError> {
    // Packed under `preparation.contact` when given: the scene with that law.
    let packing;
    let scene = match scene.preparation.contact {
        Some(law) => {
            let mut s = scene.clone();
            s.contact = law.into();
            s.preparation.contact = None;
            packing = s;
            &packing
        }
        None => scene,
    };
    let fill = scene.initial_fill()?;
    let mut world =
        crate::contact::new_world(scene, fill.particles, walls(scene), world_settings(scene))?;
    set_dem_dt(&mut world, scene)?;
    let pr = &scene.preparation;
    let (settle_time, settled) =
        settle(&mut world, pr.ke_threshold, pr.t_min, pr.t_max, 1000, par)?;
    Ok(PreparedBed {
        particles: in_id_order(world.particles()),
        settle_time,
        settled,
        state: world.state(),
    })
}

/// The particles sorted by id, forces cleared.
#[must_use]
pub fn in_id_order(p: &Particles) -> Particles {
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by_key(|&i| p.id[i]);
    let mut q = Particles::default();
    for &i in &order {
        q.id.push(p.id[i]);
        q.pos.push(p.pos[i]);
        q.vel.push(p.vel[i]);
        q.omega.push(p.omega[i]);
        q.radius.push(p.radius[i]);
        q.mass.push(p.mass[i]);
        q.f_ext.push([0.0; 3]);
        q.f_contact.push([0.0; 3]);
        q.torque.push([0.0; 3]);
    }
    q
}

/// The cell rows of the pressure drop's pair of probes (`output.dp_rows`, by default
/// the bottom and top rows).
fn dp_rows(scene: &Scene, g: &Grid) -> (usize, usize) {
    let row = |y: f64| g.ijk(g.locate([0.0, y, 0.0]))[1];
    match scene.output.dp_rows {
        Some([lower, upper]) => (row(lower), row(upper)),
        None => (0, g.n[1] - 1),
    }
}

/// The gas and its coupling to the particles: what a scene with gas adds to the DEM.
#[derive(Debug)]
struct Fluid {
    gas: GasSolver,
    coupler: Coupler,
    /// The particles' coupling stencils, rebuilt once per fluid step (the DEM moves them).
    stencils: Stencils,
    eps: Vec<f64>,
    pf: ParticleFluid,
    ex: Exchange,
    /// The cell rows (lower, upper) whose mean pressures `dp` subtracts.
    dp_rows: (usize, usize),
}

/// What the gas half of a fluid step reports.
struct GasPhase {
    report: fv_gas::StepReport,
    outside: usize,
}

/// A coupled CFD–DEM simulation of one scene (or a DEM-only one: `gas.enabled =
/// false`).
#[derive(Debug)]
pub struct Simulation {
    scene: Scene,
    world: World,
    /// The gas, in a scene with gas.
    fluid: Option<Fluid>,
    /// The drag on each particle, held over the DEM sub-steps (zero without gas).
    forces: Vec<[f64; 3]>,
    substeps: usize,
    t: f64,
    steps: u64,
    par: Par,
    /// Wall time of the phases of `step` so far (not part of the state: not restored).
    clock: PhaseClock,
}

/// The changing state of a [`Simulation`] (particles with contact history, gas, time):
/// [`Simulation::restore`] continues from it bit for bit. Serialisable (a checkpoint).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimState {
    world: dem_contact::WorldState,
    /// The gas (`None` in a scene without gas).
    gas: Option<fv_gas::GasState>,
    /// The cell porosity (empty without gas).
    eps: Vec<f64>,
    forces: Vec<[f64; 3]>,
    t: f64,
    steps: u64,
}

impl SimState {
    /// Bed time of the state (s).
    #[must_use]
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Fluid steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }
}

impl Simulation {
    /// A copy of the changing state, for a checkpoint.
    #[must_use]
    pub fn state(&self) -> SimState {
        SimState {
            world: self.world.state(),
            gas: self.fluid.as_ref().map(|f| f.gas.state()),
            eps: self.fluid.as_ref().map_or_else(Vec::new, |f| f.eps.clone()),
            forces: self.forces.clone(),
            t: self.t,
            steps: self.steps,
        }
    }

    /// The simulation of `scene` continued from `state` (taken by
    /// [`Simulation::state`] of a run of the same scene): stepping it gives the same
    /// results, bit for bit, as the run the state came from.
    pub fn restore(scene: &Scene, state: SimState, par: Par) -> Result<Self, SimError> {
        let mut sim = Self::try_new(scene, state.world.particles().clone(), par)?;
        let bad = |why: &str| SimError::Io {
            path: "checkpoint".into(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidData, why.to_string()),
        };
        let cells = sim.fluid.as_ref().map_or(0, |f| f.eps.len());
        if state.eps.len() != cells || state.forces.len() != sim.forces.len() {
            return Err(bad(
                "the state is of another grid or particle count than the scene",
            ));
        }
        sim.world.restore(state.world)?;
        match (sim.fluid.as_mut(), state.gas) {
            (Some(f), Some(gas)) => {
                f.gas.restore(gas)?;
                f.eps = state.eps;
            }
            (None, None) => {}
            (Some(_), None) => return Err(bad("the state has no gas, the scene has")),
            (None, Some(_)) => return Err(bad("the state has gas, the scene has none")),
        }
        sim.forces = state.forces;
        sim.t = state.t;
        sim.steps = state.steps;
        Ok(sim)
    }

    /// Fluid steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Sets up the gas at rest around the `packed` bed (every contact spring at zero).
    pub fn try_new(scene: &Scene, packed: Particles, par: Par) -> Result<Self, SimError> {
        Self::try_new_from(scene, packed, None, par)
    }

    /// Sets up the gas at rest around the bed of `contacts`, the complete DEM state of
    /// the scene's preparation ([`PreparedBed::state`]): the particles continue with
    /// their contact and wall springs as if the preparation had gone on.
    pub fn try_new_with_contacts(
        scene: &Scene,
        contacts: dem_contact::WorldState,
        par: Par,
    ) -> Result<Self, SimError> {
        let packed = contacts.particles().clone();
        Self::try_new_from(scene, packed, Some(contacts), par)
    }

    fn try_new_from(
        scene: &Scene,
        packed: Particles,
        contacts: Option<dem_contact::WorldState>,
        par: Par,
    ) -> Result<Self, SimError> {
        scene.validate()?;
        let mut world =
            crate::contact::new_world(scene, packed, walls(scene), world_settings(scene))?;
        let substeps = set_dem_dt(&mut world, scene)?;
        if let Some(state) = contacts {
            world.restore(state)?;
            // The preparation's step is this scene's only if its fluid step is (the bed
            // file's key leaves the fluid step out): the run's own, whatever the state's.
            world.set_dt(scene.time.fluid_dt / substeps as f64)?;
        }
        let fluid = if scene.gas.enabled {
            Some(Fluid::try_new(scene, &world)?)
        } else {
            None
        };
        let n = world.particles().len();
        let mut sim = Self {
            scene: scene.clone(),
            world,
            fluid,
            forces: vec![[0.0; 3]; n],
            substeps,
            t: 0.0,
            steps: 0,
            par,
            clock: PhaseClock::default(),
        };
        sim.update_drag()?;
        Ok(sim)
    }

    /// Drag on the particles from the current gas and particle state, held over the
    /// next DEM sub-steps (none without gas).
    fn update_drag(&mut self) -> Result<(), SimError> {
        let Some(f) = self.fluid.as_mut() else {
            return Ok(());
        };
        f.drag(self.world.particles(), &mut self.forces, self.par)?;
        self.world
            .external_forces_mut()
            .copy_from_slice(&self.forces);
        Ok(())
    }

    /// One fluid step: porosity and exchange from the particles, one gas step, the drag
    /// from the new gas field, then the DEM sub-steps with it held (seed §2.4); with
    /// `time.drag_update = "before-gas"` the drag from the gas at the start of the step
    /// and the gas step beside the DEM sub-steps. Without gas, the DEM sub-steps alone.
    pub fn step(&mut self) -> Result<Diagnostics, SimError> {
        let dt = self.scene.time.fluid_dt;
        let gas = match (&self.fluid, self.scene.time.drag_update) {
            (Some(_), DragUpdate::BeforeGas) => Some(self.gas_beside_dem(dt)?),
            (Some(_), DragUpdate::EverySubstep) => {
                let gas = self.gas_phase(dt)?;
                self.dem_phase_updating_drag()?;
                gas
            }
            _ => {
                let gas = self.gas_phase(dt)?;
                self.dem_phase()?;
                gas
            }
        };
        self.steps += 1;
        // From the step count, not summed, so that a time is the same however reached.
        self.t = self.steps as f64 * dt;
        let (mass_residual, gas_substeps, gas_courant, outside) =
            gas.map_or((0.0, 0, 0.0, 0), |g| {
                (
                    g.report.mass_residual,
                    g.report.substeps,
                    g.report.courant,
                    g.outside,
                )
            });
        Ok(Diagnostics {
            t: self.t,
            dp: self.pressure_drop(),
            mass_residual,
            gas_substeps,
            gas_courant,
            particles_outside_grid: outside,
        })
    }

    /// The DEM sub-steps of a fluid step with the drag held, and the check that every
    /// particle stayed in the bed.
    fn dem_phase(&mut self) -> Result<(), SimError> {
        let dem_started = Instant::now();
        self.world
            .advance(self.substeps as u64, self.par)
            .map_err(|e| SimError::at(self.steps, self.t, e.into()))?;
        self.check_inside()?;
        self.clock.dem += dem_started.elapsed();
        Ok(())
    }

    /// The DEM sub-steps of a fluid step one at a time, the drag from the gas evaluated
    /// again before each after the first (`time.drag_update = "every-substep"`).
    fn dem_phase_updating_drag(&mut self) -> Result<(), SimError> {
        let (steps, t) = (self.steps, self.t);
        for k in 0..self.substeps {
            if k > 0 {
                // A particle the last sub-step took out of the bed is named as such, not
                // as the drag it would see there.
                self.check_inside()?;
                let started = Instant::now();
                self.update_drag().map_err(|e| SimError::at(steps, t, e))?;
                self.check_drag()?;
                self.clock.coupling += started.elapsed();
            }
            let dem_started = Instant::now();
            self.world
                .advance(1, self.par)
                .map_err(|e| SimError::at(steps, t, e.into()))?;
            self.clock.dem += dem_started.elapsed();
        }
        let dem_started = Instant::now();
        self.check_inside()?;
        self.clock.dem += dem_started.elapsed();
        Ok(())
    }

    /// The inlets at the step's end, then porosity, the particles' fluid state and the
    /// exchange from the particles, the exchange checked for finite values; returns the
    /// particles outside the gas grid. Only with gas.
    fn couple_checked(&mut self, dt: f64) -> Result<usize, SimError> {
        let (steps, t, par) = (self.steps, self.t, self.par);
        let f = self.fluid.as_mut().expect("coupling a scene with gas");
        f.set_inlets(&self.scene, (steps + 1) as f64 * dt)
            .map_err(|e| SimError::at(steps, t, e))?;
        let outside = f
            .couple(self.world.particles(), par)
            .map_err(|e| SimError::at(steps, t, e))?;
        if let Some(c) = f.ex.implicit.iter().position(|a| !a.is_finite()) {
            return Err(SimError::NonFinite {
                step: steps,
                t,
                what: format!(
                    "non-finite drag coefficient of gas cell {c} ({:?})",
                    f.gas.grid().ijk(c)
                ),
                cause: "particles packed far denser than a bed (overlapping, from a bed file?) or a gas speed out of range: check the bed file, inlets.velocity, coupling.eps_min and time.fluid_dt",
            });
        }
        Ok(outside)
    }

    /// The gas half of a fluid step of `dt`: the inlets at the step's end, porosity
    /// and exchange from the particles, one gas step, and the drag from the new gas
    /// field, each checked for finite values. `None` without gas.
    fn gas_phase(&mut self, dt: f64) -> Result<Option<GasPhase>, SimError> {
        if self.fluid.is_none() {
            return Ok(None);
        }
        let (steps, t) = (self.steps, self.t);
        let started = Instant::now();
        let outside = self.couple_checked(dt)?;
        let f = self.fluid.as_mut().expect("a scene with gas");
        let gas_started = Instant::now();
        let report = f
            .gas_step(dt, self.scene.time.adaptive_gas_dt)
            .map_err(|e| SimError::at(steps, t, e.into()))?;
        let gas_done = Instant::now();
        self.update_drag().map_err(|e| SimError::at(steps, t, e))?;
        self.check_drag()?;
        self.clock.coupling += (gas_started - started) + gas_done.elapsed();
        self.clock.gas += gas_done - gas_started;
        Ok(Some(GasPhase { report, outside }))
    }

    /// A fluid step of `dt` with `time.drag_update = "before-gas"` (only with gas):
    /// porosity, exchange and the drag from the particles and the gas at the start of
    /// the step, then the gas step and the DEM sub-steps. Those two touch disjoint data
    /// (the gas its fields, the DEM the particles), so they run side by side when the
    /// run has threads (`Par::Rayon`) and one after the other otherwise, with the same
    /// bits; the DEM's own loops then stay on its thread.
    fn gas_beside_dem(&mut self, dt: f64) -> Result<GasPhase, SimError> {
        let (steps, t, par) = (self.steps, self.t, self.par);
        let started = Instant::now();
        let outside = self.couple_checked(dt)?;
        let f = self.fluid.as_mut().expect("a scene with gas");
        f.forces(self.world.particles(), &mut self.forces, par)
            .map_err(|e| SimError::at(steps, t, e))?;
        self.world
            .external_forces_mut()
            .copy_from_slice(&self.forces);
        self.check_drag()?;
        self.clock.coupling += started.elapsed();
        let (adaptive, substeps) = (self.scene.time.adaptive_gas_dt, self.substeps as u64);
        let f = self.fluid.as_mut().expect("a scene with gas");
        let world = &mut self.world;
        let mut gas_part = || {
            let started = Instant::now();
            (f.gas_step(dt, adaptive), started.elapsed())
        };
        let mut dem_part = || {
            let started = Instant::now();
            (world.advance(substeps, Par::Seq), started.elapsed())
        };
        let ((report, gas_time), (dem, dem_time)) = match par {
            Par::Rayon => rayon::join(gas_part, dem_part),
            Par::Seq => (gas_part(), dem_part()),
        };
        self.clock.gas += gas_time;
        self.clock.dem += dem_time;
        let report = report.map_err(|e| SimError::at(steps, t, e.into()))?;
        dem.map_err(|e| SimError::at(steps, t, e.into()))?;
        self.check_inside()?;
        Ok(GasPhase { report, outside })
    }

    /// Refuses a non-finite drag force, naming the particle and what it saw.
    fn check_drag(&self) -> Result<(), SimError> {
        let Some(i) = self
            .forces
            .iter()
            .position(|f| !f.iter().all(|x| x.is_finite()))
        else {
            return Ok(());
        };
        let pf = self.fluid.as_ref().map(|f| &f.pf);
        Err(SimError::NonFinite {
            step: self.steps,
            t: self.t,
            what: format!(
                "non-finite drag force on particle id {} at {:?} (porosity there {:?}, gas velocity {:?})",
                self.world.particles().id[i],
                self.world.particles().pos[i],
                pf.and_then(|pf| pf.eps.get(i)),
                pf.and_then(|pf| pf.u_g.get(i))
            ),
            cause: "a gas velocity or porosity out of range: check the time steps and eps_min",
        })
    }

    /// Refuses to go on with a particle outside the bed (one the walls could not hold:
    /// a step too long for its speed), naming it.
    fn check_inside(&self) -> Result<(), SimError> {
        let b = &self.scene.bed;
        let size = [b.width, b.height, b.thickness];
        let p = self.world.particles();
        let outside = (0..p.len()).find(|&i| {
            (0..3).any(|d| {
                let x = p.pos[i][d];
                x.is_nan() || x < -p.radius[i] || x > size[d] + p.radius[i]
            })
        });
        match outside {
            None => Ok(()),
            Some(i) => Err(SimError::NonFinite {
                step: self.steps,
                t: self.t,
                what: format!(
                    "particle id {} at {:?} m is outside the bed, moving at {:?} m/s",
                    p.id[i], p.pos[i], p.vel[i]
                ),
                cause: "a particle too fast for the DEM step went through a wall: check the bed file's velocities, inlets.velocity and dem.steps_per_collision",
            }),
        }
    }

    /// Mean gas pressure of the lower cell row of `output.dp_rows` (by default the
    /// bottom row) minus that of the upper one (by default the top row) (Pa). A row is
    /// every cell at its height: across x, and across z on a 3D grid (the mean over the
    /// bed's cross-section, whose weight the pressure drop carries). 0 without gas.
    #[must_use]
    pub fn pressure_drop(&self) -> f64 {
        self.fluid.as_ref().map_or(0.0, Fluid::pressure_drop)
    }

    /// Mean of the column tops of the bed (m), as [`crate::bed::measure`].
    #[must_use]
    pub fn bed_height(&self) -> f64 {
        measure(
            self.world.particles(),
            self.scene.bed.width,
            self.scene.bed.thickness,
        )
        .map_or(0.0, |m| m.height_surface)
    }

    /// Kinetic energy of the particles (J).
    #[must_use]
    pub fn kinetic_energy(&self) -> f64 {
        self.world.particles().kinetic_energy()
    }

    /// Bed time (s).
    #[must_use]
    pub fn time(&self) -> f64 {
        self.t
    }

    /// DEM sub-steps per fluid step.
    #[must_use]
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Wall time of the phases of [`Simulation::step`] since this simulation was built
    /// or restored (s).
    #[must_use]
    pub fn phase_seconds(&self) -> PhaseSeconds {
        PhaseSeconds {
            dem: self.clock.dem.as_secs_f64(),
            coupling: self.clock.coupling.as_secs_f64(),
            gas: self.clock.gas.as_secs_f64(),
        }
    }

    /// The drag coefficient `K_i` (N s/m) of each particle, indexed like
    /// [`World::particles`]: the drag `K_i (u_g − v_i)` of the last step's DEM sub-steps
    /// (after [`Simulation::step`]; at construction, the drag of the first step's).
    /// Empty without gas.
    #[must_use]
    pub fn drag_coefficients(&self) -> &[f64] {
        self.fluid.as_ref().map_or(&[], |f| &f.pf.k)
    }

    /// The DEM world.
    #[must_use]
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The gas (`None` in a scene without gas).
    #[must_use]
    pub fn gas(&self) -> Option<&GasSolver> {
        self.fluid.as_ref().map(|f| &f.gas)
    }

    /// The cell porosity of the last step (`None` without gas).
    #[must_use]
    pub fn porosity(&self) -> Option<&[f64]> {
        self.fluid.as_ref().map(|f| f.eps.as_slice())
    }

    /// The scene.
    #[must_use]
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
}

impl Fluid {
    /// The gas at rest around the particles of `world`, its porosity theirs.
    fn try_new(scene: &Scene, world: &World) -> Result<Self, SimError> {
        let grid = scene.gas_grid()?;
        let pressure_form = scene
            .gas
            .pressure_form
            .unwrap_or(match scene.coupling.formulation {
                Formulation::Seed => PressureForm::Gradient,
                Formulation::PressureGradient => PressureForm::PorosityWeighted,
            });
        let settings = GasSettings {
            density: scene.gas_density_model(),
            mu: scene.gas.viscosity,
            gravity: scene.gravity,
            pressure_form,
            convection: scene.gas.convection,
            correctors: scene.gas.correctors,
            pressure_solver: scene.gas.pressure_solver,
            ..GasSettings::air()
        };
        let bc = Boundaries {
            inlets: scene.gas_inlets(0.0),
            top: Top::Outlet { pressure: 0.0 },
        };
        let mut gas = GasSolver::try_new(grid, settings, bc)?;
        let coupler = Coupler::try_new(grid, scene.coupling)?;
        let mut eps = vec![1.0; grid.cells()];
        let mut stencils = Stencils::new();
        coupler.porosity_with(&mut stencils, world.particles(), &mut eps)?;
        gas.set_porosity(&eps)?;
        Ok(Self {
            gas,
            coupler,
            stencils,
            eps,
            pf: ParticleFluid::default(),
            ex: Exchange::none(grid.cells()),
            dp_rows: dp_rows(scene, &grid),
        })
    }

    /// Sets each inlet's face velocity to its schedule's value at bed time `t` (the end
    /// of the coming step, where the implicit gas step sets its boundary values),
    /// touching only those that change: a constant inlet keeps the bits it was built
    /// with, and a restored run sets the same values as the run it continues.
    fn set_inlets(&mut self, scene: &Scene, t: f64) -> Result<(), SimError> {
        for k in 0..scene.inlets.len() {
            let v = scene.inlet_face_velocity(k, t);
            if v.to_bits() != self.gas.boundaries().inlets[k].velocity.to_bits() {
                self.gas.set_inlet_velocity(k, v)?;
            }
        }
        Ok(())
    }

    /// One gas step of `dt` on the porosity and exchange of the last
    /// [`Fluid::couple`], cut into sub-steps under the Courant limit when `adaptive`
    /// (`time.adaptive_gas_dt`).
    fn gas_step(
        &mut self,
        dt: f64,
        adaptive: bool,
    ) -> Result<fv_gas::StepReport, fv_gas::GasError> {
        if adaptive {
            self.gas.step_adaptive(dt, &self.eps, &self.ex)
        } else {
            self.gas.step(dt, &self.eps, &self.ex)
        }
    }

    /// Porosity, the particles' fluid state and the exchange before the gas step;
    /// returns the particles outside the gas grid's box.
    fn couple(&mut self, p: &Particles, par: Par) -> Result<usize, SimError> {
        let st = &mut self.stencils;
        self.coupler
            .porosity_par(st, p, &mut self.eps, par)
            .and_then(|_| {
                self.coupler
                    .particle_fluid_par(st, &self.gas, &self.eps, p, &mut self.pf, par)
            })
            .and_then(|_| {
                self.coupler
                    .exchange_par(st, &self.gas, &self.pf, p, &mut self.ex, par)
            })
            .map_err(SimError::from)?;
        Ok(self.stencils.outside())
    }

    /// The drag on the particles `p` from the current gas into `forces`.
    fn drag(&mut self, p: &Particles, forces: &mut [[f64; 3]], par: Par) -> Result<(), SimError> {
        self.coupler.particle_fluid_par(
            &mut self.stencils,
            &self.gas,
            &self.eps,
            p,
            &mut self.pf,
            par,
        )?;
        self.forces(p, forces, par)
    }

    /// The drag on the particles `p` into `forces` from their fluid state as the last
    /// [`Fluid::couple`] or [`Fluid::drag`] left it (the gas unchanged since).
    fn forces(&mut self, p: &Particles, forces: &mut [[f64; 3]], par: Par) -> Result<(), SimError> {
        self.coupler
            .forces_par(&mut self.stencils, &self.gas, &self.pf, p, forces, par)?;
        Ok(())
    }

    /// See [`Simulation::pressure_drop`].
    fn pressure_drop(&self) -> f64 {
        let g = self.gas.grid();
        let p = self.gas.pressure();
        let [nx, _, nz] = g.n;
        // Summed x fastest, z outer: on one cell through z the sum of the pseudo-2D
        // row, in its order.
        let row = |j: usize| {
            let cells = (0..nz).flat_map(|k| (0..nx).map(move |i| (i, k)));
            cells.map(|(i, k)| p[g.cell(i, j, k)]).sum::<f64>() / (nx * nz) as f64
        };
        let (lower, upper) = self.dp_rows;
        row(lower) - row(upper)
    }
}
