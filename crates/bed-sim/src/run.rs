//! Running a scene to its end with output files, and resuming a stopped run.

use crate::analysis::{frequency_estimate, mean_std};
use crate::averages::FieldAverages;
use crate::checkpoint::{self, Body, Progress};
use crate::io::{
    CsvLog, Summary, io_err, read_particles, time_decimals, write_atomic, write_particles,
    write_summary,
};
use crate::layout::{self, CHECKPOINT, DIAGNOSTICS, PRESSURE_DROP, SCENE};
use crate::ledger::{Ledger, RunRecord, Tally};
use crate::species_log::SpeciesLog;
use crate::vtk::{write_gas_vti, write_particles_vtp, write_pvd};
use crate::{Diagnostics, Scene, SimError, Simulation, in_id_order};
use dem_contact::{Par, Particles};
use fv_gas::GasSolver;
use std::path::Path;
use std::time::Instant;

/// A packed bed to fluidize, with where it came from (recorded in `summary.json`).
#[derive(Debug, Clone, PartialEq)]
pub struct PackedBed {
    /// The particles at rest.
    pub particles: Particles,
    /// Where they came from, e.g. `prepared runs/beds/bed-<key>.csv` or `file bed.csv`.
    pub source: String,
    /// The complete DEM state of the preparation (contact and wall springs), for a
    /// scene with `preparation.keep_contacts`; `None` for a bed file (positions only).
    pub contacts: Option<dem_contact::WorldState>,
}

impl PackedBed {
    /// The simulation of `scene` starting from this bed (with its contact springs when
    /// the scene keeps them), and the bed's source as `summary.json` records it.
    pub fn into_simulation(
        self,
        scene: &Scene,
        par: Par,
    ) -> Result<(Simulation, String), SimError> {
        let mut source = self.source;
        let sim = match self.contacts {
            Some(state) if scene.preparation.keep_contacts => {
                source.push_str(", with its contact springs");
                Simulation::try_new_with_contacts(scene, state, par)?
            }
            _ => Simulation::try_new(scene, self.particles, par)?,
        };
        Ok((sim, source))
    }
}

struct Logs {
    /// `pressure_drop.csv`, when the scene has gas.
    dp: Option<CsvLog>,
    diag: CsvLog,
    /// `probes.csv`, when the scene has probes.
    probes: Option<CsvLog>,
    /// `species.csv`, when the scene has several species.
    species: Option<SpeciesLog>,
}

impl Logs {
    fn flush(&mut self) -> Result<(), SimError> {
        self.dp.as_mut().map_or(Ok(()), CsvLog::flush)?;
        self.diag.flush()?;
        self.probes.as_mut().map_or(Ok(()), CsvLog::flush)?;
        self.species.as_mut().map_or(Ok(()), SpeciesLog::flush)
    }

    /// Bytes written of each log (0 for one not written: no gas, no probes).
    fn lengths(&self) -> [u64; 3] {
        [
            self.dp.as_ref().map_or(0, CsvLog::written),
            self.diag.written(),
            self.probes.as_ref().map_or(0, CsvLog::written),
        ]
    }
}

/// The header of `probes.csv`: `t_s`, then per probe its pressure, porosity and gas
/// velocity columns.
fn probe_header(scene: &Scene) -> String {
    let mut h = String::from("t_s");
    for p in &scene.output.probes {
        let n = &p.name;
        h.push_str(&format!(",{n}_p_pa,{n}_eps_g,{n}_ux_m_s,{n}_uy_m_s"));
    }
    h
}

/// Fluid steps per interval of `every` seconds (0: never).
fn every_steps(every: f64, dt: f64) -> u64 {
    if every > 0.0 {
        ((every / dt).round() as u64).max(1)
    } else {
        u64::MAX
    }
}

/// The CSV header of `pressure_drop.csv`.
const DP_HEADER: &str = "t_s,dp_pa";
/// The CSV header of `diagnostics.csv`.
const DIAG_HEADER: &str =
    "t_s,dp_pa,bed_height_m,kinetic_energy_j,mass_residual,particles_outside_grid";

