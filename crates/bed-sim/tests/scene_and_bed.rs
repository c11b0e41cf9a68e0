//! Scene validation, and a short coupled run of a small fluidized bed.

mod support;

use bed_sim::InletSpec;
use bed_sim::{Scene, SceneError, Simulation, prepare};
use dem_contact::Par;

#[test]
fn the_seed_scene_validates_and_round_trips() {
    let s = Scene::default();
    s.validate().unwrap();
    let back = Scene::from_toml(&s.to_toml()).unwrap();
    assert_eq!(back, s);
    assert!(
        (s.gas_density() - 1.2047).abs() < 1e-3,
        "{}",
        s.gas_density()
    );
    // The bed key follows the bed-shaping settings only.
    let mut other = s.clone();
    other.coupling.drag = drag_correlations::DragModel::Ehkl;
    other.time.t_end = 20.0;
    assert_eq!(other.bed_key(), s.bed_key());
    other.particles.seed += 1;
    assert_ne!(other.bed_key(), s.bed_key());
}

fn error_of(edit: impl Fn(&mut Scene)) -> String {
    let mut s = Scene::default();
    edit(&mut s);
    s.validate().unwrap_err().to_string()
}

#[test]
fn bad_scenes_name_the_key_the_value_and_the_range() {
    let e = error_of(|s| s.particles.diameter = Some(-0.004));
    assert!(
        e.contains("particles.diameter") && e.contains("-0.004") && e.contains("(0, 1] m"),
        "{e}"
    );
    let e = error_of(|s| s.gas.viscosity = f64::INFINITY);
    assert!(e.contains("gas.viscosity") && e.contains("inf"), "{e}");
    let e = error_of(|s| s.dem.steps_per_collision = 1e30);
    assert!(
        e.contains("dem.steps_per_collision") && e.contains("1000"),
        "{e}"
    );
    let e = error_of(|s| s.particles.nx = usize::MAX);
    assert!(e.contains("particles.nx"), "{e}");
    let e = error_of(|s| s.inlets.push(InletSpec::constant(0.075, 0.1, 5.0)));
    assert!(e.contains("inlets") && e.contains("share"), "{e}");
    let probe = |name: &str, x: f64| bed_sim::Probe {
        name: name.into(),
        x,
        y: 0.1,
        z: None,
    };
    let e = error_of(|s| s.output.probes = vec![probe("a b", 0.05)]);
    assert!(e.contains("output.probes.name") && e.contains("a b"), "{e}");
    let e = error_of(|s| s.output.probes = vec![probe("a", 0.05), probe("a", 0.06)]);
    assert!(e.contains("not used by another probe"), "{e}");
    let e = error_of(|s| s.output.probes = vec![probe("a", 0.2)]);
    assert!(
        e.contains("output.probes.x") && e.contains("inside the bed"),
        "{e}"
    );
    let e = error_of(|s| s.output.vtk_every = 1e-9);
    assert!(
        e.contains("output.vtk_every") && e.contains("fluid_dt"),
        "{e}"
    );
    let e = error_of(|s| s.grid.nx = 60);
    assert!(e.contains("grid.nx/ny") && e.contains("diameter"), "{e}");
    let e = error_of(|s| s.inlets = vec![InletSpec::constant(0.14, 0.16, 48.0)]);
    assert!(e.contains("inlets") && e.contains("bottom wall"), "{e}");
    let e = error_of(|s| s.particles.nx = 40);
    assert!(e.contains("particles.nx") && e.contains("wide"), "{e}");
    let e = error_of(|s| s.time.fluid_dt = 0.0);
    assert!(e.contains("time.fluid_dt"), "{e}");
    let e = error_of(|s| s.coupling.eps_min = 1.5);
    assert!(
        e.contains("coupling.eps_min") && e.contains("(0, 1)"),
        "{e}"
    );
    let e = error_of(|s| {
        if let dem_contact::ContactLaw::Linear(l) = &mut s.contact.law {
            l.restitution = 1.5;
        }
    });
    assert!(e.contains("restitution") && e.contains("(0, 1]"), "{e}");
}

