//! Per-particle stencils: the cells and faces a particle reads from and writes to, with
//! their weights, built once at the particles' positions and reused by every coupling
//! call at those positions.

use crate::porosity_at::PorosityAt;
use crate::sizes::CellSizes;
use crate::{Interpolation, PorosityScheme};
use dem_contact::{Par, Particles};
use fv_gas::Grid;
use rayon::prelude::*;

mod plane;

pub(crate) use plane::PlaneLinear;
use plane::{Plane, build_plane_chunk};

/// A cell or face index with its weight.
pub(crate) type Entry = (usize, f64);

/// Particles per rayon task of the per-particle loops: a fixed split, so that the
/// results do not depend on the thread count (each particle's are its own anyway).
pub(crate) const CHUNK: usize = 256;

/// The count of a stencil that did not fit its slots (a planar grid's face stencil at
/// a NaN coordinate, whose unresolved z axis then gives twice the entries): read from
/// the position with [`face_weights`] instead.
const DIRECT: u8 = u8::MAX;

/// Bilinear weights along one axis of cell centres, from the position in cell units
/// `q = x / h`: `(cell index along the axis, weight)` twice.
#[inline]
fn axis_weights(q: f64, n: usize) -> [(usize, f64); 2] {
    // Position in cell-centre units; beyond the outermost centres the weight stays in
    // the wall cell (folded back), so the weights always sum to 1.
    let s = q - 0.5;
    // `!(s > 0)` also catches NaN; a point beyond the last centre (or infinitely far)
    // folds into the last cell without an index overflow.
    if s.is_nan() || s <= 0.0 {
        return [(0, 1.0), (0, 0.0)];
    }
    if s >= (n - 1) as f64 {
        return [(n - 1, 1.0), (n - 1, 0.0)];
    }
    // `s` is in (0, n − 1) here: through `i64` the truncation is the same and
    // cheaper than the saturating conversion to `usize`.
    let i = s as i64 as usize;
    let t = s - i as f64;
    [(i, 1.0 - t), (i + 1, t)]
}