/// Runs `scene` from the packed `bed` to `scene.time.t_end`. With `out` (a folder
/// prepared by [`layout::prepare_out_dir`]), writes `scene.toml`, `pressure_drop.csv`
/// (`t_s,dp_pa`, every fluid step), `diagnostics.csv` (and `species.csv` for several
/// species), ParaView snapshots (`vtk/`,
/// `particles.pvd`, `gas.pvd`), checkpoints (`checkpoint.bin`, the first at t = 0),
/// `final_particles.csv` and `summary.json`; rows are flushed whole as the run goes and
/// on an error. `progress` sees every step.
pub fn run_scene(
    scene: &Scene,
    bed: PackedBed,
    out: Option<&Path>,
    par: Par,
    progress: impl FnMut(&Diagnostics, &Simulation),
) -> Result<Summary, SimError> {
    let packed = &bed.particles;
    let mut initial_height =
        vec![f64::NAN; packed.id.iter().map(|&i| i as usize + 1).max().unwrap_or(0)];
    for (i, &id) in packed.id.iter().enumerate() {
        initial_height[id as usize] = packed.pos[i][1];
    }
    let (sim, source) = bed.into_simulation(scene, par)?;
    let mut prog = Progress {
        h0: sim.bed_height(),
        h_02: None,
        wall_before: 0.0,
        csv_len: [0; 3],
        particle_snapshots: Vec::new(),
        gas_snapshots: Vec::new(),
        initial_height,
        bed_source: source,
        averages: FieldAverages::new(sim.gas().map_or(0, |g| g.grid().cells())),
        ledger: Tally::default(),
    };
    let logs = match out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(io_err(dir))?;
            write_atomic(&dir.join(SCENE), scene.to_toml())?;
            let probes = if scene.output.probes.is_empty() {
                None
            } else {
                Some(CsvLog::create(
                    &dir.join(layout::PROBES),
                    &probe_header(scene),
                )?)
            };
            let dp = if scene.gas.enabled {
                Some(CsvLog::create(&dir.join(PRESSURE_DROP), DP_HEADER)?)
            } else {
                None
            };
            let mut logs = Logs {
                dp,
                diag: CsvLog::create(&dir.join(DIAGNOSTICS), DIAG_HEADER)?,
                probes,
                species: SpeciesLog::create(dir, scene)?,
            };
            // A checkpoint at t = 0, so a run killed at any moment can be resumed.
            checkpoint(dir, scene, &sim, &mut logs, &mut prog, 0.0)?;
            Some(logs)
        }
        None => None,
    };
    drive(scene, sim, out, logs, prog, Vec::new(), progress)
}

/// Continues the run in `dir` from its checkpoint to the scene's `t_end` (or `t_end`,
/// to extend a finished run), giving bit for bit what a run never stopped would have.
/// Everything is checked before any file is touched: the checkpoint (version,
/// checksum), that it belongs to this folder (its scene equals `scene.toml`), and that
/// the CSV files hold, up to the lengths recorded, exactly the rows of the checkpoint's
/// time. Only then are the CSV files cut back to those lengths.
pub fn resume_run(
    dir: &Path,
    t_end: Option<f64>,
    par: Par,
    progress: impl FnMut(&Diagnostics, &Simulation),
) -> Result<Summary, SimError> {
    let body = checkpoint::read(&dir.join(CHECKPOINT))?;
    let mut scene = Scene::from_toml(&body.scene)?;
    check_folder_scene(dir, &scene)?;
    if let Some(t) = t_end {
        scene.time.t_end = t;
        scene.validate()?;
    }
    let t_ck = body.sim.time();
    if scene.time.t_end < t_ck {
        return Err(SimError::RunFolder {
            path: dir.display().to_string(),
            why: format!(
                "--t-end {} s is before the checkpoint's time {t_ck} s",
                scene.time.t_end
            ),
        });
    }
    let steps = body.sim.steps();
    let fmt = time_decimals(scene.time.fluid_dt);
    let dp_path = dir.join(PRESSURE_DROP);
    let dp = if scene.gas.enabled {
        check_csv_prefix(
            &dp_path,
            body.progress.csv_len[0],
            steps,
            t_ck,
            fmt,
            DP_HEADER,
        )?
        .into_iter()
        .map(|row| row[1])
        .collect()
    } else {
        Vec::new()
    };
    let diag_rows = steps / scene.output.diagnostics_every;
    let t_diag = (diag_rows * scene.output.diagnostics_every) as f64 * scene.time.fluid_dt;
    let diag_path = dir.join(DIAGNOSTICS);
    check_csv_prefix(
        &diag_path,
        body.progress.csv_len[1],
        diag_rows,
        t_diag,
        fmt,
        DIAG_HEADER,
    )?;
    let species_len = SpeciesLog::resumable_length(dir, &scene, diag_rows, t_diag, fmt)?;
    let probes_path = dir.join(layout::PROBES);
    if !scene.output.probes.is_empty() {
        let every = scene.output.probe_every;
        let rows = steps / every;
        let t_row = (rows * every) as f64 * scene.time.fluid_dt;
        let header = probe_header(&scene);
        check_csv_prefix(
            &probes_path,
            body.progress.csv_len[2],
            rows,
            t_row,
            fmt,
            &header,
        )?;
    }
    let sim = Simulation::restore(&scene, body.sim, par)?;
    // Everything checked: from here on the folder changes.
    let probes = if scene.output.probes.is_empty() {
        None
    } else {
        Some(CsvLog::resume(&probes_path, body.progress.csv_len[2])?)
    };
    let dp_log = if scene.gas.enabled {
        Some(CsvLog::resume(&dp_path, body.progress.csv_len[0])?)
    } else {
        None
    };
    let logs = Logs {
        dp: dp_log,
        diag: CsvLog::resume(&diag_path, body.progress.csv_len[1])?,
        probes,
        species: match species_len {
            Some(len) => Some(SpeciesLog::resume(dir, &scene, len)?),
            None => None,
        },
    };
    write_atomic(&dir.join(SCENE), scene.to_toml())?;
    match std::fs::remove_file(dir.join(layout::SUMMARY)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(io_err(&dir.join(layout::SUMMARY))(e));
        }
        _ => {}
    }
    drive(
        &scene,
        sim,
        Some(dir),
        Some(logs),
        body.progress,
        dp,
        progress,
    )
}

