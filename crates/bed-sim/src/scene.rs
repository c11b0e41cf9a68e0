//! The scene: every parameter of the seed's Tables 2–3 and every knob of the crates,
//! read from TOML. The seed's Tsuji-type bed is [`Scene::default`].

use crate::inlet::InletSpec;
use coupling::CouplingSettings;
use dem_contact::{ContactLaw, Dimension, Integrator};
use fv_gas::{Convection, PressureForm};
use serde::{Deserialize, Serialize};

/// The default gravity (m/s²): 9.81 along −y. A scene's own is [`Scene::gravity`].
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, -9.81, 0.0];

/// The scene-file format this build reads and writes (`format = 1`; a file without the
/// key is format 1).
pub const SCENE_FORMAT: u32 = 1;

/// A whole simulation set-up. Units SI.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Scene-file format version ([`SCENE_FORMAT`]); optional in a file (1 when
    /// missing), another version is refused.
    #[serde(default = "default_format")]
    pub format: u32,
    /// Gravity (m/s²), for the gas, the particles (preparation and run) and the bed
    /// weight; the seed's 9.81 along −y when missing.
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// The container.
    pub bed: BedSpec,
    /// The gas grid.
    pub grid: GridSpec,
    /// Gas properties and solver settings.
    pub gas: GasSpec,
    /// Inlets on the bottom wall, each with a constant or scheduled face (`velocity`)
    /// or superficial (`superficial`) speed (see [`InletSpec`]). None when the scene
    /// lists none: a closed bottom (the gas at rest, or a scene without gas).
    #[serde(default)]
    pub inlets: Vec<InletSpec>,
    /// The particles and their start lattice.
    pub particles: ParticleSpec,
    /// The contact law (particle–particle and particle–wall), and the pairs of species
    /// with their own parameters (`[[contact.pairs]]`).
    pub contact: crate::ContactSpec,
    /// DEM numerics.
    pub dem: DemSpec,
    /// Gas–particle coupling.
    pub coupling: CouplingSettings,
    /// Time stepping and analysis window.
    pub time: TimeSpec,
    /// Bed preparation (seed §3.1).
    pub preparation: PreparationSpec,
    /// Output intervals.
    #[serde(default)]
    pub output: OutputSpec,
}

/// A point where the gas is sampled into `probes.csv` (as OpenFOAM's probes and MFIX's
/// monitors): the values of the gas cell holding it (on a 3D grid, the cell at its
/// `z`, by default the one at mid thickness).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// Name, the prefix of its columns: letters, digits, `_` and `-`.
    pub name: String,
    /// Position across the width (m).
    pub x: f64,
    /// Height (m).
    pub y: f64,
    /// Position through the thickness (m); unset: mid thickness. Only a 3D gas grid
    /// (`grid.nz > 1`) has more than one cell through it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
}

impl Probe {
    /// The probe's point (m) in a bed `thickness` (m) thick: its `z`, or mid thickness.
    #[must_use]
    pub fn point(&self, thickness: f64) -> [f64; 3] {
        [self.x, self.y, self.z.unwrap_or(0.5 * thickness)]
    }
}

