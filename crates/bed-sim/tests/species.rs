//! The particles part of a scene: 3D lattices, random insertion, several species and
//! size distributions. Old scenes read and fill as before bit for bit; every new kind
//! reads, validates and runs a few coupled steps; polydisperse porosity conserves the
//! particle volume; the insertion is deterministic, non-overlapping, inside its region
//! and refuses an over-full region.

mod support;

use bed_sim::{InsertSpec, Particles, Region, Scene, SizeClass, SizeDistribution, SpeciesSpec};
use coupling::{Coupler, CouplingSettings, PorosityScheme};
use support::after_steps;

fn small_bed() -> Scene {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/small_bed.toml"
    ))
    .unwrap();
    Scene::from_toml(&text).unwrap()
}

fn species(name: &str, d: f64, rho: f64) -> SpeciesSpec {
    SpeciesSpec {
        name: name.into(),
        diameter: Some(d),
        size: None,
        density: rho,
        count: None,
        number_fraction: None,
        mass_fraction: None,
    }
}

/// `scene` with its one species written as `[[particles.species]]` of `size`.
fn as_one_species(scene: &Scene, size: Option<SizeDistribution>) -> Scene {
    let mut s = scene.clone();
    let (d, rho) = (s.particles.diameter.take(), s.particles.density.take());
    let mut one = species("beads", d.unwrap(), rho.unwrap());
    if size.is_some() {
        one.diameter = None;
        one.size = size;
    }
    one.number_fraction = Some(1.0);
    s.particles.species = vec![one];
    // Through the file form, so that the TOML reads as it prints.
    Scene::from_toml(&s.to_toml()).unwrap()
}

fn bits(p: &Particles) -> Vec<u64> {
    let mut out = Vec::new();
    for i in 0..p.len() {
        out.extend(
            p.pos[i]
                .iter()
                .chain(&p.vel[i])
                .chain(&p.omega[i])
                .map(|x| x.to_bits()),
        );
        out.push(p.radius[i].to_bits());
        out.push(p.mass[i].to_bits());
    }
    out
}

#[test]
fn an_old_scene_reads_prints_and_fills_as_before() {
    let s = Scene::default();
    let text = s.to_toml();
    for new_key in ["nz", "species", "insert"] {
        assert!(!text.contains(new_key), "{new_key} printed:\n{text}");
    }
    assert_eq!(Scene::from_toml(&text).unwrap(), s);
    let fill = s.initial_fill().unwrap();
    let lattice = s.lattice().build().unwrap();
    assert_eq!(bits(&fill.particles), bits(&lattice));
    assert!(fill.species.iter().all(|&k| k == 0));
    assert_eq!(s.species().unwrap().len(), 1);
}

#[test]
fn one_species_and_distributions_of_width_zero_give_the_bits_of_the_old_form() {
    let old = small_bed();
    let d = old.particles.diameter.unwrap();
    let forms = [
        as_one_species(&old, None),
        as_one_species(
            &old,
            Some(SizeDistribution::Normal {
                mean: d,
                std: 0.0,
                min: 0.5 * d,
                max: d,
            }),
        ),
        as_one_species(&old, Some(SizeDistribution::Uniform { min: d, max: d })),
        as_one_species(
            &old,
            Some(SizeDistribution::Discrete {
                classes: vec![SizeClass {
                    diameter: d,
                    mass_fraction: 1.0,
                }],
            }),
        ),
    ];
    let reference = after_steps(&old, 20);
    for form in &forms {
        assert_eq!(
            bits(&form.initial_fill().unwrap().particles),
            bits(&old.initial_fill().unwrap().particles)
        );
        assert_eq!(bits(&after_steps(form, 20)), bits(&reference));
        assert_eq!(form.cost().dem_substeps, old.cost().dem_substeps);
    }
}

fn binary(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.particles.diameter = None;
    s.particles.density = None;
    let mut small = species("small", 0.002, 2500.0);
    small.mass_fraction = Some(0.5);
    let mut large = species("large", 0.004, 2500.0);
    large.mass_fraction = Some(0.5);
    s.particles.species = vec![small, large];
    s.validate().unwrap();
    s
}

