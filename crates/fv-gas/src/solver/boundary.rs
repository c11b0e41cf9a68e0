//! Boundary conditions as data. [`patches`] turns the user's [`Boundaries`] into a list
//! of [`Patch`]es (a condition on part of one side of the box); [`Boundary::classify`]
//! walks every boundary point of the velocity lattice once and stores what applies
//! there in arrays — the kind of every face ([`FaceKind`]) and the tangential
//! condition beyond every face along each direction ([`Tangential`]). The step only
//! reads these arrays.
//!
//! To add a boundary condition:
//! 1. If it is a new kind of patch (a side inlet, a second outlet, a wall moving on
//!    another side), push its [`Patch`] in [`patches`] — the stencils of `lattice.rs`,
//!    `convection.rs`, `diffusion.rs` and `stress.rs` are built from the classified
//!    arrays and follow: a [`Condition::Inlet`] or [`Condition::Wall`] may sit on any
//!    side, a [`Condition::Outlet`] on any high side (x, y or z maximum). The input
//!    checks ([`check_inlets`], and [`GasError::InletNoFace`]'s message) describe
//!    inlets on the bottom; say what a new placement allows there.
//! 2. If it is a new [`Condition`], say in [`Condition::face_kind`] what it makes of the
//!    faces normal to its side and in [`Condition::tangential`] what it imposes on the
//!    velocity components along it.
//! 3. Pin it with a test in `tests/validation.rs` (an analytic or conservation check)
//!    and keep `tests/golden.rs` unchanged.
//!
//! An outlet on a low side or a periodic pair would also need the stencil builders to
//! reach across the boundary (the unknown faces' cells below and above, the lattice
//! neighbours).

use super::check;
use crate::{Boundaries, GasError, Grid, Top};

/// What a face of the velocity lattice is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum FaceKind {
    /// Between two cells: solved for.
    Interior,
    /// On an outlet: solved for, with the boundary `pressure` (Pa) half a cell away.
    Outlet { pressure: f64 },
    /// Prescribed normal velocity `u` (m/s; walls 0, inlets) with the boundary porosity.
    Fixed { u: f64, eps: f64 },
}

impl FaceKind {
    /// Whether the face's velocity is prescribed (not an unknown).
    #[inline]
    pub fn is_fixed(self) -> bool {
        matches!(self, Self::Fixed { .. })
    }
}

/// The condition a side imposes on a velocity component tangential to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Tangential {
    /// The wall's velocity (m/s): no slip.
    Value(f64),
    /// The value of the face next to the side (an outlet).
    ZeroGradient,
}

/// A side of the box: the axis normal to it and whether it is the high end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Side {
    pub axis: usize,
    pub high: bool,
}

/// What a patch imposes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Condition {
    /// A no-slip wall moving with `velocity` (m/s) in its plane.
    Wall { velocity: [f64; 3] },
    /// Inflow at `velocity` (m/s, superficial, into the domain) with boundary porosity
    /// 1; `inlet` is its index in [`Boundaries::inlets`].
    Inlet { velocity: f64, inlet: usize },
    /// A fixed (gauge) `pressure` (Pa), zero-gradient velocity and porosity.
    Outlet { pressure: f64 },
}

/// Where nothing else is said: a wall at rest.
const DEFAULT: Condition = Condition::Wall { velocity: [0.0; 3] };

impl Condition {
    /// The kind of a face normal to a side carrying this condition.
    fn face_kind(self, side: Side) -> FaceKind {
        match self {
            Self::Wall { .. } => FaceKind::Fixed { u: 0.0, eps: 1.0 },
            Self::Inlet { velocity, .. } => FaceKind::Fixed {
                u: if side.high { -velocity } else { velocity },
                eps: 1.0,
            },
            Self::Outlet { pressure } => FaceKind::Outlet { pressure },
        }
    }

    /// The condition on velocity component `d` (tangential to the side).
    fn tangential(self, d: usize) -> Tangential {
        match self {
            Self::Wall { velocity } => Tangential::Value(velocity[d]),
            Self::Inlet { .. } => Tangential::Value(0.0),
            Self::Outlet { .. } => Tangential::ZeroGradient,
        }
    }
}

/// A condition on the boundary points of one side whose coordinates lie in `extent`
/// (m, `[min, max]` per axis, inclusive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Patch {
    pub side: Side,
    pub extent: [[f64; 2]; 3],
    pub condition: Condition,
}

impl Patch {
    fn covers(&self, side: Side, x: [f64; 3]) -> bool {
        self.side == side
            && (0..3)
                .all(|a| a == side.axis || (x[a] >= self.extent[a][0] && x[a] <= self.extent[a][1]))
    }
}

/// Everywhere along an axis.
const ALL: [f64; 2] = [f64::NEG_INFINITY, f64::INFINITY];

