//! The planar grid's fast path of the stencils: the two resolved axes with their
//! counts converted once, the stencils of a chunk of particles built on them, and the
//! view the particle fluid state reads them through (linear interpolation).

use super::{DIRECT, Entry, each, face_velocity_direct, plane_weights};
use fv_gas::Grid;

/// One resolved axis of a planar grid with its counts converted to `f64` once: the
/// weights of [`axis_weights`](super::axis_weights) and
/// [`face_axis_weights`](super::face_axis_weights), the same operations on the same
/// values, without the per-particle conversions and the generic axis loop.
#[derive(Debug, Clone, Copy)]
pub(super) struct PlaneAxis {
    /// Cells along the axis.
    n: usize,
    /// Cell size (m).
    h: f64,
    /// The last cell centre in cell-centre units, `n − 1`.
    last_centre: f64,
    /// The last face in face units, `n`.
    last_face: f64,
}

impl PlaneAxis {
    fn new(n: usize, h: f64) -> Self {
        Self {
            n,
            h,
            last_centre: (n - 1) as f64,
            last_face: n as f64,
        }
    }

    /// [`axis_weights`](super::axis_weights) of `q = x / h`.
    #[inline]
    fn centre(self, q: f64) -> [(usize, f64); 2] {
        let s = q - 0.5;
        if s.is_nan() || s <= 0.0 {
            return [(0, 1.0), (0, 0.0)];
        }
        if s >= self.last_centre {
            return [(self.n - 1, 1.0), (self.n - 1, 0.0)];
        }
        // `s` is in (0, n − 1): the truncation is its floor, an integer that `f64`
        // holds exactly, so `t` is the same bits as through `usize`.
        let i = s as i64;
        let t = s - i as f64;
        let i = i as usize;
        [(i, 1.0 - t), (i + 1, t)]
    }

    /// [`face_axis_weights`](super::face_axis_weights) of `q = x / h`.
    #[inline]
    fn face(self, q: f64) -> [(usize, f64); 2] {
        // `q.clamp(0.0, n)` without its check of the bounds (0 < n): the same value,
        // NaN and −0 kept.
        let s = if q < 0.0 {
            0.0
        } else if q > self.last_face {
            self.last_face
        } else {
            q
        };
        // `s` is in [0, n] (or NaN, which casts to 0), as in `face_axis_weights`.
        let i = (s as i64).min(self.n as i64 - 1);
        let t = s - i as f64;
        let i = i as usize;
        [(i, 1.0 - t), (i + 1, t)]
    }
}

/// The two resolved axes of a planar grid (one cell through z), for
/// [`build_plane_chunk`].
#[derive(Debug, Clone, Copy)]
pub(super) struct Plane {
    x: PlaneAxis,
    y: PlaneAxis,
    /// The box `[0, n h]` of the grid per axis (m), for the outside count.
    size: [f64; 3],
}

impl Plane {
    /// The plane of `g`, if `g` is planar with one cell through z (the other grids take
    /// the general [`build_particle`](super::build_particle)).
    pub(super) fn of(g: &Grid) -> Option<Self> {
        (g.dims == 2 && g.n[2] == 1).then(|| Self {
            x: PlaneAxis::new(g.n[0], g.h[0]),
            y: PlaneAxis::new(g.n[1], g.h[1]),
            size: g.size(),
        })
    }

    /// [`inside`](super::inside) without its short circuit.
    #[inline]
    fn inside(&self, x: [f64; 3]) -> bool {
        let size = self.size;
        (x[0] >= 0.0)
            & (x[0] <= size[0])
            & (x[1] >= 0.0)
            & (x[1] <= size[1])
            & (x[2] >= 0.0)
            & (x[2] <= size[2])
    }
}