/// How often the run writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Fluid steps between rows of `diagnostics.csv` (`pressure_drop.csv` gets every
    /// step).
    pub diagnostics_every: u64,
    /// Fluid steps between flushes of the CSV files (whole rows only).
    pub flush_every: u64,
    /// Bed time between ParaView snapshots (s): `vtk/particles_*.vtp` and
    /// `vtk/gas_*.vti`, collected in `particles.pvd` and `gas.pvd`; 0 writes none.
    /// About 0.28 MB per snapshot (particles and gas) of the seed's bed in binary, 0.44 MB
    /// in ASCII; at the default interval, with the checkpoints, 0.5 % of the run time
    /// (docs/performance.md).
    #[serde(default = "default_vtk_every")]
    pub vtk_every: f64,
    /// How the snapshots' data arrays are written: `binary` (base64 of the raw values,
    /// exact) or `ascii` (shortest exact text).
    #[serde(default)]
    pub vtk_format: crate::vtk::VtkFormat,
    /// Bed time between checkpoints (s), from which `fluidbed run --resume` continues
    /// bit for bit; 0 writes none (a final one is still written). About 1.5 MB each for
    /// the seed's bed, written atomically over the previous one.
    #[serde(default = "default_checkpoint_every")]
    pub checkpoint_every: f64,
    /// Gas probes: every `probe_every` fluid steps a row of `probes.csv` with, per probe,
    /// the pressure (Pa, gauge), porosity and interstitial gas velocity (m/s) of its cell.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<Probe>,
    /// Fluid steps between rows of `probes.csv`.
    #[serde(default = "default_probe_every")]
    pub probe_every: u64,
    /// The pair of pressure probes of `dp` (`pressure_drop.csv`, the statistics): the
    /// heights (m) of the lower and the upper cell row whose mean gas pressures it
    /// subtracts, `[lower, upper]`. Unset: the bottom and the top row of cells, as the
    /// seed measures it (§3.4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dp_rows: Option<[f64; 2]>,
    /// Fluid steps between the samples of the time-averaged fields (`averages.vti`:
    /// mean porosity, gas velocity and particle velocity per cell over the statistics
    /// window, from `time.t_startup`); 0 averages nothing.
    #[serde(default = "default_probe_every")]
    pub average_every: u64,
}

fn default_format() -> u32 {
    SCENE_FORMAT
}

fn default_gravity() -> [f64; 3] {
    DEFAULT_GRAVITY
}

fn default_probe_every() -> u64 {
    10
}

fn default_vtk_every() -> f64 {
    0.05
}

fn default_checkpoint_every() -> f64 {
    0.1
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            diagnostics_every: 100,
            flush_every: 1000,
            vtk_every: default_vtk_every(),
            vtk_format: crate::vtk::VtkFormat::default(),
            checkpoint_every: default_checkpoint_every(),
            probes: Vec::new(),
            probe_every: default_probe_every(),
            dp_rows: None,
            average_every: default_probe_every(),
        }
    }
}

/// The container (m): the seed's 0.15 × 0.9 × 0.004 m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BedSpec {
    /// Width along x (m).
    pub width: f64,
    /// Height along y (m).
    pub height: f64,
    /// Thickness along z (m).
    pub thickness: f64,
}

/// Gas cells along x and y, and z through the thickness.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Cells across the width.
    pub nx: usize,
    /// Cells up the height.
    pub ny: usize,
    /// Cells through the thickness (default 1: the seed's pseudo-2D grid, one cell as
    /// thick as the bed and no gas velocity through it). Above 1 the gas grid is 3D
    /// (velocity along z too) and needs `dem.dimension = "spatial"`.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub nz: usize,
}

/// Gas properties (the seed's Table 2) and solver settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GasSpec {
    /// Whether the scene has gas (default `true`). Without gas (`false`) the particles
    /// move under contacts and gravity alone, as in a DEM code (LIGGGHTS; MFIX's
    /// `RO_g0 = 0`): no gas grid is solved, no porosity or drag is computed, and the
    /// run writes no pressure drop, gas fields or probes. The other gas keys are then
    /// unused, and the scene may have no inlets or probes.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Temperature (K).
    pub temperature: f64,
    /// Absolute pressure at the outlet (Pa): with the temperature, gives the density
    /// (the constant one, or the ideal gas's reference: gauge pressures are relative to
    /// it).
    pub outlet_pressure: f64,
    /// Molar mass (kg/mol).
    pub molar_mass: f64,
    /// Dynamic viscosity (Pa s).
    pub viscosity: f64,
    /// PISO correctors per fluid step.
    pub correctors: usize,
    /// Convection scheme.
    pub convection: Convection,
    /// Pressure-gradient form of the gas momentum equation (set by the coupling's
    /// formulation unless given).
    #[serde(default)]
    pub pressure_form: Option<PressureForm>,
    /// The gas density: constant (the default) or the ideal gas law per cell.
    #[serde(default)]
    pub density_model: GasDensityModel,
    /// The gas density given directly (kg/m³), for a constant-density gas: instead of
    /// the ideal gas law's at `outlet_pressure`, `temperature` and `molar_mass`. Not
    /// with `density_model = "ideal-gas"`, whose density follows the pressure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// The linear solver of the gas pressure equation, `[gas.pressure_solver]`:
    /// `kind = "direct"` (the default: faer's sparse Cholesky, refactorised whenever
    /// the matrix changes) or `kind = "cg"` (faer's conjugate gradient warm-started from
    /// the last pressure, with `rel_tol` (default 1e-10), `max_iters` (default 500),
    /// `preconditioner = "jacobi"` (default) or `"lagged-cholesky"` with
    /// `refactor_after` (default 10)). See [`fv_gas::PressureSolver`] and
    /// docs/fv-gas.md.
    #[serde(default)]
    pub pressure_solver: fv_gas::PressureSolver,
}

