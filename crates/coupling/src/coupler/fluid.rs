//! The particle fluid state ([`Coupler::particle_fluid_par`]) of a chunk of particles:
//! the gas velocity and porosity at each particle and its drag coefficient, with the
//! drag model chosen once per chunk.

use super::{Coupler, weighted_sum};
use crate::stencil::{PlaneLinear, Stencils};
use crate::{GasSolver, Interpolation, Particles};
use drag_correlations::{
    Beetstra, DiFelice, DragCorrelation, DragModel, DragState, Ehkl, Ergun, Gidaspow,
    GidaspowBlend, Tenneti, WenYu,
};

/// What the particle fluid state of a chunk of particles reads.
#[derive(Clone, Copy)]
pub(super) struct FluidInput<'a> {
    /// The stencils at the particles' positions, with the face velocities they see.
    pub(super) st: &'a Stencils,
    /// The gas (its density and viscosity).
    pub(super) gas: &'a GasSolver,
    /// The cell porosity.
    pub(super) eps: &'a [f64],
    /// The particles (velocities and radii).
    pub(super) p: &'a Particles,
    /// Whether the drag takes the cells' Sauter mean diameter.
    pub(super) mean: bool,
    /// Whether the porosity at the particles (`FluidChunk::eps_at`) is already read.
    pub(super) kept: bool,
}

/// The particle fluid state of the particles from `start` on, one per entry of `k`.
pub(super) struct FluidChunk<'a> {
    /// The index of the chunk's first particle.
    pub(super) start: usize,
    /// `K_i` (N s/m).
    pub(super) k: &'a mut [f64],
    /// The gas velocity at each particle (m/s).
    pub(super) u_g: &'a mut [[f64; 3]],
    /// The porosity at each particle, floored at `eps_min`.
    pub(super) e: &'a mut [f64],
    /// The porosity at each particle before the floor, read or to be read.
    pub(super) eps_at: &'a mut [f64],
}

impl Coupler {
    /// The particle fluid state of the particles of `out`: [`Coupler::fluid_chunk`]
    /// with the settings' drag model, chosen once per chunk.
    pub(super) fn particle_fluid_chunk(&self, input: &FluidInput<'_>, out: FluidChunk<'_>) {
        match self.settings.drag {
            DragModel::Gidaspow => self.fluid_chunk(Gidaspow, input, out),
            DragModel::GidaspowBlend => self.fluid_chunk(GidaspowBlend, input, out),
            DragModel::DiFelice => self.fluid_chunk(DiFelice, input, out),
            DragModel::Ehkl => self.fluid_chunk(Ehkl, input, out),
            DragModel::Ergun => self.fluid_chunk(Ergun, input, out),
            DragModel::WenYu => self.fluid_chunk(WenYu, input, out),
            DragModel::Beetstra => self.fluid_chunk(Beetstra, input, out),
            DragModel::Tenneti => self.fluid_chunk(Tenneti, input, out),
        }
    }

    /// The particle fluid state of the particles from `out.start` on, one per entry of
    /// `out.k`, with the drag correlation `drag` (the one
    /// [`DragModel`](crate::DragModel) dispatches to for the settings' model). A planar
    /// grid with linear interpolation reads each particle's stencils as one array.
    fn fluid_chunk<D: DragCorrelation>(
        &self,
        drag: D,
        input: &FluidInput<'_>,
        out: FluidChunk<'_>,
    ) {
        let (st, eps) = (input.st, input.eps);
        match st.plane_linear() {
            Some(plane) => {
                let (u, v) = (&st.seen[0][..], &st.seen[1][..]);
                self.fluid_loop(drag, input, out, |i, eps_at| {
                    let (e, m) = (&plane.slots[i], &plane.count[i]);
                    if let Some(eps_at) = eps_at {
                        *eps_at = weighted_sum(PlaneLinear::cic(e, m), eps);
                    }
                    [
                        plane.face_velocity(&self.grid, i, e, m, 0, u),
                        plane.face_velocity(&self.grid, i, e, m, 1, v),
                        0.0,
                    ]
                });
            }
            None if self.settings.interpolation == Interpolation::Cell => {
                self.fluid_loop(drag, input, out, |i, eps_at| {
                    let c = st.cell[i];
                    if let Some(eps_at) = eps_at {
                        *eps_at = eps[c];
                    }
                    self.cell_velocity(&st.seen, c)
                });
            }
            None => self.fluid_loop(drag, input, out, |i, eps_at| {
                if let Some(eps_at) = eps_at {
                    *eps_at = self.porosity_of(st, eps, i);
                }
                self.gas_velocity_of(st, i)
            }),
        }
    }