/// [`build_particle`](super::build_particle) of the particles `x` of a planar grid,
/// `PER` stencils each (0, 1 or 3), also copying the positions into `pos`; returns the
/// count outside the grid's box. The same weights as `build_particle`: its z axis is
/// [`UNRESOLVED`](super::UNRESOLVED) with cell index 0, so the cell is `i + nx j` and
/// the stencils those of [`build_planar`](super::build_planar).
pub(super) fn build_plane_chunk<const PER: usize>(
    plane: &Plane,
    x: &[[f64; 3]],
    pos: &mut [[f64; 3]],
    cell: &mut [usize],
    out: &mut [Entry],
    count: &mut [u8],
) -> usize {
    let (ax, ay) = (plane.x, plane.y);
    let nx = ax.n;
    // Counted in a pass of its own: six comparisons held across the stencils' work
    // would take registers it needs.
    let outside = x.iter().filter(|&&x| !plane.inside(x)).count();
    let slots = PER * 4;
    let particles = x.iter().zip(pos.iter_mut()).zip(cell.iter_mut());
    for (i, ((&x, pos), cell)) in particles.enumerate() {
        *pos = x;
        let q = [x[0] / ax.h, x[1] / ay.h];
        let (fx, fy) = (ax.face(q[0]), ay.face(q[1]));
        *cell = fx[0].0 + nx * fy[0].0;
        if PER == 0 {
            continue;
        }
        let out = &mut out[i * slots..(i + 1) * slots];
        let count = &mut count[i * PER..(i + 1) * PER];
        // Centre weights are finite for every position (NaN folds to the low wall).
        let (cx, cy) = (ax.centre(q[0]), ay.centre(q[1]));
        count[0] = plane_weights(&cx, &cy, nx, &mut out[..4]);
        if PER == 1 {
            continue;
        }
        // A NaN coordinate gives NaN face weights, which the unresolved z axis doubles.
        count[1] = if q[0].is_nan() {
            DIRECT
        } else {
            plane_weights(&fx, &cy, nx + 1, &mut out[4..8])
        };
        count[2] = if q[1].is_nan() {
            DIRECT
        } else {
            plane_weights(&cx, &fy, nx, &mut out[8..12])
        };
    }
    outside
}

/// The stencils of a planar grid with linear interpolation
/// ([`Stencils::plane_linear`](super::Stencils::plane_linear)).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlaneLinear<'a> {
    /// Per particle, the cell weights (slots 0..4) and the face weights of x (4..8)
    /// and y (8..12).
    pub slots: &'a [[Entry; 12]],
    /// Per particle, the counts of its three stencils.
    pub count: &'a [[u8; 3]],
    /// The positions, for a [`DIRECT`](super::DIRECT) face stencil.
    pub pos: &'a [[f64; 3]],
}

impl PlaneLinear<'_> {
    /// [`Stencils::face_velocity`](super::Stencils::face_velocity) of component `d` (0 or
    /// 1) of particle `i`, from its slots `e` and counts `m`.
    #[inline(always)]
    pub fn face_velocity(
        &self,
        g: &Grid,
        i: usize,
        e: &[Entry; 12],
        m: &[u8; 3],
        d: usize,
        vel: &[f64],
    ) -> f64 {
        let count = m[1 + d];
        if count == DIRECT {
            return face_velocity_direct(g, d, self.pos[i], vel);
        }
        let e = &e[4 + 4 * d..8 + 4 * d];
        let mut u = 0.0;
        // A planar count other than `DIRECT` is at most 4: the `min` changes nothing
        // but spares the slice its bounds check.
        each(&e[..usize::from(count).min(4)], |f, ww| u += ww * vel[f]);
        u
    }

    /// The cell weights of particle `i` from its slots `e` and counts `m`.
    #[inline(always)]
    pub fn cic<'e>(e: &'e [Entry; 12], m: &[u8; 3]) -> &'e [Entry] {
        // At most 4 (never `DIRECT`): the `min` only spares the bounds check.
        &e[..usize::from(m[0]).min(4)]
    }
}
