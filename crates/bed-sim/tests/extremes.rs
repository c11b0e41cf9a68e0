//! Stability at the extremes: short runs at the edges of what a scene may ask (stiff
//! springs, cells at the porosity floor, a 100 m/s jet, very large drag, a single
//! particle falling or hovering), and each stability limit approached from both sides:
//! just above it the scene is refused (or the gas step sub-stepped) with the limit
//! named, just below it the run goes on with finite values throughout.

mod support;

use bed_sim::io::Summary;
use bed_sim::{
    ContactLaw, Diagnostics, DragUpdate, InletSpec, Par, Particles, Scene, SceneError, SimError,
    Simulation,
};
use dem_contact::LinearSpringDashpot;
use drag_correlations::{DragCorrelation, DragState};

/// A small bed of the seed's particles: `nx × ny` of them on a 5 mm lattice from the
/// floor up in a 0.06 × 0.3 × 0.004 m bed of 6 × 15 gas cells (10 × 20 mm), a 10 mm
/// jet of `jet` m/s in the middle, `t_end` of bed time, nothing written.
fn small_bed(nx: usize, ny: usize, jet: f64, t_end: f64) -> Scene {
    let mut s = support::small_jet_bed(nx, ny, jet);
    s.time.t_end = t_end;
    s.time.t_startup = 0.0;
    s
}

/// The diameter (m) of the one species of `s`.
fn seed_diameter(s: &Scene) -> f64 {
    s.particles.diameter.expect("one species")
}

/// The density (kg/m³) of the one species of `s`.
fn seed_density(s: &Scene) -> f64 {
    s.particles.density.expect("one species")
}

/// A single column of gas cells (`ny` cells of `cell` m, one across the width) around
/// one of the seed's particles at height `y` (m), gas viscosity `mu` (Pa s), a uniform
/// inlet of `u_in` m/s over the whole floor (none for 0).
fn column(ny: usize, cell: f64, y: f64, mu: f64, u_in: f64, t_end: f64) -> (Scene, Particles) {
    let mut s = Scene::default();
    s.bed.width = cell;
    s.bed.height = ny as f64 * cell;
    s.grid.nx = 1;
    s.grid.ny = ny;
    s.gas.viscosity = mu;
    s.particles.nx = 1;
    s.particles.ny = 1;
    s.particles.spacing_y = None;
    s.inlets = if u_in > 0.0 {
        vec![InletSpec::constant(0.0, cell, u_in)]
    } else {
        Vec::new()
    };
    s.time.t_end = t_end;
    s.time.t_startup = 0.0;
    let mut p = Particles::default();
    let r = 0.5 * seed_diameter(&s);
    p.push([0.5 * cell, y, 0.5 * s.bed.thickness], r, seed_density(&s))
        .expect("a particle");
    (s, p)
}

/// Runs `scene` from `particles` with no folder, checking after every fluid step that
/// the pressure drop, every particle position and velocity and every gas value are
/// finite; `each` sees every step too.
fn run_finite(
    scene: &Scene,
    particles: Particles,
    mut each: impl FnMut(&Diagnostics, &Simulation),
) -> Result<Summary, SimError> {
    let bed = bed_sim::PackedBed {
        particles,
        source: "test".into(),
        contacts: None,
    };
    bed_sim::run_scene(scene, bed, None, Par::Seq, |d, sim| {
        assert!(d.dp.is_finite(), "dp at t = {}", d.t);
        let p = sim.world().particles();
        for i in 0..p.len() {
            let finite = p.pos[i].iter().chain(&p.vel[i]).all(|x| x.is_finite());
            assert!(finite, "particle {i} at t = {}", d.t);
        }
        let g = sim.gas().expect("a scene with gas");
        assert!(g.pressure().iter().all(|x| x.is_finite()), "t = {}", d.t);
        assert!(g.velocity(1).iter().all(|x| x.is_finite()), "t = {}", d.t);
        each(d, sim);
    })
}

/// The lattice of `scene`.
fn lattice(scene: &Scene) -> Particles {
    scene.lattice().build().expect("the lattice")
}

fn ledger(s: &Summary) -> &bed_sim::ledger::Ledger {
    s.ledger.as_ref().expect("a run's summary has its ledger")
}

