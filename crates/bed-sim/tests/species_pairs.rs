//! Contact parameters per pair of species (`[[contact.pairs]]`) and the per-species
//! output (`species.csv`): pairs read, validate and key the packed bed; a pair equal to
//! `[contact]` changes no bit; the DEM step follows the fastest pair; a run of two
//! species writes each species' mean height at the diagnostics' cadence, and a run
//! killed and resumed writes the same file as one never stopped.

use bed_sim::{ContactPair, PackedBed, Par, Particles, Scene, Simulation, SpeciesSpec};

mod support;

fn species(name: &str, d: f64, rho: f64) -> SpeciesSpec {
    SpeciesSpec {
        name: name.into(),
        diameter: Some(d),
        size: None,
        density: rho,
        count: None,
        number_fraction: Some(0.5),
        mass_fraction: None,
    }
}

/// A small bed of `cols × rows` 4 mm sites holding glass (4 mm, 2500 kg/m³) and
/// polymer (3 mm, 1000 kg/m³) beads, half of each by number.
fn two_species(cols: usize, rows: usize) -> Scene {
    let mut s = support::small_jet_bed(cols, rows, 20.0);
    s.particles.diameter = None;
    s.particles.density = None;
    s.particles.species = vec![
        species("glass", 0.004, 2500.0),
        species("polymer", 0.003, 1000.0),
    ];
    s.validate().unwrap();
    s
}

fn pair(a: &str, b: &str) -> ContactPair {
    ContactPair {
        species: [a.into(), b.into()],
        k_n: None,
        restitution: None,
        friction: None,
        k_t_ratio: None,
        tangential_damping: None,
    }
}

fn error(s: &Scene) -> String {
    s.validate().unwrap_err().to_string()
}

#[test]
fn contact_pairs_read_print_and_are_validated_with_the_key() {
    let mut s = two_species(6, 4);
    let mut gp = pair("glass", "polymer");
    gp.restitution = Some(0.7);
    gp.friction = Some(0.2);
    s.contact.pairs = vec![gp];
    let text = s.to_toml();
    assert!(text.contains("[[contact.pairs]]"), "{text}");
    assert_eq!(Scene::from_toml(&text).unwrap(), s);
    let laws = s.contact_pairs().unwrap();
    assert_eq!(laws.len(), 1);
    assert_eq!(laws[0].0, [0, 1]);
    assert_eq!(s.pair_law(1, 0).unwrap(), laws[0].1);
    assert_eq!(s.pair_law(1, 1).unwrap(), s.contact.law);

    // An unknown name lists the species.
    let mut bad = s.clone();
    bad.contact.pairs[0].species[1] = "steel".into();
    let e = error(&bad);
    assert!(
        e.contains("contact.pairs.species") && e.contains("steel") && e.contains("glass, polymer"),
        "{e}"
    );
    // A pair twice, in the other order.
    let mut twice = s.clone();
    twice.contact.pairs.push(pair("polymer", "glass"));
    let e = error(&twice);
    assert!(e.contains("at most once"), "{e}");
    // A value out of range names its key.
    let mut range = s.clone();
    range.contact.pairs[0].restitution = Some(1.5);
    let e = error(&range);
    assert!(
        e.contains("contact.pairs.restitution") && e.contains("1.5") && e.contains("(0, 1]"),
        "{e}"
    );
    // A key the law does not have per pair.
    let mut hertz = s.clone();
    hertz.contact.law = bed_sim::ContactLaw::HertzMindlin(dem_contact::HertzMindlin {
        youngs_modulus: 1e8,
        poisson_ratio: 0.3,
        restitution: 0.9,
        friction: 0.3,
    });
    hertz.contact.pairs[0].k_n = Some(1e5);
    let e = error(&hertz);
    assert!(
        e.contains("contact.pairs.k_n") && e.contains("hertz-mindlin"),
        "{e}"
    );
    // An unknown key in a pair.
    let e = Scene::from_toml(&text.replace("friction = 0.2", "frictoin = 0.2")).unwrap_err();
    assert!(e.to_string().contains("frictoin"), "{e}");

    // The pairs shape the packed bed: part of its key, which is unchanged without them.
    let plain = two_species(6, 4);
    assert_ne!(s.bed_key(), plain.bed_key());
    let mut none = s.clone();
    none.contact.pairs.clear();
    assert_eq!(none.bed_key(), plain.bed_key());
}

