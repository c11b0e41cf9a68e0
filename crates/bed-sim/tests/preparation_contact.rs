//! `[preparation.contact]`: a bed packed under one contact law and fluidized under
//! another shares the prepared bed (its key and its bits) of the scene whose `[contact]`
//! is the packing law, as the seed's ideal-collision runs start from its realistic bed.

mod support;

use bed_sim::{ContactLaw, Par, Scene, SceneError, prepare};

/// The small bed (12 × 10 spheres) with the seed's law, prepared briefly.
fn realistic() -> Scene {
    let mut s = support::small_jet_bed(12, 10, 10.0);
    s.preparation.t_min = 0.02;
    s.preparation.t_max = 0.05;
    s
}

/// The same bed fluidized with e = 1, μ = 0, packed under the seed's law.
fn ideal_from_realistic() -> Scene {
    let mut s = realistic();
    let ContactLaw::Linear(mut l) = s.contact.law else {
        panic!("the seed's law is linear")
    };
    s.preparation.contact = Some(s.contact.law);
    l.restitution = 1.0;
    l.friction = 0.0;
    s.contact = ContactLaw::Linear(l).into();
    s
}

#[test]
fn a_bed_packed_under_another_law_is_the_bed_of_that_law() {
    let (a, b) = (realistic(), ideal_from_realistic());
    assert_eq!(a.bed_key(), b.bed_key());
    let mut own = b.clone();
    own.preparation.contact = None;
    assert_ne!(own.bed_key(), a.bed_key(), "its own law packs another bed");
    let (pa, pb) = (
        prepare(&a, Par::Seq).unwrap(),
        prepare(&b, Par::Seq).unwrap(),
    );
    assert_eq!(pa, pb, "the same particles and state, bit for bit");
    let po = prepare(&own, Par::Seq).unwrap();
    assert_ne!(po.particles.pos, pa.particles.pos);
    // It reads and prints as a table of the keys of [contact].
    let text = b.to_toml();
    assert!(text.contains("[preparation.contact]"), "{text}");
    assert_eq!(Scene::from_toml(&text).unwrap(), b);
    assert!(!realistic().to_toml().contains("[preparation.contact]"));
}

#[test]
fn a_packing_law_is_refused_with_pairs_or_kept_springs() {
    let key = |s: &Scene| match s.validate() {
        Err(SceneError::Range { key, .. }) => key,
        other => panic!("expected a range error, got {other:?}"),
    };
    assert!(ideal_from_realistic().validate().is_ok());
    let mut keep = ideal_from_realistic();
    keep.preparation.keep_contacts = true;
    assert_eq!(key(&keep), "preparation.contact");
    let mut bad = ideal_from_realistic();
    let Some(ContactLaw::Linear(mut l)) = bad.preparation.contact else {
        panic!("linear")
    };
    l.restitution = 0.0;
    bad.preparation.contact = Some(ContactLaw::Linear(l));
    assert_eq!(key(&bad), "preparation.contact");
}
