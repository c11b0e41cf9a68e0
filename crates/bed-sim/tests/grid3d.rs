//! A gas grid with several cells through the thickness (`grid.nz > 1`): read, validated,
//! run, written and checkpointed as the pseudo-2D one; `nz = 1` is the pseudo-2D grid
//! bit for bit; porosity conserves the particles' volume; a 3D bed fluidized through a
//! uniform distributor carries its weight.

mod support;

use bed_sim::vtk::{VtkFormat, read_array, write_gas_vti};
use bed_sim::{Dimension, InletSpec, Par, Particles, Probe, Scene, Simulation, prepare};

/// The start lattice's particles of `s` (unsettled: enough for the grid's bookkeeping).
fn fill(s: &Scene) -> Particles {
    s.initial_fill().expect("the lattice fills").particles
}

fn error_of(edit: impl FnOnce(&mut Scene)) -> String {
    let mut s = column_3d(1.0);
    edit(&mut s);
    s.validate().expect_err("refused").to_string()
}

#[test]
fn a_3d_grid_scene_reads_validates_and_runs_with_finite_values() {
    let s = column_3d(1.0);
    let text = s.to_toml();
    assert!(text.contains("nz = 3"), "{text}");
    let back = Scene::from_toml(&text).unwrap();
    assert_eq!(back, s);
    let mut sim = Simulation::try_new(&back, fill(&back), Par::Seq).unwrap();
    let g = *sim.gas().expect("a scene with gas").grid();
    assert_eq!((g.n, g.dims), ([3, 15, 3], 3));
    assert_eq!(g.h.map(|h| (h * 1e6).round()), [1e4; 3], "10 mm cubes");
    for _ in 0..20 {
        let d = sim.step().unwrap();
        assert!(d.dp.is_finite() && d.mass_residual < 1e-9, "{d:?}");
    }
    let gas = sim.gas().expect("a scene with gas");
    assert!(gas.pressure().iter().all(|p| p.is_finite()));
    for d in 0..3 {
        assert_eq!(gas.velocity(d).len(), g.faces(d));
        assert!(
            gas.velocity(d).iter().all(|u| u.is_finite()),
            "component {d}"
        );
    }
    // The particles fall through the thickness as well: the gas they push aside moves
    // along z too (it has no z velocity on a pseudo-2D grid).
    assert!(gas.velocity(2).iter().any(|&w| w != 0.0));
    let p = sim.world().particles();
    assert!(p.pos.iter().flatten().all(|x| x.is_finite()));
}

#[test]
fn porosity_on_the_3d_grid_conserves_the_particle_volume() {
    let s = column_3d(1.0);
    let p = fill(&s);
    let sim = Simulation::try_new(&s, p.clone(), Par::Seq).unwrap();
    let g = sim.gas().expect("a scene with gas").grid();
    let eps = sim.porosity().expect("a scene with gas");
    assert_eq!(eps.len(), 3 * 15 * 3);
    // The 5 mm lattice of 4 mm spheres is 27 % solid: no cell reaches the floor.
    let floor = s.coupling.eps_min;
    assert!(eps.iter().all(|&e| e > floor), "{eps:?}");
    let solid: f64 = eps.iter().map(|e| (1.0 - e) * g.cell_volume()).sum();
    let particles: f64 = p
        .radius
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    assert!(
        (solid / particles - 1.0).abs() < 1e-12,
        "cells hold {solid} m^3, the particles are {particles} m^3"
    );
    // Every layer of cells through the thickness holds particles.
    for k in 0..3 {
        let layer: f64 = (0..g.cells())
            .filter(|&c| g.ijk(c)[2] == k)
            .map(|c| 1.0 - eps[c])
            .sum();
        assert!(layer > 0.0, "layer {k}");
    }
}

