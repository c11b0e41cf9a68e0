//! The step kernels, each over one block of particles: contact forces, walls and
//! accelerations, kick and drift.
//!
//! A block owns a contiguous range of particles (in the world's cell order) and the
//! pairs whose first particle it owns (pairs are sorted by first particle, so these are
//! contiguous too). A pair whose second particle lies in a later block is computed by
//! both blocks from the same inputs, each with its own copy of the tangential history,
//! so both get the same force bit for bit; each adds it to its own particle only. The
//! later block does its incoming pairs first, which gives every particle its terms in
//! increasing pair order — the order of one block — so the results do not depend on
//! how many blocks there are.

// The kernels index several parallel arrays with one index; iterator zips would hide
// which particle each access belongs to.
#![allow(clippy::needless_range_loop)]

mod contact;
mod records;

use crate::law::ContactModel;
use crate::slot::{PLANAR_SLIP, PLANAR_TORQUE, coef::Coef, planar, spatial};
use crate::{ContactTerms, Wall};
use contact::{contact2, contact3};
pub(crate) use records::{Kin, Own, Private, Records, Shared, Window};

/// `v += a h_v`, `ω += α h_v`, then `x += v h_x`; the packed record gets the predicted
/// velocity `v + a h_pred` (velocity Verlet: `h_pred = Δt/2`; Euler: 0).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Kick {
    pub h_v: f64,
    pub h_x: f64,
    pub h_pred: f64,
}

/// What a drift found over its particles: whether the neighbour list must be rebuilt
/// and whether the state stayed finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DriftCheck {
    /// Largest squared displacement since the last neighbour build (m²; 0 without a
    /// drift).
    pub max_disp2: f64,
    /// The first particle (by index) whose position or velocity is not finite, or
    /// [`DriftCheck::ALL_FINITE`]. A plain index, not an `Option`, because the kernels
    /// carry it through their per-particle loops: an `Option` there measured 8 % more
    /// instructions in planar mode (a register spilled).
    first_non_finite: usize,
}

impl DriftCheck {
    /// `first_non_finite` when every state is finite.
    const ALL_FINITE: usize = usize::MAX;

    /// Nothing moved, everything finite.
    pub const CLEAN: Self = Self {
        max_disp2: 0.0,
        first_non_finite: Self::ALL_FINITE,
    };

    /// A check that found `max_disp2` and the first non-finite particle `non_finite`.
    pub fn new(max_disp2: f64, non_finite: Option<usize>) -> Self {
        Self {
            max_disp2,
            first_non_finite: non_finite.unwrap_or(Self::ALL_FINITE),
        }
    }

    /// The first particle (by index) whose position or velocity is not finite.
    pub fn non_finite(&self) -> Option<usize> {
        (self.first_non_finite != Self::ALL_FINITE).then_some(self.first_non_finite)
    }

    /// Adds particle `i`, displaced `disp2` (m²) since the last build, finite or not.
    #[inline(always)]
    pub fn add(&mut self, i: usize, disp2: f64, finite: bool) {
        if !finite && self.first_non_finite == Self::ALL_FINITE {
            self.first_non_finite = i;
        }
        self.max_disp2 = self.max_disp2.max(disp2);
    }

    /// The check of two sets of particles together.
    pub fn merge(self, other: Self) -> Self {
        Self {
            max_disp2: self.max_disp2.max(other.max_disp2),
            first_non_finite: self.first_non_finite.min(other.first_non_finite),
        }
    }

    /// Whether stepping must stop here: a state is not finite, or some particle moved
    /// more than half the skin (`half_skin2` = (skin/2)², m²) since the last build.
    pub fn stops(&self, half_skin2: f64) -> bool {
        self.non_finite().is_some() || self.max_disp2 > half_skin2
    }
}

