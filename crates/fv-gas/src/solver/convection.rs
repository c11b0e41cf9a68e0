//! Explicit convection of `rho eps u_d` (density and porosity of the start of the
//! step) through the faces of each velocity control
//! volume, with the upwind or van Leer reconstruction.
//!
//! Where each control volume's fluxes and velocities come from depends only on the grid
//! and the classified boundary, so it is found once ([`ConvectionStencils::new`]): per
//! unknown face and direction, the two control-volume faces (what carries the mass
//! flux) and the five velocities along the line (lattice faces, or boundary values
//! kept in a ghost list). Two neighbouring control volumes share the face between
//! them: where both see the same mass flux and the same four velocities across it,
//! it is one [`CvFace`], whose flux the step evaluates once for both (the lower one
//! gains it, the upper one loses it: the same value with the sign flipped, as the
//! product with the side's sign −1 or 1 gives exactly). The step only indexes.

use super::GasSolver;
use super::boundary::{Boundary, FaceKind, Tangential};
use super::lattice::Unknown;
use super::porosity::Porosity;
use crate::{Convection, GasError, Grid};
use std::collections::HashMap;

fn van_leer_limiter(r: f64) -> f64 {
    (r + r.abs()) / (1.0 + r.abs())
}

/// No velocity: beyond a boundary normal to the component.
const NONE: u32 = u32::MAX;

/// What crosses one control-volume face.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Carrier {
    /// Nothing convected (a boundary normal to the component on this side).
    Nothing,
    /// Beyond an outlet: the face's own momentum leaves (zero gradient).
    Outlet,
    /// The mass flux `rho w 0.5 (u_e[a] + u_e[b])`, `w` the cell (along `d`) or edge
    /// (across) porosity at `weight`.
    Flux { a: u32, b: u32, weight: u32 },
}

/// One direction `e` of one unknown face's control volume.
#[derive(Debug, Clone, Copy)]
struct Line {
    /// The control-volume faces on the low and the high side.
    sides: [Carrier; 2],
    /// The velocity at lattice offsets −2..=2 along `e`: an index into the component's
    /// faces followed by its ghost values, or [`NONE`].
    points: [u32; 5],
}

/// A control-volume face between the lattice points `A` (below, along `e`) and `B`:
/// what carries its mass flux and where the velocities `AA`, `A`, `B`, `BB` along its
/// line come from (indices into the component's faces and ghosts; `AA` and `BB` may be
/// [`NONE`], then the upwind value is not corrected).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct CvFace {
    /// The mass flux `rho w 0.5 (u_e[a] + u_e[b])`, `w` the cell (along `d`) or edge
    /// (across) porosity at `weight`.
    a: u32,
    b: u32,
    weight: u32,
    points: [u32; 4],
}

/// What one side of a control volume along `e` contributes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum CvSide {
    /// Nothing (a boundary normal to the component, or no velocity to convect).
    Nothing,
    /// Beyond an outlet: the face's own momentum leaves (zero gradient).
    Outlet,
    /// The flux of the [`CvFace`] at this index of the direction's list.
    Face(u32),
}

/// The convection stencils of every unknown face, per component.
#[derive(Debug, Clone)]
pub(crate) struct ConvectionStencils {
    /// Per component `d` and direction `e`: the distinct control-volume faces.
    faces: [[Vec<CvFace>; 3]; 3],
    /// Per component: `dims` pairs (low, high side) per unknown face, in unknown order.
    sides: [Vec<[CvSide; 2]>; 3],
    /// Per component: the boundary values the lines point at beyond the faces.
    ghosts: [Vec<f64>; 3],
}

/// Work arrays of [`GasSolver::convection_field`].
#[derive(Debug, Clone, Default)]
pub(crate) struct ConvectionScratch {
    /// The component's velocities followed by its ghost values.
    ext: Vec<f64>,
    /// Per direction: the flux of each control-volume face, per unit volume.
    flux: [Vec<f64>; 3],
}

/// Lengths and strides of the lattice of one velocity component's faces.
#[derive(Debug, Clone, Copy)]
struct FaceLattice {
    len: [usize; 3],
    stride: [usize; 3],
}

impl FaceLattice {
    fn new(grid: &Grid, d: usize) -> Self {
        let len = grid.face_dims(d);
        Self {
            len,
            stride: [1, len[0], len[0] * len[1]],
        }
    }

    /// The lattice point of face `f`.
    fn point(&self, f: usize) -> [usize; 3] {
        [
            f % self.len[0],
            (f / self.len[0]) % self.len[1],
            f / self.stride[2],
        ]
    }
}

fn index(i: usize) -> Result<u32, GasError> {
    u32::try_from(i)
        .ok()
        .filter(|&v| v != NONE)
        .ok_or(GasError::Parameter {
            field: "grid faces",
            value: i as f64,
            allowed: "fewer than 2^32 - 1 faces per component",
        })
}

/// Builds the stencils of one component.
struct Builder<'a> {
    grid: &'a Grid,
    bnd: &'a Boundary,
    por: &'a Porosity,
    lat: [FaceLattice; 3],
    ghosts: Vec<f64>,
}

