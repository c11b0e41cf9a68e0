//! `World::for_each_contact_overlap` reports each touching pair once with its overlap,
//! and nothing for pairs apart or for wall contacts.

use dem_contact::{ContactLaw, Dimension, Particles, Wall, World, WorldSettings};

#[test]
fn contact_overlaps_are_the_touching_pairs_with_their_depth() {
    let r = 0.002;
    let mut p = Particles::default();
    // Two spheres pressed 10 µm into each other, a third 1 mm clear of both, and a
    // fourth pressed 5 µm into the floor (a wall contact, not reported).
    p.push([0.010, 0.010, 0.002], r, 2700.0).unwrap();
    p.push([0.010 + 2.0 * r - 1e-5, 0.010, 0.002], r, 2700.0)
        .unwrap();
    p.push([0.030, 0.010, 0.002], r, 2700.0).unwrap();
    p.push([0.050, r - 5e-6, 0.002], r, 2700.0).unwrap();
    let walls = Wall::boxed([0.0; 3], [0.1, 0.1, 0.004]);
    let settings = WorldSettings::new(ContactLaw::seed(), Dimension::Planar);
    let world = World::try_new(p, walls, settings).unwrap();
    let mut seen = Vec::new();
    world.for_each_contact_overlap(|delta, r_i, r_j| seen.push((delta, r_i, r_j)));
    assert_eq!(seen.len(), 1, "one touching pair: {seen:?}");
    let (delta, r_i, r_j) = seen[0];
    assert!((delta - 1e-5).abs() < 1e-12, "overlap {delta} m");
    assert_eq!((r_i, r_j), (r, r));
}