/// What every block reads and no block writes during a parallel section (besides the
/// packed records, see [`Kin`]).
#[derive(Clone, Copy)]
pub(crate) struct Frame<'a> {
    pub pairs: &'a [[u32; 2]],
    pub coef: &'a [Coef],
    pub model: ContactModel,
    /// The terms of the law computed (see [`ContactTerms`]).
    pub terms: ContactTerms,
    /// Whether the world has species pairs, whose friction coefficients are per
    /// contact: `pair_mu` (by pair index) and `wall_mu` (by particle), read by the
    /// `MIX` kernels; both empty otherwise.
    pub mixed: bool,
    pub pair_mu: &'a [f64],
    pub wall_mu: &'a [f64],
    pub dt: f64,
    pub gravity: [f64; 3],
    pub walls: &'a [Wall],
    pub wall_coef: &'a [Coef],
    pub wall_mask: &'a [u64],
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub f_ext: &'a [[f64; 3]],
    pub radius: &'a [f64],
    pub at_build: &'a [[f64; 3]],
}

/// One block's own data: particles `base..base + pos.len()`, its pairs
/// `pair_base..pair_base + hist.len()`, and `incoming`, the indices of earlier blocks'
/// pairs whose second particle is here, with their history copies `cross_hist`.
pub(crate) struct Block<'a> {
    pub base: usize,
    pub pair_base: usize,
    pub incoming: &'a [u32],
    pub cross_hist: &'a mut [[f64; 3]],
    pub hist: &'a mut [[f64; 3]],
    pub pos: &'a mut [[f64; 3]],
    pub vel: &'a mut [[f64; 3]],
    pub omega: &'a mut [[f64; 3]],
    pub f_contact: &'a mut [[f64; 3]],
    pub torque: &'a mut [[f64; 3]],
    pub accel: &'a mut [[f64; 3]],
    pub alpha: &'a mut [[f64; 3]],
    /// Pair sums, zeroed by `finish` as it reads them. Planar mode keeps the z torque
    /// in `sum_f[_][PLANAR_TORQUE]` and leaves `sum_t` empty.
    pub sum_f: &'a mut [[f64; 3]],
    pub sum_t: &'a mut [[f64; 3]],
    /// `len * stride` entries: particle `l`'s history on wall `w` at `l * stride + w`.
    pub wall_hist: &'a mut [[f64; 3]],
}

/// Splits at `n`, or not at all for an array the mode leaves empty.
fn cut<T>(s: &mut [T], n: usize) -> (&mut [T], &mut [T]) {
    let n = if s.is_empty() { 0 } else { n };
    s.split_at_mut(n)
}

impl<'a> Block<'a> {
    /// The first `n` particles with their `n_pairs` pairs and `n_in` incoming pairs,
    /// and the rest.
    pub fn split(self, n: usize, n_pairs: usize, n_in: usize, stride: usize) -> (Self, Self) {
        let (incoming, in_rest) = self.incoming.split_at(n_in);
        let (cross_hist, ch_rest) = self.cross_hist.split_at_mut(n_in);
        let (hist, h_rest) = self.hist.split_at_mut(n_pairs);
        let (pos, pos_rest) = self.pos.split_at_mut(n);
        let (vel, vel_rest) = self.vel.split_at_mut(n);
        let (omega, omega_rest) = self.omega.split_at_mut(n);
        let (f_contact, fc_rest) = self.f_contact.split_at_mut(n);
        let (torque, t_rest) = self.torque.split_at_mut(n);
        let (accel, a_rest) = self.accel.split_at_mut(n);
        let (alpha, al_rest) = self.alpha.split_at_mut(n);
        let (sum_f, sf_rest) = self.sum_f.split_at_mut(n);
        let (sum_t, st_rest) = cut(self.sum_t, n);
        let (wall_hist, wh_rest) = self.wall_hist.split_at_mut(n * stride);
        let head = Block {
            base: self.base,
            pair_base: self.pair_base,
            incoming,
            cross_hist,
            hist,
            pos,
            vel,
            omega,
            f_contact,
            torque,
            accel,
            alpha,
            sum_f,
            sum_t,
            wall_hist,
        };
        let rest = Block {
            base: self.base + n,
            pair_base: self.pair_base + n_pairs,
            incoming: in_rest,
            cross_hist: ch_rest,
            hist: h_rest,
            pos: pos_rest,
            vel: vel_rest,
            omega: omega_rest,
            f_contact: fc_rest,
            torque: t_rest,
            accel: a_rest,
            alpha: al_rest,
            sum_f: sf_rest,
            sum_t: st_rest,
            wall_hist: wh_rest,
        };
        (head, rest)
    }
}