/// The patches of `bc`: the inlets on the bottom (their x range, and their z range or
/// the whole depth), the top over the whole top side. The other sides are walls at rest ([`DEFAULT`]).
pub(crate) fn patches(bc: &Boundaries) -> Vec<Patch> {
    let bottom = Side {
        axis: 1,
        high: false,
    };
    let top = Side {
        axis: 1,
        high: true,
    };
    let mut list: Vec<Patch> = bc
        .inlets
        .iter()
        .enumerate()
        .map(|(inlet, i)| Patch {
            side: bottom,
            extent: [[i.x_min, i.x_max], ALL, i.z_range()],
            condition: Condition::Inlet {
                velocity: i.velocity,
                inlet,
            },
        })
        .collect();
    list.push(Patch {
        side: top,
        extent: [ALL; 3],
        condition: match bc.top {
            Top::Outlet { pressure } => Condition::Outlet { pressure },
            Top::MovingWall { velocity } => Condition::Wall {
                velocity: [velocity, 0.0, 0.0],
            },
        },
    });
    list
}

/// Refuses inlets outside the bottom wall, reversed, or with a non-finite velocity.
pub(crate) fn check_inlets(grid: &Grid, bc: &Boundaries) -> Result<(), GasError> {
    let width = grid.h[0] * grid.n[0] as f64;
    for inlet in &bc.inlets {
        check(
            inlet.x_min >= 0.0 && inlet.x_max <= width * (1.0 + 1e-12) && inlet.x_min < inlet.x_max,
            "inlet.x_min/x_max",
            inlet.x_min,
            "0 <= x_min < x_max <= the bottom wall's width",
        )?;
        check(
            inlet.velocity.is_finite(),
            "inlet.velocity",
            inlet.velocity,
            "finite",
        )?;
        check_depth(grid, inlet)?;
    }
    Ok(())
}

/// Refuses an inlet's z range outside the bottom wall's depth or reversed, and on a
/// grid of one cell through the depth, one that does not cover the whole depth.
fn check_depth(grid: &Grid, inlet: &crate::Inlet) -> Result<(), GasError> {
    if inlet.z_min.is_none() && inlet.z_max.is_none() {
        return Ok(());
    }
    let depth = grid.h[2] * grid.n[2] as f64;
    let (lo, hi) = (inlet.z_min.unwrap_or(0.0), inlet.z_max.unwrap_or(depth));
    let within = "0 <= z_min < z_max <= the bottom wall's depth";
    check(lo >= 0.0 && lo < hi, "inlet.z_min", lo, within)?;
    check(
        hi <= depth * (1.0 + 1e-12) && lo < hi,
        "inlet.z_max",
        hi,
        within,
    )?;
    if grid.n[2] == 1 {
        let whole = "the whole depth on a grid of one cell through it: z_min = 0";
        check(lo <= 0.0, "inlet.z_min", lo, whole)?;
        let whole = "the whole depth on a grid of one cell through it: z_max = the depth";
        check(hi >= depth * (1.0 - 1e-12), "inlet.z_max", hi, whole)?;
    }
    Ok(())
}

/// The classified boundary: what every face is and what lies beyond it.
#[derive(Debug, Clone)]
pub(crate) struct Boundary {
    /// Per component `d`, the kind of every `d`-face ([`Grid::face`] order).
    pub kinds: [Vec<FaceKind>; 3],
    /// Per component `d` and `d`-face, slot `2 e + side` (`side` 0 low, 1 high) for
    /// `e ≠ d`: the condition of the side where the face's lattice line along `e`
    /// ends (the slots `e = d` are unused).
    pub beyond: [Vec<[Tangential; 6]>; 3],
    /// Whether any face is an outlet (else the pressure needs a reference cell).
    pub has_outlet: bool,
    /// Per inlet of [`Boundaries::inlets`]: its faces `(d, f)` and whether each is on a
    /// high side (inflow along −d).
    pub inlet_faces: Vec<Vec<(usize, usize, bool)>>,
}

impl Boundary {
    /// Classifies every boundary point of `grid` by the first of `patches` covering it
    /// (else [`DEFAULT`]); `inlets` is the number of inlets the patches refer to.
    /// Refuses inlets that share a face, cover none, or blow into a closed domain.
    pub fn classify(grid: &Grid, patches: &[Patch], inlets: usize) -> Result<Self, GasError> {
        let mut inlet_faces = vec![Vec::new(); inlets];
        let mut kinds: [Vec<FaceKind>; 3] = Default::default();
        for (d, kinds_d) in kinds.iter_mut().enumerate().take(grid.dims) {
            *kinds_d = face_kinds(grid, patches, d, &mut inlet_faces)?;
        }
        let has_outlet = kinds
            .iter()
            .any(|k| k.iter().any(|f| matches!(f, FaceKind::Outlet { .. })));
        let bnd = Self {
            beyond: std::array::from_fn(|d| beyond(grid, patches, d)),
            kinds,
            has_outlet,
            inlet_faces,
        };
        for patch in patches {
            if let Condition::Inlet { velocity, inlet } = patch.condition {
                bnd.check_covers_a_face(grid, patch, inlet)?;
                bnd.check_inflow(inlet, velocity)?;
            }
        }
        Ok(bnd)
    }

