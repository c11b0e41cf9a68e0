//! The mixing of `fluidbed report`: Lacey's index ([`bed_sim::mixing`]) of the two
//! initial layers in every particle snapshot of a run, as `report/mixing.csv` and
//! `report/mixing.png` (the seed's Fig. 10 as a number against time).

use super::snapshots::read_particles;
use super::{CliError, plot};
use bed_sim::mixing::{LaceyIndex, LayerSplit, SamplingGrid, Tracer, lacey_index};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The header of `report/mixing.csv`.
pub const MIXING_HEADER: &str =
    "t_s,lacey_index,lower_fraction,particles_per_cell,cells_used,particles_left_out";

/// Sampling cells across and up the bed, as `--mixing-cells NXxNY` gives them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cells {
    /// Across the width.
    pub nx: usize,
    /// Up the height.
    pub ny: usize,
}

/// Parses `NXxNY` (e.g. `5x15`), both at least 1.
pub fn parse_cells(s: &str) -> Result<Cells, String> {
    let bad = || format!("'{s}': expected NXxNY with both counts at least 1, e.g. 5x15");
    let (a, b) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (nx, ny) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if nx == 0 || ny == 0 {
        return Err(bad());
    }
    Ok(Cells { nx, ny })
}

/// How the index is sampled.
pub struct MixingOptions {
    /// The sampling cells; `None` for the run's gas grid.
    pub cells: Option<Cells>,
    /// Cells holding fewer particles are left out.
    pub min_particles: usize,
}

/// The index at every snapshot and where it was written.
pub struct MixingSeries {
    /// (bed time in s, the index) per snapshot.
    pub rows: Vec<(f64, LaceyIndex)>,
    /// The sampling cells used.
    pub cells: Cells,
    /// `report/mixing.csv`.
    pub csv: PathBuf,
}

/// Lacey's index of every snapshot of `entries` (time, file of `run`) over the
/// sampling cells spanning the bed of `scene`, layers split at the median height of the
/// first snapshot's initial heights; writes `mixing.csv` and `mixing.png` into `out`.
fn mixing_series(
    run: &Path,
    out: &Path,
    scene: &bed_sim::Scene,
    entries: &[(f64, String)],
    opts: &MixingOptions,
) -> Result<MixingSeries, CliError> {
    if opts.min_particles < 2 {
        return Err(CliError::BadOption {
            option: "--mixing-min-particles",
            message: format!(
                "{}: at least 2 (with one particle per cell a random mixture and full segregation look alike)",
                opts.min_particles
            ),
        });
    }
    let cells = opts.cells.unwrap_or(Cells {
        nx: scene.grid.nx,
        ny: scene.grid.ny,
    });
    let grid = SamplingGrid {
        nx: cells.nx,
        ny: cells.ny,
        width: scene.bed.width,
        height: scene.bed.height,
    };
    // From the first snapshot, the same for all (each carries every initial height).
    let mut layers: Option<LayerSplit> = None;
    let mut rows = Vec::with_capacity(entries.len());
    for (t, file) in entries {
        let path = run.join(file);
        let particles = read_particles(&path)?;
        let mixing_err = |source| CliError::Mixing {
            path: path.display().to_string(),
            source,
        };
        let split = match layers {
            Some(s) => s,
            None => {
                let h0: Vec<f64> = particles.iter().map(|q| q.initial_height).collect();
                *layers.insert(LayerSplit::median(&h0).map_err(mixing_err)?)
            }
        };
        let tracers: Vec<Tracer> = particles
            .iter()
            .map(|q| Tracer {
                x: q.x,
                y: q.y,
                layer: split.layer(q.initial_height),
            })
            .collect();
        let m = lacey_index(&tracers, &grid, opts.min_particles).map_err(mixing_err)?;
        rows.push((*t, m));
    }
    let csv = out.join("mixing.csv");
    let decimals = bed_sim::io::time_decimals(scene.time.fluid_dt);
    std::fs::write(&csv, table(&rows, decimals)).map_err(|source| CliError::Io {
        path: csv.display().to_string(),
        source,
    })?;
    let tm: Vec<(f64, f64)> = rows.iter().map(|(t, m)| (*t, m.index)).collect();
    plot::mixing(
        &out.join("mixing.png"),
        &format!(
            "Lacey mixing index of the lower and upper halves, {} x {} cells",
            cells.nx, cells.ny
        ),
        &tm,
    )?;
    Ok(MixingSeries { rows, cells, csv })
}

/// The mixing of a run as the report gives it.
pub enum MixingOutcome {
    /// The index at every snapshot.
    Series(MixingSeries),
    /// Why the index could not be computed on these cells (no cell full enough, one
    /// layer only), with the options to change.
    NotComputed(String),
}

impl MixingOutcome {
    /// The series, if computed.
    pub fn series(&self) -> Option<&MixingSeries> {
        match self {
            MixingOutcome::Series(s) => Some(s),
            MixingOutcome::NotComputed(_) => None,
        }
    }
}

/// [`mixing_series`], with an index that the snapshots do not allow on these cells
/// reported as a note rather than failing the whole report (its files from an earlier
/// report removed, so none is left that does not match).
pub fn mixing_outcome(
    run: &Path,
    out: &Path,
    scene: &bed_sim::Scene,
    entries: &[(f64, String)],
    opts: &MixingOptions,
) -> Result<MixingOutcome, CliError> {
    match mixing_series(run, out, scene, entries, opts) {
        Ok(series) => Ok(MixingOutcome::Series(series)),
        Err(e @ CliError::Mixing { .. }) => {
            for file in ["mixing.csv", "mixing.png"] {
                std::fs::remove_file(out.join(file)).ok();
            }
            Ok(MixingOutcome::NotComputed(format!(
                "{e} (see --mixing-cells, --mixing-min-particles)"
            )))
        }
        Err(e) => Err(e),
    }
}

/// The rows of `mixing.csv` under [`MIXING_HEADER`], times with `decimals` as in the
/// run's own CSV files.
fn table(rows: &[(f64, LaceyIndex)], decimals: usize) -> String {
    let mut s = format!("{MIXING_HEADER}\n");
    for (t, m) in rows {
        let _ = writeln!(
            s,
            "{t:.decimals$},{},{},{},{},{}",
            m.index, m.lower_fraction, m.particles_per_cell, m.cells_used, m.particles_left_out
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_parse_as_nx_by_ny_and_bad_ones_say_the_form() {
        assert_eq!(parse_cells("5x15"), Ok(Cells { nx: 5, ny: 15 }));
        assert_eq!(parse_cells("3X4"), Ok(Cells { nx: 3, ny: 4 }));
        for bad in ["0x5", "5", "ax3", "5x-1", ""] {
            let e = parse_cells(bad).unwrap_err();
            assert!(e.contains("NXxNY") && e.contains(bad), "{e}");
        }
    }
}