/// Linear weights along the face lattice of an axis (faces at `i h`, `i = 0..=n`), from
/// `q = x / h`, clamped to the outermost faces.
#[inline]
fn face_axis_weights(q: f64, n: usize) -> [(usize, f64); 2] {
    let s = q.clamp(0.0, n as f64);
    // The lattice has n + 1 faces; the pair starts at most at the last-but-one. `s` is
    // in [0, n] (or NaN, which casts to 0), so truncation is its floor, the same
    // through `i64` as to `usize`. The pair's first face is also the index of the cell
    // holding `x` along the axis (see `build_particle`).
    let i = (s as i64 as usize).min(n - 1);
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

/// [`tensor_weights`] of a planar grid into `out`, returning the count: the z axis is
/// [`UNRESOLVED`], so its first weight (1) leaves `wx wy` unchanged and its second (0)
/// gives only zeros, skipped, provided `wx wy` is finite. The caller guarantees that.
#[inline]
fn plane_weights(
    ax: &[(usize, f64); 2],
    ay: &[(usize, f64); 2],
    nx: usize,
    out: &mut [Entry],
) -> u8 {
    let out: &mut [Entry; 4] = (&mut out[..4]).try_into().expect("4 slots");
    let [(i0, wx0), (i1, wx1)] = *ax;
    let [(j0, wy0), (j1, wy1)] = *ay;
    let all: [Entry; 4] = [
        (i0 + nx * j0, wx0 * wy0),
        (i1 + nx * j0, wx1 * wy0),
        (i0 + nx * j1, wx0 * wy1),
        (i1 + nx * j1, wx1 * wy1),
    ];
    // The usual case, a particle off the walls and off the centre lines: all four.
    *out = all;
    if (all[0].1 != 0.0) & (all[1].1 != 0.0) & (all[2].1 != 0.0) & (all[3].1 != 0.0) {
        return 4;
    }
    let mut m = 0;
    for e in all {
        // Written unconditionally, kept by counting it: `m` is at most 3 before each of
        // the four writes, so `m & 3` is `m` and needs no bounds check.
        out[m & 3] = e;
        m += usize::from(e.1 != 0.0);
    }
    m as u8
}

/// [`tensor_weights`] into `out` (at most 8 entries), returning the count.
fn spatial_weights(axes: &[[(usize, f64); 2]; 3], nx: usize, ny: usize, out: &mut [Entry]) -> u8 {
    let mut m = 0;
    tensor_weights(axes, nx, ny, |c, w| {
        out[m] = (c, w);
        m += 1;
    });
    m as u8
}

/// The cell-centre axis weights of `x` along every axis of `g`.
fn centre_axes(g: &Grid, x: [f64; 3]) -> [[(usize, f64); 2]; 3] {
    let mut axes = [UNRESOLVED; 3];
    for d in 0..g.dims {
        axes[d] = axis_weights(x[d] / g.h[d], g.n[d]);
    }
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
    let mut axes = centre_axes(g, x);
    axes[d] = face_axis_weights(x[d] / g.h[d], g.n[d]);
    tensor_weights(&axes, nf[0], nf[1], sink);
}

/// [`Stencils::face_velocity`] from the position (a [`DIRECT`] stencil), kept out of
/// the hot loop.
#[cold]
#[inline(never)]
fn face_velocity_direct(g: &Grid, d: usize, x: [f64; 3], vel: &[f64]) -> f64 {
    let mut u = 0.0;
    face_weights(g, d, x, |f, ww| u += ww * vel[f]);
    u
}

/// Whether `x` lies in the box `[0, size]` along every axis (false for NaN).
fn inside(x: [f64; 3], size: [f64; 3]) -> bool {
    (0..3).all(|d| x[d] >= 0.0 && x[d] <= size[d])
}

/// Calls `f(index, weight)` for the entries of the stencil `e` in their order, written
/// out for the four of a particle inside a planar grid.
#[inline(always)]
pub(crate) fn each(e: &[Entry], mut f: impl FnMut(usize, f64)) {
    if let Ok(e) = <&[Entry; 4]>::try_from(e) {
        for &(c, w) in e {
            f(c, w);
        }
    } else {
        for &(c, w) in e {
            f(c, w);
        }
    }
}

/// What a set of stencils was built for.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key {
    grid: Grid,
    porosity: PorosityScheme,
    interpolation: Interpolation,
}

/// Where a particle's stencils lie: every particle has `per_particle` stencils (its
/// cell weights, then its face weights per velocity component) of `stride` slots each.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Layout {
    /// Slots per stencil: `2^dims`, the most non-zero weights of a finite position.
    stride: usize,
    /// Stencils per particle: 0 (centre count and cell values), 1 (cell weights) or
    /// `1 + dims` (cell and face weights, for linear interpolation).
    per_particle: usize,
}