#[test]
fn toml_errors_have_line_and_column_and_unknown_keys_are_refused() {
    let text = Scene::default()
        .to_toml()
        .replace("nx = 15", "nx = 15\ncells_z = 3");
    let e = Scene::from_toml(&text).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, SceneError::Parse(_)) && msg.contains("cells_z") && msg.contains("line"),
        "{msg}"
    );
    let e = Scene::from_toml("[bed]\nwidth = ").unwrap_err().to_string();
    assert!(e.contains("line 2"), "{e}");
}

/// A 6 cm wide, 0.3 m high bed on 10 x 20 mm cells with `rows` rows of 12 particles.
fn small_bed(rows: usize) -> Scene {
    support::small_bed(12, rows)
}

#[test]
fn a_bed_fluidized_above_u_mf_carries_its_weight() {
    // 300 spheres of 4 mm (the seed's particles) in a 6 cm wide, 0.3 m high bed on
    // 10 x 20 mm cells, a uniform 2.6 m/s superficial inflow over the whole bottom
    // (u_mf of these particles is 1.7-1.9 m/s, seed Table 4): a fluidized bed's pressure
    // drop is its weight per area. The seed's Δp is measured between the bottom and top
    // rows of cell centres, so the particles below the bottom row's centres (y < 10 mm,
    // 13 % of this small bed) are not weighed by it: the reference is the weight of the
    // particles above that line, averaged over the same window.
    let mut s = small_bed(25);
    s.inlets = vec![InletSpec::constant(0.0, 0.06, 2.6)];
    s.preparation.t_min = 0.15;
    s.time.t_end = 0.8;
    s.time.t_startup = 0.15;
    s.validate().unwrap();
    let bed = prepare(&s, Par::Seq).unwrap();
    assert!(bed.settled, "the small bed settles");
    let n = bed.particles.len();
    let weight = bed.particles.mass.iter().sum::<f64>() * 9.81 / (0.06 * 0.004);
    let mut sim = Simulation::try_new(&s, bed.particles, Par::Seq).unwrap();
    let mut dp = Vec::new();
    let mut above = Vec::new();
    while sim.time() < s.time.t_end {
        let d = sim.step().unwrap();
        assert!(d.mass_residual < 1e-9);
        if d.t > s.time.t_startup {
            dp.push(d.dp);
            let p = sim.world().particles();
            let w: f64 = (0..p.len())
                .filter(|&i| p.pos[i][1] > 0.01)
                .map(|i| p.mass[i])
                .sum::<f64>()
                * 9.81
                / (0.06 * 0.004);
            above.push(w);
        }
    }
    let (mean, _) = bed_sim::analysis::mean_std(&dp);
    let (w_above, _) = bed_sim::analysis::mean_std(&above);
    assert_eq!(n, 300);
    assert!(
        (mean / w_above - 1.0).abs() < 0.10,
        "dp {mean} Pa vs weight above the bottom row {w_above} Pa"
    );
    assert!(
        mean < weight && mean > 0.75 * weight,
        "dp {mean} Pa vs total weight {weight} Pa"
    );
}

#[test]
fn a_fluid_step_over_the_gas_limit_stops_the_run_unless_adaptive() {
    // The 48 m/s jet over 10 mm cells at a 4e-4 s fluid step: Courant ~2.
    let mut s = small_bed(10);
    s.inlets = vec![InletSpec::constant(0.025, 0.035, 48.0)];
    s.preparation.t_min = 0.01;
    s.preparation.t_max = 0.02;
    s.time.fluid_dt = 4e-4;
    s.validate().unwrap();
    let bed = prepare(&s, Par::Seq).unwrap();
    let mut sim = Simulation::try_new(&s, bed.particles.clone(), Par::Seq).unwrap();
    let e = sim.step().unwrap_err().to_string();
    assert!(e.contains("limit") && e.contains("Courant"), "{e}");
    s.time.adaptive_gas_dt = true;
    let mut sim = Simulation::try_new(&s, bed.particles, Par::Seq).unwrap();
    for _ in 0..20 {
        let d = sim.step().unwrap();
        assert!(d.gas_substeps >= 2, "{}", d.gas_substeps);
        assert!(d.mass_residual < 1e-9);
        assert!(d.dp.is_finite());
    }
}

