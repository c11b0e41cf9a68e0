//! The coupling identities: Newton's third law through eq. 7, the porosity of a known
//! packing (eq. 6), and exact interpolation of a linear gas field.

mod support;

use coupling::{
    Coupler, CouplingSettings, Interpolation, ParticleFluid, PorosityScheme, total_exchange,
};
use dem_contact::Particles;
use fv_gas::{Boundaries, Exchange, GasSettings, GasSolver, Grid, Inlet, Top};

fn gas(grid: Grid) -> GasSolver {
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, 48.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    GasSolver::try_new(grid, GasSettings::air(), bc).unwrap()
}

fn scattered(n: usize, seed: u64) -> Particles {
    let mut next = support::uniform(seed);
    let mut p = Particles::default();
    for _ in 0..n {
        p.push(
            [0.002 + 0.146 * next(), 0.002 + 0.5 * next(), 0.002],
            0.002,
            2700.0,
        )
        .unwrap();
    }
    for v in &mut p.vel {
        *v = [next() - 0.5, next() - 0.5, 0.0];
    }
    p
}

#[test]
fn gas_source_sums_to_the_particle_forces() {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let mut g = gas(grid);
    let n = grid.cells();
    for _ in 0..30 {
        g.step(1e-5, &vec![1.0; n], &Exchange::none(n)).unwrap();
    }
    let p = scattered(600, 3);
    for porosity in [PorosityScheme::CentreCount, PorosityScheme::CloudInCell] {
        for interpolation in [Interpolation::Cell, Interpolation::Linear] {
            let c = Coupler::try_new(
                grid,
                CouplingSettings {
                    porosity,
                    interpolation,
                    ..Default::default()
                },
            )
            .unwrap();
            let mut eps = vec![0.0; n];
            c.porosity(&p, &mut eps).unwrap();
            let mut pf = ParticleFluid::default();
            c.particle_fluid(&g, &eps, &p, &mut pf).unwrap();
            let mut f = vec![[0.0; 3]; p.len()];
            c.forces(&g, &pf, &p, &mut f).unwrap();
            let mut ex = Exchange::none(n);
            c.exchange(&g, &pf, &p, &mut ex).unwrap();
            let gas_side = total_exchange(&grid, &g, &ex).unwrap();
            for d in 0..2 {
                let particles: f64 = f.iter().map(|x| x[d]).sum();
                let scale: f64 = f.iter().map(|x| x[d].abs()).sum();
                assert!(
                    (gas_side[d] - particles).abs() <= 1e-12 * scale,
                    "{porosity:?}/{interpolation:?} d={d}: gas {} vs particles {particles}",
                    gas_side[d]
                );
            }
        }
    }
}

#[test]
fn porosity_of_a_known_packing() {
    // 2 x 4 spheres of 4 mm in every 10 x 20 mm cell (centres 5 mm apart, off the
    // faces): eps = 1 - 8 (pi/6) d^3 / (10 x 20 x 4 mm^3) = 0.6649 exactly, both schemes,
    // in the interior (cloud-in-cell of a uniform lattice is uniform).
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let mut p = Particles::default();
    for j in 0..80 {
        for i in 0..30 {
            p.push(
                [0.0025 + 0.005 * i as f64, 0.0025 + 0.005 * j as f64, 0.002],
                0.002,
                2700.0,
            )
            .unwrap();
        }
    }
    let expected =
        1.0 - 8.0 * std::f64::consts::PI / 6.0 * 0.004f64.powi(3) / (0.01 * 0.02 * 0.004);
    for porosity in [PorosityScheme::CentreCount, PorosityScheme::CloudInCell] {
        let c = Coupler::try_new(
            grid,
            CouplingSettings {
                porosity,
                ..Default::default()
            },
        )
        .unwrap();
        let mut eps = vec![0.0; grid.cells()];
        c.porosity(&p, &mut eps).unwrap();
        for j in 1..19 {
            for i in 0..15 {
                let e = eps[grid.cell(i, j, 0)];
                assert!(
                    (e - expected).abs() < 1e-12,
                    "{porosity:?} cell ({i},{j}): {e} vs {expected}"
                );
            }
        }
        // Empty cells above the bed, and total solid volume conserved.
        assert_eq!(eps[grid.cell(7, 30, 0)], 1.0);
        let solid: f64 = eps.iter().map(|e| 1.0 - e).sum::<f64>() * grid.cell_volume();
        let vp = 2400.0 * std::f64::consts::PI / 6.0 * 0.004f64.powi(3);
        assert!((solid / vp - 1.0).abs() < 1e-12);
    }
}

