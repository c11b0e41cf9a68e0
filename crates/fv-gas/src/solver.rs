//! The staggered-grid PISO solver.

use crate::pressure::PressureSystem;
use crate::{Boundaries, Convection, Exchange, GasError, GasSettings, Grid, PressureForm, Top};

/// What a face of the velocity lattice is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum FaceKind {
    /// Between two cells: solved for.
    Interior,
    /// On the outlet: solved for, with the boundary pressure half a cell away.
    Outlet,
    /// Prescribed normal velocity (walls 0, inlets) with the boundary porosity.
    Fixed { u: f64, eps: f64 },
}

/// The tangential velocity condition on a boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Tangential {
    Value(f64),
    ZeroGradient,
}

/// An unknown face of the velocity lattice, with what its equation touches.
#[derive(Debug, Clone, Copy)]
struct Unknown {
    /// Face index.
    f: usize,
    /// Unknown neighbour faces along −x, +x, −y, +y, −z, +z; where there is none, the
    /// face itself, whose neighbour coefficient is then 0 (a branch-free sum).
    nbf: [usize; 6],
    /// Cell below (along the face's normal) and above (`usize::MAX` at the outlet).
    lo: usize,
    hi: usize,
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Largest cell mass imbalance after the last corrector, relative to the largest
    /// face volume flux through that cell (0 for a cell with no flux).
    pub mass_residual: f64,
    /// Gauss–Seidel sweeps of the momentum predictor.
    pub predictor_sweeps: usize,
    /// Convective Courant number of the step (the largest of its sub-steps).
    pub courant: f64,
    /// Sub-steps taken: 1 for [`GasSolver::step`]; for [`GasSolver::step_adaptive`]
    /// the number of equal pieces the step was cut into to respect the Courant limit.
    pub substeps: usize,
}

/// Everything of a [`GasSolver`] that carries from one step to the next — face
/// velocities, pressure (the predictor's first guess), porosity, step count — so that
/// [`GasSolver::restore`] on a solver built with the same grid, settings and boundaries
/// continues bit for bit (checkpoint and restart; the pressure factorisation is redone
/// from the same coefficients, which gives the same factor). Serialisable with the
/// `serde` feature.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GasState {
    u: [Vec<f64>; 3],
    p: Vec<f64>,
    eps: Vec<f64>,
    steps: u64,
}

/// Most sub-steps [`GasSolver::step_adaptive`] cuts a step into before giving up.
pub const MAX_SUBSTEPS: usize = 256;

/// The gas phase on a grid: face velocities, cell pressure and porosity.
#[derive(Debug, Clone)]
pub struct GasSolver {
    grid: Grid,
    settings: GasSettings,
    bc: Boundaries,
    kinds: [Vec<FaceKind>; 3],
    unknown: [Vec<Unknown>; 3],
    /// Interstitial face velocities (m/s), one array per component.
    u: [Vec<f64>; 3],
    /// Cell pressure (Pa, gauge).
    p: Vec<f64>,
    eps: Vec<f64>,
    eps_old: Vec<f64>,
    /// Porosity on every face (boundary value on fixed faces), now and a step ago.
    eps_face: [Vec<f64>; 3],
    eps_face_old: [Vec<f64>; 3],
    /// Porosity on the lattice edges of each coordinate plane (0: xy, 1: xz, 2: yz), the
    /// mean of the up to four cells around the edge, indexed by [`Grid::face`]-like
    /// node coordinates with `n + 1` nodes along both axes of the plane.
    eps_edge: [Vec<f64>; 3],
    /// Link index of each interior face (pressure matrix), per component.
    face_link: [Vec<usize>; 3],
    pressure: PressureSystem,
    // Scratch, per component and face.
    a_p: [Vec<f64>; 3],
    b: [Vec<f64>; 3],
    nb: [Vec<[f64; 6]>; 3],
    conv: Vec<f64>,
    /// `H / a_P` per face (PISO corrector scratch).
    hs: [Vec<f64>; 3],
    link_coef: Vec<f64>,
    diag_extra: Vec<f64>,
    rhs: Vec<f64>,
    steps: u64,
}

/// The coordinate planes `(a, b)`, `a < b`, of the edge porosity caches.
const PLANES: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];

/// The plane of directions `d ≠ e`: its index and its two axes in order.
#[inline]
fn plane(d: usize, e: usize) -> (usize, usize, usize) {
    let (lo, hi) = if d < e { (d, e) } else { (e, d) };
    (lo + hi - 1, lo, hi)
}

fn van_leer(r: f64) -> f64 {
    (r + r.abs()) / (1.0 + r.abs())
}

