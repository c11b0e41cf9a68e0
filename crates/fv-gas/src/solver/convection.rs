//! Explicit convection of `rho eps u_d` (density and porosity of the start of the
//! step) through the faces of each velocity control
//! volume, with the upwind or van Leer reconstruction.
//!
//! Where each control volume's fluxes and velocities come from depends only on the grid
//! and the classified boundary, so it is found once ([`ConvectionStencils::new`]): per
//! unknown face and direction, the two control-volume faces (what carries the mass
//! flux) and the five velocities along the line (lattice faces, or boundary values
//! kept in a ghost list). The step only indexes.

use super::GasSolver;
use super::boundary::{Boundary, FaceKind, Tangential};
use super::lattice::Unknown;
use super::porosity::Porosity;
use crate::{Convection, GasError, Grid};

fn van_leer(r: f64) -> f64 {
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

/// The convection stencils of every unknown face, per component.
#[derive(Debug, Clone)]
pub(crate) struct ConvectionStencils {
    /// Per component: `dims` lines per unknown face, in unknown order.
    lines: [Vec<Line>; 3],
    /// Per component: the boundary values the lines point at beyond the faces.
    ghosts: [Vec<f64>; 3],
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
        let mut lines: [Vec<Line>; 3] = Default::default();
        let mut ghosts: [Vec<f64>; 3] = Default::default();
        for d in 0..grid.dims {
            let mut b = Builder {
                grid,
                bnd,
                por,
                lat: std::array::from_fn(|e| FaceLattice::new(grid, e)),
                ghosts: Vec::new(),
            };
            for x in &unknown[d] {
                for e in 0..grid.dims {
                    lines[d].push(b.line(d, e, x.f)?);
                }
            }
            ghosts[d] = b.ghosts;
        }
        Ok(Self { lines, ghosts })
    }
}

impl GasSolver {
    /// Net convective outflow per unit volume of every unknown `d`-face into `conv`
    /// (zero on fixed faces). `ext` is scratch: the `d`-velocities and ghost values.
    pub(super) fn convection_field(&self, d: usize, conv: &mut Vec<f64>, ext: &mut Vec<f64>) {
        let g = &self.grid;
        conv.clear();
        conv.resize(g.faces(d), 0.0);
        ext.clear();
        ext.extend_from_slice(&self.u[d]);
        ext.extend_from_slice(&self.stencils.ghosts[d]);
        let lines = &self.stencils.lines[d];
        for (x, lines) in self.unknown[d].iter().zip(lines.chunks_exact(g.dims)) {
            conv[x.f] = (0..g.dims)
                .map(|e| self.convection_term(d, e, x.f, &lines[e], ext))
                .sum();
        }
    }

    /// Net convective outflow of `rho eps u_d` from the control volume of the `d`-face
    /// `f`, per unit volume, through its two faces normal to `e` (stencil `line`).
    #[inline]
    fn convection_term(&self, d: usize, e: usize, f: usize, line: &Line, ext: &[f64]) -> f64 {
        let h = self.grid.h[e];
        // Porosity and density where the mass flux crosses: at cell centres along the
        // component, on the lattice edges across it.
        let (weights, rho) = if e == d {
            (&self.por.eps[..], &self.density.cell_old[..])
        } else {
            let pl = super::porosity::plane_of(d, e);
            (self.por.edges(d, e), &self.density.edge[pl][..])
        };
        let mut net = 0.0;
        for (carrier, s) in line.sides.iter().zip([-1isize, 1]) {
            let m = match *carrier {
                Carrier::Nothing => continue,
                Carrier::Outlet => {
                    let uo = ext[f];
                    let rho_f = self.density.face[d][f];
                    net += rho_f * self.por.face(d, f) * uo.max(0.0) * uo / h;
                    continue;
                }
                Carrier::Flux { a, b, weight } => {
                    let u = &self.u[e];
                    let w = weight as usize;
                    rho[w] * weights[w] * (0.5 * (u[a as usize] + u[b as usize]))
                }
            };
            if let Some(phi) = self.reconstruct(&line.points, s, m, ext) {
                net += s as f64 * m * phi / h;
            }
        }
        net
    }

    /// The convected `u_d` at the control-volume face on side `s` carrying the mass flux
    /// `m`: the upwind value, corrected by the van Leer limiter if chosen.
    #[inline]
    fn reconstruct(&self, points: &[u32; 5], s: isize, m: f64, ext: &[f64]) -> Option<f64> {
        // Points along e: the CV face lies between `left` (= lo side) and `right`.
        let (left, right) = if s < 0 { (-1isize, 0isize) } else { (0, 1) };
        let (up, down, far) = if m >= 0.0 {
            (left, right, left - 1)
        } else {
            (right, left, right + 1)
        };
        let at = |offset: isize| -> Option<f64> {
            let i = points[(offset + 2) as usize];
            (i != NONE).then(|| ext[i as usize])
        };
        let phi_u = at(up)?;
        let phi_d = at(down)?;
        let mut phi = phi_u;
        if self.settings.convection == Convection::VanLeer
            && let Some(phi_uu) = at(far)
        {
            let den = phi_d - phi_u;
            if den != 0.0 {
                phi += 0.5 * van_leer((phi_u - phi_uu) / den) * den;
            }
        }
        Some(phi)
    }
}
