//! Every drag model gives each particle the coefficient its correlation gives for the
//! state the particle sees: `K_i` of [`Coupler::particle_fluid`] equals, bit for bit,
//! [`Formulation::from_seed`] of [`DragCorrelation::force_coefficient`] of the
//! settings' [`DragModel`] at the particle's porosity, slip, diameter and cell gas
//! density, on a planar and a 3D grid, with both interpolations.

mod support;

use coupling::{
    Coupler, CouplingSettings, DragModel, Formulation, Interpolation, ParticleFluid,
    PolydisperseDrag,
};
use dem_contact::Particles;
use drag_correlations::{DragCorrelation, DragState};
use fv_gas::{GasSolver, Grid};

/// The gas after a few steps from a jet inlet, so that the face velocities differ.
fn developed_gas(grid: Grid) -> GasSolver {
    let size = grid.size();
    support::developed_gas(grid, (0.3 * size[0], 0.6 * size[0]), 5)
}

/// Particles over the grid, dense at the bottom and dilute above (both branches of
/// the switching models).
fn scattered(grid: Grid, n: usize) -> Particles {
    let mut next = support::uniform(3u64);
    let size = grid.size();
    let mut p = Particles::default();
    for k in 0..n {
        let height = if k % 2 == 0 { 0.2 } else { 1.0 };
        let x = [
            size[0] * next(),
            size[1] * height * next(),
            size[2] * next(),
        ];
        p.push(x, 0.001, 2700.0).unwrap();
    }
    for v in &mut p.vel {
        *v = [next() - 0.5, next() - 0.5, 0.0];
    }
    p
}

#[test]
fn each_model_gives_the_coefficient_of_its_correlation() {
    let planar = Grid::planar(10, 20, 0.05, 0.1, 0.004).unwrap();
    let spatial = Grid::spatial([5, 8, 4], [0.025, 0.04, 0.02]).unwrap();
    for grid in [planar, spatial] {
        let gas = developed_gas(grid);
        let p = scattered(grid, 1500);
        let mu = gas.settings().mu;
        for drag in DragModel::ALL {
            for interpolation in [Interpolation::Cell, Interpolation::Linear] {
                for formulation in [Formulation::Seed, Formulation::PressureGradient] {
                    let settings = CouplingSettings {
                        drag,
                        interpolation,
                        formulation,
                        polydisperse_drag: PolydisperseDrag::OwnDiameter,
                        ..Default::default()
                    };
                    let c = Coupler::try_new(grid, settings).unwrap();
                    let mut eps = vec![0.0; grid.cells()];
                    c.porosity(&p, &mut eps).unwrap();
                    let mut pf = ParticleFluid::default();
                    c.particle_fluid(&gas, &eps, &p, &mut pf).unwrap();
                    let mut branches = [false; 2];
                    for i in 0..p.len() {
                        let (ug, v) = (pf.u_g[i], p.vel[i]);
                        let slip = ((ug[0] - v[0]).powi(2)
                            + (ug[1] - v[1]).powi(2)
                            + (ug[2] - v[2]).powi(2))
                        .sqrt();
                        let s = DragState {
                            eps_g: pf.eps[i],
                            slip,
                            d_p: 2.0 * p.radius[i],
                            rho_g: gas.density()[grid.locate(p.pos[i])],
                            mu_g: mu,
                        };
                        let k = formulation.from_seed(drag.force_coefficient(&s), s.eps_g);
                        assert_eq!(
                            pf.k[i].to_bits(),
                            k.to_bits(),
                            "{drag:?}/{interpolation:?}/{formulation:?}, dims {}, particle {i}",
                            grid.dims
                        );
                        branches[usize::from(s.eps_g >= 0.8)] = true;
                    }
                    assert_eq!(branches, [true; 2], "dense and dilute particles");
                }
            }
        }
    }
}