impl Builder<'_> {
    fn line(&mut self, d: usize, e: usize, f: usize) -> Result<Line, GasError> {
        let p = self.lat[d].point(f);
        let mut points = [NONE; 5];
        for (slot, offset) in points.iter_mut().zip(-2isize..=2) {
            *slot = self.point(d, e, p, f, offset)?;
        }
        Ok(Line {
            sides: [self.carrier(d, e, p, f, -1)?, self.carrier(d, e, p, f, 1)?],
            points,
        })
    }

    /// What carries the mass flux through the control-volume face on side `s`.
    fn carrier(
        &self,
        d: usize,
        e: usize,
        p: [usize; 3],
        f: usize,
        s: isize,
    ) -> Result<Carrier, GasError> {
        let g = self.grid;
        // CV face between lattice points p and p + s e_e; `lo_row` is the lower one.
        let lo_row = if s < 0 {
            p[e] as isize - 1
        } else {
            p[e] as isize
        };
        if e == d {
            if lo_row < 0 {
                return Ok(Carrier::Nothing);
            }
            if lo_row as usize >= g.n[d] {
                let outlet = matches!(self.bnd.kinds[d][f], FaceKind::Outlet { .. });
                return Ok(if outlet {
                    Carrier::Outlet
                } else {
                    Carrier::Nothing
                });
            }
            // At the centre of the cell between faces lo_row and lo_row + 1.
            let stride = self.lat[d].stride[d];
            let below = (f as isize + (lo_row - p[d] as isize) * stride as isize) as usize;
            let mut c = p;
            c[d] = lo_row as usize;
            return Ok(Carrier::Flux {
                a: index(below)?,
                b: index(below + stride)?,
                weight: index(g.index(c[0], c[1], c[2]))?,
            });
        }
        // At the e-face row lo_row + 1, between the cells p[d] - 1 and p[d].
        if p[d] == 0 || p[d] >= g.n[d] {
            return Ok(Carrier::Nothing);
        }
        let mut c1 = p;
        c1[e] = (lo_row + 1) as usize;
        let f1 = g.face(e, c1[0], c1[1], c1[2]);
        Ok(Carrier::Flux {
            a: index(f1 - self.lat[e].stride[d])?,
            b: index(f1)?,
            weight: index(self.por.edge_index(d, e, p, lo_row).1)?,
        })
    }

    /// Where the velocity at lattice offset `s` along `e` from face `f` comes from.
    fn point(
        &mut self,
        d: usize,
        e: usize,
        p: [usize; 3],
        f: usize,
        s: isize,
    ) -> Result<u32, GasError> {
        let lat = &self.lat[d];
        let q = p[e] as isize + s;
        if q >= 0 && q < lat.len[e] as isize {
            return index((f as isize + s * lat.stride[e] as isize) as usize);
        }
        if e == d {
            return Ok(NONE);
        }
        match self.bnd.beyond[d][f][2 * e + usize::from(q >= 0)] {
            Tangential::Value(v) => {
                let at = match self.ghosts.iter().position(|g| g.to_bits() == v.to_bits()) {
                    Some(at) => at,
                    None => {
                        self.ghosts.push(v);
                        self.ghosts.len() - 1
                    }
                };
                index(self.grid.faces(d) + at)
            }
            Tangential::ZeroGradient => index(f),
        }
    }
}

impl ConvectionStencils {
    /// The stencils of every unknown face of `grid` (classified by `bnd`).
    pub fn new(
        grid: &Grid,
        bnd: &Boundary,
        por: &Porosity,
        unknown: &[Vec<Unknown>; 3],
    ) -> Result<Self, GasError> {
        let mut faces: [[Vec<CvFace>; 3]; 3] = Default::default();
        let mut sides: [Vec<[CvSide; 2]>; 3] = Default::default();
        let mut ghosts: [Vec<f64>; 3] = Default::default();
        for d in 0..grid.dims {
            let mut b = Builder {
                grid,
                bnd,
                por,
                lat: std::array::from_fn(|e| FaceLattice::new(grid, e)),
                ghosts: Vec::new(),
            };
            let mut found: [HashMap<CvFace, u32>; 3] = Default::default();
            for x in &unknown[d] {
                for e in 0..grid.dims {
                    let line = b.line(d, e, x.f)?;
                    let side = |s: usize, faces: &mut Vec<CvFace>, found: &mut HashMap<_, _>| {
                        cv_side(&line, s, faces, found)
                    };
                    let low = side(0, &mut faces[d][e], &mut found[e])?;
                    let high = side(1, &mut faces[d][e], &mut found[e])?;
                    sides[d].push([low, high]);
                }
            }
            ghosts[d] = b.ghosts;
        }
        Ok(Self {
            faces,
            sides,
            ghosts,
        })
    }
}