impl GasSolver {
    /// A solver at rest (zero velocity, zero gauge pressure, porosity 1).
    pub fn try_new(grid: Grid, settings: GasSettings, bc: Boundaries) -> Result<Self, GasError> {
        check(settings.rho > 0.0, "rho", settings.rho, "> 0 kg/m^3")?;
        check(settings.mu > 0.0, "mu", settings.mu, "> 0 Pa s")?;
        check(
            settings.correctors >= 1,
            "correctors",
            settings.correctors as f64,
            ">= 1",
        )?;
        check(
            settings.max_courant > 0.0 && settings.max_courant <= 1.0,
            "max_courant",
            settings.max_courant,
            "(0, 1]",
        )?;
        let width = grid.h[0] * grid.n[0] as f64;
        for inlet in &bc.inlets {
            check(
                inlet.x_min >= 0.0
                    && inlet.x_max <= width * (1.0 + 1e-12)
                    && inlet.x_min < inlet.x_max,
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
        }
        let kinds = std::array::from_fn(|d| {
            if d >= grid.dims {
                return Vec::new();
            }
            let nf = grid.face_dims(d);
            let mut k = Vec::with_capacity(grid.faces(d));
            for kk in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let q = [i, j, kk][d];
                        k.push(if q > 0 && q < grid.n[d] {
                            FaceKind::Interior
                        } else if d == 1 && q == grid.n[1] {
                            match bc.top {
                                Top::Outlet { .. } => FaceKind::Outlet,
                                Top::MovingWall { .. } => FaceKind::Fixed { u: 0.0, eps: 1.0 },
                            }
                        } else if d == 1 && q == 0 {
                            let x = (i as f64 + 0.5) * grid.h[0];
                            let u = bc
                                .inlets
                                .iter()
                                .find(|inl| x >= inl.x_min && x <= inl.x_max)
                                .map_or(0.0, |inl| inl.velocity);
                            FaceKind::Fixed { u, eps: 1.0 }
                        } else {
                            FaceKind::Fixed { u: 0.0, eps: 1.0 }
                        });
                    }
                }
            }
            k
        });
        let unknown = std::array::from_fn(|d| {
            if d >= grid.dims {
                return Vec::new();
            }
            let nf = grid.face_dims(d);
            let mut list = Vec::new();
            for kk in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let f = grid.face(d, i, j, kk);
                        if matches!(kinds[d][f], FaceKind::Fixed { .. }) {
                            continue;
                        }
                        let p = [i, j, kk];
                        let mut nbf = [f; 6];
                        for e in 0..grid.dims {
                            for (side, s) in [(0usize, -1isize), (1, 1)] {
                                let q = p[e] as isize + s;
                                if q >= 0 && q < nf[e] as isize {
                                    let mut r = p;
                                    r[e] = q as usize;
                                    let fq = grid.face(d, r[0], r[1], r[2]);
                                    if !matches!(kinds[d][fq], FaceKind::Fixed { .. }) {
                                        nbf[2 * e + side] = fq;
                                    }
                                }
                            }
                        }
                        let mut lo = p;
                        lo[d] -= 1;
                        let hi = if p[d] < grid.n[d] {
                            grid.cell(i, j, kk)
                        } else {
                            usize::MAX
                        };
                        list.push(Unknown {
                            f,
                            nbf,
                            lo: grid.cell(lo[0], lo[1], lo[2]),
                            hi,
                        });
                    }
                }
            }
            list
        });
        // Pressure links: one per interior face, in component then face order.
        let mut links = Vec::new();
        let face_link = std::array::from_fn(|d| {
            if d >= grid.dims {
                return Vec::new();
            }
            let nf = grid.face_dims(d);
            let mut fl = vec![usize::MAX; grid.faces(d)];
            for kk in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let f = grid.face(d, i, j, kk);
                        if kinds[d][f] == FaceKind::Interior {
                            let mut lo = [i, j, kk];
                            lo[d] -= 1;
                            let lo = grid.cell(lo[0], lo[1], lo[2]);
                            let hi = grid.cell(i, j, kk);
                            fl[f] = links.len();
                            links.push([lo, hi]);
                        }
                    }
                }
            }
            fl
        });
        let n = grid.cells();
        let pressure = PressureSystem::new(n, links)?;
        let n_links = pressure.links.len();
        let per_face = |v: f64| -> [Vec<f64>; 3] {
            std::array::from_fn(|d| {
                if d < grid.dims {
                    vec![v; grid.faces(d)]
                } else {
                    Vec::new()
                }
            })
        };
        let mut u = per_face(0.0);
        for d in 0..grid.dims {
            for (f, kind) in kinds[d].iter().enumerate() {
                if let FaceKind::Fixed { u: uf, .. } = *kind {
                    u[d][f] = uf;
                }
            }
        }
        Ok(Self {
            grid,
            settings,
            bc,
            a_p: per_face(0.0),
            b: per_face(0.0),
            nb: std::array::from_fn(|d| {
                if d < grid.dims {
                    vec![[0.0; 6]; grid.faces(d)]
                } else {
                    Vec::new()
                }
            }),
            kinds,
            unknown,
            u,
            p: vec![0.0; n],
            eps: vec![1.0; n],
            eps_old: vec![1.0; n],
            eps_face: per_face(1.0),
            eps_face_old: per_face(1.0),
            eps_edge: std::array::from_fn(|pl| {
                let (a, b) = PLANES[pl];
                if b >= grid.dims {
                    return Vec::new();
                }
                let mut m = grid.n;
                m[a] += 1;
                m[b] += 1;
                vec![1.0; m[0] * m[1] * m[2]]
            }),
            face_link,
            pressure,
            conv: Vec::new(),
            hs: per_face(0.0),
            link_coef: vec![0.0; n_links],
            diag_extra: vec![0.0; n],
            rhs: vec![0.0; n],
            steps: 0,
        })
    }

    /// A copy of the state that carries between steps, for a checkpoint.
    #[must_use]
    pub fn state(&self) -> GasState {
        GasState {
            u: self.u.clone(),
            p: self.p.clone(),
            eps: self.eps.clone(),
            steps: self.steps,
        }
    }

    /// Continues from `state`, taken by [`GasSolver::state`] of a solver on the same
    /// grid; refuses one of another size.
    pub fn restore(&mut self, state: GasState) -> Result<(), GasError> {
        let sizes_match = state.p.len() == self.p.len()
            && state.eps.len() == self.eps.len()
            && (0..3).all(|d| state.u[d].len() == self.u[d].len());
        if !sizes_match {
            return Err(GasError::Field {
                field: "state",
                index: state.p.len(),
                value: self.p.len() as f64,
                allowed: "a state of a solver on the same grid",
            });
        }
        self.set_porosity(&state.eps)?;
        self.u = state.u;
        self.p = state.p;
        self.steps = state.steps;
        Ok(())
    }

    /// The grid.
    #[must_use]
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &GasSettings {
        &self.settings
    }

    /// Face velocities of component `d` (m/s, interstitial), indexed by
    /// [`Grid::face`].
    #[must_use]
    pub fn velocity(&self, d: usize) -> &[f64] {
        &self.u[d]
    }

    /// Mutable face velocities of component `d`, to set an initial condition. Faces on
    /// walls and inlets are reset to their boundary values at the next step.
    pub fn velocity_mut(&mut self, d: usize) -> &mut [f64] {
        &mut self.u[d]
    }

    /// Cell pressure (Pa, gauge, relative to the outlet).
    #[must_use]
    pub fn pressure(&self) -> &[f64] {
        &self.p
    }

    /// Cell porosity of the last step.
    #[must_use]
    pub fn porosity(&self) -> &[f64] {
        &self.eps
    }

    /// Sets the porosity without a time derivative (an initial condition).
    pub fn set_porosity(&mut self, eps: &[f64]) -> Result<(), GasError> {
        check_field(
            "eps_g",
            eps,
            self.grid.cells(),
            |e| e > 0.0 && e <= 1.0,
            "in (0, 1]",
        )?;
        self.eps.copy_from_slice(eps);
        self.eps_old.copy_from_slice(eps);
        self.refresh_porosity();
        self.eps_face_old.clone_from(&self.eps_face);
        Ok(())
    }

    /// Interstitial gas velocity at the centre of cell `c`: the mean of its two faces
    /// per component (m/s).
    #[must_use]
    pub fn cell_velocity(&self, c: usize) -> [f64; 3] {
        let [i, j, k] = self.grid.ijk(c);
        let mut v = [0.0; 3];
        for d in 0..self.grid.dims {
            let mut hi = [i, j, k];
            hi[d] += 1;
            v[d] = 0.5
                * (self.u[d][self.grid.face(d, i, j, k)]
                    + self.u[d][self.grid.face(d, hi[0], hi[1], hi[2])]);
        }
        v
    }

    /// Pressure-solver refactorisations so far (a refactorisation is skipped when the
    /// coefficients did not change).
    #[must_use]
    pub fn refactorizations(&self) -> u64 {
        self.pressure.refactorizations
    }

    /// Turns the reuse of the symbolic factorisation off (to measure what it saves).
    pub fn set_reuse_symbolic(&mut self, reuse: bool) {
        self.pressure.reuse_symbolic = reuse;
    }

    /// The largest step the explicit convection accepts now:
    /// `max_courant / max_cells Σ_d |u_d| / h_d` (infinite at rest).
    #[must_use]
    pub fn max_stable_dt(&self) -> f64 {
        let (rate, _, _) = self.courant_rate();
        if rate > 0.0 {
            self.settings.max_courant / rate
        } else {
            f64::INFINITY
        }
    }

    /// `max over cells of Σ_d max(|u_d| on its faces) / h_d`, the cell, and its speed.
    fn courant_rate(&self) -> (f64, usize, f64) {
        let g = &self.grid;
        let mut best = (0.0, 0, 0.0);
        for c in 0..g.cells() {
            let [i, j, k] = g.ijk(c);
            let mut rate = 0.0;
            let mut speed2 = 0.0;
            for d in 0..g.dims {
                let mut hi = [i, j, k];
                hi[d] += 1;
                let a = self.u[d][g.face(d, i, j, k)].abs();
                let b = self.u[d][g.face(d, hi[0], hi[1], hi[2])].abs();
                let m = a.max(b);
                rate += m / g.h[d];
                speed2 += m * m;
            }
            if rate > best.0 {
                best = (rate, c, speed2.sqrt());
            }
        }
        best
    }

    fn tangential(&self, d: usize, e: usize, high: bool) -> Tangential {
        if e == 1 && high {
            match self.bc.top {
                Top::Outlet { .. } => Tangential::ZeroGradient,
                Top::MovingWall { velocity } => {
                    Tangential::Value(if d == 0 { velocity } else { 0.0 })
                }
            }
        } else {
            Tangential::Value(0.0)
        }
    }

    /// Porosity of the face `f` of component `d` (cached per step).
    #[inline]
    fn face_eps(&self, d: usize, f: usize) -> f64 {
        self.eps_face[d][f]
    }

    /// Porosity at the edge between lattice rows `a` and `a + 1` along `e` of the
    /// `d`-face at `p` (mean of the up to four cells touching it; cached per step).
    #[inline]
    fn edge_eps(&self, d: usize, e: usize, p: [usize; 3], a: isize) -> f64 {
        let (pl, lo, hi) = plane(d, e);
        let mut q = p;
        q[e] = (a + 1) as usize;
        let mut m = self.grid.n;
        m[lo] += 1;
        m[hi] += 1;
        self.eps_edge[pl][q[0] + m[0] * (q[1] + m[1] * q[2])]
    }

    /// Recomputes the face and edge porosities from `eps` (`eps_face_old` is the
    /// previous step's `eps_face`, swapped in by `step`).
    fn refresh_porosity(&mut self) {
        let g = self.grid;
        for d in 0..g.dims {
            let nf = g.face_dims(d);
            let (src, out) = (&self.eps, &mut self.eps_face[d]);
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let f = g.face(d, i, j, k);
                        let mut lo = [i, j, k];
                        out[f] = match self.kinds[d][f] {
                            FaceKind::Fixed { eps, .. } => eps,
                            FaceKind::Outlet => {
                                lo[d] -= 1;
                                src[g.cell(lo[0], lo[1], lo[2])]
                            }
                            FaceKind::Interior => {
                                lo[d] -= 1;
                                0.5 * (src[g.cell(lo[0], lo[1], lo[2])] + src[g.cell(i, j, k)])
                            }
                        };
                    }
                }
            }
        }
        for (pl, &(a, b)) in PLANES.iter().enumerate() {
            if b >= g.dims {
                continue;
            }
            let mut m = g.n;
            m[a] += 1;
            m[b] += 1;
            for k in 0..m[2] {
                for j in 0..m[1] {
                    for i in 0..m[0] {
                        let q = [i, j, k];
                        let (mut sum, mut cnt) = (0.0, 0.0);
                        for ca in [q[a] as isize - 1, q[a] as isize] {
                            for cb in [q[b] as isize - 1, q[b] as isize] {
                                if ca < 0
                                    || cb < 0
                                    || ca >= g.n[a] as isize
                                    || cb >= g.n[b] as isize
                                {
                                    continue;
                                }
                                let mut c = q;
                                c[a] = ca as usize;
                                c[b] = cb as usize;
                                sum += self.eps[g.cell(c[0], c[1], c[2])];
                                cnt += 1.0;
                            }
                        }
                        self.eps_edge[pl][i + m[0] * (j + m[1] * k)] =
                            if cnt > 0.0 { sum / cnt } else { 1.0 };
                    }
                }
            }
        }
    }

    /// Velocity component `d` at lattice point `p + s e_e`, if inside the lattice; else
    /// the boundary value (tangential) or `None` (beyond a normal boundary).
    fn lattice_value(&self, d: usize, e: usize, p: [usize; 3], s: isize) -> Option<f64> {
        let nf = self.grid.face_dims(d);
        let q = p[e] as isize + s;
        if q >= 0 && q < nf[e] as isize {
            let mut r = p;
            r[e] = q as usize;
            return Some(self.u[d][self.grid.face(d, r[0], r[1], r[2])]);
        }
        if e == d {
            return None;
        }
        match self.tangential(d, e, q >= 0) {
            Tangential::Value(v) => Some(v),
            Tangential::ZeroGradient => Some(self.u[d][self.grid.face(d, p[0], p[1], p[2])]),
        }
    }

    /// Net convective outflow of `rho eps u_d` from the control volume of the `d`-face at
    /// `p`, per unit volume, through its two faces normal to `e`.
    fn convection_term(&self, d: usize, e: usize, p: [usize; 3], f: usize) -> f64 {
        let g = &self.grid;
        let rho = self.settings.rho;
        let mut net = 0.0;
        for s in [-1isize, 1] {
            // CV face between lattice points p and p + s e_e; `lo_row` is the lower one.
            let lo_row = if s < 0 {
                p[e] as isize - 1
            } else {
                p[e] as isize
            };
            let m = if e == d {
                // At the centre of the cell between faces lo_row and lo_row + 1.
                if lo_row < 0 {
                    continue;
                }
                if lo_row as usize >= g.n[d] {
                    // Above the outlet: zero gradient, the face's own momentum leaves.
                    if let FaceKind::Outlet = self.kinds[d][f] {
                        let uo = self.u[d][f];
                        net += rho * self.face_eps(d, f) * uo.max(0.0) * uo / g.h[e];
                    }
                    continue;
                }
                let mut c = p;
                c[d] = lo_row as usize;
                let mut hi = c;
                hi[d] += 1;
                let um = 0.5
                    * (self.u[d][g.face(d, c[0], c[1], c[2])]
                        + self.u[d][g.face(d, hi[0], hi[1], hi[2])]);
                rho * self.eps[g.cell(c[0], c[1], c[2])] * um
            } else {
                // At the e-face row lo_row + 1, between the cells p[d] - 1 and p[d].
                if p[d] == 0 || p[d] >= g.n[d] {
                    continue;
                }
                let row = (lo_row + 1) as usize;
                let mut c0 = p;
                c0[d] = p[d] - 1;
                c0[e] = row;
                let mut c1 = p;
                c1[e] = row;
                let ue = 0.5
                    * (self.u[e][g.face(e, c0[0], c0[1], c0[2])]
                        + self.u[e][g.face(e, c1[0], c1[1], c1[2])]);
                rho * self.edge_eps(d, e, p, lo_row) * ue
            };
            // Points along e: the CV face lies between `left` (= lo side) and `right`.
            let (left, right) = if s < 0 { (-1isize, 0isize) } else { (0, 1) };
            let (up, down, far) = if m >= 0.0 {
                (left, right, left - 1)
            } else {
                (right, left, right + 1)
            };
            let (Some(phi_u), Some(phi_d)) = (
                self.lattice_value(d, e, p, up),
                self.lattice_value(d, e, p, down),
            ) else {
                continue;
            };
            let mut phi = phi_u;
            if self.settings.convection == Convection::VanLeer
                && let Some(phi_uu) = self.lattice_value(d, e, p, far)
            {
                let den = phi_d - phi_u;
                if den != 0.0 {
                    phi += 0.5 * van_leer((phi_u - phi_uu) / den) * den;
                }
            }
            net += s as f64 * m * phi / g.h[e];
        }
        net
    }

    /// The explicit part of eq. 5's stress divergence at an interior `d`-face:
    /// `Σ_e ∂/∂x_e (eps mu ∂u_e/∂x_d) − 2/3 ∂/∂x_d (eps mu ∇·u)` (the Laplacian part
    /// `∇·(eps mu ∇u_d)` is implicit). On the staggered grid the first sum is the
    /// discrete `∂/∂x_d` of the divergence when `eps` is uniform, so for uniform porosity
    /// and divergence-free flow the whole term vanishes to round-off.
    fn explicit_stress(&self, d: usize, p: [usize; 3]) -> f64 {
        let g = &self.grid;
        let mu = self.settings.mu;
        if p[d] == 0 || p[d] >= g.n[d] {
            return 0.0;
        }
        let mut lo = p;
        lo[d] -= 1;
        let (clo, chi) = (g.cell(lo[0], lo[1], lo[2]), g.cell(p[0], p[1], p[2]));
        let div = |c: [usize; 3]| -> f64 {
            (0..g.dims)
                .map(|e| {
                    let mut h = c;
                    h[e] += 1;
                    (self.u[e][g.face(e, h[0], h[1], h[2])]
                        - self.u[e][g.face(e, c[0], c[1], c[2])])
                        / g.h[e]
                })
                .sum()
        };
        let d_dd = |c: [usize; 3]| -> f64 {
            let mut h = c;
            h[d] += 1;
            (self.u[d][g.face(d, h[0], h[1], h[2])] - self.u[d][g.face(d, c[0], c[1], c[2])])
                / g.h[d]
        };
        let (ehi, elo) = (self.eps[chi], self.eps[clo]);
        let mut t = mu * (ehi * d_dd(p) - elo * d_dd(lo)) / g.h[d];
        t -= 2.0 / 3.0 * mu * (ehi * div(p) - elo * div(lo)) / g.h[d];
        for e in 0..g.dims {
            if e == d {
                continue;
            }
            // ∂u_e/∂x_d on the e-face rows p_e (below) and p_e + 1 (above) of this face.
            let grad = |row: usize| -> f64 {
                let mut a = lo;
                a[e] = row;
                let mut b = p;
                b[e] = row;
                (self.u[e][g.face(e, b[0], b[1], b[2])] - self.u[e][g.face(e, a[0], a[1], a[2])])
                    / g.h[d]
            };
            let up = self.edge_eps(d, e, p, p[e] as isize) * grad(p[e] + 1);
            let down = self.edge_eps(d, e, p, p[e] as isize - 1) * grad(p[e]);
            t += mu * (up - down) / g.h[e];
        }
        t
    }

    /// Advances one step of `dt` (s) to the porosity `eps_new`, with the interphase
    /// exchange `ex` (both per cell).
    pub fn step(
        &mut self,
        dt: f64,
        eps_new: &[f64],
        ex: &Exchange,
    ) -> Result<StepReport, GasError> {
        let g = self.grid;
        let n = g.cells();
        check(dt.is_finite() && dt > 0.0, "dt", dt, "> 0 s")?;
        check_field("eps_g", eps_new, n, |e| e > 0.0 && e <= 1.0, "in (0, 1]")?;
        check_field(
            "exchange.implicit",
            &ex.implicit,
            n,
            |a| a >= 0.0,
            "finite and >= 0",
        )?;
        if ex.explicit.len() != n {
            return Err(GasError::Field {
                field: "exchange.explicit",
                index: ex.explicit.len(),
                value: n as f64,
                allowed: "one entry per cell",
            });
        }
        let (rate, cell, speed) = self.courant_rate();
        let courant = rate * dt;
        if courant > self.settings.max_courant {
            return Err(GasError::TimeStep {
                dt,
                limit: self.settings.max_courant / rate,
                courant,
                max_courant: self.settings.max_courant,
                speed,
                cell,
            });
        }
        std::mem::swap(&mut self.eps, &mut self.eps_old);
        std::mem::swap(&mut self.eps_face, &mut self.eps_face_old);
        for d in 0..g.dims {
            for (f, kind) in self.kinds[d].iter().enumerate() {
                if let FaceKind::Fixed { u, .. } = *kind {
                    self.u[d][f] = u;
                }
            }
        }
        self.eps.copy_from_slice(eps_new);
        self.refresh_porosity();
        self.assemble_momentum(dt, ex);
        let sweeps = self.predictor();
        for _ in 0..self.settings.correctors {
            self.correct(dt)?;
        }
        self.steps += 1;
        if let Some(c) = self.p.iter().position(|x| !x.is_finite()) {
            return Err(GasError::NonFinite {
                what: "pressure",
                cell: c,
                step: self.steps,
            });
        }
        for d in 0..g.dims {
            if let Some(f) = self.u[d].iter().position(|x| !x.is_finite()) {
                let nf = g.face_dims(d);
                let (i, j, k) = (f % nf[0], (f / nf[0]) % nf[1], f / (nf[0] * nf[1]));
                return Err(GasError::NonFinite {
                    what: "velocity",
                    cell: g.cell(i.min(g.n[0] - 1), j.min(g.n[1] - 1), k.min(g.n[2] - 1)),
                    step: self.steps,
                });
            }
        }
        Ok(StepReport {
            mass_residual: self.mass_residual(dt),
            predictor_sweeps: sweeps,
            courant,
            substeps: 1,
        })
    }

    /// Advances `dt` (s) like [`step`](Self::step), but when `dt` breaks the Courant
    /// limit the step is cut into `m` equal sub-steps, `m = ceil(dt / (0.9 dt_max))`
    /// with `dt_max` = [`max_stable_dt`](Self::max_stable_dt), re-cut if the flow
    /// accelerates within the step. The porosity moves linearly from its current value to
    /// `eps_new` over the sub-steps (so `d eps/dt` and mass conservation are those of the
    /// whole step); the exchange is held. Equal pieces keep `dt` the same from one step
    /// to the next while `m` is unchanged, so the pressure matrix is refactorised only
    /// when `m` changes. At most [`MAX_SUBSTEPS`]; beyond that the Courant error of the
    /// last attempt is returned.
    pub fn step_adaptive(
        &mut self,
        dt: f64,
        eps_new: &[f64],
        ex: &Exchange,
    ) -> Result<StepReport, GasError> {
        check(dt.is_finite() && dt > 0.0, "dt", dt, "> 0 s")?;
        let limit = self.max_stable_dt();
        let mut left_pieces = (dt / (0.9 * limit)).ceil() as usize;
        if dt <= limit || left_pieces > MAX_SUBSTEPS {
            // Within the limit: the plain step, no scratch. Beyond MAX_SUBSTEPS:
            // refused whole, with the limit, as `step` does.
            return self.step(dt, eps_new, ex);
        }
        let n = self.grid.cells();
        check_field("eps_g", eps_new, n, |e| e > 0.0 && e <= 1.0, "in (0, 1]")?;
        let eps_start = self.eps.clone();
        let mut eps_sub = vec![0.0; n];
        let mut left = dt;
        let mut report = StepReport {
            mass_residual: 0.0,
            predictor_sweeps: 0,
            courant: 0.0,
            substeps: 0,
        };
        while left_pieces > 0 {
            let h = left / left_pieces as f64;
            let frac = 1.0 - (left - h) / dt;
            for ((e, &a), &b) in eps_sub.iter_mut().zip(&eps_start).zip(eps_new) {
                *e = if left_pieces == 1 {
                    b
                } else {
                    a + frac * (b - a)
                };
            }
            match self.step(h, &eps_sub, ex) {
                Ok(r) => {
                    report.mass_residual = report.mass_residual.max(r.mass_residual);
                    report.predictor_sweeps += r.predictor_sweeps;
                    report.courant = report.courant.max(r.courant);
                    report.substeps += 1;
                    left -= h;
                    left_pieces -= 1;
                }
                // The flow accelerated within the step: cut what is left finer.
                Err(GasError::TimeStep { limit, .. })
                    if report.substeps + left_pieces < MAX_SUBSTEPS =>
                {
                    left_pieces = ((left / (0.9 * limit)).ceil() as usize).max(left_pieces + 1);
                }
                Err(e) => return Err(e),
            }
        }
        Ok(report)
    }

    /// Diagonal `a_P`, source `b` (without the pressure gradient) and implicit
    /// neighbour coefficients of every unknown face, per unit volume.
    fn assemble_momentum(&mut self, dt: f64, ex: &Exchange) {
        let g = self.grid;
        let (rho, mu) = (self.settings.rho, self.settings.mu);
        for d in 0..g.dims {
            let nf = g.face_dims(d);
            let mut conv = std::mem::take(&mut self.conv);
            conv.clear();
            conv.resize(g.faces(d), 0.0);
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let f = g.face(d, i, j, k);
                        if matches!(self.kinds[d][f], FaceKind::Fixed { .. }) {
                            continue;
                        }
                        let p = [i, j, k];
                        conv[f] = (0..g.dims).map(|e| self.convection_term(d, e, p, f)).sum();
                    }
                }
            }
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let f = g.face(d, i, j, k);
                        let kind = self.kinds[d][f];
                        if matches!(kind, FaceKind::Fixed { .. }) {
                            continue;
                        }
                        let p = [i, j, k];
                        let eps_f = self.face_eps(d, f);
                        let eps_f_old = self.eps_face_old[d][f];
                        let (a_ex, b_ex) = {
                            let mut lo = p;
                            lo[d] -= 1;
                            let clo = g.cell(lo[0], lo[1], lo[2]);
                            match kind {
                                FaceKind::Outlet => (ex.implicit[clo], ex.explicit[clo][d]),
                                _ => {
                                    let chi = g.cell(i, j, k);
                                    (
                                        0.5 * (ex.implicit[clo] + ex.implicit[chi]),
                                        0.5 * (ex.explicit[clo][d] + ex.explicit[chi][d]),
                                    )
                                }
                            }
                        };
                        let mut a_p = eps_f * rho / dt + a_ex;
                        let mut b = eps_f_old * rho * self.u[d][f] / dt - conv[f]
                            + eps_f * rho * self.settings.gravity[d]
                            + b_ex
                            + self.explicit_stress(d, p);
                        let mut nb = [0.0; 6];
                        for e in 0..g.dims {
                            for (side, s) in [(0usize, -1isize), (1, 1)] {
                                let slot = 2 * e + side;
                                let q = p[e] as isize + s;
                                if e == d {
                                    let nfe = nf[e] as isize;
                                    if q < 0 || q >= nfe {
                                        continue; // above the outlet: zero gradient
                                    }
                                    let cell_row = if s < 0 { q as usize } else { p[e] };
                                    let mut c = p;
                                    c[e] = cell_row;
                                    let coef =
                                        self.eps[g.cell(c[0], c[1], c[2])] * mu / (g.h[e] * g.h[e]);
                                    let mut r = p;
                                    r[e] = q as usize;
                                    let fq = g.face(d, r[0], r[1], r[2]);
                                    a_p += coef;
                                    match self.kinds[d][fq] {
                                        FaceKind::Fixed { u, .. } => b += coef * u,
                                        _ => nb[slot] = coef,
                                    }
                                } else {
                                    let lo_row = if s < 0 {
                                        p[e] as isize - 1
                                    } else {
                                        p[e] as isize
                                    };
                                    let eps_edge = self.edge_eps(d, e, p, lo_row);
                                    let coef = eps_edge * mu / (g.h[e] * g.h[e]);
                                    if q >= 0 && q < g.n[e] as isize {
                                        a_p += coef;
                                        nb[slot] = coef;
                                    } else {
                                        match self.tangential(d, e, q >= 0) {
                                            Tangential::Value(v) => {
                                                a_p += 2.0 * coef;
                                                b += 2.0 * coef * v;
                                            }
                                            Tangential::ZeroGradient => {}
                                        }
                                    }
                                }
                            }
                        }
                        self.a_p[d][f] = a_p;
                        self.b[d][f] = b;
                        self.nb[d][f] = nb;
                    }
                }
            }
            self.conv = conv;
        }
    }

    /// `Σ nb u_nb` of an unknown face of component `d`.
    #[inline]
    fn neighbour_sum(&self, d: usize, x: &Unknown) -> f64 {
        let nb = &self.nb[d][x.f];
        let u = &self.u[d];
        let mut s = nb[0] * u[x.nbf[0]] + nb[1] * u[x.nbf[1]];
        s += nb[2] * u[x.nbf[2]] + nb[3] * u[x.nbf[3]];
        if self.grid.dims == 3 {
            s += nb[4] * u[x.nbf[4]] + nb[5] * u[x.nbf[5]];
        }
        s
    }

    /// The pressure-gradient term `G (p_hi − p_lo)/δ` at an unknown face.
    #[inline]
    fn grad_p(&self, d: usize, x: &Unknown) -> f64 {
        let gp = if x.hi == usize::MAX {
            let p_out = match self.bc.top {
                Top::Outlet { pressure } => pressure,
                Top::MovingWall { .. } => 0.0,
            };
            (p_out - self.p[x.lo]) / (0.5 * self.grid.h[d])
        } else {
            (self.p[x.hi] - self.p[x.lo]) / self.grid.h[d]
        };
        match self.settings.pressure_form {
            PressureForm::Gradient => gp,
            PressureForm::PorosityWeighted => self.face_eps(d, x.f) * gp,
        }
    }

    /// Gauss–Seidel on `a_P u − Σ nb u_nb = b − G ∂p` (old pressure), in face order,
    /// to a relative change of 1e-10 (the correctors re-evaluate the neighbour sums).
    fn predictor(&mut self) -> usize {
        let g = self.grid;
        // `b − G ∂p` is fixed over the sweeps; `hs` is free until the first corrector.
        for d in 0..g.dims {
            for k in 0..self.unknown[d].len() {
                let x = self.unknown[d][k];
                self.hs[d][x.f] = self.b[d][x.f] - self.grad_p(d, &x);
            }
        }
        let mut sweeps = 0;
        for sweep in 1..=200 {
            sweeps = sweep;
            let mut change = 0.0f64;
            let mut scale = 1e-30f64;
            for d in 0..g.dims {
                for k in 0..self.unknown[d].len() {
                    let x = self.unknown[d][k];
                    let new = (self.hs[d][x.f] + self.neighbour_sum(d, &x)) / self.a_p[d][x.f];
                    change = change.max((new - self.u[d][x.f]).abs());
                    scale = scale.max(new.abs());
                    self.u[d][x.f] = new;
                }
            }
            if change <= 1e-10 * scale {
                break;
            }
        }
        sweeps
    }

    /// One PISO corrector: `H = b + Σ nb u_nb` from the current velocities, the pressure
    /// equation, then `u = (H − G ∂p)/a_P`.
    fn correct(&mut self, dt: f64) -> Result<(), GasError> {
        let g = self.grid;
        let n = g.cells();
        let vol = g.cell_volume();
        for d in 0..g.dims {
            for k in 0..self.unknown[d].len() {
                let x = self.unknown[d][k];
                self.hs[d][x.f] = (self.b[d][x.f] + self.neighbour_sum(d, &x)) / self.a_p[d][x.f];
            }
        }
        self.link_coef.iter_mut().for_each(|c| *c = 0.0);
        self.diag_extra.iter_mut().for_each(|c| *c = 0.0);
        for c in 0..n {
            self.rhs[c] = -vol * (self.eps[c] - self.eps_old[c]) / dt;
        }
        let p_out = match self.bc.top {
            Top::Outlet { pressure } => Some(pressure),
            Top::MovingWall { .. } => None,
        };
        for d in 0..g.dims {
            let nf = g.face_dims(d);
            let area = g.face_area(d);
            // Prescribed fluxes (walls, inlets).
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let f = g.face(d, i, j, k);
                        if let FaceKind::Fixed { u, eps } = self.kinds[d][f] {
                            let flux = eps * area * u;
                            if [i, j, k][d] > 0 {
                                let mut q = [i, j, k];
                                q[d] -= 1;
                                self.rhs[g.cell(q[0], q[1], q[2])] -= flux;
                            }
                            if [i, j, k][d] < g.n[d] {
                                self.rhs[g.cell(i, j, k)] += flux;
                            }
                        }
                    }
                }
            }
            for k in 0..self.unknown[d].len() {
                let x = self.unknown[d][k];
                let eps_f = self.face_eps(d, x.f);
                let gform = match self.settings.pressure_form {
                    PressureForm::Gradient => 1.0,
                    PressureForm::PorosityWeighted => eps_f,
                };
                let flux_h = eps_f * area * self.hs[d][x.f];
                self.rhs[x.lo] -= flux_h;
                if x.hi == usize::MAX {
                    let c_o = eps_f * area * gform / (self.a_p[d][x.f] * 0.5 * g.h[d]);
                    self.diag_extra[x.lo] += c_o;
                    self.rhs[x.lo] += c_o * p_out.unwrap_or(0.0);
                } else {
                    self.rhs[x.hi] += flux_h;
                    self.link_coef[self.face_link[d][x.f]] =
                        eps_f * area * gform / (self.a_p[d][x.f] * g.h[d]);
                }
            }
        }
        if p_out.is_none() {
            // A closed domain: pin the first cell to 0 as the pressure reference.
            let mean = self.link_coef.iter().sum::<f64>() / self.link_coef.len().max(1) as f64;
            self.diag_extra[0] += mean;
        }
        self.pressure.set(&self.link_coef, &self.diag_extra)?;
        self.p.copy_from_slice(&self.rhs);
        self.pressure.solve(&mut self.p);
        for d in 0..g.dims {
            for k in 0..self.unknown[d].len() {
                let x = self.unknown[d][k];
                self.u[d][x.f] = self.hs[d][x.f] - self.grad_p(d, &x) / self.a_p[d][x.f];
            }
        }
        Ok(())
    }

    /// Largest relative mass imbalance `|Σ_f eps_f A_f u_f + V ∂eps/∂t|` over cells.
    fn mass_residual(&self, dt: f64) -> f64 {
        let g = &self.grid;
        let vol = g.cell_volume();
        let mut worst = 0.0f64;
        for c in 0..g.cells() {
            let [i, j, k] = g.ijk(c);
            let mut net = vol * (self.eps[c] - self.eps_old[c]) / dt;
            let mut scale = net.abs();
            for d in 0..g.dims {
                let area = g.face_area(d);
                let mut hi = [i, j, k];
                hi[d] += 1;
                let fl = g.face(d, i, j, k);
                let fh = g.face(d, hi[0], hi[1], hi[2]);
                let out = self.face_eps(d, fh) * area * self.u[d][fh];
                let inn = self.face_eps(d, fl) * area * self.u[d][fl];
                net += out - inn;
                scale = scale.max(out.abs()).max(inn.abs());
            }
            if scale > 0.0 {
                worst = worst.max(net.abs() / scale);
            }
        }
        worst
    }
}

fn check(ok: bool, field: &'static str, value: f64, allowed: &'static str) -> Result<(), GasError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(GasError::Parameter {
            field,
            value,
            allowed,
        })
    }
}

fn check_field(
    field: &'static str,
    v: &[f64],
    n: usize,
    ok: impl Fn(f64) -> bool,
    allowed: &'static str,
) -> Result<(), GasError> {
    if v.len() != n {
        return Err(GasError::Field {
            field,
            index: v.len(),
            value: n as f64,
            allowed: "one value per cell",
        });
    }
    match v.iter().position(|&x| !(x.is_finite() && ok(x))) {
        Some(index) => Err(GasError::Field {
            field,
            index,
            value: v[index],
            allowed,
        }),
        None => Ok(()),
    }
}
