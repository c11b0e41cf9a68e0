//! Errors of the coupling and the argument checks behind them.

use crate::ParticleFluid;
use dem_contact::Particles;
use fv_gas::Grid;

/// Errors of the coupling.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CouplingError {
    /// A parameter out of range.
    #[error("{field} = {value} is out of range; allowed: {allowed}")]
    Parameter {
        /// The parameter.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A slice or list of the wrong length.
    #[error("{field} has length {len}; expected {expected}")]
    Length {
        /// The argument (or its field).
        field: &'static str,
        /// Its length.
        len: usize,
        /// The length expected: the number of particles or of gas cells.
        expected: usize,
    },
    /// A gas solver on another grid than the coupler's.
    #[error("the gas solver's grid ({gas:?}) is not the coupler's ({coupler:?})")]
    Grid {
        /// The gas solver's grid.
        gas: Box<Grid>,
        /// The coupler's grid.
        coupler: Box<Grid>,
    },
}

/// `Ok` if `len == expected`, else a [`CouplingError::Length`] naming `field`.
pub(crate) fn length(
    field: &'static str,
    len: usize,
    expected: usize,
) -> Result<(), CouplingError> {
    if len == expected {
        Ok(())
    } else {
        Err(CouplingError::Length {
            field,
            len,
            expected,
        })
    }
}

/// The per-particle lists of `p` all as long as its positions.
pub(crate) fn particles(p: &Particles) -> Result<(), CouplingError> {
    let n = p.pos.len();
    length("particles.vel", p.vel.len(), n)?;
    length("particles.radius", p.radius.len(), n)
}

/// The lists of `pf` one per particle of `p`.
pub(crate) fn particle_fluid(pf: &ParticleFluid, p: &Particles) -> Result<(), CouplingError> {
    let n = p.pos.len();
    length("particle_fluid.k", pf.k.len(), n)?;
    length("particle_fluid.u_g", pf.u_g.len(), n)?;
    length("particle_fluid.eps", pf.eps.len(), n)
}

/// The gas solver on the coupler's grid.
pub(crate) fn same_grid(gas: &Grid, coupler: &Grid) -> Result<(), CouplingError> {
    if gas == coupler {
        Ok(())
    } else {
        Err(CouplingError::Grid {
            gas: Box::new(*gas),
            coupler: Box::new(*coupler),
        })
    }
}
