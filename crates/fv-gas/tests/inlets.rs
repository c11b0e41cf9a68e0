//! Inlets whose velocity changes in time (`GasSolver::set_inlet_velocity`).

use fv_gas::{Boundaries, Exchange, GasError, GasSettings, GasSolver, Grid, Inlet, Top};

fn jet(velocity: f64) -> GasSolver {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, velocity), Inlet::new(0.0, 0.02, 0.5)],
        top: Top::Outlet { pressure: 0.0 },
    };
    GasSolver::try_new(grid, GasSettings::air(), bc).unwrap()
}

/// Volume flux (m³/s) through the `y`-faces of row `j` (0: the bottom, `ny`: the top).
fn row_flux(gas: &GasSolver, j: usize, eps_face: f64) -> f64 {
    let g = gas.grid();
    let area = g.face_area(1);
    (0..g.n[0])
        .map(|i| eps_face * area * gas.velocity(1)[g.face(1, i, j, 0)])
        .sum()
}

#[test]
fn holding_the_velocity_equals_never_setting_it() {
    let mut fixed = jet(48.0);
    let mut held = jet(48.0);
    let n = fixed.grid().cells();
    let (eps, none) = (vec![1.0; n], Exchange::none(n));
    for _ in 0..50 {
        held.set_inlet_velocity(0, 48.0).unwrap();
        fixed.step(1e-5, &eps, &none).unwrap();
        held.step(1e-5, &eps, &none).unwrap();
    }
    for d in 0..2 {
        assert_eq!(fixed.velocity(d), held.velocity(d));
    }
    assert_eq!(fixed.pressure(), held.pressure());
    assert_eq!(fixed.state(), held.state());
}

#[test]
fn a_new_velocity_sets_the_flux_of_the_next_step() {
    let mut gas = jet(48.0);
    let grid = *gas.grid();
    let n = grid.cells();
    let (eps, none) = (vec![1.0; n], Exchange::none(n));
    for _ in 0..20 {
        gas.step(1e-5, &eps, &none).unwrap();
    }
    let factorisations = gas.refactorizations();
    let side = 0.5 * 2.0 * grid.face_area(1);
    gas.set_inlet_velocity(0, 30.0).unwrap();
    // Not yet on the faces: the change takes effect with the next step.
    assert_eq!(gas.velocity(1)[grid.face(1, 7, 0, 0)], 48.0);
    let rep = gas.step(1e-5, &eps, &none).unwrap();
    assert!(rep.mass_residual < 1e-10, "{}", rep.mass_residual);
    assert_eq!(gas.velocity(1)[grid.face(1, 7, 0, 0)], 30.0);
    // The jet covers one face; the side inlet two faces at 0.5 m/s.
    let inflow = 30.0 * grid.face_area(1) + side;
    assert_eq!(row_flux(&gas, 0, 1.0), inflow);
    // Continuity carries it to the outlet within the same step.
    let outflow = row_flux(&gas, grid.n[1], 1.0);
    assert!(
        (outflow / inflow - 1.0).abs() < 1e-9,
        "{outflow} vs {inflow}"
    );
    // The pressure matrix did not change.
    assert_eq!(gas.refactorizations(), factorisations);
    assert_eq!(gas.boundaries().inlets[0].velocity, 30.0);
}

#[test]
fn a_restored_state_keeps_the_changed_velocity() {
    let mut gas = jet(48.0);
    let n = gas.grid().cells();
    let (eps, none) = (vec![1.0; n], Exchange::none(n));
    gas.set_inlet_velocity(0, 20.0).unwrap();
    gas.step(1e-5, &eps, &none).unwrap();
    let mut twin = jet(48.0);
    twin.restore(gas.state()).unwrap();
    gas.step(1e-5, &eps, &none).unwrap();
    twin.step(1e-5, &eps, &none).unwrap();
    assert_eq!(gas.state(), twin.state());
}

#[test]
fn bad_inlet_changes_are_refused() {
    let mut gas = jet(48.0);
    let err = gas.set_inlet_velocity(2, 1.0).unwrap_err();
    assert_eq!(err, GasError::InletIndex { index: 2, count: 2 });
    assert!(err.to_string().contains("index 2") && err.to_string().contains("< 2"));
    let err = gas.set_inlet_velocity(0, f64::NAN).unwrap_err();
    assert!(err.to_string().contains("inlet.velocity = NaN"), "{err}");
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, 0.0)],
        top: Top::MovingWall { velocity: 1.0 },
    };
    let mut closed = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
    let err = closed.set_inlet_velocity(0, 2.0).unwrap_err();
    assert_eq!(
        err,
        GasError::ClosedInflow {
            inlet: 0,
            velocity: 2.0
        }
    );
    assert_eq!(closed.boundaries().inlets[0].velocity, 0.0);
}