/// `small_bed.toml` (a planar scene without `grid.nz`) with `nz = 1` written into its
/// `[grid]`.
fn small_bed_texts() -> (String, String) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/small_bed.toml"
    ))
    .unwrap();
    assert!(!text.contains("nz"), "the file has no nz key");
    let explicit = text.replace(
        "[grid]\nnx = 6\nny = 15\n",
        "[grid]\nnx = 6\nny = 15\nnz = 1\n",
    );
    assert_ne!(explicit, text);
    (text, explicit)
}

#[test]
fn nz_1_written_explicitly_is_the_scene_without_the_key_bit_for_bit() {
    let (text, explicit) = small_bed_texts();
    let (a, b) = (
        Scene::from_toml(&text).unwrap(),
        Scene::from_toml(&explicit).unwrap(),
    );
    assert_eq!(a, b);
    assert_eq!(a.bed_key(), b.bed_key());
    assert_eq!(a.to_toml(), b.to_toml());
    assert!(!a.to_toml().contains("nz = 1"), "nz = 1 is not written");
    let mut sa = Simulation::try_new(&a, fill(&a), Par::Seq).unwrap();
    let mut sb = Simulation::try_new(&b, fill(&b), Par::Seq).unwrap();
    assert_eq!(
        sa.gas().expect("a scene with gas").grid().dims,
        2,
        "one cell through z is the planar grid"
    );
    for _ in 0..50 {
        let (da, db) = (sa.step().unwrap(), sb.step().unwrap());
        assert_eq!(da.dp.to_bits(), db.dp.to_bits());
    }
    assert_eq!(sa.state(), sb.state());
    let bits = |s: &Simulation| -> Vec<u64> {
        s.gas()
            .expect("a scene with gas")
            .pressure()
            .iter()
            .map(|p| p.to_bits())
            .collect()
    };
    assert_eq!(bits(&sa), bits(&sb));
}

#[test]
fn bad_grid_nz_values_are_refused_naming_the_key_value_and_range() {
    let e = error_of(|s| s.grid.nz = 0);
    assert!(e.contains("grid.nz = 0") && e.contains("1 to 4096"), "{e}");
    // 3 mm cells through the thickness, thinner than the 4 mm spheres.
    let e = error_of(|s| s.grid.nz = 10);
    assert!(
        e.contains("grid.nz") && e.contains("0.0030 m cells") && e.contains("at most 7 cells"),
        "{e}"
    );
    // Across the width the 3D grid is held to the same rule.
    let e = error_of(|s| s.grid.nx = 10);
    assert!(e.contains("grid.nx/ny") && e.contains("diameter"), "{e}");
    let e = error_of(|s| {
        s.dem.dimension = Dimension::Planar;
        s.particles.nz = 1;
    });
    assert!(
        e.contains("grid.nz = 3") && e.contains("planar") && e.contains("spatial"),
        "{e}"
    );
    let e = error_of(|s| {
        s.output.probes = vec![Probe {
            name: "deep".into(),
            x: 0.01,
            y: 0.01,
            z: Some(0.05),
        }]
    });
    assert!(
        e.contains("output.probes.z = 0.05") && e.contains("[0, 0.03]"),
        "{e}"
    );
    // An inlet's z extent is validated against the thickness (tests/inlet_depth.rs has
    // the rest).
    let text = column_3d(1.0)
        .to_toml()
        .replace("[[inlets]]\n", "[[inlets]]\nz_min = -0.01\n");
    let e = Scene::from_toml(&text).unwrap_err().to_string();
    assert!(e.contains("inlets.z_min = -0.01"), "{e}");
}

#[test]
fn a_3d_probe_samples_the_cell_at_its_depth() {
    let mut s = column_3d(1.0);
    let probe = |name: &str, z| Probe {
        name: name.into(),
        x: 0.015,
        y: 0.005,
        z,
    };
    s.output.probes = vec![probe("mid", None), probe("front", Some(0.001))];
    s.validate().unwrap();
    let text = s.to_toml();
    assert_eq!(Scene::from_toml(&text).unwrap(), s);
    let g = s.gas_grid().unwrap();
    let cell = |p: &Probe| g.ijk(g.locate(p.point(s.bed.thickness)));
    assert_eq!(cell(&s.output.probes[0]), [1, 0, 1]);
    assert_eq!(cell(&s.output.probes[1]), [1, 0, 0]);
}