#[test]
fn a_restored_state_continues_bit_for_bit() {
    // Fluidized with a jet so contacts, history and the gas all change; the state goes
    // through postcard (the checkpoint format) on the way.
    let mut s = small_bed(10);
    s.inlets = vec![InletSpec::constant(0.025, 0.035, 20.0)];
    s.preparation.t_min = 0.05;
    s.preparation.t_max = 0.1;
    s.validate().unwrap();
    let bed = prepare(&s, Par::Seq).unwrap();
    let mut a = Simulation::try_new(&s, bed.particles, Par::Seq).unwrap();
    for _ in 0..300 {
        a.step().unwrap();
    }
    let bytes = postcard::to_allocvec(&a.state()).unwrap();
    let state: bed_sim::SimState = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(state, a.state());
    let mut b = Simulation::restore(&s, state, Par::Seq).unwrap();
    for _ in 0..700 {
        let da = a.step().unwrap();
        let db = b.step().unwrap();
        assert_eq!(da, db);
    }
    assert_eq!(a.state(), b.state());
    assert!(
        a.world().neighbour_builds() > 1,
        "the list was rebuilt on the way"
    );
}

#[test]
fn keys_are_set_by_their_dotted_names_and_unknown_ones_are_listed() {
    let mut s = Scene::default();
    s.set("contact.k_n", "1.28e6").unwrap();
    s.set("coupling.drag.model", "ehkl").unwrap();
    s.set("inlets.0.velocity", "30").unwrap();
    s.set("grid.nx", "30").unwrap();
    assert_eq!(s.coupling.drag, drag_correlations::DragModel::Ehkl);
    assert_eq!(s.inlet_face_velocity(0, 0.0), 30.0);
    assert_eq!(s.grid.nx, 30);
    match s.contact.law {
        dem_contact::ContactLaw::Linear(l) => assert_eq!(l.k_n, 1.28e6),
        _ => panic!("still linear"),
    }
    let e = s.set("contact.kn", "1").unwrap_err().to_string();
    assert!(
        e.contains("contact.kn") && e.contains("contact.k_n") && e.contains("time.t_end"),
        "{e}"
    );
    let e = s.set("grid.nx", "1.5").unwrap_err().to_string();
    assert!(e.contains("whole number"), "{e}");
    let e = s.set("time.fluid_dt", "0").unwrap_err().to_string();
    assert!(e.contains("time.fluid_dt"), "{e}");
    let before = s.clone();
    assert!(s.set("time.t_end", "inf").is_err());
    assert_eq!(s, before, "a refused key leaves the scene as it was");
}

#[test]
fn a_prepared_bed_fluidized_with_its_contacts_keeps_its_springs() {
    // The preparation's tangential springs hold the settled bed (friction 0.3): with
    // `preparation.keep_contacts` the run starts with every one of them, without it
    // from zero.
    let mut s = small_bed(10);
    s.inlets = vec![InletSpec::constant(0.025, 0.035, 20.0)];
    s.preparation.t_min = 0.1;
    s.preparation.t_max = 0.3;
    s.preparation.keep_contacts = true;
    s.validate().unwrap();
    let bed = prepare(&s, Par::Seq).unwrap();
    let size = [s.bed.width, s.bed.height, s.bed.thickness];
    let settings = dem_contact::WorldSettings::new(s.contact.law, s.dem.dimension);
    let mut prepared = dem_contact::World::try_new(
        bed.state.particles().clone(),
        dem_contact::Wall::boxed([0.0; 3], size),
        settings,
    )
    .unwrap();
    prepared.restore(bed.state.clone()).unwrap();
    let springs = prepared.tangential_energy();
    assert!(springs > 0.0, "the settled bed holds no spring: {springs}");
    let kept = Simulation::try_new_with_contacts(&s, bed.state.clone(), Par::Seq).unwrap();
    assert_eq!(kept.world().tangential_energy(), springs);
    assert_eq!(kept.world().elastic_energy(), prepared.elastic_energy());
    // Rebuilt from positions, the springs start again from the one step of tangential
    // slip the first force evaluation records (about 1 % of the settled bed's store).
    let reset = Simulation::try_new(&s, bed.particles, Par::Seq).unwrap();
    let fresh = reset.world().tangential_energy();
    assert!(fresh < 0.05 * springs, "{fresh} J against {springs} J");
    // And the kept bed runs on.
    let mut kept = kept;
    for _ in 0..50 {
        assert!(kept.step().unwrap().dp.is_finite());
    }
}