#[test]
fn a_binary_mixture_has_its_mass_fractions_and_runs() {
    let s = binary(&small_bed());
    let fill = s.initial_fill().unwrap();
    let n = fill.particles.len();
    let small = fill.species.iter().filter(|&&k| k == 0).count();
    // Equal masses of 2 and 4 mm beads: eight small ones to one large.
    assert_eq!(n, 300);
    assert!((small as f64 - 300.0 * 8.0 / 9.0).abs() <= 1.0, "{small}");
    for i in 0..n {
        let want = if fill.species[i] == 0 { 0.001 } else { 0.002 };
        assert_eq!(fill.particles.radius[i], want);
    }
    // Mixed through the lattice: both species in the lowest and the highest rows.
    let rows = |lo: f64, hi: f64| {
        let mut seen = [false; 2];
        for i in 0..n {
            let y = fill.particles.pos[i][1];
            if (lo..hi).contains(&y) {
                seen[fill.species[i]] = true;
            }
        }
        seen
    };
    assert_eq!(rows(0.0, 0.03), [true, true]);
    assert_eq!(rows(0.095, 0.13), [true, true]);
    // Deterministic from the seed, and another seed mixes otherwise.
    assert_eq!(s.initial_fill().unwrap(), fill);
    let mut other = s.clone();
    other.particles.seed += 1;
    assert_ne!(other.initial_fill().unwrap().species, fill.species);
    let p = after_steps(&s, 10);
    assert!(p.pos.iter().flatten().all(|x| x.is_finite()));
    assert_eq!(s.species().unwrap()[1].name, "large");
    // Mean heights by species, matched by id: the large ones' mean is theirs.
    let heights = fill.mean_heights(&fill.particles, 2);
    let large: Vec<f64> = (0..n)
        .filter(|&i| fill.species[i] == 1)
        .map(|i| fill.particles.pos[i][1])
        .collect();
    let mean_large = large.iter().sum::<f64>() / large.len() as f64;
    assert!((heights[1] - mean_large).abs() < 1e-12, "{heights:?}");
    assert!(heights[0] > 0.0 && heights[0] < s.bed.height);
    let d32 = s.sauter_diameter();
    assert!(d32 > 0.002 && d32 < 0.004, "{d32}");
}

#[test]
fn size_distributions_read_validate_and_run() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/small_bed.toml"
    ))
    .unwrap();
    let replaced = text
        .replace("diameter = 0.004\n", "")
        .replace("density = 2700.0\n", "");
    for size in [
        r#"size = { distribution = "normal", mean = 0.003, std = 0.0004, min = 0.002, max = 0.004 }"#,
        r#"size = { distribution = "log-normal", mean = 0.003, std = 0.0005, min = 0.002, max = 0.004 }"#,
        r#"size = { distribution = "uniform", min = 0.002, max = 0.004 }"#,
        r#"size = { distribution = "discrete", classes = [{ diameter = 0.002, mass_fraction = 0.3 }, { diameter = 0.004, mass_fraction = 0.7 }] }"#,
    ] {
        let file = format!(
            "{replaced}\n[[particles.species]]\nname = \"beads\"\n{size}\ndensity = 2500.0\ncount = 300\n"
        );
        let s = Scene::from_toml(&file).unwrap_or_else(|e| panic!("{size}: {e}"));
        assert_eq!(Scene::from_toml(&s.to_toml()).unwrap(), s);
        let fill = s.initial_fill().unwrap();
        let r = &fill.particles.radius;
        assert!(r.iter().all(|&r| (0.001..=0.002).contains(&r)), "{size}");
        assert!(r.iter().any(|&x| x != r[0]), "{size}: not polydisperse");
        let p = after_steps(&s, 5);
        assert!(p.pos.iter().flatten().all(|x| x.is_finite()), "{size}");
    }
}

#[test]
fn polydisperse_porosity_conserves_the_particle_volume() {
    let mut s = small_bed();
    s.particles.diameter = None;
    s.particles.density = None;
    let mut beads = species("beads", 0.0, 2500.0);
    beads.diameter = None;
    beads.size = Some(SizeDistribution::LogNormal {
        mean: 0.003,
        std: 0.0006,
        min: 0.0015,
        max: 0.004,
    });
    beads.count = Some(300);
    s.particles.species = vec![beads];
    s.validate().unwrap();
    let p = s.initial_fill().unwrap().particles;
    let grid = bed_sim::Grid::planar(
        s.grid.nx,
        s.grid.ny,
        s.bed.width,
        s.bed.height,
        s.bed.thickness,
    )
    .unwrap();
    let v_particles: f64 = p
        .radius
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    for porosity in [PorosityScheme::CentreCount, PorosityScheme::CloudInCell] {
        let settings = CouplingSettings {
            porosity,
            eps_min: 1e-6,
            ..CouplingSettings::default()
        };
        let coupler = Coupler::try_new(grid, settings).unwrap();
        let mut eps = vec![0.0; grid.cells()];
        coupler.porosity(&p, &mut eps).unwrap();
        let v_solid: f64 = eps.iter().map(|e| (1.0 - e) * grid.cell_volume()).sum();
        assert!(
            (v_solid / v_particles - 1.0).abs() < 1e-12,
            "{porosity:?}: {v_solid} against {v_particles}"
        );
    }
}