/// The stencils of one particle, built from its position `x` into its slots `out` and
/// counts `count` (empty when the layout has none); returns its cell.
fn build_particle(
    g: &Grid,
    layout: Layout,
    x: [f64; 3],
    out: &mut [Entry],
    count: &mut [u8],
) -> usize {
    // One division per axis serves the cell, the centre and the face weights alike.
    let q: [f64; 3] = std::array::from_fn(|d| x[d] / g.h[d]);
    // The cell holding `x`, clamped into the grid: `Grid::locate` with the floor of the
    // cell coordinate taken by truncation, `(q as usize).min(n − 1)`, which gives the
    // same cell (a negative coordinate or NaN casts to 0, as `locate` clamps it). Along
    // a resolved axis that is the first face of the face-lattice pair: clamping `q` to
    // [0, n] first changes neither the low side (0) nor the high side (n − 1). An axis
    // of one cell (z of a planar grid) needs no conversion.
    let mut faces = [UNRESOLVED; 3];
    for d in 0..g.dims {
        faces[d] = face_axis_weights(q[d], g.n[d]);
    }
    let ijk: [usize; 3] = std::array::from_fn(|d| {
        if d < g.dims {
            faces[d][0].0
        } else if g.n[d] == 1 {
            0
        } else {
            (q[d] as usize).min(g.n[d] - 1)
        }
    });
    let cell = ijk[0] + g.n[0] * (ijk[1] + g.n[1] * ijk[2]);
    if layout.per_particle == 0 {
        return cell;
    }
    if g.dims == 2 {
        build_planar(g, layout, q, &faces, out, count);
        return cell;
    }
    let mut centre = [UNRESOLVED; 3];
    for d in 0..g.dims {
        centre[d] = axis_weights(q[d], g.n[d]);
    }
    let s = layout.stride;
    count[0] = spatial_weights(&centre, g.n[0], g.n[1], &mut out[..s]);
    for d in 0..layout.per_particle - 1 {
        let mut axes = centre;
        axes[d] = faces[d];
        let nx = g.n[0] + usize::from(d == 0);
        let ny = g.n[1] + usize::from(d == 1);
        count[1 + d] = spatial_weights(&axes, nx, ny, &mut out[(1 + d) * s..(2 + d) * s]);
    }
    cell
}

/// [`build_particle`]'s stencils on a planar grid, from `q = x / h`, the two axes
/// written out so that the weights stay in registers.
fn build_planar(
    g: &Grid,
    layout: Layout,
    q: [f64; 3],
    faces: &[[(usize, f64); 2]; 3],
    out: &mut [Entry],
    count: &mut [u8],
) {
    let [nx, ny] = [g.n[0], g.n[1]];
    // Centre weights are finite for every position (NaN folds to the low wall).
    let (cx, cy) = (axis_weights(q[0], nx), axis_weights(q[1], ny));
    count[0] = plane_weights(&cx, &cy, nx, &mut out[..4]);
    if layout.per_particle == 1 {
        return;
    }
    let (out, count) = (&mut out[4..12], &mut count[1..3]);
    // A NaN coordinate gives NaN face weights, which the unresolved z axis doubles.
    count[0] = if q[0].is_nan() {
        DIRECT
    } else {
        plane_weights(&faces[0], &cy, nx + 1, &mut out[..4])
    };
    count[1] = if q[1].is_nan() {
        DIRECT
    } else {
        plane_weights(&cx, &faces[1], nx, &mut out[4..])
    };
}