/// How the scene's gas density follows from its temperature, molar mass and pressure
/// (`gas.density_model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GasDensityModel {
    /// One density everywhere, the ideal gas law's at the outlet pressure: an
    /// incompressible gas ([`fv_gas::DensityModel::Constant`]).
    #[default]
    Constant,
    /// The ideal gas law per cell at the absolute pressure `outlet_pressure + p` (`p`
    /// the gauge pressure), with continuity of mass: a compressible, isothermal gas
    /// ([`fv_gas::DensityModel::IdealGas`]).
    IdealGas,
}

/// The particles: what they are (one species, `diameter` and `density`, as the seed's
/// §3.1; or several, `[[particles.species]]`) and where they start (a lattice of
/// `nx × ny × nz` sites at `spacing`; or `[particles.insert]`, a random insertion in a
/// box). See docs/bed-sim.md, "Particles and species".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Columns of the start lattice (absent with `insert`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub nx: usize,
    /// Rows of the start lattice (absent with `insert`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub ny: usize,
    /// Layers of the start lattice through the thickness (default 1: one layer at mid
    /// thickness, the seed's).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub nz: usize,
    /// Lattice spacing (m) (absent with `insert`): along x (and z), and along y unless
    /// `spacing_y` is given.
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    pub spacing: f64,
    /// Row spacing along y (m), where it differs from `spacing` (unset: `spacing`).
    /// `spacing_y = bed.height / ny` fills the container as the seed's lattice does.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing_y: Option<f64>,
    /// Diameter (m) of the one species; absent with `species`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter: Option<f64>,
    /// Density (kg/m³) of the one species; absent with `species`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Largest random start offset of a lattice site in x and y (and z when `nz > 1`)
    /// (m).
    #[serde(default)]
    pub jitter: f64,
    /// Seed of the lattice offsets, the random insertion, the species of each particle
    /// and the drawn diameters.
    pub seed: u64,
    /// The species, when more than the one of `diameter` and `density`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub species: Vec<crate::SpeciesSpec>,
    /// A random insertion instead of the lattice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub insert: Option<crate::InsertSpec>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

fn is_zero_f64(x: &f64) -> bool {
    *x == 0.0
}

fn yes() -> bool {
    true
}

fn one() -> usize {
    1
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

impl ParticleSpec {
    /// The spec of a DEM lattice (the seed's bed is `Lattice::seed_bed()`, its one
    /// source).
    #[must_use]
    pub fn from_lattice(l: &dem_contact::bed::Lattice) -> Self {
        Self {
            nx: l.nx,
            ny: l.ny,
            nz: l.nz,
            spacing: l.spacing,
            spacing_y: l.spacing_y,
            diameter: Some(2.0 * l.radius),
            density: Some(l.density),
            jitter: l.jitter,
            seed: l.seed,
            species: Vec::new(),
            insert: None,
        }
    }
}

/// DEM numerics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemSpec {
    /// Planar or 3D particle motion.
    pub dimension: Dimension,
    /// Time integrator.
    pub integrator: Integrator,
    /// DEM steps per binary collision time (`dt_dem ≤ t_c / n`).
    pub steps_per_collision: f64,
    /// Verlet skin in particle diameters.
    pub skin_fraction: f64,
}