/// The 3D contact of pair `(i, j)`: the force on `i` and `n × F_t`, or `None` (history
/// cleared) if the spheres do not touch.
#[inline(always)]
fn pair3<const TAN: bool, const DASH: bool, const MIX: bool>(
    fr: &Frame,
    kin: &mut impl Kin,
    (i, j, k): (usize, usize, usize),
    coef: &Coef,
    h: &mut [f64; 3],
) -> Option<([f64; 3], [f64; 3])> {
    use spatial::{R, VX, VY, VZ, WX, WY, WZ, X, Y, Z};
    let (a, b) = (kin.get3(i), kin.get3(j));
    let d = [b[X] - a[X], b[Y] - a[Y], b[Z] - a[Z]];
    let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let rs = a[R] + b[R];
    if r2 >= rs * rs {
        *h = [0.0; 3];
        return None;
    }
    let r = r2.sqrt();
    let inv_r = 1.0 / r;
    let n = [d[0] * inv_r, d[1] * inv_r, d[2] * inv_r];
    let w = [
        a[R] * a[WX] + b[R] * b[WX],
        a[R] * a[WY] + b[R] * b[WY],
        a[R] * a[WZ] + b[R] * b[WZ],
    ];
    let rel = [a[VX] - b[VX], a[VY] - b[VY], a[VZ] - b[VZ]];
    Some(contact3::<TAN, DASH, MIX>(
        &fr.model,
        (coef, friction::<MIX>(fr.pair_mu, k)),
        rs - r,
        n,
        rel,
        w,
        fr.dt,
        h,
    ))
}

/// The planar contact of pair `(i, j)`: `[f_x, f_y, F_t]` on `i` (`F_t`, the z
/// component of `n × F_t`, in slot [`PLANAR_TORQUE`]), or `None` (history cleared) if
/// they do not touch.
#[inline(always)]
fn pair2<const TAN: bool, const DASH: bool, const MIX: bool>(
    fr: &Frame,
    kin: &mut impl Kin,
    (i, j, k): (usize, usize, usize),
    coef: &Coef,
    h: &mut f64,
) -> Option<[f64; 3]> {
    use planar::{R, VX, VY, WZ, X, Y};
    let (a, b) = (kin.get2(i), kin.get2(j));
    let d = [b[X] - a[X], b[Y] - a[Y]];
    let r2 = d[0] * d[0] + d[1] * d[1];
    let rs = a[R] + b[R];
    if r2 >= rs * rs {
        *h = 0.0;
        return None;
    }
    let r = r2.sqrt();
    let inv_r = 1.0 / r;
    let n = [d[0] * inv_r, d[1] * inv_r];
    let wz = a[R] * a[WZ] + b[R] * b[WZ];
    let rel = [a[VX] - b[VX], a[VY] - b[VY]];
    let cf = (coef, friction::<MIX>(fr.pair_mu, k));
    let (f, t) = contact2::<TAN, DASH, MIX>(&fr.model, cf, rs - r, n, rel, wz, fr.dt, h);
    Some([f[0], f[1], t])
}