/// Every `time.drag_update`.
const ORDERS: [DragUpdate; 3] = [
    DragUpdate::AfterGas,
    DragUpdate::BeforeGas,
    DragUpdate::EverySubstep,
];

fn range_key(e: &SceneError) -> &'static str {
    match e {
        SceneError::Range { key, .. } => key,
        other => panic!("not a range error: {other}"),
    }
}

#[test]
fn stiff_springs_of_1e8_n_per_m_run_with_the_derived_dem_step() {
    let mut scene = small_bed(12, 6, 48.0, 0.005);
    scene.contact = ContactLaw::Linear(LinearSpringDashpot::new(1e8, 0.9, 0.3)).into();
    // Touching rows from the floor up: contacts from the first step.
    scene.particles.spacing = seed_diameter(&scene);
    scene.particles.jitter = 0.0;
    let s = run_finite(&scene, lattice(&scene), |_, _| {}).expect("the run");
    let l = ledger(&s);
    let target = l.t_c_s / scene.dem.steps_per_collision;
    assert_eq!(
        s.dem_substeps,
        (scene.time.fluid_dt / target).ceil() as usize,
        "{l:?}"
    );
    assert!(l.dt_dem_s <= target && l.t_c_over_dt_dem >= 20.0, "{l:?}");
    assert!(
        s.dem_substeps > 50,
        "1e8 N/m needs a much finer step than the seed's 4"
    );
    // The stack's weight on springs this stiff: overlaps of a few 1e-8 of d_p.
    assert!(
        l.overlap_max_over_d > 0.0 && l.overlap_max_over_d < 1e-6,
        "{l:?}"
    );
}

#[test]
fn the_dem_step_limit_refuses_fewer_than_5_steps_per_collision_and_runs_at_5() {
    let mut scene = small_bed(12, 6, 48.0, 0.01);
    // The stiffness whose collision time is 5.025e-5 s: the derived DEM step (the fluid
    // step, 1e-5 s) is 1/1.005 of the limit t_c / 5.
    let t_c_seed = {
        let sim = Simulation::try_new(&scene, lattice(&scene), Par::Seq).unwrap();
        sim.world().collision_time()
    };
    let k_n = 1.28e5 * (t_c_seed / 5.025e-5).powi(2);
    scene.contact = ContactLaw::Linear(LinearSpringDashpot::new(k_n, 0.9, 0.3)).into();
    let mut above = scene.clone();
    above.dem.steps_per_collision = 4.99;
    let e = above.validate().expect_err("below 5 steps per collision");
    assert_eq!(range_key(&e), "dem.steps_per_collision");
    assert!(e.to_string().contains("[5, 1000]"), "{e}");
    // The DEM itself refuses a step 1 % above t_c / 5, naming the collision time.
    let mut sim = Simulation::try_new(&scene, lattice(&scene), Par::Seq).unwrap();
    let t_c = sim.world().collision_time();
    assert!((t_c / 5.025e-5 - 1.0).abs() < 1e-9, "{t_c}");
    let mut world = sim.world().clone();
    let err = world.set_dt(1.01 * t_c / 5.0).expect_err("above t_c / 5");
    assert!(err.to_string().contains("collision time"), "{err}");
    // At the limit: one DEM step per fluid step, 0.995 t_c / 5, and a packed bed
    // under a jet stays finite.
    scene.dem.steps_per_collision = 5.0;
    scene.particles.spacing = seed_diameter(&scene);
    scene.particles.jitter = 0.0;
    sim = Simulation::try_new(&scene, lattice(&scene), Par::Seq).unwrap();
    assert_eq!(sim.substeps(), 1);
    let ratio = sim.world().dt() / (t_c / 5.0);
    assert!(ratio > 0.99 && ratio <= 1.0, "{ratio}");
    let s = run_finite(&scene, lattice(&scene), |_, _| {}).expect("the run at the limit");
    let l = ledger(&s);
    assert!(l.t_c_over_dt_dem < 10.0, "{l:?}");
    assert!(
        l.warnings
            .iter()
            .any(|w| w.contains("dem.steps_per_collision")),
        "a run below 10 steps per collision is warned about: {:?}",
        l.warnings
    );
}