/// Time stepping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Fluid time step (s), the seed's 1e-5.
    pub fluid_dt: f64,
    /// End of the fluidization run (s of bed time).
    pub t_end: f64,
    /// Start-up excluded from the statistics (s); the seed's first fluctuation ends at
    /// about 0.4 s.
    pub t_startup: f64,
    /// When a fluid step breaks the gas's convective (Courant) limit: `false` stops the
    /// run with the limit in the message; `true` cuts that gas step into equal sub-steps
    /// under the limit (porosity interpolated, drag exchange held), the particles still
    /// coupled once per `fluid_dt`. Costs one extra gas solve per extra sub-step, only
    /// when needed.
    #[serde(default)]
    pub adaptive_gas_dt: bool,
    /// Which gas field the particles' drag over a fluid step's DEM sub-steps comes from
    /// (`time.drag_update`): the seed's order, the gas after its step, held over the
    /// sub-steps (default); that, updated every sub-step; or the gas at the start of the
    /// step, which lets the gas step and the DEM sub-steps run side by side on two
    /// threads.
    #[serde(default)]
    pub drag_update: DragUpdate,
}

/// The order of a fluid step's parts (`time.drag_update`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DragUpdate {
    /// The seed's §2.4: porosity and exchange from the particles, the gas step, then the
    /// drag from the new gas field held over the DEM sub-steps. Every part waits for the
    /// one before it.
    #[default]
    AfterGas,
    /// Porosity, exchange and the drag all from the gas and the particles at the start
    /// of the step (the drag one fluid step older than `after-gas`'s, as in
    /// CFDEMcoupling's explicit coupling), then the gas step and the DEM sub-steps, which
    /// no longer depend on each other: with two or more threads they run side by side,
    /// with the same bits as on one. The particles' drag and the gas's exchange then
    /// come from one evaluation of the drag coefficients (one pass over the particles
    /// fewer than `after-gas`).
    BeforeGas,
    /// `after-gas`, with the drag evaluated again before every DEM sub-step after the
    /// first, from the new gas field and the particles' current positions and
    /// velocities (the porosity of the cells held), instead of held over the fluid
    /// step: one evaluation of the particles' fluid state and forces per sub-step.
    EverySubstep,
}

/// Bed preparation: fall with no gas until the translational kinetic energy is below
/// `ke_threshold` after `t_min`, at most `t_max`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PreparationSpec {
    /// Kinetic energy threshold (J).
    pub ke_threshold: f64,
    /// Earliest settle time (s).
    pub t_min: f64,
    /// Latest (s).
    pub t_max: f64,
    /// Whether the fluidization starts from the complete DEM state the preparation left
    /// (contact and wall springs, the integrator's accelerations), as one continuous DEM
    /// run like the seed's, rather than from the particle positions alone (every
    /// tangential spring reset to zero). A bed read from a file (`--bed`) has
    /// positions only and starts without springs either way.
    #[serde(default)]
    pub keep_contacts: bool,
    /// The contact law the bed is packed under when it differs from the run's
    /// (`[preparation.contact]`, the keys of `[contact]`): a bed prepared under one law
    /// and fluidized under another, as the seed's ideal-collision runs (e = 1, μ = 0,
    /// Figs. 12–13) start from the bed of e = 0.9, μ = 0.3. Absent: `[contact]`'s. The
    /// bed's key is then that of a scene whose `[contact]` is this law, so both scenes
    /// share one prepared bed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactLaw>,
}

/// The fields of [`PreparationSpec`] that shape the packed bed (its file key):
/// `keep_contacts` decides only how the run starts from it.
#[derive(Serialize)]
struct PreparationShape {
    ke_threshold: f64,
    t_min: f64,
    t_max: f64,
}