/// Refuses a checkpoint whose scene is not the folder's (`scene.toml`), `t_end` aside.
fn check_folder_scene(dir: &Path, ck_scene: &Scene) -> Result<(), SimError> {
    let path = dir.join(SCENE);
    let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
    let mut folder = Scene::from_toml(&text)?;
    folder.time.t_end = ck_scene.time.t_end;
    if folder == *ck_scene {
        return Ok(());
    }
    let differ = crate::keys::differing_keys(&folder, ck_scene);
    Err(SimError::RunFolder {
        path: dir.display().to_string(),
        why: format!(
            "its checkpoint.bin belongs to another run: its scene differs from scene.toml in {}; nothing was changed",
            differ.join(", ")
        ),
    })
}

/// Checks that `path` holds, in its first `len` bytes, `header` and then exactly `rows`
/// whole numeric rows, the last of time `t` as written with `decimals`; returns the rows.
pub(crate) fn check_csv_prefix(
    path: &Path,
    len: u64,
    rows: u64,
    t: f64,
    decimals: usize,
    header: &str,
) -> Result<Vec<Vec<f64>>, SimError> {
    let bad = |why: String| SimError::RunFolder {
        path: path.display().to_string(),
        why: format!("{why}; it does not belong to the checkpoint, nothing was changed"),
    };
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    if (bytes.len() as u64) < len {
        return Err(bad(format!(
            "{} bytes, shorter than the checkpoint's {len}",
            bytes.len()
        )));
    }
    let text = std::str::from_utf8(&bytes[..len as usize]).map_err(|_| bad("not text".into()))?;
    if !text.ends_with('\n') || !text.starts_with(header) {
        return Err(bad(format!(
            "the checkpoint's length {len} is not at the end of a row"
        )));
    }
    let data: Vec<&str> = text.lines().skip(1).collect();
    if data.len() as u64 != rows {
        return Err(bad(format!(
            "{} rows before the checkpoint's length, expected {rows}",
            data.len()
        )));
    }
    let parsed = data
        .iter()
        .map(|l| {
            l.split(',')
                .map(str::parse::<f64>)
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|_| bad("a row that is not numbers".into()))?;
    if let Some(last) = data.last() {
        let want = format!("{t:.decimals$}");
        if last.split(',').next() != Some(want.as_str()) {
            return Err(bad(format!(
                "its last row before the cut is '{last}', the checkpoint's time is {want} s"
            )));
        }
    }
    Ok(parsed)
}

fn snapshot(dir: &Path, sim: &Simulation, prog: &mut Progress) -> Result<(), SimError> {
    let vtk = dir.join(layout::VTK_DIR);
    std::fs::create_dir_all(&vtk).map_err(io_err(&vtk))?;
    let k = sim.steps();
    let (pf, gf) = (
        format!("vtk/particles_{k:09}.vtp"),
        format!("vtk/gas_{k:09}.vti"),
    );
    write_particles_vtp(
        &dir.join(&pf),
        sim.world().particles(),
        &prog.initial_height,
        sim.scene().output.vtk_format,
    )?;
    prog.particle_snapshots.push((sim.time(), pf));
    write_pvd(&dir.join(layout::PARTICLES_PVD), &prog.particle_snapshots)?;
    let Some(gas) = sim.gas() else {
        return Ok(());
    };
    write_gas_vti(&dir.join(&gf), gas, sim.scene().output.vtk_format)?;
    prog.gas_snapshots.push((sim.time(), gf));
    write_pvd(&dir.join(layout::GAS_PVD), &prog.gas_snapshots)
}

fn checkpoint(
    dir: &Path,
    scene: &Scene,
    sim: &Simulation,
    logs: &mut Logs,
    prog: &mut Progress,
    wall: f64,
) -> Result<(), SimError> {
    logs.flush()?;
    prog.csv_len = logs.lengths();
    prog.wall_before = wall;
    let body = Body {
        scene: scene.to_toml(),
        sim: sim.state(),
        progress: prog.clone(),
    };
    checkpoint::write(&dir.join(CHECKPOINT), &body)
}

/// The time loop shared by fresh and resumed runs.
fn drive(
    scene: &Scene,
    mut sim: Simulation,
    out: Option<&Path>,
    mut logs: Option<Logs>,
    mut prog: Progress,
    mut dp: Vec<f64>,
    mut progress: impl FnMut(&Diagnostics, &Simulation),
) -> Result<Summary, SimError> {
    let started = Instant::now();
    let dt = scene.time.fluid_dt;
    let n_steps = (scene.time.t_end / dt).round() as u64;
    let vtk_every = every_steps(scene.output.vtk_every, dt);
    let ck_every = every_steps(scene.output.checkpoint_every, dt);
    let decimals = time_decimals(dt);
    // Probes are gas cells (a scene without gas has none: validated).
    let probe_cells: Vec<usize> = match sim.gas() {
        Some(gas) => (scene.output.probes.iter())
            .map(|p| gas.grid().locate(p.point(scene.bed.thickness)))
            .collect(),
        None => Vec::new(),
    };
    let wall_start = prog.wall_before;
    let wall = || wall_start + started.elapsed().as_secs_f64();
    let phases_before = prog.ledger.phases;
    if let Some(dir) = out
        && sim.steps() == 0
        && vtk_every != u64::MAX
    {
        snapshot(dir, &sim, &mut prog)?;
    }
    let mut result = Ok(());
    for k in sim.steps() + 1..=n_steps {
        let d = match sim.step() {
            Ok(d) => d,
            Err(e) => {
                result = Err(e);
                break;
            }
        };
        if scene.gas.enabled {
            dp.push(d.dp);
        }
        prog.ledger.observe_step(&sim, &d);
        if k.is_multiple_of(scene.output.diagnostics_every) {
            prog.ledger.observe_overlaps(sim.world(), d.t);
        }
        // The field averages exist only to be written (`averages.vti`): a run without a
        // folder does not gather them.
        let average = scene.output.average_every;
        let averaging = out.is_some() && average > 0;
        if averaging && k.is_multiple_of(average) && d.t >= scene.time.t_startup - 0.5 * dt {
            prog.averages.add(&sim);
        }
        if prog.h_02.is_none() && d.t >= 0.2 - 0.5 * dt {
            prog.h_02 = Some(sim.bed_height() / prog.h0 - 1.0);
        }
        if let (Some(dir), Some(l)) = (out, logs.as_mut()) {
            if let Some(dl) = l.dp.as_mut() {
                dl.row(format_args!("{:.decimals$},{}", d.t, d.dp));
            }
            if k.is_multiple_of(scene.output.diagnostics_every) {
                l.diag.row(format_args!(
                    "{:.decimals$},{},{},{},{:e},{}",
                    d.t,
                    d.dp,
                    sim.bed_height(),
                    sim.kinetic_energy(),
                    d.mass_residual,
                    d.particles_outside_grid
                ));
                if let Some(sl) = l.species.as_mut() {
                    sl.row(d.t, decimals, sim.world().particles());
                }
            }
            if let (Some(pl), Some(gas), Some(eps)) = (l.probes.as_mut(), sim.gas(), sim.porosity())
                && k.is_multiple_of(scene.output.probe_every)
            {
                pl.row(format_args!(
                    "{}",
                    probe_row(gas, eps, &probe_cells, d.t, decimals)
                ));
            }
            if k.is_multiple_of(scene.output.flush_every) {
                l.flush()?;
            }
            if k.is_multiple_of(vtk_every) {
                snapshot(dir, &sim, &mut prog)?;
            }
            if k.is_multiple_of(ck_every) {
                prog.ledger.phases = phases_before + sim.phase_seconds();
                checkpoint(dir, scene, &sim, l, &mut prog, wall())?;
            }
        }
        progress(&d, &sim);
    }
    if let Some(l) = logs.as_mut() {
        l.flush()?;
    }
    result?;
    let wall_seconds = wall();
    prog.ledger.phases = phases_before + sim.phase_seconds();
    if let (Some(dir), Some(l)) = (out, logs.as_mut()) {
        checkpoint(dir, scene, &sim, l, &mut prog, wall_seconds)?;
    }
    let means = prog.averages.means();
    let mut summary = summarise(scene, &sim, &prog, &dp, wall_seconds);
    summary.ledger = Some(Ledger::new(
        scene,
        &sim,
        &RunRecord {
            tally: &prog.ledger,
            phases: prog.ledger.phases,
            wall_seconds,
            folder: out.is_some(),
            averaged: means.is_some(),
        },
    ));
    if let Some(dir) = out {
        let p = sim.world().particles();
        write_particles(&dir.join(layout::FINAL_PARTICLES), &in_id_order(p))?;
        if let (Some(means), Some(gas)) = (means, sim.gas()) {
            let format = scene.output.vtk_format;
            means.write_vti(&dir.join(layout::AVERAGES), gas.grid(), format)?;
        }
        write_summary(&dir.join(layout::SUMMARY), &summary)?;
    }
    Ok(summary)
}

/// One row of `probes.csv`: the time, then per probe its cell's pressure, porosity and
/// gas velocity (x, y).
fn probe_row(gas: &GasSolver, eps: &[f64], cells: &[usize], t: f64, decimals: usize) -> String {
    let mut row = format!("{t:.decimals$}");
    for &c in cells {
        let u = gas.cell_velocity(c);
        row.push_str(&format!(
            ",{},{},{},{}",
            gas.pressure()[c],
            eps[c],
            u[0],
            u[1]
        ));
    }
    row
}

/// The first row of `pressure_drop.csv` (row `i` at step `i + 1`) whose time, as
/// written there, is at or after `t_startup`: the row `fluidbed report` starts its
/// window at, so the summary and the report give the same statistics.
fn first_row_from(t_startup: f64, dt: f64) -> usize {
    let decimals = time_decimals(dt);
    let written = |step: u64| -> f64 {
        let t = format!("{:.decimals$}", step as f64 * dt);
        t.parse().unwrap_or(f64::INFINITY)
    };
    let near = (t_startup / dt).round().max(1.0) as u64;
    let step = (near.saturating_sub(1).max(1)..=near + 1)
        .find(|&k| written(k) >= t_startup)
        .unwrap_or(near + 1);
    (step - 1) as usize
}

fn summarise(scene: &Scene, sim: &Simulation, prog: &Progress, dp: &[f64], wall: f64) -> Summary {
    let dt = scene.time.fluid_dt;
    let skip = first_row_from(scene.time.t_startup, dt).min(dp.len());
    let window = &dp[skip..];
    // Without gas there is no pressure: its drop is exactly 0, and flat.
    let (dp_mean_pa, dp_std_pa) = if scene.gas.enabled {
        mean_std(window)
    } else {
        (0.0, 0.0)
    };
    let p = sim.world().particles();
    let weight = scene.weight_per_area(p.mass.iter().sum::<f64>());
    let mut freq = frequency_estimate(window, dt);
    if !scene.gas.enabled {
        freq.note = "no gas (gas.enabled = false): no pressure drop".into();
    }
    let freq_acf = crate::analysis::autocorrelation_frequency(window, dt);
    let freq_cycles = crate::analysis::cycle_frequency(window, dt);
    Summary {
        dp_mean_pa,
        dp_std_pa,
        frequency_hz: freq.frequency_hz,
        frequency_resolution_hz: freq.resolution_hz,
        frequency_note: freq.note,
        frequency_autocorrelation_hz: freq_acf,
        frequency_cycles_hz: freq_cycles,
        t_startup: scene.time.t_startup,
        t_end: sim.time(),
        wall_seconds: wall,
        bed_height_initial: prog.h0,
        expansion_at_0_2_s: prog.h_02,
        bed_weight_pa: weight,
        dem_substeps: sim.substeps(),
        bed_source: prog.bed_source.clone(),
        ledger: None,
        scene: scene.clone(),
    }
}

/// The prepared bed of `scene` from `beds_dir`, or prepared now and saved there as
/// `bed-<key>.csv` with its complete DEM state as `bed-<key>.state`, keyed by
/// [`Scene::bed_key`]: every run of that scene starts from the same bed. With
/// `preparation.keep_contacts`, the state is read too (and a bed saved without one is
/// prepared again: the same bed, deterministically). Safe when several processes prepare
/// the same bed at once (a sweep's Slurm tasks). Returns the bed and whether it was
/// prepared now.
pub fn prepared_bed(
    scene: &Scene,
    beds_dir: &Path,
    par: Par,
) -> Result<(PackedBed, bool), SimError> {
    let path = beds_dir.join(format!("bed-{}.csv", scene.bed_key()));
    let state_path = path.with_extension("state");
    let keep = scene.preparation.keep_contacts;
    let fresh = !(path.exists() && (!keep || state_path.exists()));
    if fresh {
        save_prepared(&crate::prepare(scene, par)?, beds_dir, &path, &state_path)?;
    }
    // Read back in both cases, so that a run is the same whether its bed was prepared
    // now or before.
    let particles = read_particles(&path, scene)?;
    let contacts = if keep {
        let state = checkpoint::read_bed_state(&state_path)?;
        check_state_is_bed(&state, &particles, &state_path)?;
        Some(state)
    } else {
        None
    };
    let bed = PackedBed {
        particles,
        source: format!("prepared {}", path.display()),
        contacts,
    };
    Ok((bed, fresh))
}

/// Saves a prepared bed as `path` and its DEM state as `state_path`. Each file is written
/// under a name of this process and call, then renamed: several processes (a sweep's
/// cases) may prepare the same bed at once, and it is the same bed. The state goes
/// first, so a bed file always has its state beside it.
fn save_prepared(
    bed: &crate::PreparedBed,
    beds_dir: &Path,
    path: &Path,
    state_path: &Path,
) -> Result<(), SimError> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    std::fs::create_dir_all(beds_dir).map_err(io_err(beds_dir))?;
    let own = |to: &Path| {
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let name = to.file_name().map(|f| f.to_string_lossy().into_owned());
        let pid = std::process::id();
        beds_dir.join(format!(".{}.{pid}-{n}.part", name.unwrap_or_default()))
    };
    let (state_part, bed_part) = (own(state_path), own(path));
    checkpoint::write_bed_state(&state_part, &bed.state)?;
    std::fs::rename(&state_part, state_path).map_err(io_err(state_path))?;
    write_particles(&bed_part, &bed.particles)?;
    std::fs::rename(&bed_part, path).map_err(io_err(path))
}

/// Refuses a bed state whose particles are not those of the bed file beside it.
fn check_state_is_bed(
    state: &dem_contact::WorldState,
    particles: &Particles,
    path: &Path,
) -> Result<(), SimError> {
    if in_id_order(state.particles()).pos == particles.pos {
        return Ok(());
    }
    Err(SimError::Io {
        path: path.display().to_string(),
        source: std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "its particles are not those of the bed file beside it: delete both to prepare the bed again",
        ),
    })
}

/// A packed bed from a file written by [`write_particles`] (`fluidbed prepare`), checked
/// against `scene` (see [`read_particles`]).
pub fn bed_from_file(path: &Path, scene: &Scene) -> Result<PackedBed, SimError> {
    let particles = read_particles(path, scene)?;
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    Ok(PackedBed {
        particles,
        source: format!(
            "file {} (fnv1a {:016x})",
            path.display(),
            checkpoint::fnv1a(&bytes)
        ),
        contacts: None,
    })
}
