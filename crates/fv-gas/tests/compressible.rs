//! The compressible gas (`DensityModel::IdealGas`): mass conservation with a porosity
//! that changes in time, the constant-density limit of small pressure variations, the
//! delay of a pressure wave, and a bit-for-bit restart.

// Cell loops index the porosity, density and exchange fields together.
#![allow(clippy::needless_range_loop)]

use fv_gas::{
    Boundaries, DensityModel, Exchange, GAS_CONSTANT, GasSettings, GasSolver, Grid, Inlet, Top,
};

/// Air at 293 K as an ideal gas, gauge pressures relative to 101325 Pa.
fn ideal_air() -> GasSettings {
    GasSettings {
        density: DensityModel::ideal_gas_air(),
        ..GasSettings::air()
    }
}

/// Air at the density the ideal gas has at gauge pressure `p` (Pa).
fn constant_air(p: f64) -> GasSettings {
    GasSettings {
        density: DensityModel::Constant {
            rho: DensityModel::ideal_gas_air().density_at(p),
        },
        ..GasSettings::air()
    }
}

/// The gas mass in the box, `Σ eps_g rho V` (kg).
fn gas_mass(gas: &GasSolver) -> f64 {
    let vol = gas.grid().cell_volume();
    let (eps, rho) = (gas.porosity(), gas.density());
    (0..eps.len()).map(|c| eps[c] * rho[c] * vol).sum()
}

/// A porosity bump of depth `0.4 a(t)` centred at a height rising at 2 m/s, `a` growing
/// from 0.5 to 1 over 2 ms: `d eps/dt` non-zero around it, and the gas volume of the
/// box changing.
fn bump(grid: &Grid, t: f64) -> Vec<f64> {
    let a = 0.5 + 0.5 * (t / 2e-3).min(1.0);
    let y0 = 0.2 + 2.0 * t;
    (0..grid.cells())
        .map(|c| {
            let [x, y, _] = grid.cell_centre(c);
            let r2 = ((x - 0.075) / 0.03).powi(2) + ((y - y0) / 0.05).powi(2);
            1.0 - 0.4 * a * (-r2).exp()
        })
        .collect()
}

/// Steps `gas` through the moving bump for `steps` of `dt`; returns the largest
/// relative error of the mass balance `M(t) + ∫ outflow dt = M(0)` over the steps.
fn mass_balance_error(gas: &mut GasSolver, steps: usize, dt: f64) -> f64 {
    let grid = *gas.grid();
    let n = grid.cells();
    gas.set_porosity(&bump(&grid, 0.0)).unwrap();
    let m0 = gas_mass(gas);
    let mut left = 0.0;
    let mut worst = 0.0f64;
    for step in 1..=steps {
        let rep = gas
            .step(dt, &bump(&grid, step as f64 * dt), &Exchange::none(n))
            .unwrap();
        assert!(rep.mass_residual < 1e-10, "step {step}: {rep:?}");
        left += rep.boundary_outflow;
        worst = worst.max(((gas_mass(gas) + left) - m0).abs() / m0);
    }
    worst
}

/// Round-off of the mass balance: a few ulps of the mass per step, summed over the
/// steps (the pressure solve is direct; every flux enters the balance once).
fn round_off(steps: usize) -> f64 {
    steps as f64 * 16.0 * f64::EPSILON
}

#[test]
fn a_closed_box_keeps_its_mass_and_follows_boyle_as_its_gas_volume_shrinks() {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: Vec::new(),
        top: Top::MovingWall { velocity: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, ideal_air(), bc).unwrap();
    let steps = 400;
    let worst = mass_balance_error(&mut gas, steps, 1e-5);
    assert!(worst < round_off(steps), "mass drifts by {worst:e}");
    // Isothermal and closed: the gas-volume mean of the absolute pressure times the
    // gas volume stays p_ref V_0 (Boyle; exact here, since rho is linear in p and the
    // mass is kept, so to the same round-off) while the pressure rises by hundreds of
    // Pa.
    let vol = grid.cell_volume();
    let gas_volume = |eps: &[f64]| eps.iter().sum::<f64>() * vol;
    let (v0, v1) = (gas_volume(&bump(&grid, 0.0)), gas_volume(gas.porosity()));
    let p_ref = 101_325.0;
    let p_mean = gas
        .pressure()
        .iter()
        .zip(gas.porosity())
        .map(|(p, e)| p * e)
        .sum::<f64>()
        * vol
        / v1;
    let boyle = p_ref * (v0 / v1) - p_ref;
    assert!(boyle > 100.0, "Boyle's rise {boyle} Pa: {v0} -> {v1} m^3");
    assert!(
        (p_mean - boyle).abs() <= (p_ref + boyle) * round_off(steps),
        "mean gauge pressure {p_mean} Pa, Boyle {boyle} Pa"
    );
}