impl Default for Scene {
    /// The seed's Tsuji-type bed (Tables 2 and 3): 2400 spheres of 4 mm and 2700 kg/m³
    /// in a 0.15 × 0.9 × 0.004 m bed on 15 × 45 gas cells, a 10 mm central jet of
    /// 48 m/s, linear contacts k_n = 1.28e5 N/m, e = 0.9, μ = 0.3, air at 293 K,
    /// fluid step 1e-5 s, Gidaspow drag.
    fn default() -> Self {
        Self {
            format: SCENE_FORMAT,
            gravity: DEFAULT_GRAVITY,
            bed: BedSpec {
                width: 0.15,
                height: 0.9,
                thickness: 0.004,
            },
            grid: GridSpec {
                nx: 15,
                ny: 45,
                nz: 1,
            },
            gas: GasSpec {
                enabled: true,
                temperature: 293.0,
                outlet_pressure: 101_325.0,
                molar_mass: fv_gas::AIR_MOLAR_MASS,
                viscosity: 1.8e-5,
                correctors: 2,
                convection: Convection::VanLeer,
                pressure_form: None,
                density_model: GasDensityModel::Constant,
                density: None,
                pressure_solver: fv_gas::PressureSolver::Direct,
            },
            inlets: vec![InletSpec::constant(0.07, 0.08, 48.0)],
            particles: ParticleSpec {
                // The seed's lattice fills the container (§3.1, "throughout the
                // calculation domain"): 80 rows over its 0.9 m. Its spheres fall from
                // up to 0.9 m and pack to the seed's 0.23 m at porosity 0.42
                // (docs/validation.md); rows at the columns' 5 mm (unset) fill 0.4 m
                // and pack looser, 0.245 m at 0.45.
                spacing_y: Some(0.9 / 80.0),
                ..ParticleSpec::from_lattice(&dem_contact::bed::Lattice::seed_bed())
            },
            contact: ContactLaw::seed().into(),
            dem: DemSpec {
                dimension: Dimension::Planar,
                integrator: Integrator::VelocityVerlet,
                steps_per_collision: 20.0,
                skin_fraction: 0.25,
            },
            coupling: CouplingSettings::default(),
            time: TimeSpec {
                fluid_dt: 1e-5,
                t_end: 3.0,
                t_startup: 0.4,
                adaptive_gas_dt: false,
                drag_update: DragUpdate::AfterGas,
            },
            preparation: PreparationSpec {
                ke_threshold: 1e-7,
                t_min: 0.2,
                t_max: 1.5,
                keep_contacts: false,
                contact: None,
            },
            output: OutputSpec::default(),
        }
    }
}

/// A scene that cannot run, with the key, the value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// TOML that does not parse or does not fit the scene (line and column included).
    #[error("scene file: {0}")]
    Parse(String),
    /// A scene file of another format version than this build reads.
    #[error("scene file: format = {found}, but this build reads scene format {supported} only")]
    Format {
        /// The `format` given.
        found: String,
        /// [`SCENE_FORMAT`].
        supported: u32,
    },
    /// A key that a scene does not have.
    #[error("unknown scene key '{key}'; valid keys: {}", valid.join(", "))]
    UnknownKey {
        /// The key given.
        key: String,
        /// Every key the scene has, dotted.
        valid: Vec<String>,
    },
    /// A value out of range.
    #[error("{key} = {value} is out of range: {allowed}")]
    Range {
        /// The key, e.g. `particles.diameter`.
        key: &'static str,
        /// The value given.
        value: String,
        /// The allowed range and why.
        allowed: String,
    },
}

impl Scene {
    /// Parses TOML (unknown keys refused) and validates. The `format` key is checked
    /// first, so a file of another version is refused as such, both versions named. A
    /// file with `preset = "NAME"` takes every key it does not give from that preset
    /// ([`Scene::preset`]) instead of from [`Scene::default`].
    pub fn from_toml(text: &str) -> Result<Self, SceneError> {
        let parse = |e: toml::de::Error| SceneError::Parse(clip_lines(&e.to_string()));
        let mut doc: toml::Table = toml::from_str(text).map_err(parse)?;
        match doc.get("format") {
            None | Some(toml::Value::Integer(1)) => {}
            Some(other) => {
                return Err(SceneError::Format {
                    found: clip_lines(&other.to_string()),
                    supported: SCENE_FORMAT,
                });
            }
        }
        let s: Scene = match crate::preset::base_preset(&mut doc)? {
            None => toml::from_str(text).map_err(parse)?,
            Some(base) => {
                let mut merged = toml::Value::try_from(base).expect("a scene serialises");
                crate::keys::merge(&mut merged, toml::Value::Table(doc));
                merged.try_into().map_err(parse)?
            }
        };
        s.validate()?;
        Ok(s)
    }