/// The stencils of a particle set at its current positions, for one coupler: a scratch
/// and cache passed to the `*_with` and `*_par` methods of [`crate::Coupler`].
///
/// Every such call first checks (bit for bit) that the positions, the grid and the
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
    layout: Layout,
    /// Particle `i`'s stencil `k` (0: bilinear cell-centre weights, built for
    /// cloud-in-cell binning or linear interpolation; `1 + d`: face weights of velocity
    /// component `d`, built for linear interpolation) in the slots from
    /// `(i per_particle + k) stride`, its count at `i per_particle + k`.
    entries: Vec<Entry>,
    count: Vec<u8>,
    outside: usize,
    /// Per velocity component, the face velocities the particles see
    /// ([`fv_gas::GasSolver::velocity_inside`]), refilled by every call that
    /// interpolates the gas velocity.
    pub(crate) seen: [Vec<f64>; 3],
    /// Whether the radii are all equal, and the cells' Sauter moments at these
    /// positions (for the cell-mean drag of a polydisperse bed).
    pub(crate) sizes: CellSizes,
    /// The porosity at each particle, kept for the next particle fluid state call at
    /// these positions.
    pub(crate) eps_at: PorosityAt,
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

    /// The entries of stencil `k` of particle `i`, or `None` for [`DIRECT`].
    #[inline]
    fn stencil(&self, i: usize, k: usize) -> Option<&[Entry]> {
        let s = i * self.layout.per_particle + k;
        let m = self.count[s];
        let start = s * self.layout.stride;
        (m != DIRECT).then(|| &self.entries[start..start + usize::from(m)])
    }

    /// The stencils of a planar grid read with linear interpolation, per particle as one
    /// array (its cell weights, then its face weights of x and of y, four slots each)
    /// with their three counts; `None` for any other layout. Three stencils of four
    /// slots are built only for linear interpolation on a planar grid (face stencils
    /// only for linear interpolation, `build`'s `need_face`).
    pub(crate) fn plane_linear(&self) -> Option<PlaneLinear<'_>> {
        let layout = self.layout;
        if layout.stride != 4 || layout.per_particle != 3 {
            return None;
        }
        debug_assert_eq!(
            self.key.map(|k| k.interpolation),
            Some(Interpolation::Linear)
        );
        let (slots, _) = self.entries.as_chunks::<12>();
        let (count, _) = self.count.as_chunks::<3>();
        Some(PlaneLinear {
            slots,
            count,
            pos: &self.pos,
        })
    }

    /// The cell-centre weights of every particle, in particle order. Only for a layout
    /// with cell weights (cloud-in-cell binning or linear interpolation): a layout
    /// without stencils has no slots to walk.
    #[inline]
    pub(crate) fn cic_each(&self) -> impl Iterator<Item = &[Entry]> {
        let Layout {
            stride,
            per_particle,
        } = self.layout;
        let slots = self.entries.chunks_exact(stride * per_particle);
        let counts = self.count.chunks_exact(per_particle);
        slots.zip(counts).map(|(e, m)| &e[..usize::from(m[0])])
    }

    /// The cell-centre weights of particle `i` (never [`DIRECT`]: centre weights are
    /// finite at every position).
    #[inline]
    pub(crate) fn cic(&self, i: usize) -> &[Entry] {
        let s = i * self.layout.per_particle;
        let start = s * self.layout.stride;
        &self.entries[start..start + usize::from(self.count[s])]
    }

    /// Velocity component `d` at particle `i` from the face velocities `vel`: the sum of
    /// weight times face value over its face weights, in their order, from 0.
    #[inline]
    pub(crate) fn face_velocity(&self, g: &Grid, i: usize, d: usize, vel: &[f64]) -> f64 {
        match self.stencil(i, 1 + d) {
            Some(e) => {
                let mut u = 0.0;
                each(e, |f, ww| u += ww * vel[f]);
                u
            }
            None => face_velocity_direct(g, d, self.pos[i], vel),
        }
    }

    /// Makes the stencils those of `p` on `grid` with these schemes, rebuilding only if
    /// they are not already; the build runs as `par` says.
    pub(crate) fn refresh(
        &mut self,
        grid: &Grid,
        porosity: PorosityScheme,
        interpolation: Interpolation,
        p: &Particles,
        par: Par,
    ) {
        let key = Key {
            grid: *grid,
            porosity,
            interpolation,
        };
        if self.key != Some(key) || !same_bits(&self.pos, &p.pos) {
            self.build(key, &p.pos, par);
        }
    }

    fn build(&mut self, key: Key, pos: &[[f64; 3]], par: Par) {
        let g = key.grid;
        let need_cic = key.porosity == PorosityScheme::CloudInCell
            || key.interpolation == Interpolation::Linear;
        let need_face = key.interpolation == Interpolation::Linear;
        let layout = Layout {
            stride: 1 << g.dims,
            per_particle: usize::from(need_cic) + if need_face { g.dims } else { 0 },
        };
        self.key = Some(key);
        self.layout = layout;
        self.sizes.moved();
        self.eps_at.moved();
        let n = pos.len();
        // Every slot is overwritten below: resizing only grows or shrinks.
        self.pos.resize(n, [0.0; 3]);
        self.cell.resize(n, 0);
        self.count.resize(n * layout.per_particle, 0);
        self.entries
            .resize(n * layout.per_particle * layout.stride, (0, 0.0));
        let plane = Plane::of(&g);
        let size = g.size();
        let chunk = |x: &[[f64; 3]],
                     pos: &mut [[f64; 3]],
                     cell: &mut [usize],
                     out: &mut [Entry],
                     count: &mut [u8]| {
            match (&plane, layout.per_particle) {
                (Some(plane), 0) => build_plane_chunk::<0>(plane, x, pos, cell, out, count),
                (Some(plane), 1) => build_plane_chunk::<1>(plane, x, pos, cell, out, count),
                // 1 + dims with linear interpolation.
                (Some(plane), _) => build_plane_chunk::<3>(plane, x, pos, cell, out, count),
                (None, _) => build_chunk(&g, layout, size, x, pos, cell, out, count),
            }
        };
        let (per, slots) = (layout.per_particle, layout.per_particle * layout.stride);
        self.outside = match (par, per) {
            (Par::Seq, _) => chunk(
                pos,
                &mut self.pos,
                &mut self.cell,
                &mut self.entries,
                &mut self.count,
            ),
            (Par::Rayon, 0) => pos
                .par_chunks(CHUNK)
                .zip(self.pos.par_chunks_mut(CHUNK))
                .zip(self.cell.par_chunks_mut(CHUNK))
                .map(|((x, pos_out), cell)| chunk(x, pos_out, cell, &mut [], &mut []))
                .sum(),
            (Par::Rayon, _) => pos
                .par_chunks(CHUNK)
                .zip(self.pos.par_chunks_mut(CHUNK))
                .zip(self.cell.par_chunks_mut(CHUNK))
                .zip(self.entries.par_chunks_mut(CHUNK * slots))
                .zip(self.count.par_chunks_mut(CHUNK * per))
                .map(|((((x, pos_out), cell), out), count)| chunk(x, pos_out, cell, out, count))
                .sum(),
        };
    }
}