#[test]
fn a_bed_inside_its_walls_has_no_particle_outside_the_gas_grid() {
    // The count is the coupling's (`Stencils::outside`, tested with centres outside in
    // coupling's tests/misuse.rs); a bed cannot be built with a centre beyond a wall, so
    // here it must read 0 on every step of a bed pressed on its walls by the jet.
    let mut s = small_bed(4);
    s.inlets = vec![InletSpec::constant(0.025, 0.035, 20.0)];
    s.preparation.t_min = 0.01;
    s.preparation.t_max = 0.05;
    let bed = prepare(&s, Par::Seq).unwrap();
    let mut sim = Simulation::try_new(&s, bed.particles, Par::Seq).unwrap();
    for _ in 0..50 {
        assert_eq!(sim.step().unwrap().particles_outside_grid, 0);
    }
}

#[test]
fn the_pressure_drop_is_a_pair_of_row_probes() {
    let mut s = small_bed(10);
    s.inlets = vec![InletSpec::constant(0.025, 0.035, 20.0)];
    s.preparation.t_min = 0.01;
    s.preparation.t_max = 0.05;
    let bed = prepare(&s, Par::Seq).unwrap();
    let dp_of = |s: &Scene| {
        let mut sim = Simulation::try_new(s, bed.particles.clone(), Par::Seq).unwrap();
        (0..20)
            .map(|_| sim.step().unwrap().dp)
            .collect::<Vec<f64>>()
    };
    let default = dp_of(&s);
    // The bottom and top rows' centres of the 15 rows of 20 mm, named by height.
    let mut rows = s.clone();
    rows.output.dp_rows = Some([0.01, 0.29]);
    assert_eq!(dp_of(&rows), default);
    // The lower half of the bed only: the bed's weight lies mostly below 0.15 m.
    rows.output.dp_rows = Some([0.01, 0.15]);
    let lower = dp_of(&rows);
    assert!(
        lower
            .iter()
            .zip(&default)
            .all(|(a, b)| a.is_finite() && a != b)
    );
    let e = error_of(|s| s.output.dp_rows = Some([0.2, 0.1]));
    assert!(
        e.contains("output.dp_rows") && e.contains("lower cell row"),
        "{e}"
    );
    let e = error_of(|s| s.output.dp_rows = Some([0.0, 5.0]));
    assert!(e.contains("output.dp_rows.1") && e.contains('5'), "{e}");
}

/// `particles.spacing_y` spreads the lattice's rows apart: the seed's scene has 80 rows
/// over its 0.9 m (§3.1: the lattice fills the container) while the columns keep their
/// 5 mm; unset, the rows are `spacing` apart and fill 0.4 m, and the key is not written
/// (so older scenes keep their bed key); too close or too high rows are refused with
/// the key named.
#[test]
fn the_lattice_rows_fill_the_container_with_spacing_y() {
    let seed = Scene::default();
    assert_eq!(seed.particles.spacing_y, Some(0.9 / 80.0));
    let mut short = Scene::default();
    short.particles.spacing_y = None;
    short.validate().unwrap();
    let (a, b) = (
        short.lattice().build().unwrap(),
        seed.lattice().build().unwrap(),
    );
    let top = |p: &dem_contact::Particles| p.pos.iter().map(|x| x[1]).fold(0.0, f64::max);
    let right = |p: &dem_contact::Particles| p.pos.iter().map(|x| x[0]).fold(0.0, f64::max);
    assert!(
        top(&a) < 0.4 && top(&b) > 0.89 && top(&b) < 0.9,
        "{} {}",
        top(&a),
        top(&b)
    );
    assert_eq!(right(&a), right(&b), "the columns are not moved");
    assert_ne!(
        seed.bed_key(),
        short.bed_key(),
        "another lattice, another bed"
    );
    assert!(!short.to_toml().contains("spacing_y") && seed.to_toml().contains("spacing_y"));
    let e = error_of(|s| s.particles.spacing_y = Some(0.003));
    assert!(
        e.contains("particles.spacing_y") && e.contains("0.003"),
        "{e}"
    );
    let e = error_of(|s| s.particles.spacing_y = Some(0.012));
    assert!(e.contains("particles.ny") && e.contains("high"), "{e}");
    let e = error_of(|s| s.particles.spacing_y = Some(f64::NAN));
    assert!(e.contains("particles.spacing_y"), "{e}");
}
