//! `gas.density_model`: the default keeps the constant density, `"ideal-gas"` gives the
//! solver the ideal gas of the scene's outlet pressure, temperature and molar mass, a
//! wrong name is refused with the key, the value and the names allowed, and a coupled
//! compressible run restores bit for bit.

use bed_sim::{DensityModel, GasDensityModel, InletSpec, Par, Scene, Simulation, prepare};

/// A small bed (6 x 15 cells, 12 x 8 spheres) with a jet, quickly prepared.
fn small_jet_bed() -> Scene {
    let mut s = Scene::default();
    s.bed.width = 0.06;
    s.bed.height = 0.3;
    s.grid.nx = 6;
    s.grid.ny = 15;
    s.particles.nx = 12;
    s.particles.ny = 8;
    s.inlets = vec![InletSpec::constant(0.025, 0.035, 20.0)];
    s.preparation.t_min = 0.05;
    s.preparation.t_max = 0.1;
    s
}

#[test]
fn the_default_density_is_the_constant_of_the_outlet_pressure() {
    let s = Scene::default();
    assert_eq!(s.gas.density_model, GasDensityModel::Constant);
    assert_eq!(
        s.gas_density_model(),
        DensityModel::Constant {
            rho: s.gas_density()
        }
    );
    // A scene written without the key reads as the constant density.
    let text = s.to_toml().replace("density_model = \"constant\"\n", "");
    assert!(!text.contains("density_model"));
    assert_eq!(Scene::from_toml(&text).unwrap(), s);
}

#[test]
fn ideal_gas_is_chosen_by_key_with_the_scene_gas() {
    let mut s = Scene::default();
    s.set("gas.density_model", "ideal-gas").unwrap();
    assert_eq!(s.gas.density_model, GasDensityModel::IdealGas);
    assert_eq!(
        s.gas_density_model(),
        DensityModel::IdealGas {
            p_ref: s.gas.outlet_pressure,
            temperature: s.gas.temperature,
            molar_mass: s.gas.molar_mass,
        }
    );
    let text = s.to_toml();
    assert!(text.contains("density_model = \"ideal-gas\""), "{text}");
    assert_eq!(Scene::from_toml(&text).unwrap(), s);
}

#[test]
fn an_unknown_density_model_names_the_key_the_value_and_the_choices() {
    let err = Scene::default()
        .with_keys(&[("gas.density_model".into(), "perfect".into())])
        .unwrap_err()
        .to_string();
    for part in ["density_model", "perfect", "constant", "ideal-gas"] {
        assert!(err.contains(part), "{part} missing from: {err}");
    }
}

#[test]
fn a_restored_compressible_bed_continues_bit_for_bit() {
    let mut s = small_jet_bed();
    s.gas.density_model = GasDensityModel::IdealGas;
    s.validate().unwrap();
    let bed = prepare(&s, Par::Seq).unwrap();
    let mut a = Simulation::try_new(&s, bed.particles, Par::Seq).unwrap();
    for _ in 0..100 {
        let d = a.step().unwrap();
        assert!(d.mass_residual < 1e-9, "{d:?}");
    }
    // The jet's pressure raises the density near the bottom above the outlet's.
    let rho_out = s.gas_density();
    let rho = a.gas().expect("a scene with gas").density();
    assert!(rho.iter().all(|r| r.is_finite() && *r > 0.0));
    assert!(rho[0] > rho_out, "bottom cell {} against {rho_out}", rho[0]);
    let bytes = postcard::to_allocvec(&a.state()).unwrap();
    let state: bed_sim::SimState = postcard::from_bytes(&bytes).unwrap();
    let mut b = Simulation::restore(&s, state, Par::Seq).unwrap();
    for _ in 0..100 {
        assert_eq!(a.step().unwrap(), b.step().unwrap());
    }
    assert_eq!(a.state(), b.state());
}

#[test]
fn a_density_given_directly_is_the_constant_gas_density() {
    let text = Scene::default()
        .to_toml()
        .replace("[gas]\n", "[gas]\ndensity = 0.9\n");
    let s = Scene::from_toml(&text).unwrap();
    assert_eq!(s.gas.density, Some(0.9));
    assert_eq!(s.gas_density(), 0.9);
    assert_eq!(s.gas_density_model(), DensityModel::Constant { rho: 0.9 });
    assert!(s.to_toml().contains("density = 0.9"));
    // Not given: the ideal gas law's at the outlet, and not written.
    let text = Scene::default().to_toml();
    let gas = text
        .split("[gas]\n")
        .nth(1)
        .unwrap()
        .split("\n[")
        .next()
        .unwrap();
    assert!(
        gas.contains("viscosity") && !gas.contains("\ndensity ="),
        "{gas}"
    );
    assert!((Scene::default().gas_density() - 1.2047).abs() < 1e-3);
    let refused = |s: &Scene| match s.validate() {
        Err(bed_sim::SceneError::Range { key, allowed, .. }) => (key, allowed),
        other => panic!("expected a range error, got {other:?}"),
    };
    let mut ideal = s.clone();
    ideal.gas.density_model = GasDensityModel::IdealGas;
    let (key, allowed) = refused(&ideal);
    assert_eq!(key, "gas.density");
    assert!(allowed.contains("constant"), "{allowed}");
    for bad in [0.0, -1.0, 2e3, f64::NAN] {
        let mut b = s.clone();
        b.gas.density = Some(bad);
        assert_eq!(refused(&b).0, "gas.density", "{bad}");
    }
}
