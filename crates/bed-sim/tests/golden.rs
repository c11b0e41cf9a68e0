//! Golden hashes of the coupled model: 0.2 s of the seed's bed (Ku et al.'s Tables 2–3,
//! `Scene::default()`), from its prepared packed bed, hashed bit for bit, on one thread
//! and on two. They guard determinism and every refactor: a change that is meant to be
//! only structure or speed must leave them unchanged.
//!
//! Re-mint (replace the constants) only when the physics or its round-off is meant to
//! change, and say so, with the reason, in the commit message.

use bed_sim::{Par, Scene, Simulation, prepare};

/// FNV-1a 64 over the bits of every value.
fn fnv(h: &mut u64, values: impl IntoIterator<Item = f64>) {
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            *h = (*h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// Hash of the particles (in id order) and of the gas after `t_end` of `scene`.
fn coupled_hash(scene: &Scene, t_end: f64, par: Par) -> (u64, u64) {
    let bed = prepare(scene, par).expect("the bed prepares");
    let mut sim = Simulation::try_new(scene, bed.particles, par).expect("a valid scene");
    let steps = (t_end / scene.time.fluid_dt).round() as u64;
    for _ in 0..steps {
        sim.step().expect("the step runs");
    }
    let p = bed_sim::in_id_order(sim.world().particles());
    let mut hp = 0xcbf2_9ce4_8422_2325u64;
    for i in 0..p.len() {
        fnv(
            &mut hp,
            p.pos[i].into_iter().chain(p.vel[i]).chain(p.omega[i]),
        );
    }
    let mut hg = 0xcbf2_9ce4_8422_2325u64;
    for d in 0..2 {
        fnv(
            &mut hg,
            sim.gas()
                .expect("a scene with gas")
                .velocity(d)
                .iter()
                .copied(),
        );
    }
    fnv(
        &mut hg,
        sim.gas()
            .expect("a scene with gas")
            .pressure()
            .iter()
            .copied(),
    );
    (hp, hg)
}

/// 0.2 s of the seed's bed: (particles, gas).
const SEED_BED_0_2_S: (u64, u64) = (0x245a_cdb0_2516_d34f, 0x48c2_7aa1_8383_ef98);

#[test]
fn the_seed_bed_after_0_2_s_is_pinned_on_one_and_two_threads() {
    let scene = Scene::default();
    let one = coupled_hash(&scene, 0.2, Par::Seq);
    assert_eq!(one, SEED_BED_0_2_S, "one thread: {one:#x?}");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a pool");
    let two = pool.install(|| coupled_hash(&scene, 0.2, Par::Rayon));
    assert_eq!(two, one, "two threads differ from one");
}