#[test]
fn cells_at_the_porosity_floor_run_and_are_counted() {
    // The 5 mm lattice fills its cells to a porosity of about 0.66: with the floor at
    // 0.7 every cell it covers is held at the floor.
    let mut scene = small_bed(12, 20, 48.0, 0.01);
    scene.coupling.eps_min = 0.7;
    let mut most = 0.0f64;
    let s = run_finite(&scene, lattice(&scene), |_, sim| {
        let eps = sim.porosity().expect("a scene with gas");
        let at = eps.iter().filter(|&&e| e == 0.7).count();
        assert!(eps.iter().all(|e| (0.7..=1.0).contains(e)));
        most = most.max(at as f64 / eps.len() as f64);
    })
    .expect("the run");
    let l = ledger(&s);
    assert!(most > 0.3, "most of the bed's cells at the floor: {most}");
    assert_eq!(l.porosity_floor_fraction_max, most);
    assert_eq!(l.porosity_floor, 0.7);
    assert!(
        l.warnings.iter().any(|w| w.contains("coupling.eps_min")),
        "{:?}",
        l.warnings
    );
}

#[test]
fn a_jet_of_100_m_per_s_runs_at_the_seed_fluid_step() {
    let scene = small_bed(12, 10, 100.0, 0.02);
    let s = run_finite(&scene, lattice(&scene), |_, _| {}).expect("the run");
    let l = ledger(&s);
    // The cell above the jet has the inlet's 100 m/s on its floor: at least
    // 100 m/s x 1e-5 s / 0.02 m; the solver refuses above 0.5.
    assert!(
        l.gas_courant_max >= 0.05 * (1.0 - 1e-12) && l.gas_courant_max <= 0.5,
        "{l:?}"
    );
    assert_eq!(l.gas_substeps_max, 1);
    assert!(l.particle_courant_max.is_finite() && l.particle_courant_max > 0.0);
}

/// A dense bed of fine particles (0.5 mm, touching on a 10 x 10 lattice in a 5 x 10 x
/// 0.5 mm bed of 1 mm cells, porosity about 0.48) in a gas of viscosity `mu` (Pa s),
/// soft springs (1e3 N/m, 7 DEM steps per fluid step), a slow uniform inflow.
fn fine_dense_bed(mu: f64, t_end: f64) -> Scene {
    let mut s = Scene::default();
    let d = 5e-4;
    s.bed.width = 0.005;
    s.bed.height = 0.01;
    s.bed.thickness = d;
    s.grid.nx = 5;
    s.grid.ny = 10;
    s.gas.viscosity = mu;
    s.particles.diameter = Some(d);
    s.particles.spacing = d;
    s.particles.spacing_y = None;
    s.particles.jitter = 0.0;
    s.particles.nx = 10;
    s.particles.ny = 10;
    s.contact = ContactLaw::Linear(LinearSpringDashpot::new(1e3, 0.9, 0.3)).into();
    s.inlets = vec![InletSpec::constant(0.0, 0.005, 1e-3)];
    s.time.t_end = t_end;
    s.time.t_startup = 0.0;
    s
}

#[test]
fn very_large_drag_is_refused_beyond_the_relaxation_limit_and_runs_just_below_it() {
    let base = fine_dense_bed(0.1, 0.002);
    let dt = base.time.fluid_dt;
    let (tau, eps) = base.shortest_relaxation_time();
    assert_eq!(
        eps, base.coupling.eps_min,
        "Ergun's drag is largest at the floor"
    );
    // At zero slip K_p is proportional to the viscosity: the viscosity at which the
    // fluid step is exactly twice the shortest relaxation time.
    let mu_limit = 0.1 * bed_sim::MAX_FLUID_DT_OVER_TAU_P * tau / dt;
    let above = fine_dense_bed(1.02 * mu_limit, 0.002);
    let e = above.validate().expect_err("2 % beyond the limit");
    assert_eq!(range_key(&e), "time.fluid_dt");
    assert!(
        e.to_string().contains("tau_p") && e.to_string().contains("0.00001 s"),
        "{e}"
    );
    let below = fine_dense_bed(0.98 * mu_limit, 0.002);
    let ratio = dt / below.shortest_relaxation_time().0;
    assert!((ratio / (0.98 * 2.0) - 1.0).abs() < 1e-9, "{ratio}");
    let s = run_finite(&below, lattice(&below), |_, _| {}).expect("just below the limit");
    let l = ledger(&s);
    // Very large drag: the particles relax within about two fluid steps of 1e-5 s (the
    // bed's porosity, about 0.48, is above the floor the limit assumes).
    assert!(
        l.fluid_dt_over_tau_p_max > 0.5 && l.fluid_dt_over_tau_p_max < 1.0,
        "{l:?}"
    );
}

