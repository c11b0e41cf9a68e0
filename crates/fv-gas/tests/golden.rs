//! Golden hashes: the exact bits of a few short runs, so that a refactor that is meant
//! to leave the arithmetic alone is checked to do so. Every face velocity and every cell
//! pressure goes into an FNV-1a 64 hash over `f64::to_bits`.
//!
//! Re-mint a constant only when the physics or the numerics are meant to change, and say
//! so (with the reason) in the commit message. A refactor never re-mints.

mod support;

use fv_gas::{
    Boundaries, Convection, DensityModel, Exchange, GasSettings, GasSolver, Grid, Inlet,
    PressureForm, StepReport, Top,
};
use support::jet::{OFFSET, ergun_exchange, fingerprint, fnv, wave};

/// `h` carried on over one step's report: its mass residual, Courant number and
/// boundary outflow bits, its predictor sweeps and sub-steps.
fn report_hash(h: u64, r: &StepReport) -> u64 {
    let h = [r.mass_residual, r.courant, r.boundary_outflow]
        .iter()
        .fold(h, |h, v| fnv(h, v.to_bits()));
    fnv(fnv(h, r.predictor_sweeps as u64), r.substeps as u64)
}

/// The seed's grid with the 48 m/s jet, a travelling porosity wave and Ergun-like
/// exchange: 300 steps of 1e-5 s. The fingerprint of the end state and the hash of
/// every step's report.
fn seed_jet(convection: Convection, pressure_form: PressureForm) -> (u64, u64) {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, 48.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let settings = GasSettings {
        convection,
        pressure_form,
        ..GasSettings::air()
    };
    let mut gas = GasSolver::try_new(grid, settings, bc).unwrap();
    gas.set_porosity(&wave(&grid, 0.0)).unwrap();
    let mut ex = Exchange::none(grid.cells());
    let mut reports = OFFSET;
    for step in 1..=300 {
        let eps = wave(&grid, step as f64 * 1e-5);
        ergun_exchange(&gas, &eps, &mut ex);
        reports = report_hash(reports, &gas.step(1e-5, &eps, &ex).unwrap());
    }
    (fingerprint(&gas), reports)
}

// Golden values: re-mint only when the physics is meant to change (see the file doc).
const SEED_JET_VAN_LEER_GRADIENT: u64 = 0x2e24_53e7_d909_2bb7;
const SEED_JET_UPWIND_POROSITY_WEIGHTED: u64 = 0x554c_e4ee_65b7_1a11;
/// Every step's report (mass residual, Courant number, outflow, sweeps, sub-steps) of
/// the van Leer, gradient-form seed jet.
const SEED_JET_REPORTS: u64 = 0x4743_e797_6366_13d2;
const CAVITY_32: u64 = 0xa2ce_9a6a_445e_537e;
const SPATIAL_6X12X4: u64 = 0x150e_ebce_26b9_ed83;
const ADAPTIVE_OVER_LIMIT: u64 = 0xd3aa_0bf8_45c0_6cea;

#[test]
fn seed_jet_van_leer_gradient() {
    let (h, reports) = seed_jet(Convection::VanLeer, PressureForm::Gradient);
    assert_eq!(h, SEED_JET_VAN_LEER_GRADIENT, "{h:#018x}");
    assert_eq!(reports, SEED_JET_REPORTS, "{reports:#018x}");
}

#[test]
fn seed_jet_upwind_porosity_weighted() {
    let (h, _) = seed_jet(Convection::Upwind, PressureForm::PorosityWeighted);
    assert_eq!(h, SEED_JET_UPWIND_POROSITY_WEIGHTED, "{h:#018x}");
}

#[test]
fn lid_driven_cavity_32() {
    let grid = Grid::planar(32, 32, 1.0, 1.0, 1.0).unwrap();
    let settings = GasSettings {
        density: DensityModel::Constant { rho: 1.0 },
        mu: 0.01,
        gravity: [0.0; 3],
        ..GasSettings::air()
    };
    let bc = Boundaries {
        inlets: Vec::new(),
        top: Top::MovingWall { velocity: 1.0 },
    };
    let mut gas = GasSolver::try_new(grid, settings, bc).unwrap();
    let (eps, none) = (vec![1.0; grid.cells()], Exchange::none(grid.cells()));
    for _ in 0..300 {
        gas.step(0.01, &eps, &none).unwrap();
    }
    let h = fingerprint(&gas);
    assert_eq!(h, CAVITY_32, "{h:#018x}");
}

#[test]
fn spatial_grid_with_an_inlet() {
    let grid = Grid::spatial([6, 12, 4], [0.06, 0.12, 0.04]).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.02, 0.04, 1.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
    let moving = |t: f64| -> Vec<f64> {
        (0..grid.cells())
            .map(|c| {
                let x = grid.cell_centre(c);
                0.8 + 0.15 * (60.0 * (x[1] - 0.2 * t) + 30.0 * x[2]).sin()
            })
            .collect()
    };
    gas.set_porosity(&moving(0.0)).unwrap();
    let mut ex = Exchange::none(grid.cells());
    for step in 1..=100 {
        let eps = moving(step as f64 * 2e-3);
        ergun_exchange(&gas, &eps, &mut ex);
        gas.step(2e-3, &eps, &ex).unwrap();
    }
    let h = fingerprint(&gas);
    assert_eq!(h, SPATIAL_6X12X4, "{h:#018x}");
}

#[test]
fn adaptive_step_over_the_courant_limit() {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, 48.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
    let none = Exchange::none(grid.cells());
    let mut substeps = Vec::new();
    for step in 1..=20 {
        // 4e-4 s is about twice the jet's Courant limit on 1 cm cells.
        let rep = gas
            .step_adaptive(4e-4, &wave(&grid, step as f64 * 4e-4), &none)
            .unwrap();
        substeps.push(rep.substeps);
    }
    assert!(substeps.iter().any(|&m| m >= 2), "never cut: {substeps:?}");
    let h = fingerprint(&gas);
    assert_eq!(h, ADAPTIVE_OVER_LIMIT, "{h:#018x}");
}
