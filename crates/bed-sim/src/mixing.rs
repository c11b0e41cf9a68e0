//! Lacey's mixing index (Lacey 1954, "Developments in the theory of particle mixing",
//! J. Appl. Chem. 4, 257) of two particle layers over a grid of sampling cells: the
//! number behind the seed's Fig. 10, where particles coloured by their initial height
//! spread through the bed.
//!
//! **Layers.** Each particle belongs to the lower or the upper layer of the packed bed
//! by its initial height (the height of its centre at t = 0, m): lower when below the
//! median initial height ([`LayerSplit::median`]), upper otherwise, so the two layers
//! hold half the particles each (ties at the median go up).
//!
//! **Sampling cells** are the `nx × ny` rectangles of a [`SamplingGrid`] over the
//! bed's x–y plane (the gas grid, or a coarser one). Cells holding fewer than
//! `min_particles` centres (the freeboard, the bed surface) are left out, with their
//! particles, and so are centres outside the grid; everything below is over the cells
//! kept and the particles in them.
//!
//! **The index.** With `p` the fraction of lower-layer particles, `φ_i` that fraction
//! in cell `i` holding `n_i` particles, and `n = Σ n_i / N` the mean count of the `N`
//! cells kept:
//!
//! ```text
//! S²  = Σ n_i (φ_i − p)² / Σ n_i       (the count-weighted variance of the cells)
//! S0² = p (1 − p)                        (fully segregated: every cell one layer)
//! SR² = p (1 − p) / n                    (a random mixture)
//! M   = (S0² − S²) / (S0² − SR²)
//! ```
//!
//! Weighting each cell by its count makes SR² exactly the expected S² of a random
//! mixture whatever the spread of the counts, and S² = S0² (M = 0) exactly when every
//! cell holds one layer. Since 0 ≤ S² ≤ S0², M lies in `[0, n / (n − 1)]`: a random
//! mixture gives 1 up to its sampling noise (of order `√(2 / N) / (n − 1)`), which can
//! take it slightly above 1.

/// The particles' layer at t = 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layer {
    /// Initially below the split height.
    Lower,
    /// Initially at or above the split height.
    Upper,
}

/// The height (m) splitting the packed bed into its two layers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerSplit {
    /// Particles with an initial height below this (m) are the lower layer.
    pub height: f64,
}

impl LayerSplit {
    /// The median of the particles' initial heights (m): half the particles below it.
    pub fn median(initial_height: &[f64]) -> Result<Self, MixingError> {
        if initial_height.is_empty() {
            return Err(MixingError::NoParticles);
        }
        if let Some(index) = initial_height.iter().position(|h| !h.is_finite()) {
            return Err(MixingError::NonFinite {
                what: "initial height",
                index,
                value: initial_height[index],
            });
        }
        let mut h = initial_height.to_vec();
        h.sort_by(f64::total_cmp);
        let n = h.len();
        let height = if n % 2 == 1 {
            h[n / 2]
        } else {
            0.5 * (h[n / 2 - 1] + h[n / 2])
        };
        Ok(Self { height })
    }

    /// The layer of a particle whose centre started at `initial_height` (m).
    #[must_use]
    pub fn layer(&self, initial_height: f64) -> Layer {
        if initial_height < self.height {
            Layer::Lower
        } else {
            Layer::Upper
        }
    }
}

/// A grid of `nx × ny` equal sampling cells over `[0, width] × [0, height]` (m) of the
/// bed's x–y plane; cell `(i, j)` spans `x ∈ [i, i + 1) width / nx`, `y` likewise (the
/// right and top edges belong to the last cells).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplingGrid {
    /// Cells across the width.
    pub nx: usize,
    /// Cells up the height.
    pub ny: usize,
    /// Width covered (m).
    pub width: f64,
    /// Height covered (m).
    pub height: f64,
}

impl SamplingGrid {
    /// The cell holding `(x, y)` (m) as `i + nx j`, or `None` outside the grid.
    fn cell(&self, x: f64, y: f64) -> Option<usize> {
        let index = |v: f64, len: f64, n: usize| {
            if !(0.0..=len).contains(&v) {
                return None;
            }
            Some(((v / len * n as f64) as usize).min(n - 1))
        };
        Some(index(x, self.width, self.nx)? + self.nx * index(y, self.height, self.ny)?)
    }
}

/// One particle as the index sees it: its centre now (m) and its layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracer {
    /// Centre across the width (m).
    pub x: f64,
    /// Centre height (m).
    pub y: f64,
    /// Its layer at t = 0.
    pub layer: Layer,
}