#[test]
fn linear_gas_field_is_interpolated_exactly() {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let mut g = gas(grid);
    let (ux, uy) = (
        |x: f64, y: f64| 0.3 + 2.0 * x - 1.5 * y,
        |x: f64, y: f64| -0.7 + 0.5 * x + 3.0 * y,
    );
    for (d, field) in [(0usize, &ux as &dyn Fn(f64, f64) -> f64), (1, &uy)] {
        let nf = grid.face_dims(d);
        let u = g.velocity_mut(d);
        for j in 0..nf[1] {
            for i in 0..nf[0] {
                let (x, y) = if d == 0 {
                    (i as f64 * grid.h[0], (j as f64 + 0.5) * grid.h[1])
                } else {
                    ((i as f64 + 0.5) * grid.h[0], j as f64 * grid.h[1])
                };
                u[grid.face(d, i, j, 0)] = field(x, y);
            }
        }
    }
    let c = Coupler::try_new(
        grid,
        CouplingSettings {
            interpolation: Interpolation::Linear,
            ..Default::default()
        },
    )
    .unwrap();
    for k in 0..200 {
        // Points at least half a cell from the walls (linear reconstruction range).
        let x = 0.005 + 0.14 * ((k as f64 * 0.618_034) % 1.0);
        let y = 0.01 + 0.88 * ((k as f64 * 0.414_214) % 1.0);
        let u = c.gas_velocity(&g, [x, y, 0.002]);
        assert!(
            (u[0] - ux(x, y)).abs() < 1e-12 && (u[1] - uy(x, y)).abs() < 1e-12,
            "at ({x}, {y}): {u:?}"
        );
    }
}

/// A particle in the cell above an inlet sees the cell's interstitial speed `u / eps_c`
/// (continuity of `eps u` across the inlet face), not the inlet's boundary value `u`
/// at porosity 1 mixed in: with a uniform column at `eps_c` = 0.5 carrying the jet's
/// 48 m/s superficial, every point of the orifice cell sees 96 m/s, by both schemes.
#[test]
fn orifice_cell_gas_speed_is_the_interstitial_speed() {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let mut g = gas(grid);
    let eps_c = 0.5;
    let eps = vec![eps_c; grid.cells()];
    g.set_porosity(&eps).unwrap();
    let interstitial = 48.0 / eps_c;
    // The jet's column (cells i = 7): every y-face above the inlet at the interstitial
    // speed, as the steady flow through a uniform column has it.
    for j in 1..=45 {
        let f = grid.face(1, 7, j, 0);
        g.velocity_mut(1)[f] = interstitial;
    }
    assert_eq!(g.velocity(1)[grid.face(1, 7, 0, 0)], 48.0, "the inlet face");
    let mut p = Particles::default();
    for y in [0.001, 0.005, 0.01, 0.019] {
        p.push([0.075, y, 0.002], 0.0005, 2700.0).unwrap();
    }
    for interpolation in [Interpolation::Cell, Interpolation::Linear] {
        let c = Coupler::try_new(
            grid,
            CouplingSettings {
                interpolation,
                ..Default::default()
            },
        )
        .unwrap();
        let mut pf = ParticleFluid::default();
        c.particle_fluid(&g, &eps, &p, &mut pf).unwrap();
        for (i, x) in p.pos.iter().enumerate() {
            let seen = pf.u_g[i][1];
            assert!(
                (seen - interstitial).abs() < 1e-12 * interstitial,
                "{interpolation:?} at y = {} m: {seen} m/s, not {interstitial}",
                x[1]
            );
            let at = c.gas_velocity(&g, *x)[1];
            assert_eq!(at.to_bits(), seen.to_bits(), "gas_velocity at y = {}", x[1]);
        }
    }
}
