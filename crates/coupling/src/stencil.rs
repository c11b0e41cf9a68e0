//! Per-particle stencils: the cells and faces a particle reads from and writes to, with
//! their weights, built once at the particles' positions and reused by every coupling
//! call at those positions.

use crate::{Interpolation, PorosityScheme};
use dem_contact::Particles;
use fv_gas::Grid;

/// A cell or face index with its weight.
pub(crate) type Entry = (usize, f64);

/// Bilinear weights along one axis of cell centres: `(cell index along the axis,
/// weight)` twice.
fn axis_weights(x: f64, h: f64, n: usize) -> [(usize, f64); 2] {
    // Position in cell-centre units; beyond the outermost centres the weight stays in
    // the wall cell (folded back), so the weights always sum to 1.
    let s = x / h - 0.5;
    // `!(s > 0)` also catches NaN; a point beyond the last centre (or infinitely far)
    // folds into the last cell without an index overflow.
    if s.is_nan() || s <= 0.0 {
        return [(0, 1.0), (0, 0.0)];
    }
    if s >= (n - 1) as f64 {
        return [(n - 1, 1.0), (n - 1, 0.0)];
    }
    let i = s as usize;
    let t = s - i as f64;
    [(i, 1.0 - t), (i + 1, t)]
}

/// Linear weights along the face lattice of axis `e` (faces at `i h`, `i = 0..=n`),
/// clamped to the outermost faces.
fn face_axis_weights(x: f64, h: f64, n: usize) -> [(usize, f64); 2] {
    let s = (x / h).clamp(0.0, n as f64);
    // The lattice has n + 1 faces; the pair starts at most at the last-but-one. `s` is
    // not negative (or NaN, which casts to 0), so truncation is its floor.
    let i = (s as usize).min(n - 1);
    let t = s - i as f64;
    [(i, 1.0 - t), (i + 1, t)]
}

/// The axis weights of a direction the grid does not resolve (z of a planar grid).
const UNRESOLVED: [(usize, f64); 2] = [(0, 1.0), (0, 0.0)];

/// Calls `sink(index, weight)` for every non-zero product of the three axes' weights,
/// z outermost, with `index = i + nx (j + ny k)`.
fn tensor_weights(
    axes: &[[(usize, f64); 2]; 3],
    nx: usize,
    ny: usize,
    mut sink: impl FnMut(usize, f64),
) {
    for &(k, wz) in &axes[2] {
        for &(j, wy) in &axes[1] {
            for &(i, wx) in &axes[0] {
                let ww = wx * wy * wz;
                if ww != 0.0 {
                    sink(i + nx * (j + ny * k), ww);
                }
            }
        }
    }
}

/// The cell-centre axis weights of `x` along every axis of `g`.
fn centre_axes(g: &Grid, x: [f64; 3]) -> [[(usize, f64); 2]; 3] {
    let mut axes = [UNRESOLVED; 3];
    for d in 0..g.dims {
        axes[d] = axis_weights(x[d], g.h[d], g.n[d]);
    }
    axes
}

/// The axis weights of the faces normal to `d`: along `d` on the face lattice, along
/// the other directions the cell-centre weights `centre`.
fn face_axes(
    g: &Grid,
    d: usize,
    x: [f64; 3],
    centre: &[[(usize, f64); 2]; 3],
) -> [[(usize, f64); 2]; 3] {
    let mut axes = *centre;
    axes[d] = face_axis_weights(x[d], g.h[d], g.n[d]);
    axes
}

/// Bilinear weights of `x` to the nearest cell centres (folded back at walls).
pub(crate) fn cell_weights(g: &Grid, x: [f64; 3], sink: impl FnMut(usize, f64)) {
    tensor_weights(&centre_axes(g, x), g.n[0], g.n[1], sink);
}

/// Linear weights of `x` to the faces normal to `d` (velocity component `d`): along
/// `d` on the face lattice, along the other directions between cell centres.
pub(crate) fn face_weights(g: &Grid, d: usize, x: [f64; 3], sink: impl FnMut(usize, f64)) {
    let nf = g.face_dims(d);
    tensor_weights(&face_axes(g, d, x, &centre_axes(g, x)), nf[0], nf[1], sink);
}