/// The slip (m/s) at which the drag of `scene`'s model on its particle at porosity
/// `eps` carries the particle's weight: `K_p(eps, s) s = m_p g` (bisection).
fn balance_slip(scene: &Scene, eps: f64) -> f64 {
    let (d_p, rho_p) = (seed_diameter(scene), seed_density(scene));
    let weight = rho_p * std::f64::consts::PI / 6.0 * d_p.powi(3) * 9.81;
    let force = |slip: f64| {
        let s =
            DragState::try_new(eps, slip, d_p, scene.gas_density(), scene.gas.viscosity).unwrap();
        scene.coupling.drag.force_coefficient(&s) * slip
    };
    let (mut lo, mut hi) = (0.0, 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if force(mid) < weight {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// The particle's volume over its cell's in a [`column`] of `cell` m cells.
fn volume_fraction(scene: &Scene, cell: f64) -> f64 {
    let d = seed_diameter(scene);
    std::f64::consts::PI / 6.0 * d.powi(3) / (cell * cell * scene.bed.thickness)
}

#[test]
fn a_single_particle_falls_freely_in_an_empty_domain() {
    // 0.05 s from rest in air at 0.3 m: 12 mm down, nowhere near the floor.
    let (scene, p) = column(10, 0.04, 0.3, 1.8e-5, 0.0, 0.05);
    let phi = volume_fraction(&scene, 0.04);
    let g = 9.81;
    let mut checked = 0;
    run_finite(&scene, p, |d, sim| {
        let q = sim.world().particles();
        let (t, v, y) = (d.t, q.vel[0][1], q.pos[0][1]);
        // Drag only slows the fall: at most the drag at the free-fall speed (slip up to
        // g t plus the displaced gas, porosity down to 1 − phi) over the weight.
        let slip = g * t * (1.0 + 2.0 * phi);
        let s = DragState::try_new(
            1.0 - phi,
            slip,
            seed_diameter(&scene),
            scene.gas_density(),
            scene.gas.viscosity,
        )
        .unwrap();
        let mass = q.mass[0];
        let drag_share = scene.coupling.drag.force_coefficient(&s) * slip / (mass * g);
        assert!(drag_share < 0.01, "{drag_share}");
        assert!(
            -v <= g * t * (1.0 + 1e-9) && -v >= g * t * (1.0 - drag_share),
            "t {t}: v {v}"
        );
        let fall = 0.3 - y;
        assert!(
            fall <= 0.5 * g * t * t * (1.0 + 1e-9) + 1e-15
                && fall >= 0.5 * g * t * t * (1.0 - drag_share) - 1e-15,
            "t {t}: fell {fall}"
        );
        checked += 1;
    })
    .expect("the fall");
    assert_eq!(checked, 5000);
}

#[test]
fn a_single_particle_in_a_viscous_gas_falls_at_its_terminal_velocity() {
    // mu = 0.1 Pa s: terminal velocity about 0.23 m/s, reached within about 0.024 s.
    let (scene, p) = column(10, 0.04, 0.3, 0.1, 0.0, 0.25);
    let phi = volume_fraction(&scene, 0.04);
    // The slip at the terminal velocity is the drag law's balance, with the porosity
    // at the particle between 1 − phi and 1; the displaced gas rises past it at up to
    // phi / (1 − phi) of its speed.
    let (s_lo, s_hi) = (balance_slip(&scene, 1.0 - phi), balance_slip(&scene, 1.0));
    let tau_v = s_hi / 9.81;
    let transient = (-0.25 / tau_v).exp() * 2.0;
    let (lo, hi) = (
        s_lo / (1.0 + phi / (1.0 - phi)) * (1.0 - transient),
        s_hi * (1.0 + transient),
    );
    assert!(hi / lo - 1.0 < 0.05, "the band is narrow: [{lo}, {hi}]");
    // Every order of the step's parts: the drag from the gas after its step (held or
    // updated every sub-step) or before it.
    for order in ORDERS {
        let mut scene = scene.clone();
        scene.time.drag_update = order;
        let mut last = 0.0;
        run_finite(&scene, p.clone(), |_, sim| {
            last = sim.world().particles().vel[0][1]
        })
        .expect("the fall");
        assert!(
            -last >= lo && -last <= hi,
            "{order:?}: terminal {} m/s outside [{lo}, {hi}]",
            -last
        );
    }
}

#[test]
fn a_particle_in_an_upward_stream_at_its_terminal_velocity_hovers() {
    // The inflow is the drag law's balance slip with no other particle (porosity 1);
    // with its own volume in the cell, the particle feels up to 1/(1 − phi) faster gas
    // and, at porosity down to 1 − phi, more drag: it drifts up at most at
    // u/(1 − phi) − s(1 − phi), and never down.
    let mu = 0.1;
    let (probe, _) = column(10, 0.04, 0.22, mu, 1.0, 0.2);
    let u = balance_slip(&probe, 1.0);
    let (scene, p) = column(10, 0.04, 0.22, mu, u, 0.2);
    let phi = volume_fraction(&scene, 0.04);
    let v_hi = u / (1.0 - phi) - balance_slip(&scene, 1.0 - phi);
    let slack = 1e-6 * u;
    assert!(v_hi > 0.0 && v_hi < 0.05 * u, "{v_hi} against {u}");
    // Every order of the step's parts: the drag from the gas after its step (held or
    // updated every sub-step) or before it.
    // Before it, the first step's drag is that of the gas at rest: the particle falls
    // freely for one fluid step (to −g dt) before the stream holds it, and the drag
    // then only pulls it back up towards the hover.
    for order in ORDERS {
        let mut scene = scene.clone();
        scene.time.drag_update = order;
        let lag = match order {
            DragUpdate::AfterGas | DragUpdate::EverySubstep => 0.0,
            DragUpdate::BeforeGas => 9.81 * scene.time.fluid_dt,
        };
        let mut steps = 0;
        run_finite(&scene, p.clone(), |d, sim| {
            let q = sim.world().particles();
            let (v, y) = (q.vel[0][1], q.pos[0][1]);
            assert!(
                v >= -slack - lag && v <= v_hi + slack,
                "{order:?}, t {}: v {v} outside [{}, {v_hi}]",
                d.t,
                -lag
            );
            assert!(
                y >= 0.22 - (slack + lag) * d.t && y <= 0.22 + (v_hi + slack) * d.t,
                "{order:?}, t {}: y {y}",
                d.t
            );
            steps += 1;
        })
        .expect("the hover");
        assert_eq!(steps, 20_000);
    }
}

#[test]
fn the_gas_courant_limit_refuses_or_sub_steps_just_above_and_runs_just_below() {
    // A 100 m/s jet: the fluid step at which its developed flow (over 0.02 s at a
    // fluid step of 2e-5 s) reaches the gas solver's Courant limit of 0.5.
    let mut scene = small_bed(12, 4, 100.0, 0.02);
    scene.time.fluid_dt = 2e-5;
    let mut rate = 0.0f64;
    run_finite(&scene, lattice(&scene), |d, _| {
        rate = rate.max(d.gas_courant / 2e-5);
    })
    .expect("the reference run");
    let limit = 0.5 / rate;
    let at = |f: f64, adaptive: bool| {
        let mut s = scene.clone();
        s.time.fluid_dt = f * limit;
        s.time.adaptive_gas_dt = adaptive;
        s
    };
    // 5 % above: refused at the step that breaks it, the limit named ...
    let above = at(1.05, false);
    let e = run_finite(&above, lattice(&above), |_, _| {}).expect_err("5 % above the limit");
    let msg = e.to_string();
    assert!(
        msg.contains("breaks the convective limit") && msg.contains("> 0.5"),
        "{msg}"
    );
    // ... or, with time.adaptive_gas_dt, cut into sub-steps under it.
    let cut = at(1.05, true);
    let s = run_finite(&cut, lattice(&cut), |_, _| {}).expect("sub-stepped");
    let l = ledger(&s);
    assert!(l.gas_substeps_max >= 2 && l.gas_courant_max <= 0.5, "{l:?}");
    // 5 % below: every step whole, under the limit, finite.
    let below = at(0.95, false);
    let s = run_finite(&below, lattice(&below), |_, _| {}).expect("5 % below the limit");
    let l = ledger(&s);
    assert!(l.gas_substeps_max == 1 && l.gas_courant_max < 0.5, "{l:?}");
}