#[test]
fn a_one_species_scene_takes_pairs_of_its_species_only() {
    let mut s = support::small_jet_bed(6, 4, 20.0);
    s.contact.pairs = vec![pair("particles", "particles")];
    s.validate().unwrap();
    s.contact.pairs = vec![pair("particles", "glass")];
    let e = error(&s);
    assert!(e.contains("'glass'") && e.contains("particles"), "{e}");
}

fn bits(p: &Particles) -> Vec<u64> {
    p.pos
        .iter()
        .chain(&p.vel)
        .chain(&p.omega)
        .flatten()
        .map(|x| x.to_bits())
        .collect()
}

/// The packed bed of the scene's preparation and its particles (in id order) after
/// `steps` fluid steps from it: contacts among the particles and with the walls
/// throughout.
fn prepared_and_run(scene: &Scene, steps: usize) -> (Particles, Particles) {
    let bed = bed_sim::prepare(scene, Par::Seq).unwrap();
    let mut sim = Simulation::try_new(scene, bed.particles.clone(), Par::Seq).unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    (bed.particles, bed_sim::in_id_order(sim.world().particles()))
}

#[test]
fn a_pair_equal_to_contact_changes_no_bit() {
    let s = support::small_jet_bed(6, 6, 20.0);
    let bed_sim::ContactLaw::Linear(l) = s.contact.law else {
        panic!("the seed's law is linear");
    };
    let mut same = s.clone();
    let mut p = pair("particles", "particles");
    p.k_n = Some(l.k_n);
    p.restitution = Some(l.restitution);
    p.friction = Some(l.friction);
    same.contact.pairs = vec![p];
    let (bed, run) = prepared_and_run(&s, 200);
    let (same_bed, same_run) = prepared_and_run(&same, 200);
    assert_eq!(bits(&same_bed), bits(&bed));
    assert_eq!(bits(&same_run), bits(&run));
    // While a pair that differs changes them.
    let mut other = same.clone();
    other.contact.pairs[0].friction = Some(0.1);
    assert_ne!(bits(&prepared_and_run(&other, 0).0), bits(&bed));
}

#[test]
fn the_dem_step_follows_the_fastest_pair() {
    let s = two_species(6, 4);
    let fill = s.initial_fill().unwrap();
    let sub = |s: &Scene| {
        Simulation::try_new(s, fill.particles.clone(), Par::Seq)
            .unwrap()
            .substeps()
    };
    let mut stiff = s.clone();
    let mut p = pair("glass", "polymer");
    p.k_n = Some(1.28e7);
    stiff.contact.pairs = vec![p];
    // The glass-polymer pair's collision, a hundred times stiffer, is now the shortest.
    let mass = |d: f64, rho: f64| rho * std::f64::consts::PI / 6.0 * d * d * d;
    let (m_g, m_p) = (mass(0.004, 2500.0), mass(0.003, 1000.0));
    let m_eff = m_g * m_p / (m_g + m_p);
    let zeta = dem_contact::damping_ratio(0.9);
    let t_c = std::f64::consts::PI / ((1.28e7 / m_eff).sqrt() * (1.0 - zeta * zeta).sqrt());
    let want = (s.time.fluid_dt / (t_c / s.dem.steps_per_collision)).ceil() as usize;
    let (soft_n, stiff_n) = (sub(&s), sub(&stiff));
    assert_eq!(stiff_n, want, "{soft_n} -> {stiff_n}");
    assert!(stiff_n > 5 * soft_n, "{soft_n} -> {stiff_n}");
    assert_eq!(stiff.cost().dem_substeps, stiff_n as u64);
}