    /// Refuses an inlet velocity other than 0 where no mass can leave.
    pub fn check_inflow(&self, inlet: usize, velocity: f64) -> Result<(), GasError> {
        if self.has_outlet || velocity == 0.0 {
            Ok(())
        } else {
            Err(GasError::ClosedInflow { inlet, velocity })
        }
    }

    fn check_covers_a_face(
        &self,
        grid: &Grid,
        patch: &Patch,
        inlet: usize,
    ) -> Result<(), GasError> {
        if self.inlet_faces[inlet].is_empty() {
            let [x_min, x_max] = patch.extent[0];
            let x_covers = (0..grid.n[0]).any(|i| {
                let x = (i as f64 + 0.5) * grid.h[0];
                x >= x_min && x <= x_max
            });
            if x_covers {
                let [z_min, z_max] = patch.extent[2];
                return Err(GasError::InletNoFaceInDepth {
                    inlet,
                    z_min,
                    z_max,
                    spacing: grid.h[2],
                });
            }
            return Err(GasError::InletNoFace {
                inlet,
                x_min: patch.extent[0][0],
                x_max: patch.extent[0][1],
                spacing: grid.h[0],
            });
        }
        Ok(())
    }

    /// Sets the velocity of every face of `inlet` (its porosity stays 1).
    pub fn set_inlet_velocity(&mut self, inlet: usize, velocity: f64) {
        for &(d, f, high) in &self.inlet_faces[inlet] {
            let u = if high { -velocity } else { velocity };
            self.kinds[d][f] = FaceKind::Fixed { u, eps: 1.0 };
        }
    }
}

/// The condition at boundary point `x` of `side`.
fn condition_at(patches: &[Patch], side: Side, x: [f64; 3]) -> Condition {
    patches
        .iter()
        .find(|p| p.covers(side, x))
        .map_or(DEFAULT, |p| p.condition)
}

/// Position (m) of the `d`-face at lattice point `p`.
fn face_centre(grid: &Grid, d: usize, p: [usize; 3]) -> [f64; 3] {
    std::array::from_fn(|a| {
        if a == d {
            p[a] as f64 * grid.h[a]
        } else {
            (p[a] as f64 + 0.5) * grid.h[a]
        }
    })
}

/// Calls `f(p, face)` for every lattice point of the `d`-faces, in face order.
fn for_each_face(grid: &Grid, d: usize, mut f: impl FnMut([usize; 3], usize)) {
    let nf = grid.face_dims(d);
    for k in 0..nf[2] {
        for j in 0..nf[1] {
            for i in 0..nf[0] {
                f([i, j, k], grid.face(d, i, j, k));
            }
        }
    }
}

fn face_kinds(
    grid: &Grid,
    patches: &[Patch],
    d: usize,
    inlet_faces: &mut [Vec<(usize, usize, bool)>],
) -> Result<Vec<FaceKind>, GasError> {
    let mut kinds = Vec::with_capacity(grid.faces(d));
    let mut overlap = None;
    for_each_face(grid, d, |p, f| {
        let q = p[d];
        if q > 0 && q < grid.n[d] {
            kinds.push(FaceKind::Interior);
            return;
        }
        let side = Side {
            axis: d,
            high: q == grid.n[d],
        };
        let x = face_centre(grid, d, p);
        let condition = condition_at(patches, side, x);
        if let Condition::Inlet { inlet, .. } = condition {
            inlet_faces[inlet].push((d, f, side.high));
            if let Some(second) = other_inlet(patches, side, x, inlet) {
                overlap.get_or_insert(GasError::InletOverlap {
                    first: inlet,
                    second,
                    at: x,
                });
            }
        }
        kinds.push(condition.face_kind(side));
    });
    overlap.map_or(Ok(kinds), Err)
}

/// An inlet other than `first` covering the boundary point `x` of `side`.
fn other_inlet(patches: &[Patch], side: Side, x: [f64; 3], first: usize) -> Option<usize> {
    patches.iter().find_map(|p| match p.condition {
        Condition::Inlet { inlet, .. } if inlet != first && p.covers(side, x) => Some(inlet),
        _ => None,
    })
}

fn beyond(grid: &Grid, patches: &[Patch], d: usize) -> Vec<[Tangential; 6]> {
    if d >= grid.dims {
        return Vec::new();
    }
    let mut out = Vec::with_capacity(grid.faces(d));
    for_each_face(grid, d, |p, _| {
        let mut slots = [Tangential::ZeroGradient; 6];
        for e in (0..grid.dims).filter(|&e| e != d) {
            for (s, high) in [(0, false), (1, true)] {
                let side = Side { axis: e, high };
                let mut x = face_centre(grid, d, p);
                x[e] = if high {
                    grid.n[e] as f64 * grid.h[e]
                } else {
                    0.0
                };
                slots[2 * e + s] = condition_at(patches, side, x).tangential(d);
            }
        }
        out.push(slots);
    });
    out
}
