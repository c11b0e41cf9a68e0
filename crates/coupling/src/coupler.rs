//! The [`Coupler`]: porosity, gas state at the particles, forces and exchange.

use crate::error::{self, CouplingError};
use crate::stencil::{self, CHUNK, Stencils};
use crate::{
    CouplingReport, CouplingSettings, Exchange, Formulation, GasSolver, Grid, Interpolation,
    ParticleFluid, Particles, PolydisperseDrag, PorosityScheme,
};
use dem_contact::Par;
use rayon::prelude::*;

mod fluid;

use fluid::{FluidChunk, FluidInput};

/// The lower and upper face of a cell along each direction.
type CellFaces = [[usize; 2]; 3];

/// The coupling between a particle set and a gas grid.
#[derive(Debug, Clone)]
pub struct Coupler {
    grid: Grid,
    settings: CouplingSettings,
    /// Per cell, the faces its velocity is the mean of (grid only).
    cell_faces: Vec<CellFaces>,
}

impl Coupler {
    /// A coupler for `grid`. Refuses an `eps_min` outside (0, 1).
    pub fn try_new(grid: Grid, settings: CouplingSettings) -> Result<Self, CouplingError> {
        if !(settings.eps_min > 0.0 && settings.eps_min < 1.0) {
            return Err(CouplingError::Parameter {
                field: "eps_min",
                value: settings.eps_min,
                allowed: "(0, 1)",
            });
        }
        let cell_faces = (0..grid.cells())
            .map(|c| {
                let ijk = grid.ijk(c);
                std::array::from_fn(|d| {
                    let mut hi = ijk;
                    hi[d] += 1;
                    if d < grid.dims {
                        [
                            grid.face(d, ijk[0], ijk[1], ijk[2]),
                            grid.face(d, hi[0], hi[1], hi[2]),
                        ]
                    } else {
                        [0, 0]
                    }
                })
            })
            .collect();
        Ok(Self {
            grid,
            settings,
            cell_faces,
        })
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &CouplingSettings {
        &self.settings
    }

    /// The stencils of `p` for this coupler, rebuilt if they are not already; the
    /// report of the particles outside the grid. A rebuild runs as `par` says.
    fn refresh(
        &self,
        st: &mut Stencils,
        p: &Particles,
        par: Par,
    ) -> Result<CouplingReport, CouplingError> {
        error::particles(p)?;
        let s = &self.settings;
        st.refresh(&self.grid, s.porosity, s.interpolation, p, par);
        Ok(CouplingReport {
            outside: st.outside(),
        })
    }

    /// The deposition of every particle of the stencils onto the cells, in particle
    /// order (porosity, Sauter moments, exchange): `particle(i)` gives what particle
    /// `i` deposits, and `cell(c, weight, &it)` is called for its binning weights.
    #[inline(always)]
    fn bin<S>(
        &self,
        st: &Stencils,
        mut particle: impl FnMut(usize) -> S,
        mut cell: impl FnMut(usize, f64, &S),
    ) {
        match self.settings.porosity {
            PorosityScheme::CentreCount => {
                for (i, &c) in st.cell.iter().enumerate() {
                    let it = particle(i);
                    cell(c, 1.0, &it);
                }
            }
            PorosityScheme::CloudInCell => {
                for (i, e) in st.cic_each().enumerate() {
                    let it = particle(i);
                    stencil::each(e, |c, w| cell(c, w, &it));
                }
            }
        }
    }

    /// Porosity per cell from the particles (eq. 6 with the scheme's weights), floored
    /// at `eps_min`, into `eps` (one per gas cell). Builds fresh stencils; a time loop
    /// uses [`Coupler::porosity_with`].
    pub fn porosity(
        &self,
        p: &Particles,
        eps: &mut [f64],
    ) -> Result<CouplingReport, CouplingError> {
        self.porosity_with(&mut Stencils::new(), p, eps)
    }

    /// [`Coupler::porosity`] with the stencils `st` (rebuilt if not those of `p`).
    pub fn porosity_with(
        &self,
        st: &mut Stencils,
        p: &Particles,
        eps: &mut [f64],
    ) -> Result<CouplingReport, CouplingError> {
        self.porosity_par(st, p, eps, Par::Seq)
    }

    /// [`Coupler::porosity_with`] with a stencil rebuild run as `par` says; the
    /// deposition onto the cells stays serial in particle order (its sums would change
    /// with the order), so the result is the same bits for any `par`.
    pub fn porosity_par(
        &self,
        st: &mut Stencils,
        p: &Particles,
        eps: &mut [f64],
        par: Par,
    ) -> Result<CouplingReport, CouplingError> {
        error::length("eps", eps.len(), self.grid.cells())?;
        let report = self.refresh(st, p, par)?;
        let v_cell = self.grid.cell_volume();
        eps.iter_mut().for_each(|e| *e = 0.0);
        self.bin(
            st,
            |i| {
                let r = p.radius[i];
                4.0 / 3.0 * std::f64::consts::PI * r * r * r
            },
            |c, ww, &vp| eps[c] += ww * vp,
        );
        for e in eps.iter_mut() {
            *e = (1.0 - *e / v_cell).max(self.settings.eps_min);
        }
        Ok(report)
    }

    /// The Sauter mean diameter `d_32 = Σ w_ic d_i³ / Σ w_ic d_i²` (m) of every gas cell
    /// into `d32` (one per cell), with the porosity's weights `w_ic` (the scheme's), 0
    /// in a cell no particle deposits into. Builds fresh stencils; a time loop uses
    /// [`Coupler::sauter_diameter_with`].
    pub fn sauter_diameter(
        &self,
        p: &Particles,
        d32: &mut [f64],
    ) -> Result<CouplingReport, CouplingError> {
        self.sauter_diameter_with(&mut Stencils::new(), p, d32)
    }

    /// [`Coupler::sauter_diameter`] with the stencils `st` (rebuilt if not those of
    /// `p`); the moments are deposited once per set of positions and radii and shared
    /// with the drag of [`PolydisperseDrag::SauterMean`].
    pub fn sauter_diameter_with(
        &self,
        st: &mut Stencils,
        p: &Particles,
        d32: &mut [f64],
    ) -> Result<CouplingReport, CouplingError> {
        error::length("d32", d32.len(), self.grid.cells())?;
        let report = self.refresh(st, p, Par::Seq)?;
        self.deposit_sizes(st, p);
        let sizes = &st.sizes;
        for (c, d) in d32.iter_mut().enumerate() {
            let m2 = sizes.m2[c];
            *d = if m2 > 0.0 { sizes.m3[c] / m2 } else { 0.0 };
        }
        Ok(report)
    }

    /// Whether the drag of `p` takes the cells' Sauter mean: the setting asks for it,
    /// the model uses it, and the radii are not all equal (decided again only when
    /// they change).
    fn mean_diameter_needed(&self, st: &mut Stencils, p: &Particles) -> bool {
        self.settings.polydisperse_drag == PolydisperseDrag::SauterMean
            && self.settings.drag.uses_mean_diameter()
            && !st.sizes.uniform(&p.radius)
    }

    /// Deposits the cells' moments `Σ w d²`, `Σ w d³` of `p` into `st` with the
    /// porosity's weights, unless those of these positions and radii are there. Serial
    /// in particle order, as the porosity.
    fn deposit_sizes(&self, st: &mut Stencils, p: &Particles) {
        st.sizes.uniform(&p.radius);
        if st.sizes.deposited {
            return;
        }
        let n = self.grid.cells();
        let mut m2 = std::mem::take(&mut st.sizes.m2);
        let mut m3 = std::mem::take(&mut st.sizes.m3);
        m2.clear();
        m2.resize(n, 0.0);
        m3.clear();
        m3.resize(n, 0.0);
        self.bin(
            st,
            |i| {
                let d = 2.0 * p.radius[i];
                (d * d, d * d * d)
            },
            |c, w, &(d2, d3)| {
                m2[c] += w * d2;
                m3[c] += w * d3;
            },
        );
        st.sizes.m2 = m2;
        st.sizes.m3 = m3;
        st.sizes.deposited = true;
    }

    /// The Sauter mean diameter at particle `i` (m), read as its porosity is: the
    /// moments of its cell, or their interpolation with its cell weights. The particle
    /// deposits into every cell it reads with a positive weight, so the denominator is
    /// positive.
    #[inline]
    fn mean_diameter_of(&self, st: &Stencils, i: usize) -> f64 {
        let (m2, m3) = (&st.sizes.m2, &st.sizes.m3);
        match self.settings.interpolation {
            Interpolation::Cell => {
                let c = st.cell[i];
                m3[c] / m2[c]
            }
            Interpolation::Linear => {
                let (mut cube, mut square) = (0.0, 0.0);
                stencil::each(st.cic(i), |c, w| {
                    cube += w * m3[c];
                    square += w * m2[c];
                });
                cube / square
            }
        }
    }

    /// Gas velocity of cell `c` from the face velocities `seen` (one array per
    /// component, [`GasSolver::velocity_inside`]): the mean of its two faces'.
    #[inline(always)]
    fn cell_velocity<V: AsRef<[f64]>>(&self, seen: &[V; 3], c: usize) -> [f64; 3] {
        let faces = &self.cell_faces[c];
        let mut v = [0.0; 3];
        for d in 0..self.grid.dims {
            let u = seen[d].as_ref();
            v[d] = 0.5 * (u[faces[d][0]] + u[faces[d][1]]);
        }
        v
    }

    /// Gas velocity at `x` (m/s, interstitial) as a particle there sees it: the
    /// scheme's cell mean or bilinear interpolation of the face velocities, where an
    /// inlet face carries the speed on its cell's side, `u / eps_c`
    /// ([`GasSolver::velocity_inside`]), not its boundary value `u` at porosity 1.
    #[must_use]
    pub fn gas_velocity(&self, gas: &GasSolver, x: [f64; 3]) -> [f64; 3] {
        let g = &self.grid;
        let mut seen: [Vec<f64>; 3] = Default::default();
        fill_seen(gas, &mut seen);
        match self.settings.interpolation {
            Interpolation::Cell => self.cell_velocity(&seen, g.locate(x)),
            Interpolation::Linear => {
                let mut u = [0.0; 3];
                for d in 0..g.dims {
                    let vel = &seen[d];
                    stencil::face_weights(g, d, x, |f, ww| u[d] += ww * vel[f]);
                }
                u
            }
        }
    }

    /// Gas velocity at particle `i` of the stencils, as [`Coupler::gas_velocity`],
    /// from the face velocities the stencils hold (`st.seen`).
    #[inline]
    fn gas_velocity_of(&self, st: &Stencils, i: usize) -> [f64; 3] {
        match self.settings.interpolation {
            Interpolation::Cell => self.cell_velocity(&st.seen, st.cell[i]),
            Interpolation::Linear => {
                let mut u = [0.0; 3];
                for d in 0..self.grid.dims {
                    u[d] = st.face_velocity(&self.grid, i, d, &st.seen[d]);
                }
                u
            }
        }
    }

    /// Porosity at `x`, from the cell values `eps`.
    #[must_use]
    pub fn porosity_at(&self, eps: &[f64], x: [f64; 3]) -> f64 {
        let g = &self.grid;
        match self.settings.interpolation {
            Interpolation::Cell => eps[g.locate(x)],
            Interpolation::Linear => {
                let mut w = [(0usize, 0.0); 8];
                let mut m = 0;
                stencil::cell_weights(g, x, |c, ww| {
                    w[m] = (c, ww);
                    m += 1;
                });
                w[..m].iter().map(|&(c, ww)| ww * eps[c]).sum()
            }
        }
    }

    /// Porosity at particle `i` of the stencils, as [`Coupler::porosity_at`].
    #[inline]
    fn porosity_of(&self, st: &Stencils, eps: &[f64], i: usize) -> f64 {
        match self.settings.interpolation {
            Interpolation::Cell => eps[st.cell[i]],
            Interpolation::Linear => weighted_sum(st.cic(i), eps),
        }
    }

    /// `K_i`, the gas velocity and the porosity at every particle (eq. 8's
    /// coefficient), for the gas density of the particle's cell
    /// ([`GasSolver::density`]) and the gas viscosity `mu`, from the cell porosity
    /// `eps` (one per gas cell); `out` is resized to the particles. A correlation takes
    /// the particle's own diameter `2 r_i` as `d_p` (its `Re_p` and `beta`), unless the
    /// settings ask for [`PolydisperseDrag::SauterMean`], the model
    /// [`DragModel::uses_mean_diameter`](crate::DragModel::uses_mean_diameter) and the
    /// radii differ: then `K_i = V_i (beta/eps_p)(<d>) g(d_i/<d>)` with `<d>` the
    /// Sauter mean at the particle and `g` the
    /// [`Formulation::polydisperse_factor`]. In the
    /// pressure-gradient formulation `K_i` uses `eps_g beta`. Builds fresh stencils; a
    /// time loop uses [`Coupler::particle_fluid_with`].
    pub fn particle_fluid(
        &self,
        gas: &GasSolver,
        eps: &[f64],
        p: &Particles,
        out: &mut ParticleFluid,
    ) -> Result<CouplingReport, CouplingError> {
        self.particle_fluid_with(&mut Stencils::new(), gas, eps, p, out)
    }

    /// [`Coupler::particle_fluid`] with the stencils `st` (rebuilt if not those of `p`).
    pub fn particle_fluid_with(
        &self,
        st: &mut Stencils,
        gas: &GasSolver,
        eps: &[f64],
        p: &Particles,
        out: &mut ParticleFluid,
    ) -> Result<CouplingReport, CouplingError> {
        self.particle_fluid_par(st, gas, eps, p, out, Par::Seq)
    }

    /// [`Coupler::particle_fluid_with`] with the per-particle work (and a stencil
    /// rebuild) run as `par` says: in fixed chunks of particles, each particle's
    /// results its own, so the same bits for any `par` and thread count.
    pub fn particle_fluid_par(
        &self,
        st: &mut Stencils,
        gas: &GasSolver,
        eps: &[f64],
        p: &Particles,
        out: &mut ParticleFluid,
        par: Par,
    ) -> Result<CouplingReport, CouplingError> {
        error::same_grid(gas.grid(), &self.grid)?;
        error::length("eps", eps.len(), self.grid.cells())?;
        let report = self.refresh(st, p, par)?;
        fill_seen(gas, &mut st.seen);
        let mean = self.mean_diameter_needed(st, p);
        if mean {
            self.deposit_sizes(st, p);
        }
        let n = p.len();
        out.k.resize(n, 0.0);
        out.u_g.resize(n, [0.0; 3]);
        out.eps.resize(n, 1.0);
        // The porosity at the particles: that of the last call if it read the same cell
        // porosity at these positions (the call after the gas step), else read now.
        let kept = st.eps_at.kept(eps, n);
        let mut eps_at = std::mem::take(&mut st.eps_at.at);
        let input = FluidInput {
            st,
            gas,
            eps,
            p,
            mean,
            kept,
        };
        match par {
            Par::Seq => self.particle_fluid_chunk(
                &input,
                FluidChunk {
                    start: 0,
                    k: &mut out.k,
                    u_g: &mut out.u_g,
                    e: &mut out.eps,
                    eps_at: &mut eps_at,
                },
            ),
            Par::Rayon => out
                .k
                .par_chunks_mut(CHUNK)
                .zip(out.u_g.par_chunks_mut(CHUNK))
                .zip(out.eps.par_chunks_mut(CHUNK))
                .zip(eps_at.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(c, (((k, u_g), e), eps_at))| {
                    let chunk = FluidChunk {
                        start: c * CHUNK,
                        k,
                        u_g,
                        e,
                        eps_at,
                    };
                    self.particle_fluid_chunk(&input, chunk);
                }),
        }
        st.eps_at.at = eps_at;
        Ok(report)
    }

    /// The fluid force on each particle into `f` (one per particle), eq. 8 (plus
    /// `−V_i ∇p` in the pressure-gradient formulation): `f_i = K_i (u_g − v_i)` (N).
    /// Builds fresh stencils; a time loop uses [`Coupler::forces_with`].
    pub fn forces(
        &self,
        gas: &GasSolver,
        pf: &ParticleFluid,
        p: &Particles,
        f: &mut [[f64; 3]],
    ) -> Result<CouplingReport, CouplingError> {
        self.forces_with(&mut Stencils::new(), gas, pf, p, f)
    }

    /// [`Coupler::forces`] with the stencils `st` (rebuilt if not those of `p`).
    pub fn forces_with(
        &self,
        st: &mut Stencils,
        gas: &GasSolver,
        pf: &ParticleFluid,
        p: &Particles,
        f: &mut [[f64; 3]],
    ) -> Result<CouplingReport, CouplingError> {
        self.forces_par(st, gas, pf, p, f, Par::Seq)
    }

    /// [`Coupler::forces_with`] with the per-particle work (and a stencil rebuild) run
    /// as `par` says: in fixed chunks of particles, the same bits for any `par`.
    pub fn forces_par(
        &self,
        st: &mut Stencils,
        gas: &GasSolver,
        pf: &ParticleFluid,
        p: &Particles,
        f: &mut [[f64; 3]],
        par: Par,
    ) -> Result<CouplingReport, CouplingError> {
        error::same_grid(gas.grid(), &self.grid)?;
        let report = self.refresh(st, p, par)?;
        error::particle_fluid(pf, p)?;
        error::length("forces", f.len(), p.len())?;
        let st = &*st;
        match par {
            Par::Seq => self.forces_chunk(st, gas, pf, p, 0, f),
            Par::Rayon => f
                .par_chunks_mut(CHUNK)
                .enumerate()
                .for_each(|(c, f)| self.forces_chunk(st, gas, pf, p, c * CHUNK, f)),
        }
        Ok(report)
    }

    /// The fluid forces on the particles from `start` on, one per entry of `f`.
    fn forces_chunk(
        &self,
        st: &Stencils,
        gas: &GasSolver,
        pf: &ParticleFluid,
        p: &Particles,
        start: usize,
        f: &mut [[f64; 3]],
    ) {
        let pressure_gradient = self.settings.formulation == Formulation::PressureGradient;
        for (j, f) in f.iter_mut().enumerate() {
            let i = start + j;
            for d in 0..3 {
                f[d] = pf.k[i] * (pf.u_g[i][d] - p.vel[i][d]);
            }
            if pressure_gradient {
                let gp = self.pressure_gradient_in(gas, st.cell[i]);
                let vp = 4.0 / 3.0 * std::f64::consts::PI * p.radius[i].powi(3);
                for d in 0..3 {
                    f[d] -= vp * gp[d];
                }
            }
        }
    }

    /// Pressure gradient at `x` from the cell pressures (central differences of the
    /// cell holding `x`, one-sided at walls), Pa/m.
    #[must_use]
    pub fn pressure_gradient(&self, gas: &GasSolver, x: [f64; 3]) -> [f64; 3] {
        self.pressure_gradient_in(gas, self.grid.locate(x))
    }

    /// Pressure gradient in cell `c` (Pa/m), as [`Coupler::pressure_gradient`].
    fn pressure_gradient_in(&self, gas: &GasSolver, c: usize) -> [f64; 3] {
        let g = &self.grid;
        let ijk = g.ijk(c);
        let p = gas.pressure();
        let mut gp = [0.0; 3];
        for d in 0..g.dims {
            let mut lo = ijk;
            let mut hi = ijk;
            if ijk[d] > 0 {
                lo[d] -= 1;
            }
            if ijk[d] + 1 < g.n[d] {
                hi[d] += 1;
            }
            let span = (hi[d] - lo[d]) as f64 * g.h[d];
            if span > 0.0 {
                gp[d] = (p[g.cell(hi[0], hi[1], hi[2])] - p[g.cell(lo[0], lo[1], lo[2])]) / span;
            }
        }
        gp
    }

    /// The momentum exchange per cell (eq. 7), as the gas solver takes it, into `ex`
    /// (resized to the gas cells):
    /// `S_p = Σ_i w_ic K_i (u_g,i − v_i) / V_cell`, `A = Σ_i w_ic K_i / V_cell` and
    /// `b = A u_c − S_p` with `u_c` the gas cell velocity now, so that the sink equals
    /// eq. 7 at the current gas velocity while `A` makes it implicit. Builds fresh
    /// stencils; a time loop uses [`Coupler::exchange_with`].
    pub fn exchange(
        &self,
        gas: &GasSolver,
        pf: &ParticleFluid,
        p: &Particles,
        ex: &mut Exchange,
    ) -> Result<CouplingReport, CouplingError> {
        self.exchange_with(&mut Stencils::new(), gas, pf, p, ex)
    }

    /// [`Coupler::exchange`] with the stencils `st` (rebuilt if not those of `p`).
    pub fn exchange_with(
        &self,
        st: &mut Stencils,
        gas: &GasSolver,
        pf: &ParticleFluid,
        p: &Particles,
        ex: &mut Exchange,
    ) -> Result<CouplingReport, CouplingError> {
        self.exchange_par(st, gas, pf, p, ex, Par::Seq)
    }

    /// [`Coupler::exchange_with`] with a stencil rebuild run as `par` says; the
    /// deposition onto the cells stays serial in particle order, so the same bits for
    /// any `par`.
    pub fn exchange_par(
        &self,
        st: &mut Stencils,
        gas: &GasSolver,
        pf: &ParticleFluid,
        p: &Particles,
        ex: &mut Exchange,
        par: Par,
    ) -> Result<CouplingReport, CouplingError> {
        error::same_grid(gas.grid(), &self.grid)?;
        let report = self.refresh(st, p, par)?;
        error::particle_fluid(pf, p)?;
        let v_cell = self.grid.cell_volume();
        let n = self.grid.cells();
        ex.implicit.clear();
        ex.implicit.resize(n, 0.0);
        ex.explicit.clear();
        ex.explicit.resize(n, [0.0; 3]);
        // Both of the cells' length, so that one bounds check serves both.
        let (implicit, explicit) = (&mut ex.implicit[..n], &mut ex.explicit[..n]);
        self.bin(
            st,
            |i| {
                let slip: [f64; 3] = std::array::from_fn(|d| pf.u_g[i][d] - p.vel[i][d]);
                (pf.k[i], slip)
            },
            |c, ww, &(k, slip)| {
                let kw = ww * k / v_cell;
                implicit[c] += kw;
                for d in 0..3 {
                    // Accumulate S_p here; converted to b below.
                    explicit[c][d] += kw * slip[d];
                }
            },
        );
        // The gas's own cell velocity: the split `A u_c - b` must give back the
        // particles' sum at the gas's state (see `total_exchange`).
        // `GasSolver::cell_velocity`, the mean of the cell's two faces, from the faces
        // kept per cell.
        let u: [&[f64]; 3] = std::array::from_fn(|d| gas.velocity(d));
        for c in 0..n {
            let uc = self.cell_velocity(&u, c);
            for d in 0..3 {
                ex.explicit[c][d] = ex.implicit[c] * uc[d] - ex.explicit[c][d];
            }
        }
        Ok(report)
    }
}

/// `Σ w v[c]` over the entries `(c, w)` of a stencil (`Iterator::sum`, in their order),
/// written out for four entries.
#[inline(always)]
fn weighted_sum(e: &[(usize, f64)], v: &[f64]) -> f64 {
    match <&[(usize, f64); 4]>::try_from(e) {
        Ok(e) => e.iter().map(|&(c, w)| w * v[c]).sum(),
        Err(_) => e.iter().map(|&(c, w)| w * v[c]).sum(),
    }
}

/// The face velocities the particles see, per component, into `seen`.
fn fill_seen(gas: &GasSolver, seen: &mut [Vec<f64>; 3]) {
    for (d, s) in seen.iter_mut().enumerate() {
        gas.velocity_inside(d, s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DragModel;
    use fv_gas::{Boundaries, GasSettings, Top};

    /// A monodisperse bed under the cell-mean drag deposits nothing; a polydisperse one
    /// deposits once per set of positions, however many calls read it.
    #[test]
    fn sizes_are_deposited_only_for_a_polydisperse_bed() {
        let grid = Grid::planar(8, 8, 0.08, 0.08, 0.004).unwrap();
        let bc = Boundaries {
            inlets: vec![],
            top: Top::Outlet { pressure: 0.0 },
        };
        let gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
        let settings = CouplingSettings {
            drag: DragModel::Beetstra,
            polydisperse_drag: PolydisperseDrag::SauterMean,
            ..Default::default()
        };
        let c = Coupler::try_new(grid, settings).unwrap();
        let mut p = Particles::default();
        for k in 0..20 {
            let x = 0.004 + 0.0035 * k as f64;
            p.push([x, x, 0.002], 0.001, 2500.0).unwrap();
        }
        let (mut eps, mut pf) = (vec![0.0; grid.cells()], ParticleFluid::default());
        let mut st = Stencils::new();
        c.porosity_with(&mut st, &p, &mut eps).unwrap();
        c.particle_fluid_with(&mut st, &gas, &eps, &p, &mut pf)
            .unwrap();
        assert!(!st.sizes.deposited && st.sizes.m2.is_empty());
        p.radius[3] = 0.0015;
        c.particle_fluid_with(&mut st, &gas, &eps, &p, &mut pf)
            .unwrap();
        assert!(st.sizes.deposited);
        let m2 = st.sizes.m2.as_ptr();
        st.sizes.m2[0] = f64::NAN;
        c.particle_fluid_with(&mut st, &gas, &eps, &p, &mut pf)
            .unwrap();
        assert!(
            st.sizes.m2[0].is_nan() && st.sizes.m2.as_ptr() == m2,
            "not deposited again"
        );
        p.pos[0][0] += 1e-4;
        c.particle_fluid_with(&mut st, &gas, &eps, &p, &mut pf)
            .unwrap();
        assert!(
            !st.sizes.m2[0].is_nan(),
            "moved particles are deposited again"
        );
    }
}