/// Pair forces summed per particle of the block, Newton's third law applied on the
/// spot within the block: first the incoming pairs (their first particles precede the
/// block), then the block's own pairs in order.
pub(crate) fn forces<const D3: bool, const TAN: bool, const DASH: bool, const MIX: bool>(
    fr: &Frame,
    b: &mut Block,
    kin: &mut impl Kin,
) {
    let base = b.base;
    let end = base + b.pos.len();
    let own = b.pair_base..b.pair_base + b.hist.len();
    let (pairs, coef) = (&fr.pairs[own.clone()], &fr.coef[own]);
    let (sf, st) = (&mut *b.sum_f, &mut *b.sum_t);
    if D3 {
        for (&k, h) in b.incoming.iter().zip(b.cross_hist.iter_mut()) {
            let [i, j] = fr.pairs[k as usize];
            let ijk = (i as usize, j as usize, k as usize);
            if let Some((f, t)) = pair3::<TAN, DASH, MIX>(fr, kin, ijk, &fr.coef[k as usize], h) {
                let lj = j as usize - base;
                for q in 0..3 {
                    sf[lj][q] -= f[q];
                    if TAN {
                        st[lj][q] += t[q];
                    }
                }
            }
        }
        for (n, ((&[i, j], c), h)) in pairs.iter().zip(coef).zip(b.hist.iter_mut()).enumerate() {
            let (i, j) = (i as usize, j as usize);
            if let Some((f, t)) = pair3::<TAN, DASH, MIX>(fr, kin, (i, j, b.pair_base + n), c, h) {
                let li = i - base;
                for q in 0..3 {
                    sf[li][q] += f[q];
                    if TAN {
                        st[li][q] += t[q];
                    }
                }
                if j < end {
                    let lj = j - base;
                    for q in 0..3 {
                        sf[lj][q] -= f[q];
                        if TAN {
                            st[lj][q] += t[q];
                        }
                    }
                }
            }
        }
    } else {
        for (&k, h) in b.incoming.iter().zip(b.cross_hist.iter_mut()) {
            let [i, j] = fr.pairs[k as usize];
            let c = &fr.coef[k as usize];
            let ijk = (i as usize, j as usize, k as usize);
            if let Some(f) = pair2::<TAN, DASH, MIX>(fr, kin, ijk, c, &mut h[PLANAR_SLIP]) {
                let lj = j as usize - base;
                sf[lj][0] -= f[0];
                sf[lj][1] -= f[1];
                if TAN {
                    sf[lj][PLANAR_TORQUE] += f[PLANAR_TORQUE];
                }
            }
        }
        for (n, ((&[i, j], c), h)) in pairs.iter().zip(coef).zip(b.hist.iter_mut()).enumerate() {
            let (i, j) = (i as usize, j as usize);
            let ijk = (i, j, b.pair_base + n);
            if let Some(f) = pair2::<TAN, DASH, MIX>(fr, kin, ijk, c, &mut h[PLANAR_SLIP]) {
                let li = i - base;
                sf[li][0] += f[0];
                sf[li][1] += f[1];
                if TAN {
                    sf[li][PLANAR_TORQUE] += f[PLANAR_TORQUE];
                }
                if j < end {
                    let lj = j - base;
                    sf[lj][0] -= f[0];
                    sf[lj][1] -= f[1];
                    if TAN {
                        sf[lj][PLANAR_TORQUE] += f[PLANAR_TORQUE];
                    }
                }
            }
        }
    }
}

/// Completes each particle of the block after [`forces`]: wall contacts, the contact
/// force and torque (stored in `f_contact` and `torque` only if `store`: within
/// [`World::advance`](crate::World::advance) nobody reads them before its last step),
/// the accelerations (gravity and `f_ext` included) and the kick `v += a h_close`,
/// `ω += α h_close` (velocity Verlet's closing half kick; 0 for Euler); then, if `next`
/// is given, the next kick and drift, and what that drift found ([`DriftCheck::CLEAN`]
/// without `next`).
pub(crate) fn finish<const D3: bool, const TAN: bool, const DASH: bool, const MIX: bool>(
    fr: &Frame,
    b: &mut Block,
    kin: &mut impl Kin,
    h_close: f64,
    next: Option<Kick>,
    store: bool,
) -> DriftCheck {
    // Monomorphised on the kick: a run-time test in the loop measured slower.
    match next {
        Some(k) => finish_k::<D3, TAN, DASH, MIX, true>(fr, b, kin, h_close, k, store),
        None => finish_k::<D3, TAN, DASH, MIX, false>(fr, b, kin, h_close, k_none(), store),
    }
}

fn k_none() -> Kick {
    Kick {
        h_v: 0.0,
        h_x: 0.0,
        h_pred: 0.0,
    }
}

/// [`finish`] with the next kick's presence a compile-time constant.
fn finish_k<
    const D3: bool,
    const TAN: bool,
    const DASH: bool,
    const MIX: bool,
    const KICK: bool,
