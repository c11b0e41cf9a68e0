//! A scene without gas (`gas.enabled = false`): the DEM alone, bit for bit what a bare
//! `dem_contact::World` of the same settings computes (nothing of the gas or the
//! coupling touches the particles), its run folder without gas files, resumable, and
//! the keys that need gas refused.

mod support;

use bed_sim::{PackedBed, Par, Probe, Scene, SceneError, Simulation, World};
use dem_contact::{Wall, WorldSettings};

/// The small test bed (12 × 10 spheres on a 5 mm lattice) with no gas and no inlet.
fn gas_free(t_end: f64) -> Scene {
    let mut s = support::small_bed(12, 10);
    s.gas.enabled = false;
    s.inlets.clear();
    s.time.t_end = t_end;
    s.time.t_startup = 0.0;
    s
}

fn lattice(s: &Scene) -> PackedBed {
    PackedBed {
        particles: s.initial_fill().expect("the fill").particles,
        source: "the start lattice".into(),
        contacts: None,
    }
}

/// The bits of every particle's position, velocity and spin, in id order.
fn bits(p: &bed_sim::Particles) -> Vec<u64> {
    let p = bed_sim::in_id_order(p);
    (0..p.len())
        .flat_map(|i| p.pos[i].into_iter().chain(p.vel[i]).chain(p.omega[i]))
        .map(f64::to_bits)
        .collect()
}

#[test]
fn a_scene_without_gas_is_the_bare_dem_bit_for_bit() {
    let s = gas_free(0.01);
    let fill = s.initial_fill().unwrap().particles;
    let mut sim = Simulation::try_new(&s, fill.clone(), Par::Seq).unwrap();
    assert!(sim.gas().is_none() && sim.porosity().is_none());
    assert!(sim.drag_coefficients().is_empty());
    // The same world built by hand: the scene's contact law, integrator, gravity,
    // skin and walls, its step the fluid step cut as bed-sim cuts it.
    let mut settings = WorldSettings::new(s.contact.law, s.dem.dimension)
        .with_integrator(s.dem.integrator)
        .with_gravity(s.gravity);
    settings.skin_fraction = s.dem.skin_fraction;
    let walls = Wall::boxed([0.0; 3], [s.bed.width, s.bed.height, s.bed.thickness]);
    let mut bare = World::try_new(fill, walls, settings).unwrap();
    let n = sim.substeps();
    bare.set_dt(s.time.fluid_dt / n as f64).unwrap();
    let steps = (s.time.t_end / s.time.fluid_dt).round() as u64;
    for _ in 0..steps {
        let d = sim.step().unwrap();
        assert_eq!(
            (d.dp, d.gas_substeps, d.mass_residual),
            (0.0, 0, 0.0),
            "no gas, no pressure"
        );
    }
    bare.advance(steps * n as u64, Par::Seq).unwrap();
    assert_eq!(bits(sim.world().particles()), bits(bare.particles()));
    // The bed fell: the DEM did move it.
    let fill = s.initial_fill().unwrap().particles;
    assert_ne!(bits(sim.world().particles()), bits(&fill));
}

#[test]
fn its_run_folder_has_no_gas_files_and_resumes_bit_for_bit() {
    let mut s = gas_free(4e-3);
    s.output.vtk_every = 2e-3;
    s.output.checkpoint_every = 2e-3;
    s.output.diagnostics_every = 10;
    let root = std::env::temp_dir().join(format!("fluidbed-gas-free-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let whole = root.join("whole");
    let summary = bed_sim::run_scene(&s, lattice(&s), Some(&whole), Par::Seq, |_, _| {}).unwrap();
    for absent in ["pressure_drop.csv", "gas.pvd", "averages.vti", "probes.csv"] {
        assert!(!whole.join(absent).exists(), "{absent} written without gas");
    }
    for present in [
        "diagnostics.csv",
        "particles.pvd",
        "checkpoint.bin",
        "summary.json",
    ] {
        assert!(whole.join(present).exists(), "{present} missing");
    }
    let vtk: Vec<_> = std::fs::read_dir(whole.join("vtk")).unwrap().collect();
    assert_eq!(vtk.len(), 3, "particle snapshots at 0, 2 and 4 ms only");
    assert_eq!((summary.dp_mean_pa, summary.dp_std_pa), (0.0, 0.0));
    assert_eq!(summary.frequency_hz, None);
    assert!(
        summary.frequency_note.contains("no gas"),
        "{}",
        summary.frequency_note
    );
    let ledger = summary.ledger.as_ref().unwrap();
    assert!(!ledger.active.gas && !ledger.active.gas_substepping);
    assert_eq!(ledger.active.drag_model, None);
    assert!(!ledger.active.outputs.iter().any(|f| f.contains("pressure")));
    assert_eq!(ledger.gas_courant_max, 0.0);

    // Stopped halfway and resumed: the same particles and diagnostics.
    let half = root.join("half");
    let mut first = s.clone();
    first.time.t_end = 2e-3;
    bed_sim::run_scene(&first, lattice(&s), Some(&half), Par::Seq, |_, _| {}).unwrap();
    bed_sim::resume_run(&half, Some(4e-3), Par::Seq, |_, _| {}).unwrap();
    let read = |d: &std::path::Path, f: &str| std::fs::read(d.join(f)).unwrap();
    assert_eq!(
        read(&half, "final_particles.csv"),
        read(&whole, "final_particles.csv")
    );
    assert_eq!(
        read(&half, "diagnostics.csv"),
        read(&whole, "diagnostics.csv")
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn what_needs_gas_is_refused_in_a_scene_without_it() {
    let key_of = |s: &Scene| match s.validate() {
        Err(SceneError::Range { key, allowed, .. }) => {
            assert!(allowed.contains("gas.enabled = false"), "{allowed}");
            key
        }
        other => panic!("expected a range error, got {other:?}"),
    };
    let mut inlet = gas_free(0.01);
    inlet.inlets = support::small_jet_bed(12, 10, 10.0).inlets;
    assert_eq!(key_of(&inlet), "inlets");
    let mut probe = gas_free(0.01);
    probe.output.probes = vec![Probe {
        name: "low".into(),
        x: 0.03,
        y: 0.01,
        z: None,
    }];
    assert_eq!(key_of(&probe), "output.probes");
    let mut rows = gas_free(0.01);
    rows.output.dp_rows = Some([0.01, 0.2]);
    assert_eq!(key_of(&rows), "output.dp_rows");
    assert!(gas_free(0.01).validate().is_ok());
    // The key reads from a scene file and defaults to gas.
    let text = gas_free(0.01).to_toml();
    assert!(text.contains("enabled = false"), "{text}");
    assert_eq!(Scene::from_toml(&text).unwrap(), gas_free(0.01));
    // A scene file that lists no inlets at all reads as none.
    let unlisted: String = text
        .lines()
        .filter(|l| !l.starts_with("inlets"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(!unlisted.contains("inlets"), "{unlisted}");
    assert_eq!(Scene::from_toml(&unlisted).unwrap(), gas_free(0.01));
    assert!(Scene::default().gas.enabled);
}
