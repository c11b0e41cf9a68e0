//! The seed's Fig. 9 discussion (section 3.3), for a 4 mm particle in air at slip 0.5, 1
//! and 2 m/s, checked on a grid of eps_g with step 0.001. The ranges asserted here are
//! where each statement holds with this implementation (docs/drag-correlations.md lists
//! them); they were cross-checked with an independent evaluation of the Table 1 formulas.

use drag_correlations::{DragCorrelation, DragModel, DragState};

const SLIPS: [f64; 3] = [0.5, 1.0, 2.0];

fn forces(eps_g: f64, slip: f64) -> (f64, f64, f64) {
    let s = DragState::try_new(eps_g, slip, 4e-3, 1.205, 1.8e-5).unwrap();
    let f = |m: DragModel| m.force_coefficient(&s) * slip;
    (
        f(DragModel::Gidaspow),
        f(DragModel::DiFelice),
        f(DragModel::Ehkl),
    )
}

fn grid(lo: f64, hi: f64) -> impl Iterator<Item = f64> {
    let n = ((hi - lo) / 1e-3).round() as usize;
    (0..=n).map(move |i| lo + i as f64 * 1e-3)
}

/// The last eps_g of [0.2, 1) from which `pred` fails, scanning up from `from`.
fn last_true_from(from: f64, slip: f64, pred: impl Fn(f64, f64, f64) -> bool) -> f64 {
    let mut last = f64::NAN;
    for e in grid(from, 0.999) {
        let (g, d, h) = forces(e, slip);
        if !pred(g, d, h) {
            break;
        }
        last = e;
    }
    last
}

#[test]
fn dense_beds_di_felice_and_ehkl_are_close_and_above_gidaspow() {
    // Holds from eps_g = 0.2 up to 0.377 (0.5 and 1 m/s) and 0.365 (2 m/s).
    for (slip, edge) in SLIPS.into_iter().zip([0.377, 0.377, 0.365]) {
        let last = last_true_from(0.2, slip, |g, d, h| d.min(h) > g);
        assert!(
            (last - edge).abs() < 1.5e-3,
            "slip {slip}: holds up to {last}"
        );
        for e in grid(0.2, 0.4) {
            let (_, d, h) = forces(e, slip);
            assert!(
                d.max(h) / d.min(h) < 1.2,
                "slip {slip}, eps_g {e}: not close"
            );
        }
    }
}

#[test]
fn intermediate_porosity_gidaspow_is_much_larger() {
    for slip in SLIPS {
        for e in grid(0.402, 0.799) {
            let (g, d, h) = forces(e, slip);
            assert!(g > d.max(h), "slip {slip}, eps_g {e}");
        }
        for e in grid(0.45, 0.75) {
            let (g, d, h) = forces(e, slip);
            assert!(g > 1.1 * d.max(h), "slip {slip}, eps_g {e}");
        }
    }
}

#[test]
fn dilute_gidaspow_is_smallest_after_its_step() {
    // The step at 0.8: Ergun/Wen-Yu force ratio 1.77, 2.23, 2.82 at 0.5, 1, 2 m/s.
    for (slip, ratio) in SLIPS.into_iter().zip([1.771, 2.227, 2.817]) {
        let (below, _, _) = forces(0.8 - 1e-12, slip);
        let (at, _, _) = forces(0.8, slip);
        assert!(
            (below / at - ratio).abs() < 2e-3,
            "slip {slip}: {}",
            below / at
        );
    }
    // Smallest from 0.8 up to 0.966 / 0.980 / 0.993, where EHKL drops below it again.
    for (slip, edge) in SLIPS.into_iter().zip([0.966, 0.980, 0.993]) {
        let last = last_true_from(0.8, slip, |g, d, h| g < d.min(h));
        assert!(
            (last - edge).abs() < 1.5e-3,
            "slip {slip}: holds up to {last}"
        );
        let (g, _, h) = forces(0.999, slip);
        assert!(h < g, "slip {slip}: EHKL below Gidaspow near eps_g = 1");
    }
}

#[test]
fn ehkl_and_di_felice_cross_near_0_6() {
    // The crossing where EHKL rises above Di Felice: 0.628, 0.656, 0.653 (the 0.5 m/s
    // curves also touch at 0.538).
    for (slip, edge) in SLIPS.into_iter().zip([0.628, 0.656, 0.653]) {
        let crossings: Vec<f64> = grid(0.5, 0.75)
            .collect::<Vec<_>>()
            .windows(2)
            .filter(|w| {
                let (_, d0, h0) = forces(w[0], slip);
                let (_, d1, h1) = forces(w[1], slip);
                (h0 > d0) != (h1 > d1)
            })
            .map(|w| w[1])
            .collect();
        assert!(
            crossings.iter().all(|c| (0.53..0.66).contains(c)),
            "{crossings:?}"
        );
        let last = *crossings.last().expect("a crossing");
        assert!((last - edge).abs() < 1.5e-3, "slip {slip}: {crossings:?}");
    }
}