#[test]
fn an_open_box_balances_its_mass_with_the_boundary_outflow() {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, 20.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, ideal_air(), bc).unwrap();
    let steps = 400;
    let worst = mass_balance_error(&mut gas, steps, 1e-5);
    assert!(worst < round_off(steps), "mass drifts by {worst:e}");
}

/// A porous block (linear drag `A`, Darcy) across a channel with a uniform inflow
/// ramped smoothly from 0 to 0.2 m/s over the first 20 ms (a sudden start would ring
/// the gas's acoustic modes, which the implicit step damps slowly); the solver after
/// `steps` of 1e-5 s.
fn darcy_channel(settings: GasSettings, steps: usize) -> GasSolver {
    let grid = Grid::planar(6, 30, 0.06, 0.3, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.0, 0.06, 0.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, settings, bc).unwrap();
    let n = grid.cells();
    let mut ex = Exchange::none(n);
    for c in 0..n {
        let y = grid.cell_centre(c)[1];
        if (0.05..0.15).contains(&y) {
            ex.implicit[c] = 1e5;
        }
    }
    let eps = vec![1.0; n];
    for step in 1..=steps {
        let ramp = (step as f64 * 1e-5 / 0.02).min(1.0);
        let u_in = 0.2 * 0.5 * (1.0 - (std::f64::consts::PI * ramp).cos());
        gas.set_inlet_velocity(0, u_in).unwrap();
        gas.step(1e-5, &eps, &ex).unwrap();
    }
    gas
}

#[test]
fn small_pressure_variations_give_the_constant_density_flow() {
    // 120 ms: 100 ms after the ramp, about ten times the time the gas below and in
    // the block takes to fill to its pressure through the block's resistance
    // (psi L A L_block / rho with L = 0.05 to 0.1 m: 5 to 10 ms).
    let steps = 12_000;
    let ideal = darcy_channel(ideal_air(), steps);
    let constant = darcy_channel(constant_air(0.0), steps);
    let grid = *ideal.grid();
    // The density varies by delta = (p_max - p_min) / p_abs across the channel (the
    // outlet is at 0): the mass flux rho u is what continuity keeps, so velocities
    // differ from the constant density's by at most that fraction, and the Darcy
    // pressure (∝ u) as well; the kinematic viscosity mu/rho differs by at most delta
    // too, which the developing wall profiles feel: 2 delta for the velocities.
    let p_abs = 101_325.0;
    let (p, pc) = (ideal.pressure(), constant.pressure());
    let dp = pc.iter().fold(0.0f64, |m, &x| m.max(x.abs()));
    let delta = p.iter().fold(0.0f64, |m, &x| m.max(x.abs())) / p_abs;
    assert!(delta > 1e-3 && delta < 0.1, "delta = {delta}");
    let p_dev = p
        .iter()
        .zip(pc)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        p_dev <= delta * dp,
        "pressure: {p_dev} Pa against {} Pa",
        delta * dp
    );
    let u_scale = constant
        .velocity(1)
        .iter()
        .fold(0.0f64, |m, &x| m.max(x.abs()));
    for d in 0..2 {
        let u_dev = ideal
            .velocity(d)
            .iter()
            .zip(constant.velocity(d))
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            u_dev <= 2.0 * delta * u_scale,
            "velocity {d}: {u_dev} m/s against {} m/s",
            2.0 * delta * u_scale
        );
    }
    // And the difference is the compressibility's: the gas leaves faster than it came
    // in, by the density ratio of the bottom cells to the outlet (steady mass flux),
    // within 1 % of it (what is left of the filling).
    let row_mean = |j: usize| -> f64 {
        (0..grid.n[0])
            .map(|i| ideal.velocity(1)[grid.face(1, i, j, 0)])
            .sum::<f64>()
            / grid.n[0] as f64
    };
    let bottom_p = (0..grid.n[0]).map(|i| p[grid.cell(i, 0, 0)]).sum::<f64>() / grid.n[0] as f64;
    let expected = bottom_p / p_abs;
    let measured = row_mean(grid.n[1]) / row_mean(0) - 1.0;
    assert!(
        (measured - expected).abs() < 0.01 * expected,
        "outlet/inlet speed - 1 = {measured:e}, density ratio - 1 = {expected:e}"
    );
}

/// Volume flux out of the top (m³/s) over that into the bottom.
fn through_flow(gas: &GasSolver) -> f64 {
    let g = gas.grid();
    let area = g.face_area(1);
    let row = |j: usize| -> f64 {
        (0..g.n[0])
            .map(|i| area * gas.velocity(1)[g.face(1, i, j, 0)])
            .sum()
    };
    row(g.n[1]) / row(0)
}