/// The rows of `species.csv` in `dir`: header and numbers.
fn species_rows(dir: &std::path::Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("species.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn out_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fluidbed-species-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// [`two_species`] with its pairs, run for 300 fluid steps with a row every 50.
fn logged_scene() -> Scene {
    let mut s = two_species(6, 6);
    let mut gp = pair("glass", "polymer");
    gp.restitution = Some(0.5);
    s.contact.pairs = vec![gp];
    s.time.t_end = 3e-3;
    s.time.t_startup = 0.0;
    s.output.diagnostics_every = 50;
    s.output.flush_every = 50;
    s.output.vtk_every = 0.0;
    s.output.checkpoint_every = 1e-3;
    s
}

fn start(s: &Scene) -> PackedBed {
    PackedBed {
        particles: s.initial_fill().unwrap().particles,
        source: "the start lattice".into(),
        contacts: None,
    }
}

#[test]
fn a_run_of_two_species_writes_their_mean_heights() {
    let s = logged_scene();
    let of = s.particle_species().unwrap();
    let dir = out_dir("run");
    let mut expected = Vec::new();
    bed_sim::run_scene(&s, start(&s), Some(&dir), Par::Seq, |d, sim| {
        if sim.steps().is_multiple_of(50) {
            let p = sim.world().particles();
            let mut row = vec![d.t];
            for k in 0..2 {
                let ys: Vec<f64> = (0..p.len())
                    .filter(|&i| of[p.id[i] as usize] == k)
                    .map(|i| p.pos[i][1])
                    .collect();
                row.push(ys.iter().sum::<f64>() / ys.len() as f64);
            }
            expected.push(row);
        }
    })
    .unwrap();
    let (header, rows) = species_rows(&dir);
    assert_eq!(header, "t_s,glass_mean_height_m,polymer_mean_height_m");
    assert_eq!(rows.len(), 6);
    let diag = std::fs::read_to_string(dir.join("diagnostics.csv")).unwrap();
    let diag_t: Vec<f64> = diag
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    for ((row, want), t) in rows.iter().zip(&expected).zip(&diag_t) {
        assert_eq!(row[0], *t, "the diagnostics' times");
        assert!((row[0] - want[0]).abs() < 1e-12);
        for k in 1..3 {
            assert!(
                (row[k] - want[k]).abs() <= 1e-12 * want[k].abs(),
                "{row:?} vs {want:?}"
            );
        }
    }
    // The particles move: every mean changes from row to row.
    for w in rows.windows(2) {
        assert!(w[1][1] != w[0][1] && w[1][2] != w[0][2], "{rows:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();

    // One species: no file.
    let mut one = support::small_jet_bed(6, 6, 20.0);
    one.time.t_end = 1e-4;
    one.time.t_startup = 0.0;
    one.output.diagnostics_every = 5;
    one.output.vtk_every = 0.0;
    let dir = out_dir("one");
    bed_sim::run_scene(&one, start(&one), Some(&dir), Par::Seq, |_, _| {}).unwrap();
    assert!(dir.join("diagnostics.csv").exists());
    assert!(!dir.join("species.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_killed_and_resumed_run_writes_the_same_species_file() {
    let s = logged_scene();
    let whole = out_dir("whole");
    bed_sim::run_scene(&s, start(&s), Some(&whole), Par::Seq, |_, _| {}).unwrap();
    // Killed at step 260: after the checkpoint of step 200 and the flush of step 250
    // (rows past the checkpoint on disk, which the resumption cuts), the rows of steps
    // 251-260 lost from the buffers as a killed process loses them.
    let killed = out_dir("killed");
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        bed_sim::run_scene(&s, start(&s), Some(&killed), Par::Seq, |_, sim| {
            assert!(sim.steps() < 260, "killed");
        })
    }));
    assert!(run.is_err());
    let cut = species_rows(&killed).1.len();
    assert_eq!(cut, 5, "rows of steps 50-250 on disk");
    bed_sim::resume_run(&killed, None, Par::Seq, |_, _| {}).unwrap();
    let read = |d: &std::path::Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    assert_eq!(read(&killed, "species.csv"), read(&whole, "species.csv"));
    assert_eq!(
        read(&killed, "diagnostics.csv"),
        read(&whole, "diagnostics.csv")
    );
    std::fs::remove_dir_all(&whole).unwrap();
    std::fs::remove_dir_all(&killed).unwrap();
}
