//! Time-averaged fields over the statistics window, as OpenFOAM's `fieldAverage` and
//! MFIX's time-averaged output give them: per gas cell the mean porosity, the mean
//! interstitial gas velocity, and the mean velocity of the particles whose centres lay
//! in the cell (averaged over the particle samples, so a cell the particles rarely visit
//! still gets their mean velocity; `particle_samples` says how many).

use crate::vtk::{CellField, VtkFormat, write_cell_fields_vti};
use crate::{SimError, Simulation};
use std::path::Path;

/// Running sums of the averaged fields (plain data, saved in the checkpoint so that a
/// resumed run's averages are those of a run never stopped).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FieldAverages {
    /// Samples taken.
    pub samples: u64,
    /// Sum over the samples of each cell's porosity.
    eps_g: Vec<f64>,
    /// Sum over the samples of each cell's gas velocity (m/s).
    u_g: Vec<[f64; 3]>,
    /// Sum over the particle samples of each cell's particle velocities (m/s).
    u_p: Vec<[f64; 3]>,
    /// Particle samples per cell (particle centres counted at each sample).
    particle_samples: Vec<u64>,
}

/// The means of a [`FieldAverages`], per cell in the grid's order.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldMeans {
    /// Samples averaged.
    pub samples: u64,
    /// Mean porosity (-).
    pub eps_g: Vec<f64>,
    /// Mean interstitial gas velocity at the cell centre (m/s).
    pub u_g: Vec<[f64; 3]>,
    /// Mean velocity of the particles in the cell (m/s); NaN where none ever was.
    pub u_p: Vec<[f64; 3]>,
    /// Particle samples per cell.
    pub particle_samples: Vec<u64>,
}

impl FieldAverages {
    /// Empty sums for `cells` gas cells.
    #[must_use]
    pub fn new(cells: usize) -> Self {
        Self {
            samples: 0,
            eps_g: vec![0.0; cells],
            u_g: vec![[0.0; 3]; cells],
            u_p: vec![[0.0; 3]; cells],
            particle_samples: vec![0; cells],
        }
    }

    /// Adds the current state of `sim` as one sample.
    pub fn add(&mut self, sim: &Simulation) {
        let (Some(gas), Some(eps)) = (sim.gas(), sim.porosity()) else {
            return;
        };
        for (c, e) in eps.iter().enumerate() {
            self.eps_g[c] += e;
            add3(&mut self.u_g[c], gas.cell_velocity(c));
        }
        let p = sim.world().particles();
        let grid = gas.grid();
        for (x, v) in p.pos.iter().zip(&p.vel) {
            let c = grid.locate(*x);
            self.particle_samples[c] += 1;
            add3(&mut self.u_p[c], *v);
        }
        self.samples += 1;
    }

    /// The means, or `None` before the first sample.
    #[must_use]
    pub fn means(&self) -> Option<FieldMeans> {
        if self.samples == 0 {
            return None;
        }
        let n = self.samples as f64;
        let div = |s: &[f64; 3], k: f64| s.map(|x| x / k);
        Some(FieldMeans {
            samples: self.samples,
            eps_g: self.eps_g.iter().map(|s| s / n).collect(),
            u_g: self.u_g.iter().map(|s| div(s, n)).collect(),
            u_p: self
                .u_p
                .iter()
                .zip(&self.particle_samples)
                .map(|(s, &k)| {
                    if k == 0 {
                        [f64::NAN; 3]
                    } else {
                        div(s, k as f64)
                    }
                })
                .collect(),
            particle_samples: self.particle_samples.clone(),
        })
    }
}

/// `sum += v`, per component.
fn add3(sum: &mut [f64; 3], v: [f64; 3]) {
    for (s, x) in sum.iter_mut().zip(v) {
        *s += x;
    }
}

impl FieldMeans {
    /// Writes the means as ImageData: cell data `eps_g`, `u_g`, `u_p` and
    /// `particle_samples`.
    pub fn write_vti(
        &self,
        path: &Path,
        grid: &fv_gas::Grid,
        format: VtkFormat,
    ) -> Result<(), SimError> {
        let flat = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<f64>>();
        let (u_g, u_p) = (flat(&self.u_g), flat(&self.u_p));
        let counts: Vec<f64> = self.particle_samples.iter().map(|&k| k as f64).collect();
        let fields = [
            CellField {
                name: "eps_g",
                comps: 1,
                values: &self.eps_g,
            },
            CellField {
                name: "u_g",
                comps: 3,
                values: &u_g,
            },
            CellField {
                name: "u_p",
                comps: 3,
                values: &u_p,
            },
            CellField {
                name: "particle_samples",
                comps: 1,
                values: &counts,
            },
        ];
        write_cell_fields_vti(path, grid, &fields, format)
    }
}
