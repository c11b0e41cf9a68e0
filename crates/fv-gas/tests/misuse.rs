//! Misuse is refused with an error naming the argument, its value and what is expected.

use fv_gas::{
    Boundaries, DensityModel, Exchange, GasError, GasSettings, GasSolver, Grid, Inlet, Top,
};

fn seed_grid() -> Grid {
    Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap()
}

fn outlet(inlets: Vec<Inlet>) -> Boundaries {
    Boundaries {
        inlets,
        top: Top::Outlet { pressure: 0.0 },
    }
}

fn jet() -> GasSolver {
    let bc = outlet(vec![Inlet::new(0.07, 0.08, 48.0)]);
    GasSolver::try_new(seed_grid(), GasSettings::air(), bc).unwrap()
}

/// The error `try_new` gives for `bc` on the seed grid (a solver's `Debug` is too long
/// for `unwrap_err`).
fn refused(settings: GasSettings, bc: Boundaries) -> GasError {
    match GasSolver::try_new(seed_grid(), settings, bc) {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    }
}

/// Asserts that `err`'s message contains every one of `parts`.
fn assert_names(err: &GasError, parts: &[&str]) {
    let msg = err.to_string();
    for part in parts {
        assert!(msg.contains(part), "{msg:?} lacks {part:?}");
    }
}

#[test]
fn a_wrong_length_porosity_names_its_length_and_the_cell_count() {
    let mut gas = jet();
    let n = gas.grid().cells();
    let err = gas
        .step(1e-5, &vec![1.0; 200], &Exchange::none(n))
        .unwrap_err();
    assert_eq!(
        err,
        GasError::Length {
            field: "eps_g",
            len: 200,
            expected: 675,
            per: "cell"
        }
    );
    assert_names(&err, &["eps_g", "200", "expected 675"]);
    let err = gas.set_porosity(&[0.5; 3]).unwrap_err();
    assert_names(&err, &["eps_g", "3 entries", "expected 675"]);
}

#[test]
fn a_wrong_length_exchange_or_state_is_refused() {
    let mut gas = jet();
    let n = gas.grid().cells();
    let mut ex = Exchange::none(n);
    ex.explicit.pop();
    let err = gas.step(1e-5, &vec![1.0; n], &ex).unwrap_err();
    assert_names(&err, &["exchange.explicit", "674", "expected 675"]);
    let ex = Exchange::none(n + 1);
    let err = gas.step(1e-5, &vec![1.0; n], &ex).unwrap_err();
    assert_names(&err, &["exchange.implicit", "676", "expected 675"]);
    let small = Grid::planar(5, 9, 0.15, 0.9, 0.004).unwrap();
    let other = GasSolver::try_new(small, GasSettings::air(), outlet(Vec::new())).unwrap();
    let err = gas.restore(other.state()).unwrap_err();
    assert_names(&err, &["state.p", "45 entries", "expected 675"]);
}

#[test]
#[should_panic(
    expected = "Grid::cell(i = 10, j = 0, k = 0) is outside the grid of 10 x 4 x 1 cells"
)]
fn cell_past_the_row_end_panics_instead_of_wrapping() {
    let grid = Grid::planar(10, 4, 1.0, 1.0, 1.0).unwrap();
    let _ = grid.cell(10, 0, 0);
}

#[test]
fn try_cell_refuses_coordinates_outside_the_grid() {
    let grid = Grid::planar(10, 4, 1.0, 1.0, 1.0).unwrap();
    assert_eq!(grid.try_cell(9, 3, 0), Ok(grid.cell(9, 3, 0)));
    let err = grid.try_cell(10, 0, 0).unwrap_err();
    assert_eq!(
        err,
        GasError::CellOutside {
            ijk: [10, 0, 0],
            n: [10, 4, 1]
        }
    );
    assert_names(&err, &["(10, 0, 0)", "i < 10, j < 4, k < 1"]);
    assert!(grid.try_cell(0, 4, 0).is_err());
    assert!(grid.try_cell(0, 0, 1).is_err());
}

