//! The scene key `coupling.polydisperse_drag`: absent it is `sauter-mean`; with Beetstra
//! it runs a size distribution a few steps with finite values and other forces than
//! `own-diameter`.

mod support;

use bed_sim::{DragModel, PolydisperseDrag, Scene};
use support::after_steps;

fn small_bed_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/small_bed.toml"
    ))
    .unwrap()
}

/// `small_bed.toml` with a uniform size distribution of 2–4 mm beads and Beetstra.
fn polydisperse(key: Option<&str>) -> Scene {
    let text = small_bed_text()
        .replace("diameter = 0.004\n", "")
        .replace("density = 2700.0\n", "")
        .replace("model = \"gidaspow\"", "model = \"beetstra\"");
    let text = match key {
        Some(v) => text.replace(
            "formulation = \"seed\"\n",
            &format!("formulation = \"seed\"\npolydisperse_drag = \"{v}\"\n"),
        ),
        None => text,
    };
    let file = format!(
        "{text}\n[[particles.species]]\nname = \"beads\"\nsize = {{ distribution = \"uniform\", min = 0.002, max = 0.004 }}\ndensity = 2500.0\ncount = 300\n"
    );
    Scene::from_toml(&file).unwrap()
}

#[test]
fn the_key_reads_defaults_and_changes_the_drag() {
    let mean = polydisperse(None);
    assert_eq!(
        mean.coupling.polydisperse_drag,
        PolydisperseDrag::SauterMean
    );
    assert_eq!(mean, polydisperse(Some("sauter-mean")));
    let plain = polydisperse(Some("own-diameter"));
    assert_eq!(
        plain.coupling.polydisperse_drag,
        PolydisperseDrag::OwnDiameter
    );
    assert_eq!(
        mean.coupling.polydisperse_drag,
        PolydisperseDrag::SauterMean
    );
    assert_eq!(mean.coupling.drag, DragModel::Beetstra);
    assert!(
        mean.to_toml()
            .contains("polydisperse_drag = \"sauter-mean\"")
    );
    assert_eq!(Scene::from_toml(&mean.to_toml()).unwrap(), mean);
    let (a, b) = (after_steps(&plain, 5), after_steps(&mean, 5));
    assert!(b.pos.iter().flatten().all(|x| x.is_finite()));
    assert_ne!(
        a.vel, b.vel,
        "the cell-mean drag moves the particles otherwise"
    );
    let e = Scene::from_toml(&small_bed_text().replace(
        "formulation = \"seed\"\n",
        "formulation = \"seed\"\npolydisperse_drag = \"mean\"\n",
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("own-diameter") && e.contains("sauter-mean"),
        "{e}"
    );
}
