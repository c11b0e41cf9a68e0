//! One contact's force and torque arm from the overlap, the normal and the relative
//! motion, with the tangential history, in 3D and in the plane.

use crate::law::ContactModel;
use crate::slot::coef::Coef;

/// One contact in 3D, from the side of the first body: unit normal `n` from it towards
/// the other, overlap `delta`, relative velocity of centres `rel = v_1 − v_2`,
/// `w = R_1 ω_1 + R_2 ω_2` (so the contact-point slip is `rel + w × n`). Updates the
/// tangential history `xi` (rotated into the current tangent plane, length kept) and
/// returns the force on the first body and `n × F_t`. Without `TAN` the tangential
/// force is zero and `xi` untouched; without `DASH` the dashpots are left out (see
/// [`ContactTerms`](crate::ContactTerms)). `(coef, mu)`: the contact's constants and,
/// with `MIX` (a world with species pairs), its friction coefficient; without `MIX`
/// the friction is the law's and `mu` is not read.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn contact3<const TAN: bool, const DASH: bool, const MIX: bool>(
    model: &ContactModel,
    (coef, mu): (&Coef, f64),
    delta: f64,
    n: [f64; 3],
    rel: [f64; 3],
    w: [f64; 3],
    dt: f64,
    xi: &mut [f64; 3],
) -> ([f64; 3], [f64; 3]) {
    let v = [
        rel[0] + w[1] * n[2] - w[2] * n[1],
        rel[1] + w[2] * n[0] - w[0] * n[2],
        rel[2] + w[0] * n[1] - w[1] * n[0],
    ];
    let v_n = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
    let vt = [v[0] - v_n * n[0], v[1] - v_n * n[1], v[2] - v_n * n[2]];
    let resp = model.respond::<DASH>(coef, delta, v_n);
    if !TAN {
        return (
            [-resp.f_n * n[0], -resp.f_n * n[1], -resp.f_n * n[2]],
            [0.0; 3],
        );
    }
    let old2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
    if old2 > 0.0 {
        let xn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
        let mut p = [xi[0] - xn * n[0], xi[1] - xn * n[1], xi[2] - xn * n[2]];
        let new2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        if new2 > 0.0 {
            let s = (old2 / new2).sqrt();
            for c in &mut p {
                *c *= s;
            }
        }
        *xi = p;
    }
    let mut ft = [0.0; 3];
    for q in 0..3 {
        xi[q] += vt[q] * dt;
        ft[q] = -resp.k_t * xi[q];
        if DASH {
            ft[q] -= resp.c_t * vt[q];
        }
    }
    let ft2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
    let mu = if MIX { mu } else { resp.mu };
    let limit = mu * resp.f_n.max(0.0);
    if ft2 > limit * limit {
        let s = limit / ft2.sqrt();
        for q in 0..3 {
            ft[q] *= s;
            let spring = if DASH {
                ft[q] + resp.c_t * vt[q]
            } else {
                ft[q]
            };
            xi[q] = -spring / resp.k_t;
        }
    }
    let f = [
        -resp.f_n * n[0] + ft[0],
        -resp.f_n * n[1] + ft[1],
        -resp.f_n * n[2] + ft[2],
    ];
    let arm = [
        n[1] * ft[2] - n[2] * ft[1],
        n[2] * ft[0] - n[0] * ft[2],
        n[0] * ft[1] - n[1] * ft[0],
    ];
    (f, arm)
}

/// The planar contact: as [`contact3`] with `n` and `rel` in the x–y plane and
/// rotation about z only (`wz = R_1 ω_1z + R_2 ω_2z`). The tangent is `t = (−n_y, n_x)`
/// and the tangential history is the scalar `s` along it, which follows the contact as
/// it rotates (the 2D form of the 3D projection). Returns the force on the first body
/// and the z component of `n × F_t`, which is `F_t` itself. `TAN`, `DASH`, `MIX` and
/// `(coef, mu)` as for [`contact3`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn contact2<const TAN: bool, const DASH: bool, const MIX: bool>(
    model: &ContactModel,
    (coef, mu): (&Coef, f64),
    delta: f64,
    n: [f64; 2],
    rel: [f64; 2],
    wz: f64,
    dt: f64,
    s: &mut f64,
) -> ([f64; 2], f64) {
    let v = [rel[0] - wz * n[1], rel[1] + wz * n[0]];
    let v_n = v[0] * n[0] + v[1] * n[1];
    let resp = model.respond::<DASH>(coef, delta, v_n);
    if !TAN {
        return ([-resp.f_n * n[0], -resp.f_n * n[1]], 0.0);
    }
    let v_t = -v[0] * n[1] + v[1] * n[0];
    *s += v_t * dt;
    let mut ft = -resp.k_t * *s;
    if DASH {
        ft -= resp.c_t * v_t;
    }
    let mu = if MIX { mu } else { resp.mu };
    let limit = mu * resp.f_n.max(0.0);
    if ft.abs() > limit {
        ft = limit.copysign(ft);
        let spring = if DASH { ft + resp.c_t * v_t } else { ft };
        *s = -spring / resp.k_t;
    }
    let f = [-resp.f_n * n[0] - ft * n[1], -resp.f_n * n[1] + ft * n[0]];
    (f, ft)
}
