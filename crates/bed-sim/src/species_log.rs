//! `species.csv`: the mean height of each species' particles over time (segregation),
//! written beside `diagnostics.csv` with its rows and cadence for a scene of several
//! species, and resumed from a checkpoint with it.

use crate::io::CsvLog;
use crate::layout::SPECIES;
use crate::{Scene, SimError};
use dem_contact::Particles;
use std::path::Path;

/// The open `species.csv` of a run and the species of each particle, by id.
#[derive(Debug)]
pub(crate) struct SpeciesLog {
    log: CsvLog,
    /// Index into [`Scene::species`] of each particle, by id.
    of_id: Vec<usize>,
    /// Per species, the sum of the heights and the count of a row (reused).
    sum: Vec<f64>,
    count: Vec<usize>,
}

/// The header: `t_s`, then `<name>_mean_height_m` per species.
fn header(scene: &Scene) -> Result<String, SimError> {
    let mut h = String::from("t_s");
    for s in scene.species()? {
        h.push_str(&format!(",{}_mean_height_m", s.name));
    }
    Ok(h)
}

impl SpeciesLog {
    /// The log of `scene`'s run in `dir`, created with its header; `None` for a scene of
    /// one species, which writes no `species.csv`.
    pub fn create(dir: &Path, scene: &Scene) -> Result<Option<Self>, SimError> {
        if scene.species()?.len() < 2 {
            return Ok(None);
        }
        let log = CsvLog::create(&dir.join(SPECIES), &header(scene)?)?;
        Ok(Some(Self::with_log(scene, log)?))
    }

    fn with_log(scene: &Scene, log: CsvLog) -> Result<Self, SimError> {
        let n = scene.species()?.len();
        Ok(Self {
            log,
            of_id: scene.particle_species()?,
            sum: vec![0.0; n],
            count: vec![0; n],
        })
    }

    /// For a resumed run of `scene` in `dir` whose checkpoint holds `rows` rows of
    /// `diagnostics.csv`, the last at `t` (written with `decimals`): the length of
    /// `species.csv` up to its row `rows`, checked to hold the header and exactly those
    /// rows; `None` for one species. Changes nothing.
    pub fn resumable_length(
        dir: &Path,
        scene: &Scene,
        rows: u64,
        t: f64,
        decimals: usize,
    ) -> Result<Option<u64>, SimError> {
        if scene.species()?.len() < 2 {
            return Ok(None);
        }
        let path = dir.join(SPECIES);
        let bytes = std::fs::read(&path).map_err(crate::io::io_err(&path))?;
        // The end of line `rows` after the header (or the whole file if shorter, which
        // the prefix check refuses).
        let len = bytes
            .iter()
            .enumerate()
            .filter(|&(_, &b)| b == b'\n')
            .nth(rows as usize)
            .map_or(bytes.len(), |(k, _)| k + 1);
        let header = header(scene)?;
        crate::run::check_csv_prefix(&path, len as u64, rows, t, decimals, &header)?;
        Ok(Some(len as u64))
    }

    /// The log of a resumed run, cut back to `len` (from
    /// [`SpeciesLog::resumable_length`]).
    pub fn resume(dir: &Path, scene: &Scene, len: u64) -> Result<Self, SimError> {
        let log = CsvLog::resume(&dir.join(SPECIES), len)?;
        Self::with_log(scene, log)
    }

    /// Queues the row of bed time `t` (written with `decimals`) for particles `p`.
    pub fn row(&mut self, t: f64, decimals: usize, p: &Particles) {
        mean_heights(p, &self.of_id, &mut self.sum, &mut self.count);
        let mut row = format!("{t:.decimals$}");
        for h in &self.sum {
            row.push_str(&format!(",{h}"));
        }
        self.log.row(format_args!("{row}"));
    }

    /// Writes the queued rows.
    pub fn flush(&mut self) -> Result<(), SimError> {
        self.log.flush()
    }
}

/// The mean centre height `y` (m) of each species' particles of `p` (by count), species
/// by id from `of_id`, into `mean` (NaN for a species without particles); `count` is
/// work space of the same length.
pub(crate) fn mean_heights(p: &Particles, of_id: &[usize], mean: &mut [f64], count: &mut [usize]) {
    mean.fill(0.0);
    count.fill(0);
    for (x, &id) in p.pos.iter().zip(&p.id) {
        if let Some(&k) = of_id.get(id as usize)
            && k < mean.len()
        {
            mean[k] += x[1];
            count[k] += 1;
        }
    }
    for (m, &c) in mean.iter_mut().zip(count.iter()) {
        *m = if c == 0 { f64::NAN } else { *m / c as f64 };
    }
}