fn inserted(scene: &Scene, count: u64, region: Region) -> Scene {
    let mut s = scene.clone();
    s.particles.nx = 0;
    s.particles.ny = 0;
    s.particles.spacing = 0.0;
    s.particles.jitter = 0.0;
    s.particles.insert = Some(InsertSpec {
        count,
        region,
        max_attempts: bed_sim::DEFAULT_MAX_ATTEMPTS,
    });
    s
}

fn region(x: [f64; 2], y: [f64; 2], z: Option<[f64; 2]>) -> Region {
    Region {
        x_min: x[0],
        x_max: x[1],
        y_min: y[0],
        y_max: y[1],
        z_min: z.map(|z| z[0]),
        z_max: z.map(|z| z[1]),
    }
}

/// Checks every particle lies wholly inside `r` (the bed's thickness when no z) and no
/// two overlap.
fn assert_inside_and_apart(p: &Particles, r: &Region, thickness: f64) {
    let (z_min, z_max) = (r.z_min.unwrap_or(0.0), r.z_max.unwrap_or(thickness));
    for i in 0..p.len() {
        let (x, a) = (p.pos[i], p.radius[i]);
        assert!(x[0] - a >= r.x_min && x[0] + a <= r.x_max, "{i}: {x:?}");
        assert!(x[1] - a >= r.y_min && x[1] + a <= r.y_max, "{i}: {x:?}");
        assert!(x[2] - a >= z_min && x[2] + a <= z_max, "{i}: {x:?}");
        for j in 0..i {
            let d2: f64 = (0..3).map(|d| (x[d] - p.pos[j][d]).powi(2)).sum();
            assert!(d2.sqrt() >= a + p.radius[j], "{i} and {j} overlap");
        }
    }
}

#[test]
fn random_insertion_is_deterministic_apart_and_inside_its_region() {
    let r = region([0.005, 0.055], [0.02, 0.2], None);
    let s = binary(&inserted(&small_bed(), 300, r));
    let text = s.to_toml();
    assert!(
        text.contains("[particles.insert]") && !text.contains("spacing"),
        "{text}"
    );
    assert_eq!(Scene::from_toml(&text).unwrap(), s);
    let a = s.initial_fill().unwrap();
    assert_eq!(a.particles.len(), 300);
    assert_eq!(s.initial_fill().unwrap(), a, "the same seed, the same bits");
    assert_inside_and_apart(&a.particles, &r, s.bed.thickness);
    let mut other = s.clone();
    other.particles.seed ^= 1;
    assert_ne!(other.initial_fill().unwrap().particles.pos, a.particles.pos);
    let p = after_steps(&s, 5);
    assert!(p.pos.iter().flatten().all(|x| x.is_finite()));
}

#[test]
fn a_3d_lattice_and_a_3d_insertion_fill_the_thickness() {
    let mut s = small_bed();
    s.bed.thickness = 0.012;
    s.dem.dimension = bed_sim::Dimension::Spatial;
    s.particles.nz = 2;
    s.particles.ny = 10;
    let text = s.to_toml();
    assert!(text.contains("nz = 2"), "{text}");
    let s = Scene::from_toml(&text).unwrap();
    let fill = s.initial_fill().unwrap();
    assert_eq!(fill.particles.len(), 12 * 10 * 2);
    let zs: Vec<f64> = fill.particles.pos.iter().map(|x| x[2]).collect();
    assert!(zs.iter().any(|&z| z < 0.005) && zs.iter().any(|&z| z > 0.005));
    after_steps(&s, 5);
    let mut planar = s.clone();
    planar.dem.dimension = bed_sim::Dimension::Planar;
    let e = planar.validate().unwrap_err().to_string();
    assert!(e.contains("particles.nz") && e.contains("spatial"), "{e}");

    let r = region([0.0, 0.06], [0.0, 0.1], Some([0.0, 0.012]));
    let mut s3 = inserted(&s, 400, r);
    s3.particles.nz = 1;
    s3.validate().unwrap();
    let fill = s3.initial_fill().unwrap();
    assert_inside_and_apart(&fill.particles, &r, s3.bed.thickness);
    after_steps(&s3, 5);
}