/// What side `s` (0 low, 1 high) of `line` contributes: its control-volume face,
/// added to `faces` unless `found` already has it.
fn cv_side(
    line: &Line,
    s: usize,
    faces: &mut Vec<CvFace>,
    found: &mut HashMap<CvFace, u32>,
) -> Result<CvSide, GasError> {
    let (a, b, weight) = match line.sides[s] {
        Carrier::Nothing => return Ok(CvSide::Nothing),
        Carrier::Outlet => return Ok(CvSide::Outlet),
        Carrier::Flux { a, b, weight } => (a, b, weight),
    };
    let points: [u32; 4] = std::array::from_fn(|i| line.points[s + i]);
    // Without both velocities next to the face nothing is convected through it.
    if points[1] == NONE || points[2] == NONE {
        return Ok(CvSide::Nothing);
    }
    let face = CvFace {
        a,
        b,
        weight,
        points,
    };
    let next = index(faces.len())?;
    let at = *found.entry(face).or_insert(next);
    if at == next {
        faces.push(face);
    }
    Ok(CvSide::Face(at))
}

impl GasSolver {
    /// Net convective outflow per unit volume of every unknown `d`-face into `conv`
    /// (indexed by face; the entries of fixed faces are left as they were).
    pub(super) fn convection_field(
        &self,
        d: usize,
        conv: &mut Vec<f64>,
        scratch: &mut ConvectionScratch,
    ) {
        let g = &self.grid;
        // Every unknown face's entry is written below and only those are read: what the
        // last component left at the others needs no clearing.
        conv.resize(g.faces(d), 0.0);
        let ext = &mut scratch.ext;
        ext.clear();
        ext.extend_from_slice(&self.u[d]);
        ext.extend_from_slice(&self.stencils.ghosts[d]);
        for e in 0..g.dims {
            self.cv_fluxes(d, e, ext, &mut scratch.flux[e]);
        }
        let flux = &scratch.flux;
        let sides = &self.stencils.sides[d];
        for (x, sides) in self.unknown[d].iter().zip(sides.chunks_exact(g.dims)) {
            conv[x.f] = (0..g.dims)
                .map(|e| self.convection_term(d, e, x.f, sides[e], &flux[e]))
                .sum();
        }
    }

    /// The flux `m phi / h` of every control-volume face of component `d` normal to
    /// `e` into `out`: the mass flux `m` times the convected `u_d` (`ext`: the
    /// velocities and ghosts), per unit volume.
    fn cv_fluxes(&self, d: usize, e: usize, ext: &[f64], out: &mut Vec<f64>) {
        let h = self.grid.h[e];
        // Porosity and density where the mass flux crosses: at cell centres along the
        // component, on the lattice edges across it.
        let (weights, rho) = if e == d {
            (&self.por.eps[..], &self.density.cell_old[..])
        } else {
            let pl = super::porosity::plane_of(d, e);
            (self.por.edges(d, e), &self.density.edge[pl][..])
        };
        let u = &self.u[e];
        let van_leer = self.settings.convection == Convection::VanLeer;
        out.clear();
        out.extend(self.stencils.faces[d][e].iter().map(|cv| {
            let w = cv.weight as usize;
            let m = rho[w] * weights[w] * (0.5 * (u[cv.a as usize] + u[cv.b as usize]));
            (m * reconstruct(&cv.points, m, ext, van_leer)) / h
        }));
    }

    /// Net convective outflow of `rho eps u_d` from the control volume of the `d`-face
    /// `f`, per unit volume, through its two faces normal to `e` (`sides`, whose fluxes
    /// are in `flux`).
    #[inline]
    fn convection_term(
        &self,
        d: usize,
        e: usize,
        f: usize,
        sides: [CvSide; 2],
        flux: &[f64],
    ) -> f64 {
        let mut net = 0.0;
        match sides[0] {
            CvSide::Face(i) => net += -flux[i as usize],
            CvSide::Nothing | CvSide::Outlet => {}
        }
        match sides[1] {
            CvSide::Face(i) => net += flux[i as usize],
            CvSide::Outlet => {
                let uo = self.u[d][f];
                let rho_f = self.density.face[d][f];
                net += rho_f * self.por.face(d, f) * uo.max(0.0) * uo / self.grid.h[e];
            }
            CvSide::Nothing => {}
        }
        net
    }
}

/// The convected `u_d` at a control-volume face with the velocities `points` (`AA`, `A`,
/// `B`, `BB`) carrying the mass flux `m`: the upwind value, corrected by the van Leer
/// limiter if chosen.
#[inline]
fn reconstruct(points: &[u32; 4], m: f64, ext: &[f64], van_leer: bool) -> f64 {
    let (up, down, far) = if m >= 0.0 {
        (points[1], points[2], points[0])
    } else {
        (points[2], points[1], points[3])
    };
    let (phi_u, phi_d) = (ext[up as usize], ext[down as usize]);
    let mut phi = phi_u;
    if van_leer && far != NONE {
        let phi_uu = ext[far as usize];
        let den = phi_d - phi_u;
        if den != 0.0 {
            phi += 0.5 * van_leer_limiter((phi_u - phi_uu) / den) * den;
        }
    }
    phi
}