/// The cell holding `x`, clamped into the grid: [`Grid::locate`] with the floor of
/// the (non-negative) cell coordinate taken by truncation, which gives the same cell
/// (a negative coordinate or NaN casts to 0, as `locate` clamps it) without a call to
/// the software `floor` per axis.
fn cell_of(g: &Grid, x: [f64; 3]) -> usize {
    let ijk: [usize; 3] = std::array::from_fn(|d| ((x[d] / g.h[d]) as usize).min(g.n[d] - 1));
    ijk[0] + g.n[0] * (ijk[1] + g.n[1] * ijk[2])
}

/// Whether `x` lies in the box `[0, size]` along every axis (false for NaN).
fn inside(x: [f64; 3], size: [f64; 3]) -> bool {
    (0..3).all(|d| x[d] >= 0.0 && x[d] <= size[d])
}

/// What a set of stencils was built for.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key {
    grid: Grid,
    porosity: PorosityScheme,
    interpolation: Interpolation,
}

/// The stencils of a particle set at its current positions, for one coupler: a scratch
/// and cache passed to the `*_with` methods of [`crate::Coupler`].
///
/// Every `*_with` call first checks (bit for bit) that the positions, the grid and the
/// schemes are those the stencils were built for, and rebuilds them if not; so a
/// [`Stencils`] can never be stale, and the calls of one fluid step at unchanged
/// positions (porosity, particle fluid state, exchange; after the gas step the particle
/// fluid state and forces again) build them once. Buffers are reused: after the first
/// build, no call allocates.
#[derive(Debug, Clone, Default)]
pub struct Stencils {
    key: Option<Key>,
    /// The positions the stencils are for (m).
    pos: Vec<[f64; 3]>,
    /// The cell holding each centre (clamped into the grid).
    pub(crate) cell: Vec<usize>,
    /// Bilinear cell-centre weights, particle `i` at `cic[cic_end[i]..cic_end[i + 1]]`;
    /// built for cloud-in-cell binning or linear interpolation.
    cic: Vec<Entry>,
    cic_end: Vec<usize>,
    /// Face weights of velocity component `d` of particle `i` at range `i * dims + d`
    /// of `face_end`; built for linear interpolation.
    face: Vec<Entry>,
    face_end: Vec<usize>,
    dims: usize,
    outside: usize,
}

impl Stencils {
    /// Empty stencils (built by the first coupling call).
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Particles whose centre lay outside the gas grid's box `[0, n h]` along some axis
    /// (or was not a number) when the stencils were built; each was coupled to the
    /// nearest edge cell.
    #[must_use]
    pub fn outside(&self) -> usize {
        self.outside
    }

    /// Number of particles the stencils are for.
    #[must_use]
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether the stencils are for no particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// The cell-centre weights of particle `i`.
    pub(crate) fn cic(&self, i: usize) -> &[Entry] {
        &self.cic[self.cic_end[i]..self.cic_end[i + 1]]
    }

    /// The face weights of component `d` of particle `i`.
    pub(crate) fn face(&self, i: usize, d: usize) -> &[Entry] {
        let r = i * self.dims + d;
        &self.face[self.face_end[r]..self.face_end[r + 1]]
    }

    /// Makes the stencils those of `p` on `grid` with these schemes, rebuilding only if
    /// they are not already.
    pub(crate) fn refresh(
        &mut self,
        grid: &Grid,
        porosity: PorosityScheme,
        interpolation: Interpolation,
        p: &Particles,
    ) {
        let key = Key {
            grid: *grid,
            porosity,
            interpolation,
        };
        if self.key != Some(key) || !same_bits(&self.pos, &p.pos) {
            self.build(key, &p.pos);
        }
    }