#[test]
fn an_over_full_region_is_refused_quickly_with_the_key() {
    let r = region([0.0, 0.02], [0.0, 0.02], None);
    // 100 spheres of 4 mm cover 1.26e-3 m² of a 4e-4 m² square: refused on reading.
    let e = inserted(&small_bed(), 100, r)
        .validate()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("particles.insert.count") && e.contains("100") && e.contains("0.547"),
        "{e}"
    );
    // Below the jamming estimate, but one draw per particle: the insertion gives up.
    let mut s = inserted(&small_bed(), 12, r);
    if let Some(ins) = s.particles.insert.as_mut() {
        ins.max_attempts = 1;
    }
    s.validate().unwrap();
    let e = s.initial_fill().unwrap_err().to_string();
    assert!(
        e.contains("particles.insert.count") && e.contains("max_attempts"),
        "{e}"
    );
}

#[test]
fn bad_species_keys_name_the_key_the_value_and_the_range() {
    let base = binary(&small_bed());
    let error_of = |edit: &dyn Fn(&mut Scene)| {
        let mut s = base.clone();
        edit(&mut s);
        s.validate().unwrap_err().to_string()
    };
    let e = error_of(&|s| s.particles.species[1].density = -1.0);
    assert!(
        e.contains("particles.species.density") && e.contains("-1") && e.contains("large"),
        "{e}"
    );
    let e = error_of(&|s| s.particles.species[0].mass_fraction = Some(0.7));
    assert!(e.contains("mass_fraction") && e.contains("1.2"), "{e}");
    let e = error_of(&|s| s.particles.diameter = Some(0.004));
    assert!(
        e.contains("particles.diameter") && e.contains("absent"),
        "{e}"
    );
    let e = error_of(&|s| s.particles.species[1].name = "small".into());
    assert!(
        e.contains("particles.species.name") && e.contains("another"),
        "{e}"
    );
    let e = error_of(&|s| s.particles.species[1].count = Some(3));
    assert!(e.contains("exactly one of count"), "{e}");
    let e = error_of(&|s| s.particles.species[1].diameter = Some(0.006));
    assert!(
        e.contains("particles.spacing") && e.contains("0.006"),
        "{e}"
    );
    let e = error_of(&|s| {
        s.particles.species[0].diameter = None;
        s.particles.species[0].size = Some(SizeDistribution::Normal {
            mean: 0.003,
            std: -1.0,
            min: 0.002,
            max: 0.004,
        });
    });
    assert!(
        e.contains("particles.species.size.std") && e.contains("small"),
        "{e}"
    );
}

#[test]
fn a_bed_file_of_several_densities_keeps_each_mass() {
    let mut s = binary(&small_bed());
    s.particles.species[1].density = 1000.0;
    s.validate().unwrap();
    let p = s.initial_fill().unwrap().particles;
    let dir = std::env::temp_dir().join(format!("species-bed-{}", std::process::id()));
    let path = dir.join("bed.csv");
    bed_sim::io::write_particles(&path, &p).unwrap();
    let back = bed_sim::io::read_particles(&path, &s).unwrap();
    assert_eq!(bits(&back), bits(&p));
    // One density: the file is as before, without masses.
    let one = small_bed();
    bed_sim::io::write_particles(&path, &one.initial_fill().unwrap().particles).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.lines().next().unwrap().ends_with(",radius_m"));
    let e = bed_sim::io::read_particles(&path, &s)
        .unwrap_err()
        .to_string();
    assert!(e.contains("mass_kg"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_binary_mixture_example_reads_and_validates() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/binary_mixture.toml"
    ))
    .unwrap();
    let s = Scene::from_toml(&text).unwrap();
    let names: Vec<String> = s.species().unwrap().into_iter().map(|s| s.name).collect();
    assert_eq!(names, ["small", "large"]);
    let fill = s.initial_fill().unwrap();
    assert_eq!(fill.particles.len(), 1200);
}

#[test]
fn the_binary_density_example_reads_and_fills_half_of_each() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/binary_density.toml"
    ))
    .unwrap();
    let s = Scene::from_toml(&text).unwrap();
    let species = s.species().unwrap();
    let names: Vec<&str> = species.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["glass", "light"]);
    let fill = s.initial_fill().unwrap();
    assert_eq!(fill.particles.len(), 1200);
    let glass = fill.species.iter().filter(|&&k| k == 0).count();
    assert_eq!(glass, 600, "equal numbers by number_fraction");
    for i in 0..fill.particles.len() {
        let rho = species[fill.species[i]].density;
        let m = rho * std::f64::consts::PI / 6.0 * 0.004f64.powi(3);
        assert!(
            (fill.particles.mass[i] - m).abs() <= 1e-12 * m,
            "particle {i}"
        );
    }
}