    /// The loop of [`Coupler::fluid_chunk`]: `read(i, eps_at)` gives the gas velocity
    /// at particle `i` and, if `eps_at` is `Some` (the porosity at the particles is not
    /// kept), writes the porosity there into it.
    #[inline(always)]
    fn fluid_loop<D: DragCorrelation>(
        &self,
        drag: D,
        input: &FluidInput<'_>,
        out: FluidChunk<'_>,
        mut read: impl FnMut(usize, Option<&mut f64>) -> [f64; 3],
    ) {
        let FluidInput {
            st,
            gas,
            p,
            mean,
            kept,
            ..
        } = *input;
        let FluidChunk {
            start,
            k,
            u_g,
            e,
            eps_at,
        } = out;
        let (density, mu) = (gas.density(), gas.settings().mu);
        let (formulation, eps_min) = (self.settings.formulation, self.settings.eps_min);
        let n = k.len();
        let (u_g, e, eps_at) = (&mut u_g[..n], &mut e[..n], &mut eps_at[..n]);
        let (cell, vel, radius) = (
            &st.cell[start..start + n],
            &p.vel[start..start + n],
            &p.radius[start..start + n],
        );
        for j in 0..n {
            let i = start + j;
            // The gas density of the particle's cell (the same everywhere when it is
            // constant).
            let rho = density[cell[j]];
            let ug = read(i, (!kept).then_some(&mut eps_at[j]));
            let eps_g = eps_at[j].clamp(eps_min, 1.0);
            let v = vel[j];
            let slip =
                ((ug[0] - v[0]).powi(2) + (ug[1] - v[1]).powi(2) + (ug[2] - v[2]).powi(2)).sqrt();
            let d_i = 2.0 * radius[j];
            let s = DragState {
                eps_g,
                slip,
                d_p: d_i,
                rho_g: rho,
                mu_g: mu,
            };
            let kd = if mean {
                let d_mean = self.mean_diameter_of(st, i);
                let at_mean = DragState { d_p: d_mean, ..s };
                s.particle_volume()
                    * drag.beta_per_solid_fraction(&at_mean)
                    * formulation.polydisperse_factor(d_i / d_mean, eps_g)
            } else {
                drag.force_coefficient(&s)
            };
            k[j] = formulation.from_seed(kd, eps_g);
            u_g[j] = ug;
            e[j] = eps_g;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{
        Coupler, CouplingSettings, Grid, Interpolation, ParticleFluid, Particles, Stencils,
    };
    use fv_gas::{Boundaries, GasSettings, GasSolver, Top};

    fn bits(pf: &ParticleFluid) -> Vec<u64> {
        let u = pf.u_g.iter().flatten();
        pf.k.iter()
            .chain(u)
            .chain(&pf.eps)
            .map(|x| x.to_bits())
            .collect()
    }

    /// A second call at the same positions reads the porosity at the particles again
    /// when the cell porosity changed, and gives the bits of fresh stencils either way.
    #[test]
    fn the_kept_porosity_at_the_particles_follows_the_cell_porosity() {
        let grid = Grid::planar(8, 8, 0.08, 0.08, 0.004).unwrap();
        let bc = Boundaries {
            inlets: vec![],
            top: Top::Outlet { pressure: 0.0 },
        };
        let gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
        let mut p = Particles::default();
        for k in 0..30 {
            let x = 0.002 + 0.0025 * k as f64;
            p.push([x, 0.08 - x, 0.002], 0.001, 2500.0).unwrap();
        }
        for interpolation in [Interpolation::Cell, Interpolation::Linear] {
            let settings = CouplingSettings {
                interpolation,
                ..Default::default()
            };
            let c = Coupler::try_new(grid, settings).unwrap();
            let mut eps = vec![0.0; grid.cells()];
            let mut st = Stencils::new();
            c.porosity_with(&mut st, &p, &mut eps).unwrap();
            let mut kept = ParticleFluid::default();
            let mut fresh = ParticleFluid::default();
            for change in [false, true, false] {
                if change {
                    eps.iter_mut()
                        .enumerate()
                        .for_each(|(i, e)| *e *= 0.9 + 0.01 * i as f64);
                }
                c.particle_fluid_with(&mut st, &gas, &eps, &p, &mut kept)
                    .unwrap();
                c.particle_fluid(&gas, &eps, &p, &mut fresh).unwrap();
                assert_eq!(
                    bits(&kept),
                    bits(&fresh),
                    "{interpolation:?}, changed {change}"
                );
            }
        }
    }
}