/// [`build_particle`] of the particles `x` on any grid, also copying the positions into
/// `pos`; returns the count outside the box `[0, size]`.
#[allow(clippy::too_many_arguments)]
fn build_chunk(
    g: &Grid,
    layout: Layout,
    size: [f64; 3],
    x: &[[f64; 3]],
    pos: &mut [[f64; 3]],
    cell: &mut [usize],
    out: &mut [Entry],
    count: &mut [u8],
) -> usize {
    let mut outside = 0;
    let (per, slots) = (layout.per_particle, layout.per_particle * layout.stride);
    for (i, &x) in x.iter().enumerate() {
        pos[i] = x;
        outside += usize::from(!inside(x, size));
        cell[i] = build_particle(
            g,
            layout,
            x,
            &mut out[i * slots..(i + 1) * slots],
            &mut count[i * per..(i + 1) * per],
        );
    }
    outside
}

/// Whether two position lists are the same bit for bit: the differing bits of a block
/// of coordinates are gathered without a branch, then the blocks are checked in turn.
fn same_bits(a: &[[f64; 3]], b: &[[f64; 3]]) -> bool {
    const BLOCK: usize = 64;
    let (a, b) = (a.as_flattened(), b.as_flattened());
    a.len() == b.len()
        && a.chunks(BLOCK).zip(b.chunks(BLOCK)).all(|(a, b)| {
            let differ = a
                .iter()
                .zip(b)
                .fold(0u64, |acc, (x, y)| acc | (x.to_bits() ^ y.to_bits()));
            differ == 0
        })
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
                    for par in [Par::Seq, Par::Rayon] {
                        let mut st = Stencils::new();
                        st.refresh(&g, porosity, interpolation, &p, par);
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
                                    // Only a NaN coordinate is read from the position.
                                    match st.stencil(i, 1 + d) {
                                        Some(e) => {
                                            assert_eq!(bits(e), reference, "face {d} of {x:?}")
                                        }
                                        None => assert!(g.dims == 2 && x[d].is_nan(), "{x:?}"),
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}