#[test]
fn a_3d_run_writes_its_snapshots_csv_summary_and_a_checkpoint_that_resumes_bit_for_bit() {
    let mut s = column_3d(1.0);
    s.time.t_end = 2e-4;
    s.output.vtk_every = 1e-4;
    s.output.checkpoint_every = 1e-4;
    s.output.diagnostics_every = 5;
    s.output.probes = vec![Probe {
        name: "low".into(),
        x: 0.015,
        y: 0.005,
        z: Some(0.025),
    }];
    let dir = std::env::temp_dir().join(format!("fluidbed-grid3d-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let bed = bed_sim::PackedBed {
        particles: fill(&s),
        source: "the start lattice".into(),
        contacts: None,
    };
    let whole = bed_sim::run_scene(&s, bed.clone(), Some(&dir), Par::Seq, |_, _| {}).unwrap();
    assert!(whole.dp_mean_pa.is_finite());
    let snapshots = bed_sim::vtk::read_pvd(&dir.join("gas.pvd")).unwrap();
    assert_eq!(snapshots.len(), 3, "at 0, 1e-4 and 2e-4 s: {snapshots:?}");
    let vti = dir.join(&snapshots[1].1);
    let text = String::from_utf8_lossy(&std::fs::read(&vti).unwrap()).into_owned();
    assert!(text.contains("WholeExtent=\"0 3 0 15 0 3\""), "{text:.400}");
    assert_eq!(read_array(&vti, "eps_g").unwrap().len(), 135);
    assert_eq!(read_array(&vti, "u_g").unwrap().len(), 3 * 135);
    let probes = std::fs::read_to_string(dir.join("probes.csv")).unwrap();
    assert!(probes.lines().count() >= 2, "{probes}");

    // Stopped halfway and resumed: the same end state as the run never stopped.
    let half = dir.with_extension("half");
    let _ = std::fs::remove_dir_all(&half);
    let mut first = s.clone();
    first.time.t_end = 1e-4;
    bed_sim::run_scene(&first, bed, Some(&half), Par::Seq, |_, _| {}).unwrap();
    let resumed = bed_sim::resume_run(&half, Some(2e-4), Par::Seq, |_, _| {}).unwrap();
    assert_eq!(resumed.dp_mean_pa.to_bits(), whole.dp_mean_pa.to_bits());
    let dp = |d: &std::path::Path| std::fs::read_to_string(d.join("pressure_drop.csv")).unwrap();
    assert_eq!(dp(&half), dp(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&half).unwrap();
}

#[test]
fn a_gas_snapshot_of_a_3d_grid_is_a_structured_grid_of_nz_layers() {
    let s = column_3d(1.0);
    let sim = Simulation::try_new(&s, fill(&s), Par::Seq).unwrap();
    let dir = std::env::temp_dir().join(format!("fluidbed-grid3d-vti-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let vti = dir.join("g.vti");
    write_gas_vti(&vti, sim.gas().expect("a scene with gas"), VtkFormat::Ascii).unwrap();
    let text = std::fs::read_to_string(&vti).unwrap();
    assert!(
        text.contains("WholeExtent=\"0 3 0 15 0 3\"")
            && text.contains("Spacing=\"0.01 0.01 0.01\""),
        "{text:.400}"
    );
    assert_eq!(
        read_array(&vti, "p").unwrap(),
        sim.gas().expect("a scene with gas").pressure()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_uniform_distributor_3d_bed_above_u_mf_carries_its_weight() {
    // 288 of the seed's 4 mm spheres in the 30 x 30 mm column, a uniform 3.0 m/s
    // superficial inflow: u_mf of these spheres is 1.70-1.84 m/s by Ergun at a packed
    // porosity of 0.40-0.42 (1.77 m/s by Wen-Yu). A fluidized bed's pressure drop is its
    // weight per area. Δp is measured between the bottom and top rows of cell centres,
    // so the reference is the weight of the particles above the bottom row's centres
    // (y > 5 mm), averaged over the same window.
    let mut s = column_3d(3.0);
    // A longer fluid step and softer springs than the seed's, so that 0.6 s of bed time
    // is a few thousand steps: the drag is held for 1e-4 s, far inside the particles'
    // relaxation time (validated), and the gas Courant number stays below 0.1.
    s.time.fluid_dt = 1e-4;
    s.contact.law = match s.contact.law {
        bed_sim::ContactLaw::Linear(mut l) => {
            l.k_n = 1.28e4;
            bed_sim::ContactLaw::Linear(l)
        }
        other => other,
    };
    s.preparation.t_min = 0.1;
    s.time.t_end = 0.6;
    s.time.t_startup = 0.15;
    s.validate().unwrap();
    let bed = prepare(&s, Par::Seq).unwrap();
    assert!(bed.settled, "the small bed settles");
    let area = s.bed.width * s.bed.thickness;
    let weight = s.weight_per_area(bed.particles.mass.iter().sum::<f64>());
    let mut sim = Simulation::try_new(&s, bed.particles, Par::Seq).unwrap();
    let y_bottom = 0.5 * sim.gas().expect("a scene with gas").grid().h[1];
    let (mut dp, mut above) = (Vec::new(), Vec::new());
    while sim.time() < s.time.t_end - 0.5 * s.time.fluid_dt {
        let d = sim.step().unwrap();
        assert!(d.mass_residual < 1e-9 && d.dp.is_finite(), "{d:?}");
        if d.t > s.time.t_startup {
            dp.push(d.dp);
            let p = sim.world().particles();
            let m: f64 = (0..p.len())
                .filter(|&i| p.pos[i][1] > y_bottom)
                .map(|i| p.mass[i])
                .sum();
            above.push(m * 9.81 / area);
        }
    }
    let (mean, std) = bed_sim::analysis::mean_std(&dp);
    let (w_above, _) = bed_sim::analysis::mean_std(&above);
    eprintln!(
        "dp {mean} ± {std} Pa over {} steps; weight above the bottom row {w_above} Pa, whole bed {weight} Pa; bed height {}",
        dp.len(),
        sim.bed_height()
    );
    assert!(
        (mean / w_above - 1.0).abs() < 0.10,
        "dp {mean} Pa vs weight above the bottom row {w_above} Pa"
    );
    assert!(mean < weight, "dp {mean} Pa vs total weight {weight} Pa");
}

#[test]
fn the_3d_uniform_bed_example_reads_and_validates() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/bed3d_uniform.toml"
    ))
    .unwrap();
    let s = Scene::from_toml(&text).unwrap();
    assert!(s.grid.nx >= 4 && s.grid.nz >= 4, "{:?}", s.grid);
    assert_eq!(s.dem.dimension, Dimension::Spatial);
    let g = s.gas_grid().unwrap();
    assert_eq!(g.dims, 3);
    let n = s.initial_fill().unwrap().particles.len();
    assert!((1000..=5000).contains(&n), "{n} particles");
    // One inlet over the whole bottom: a uniform distributor.
    assert_eq!(s.inlets.len(), 1);
    assert_eq!((s.inlets[0].x_min, s.inlets[0].x_max), (0.0, s.bed.width));
}

/// [`support::column_3d`] with a uniform distributor (the whole bottom) blowing
/// `superficial` m/s.
fn column_3d(superficial: f64) -> Scene {
    support::column_3d(InletSpec::constant(0.0, 0.03, superficial))
}