    /// Sets one key given by its dotted name (`contact.k_n`, `coupling.drag.model`,
    /// `time.t_end`, `inlets.0.velocity`) to `value`, written as in a scene file (a
    /// number, a string with or without quotes, `true`/`false`), then validates the
    /// scene. An unknown key is refused with the list of valid keys.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), SceneError> {
        *self = self.with_keys(&[(key.to_string(), value.to_string())])?;
        Ok(())
    }

    /// The scene with every `(dotted key, value)` of `keys` set (as [`Scene::set`]),
    /// validated once at the end, so that keys that depend on each other (`t_end` and
    /// `t_startup`) may change together. A key naming a variant of a tagged table
    /// (`gas.pressure_solver.kind = "cg"`) brings that variant's keys with their
    /// defaults, for the keys after it to set.
    pub fn with_keys(&self, keys: &[(String, String)]) -> Result<Scene, SceneError> {
        let mut doc = toml::Value::try_from(self).expect("a scene serialises");
        for (key, value) in keys {
            let valid =
                || crate::keys::leaf_keys(&toml::Value::try_from(self).expect("serialises"));
            let slot =
                crate::keys::lookup(&mut doc, key).ok_or_else(|| SceneError::UnknownKey {
                    key: key.clone(),
                    valid: valid(),
                })?;
            *slot = crate::keys::parse_like(slot, value).map_err(|why| SceneError::Range {
                key: "--set",
                value: format!("{key}={value}"),
                allowed: why,
            })?;
            if crate::keys::is_tag(key) {
                let scene: Scene =
                    doc.clone()
                        .try_into()
                        .map_err(|e: toml::de::Error| SceneError::Range {
                            key: "--set",
                            value: format!("{key}={value}"),
                            allowed: clip_lines(&e.to_string()),
                        })?;
                doc = toml::Value::try_from(&scene).expect("a scene serialises");
            }
        }
        let text = toml::to_string(&doc).expect("a TOML table serialises");
        Scene::from_toml(&text)
    }

    /// The scene as TOML.
    #[must_use]
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a scene serialises")
    }

    /// The start lattice of the scene's particles (`nx × ny × nz`, one layer at mid
    /// thickness; [`Scene::initial_fill`] builds every fill, species included, from
    /// its sites). For a scene of several species, its spheres have the largest
    /// diameter and the first species' density.
    #[must_use]
    pub fn lattice(&self) -> dem_contact::bed::Lattice {
        let ps = &self.particles;
        let first = self.species().ok().and_then(|s| s.into_iter().next());
        dem_contact::bed::Lattice {
            nx: ps.nx,
            ny: ps.ny,
            nz: ps.nz,
            spacing: ps.spacing,
            spacing_y: ps.spacing_y,
            z: 0.5 * self.bed.thickness,
            radius: 0.5 * ps.diameter.unwrap_or_else(|| self.largest_diameter()),
            density: ps.density.or(first.map(|s| s.density)).unwrap_or(f64::NAN),
            jitter: ps.jitter,
            seed: ps.seed,
        }
    }

    /// The gas solver's density model of `gas.density_model`: the constant
    /// [`Scene::gas_density`], or the ideal gas with gauge pressures relative to
    /// `gas.outlet_pressure`.
    #[must_use]
    pub fn gas_density_model(&self) -> fv_gas::DensityModel {
        match self.gas.density_model {
            GasDensityModel::Constant => fv_gas::DensityModel::Constant {
                rho: self.gas_density(),
            },
            GasDensityModel::IdealGas => fv_gas::DensityModel::IdealGas {
                p_ref: self.gas.outlet_pressure,
                temperature: self.gas.temperature,
                molar_mass: self.gas.molar_mass,
            },
        }
    }

    /// Gas density (kg/m³): `gas.density` when given, else the ideal gas law's at the
    /// outlet pressure and temperature (the ideal gas's reference density).
    #[must_use]
    pub fn gas_density(&self) -> f64 {
        self.gas.density.unwrap_or_else(|| {
            fv_gas::ideal_gas_density(
                self.gas.outlet_pressure,
                self.gas.temperature,
                self.gas.molar_mass,
            )
        })
    }

    /// The face velocity (m/s) of inlet `k` at bed time `t`: its `velocity`, or its
    /// `superficial` times the bed's cross-section over the area of the faces it covers
    /// (`bed.width` over the covered width, times `bed.thickness` over the covered depth
    /// of an inlet limited through the depth).
    #[must_use]
    pub fn inlet_face_velocity(&self, k: usize, t: f64) -> f64 {
        let v = &self.inlets[k].velocity;
        let factor = v.face_factor(
            self.bed.width,
            self.inlet_covered_width(k),
            self.inlet_depth_factor(k),
        );
        v.profile().at(t) * factor
    }

    /// Width (m) of the bottom faces inlet `k` covers (those whose centres lie in its
    /// range): its volume flow per thickness is the face velocity times this.
    #[must_use]
    pub fn inlet_covered_width(&self, k: usize) -> f64 {
        self.inlet_columns(k).len() as f64 * (self.bed.width / self.grid.nx as f64)
    }

    /// The gas solver's inlets at bed time `t` (face velocities).
    #[must_use]
    pub fn gas_inlets(&self, t: f64) -> Vec<fv_gas::Inlet> {
        (0..self.inlets.len())
            .map(|k| {
                let i = &self.inlets[k];
                let mut gas = fv_gas::Inlet::new(i.x_min, i.x_max, self.inlet_face_velocity(k, t));
                (gas.z_min, gas.z_max) = (i.z_min, i.z_max);
                gas
            })
            .collect()
    }

    /// The weight per bed cross-section (Pa) of particles of total `mass` (kg): what
    /// a fluidized bed's pressure drop carries, along −y.
    #[must_use]
    pub fn weight_per_area(&self, mass: f64) -> f64 {
        mass * -self.gravity[1] / (self.bed.width * self.bed.thickness)
    }

    /// The gas grid of `[grid]` over the bed: pseudo-2D ([`fv_gas::Grid::planar`], one
    /// cell of the bed's thickness) when `grid.nz = 1`, else 3D
    /// ([`fv_gas::Grid::spatial`], `nz` cells through the thickness).
    pub fn gas_grid(&self) -> Result<fv_gas::Grid, fv_gas::GasError> {
        let (g, b) = (&self.grid, &self.bed);
        if g.nz == 1 {
            fv_gas::Grid::planar(g.nx, g.ny, b.width, b.height, b.thickness)
        } else {
            fv_gas::Grid::spatial([g.nx, g.ny, g.nz], [b.width, b.height, b.thickness])
        }
    }

    /// Gas cells in all (`nx · ny · nz`, without overflow on 64 bits for the
    /// validated counts).
    #[must_use]
    pub fn gas_cells(&self) -> u64 {
        let g = &self.grid;
        g.nx as u64 * g.ny as u64 * g.nz as u64
    }

    /// A hash of everything that shapes the packed bed (container, particles, contact
    /// law, DEM numerics, preparation, the contact pairs of species when there are any,
    /// and gravity when not the default), to key the prepared bed file. The default
    /// gravity and an empty list of pairs are left out of the hash so that the beds
    /// prepared before these were scene keys keep their names.
    #[must_use]
    pub fn bed_key(&self) -> String {
        let mut shaping = serde_json::to_string(&(
            self.bed,
            &self.particles,
            self.preparation.contact.unwrap_or(self.contact.law),
            self.dem,
            PreparationShape {
                ke_threshold: self.preparation.ke_threshold,
                t_min: self.preparation.t_min,
                t_max: self.preparation.t_max,
            },
        ))
        .expect("serialises");
        if !self.contact.pairs.is_empty() {
            shaping += &serde_json::to_string(&self.contact.pairs).expect("serialises");
        }
        if self.gravity != DEFAULT_GRAVITY {
            shaping += &serde_json::to_string(&self.gravity).expect("serialises");
        }
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        for b in shaping.bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
        format!("{h:016x}")
    }
}

/// Cuts every line of a message to 200 characters, so that a huge line of a scene file
/// is not echoed back whole.
fn clip_lines(msg: &str) -> String {
    msg.lines()
        .map(|l| {
            if l.chars().count() > 200 {
                let cut: String = l.chars().take(200).collect();
                format!("{cut}… ({} characters)", l.chars().count())
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}