#[test]
fn a_sudden_inflow_reaches_the_outlet_after_the_sound_travel_time() {
    let column = |settings: GasSettings| {
        let grid = Grid::planar(3, 45, 0.06, 0.9, 0.004).unwrap();
        let bc = Boundaries {
            inlets: vec![Inlet::new(0.0, 0.06, 1.0)],
            top: Top::Outlet { pressure: 0.0 },
        };
        GasSolver::try_new(grid, settings, bc).unwrap()
    };
    let dt = 1e-5;
    let (mut ideal, mut constant) = (column(ideal_air()), column(constant_air(0.0)));
    let n = ideal.grid().cells();
    let (eps, none) = (vec![1.0; n], Exchange::none(n));
    // Incompressible: the whole column moves at once.
    constant.step(dt, &eps, &none).unwrap();
    assert!((through_flow(&constant) - 1.0).abs() < 1e-9);
    // Isothermal sound speed sqrt(R T / M): the front needs L / c to cross the column.
    let c = (GAS_CONSTANT * 293.0 / fv_gas::AIR_MOLAR_MASS).sqrt();
    let travel = 0.9 / c;
    let mut half_time = None;
    for step in 1..=(3.0 * travel / dt) as usize {
        ideal.step(dt, &eps, &none).unwrap();
        let t = step as f64 * dt;
        let q = through_flow(&ideal);
        if t < 0.5 * travel {
            assert!(q < 0.05, "t = {t:e} s: outflow {q} of the inflow already");
        }
        if half_time.is_none() && q >= 0.5 {
            half_time = Some(t);
        }
    }
    let t_half = half_time.expect("the front reaches the outlet");
    // The implicit step smears the front over a few cells, not its arrival time.
    assert!(
        (t_half - travel).abs() < 0.1 * travel,
        "half the inflow leaves at {t_half:e} s; sound needs {travel:e} s"
    );
}

#[test]
fn a_restored_compressible_gas_continues_bit_for_bit() {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, 20.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let n = grid.cells();
    let mut a = GasSolver::try_new(grid, ideal_air(), bc.clone()).unwrap();
    a.set_porosity(&bump(&grid, 0.0)).unwrap();
    for step in 1..=50 {
        a.step(1e-5, &bump(&grid, step as f64 * 1e-5), &Exchange::none(n))
            .unwrap();
    }
    let mut b = GasSolver::try_new(grid, ideal_air(), bc).unwrap();
    b.restore(a.state()).unwrap();
    assert_eq!(a.density(), b.density());
    for step in 51..=100 {
        let eps = bump(&grid, step as f64 * 1e-5);
        let ra = a.step(1e-5, &eps, &Exchange::none(n)).unwrap();
        let rb = b.step(1e-5, &eps, &Exchange::none(n)).unwrap();
        assert_eq!(ra, rb);
    }
    assert_eq!(a.state(), b.state());
    assert_eq!(a.density(), b.density());
}

#[test]
fn an_ideal_gas_at_a_non_positive_absolute_outlet_pressure_is_refused() {
    let grid = Grid::planar(4, 4, 0.1, 0.1, 0.004).unwrap();
    let bc = Boundaries {
        inlets: Vec::new(),
        top: Top::Outlet {
            pressure: -200_000.0,
        },
    };
    let err = GasSolver::try_new(grid, ideal_air(), bc)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("p_ref + outlet pressure") && err.contains("> 0 Pa"),
        "{err}"
    );
}

#[test]
fn the_pressure_matrix_keeps_its_pattern_and_one_factorisation_per_step() {
    // The compressibility is a diagonal term: the symbolic factorisation of the grid
    // serves (the same bits as a fresh one), and with the face densities held over a
    // step its correctors share one numeric factorisation.
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, 20.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let n = grid.cells();
    let mut reused = GasSolver::try_new(grid, ideal_air(), bc.clone()).unwrap();
    let mut fresh = GasSolver::try_new(grid, ideal_air(), bc).unwrap();
    fresh.set_reuse_symbolic(false);
    let steps = 30;
    for step in 1..=steps {
        let eps = bump(&grid, step as f64 * 1e-5);
        reused.step(1e-5, &eps, &Exchange::none(n)).unwrap();
        fresh.step(1e-5, &eps, &Exchange::none(n)).unwrap();
    }
    assert_eq!(reused.state(), fresh.state());
    assert_eq!(reused.refactorizations(), steps);
    assert!(GasSettings::air().correctors > 1);
}
