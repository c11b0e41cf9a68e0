//! Misuse refused: slices of the wrong length name the argument, its length and the
//! length expected; particles outside the gas grid are counted.

use coupling::{
    Coupler, CouplingError, CouplingReport, CouplingSettings, Exchange, Interpolation,
    ParticleFluid, PorosityScheme, Stencils, total_exchange,
};
use dem_contact::Particles;
use fv_gas::{Boundaries, GasSettings, GasSolver, Grid, Inlet, Top};

fn grid() -> Grid {
    Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap()
}

fn gas(grid: Grid) -> GasSolver {
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.0, 0.15, 0.5)],
        top: Top::Outlet { pressure: 0.0 },
    };
    GasSolver::try_new(grid, GasSettings::air(), bc).unwrap()
}

/// Three particles inside the grid.
fn three() -> Particles {
    let mut p = Particles::default();
    for x in [[0.02, 0.1, 0.002], [0.07, 0.3, 0.002], [0.12, 0.5, 0.002]] {
        p.push(x, 0.002, 2700.0).unwrap();
    }
    p
}

fn length(field: &'static str, len: usize, expected: usize) -> CouplingError {
    CouplingError::Length {
        field,
        len,
        expected,
    }
}

#[test]
fn porosity_refuses_an_eps_slice_not_one_per_cell() {
    let c = Coupler::try_new(grid(), CouplingSettings::default()).unwrap();
    let mut eps = vec![0.0; 10];
    assert_eq!(c.porosity(&three(), &mut eps), Err(length("eps", 10, 675)));
}

#[test]
fn particle_fluid_refuses_an_eps_slice_not_one_per_cell() {
    let grid = grid();
    let c = Coupler::try_new(grid, CouplingSettings::default()).unwrap();
    let mut pf = ParticleFluid::default();
    assert_eq!(
        c.particle_fluid(&gas(grid), &[1.0; 676], &three(), &mut pf),
        Err(length("eps", 676, 675))
    );
}

#[test]
fn forces_refuse_a_force_slice_not_one_per_particle() {
    let grid = grid();
    let (c, g, p) = (
        Coupler::try_new(grid, CouplingSettings::default()).unwrap(),
        gas(grid),
        three(),
    );
    let mut pf = ParticleFluid::default();
    c.particle_fluid(&g, &vec![1.0; 675], &p, &mut pf).unwrap();
    let mut f = vec![[0.0; 3]; 2];
    assert_eq!(c.forces(&g, &pf, &p, &mut f), Err(length("forces", 2, 3)));
}

#[test]
fn forces_and_exchange_refuse_a_particle_fluid_state_of_other_particles() {
    let grid = grid();
    let (c, g, p) = (
        Coupler::try_new(grid, CouplingSettings::default()).unwrap(),
        gas(grid),
        three(),
    );
    let mut pf = ParticleFluid::default();
    c.particle_fluid(&g, &vec![1.0; 675], &p, &mut pf).unwrap();
    pf.u_g.pop();
    let mut f = vec![[0.0; 3]; 3];
    assert_eq!(
        c.forces(&g, &pf, &p, &mut f),
        Err(length("particle_fluid.u_g", 2, 3))
    );
    let mut ex = Exchange::none(675);
    assert_eq!(
        c.exchange(&g, &pf, &p, &mut ex),
        Err(length("particle_fluid.u_g", 2, 3))
    );
}

#[test]
fn particles_with_lists_of_different_lengths_are_refused() {
    let c = Coupler::try_new(grid(), CouplingSettings::default()).unwrap();
    let mut p = three();
    p.radius.push(0.002);
    let mut eps = vec![0.0; 675];
    assert_eq!(
        c.porosity(&p, &mut eps),
        Err(length("particles.radius", 4, 3))
    );
}

#[test]
fn total_exchange_refuses_an_exchange_of_other_cells() {
    let grid = grid();
    assert_eq!(
        total_exchange(&grid, &gas(grid), &Exchange::none(674)),
        Err(length("exchange.implicit", 674, 675))
    );
}