>(
    fr: &Frame,
    b: &mut Block,
    kin: &mut impl Kin,
    h_close: f64,
    next: Kick,
    store: bool,
) -> DriftCheck {
    let stride = fr.walls.len().max(1);
    let mut check = DriftCheck::CLEAN;
    for l in 0..b.pos.len() {
        let i = b.base + l;
        let (mut f, mut t) = take_pair_sums::<D3>(fr, b, l);
        let ri = fr.radius[i];
        let mut mask = fr.wall_mask[i];
        while mask != 0 {
            let wi = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let wall = &fr.walls[wi];
            let hw = &mut b.wall_hist[l * stride + wi];
            if D3 {
                wall3::<TAN, DASH, MIX>(fr, kin, (i, ri), wall, hw, &mut f, &mut t);
            } else {
                let hw = &mut hw[PLANAR_SLIP];
                wall2::<TAN, DASH, MIX>(fr, kin, (i, ri), wall, hw, &mut f, &mut t);
            }
        }
        if store {
            b.f_contact[l] = f;
            b.torque[l] = t;
        }
        let [acc, alp, v, w] = accelerate::<D3>(fr, b, l, f, t, h_close);
        if KICK {
            // The accelerations go straight on to the next kick: only a section that
            // ends a call without one keeps them (velocity Verlet's next call opens
            // with them; Euler's does not use them).
            let (d2, ok) = kick_one::<D3>(fr, b, kin, l, next, [acc, alp, v, w]);
            check.add(i, d2, ok);
        } else {
            b.accel[l] = acc;
            b.alpha[l] = alp;
            b.vel[l] = v;
            b.omega[l] = w;
        }
    }
    check
}

/// Particle `l`'s pair force and torque (`R Σ n × F_t`), its sums zeroed for the next
/// section.
#[inline(always)]
fn take_pair_sums<const D3: bool>(fr: &Frame, b: &mut Block, l: usize) -> ([f64; 3], [f64; 3]) {
    let (f, mut t) = if D3 {
        let ft = (b.sum_f[l], b.sum_t[l]);
        b.sum_t[l] = [0.0; 3];
        ft
    } else {
        let s = b.sum_f[l];
        ([s[0], s[1], 0.0], [0.0, 0.0, s[PLANAR_TORQUE]])
    };
    b.sum_f[l] = [0.0; 3];
    let ri = fr.radius[b.base + l];
    for q in 0..3 {
        t[q] *= ri;
    }
    (f, t)
}

/// Contact `k`'s friction coefficient from `mu` (by pair, or by particle for walls)
/// with `MIX`; without, 0 and nothing read (the kernels take the law's).
#[inline(always)]
fn friction<const MIX: bool>(mu: &[f64], k: usize) -> f64 {
    if MIX { mu[k] } else { 0.0 }
}

/// The 3D contact of particle `i` (radius `ri`) with `wall`, added to `f` and `t`, or its history
/// `hw` cleared if they do not touch.
#[inline(always)]
fn wall3<const TAN: bool, const DASH: bool, const MIX: bool>(
    fr: &Frame,
    kin: &mut impl Kin,
    (i, ri): (usize, f64),
    wall: &Wall,
    hw: &mut [f64; 3],
    f: &mut [f64; 3],
    t: &mut [f64; 3],
) {
    use spatial::{VX, VY, VZ, WX, WY, WZ, X, Y, Z};
    let n = [-wall.normal[0], -wall.normal[1], -wall.normal[2]];
    let a = kin.get3(i);
    let dist = wall.distance([a[X], a[Y], a[Z]]);
    if dist >= ri {
        *hw = [0.0; 3];
        return;
    }
    let w = [ri * a[WX], ri * a[WY], ri * a[WZ]];
    let v = [a[VX], a[VY], a[VZ]];
    let cf = (&fr.wall_coef[i], friction::<MIX>(fr.wall_mu, i));
    let (wf, wa) = contact3::<TAN, DASH, MIX>(&fr.model, cf, ri - dist, n, v, w, fr.dt, hw);
    for q in 0..3 {
        f[q] += wf[q];
        if TAN {
            t[q] += ri * wa[q];
        }
    }
}