#[test]
fn try_locate_refuses_points_outside_the_grid() {
    let grid = seed_grid();
    // Inside, and on the high end of every axis (the last cell, as `locate`).
    assert_eq!(
        grid.try_locate([0.075, 0.45, 0.002]),
        Ok(grid.locate([0.075, 0.45, 0.002]))
    );
    assert_eq!(
        grid.try_locate([0.15, 0.9, 0.004]),
        Ok(grid.cell(14, 44, 0))
    );
    let err = grid.try_locate([-0.01, 0.45, 0.002]).unwrap_err();
    assert!(matches!(err, GasError::PointOutside { .. }), "{err}");
    assert_names(&err, &["-0.01", "0.15", "0.9", "0.004"]);
    assert!(grid.try_locate([0.075, 0.95, 0.002]).is_err());
    assert!(grid.try_locate([0.075, f64::NAN, 0.002]).is_err());
    // `locate` itself keeps clamping.
    assert_eq!(
        grid.locate([-0.01, 0.45, 0.002]),
        grid.locate([0.0, 0.45, 0.002])
    );
}

#[test]
fn an_inlet_into_a_closed_domain_is_refused() {
    let closed = |velocity: f64| Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, velocity)],
        top: Top::MovingWall { velocity: 1.0 },
    };
    let err = refused(GasSettings::air(), closed(1.5));
    assert_eq!(
        err,
        GasError::ClosedInflow {
            inlet: 0,
            velocity: 1.5
        }
    );
    assert_names(&err, &["inlets[0].velocity = 1.5", "closed", "expected 0"]);
    // An inlet at rest is a wall: accepted.
    assert!(GasSolver::try_new(seed_grid(), GasSettings::air(), closed(0.0)).is_ok());
}

#[test]
fn overlapping_inlets_are_refused() {
    let bc = outlet(vec![
        Inlet::new(0.05, 0.08, 1.0),
        Inlet::new(0.07, 0.09, 2.0),
    ]);
    let err = refused(GasSettings::air(), bc);
    assert!(
        matches!(
            err,
            GasError::InletOverlap {
                first: 0,
                second: 1,
                ..
            }
        ),
        "{err}"
    );
    assert_names(&err, &["inlets[1] overlaps inlets[0]", "0.075", "disjoint"]);
    // Inlets that touch between two face centres share no face.
    let bc = outlet(vec![
        Inlet::new(0.05, 0.07, 1.0),
        Inlet::new(0.07, 0.09, 2.0),
    ]);
    assert!(GasSolver::try_new(seed_grid(), GasSettings::air(), bc).is_ok());
}

#[test]
fn an_inlet_covering_no_face_is_refused() {
    let bc = outlet(vec![Inlet::new(0.076, 0.084, 1.0)]);
    let err = refused(GasSettings::air(), bc);
    assert!(
        matches!(err, GasError::InletNoFace { inlet: 0, .. }),
        "{err}"
    );
    assert_names(&err, &["inlets[0]", "0.076", "0.084", "at least one"]);
}

#[test]
fn non_finite_settings_name_the_field() {
    let refused = |settings: GasSettings| refused(settings, outlet(Vec::new()));
    let air = GasSettings::air();
    let err = refused(GasSettings {
        density: DensityModel::Constant { rho: f64::NAN },
        ..air
    });
    assert_names(&err, &["density.rho = NaN", "> 0 kg/m^3"]);
    let err = refused(GasSettings {
        density: DensityModel::IdealGas {
            p_ref: 101_325.0,
            temperature: -1.0,
            molar_mass: 0.029,
        },
        ..air
    });
    assert_names(&err, &["density.temperature = -1", "> 0 K"]);
    let err = refused(GasSettings {
        mu: f64::INFINITY,
        ..air
    });
    assert_names(&err, &["mu = inf", "> 0 Pa s"]);
    let err = refused(GasSettings {
        gravity: [0.0, f64::NAN, 0.0],
        ..air
    });
    assert!(
        matches!(
            err,
            GasError::Parameter {
                field: "gravity",
                ..
            }
        ),
        "{err}"
    );
    assert_names(&err, &["gravity = NaN", "finite"]);
}