/// Cells with fewer particles than this are left out by default: about a third of a
/// packed cell of the seed's gas grid (10 × 20 mm, some 14 spheres of 4 mm).
pub const DEFAULT_MIN_PARTICLES: usize = 5;

/// Lacey's index and what it was computed from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaceyIndex {
    /// M (-): 0 fully segregated, 1 a random mixture (up to `n / (n − 1)` by noise).
    pub index: f64,
    /// p (-): the fraction of lower-layer particles in the cells kept.
    pub lower_fraction: f64,
    /// S² (-): the count-weighted variance of the cells' lower-layer fractions.
    pub variance: f64,
    /// n: the mean count of particles per cell kept.
    pub particles_per_cell: f64,
    /// N: the cells kept (at least `min_particles` particles each).
    pub cells_used: usize,
    /// Particles in the cells kept.
    pub particles_used: usize,
    /// Particles left out: in cells below `min_particles`, or outside the grid.
    pub particles_left_out: usize,
}

/// Why an index could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MixingError {
    /// No particles were given.
    #[error("no particles to compute a mixing index of")]
    NoParticles,
    /// A sampling grid without cells.
    #[error("sampling grid of {nx} x {ny} cells: both counts must be at least 1")]
    NoCells {
        /// Cells across.
        nx: usize,
        /// Cells up.
        ny: usize,
    },
    /// A sampling grid whose extent is not a positive finite length.
    #[error("sampling grid {what} = {value} m: must be positive and finite")]
    BadExtent {
        /// `width` or `height`.
        what: &'static str,
        /// The value given (m).
        value: f64,
    },
    /// A minimum count under 2 (with one particle per cell S0² = SR², the index is 0/0).
    #[error("min_particles = {min}: must be at least 2")]
    MinParticles {
        /// The value given.
        min: usize,
    },
    /// A position or initial height that is not finite.
    #[error("{what} of particle {index} is {value}: must be finite")]
    NonFinite {
        /// What it is.
        what: &'static str,
        /// The particle's index in the input.
        index: usize,
        /// The value.
        value: f64,
    },
    /// No cell holds `min_particles` particles.
    #[error(
        "no sampling cell holds min_particles = {min} particles (the fullest holds {most}): use fewer, larger cells or a smaller minimum"
    )]
    NoFullCells {
        /// The minimum asked for.
        min: usize,
        /// The largest count found.
        most: usize,
    },
    /// The cells kept hold one layer only, so mixing is undefined (S0² = 0).
    #[error(
        "the {particles} particles in the cells kept are all of the {layer:?} layer: the index needs both"
    )]
    OneLayer {
        /// Particles in the cells kept.
        particles: usize,
        /// The layer they all belong to.
        layer: Layer,
    },
}

/// Lacey's index of `tracers` over the cells of `grid` holding at least
/// `min_particles` each (at least 2; [`DEFAULT_MIN_PARTICLES`] is the usual choice).
pub fn lacey_index(
    tracers: &[Tracer],
    grid: &SamplingGrid,
    min_particles: usize,
) -> Result<LaceyIndex, MixingError> {
    check(tracers, grid, min_particles)?;
    // Per cell: (particles, lower-layer particles).
    let mut counts = vec![(0usize, 0usize); grid.nx * grid.ny];
    for t in tracers {
        if let Some(c) = grid.cell(t.x, t.y) {
            counts[c].0 += 1;
            counts[c].1 += usize::from(t.layer == Layer::Lower);
        }
    }
    let kept = || counts.iter().filter(|c| c.0 >= min_particles);
    let cells_used = kept().count();
    if cells_used == 0 {
        let most = counts.iter().map(|c| c.0).max().unwrap_or(0);
        return Err(MixingError::NoFullCells {
            min: min_particles,
            most,
        });
    }
    let particles_used: usize = kept().map(|c| c.0).sum();
    let lower: usize = kept().map(|c| c.1).sum();
    if lower == 0 || lower == particles_used {
        let layer = if lower == 0 {
            Layer::Upper
        } else {
            Layer::Lower
        };
        return Err(MixingError::OneLayer {
            particles: particles_used,
            layer,
        });
    }
    let total = particles_used as f64;
    let p = lower as f64 / total;
    let variance = kept()
        .map(|&(n, l)| {
            let phi = l as f64 / n as f64;
            n as f64 * (phi - p).powi(2)
        })
        .sum::<f64>()
        / total;
    let per_cell = total / cells_used as f64;
    let s0 = p * (1.0 - p);
    let sr = s0 / per_cell;
    Ok(LaceyIndex {
        index: (s0 - variance) / (s0 - sr),
        lower_fraction: p,
        variance,
        particles_per_cell: per_cell,
        cells_used,
        particles_used,
        particles_left_out: tracers.len() - particles_used,
    })
}