#[test]
fn a_gas_solver_on_another_grid_is_refused() {
    let grid = grid();
    let other = Grid::planar(15, 44, 0.15, 0.88, 0.004).unwrap();
    let c = Coupler::try_new(grid, CouplingSettings::default()).unwrap();
    let mut pf = ParticleFluid::default();
    let r = c.particle_fluid(&gas(other), &vec![1.0; 675], &three(), &mut pf);
    assert!(
        matches!(r, Err(CouplingError::Grid { ref gas, ref coupler }) if **gas == other && **coupler == grid),
        "{r:?}"
    );
}

#[test]
fn particles_outside_the_grid_are_counted() {
    let grid = grid();
    let g = gas(grid);
    let mut p = three();
    // Below the floor, beyond the right wall, above the top, and a NaN.
    for x in [
        [0.05, -0.001, 0.002],
        [0.151, 0.2, 0.002],
        [0.05, 0.95, 0.002],
        [0.05, 0.2, 0.002],
    ] {
        p.push(x, 0.002, 2700.0).unwrap();
    }
    // `push` refuses a NaN position; a diverged step can still produce one.
    p.pos[6][0] = f64::NAN;
    let expected = Ok(CouplingReport { outside: 4 });
    for porosity in [PorosityScheme::CentreCount, PorosityScheme::CloudInCell] {
        for interpolation in [Interpolation::Cell, Interpolation::Linear] {
            let settings = CouplingSettings {
                porosity,
                interpolation,
                ..Default::default()
            };
            let c = Coupler::try_new(grid, settings).unwrap();
            let mut st = Stencils::new();
            let mut eps = vec![0.0; 675];
            assert_eq!(c.porosity_with(&mut st, &p, &mut eps), expected);
            assert_eq!(st.outside(), 4);
            let mut pf = ParticleFluid::default();
            assert_eq!(
                c.particle_fluid_with(&mut st, &g, &eps, &p, &mut pf),
                expected
            );
            let mut ex = Exchange::none(675);
            assert_eq!(c.exchange_with(&mut st, &g, &pf, &p, &mut ex), expected);
            let mut f = vec![[0.0; 3]; p.len()];
            assert_eq!(c.forces_with(&mut st, &g, &pf, &p, &mut f), expected);
        }
    }
    let c = Coupler::try_new(grid, CouplingSettings::default()).unwrap();
    let mut eps = vec![0.0; 675];
    assert_eq!(
        c.porosity(&three(), &mut eps),
        Ok(CouplingReport { outside: 0 })
    );
}

#[test]
fn stencils_follow_the_particles_when_they_move() {
    let grid = grid();
    let c = Coupler::try_new(grid, CouplingSettings::default()).unwrap();
    let mut p = three();
    let mut st = Stencils::new();
    let mut cached = vec![0.0; 675];
    c.porosity_with(&mut st, &p, &mut cached).unwrap();
    let before = cached.clone();
    p.pos[1] = [0.09, 0.61, 0.002];
    c.porosity_with(&mut st, &p, &mut cached).unwrap();
    let mut fresh = vec![0.0; 675];
    c.porosity(&p, &mut fresh).unwrap();
    assert_ne!(before, fresh);
    assert_eq!(cached, fresh);
    // The same stencils with a coupler of another scheme.
    let centre = CouplingSettings {
        porosity: PorosityScheme::CentreCount,
        ..Default::default()
    };
    let c2 = Coupler::try_new(grid, centre).unwrap();
    c2.porosity_with(&mut st, &p, &mut cached).unwrap();
    c2.porosity(&p, &mut fresh).unwrap();
    assert_eq!(cached, fresh);
    p.pos[1][1] = -0.01;
    assert_eq!(
        c.porosity_with(&mut st, &p, &mut cached),
        Ok(CouplingReport { outside: 1 })
    );
}