/// The planar contact of particle `i` (radius `ri`) with `wall`, added to `f` and `t`, or its history
/// `hw` cleared if they do not touch.
#[inline(always)]
fn wall2<const TAN: bool, const DASH: bool, const MIX: bool>(
    fr: &Frame,
    kin: &mut impl Kin,
    (i, ri): (usize, f64),
    wall: &Wall,
    hw: &mut f64,
    f: &mut [f64; 3],
    t: &mut [f64; 3],
) {
    use planar::{VX, VY, WZ, X, Y};
    let n = [-wall.normal[0], -wall.normal[1]];
    let a = kin.get2(i);
    let dist = (a[X] - wall.point[0]) * wall.normal[0] + (a[Y] - wall.point[1]) * wall.normal[1];
    if dist >= ri {
        *hw = 0.0;
        return;
    }
    let (wf, wa) = contact2::<TAN, DASH, MIX>(
        &fr.model,
        (&fr.wall_coef[i], friction::<MIX>(fr.wall_mu, i)),
        ri - dist,
        n,
        [a[VX], a[VY]],
        ri * a[WZ],
        fr.dt,
        hw,
    );
    f[0] += wf[0];
    f[1] += wf[1];
    if TAN {
        t[2] += ri * wa;
    }
}

/// Particle `l`'s acceleration and angular acceleration from force `f` and torque `t`
/// (gravity and `f_ext` included), and its velocities after the kick `h_close`:
/// `[a, α, v, ω]`.
#[inline(always)]
fn accelerate<const D3: bool>(
    fr: &Frame,
    b: &Block,
    l: usize,
    f: [f64; 3],
    t: [f64; 3],
    h_close: f64,
) -> [[f64; 3]; 4] {
    let i = b.base + l;
    let dims = if D3 { 3 } else { 2 };
    let (mut acc, mut v) = (b.accel[l], b.vel[l]);
    for k in 0..dims {
        acc[k] = (f[k] + fr.f_ext[i][k]) * fr.inv_mass[i] + fr.gravity[k];
        v[k] += h_close * acc[k];
    }
    let ks = if D3 { 0 } else { 2 };
    let (mut alp, mut w) = (b.alpha[l], b.omega[l]);
    for k in ks..3 {
        alp[k] = t[k] * fr.inv_inertia[i];
        w[k] += h_close * alp[k];
    }
    [acc, alp, v, w]
}

/// [`Kick`] for every particle of the block; returns as [`finish`] does.
pub(crate) fn kick<const D3: bool>(
    fr: &Frame,
    b: &mut Block,
    kin: &mut impl Kin,
    k: Kick,
) -> DriftCheck {
    let mut check = DriftCheck::CLEAN;
    for l in 0..b.pos.len() {
        let state = [b.accel[l], b.alpha[l], b.vel[l], b.omega[l]];
        let (d2, ok) = kick_one::<D3>(fr, b, kin, l, k, state);
        check.add(b.base + l, d2, ok);
    }
    check
}

/// One particle's kick and drift and its next packed record; returns its squared
/// displacement since the last build and whether its state is finite.
#[inline(always)]
fn kick_one<const D3: bool>(
    fr: &Frame,
    b: &mut Block,
    kin: &mut impl Kin,
    l: usize,
    k: Kick,
    [acc, alp, mut v, mut w]: [[f64; 3]; 4],
) -> (f64, bool) {
    let i = b.base + l;
    let dims = if D3 { 3 } else { 2 };
    let mut d2 = 0.0;
    let mut vp = [0.0; 3];
    // The new state is kept in registers: reading back the stores with wider loads
    // stalls store forwarding (measured: 40 % of this pass).
    let mut x = b.pos[l];
    for q in 0..dims {
        let a = acc[q];
        v[q] += k.h_v * a;
        vp[q] = v[q] + k.h_pred * a;
        x[q] += k.h_x * v[q];
        let d = x[q] - fr.at_build[i][q];
        d2 += d * d;
    }
    b.pos[l] = x;
    b.vel[l] = v;
    let mut wp = [0.0; 3];
    let ks = if D3 { 0 } else { 2 };
    for q in ks..3 {
        w[q] += k.h_v * alp[q];
        wp[q] = w[q] + k.h_pred * alp[q];
    }
    b.omega[l] = w;
    let r = fr.radius[i];
    if D3 {
        kin.set3(i, spatial::record(x, vp, wp, r));
    } else {
        kin.set2(i, planar::record(x, vp, wp, r));
    }
    // A non-finite position makes d2 NaN.
    (d2, d2.is_finite() && vp.iter().all(|v| v.is_finite()))
}