/// The arguments' checks, in the order a user would fix them.
fn check(tracers: &[Tracer], grid: &SamplingGrid, min_particles: usize) -> Result<(), MixingError> {
    if tracers.is_empty() {
        return Err(MixingError::NoParticles);
    }
    if grid.nx == 0 || grid.ny == 0 {
        return Err(MixingError::NoCells {
            nx: grid.nx,
            ny: grid.ny,
        });
    }
    for (what, value) in [("width", grid.width), ("height", grid.height)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(MixingError::BadExtent { what, value });
        }
    }
    if min_particles < 2 {
        return Err(MixingError::MinParticles { min: min_particles });
    }
    for (index, t) in tracers.iter().enumerate() {
        for (what, value) in [("x", t.x), ("y", t.y)] {
            if !value.is_finite() {
                return Err(MixingError::NonFinite { what, index, value });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 20 × 40 lattice of centres on 5 mm spacing in a 0.1 × 0.2 m box, sampled on
    /// 10 × 10 cells of 10 × 20 mm (8 centres each).
    const NX: usize = 20;
    const NY: usize = 40;
    const SPACING: f64 = 0.005;
    const GRID: SamplingGrid = SamplingGrid {
        nx: 10,
        ny: 10,
        width: 0.1,
        height: 0.2,
    };

    fn lattice() -> Vec<(f64, f64)> {
        (0..NX * NY)
            .map(|k| {
                let (i, j) = ((k % NX) as f64, (k / NX) as f64);
                ((i + 0.5) * SPACING, (j + 0.5) * SPACING)
            })
            .collect()
    }

    /// The lattice with layers by initial height split at the median: the bed at t = 0.
    fn layered() -> Vec<Tracer> {
        let pos = lattice();
        let h0: Vec<f64> = pos.iter().map(|p| p.1).collect();
        let split = LayerSplit::median(&h0).unwrap();
        pos.iter()
            .map(|&(x, y)| Tracer {
                x,
                y,
                layer: split.layer(y),
            })
            .collect()
    }

    /// A seeded generator (splitmix64) for shuffles.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        fn below(&mut self, n: usize) -> usize {
            (self.next() % n as u64) as usize
        }
    }

    /// The layered bed with the layers of the first `fraction` of a random order of
    /// the particles shuffled among themselves (Fisher–Yates): `fraction = 1` is a
    /// random mixture.
    fn shuffled(fraction: f64, seed: u64) -> Vec<Tracer> {
        let mut t = layered();
        let mut rng = Rng(seed);
        let mut order: Vec<usize> = (0..t.len()).collect();
        for k in (1..order.len()).rev() {
            order.swap(k, rng.below(k + 1));
        }
        let chosen = &order[..(fraction * t.len() as f64) as usize];
        let mut layers: Vec<Layer> = chosen.iter().map(|&k| t[k].layer).collect();
        for k in (1..layers.len()).rev() {
            layers.swap(k, rng.below(k + 1));
        }
        for (&k, &l) in chosen.iter().zip(&layers) {
            t[k].layer = l;
        }
        t
    }

    #[test]
    fn the_median_splits_the_bed_in_half() {
        let t = layered();
        let lower = t.iter().filter(|t| t.layer == Layer::Lower).count();
        assert_eq!(lower, NX * NY / 2);
        assert!(t.iter().all(|t| (t.layer == Layer::Lower) == (t.y < 0.1)));
    }

    #[test]
    fn a_layered_bed_is_unmixed() {
        let m = lacey_index(&layered(), &GRID, DEFAULT_MIN_PARTICLES).unwrap();
        assert!(m.index.abs() < 1e-12, "{m:?}");
        assert_eq!((m.cells_used, m.particles_used), (100, 800));
        assert_eq!(m.lower_fraction, 0.5);
        assert_eq!(m.particles_per_cell, 8.0);
    }

    #[test]
    fn a_split_inside_a_cell_row_is_nearly_unmixed() {
        // Cells 13.3 mm high over the split at 0.1 m: of the 15 rows, the eighth
        // (93.3-106.7 mm) holds a row of centres of each layer.
        let grid = SamplingGrid {
            ny: 15,
            nx: 5,
            ..GRID
        };
        let t = layered();
        let m = lacey_index(&t, &grid, DEFAULT_MIN_PARTICLES).unwrap();
        assert!(m.index > 0.0 && m.index < 0.15, "{m:?}");
    }

    #[test]
    fn a_random_bed_is_mixed() {
        for seed in [1, 2, 3] {
            let m = lacey_index(&shuffled(1.0, seed), &GRID, DEFAULT_MIN_PARTICLES).unwrap();
            assert!((m.index - 1.0).abs() < 0.1, "seed {seed}: {m:?}");
            assert!(m.index <= m.particles_per_cell / (m.particles_per_cell - 1.0));
        }
    }

    #[test]
    fn a_partly_mixed_bed_lies_between_and_mixing_more_raises_the_index() {
        // Re-drawing the layers of a fraction q of the particles leaves (1 − q)² of the
        // segregated variance: M ≈ 1 − (1 − q)², 0.75 at q = 0.5.
        let m = |q| {
            lacey_index(&shuffled(q, 7), &GRID, DEFAULT_MIN_PARTICLES)
                .unwrap()
                .index
        };
        let (quarter, half, all) = (m(0.25), m(0.5), m(1.0));
        assert!(
            quarter > 0.0 && quarter < half && half < all,
            "{quarter} {half} {all}"
        );
        assert!((half - 0.75).abs() < 0.15, "{half}");
    }

    #[test]
    fn swapping_the_layers_leaves_the_index() {
        let t = shuffled(0.5, 11);
        let swapped: Vec<Tracer> = t
            .iter()
            .map(|&tr| Tracer {
                layer: match tr.layer {
                    Layer::Lower => Layer::Upper,
                    Layer::Upper => Layer::Lower,
                },
                ..tr
            })
            .collect();
        let (a, b) = (
            lacey_index(&t, &GRID, 5).unwrap(),
            lacey_index(&swapped, &GRID, 5).unwrap(),
        );
        assert!((a.index - b.index).abs() < 1e-12);
        assert!((a.lower_fraction + b.lower_fraction - 1.0).abs() < 1e-12);
    }

    #[test]
    fn sparse_cells_and_particles_outside_are_left_out() {
        let mut t = layered();
        // Three strays in an empty cell above the bed, one outside the grid.
        for y in [0.25, 0.251, 0.252, 0.5] {
            t.push(Tracer {
                x: 0.05,
                y,
                layer: Layer::Lower,
            });
        }
        let tall = SamplingGrid {
            height: 0.4,
            ny: 20,
            ..GRID
        };
        let m = lacey_index(&t, &tall, 5).unwrap();
        assert_eq!((m.cells_used, m.particles_left_out), (100, 4));
        assert!(m.index.abs() < 1e-12, "{m:?}");
        // Kept with a minimum of 2, the strays' cell (all lower, above the upper
        // layer) raises the index above 0.
        assert!(lacey_index(&t, &tall, 2).unwrap().index > 0.0);
    }

    #[test]
    fn bad_inputs_are_errors_naming_the_argument() {
        let t = layered();
        assert_eq!(lacey_index(&[], &GRID, 5), Err(MixingError::NoParticles));
        assert_eq!(LayerSplit::median(&[]), Err(MixingError::NoParticles));
        let none = SamplingGrid { nx: 0, ..GRID };
        assert_eq!(
            lacey_index(&t, &none, 5),
            Err(MixingError::NoCells { nx: 0, ny: 10 })
        );
        for width in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let g = SamplingGrid { width, ..GRID };
            let e = lacey_index(&t, &g, 5).unwrap_err();
            assert!(e.to_string().contains("width"), "{e}");
        }
        assert_eq!(
            lacey_index(&t, &GRID, 1),
            Err(MixingError::MinParticles { min: 1 })
        );
        let mut bad = t.clone();
        bad[3].y = f64::NAN;
        let e = lacey_index(&bad, &GRID, 5).unwrap_err();
        assert!(matches!(e, MixingError::NonFinite { index: 3, .. }), "{e}");
        let e = LayerSplit::median(&[0.1, f64::INFINITY]).unwrap_err();
        assert!(matches!(e, MixingError::NonFinite { index: 1, .. }), "{e}");
        assert_eq!(
            lacey_index(&t, &GRID, 9),
            Err(MixingError::NoFullCells { min: 9, most: 8 })
        );
        let upper: Vec<Tracer> = t
            .iter()
            .filter(|t| t.layer == Layer::Upper)
            .copied()
            .collect();
        let e = lacey_index(&upper, &GRID, 5).unwrap_err();
        assert!(
            matches!(
                e,
                MixingError::OneLayer {
                    layer: Layer::Upper,
                    ..
                }
            ),
            "{e}"
        );
    }
}