/// Volume flux (m³/s) through every bottom face, per face `(i, k)`.
fn bottom_fluxes(gas: &GasSolver) -> Vec<((usize, usize), f64)> {
    let g = gas.grid();
    let area = g.face_area(1);
    (0..g.n[2])
        .flat_map(|k| (0..g.n[0]).map(move |i| (i, k)))
        .map(|(i, k)| ((i, k), area * gas.velocity(1)[g.face(1, i, 0, k)]))
        .collect()
}

/// A square jet limited through the depth on a 3D grid of 1 cm cells: x in [0.03,
/// 0.05], z in [0.01, 0.03] covers the faces centred at x = 0.035, 0.045 and z = 0.015,
/// 0.025 (a 2 x 2 cm patch); after steps the bottom delivers `v × 4e-4 m²`, all of it
/// through those four faces, and the outlet carries the same flux.
#[test]
fn a_square_jet_through_the_depth_delivers_its_flux_on_its_patch_only() {
    let grid = Grid::spatial([8, 12, 6], [0.08, 0.12, 0.06]).unwrap();
    let v = 2.0;
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.03, 0.05, v).with_depth(0.01, 0.03)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
    let n = grid.cells();
    let (eps, none) = (vec![1.0; n], Exchange::none(n));
    for _ in 0..10 {
        let rep = gas.step(1e-4, &eps, &none).unwrap();
        assert!(rep.mass_residual < 1e-10, "{}", rep.mass_residual);
    }
    let patch = |(i, k): (usize, usize)| (3..5).contains(&i) && (1..3).contains(&k);
    let mut inflow = 0.0;
    for (face, q) in bottom_fluxes(&gas) {
        if patch(face) {
            assert_eq!(q, v * grid.face_area(1), "face {face:?}");
            inflow += q;
        } else {
            assert_eq!(q, 0.0, "face {face:?} outside the patch");
        }
    }
    let patch_area = 0.02 * 0.02;
    assert!((inflow / (v * patch_area) - 1.0).abs() < 1e-12, "{inflow}");
    let top = grid.n[1];
    let outflow: f64 = (0..grid.n[2])
        .flat_map(|k| (0..grid.n[0]).map(move |i| (i, k)))
        .map(|(i, k)| grid.face_area(1) * gas.velocity(1)[grid.face(1, i, top, k)])
        .sum();
    assert!(
        (outflow / inflow - 1.0).abs() < 1e-9,
        "{outflow} vs {inflow}"
    );
}

/// Without z keys an inlet spans the whole depth: the same bits as a z range of the
/// whole depth [0, depth].
#[test]
fn the_whole_depth_is_the_default() {
    let grid = Grid::spatial([6, 10, 4], [0.06, 0.1, 0.04]).unwrap();
    let run = |inlet: Inlet| {
        let bc = Boundaries {
            inlets: vec![inlet],
            top: Top::Outlet { pressure: 0.0 },
        };
        let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
        let n = grid.cells();
        for _ in 0..5 {
            gas.step(1e-4, &vec![1.0; n], &Exchange::none(n)).unwrap();
        }
        gas.state()
    };
    let whole = run(Inlet::new(0.02, 0.04, 1.5));
    assert_eq!(
        whole,
        run(Inlet::new(0.02, 0.04, 1.5).with_depth(0.0, 0.04))
    );
    assert_ne!(
        whole,
        run(Inlet::new(0.02, 0.04, 1.5).with_depth(0.0, 0.02))
    );
}

/// z ranges outside the depth, reversed, covering no face centre, or not the whole
/// depth of a grid of one cell through it, are refused naming the key.
#[test]
fn bad_depth_ranges_are_refused() {
    let spatial = Grid::spatial([6, 10, 4], [0.06, 0.1, 0.04]).unwrap();
    let planar = Grid::planar(6, 10, 0.06, 0.1, 0.004).unwrap();
    let try_with = |grid: Grid, inlet: Inlet| {
        let bc = Boundaries {
            inlets: vec![inlet],
            top: Top::Outlet { pressure: 0.0 },
        };
        GasSolver::try_new(grid, GasSettings::air(), bc).err()
    };
    let jet = Inlet::new(0.02, 0.04, 1.0);
    for (grid, inlet, key) in [
        (spatial, jet.with_depth(-0.01, 0.02), "inlet.z_min"),
        (spatial, jet.with_depth(0.03, 0.02), "inlet.z_min"),
        (spatial, jet.with_depth(0.0, 0.05), "inlet.z_max"),
        (planar, jet.with_depth(0.0, 0.002), "inlet.z_max"),
        (planar, jet.with_depth(0.001, 0.004), "inlet.z_min"),
    ] {
        let e = try_with(grid, inlet).expect("refused").to_string();
        assert!(e.contains(key), "{e}");
    }
    let between = jet.with_depth(0.016, 0.024);
    assert!(matches!(
        try_with(spatial, between),
        Some(GasError::InletNoFaceInDepth { inlet: 0, .. })
    ));
    assert!(try_with(planar, jet.with_depth(0.0, 0.004)).is_none());
}
