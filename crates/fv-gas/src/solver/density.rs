//! The gas density in cells, and where the fluxes need it: on the faces (the mass flux
//! of continuity and the momentum of each velocity) and on the lattice edges (the mass
//! flux through a velocity control volume's faces across its component).
//!
//! With a constant density every array holds that density, set once. For the ideal
//! gas the cell density is `rho = psi (p_ref + p)` of the cell pressure, renewed at
//! the end of every step (and on a restore, from the restored pressure, so a restored
//! run continues bit for bit); the face and edge densities of a step are interpolated
//! from the cell densities at its start and held over its correctors: at an interior
//! face the mean of its two cells (the linear interpolation of a uniform grid), at an
//! outlet face the density of the outlet pressure (as a fixed-pressure boundary's
//! equation of state), at an inlet face the density of the cell it blows into (the
//! pressure is zero-gradient there), on an edge the mean of the up to four cells
//! around it (as the porosity's).

use super::lattice::{FixedFace, Unknown};
use super::porosity::Porosity;
use crate::{DensityModel, Grid};

/// Cell, face and edge densities (kg/m³).
#[derive(Debug, Clone)]
pub(crate) struct Density {
    /// The equation of state.
    pub model: DensityModel,
    /// `psi = ∂rho/∂p` (s²/m²; 0 for a constant density).
    pub psi: f64,
    /// Per cell, now (after the last step).
    pub cell: Vec<f64>,
    /// Per cell, at the start of the step being taken.
    pub cell_old: Vec<f64>,
    /// On every face of each component (the boundary value on fixed faces; walls,
    /// which carry no flux, that of the cell inside).
    pub face: [Vec<f64>; 3],
    /// On the lattice edges of each coordinate plane, indexed as the porosity's.
    pub edge: [Vec<f64>; 3],
}

impl Density {
    /// The densities at gauge pressure 0 everywhere, laid out like `por`.
    pub fn new(model: DensityModel, grid: &Grid, por: &Porosity) -> Self {
        let rho = model.density_at(0.0);
        let n = grid.cells();
        Self {
            model,
            psi: model.compressibility(),
            cell: vec![rho; n],
            cell_old: vec![rho; n],
            face: std::array::from_fn(|d| vec![rho; por.face[d].len()]),
            edge: std::array::from_fn(|pl| vec![rho; por.edge_len(pl)]),
        }
    }

    /// Whether the density follows the pressure.
    #[inline]
    pub fn compressible(&self) -> bool {
        matches!(self.model, DensityModel::IdealGas { .. })
    }

    /// The cell densities of the pressure `p` (a no-op for a constant density).
    pub fn update_cells(&mut self, p: &[f64]) {
        if self.compressible() {
            for (rho, &p) in self.cell.iter_mut().zip(p) {
                *rho = self.model.density_at(p);
            }
        }
    }

    /// The start of a step: the current cell densities become the old ones, and the
    /// face and edge densities are interpolated from them (a no-op for a constant
    /// density).
    pub fn start_step(
        &mut self,
        grid: &Grid,
        unknown: &[Vec<Unknown>; 3],
        fixed: &[Vec<FixedFace>; 3],
        por: &Porosity,
    ) {
        if !self.compressible() {
            return;
        }
        self.cell_old.copy_from_slice(&self.cell);
        let rho = &self.cell;
        for d in 0..grid.dims {
            let face = &mut self.face[d];
            for x in &unknown[d] {
                face[x.f] = if x.hi == usize::MAX {
                    self.model.density_at(x.p_out)
                } else {
                    0.5 * (rho[x.lo] + rho[x.hi])
                };
            }
            for x in &fixed[d] {
                face[x.f] = match (x.below, x.above) {
                    (Some(c), None) | (None, Some(c)) => rho[c],
                    (Some(lo), Some(hi)) => 0.5 * (rho[lo] + rho[hi]),
                    (None, None) => face[x.f],
                };
            }
        }
        for (pl, edge) in self.edge.iter_mut().enumerate() {
            por.average_over_edges(pl, rho, edge);
        }
    }
}

impl super::GasSolver {
    /// The density that weights the volume fluxes of continuity at face `f` of
    /// component `d`: 1 with a constant density (continuity of volume, whose equation
    /// is that of mass divided by the density), the face density for the ideal gas.
    #[inline]
    pub(super) fn flux_weight(&self, d: usize, f: usize) -> f64 {
        if self.density.compressible() {
            self.density.face[d][f]
        } else {
            1.0
        }
    }
}