    fn build(&mut self, key: Key, pos: &[[f64; 3]]) {
        let g = &key.grid;
        let need_cic = key.porosity == PorosityScheme::CloudInCell
            || key.interpolation == Interpolation::Linear;
        let need_face = key.interpolation == Interpolation::Linear;
        self.key = Some(key);
        self.dims = g.dims;
        self.pos.clear();
        self.pos.extend_from_slice(pos);
        self.cell.clear();
        self.cic.clear();
        self.cic_end.clear();
        self.cic_end.push(0);
        self.face.clear();
        self.face_end.clear();
        self.face_end.push(0);
        self.outside = 0;
        // Entries of one stencil away from NaN positions: 2 per resolved axis.
        let per_stencil = 1 << g.dims;
        if need_cic {
            self.cic.reserve(pos.len() * per_stencil);
            self.cic_end.reserve(pos.len());
        }
        if need_face {
            self.face.reserve(pos.len() * g.dims * per_stencil);
            self.face_end.reserve(pos.len() * g.dims);
        }
        let size = g.size();
        let face_dims: [[usize; 3]; 3] = std::array::from_fn(|d| g.face_dims(d));
        for &x in pos {
            self.outside += usize::from(!inside(x, size));
            self.cell.push(cell_of(g, x));
            let centre = centre_axes(g, x);
            if need_cic {
                tensor_weights(&centre, g.n[0], g.n[1], |c, w| self.cic.push((c, w)));
                self.cic_end.push(self.cic.len());
            }
            if need_face {
                for d in 0..g.dims {
                    let axes = face_axes(g, d, x, &centre);
                    let [fx, fy, _] = face_dims[d];
                    tensor_weights(&axes, fx, fy, |f, w| self.face.push((f, w)));
                    self.face_end.push(self.face.len());
                }
            }
        }
    }
}

/// Whether two position lists are the same bit for bit.
fn same_bits(a: &[[f64; 3]], b: &[[f64; 3]]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (0..3).all(|d| x[d].to_bits() == y[d].to_bits()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The entries a sink receives, in order.
    fn collect(f: impl FnOnce(&mut dyn FnMut(usize, f64))) -> Vec<(usize, u64)> {
        let mut v = Vec::new();
        f(&mut |c, w| v.push((c, w.to_bits())));
        v
    }

    fn bits(e: &[Entry]) -> Vec<(usize, u64)> {
        e.iter().map(|&(c, w)| (c, w.to_bits())).collect()
    }

    /// Positions along one axis of `n` cells of width `h`: random, beyond both walls,
    /// on every face and every centre, and not finite.
    fn coordinates(n: usize, h: f64, next: &mut impl FnMut() -> f64) -> Vec<f64> {
        let mut v: Vec<f64> = (0..40)
            .map(|_| (next() * 1.2 - 0.1) * n as f64 * h)
            .collect();
        for i in 0..=n {
            v.push(i as f64 * h);
            v.push((i as f64 + 0.5) * h);
        }
        v.extend([
            -0.0,
            -h,
            1e300,
            -1e300,
            f64::INFINITY,
            -f64::INFINITY,
            f64::NAN,
        ]);
        v
    }

    /// Every particle's stencils equal the single-point weights of its position, bit
    /// for bit, for both grid kinds and every scheme.
    #[test]
    fn stencils_are_the_point_weights() {
        let mut s = 3u64;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let planar = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
        let spatial = Grid::spatial([4, 5, 3], [0.04, 0.1, 0.03]).unwrap();
        for g in [planar, spatial] {
            let axes: Vec<Vec<f64>> = (0..3)
                .map(|d| coordinates(g.n[d], g.h[d], &mut next))
                .collect();
            let mut p = Particles::default();
            for _ in 0..3000 {
                let x: [f64; 3] = std::array::from_fn(|d| {
                    let a = &axes[d];
                    a[((next() * a.len() as f64) as usize).min(a.len() - 1)]
                });
                p.push([0.0; 3], 0.001, 2700.0).unwrap();
                *p.pos.last_mut().unwrap() = x;
            }
            for porosity in [PorosityScheme::CentreCount, PorosityScheme::CloudInCell] {
                for interpolation in [Interpolation::Cell, Interpolation::Linear] {
                    let mut st = Stencils::new();
                    st.refresh(&g, porosity, interpolation, &p);
                    let size = g.size();
                    let outside = p.pos.iter().filter(|&&x| !inside(x, size)).count();
                    assert_eq!(st.outside(), outside);
                    for (i, &x) in p.pos.iter().enumerate() {
                        assert_eq!(st.cell[i], g.locate(x), "cell of {x:?}");
                        if porosity == PorosityScheme::CloudInCell
                            || interpolation == Interpolation::Linear
                        {
                            let reference = collect(|sink| cell_weights(&g, x, sink));
                            assert_eq!(bits(st.cic(i)), reference, "cell weights of {x:?}");
                        }
                        if interpolation == Interpolation::Linear {
                            for d in 0..g.dims {
                                let reference = collect(|sink| face_weights(&g, d, x, sink));
                                assert_eq!(bits(st.face(i, d)), reference, "face {d} of {x:?}");
                            }
                        }
                    }
                }
            }
        }
    }
}
