//! The minimum fluidization velocity u_mf: from a defluidization curve (mean Δp
//! against superficial velocity, the seed's Fig. 5) as the intersection of two
//! least-squares lines, and from a drag law's force balance for a packed bed.
//!
//! **The fit.** The points, sorted by velocity, are split into a packed-bed branch (the
//! slowest `k`) and a fluidized plateau (the rest), each with at least two points; a
//! straight line is fitted to each by least squares, and the split kept is the one with
//! the least total squared residual over all splits. u_mf is where the two lines meet.
//!
//! **Its uncertainty** is propagated from the two lines' standard errors: the residual
//! variance is pooled over both branches (`s² = SSR / (n − 4)`, the same Δp noise
//! everywhere, so it needs at least 5 points), each line's intercept/slope covariance
//! is `s² (XᵀX)⁻¹`, and `σ(u_mf) = √(Var ŷ_packed(u_mf) + Var ŷ_fluid(u_mf)) /
//! |b_packed − b_fluid|` (first order). The choice of the split is not part of it.
//!
//! A curve with no packed branch (or no plateau) is refused rather than given a number:
//! the packed line must rise faster than the plateau by more than three standard errors
//! of the slope difference, and the lines must meet within the measured velocities.

use drag_correlations::{DragCorrelation, DragModel, DragState};

/// A straight line `y = intercept + slope x` fitted by least squares, with the
/// covariance of its coefficients (from the pooled residual variance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Value at x = 0 (Pa).
    pub intercept: f64,
    /// Slope (Pa per m/s).
    pub slope: f64,
    /// Variance of the intercept (Pa²).
    pub var_intercept: f64,
    /// Variance of the slope.
    pub var_slope: f64,
    /// Covariance of intercept and slope.
    pub cov: f64,
}

impl Line {
    /// The line's value at `x`.
    #[must_use]
    pub fn at(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }

    /// Variance of the fitted value at `x`.
    #[must_use]
    pub fn var_at(&self, x: f64) -> f64 {
        self.var_intercept + 2.0 * x * self.cov + x * x * self.var_slope
    }
}

/// u_mf from a defluidization curve (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UmfFit {
    /// Where the two lines meet (m/s).
    pub u_mf: f64,
    /// Its standard uncertainty (m/s), propagated from the lines' standard errors.
    pub u_mf_std: f64,
    /// The packed-bed branch's line (the slowest points).
    pub packed: Line,
    /// The fluidized plateau's line.
    pub fluidized: Line,
    /// Points in the packed branch (the `packed_points` slowest).
    pub packed_points: usize,
    /// Total squared residual of the chosen split (Pa²).
    pub residual: f64,
}

/// Why a u_mf could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UmfError {
    /// Too few points for two lines and their uncertainty.
    #[error(
        "{points} points on the defluidization curve: at least 5 are needed (2 per branch and 1 for the noise)"
    )]
    TooFewPoints {
        /// Points given.
        points: usize,
    },
    /// A point that is not finite, or velocities and pressure drops of unequal count.
    #[error("defluidization curve: {0}")]
    BadPoint(String),
    /// No break between a packed branch and a plateau in the curve.
    #[error("no packed-bed branch found: {0}")]
    NoPackedBranch(String),
    /// The force balance has no solution in the search range.
    #[error("u_mf balance: {0}")]
    Balance(String),
}

/// Least-squares line through `(x, y)` with its sums for the covariance:
/// `(line with unit residual variance, squared residual)`; `None` for a degenerate
/// set (all x equal).
fn least_squares(x: &[f64], y: &[f64]) -> Option<(Line, f64)> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ssr = x
        .iter()
        .zip(y)
        .map(|(a, b)| (b - intercept - slope * a).powi(2))
        .sum();
    // (XᵀX)⁻¹ for unit variance: Var b = 1/Sxx, Var a = 1/n + mx²/Sxx, Cov = −mx/Sxx.
    let line = Line {
        intercept,
        slope,
        var_intercept: 1.0 / n + mx * mx / sxx,
        var_slope: 1.0 / sxx,
        cov: -mx / sxx,
    };
    Some((line, ssr))
}

fn scaled(l: Line, s2: f64) -> Line {
    Line {
        var_intercept: l.var_intercept * s2,
        var_slope: l.var_slope * s2,
        cov: l.cov * s2,
        ..l
    }
}

/// u_mf of the defluidization curve `(u, dp)` (superficial velocity in m/s, mean
/// pressure drop in Pa; any order), with its uncertainty: see the module
/// documentation for the method and when it refuses.
pub fn fit_umf(u: &[f64], dp: &[f64]) -> Result<UmfFit, UmfError> {
    if u.len() != dp.len() {
        return Err(UmfError::BadPoint(format!(
            "{} velocities and {} pressure drops",
            u.len(),
            dp.len()
        )));
    }
    if let Some(i) = (0..u.len()).find(|&i| !(u[i].is_finite() && dp[i].is_finite())) {
        return Err(UmfError::BadPoint(format!(
            "point {} is ({}, {})",
            i + 1,
            u[i],
            dp[i]
        )));
    }
    let n = u.len();
    if n < 5 {
        return Err(UmfError::TooFewPoints { points: n });
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| u[a].total_cmp(&u[b]));
    let x: Vec<f64> = order.iter().map(|&i| u[i]).collect();
    let y: Vec<f64> = order.iter().map(|&i| dp[i]).collect();
    let best = (2..=n - 2)
        .filter_map(|k| {
            let (p, rp) = least_squares(&x[..k], &y[..k])?;
            let (f, rf) = least_squares(&x[k..], &y[k..])?;
            Some((k, p, f, rp + rf))
        })
        .min_by(|a, b| a.3.total_cmp(&b.3));
    let Some((k, p, f, residual)) = best else {
        return Err(UmfError::NoPackedBranch(
            "every split has a branch with all velocities equal".into(),
        ));
    };
    let s2 = residual / (n - 4) as f64;
    let (packed, fluidized) = (scaled(p, s2), scaled(f, s2));
    let rise = packed.slope - fluidized.slope;
    let rise_se = (packed.var_slope + fluidized.var_slope).sqrt();
    if !(rise > 0.0 && rise > 3.0 * rise_se) {
        return Err(UmfError::NoPackedBranch(format!(
            "the slowest {k} points rise {:.4} Pa per m/s faster than the rest, not more than 3 standard errors ({:.4})",
            rise, rise_se
        )));
    }
    let u_mf = (fluidized.intercept - packed.intercept) / rise;
    if !(x[0]..=x[n - 1]).contains(&u_mf) {
        return Err(UmfError::NoPackedBranch(format!(
            "the two lines meet at {u_mf:.4} m/s, outside the measured {:.4} to {:.4} m/s",
            x[0],
            x[n - 1]
        )));
    }
    let u_mf_std = (packed.var_at(u_mf) + fluidized.var_at(u_mf)).sqrt() / rise;
    Ok(UmfFit {
        u_mf,
        u_mf_std,
        packed,
        fluidized,
        packed_points: k,
        residual,
    })
}

/// The bed a force-balance u_mf is computed for (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackedBedProps {
    /// Porosity of the packed bed.
    pub eps_g: f64,
    /// Particle diameter (m).
    pub d_p: f64,
    /// Particle density (kg/m³).
    pub rho_p: f64,
    /// Gas density (kg/m³).
    pub rho_g: f64,
    /// Gas viscosity (Pa s).
    pub mu_g: f64,
    /// Gravity's magnitude along the bed (m/s²).
    pub g: f64,
}

/// The superficial velocity (m/s) at which `model`'s drag on the packed bed `bed`
/// carries its buoyant weight: `beta(eps_g, U/eps_g) · U/eps_g = (1 − eps_g)(rho_p −
/// rho_g) g` (the drag per bed volume in the seed's convention, where it is the whole
/// fluid force; for `ergun` this is Ergun's equation), solved by bisection for U in
/// (0, 100] m/s to 1e-9 relative.
pub fn umf_balance(model: DragModel, bed: &PackedBedProps) -> Result<f64, UmfError> {
    let weight = (1.0 - bed.eps_g) * (bed.rho_p - bed.rho_g) * bed.g;
    let excess = |u: f64| -> Result<f64, UmfError> {
        let slip = u / bed.eps_g;
        let s = DragState::try_new(bed.eps_g, slip, bed.d_p, bed.rho_g, bed.mu_g)
            .map_err(|e| UmfError::Balance(e.to_string()))?;
        Ok(model.beta(&s) * slip - weight)
    };
    let (mut lo, mut hi) = (0.0, 100.0);
    if weight.is_nan() || weight <= 0.0 || excess(hi)? < 0.0 {
        return Err(UmfError::Balance(format!(
            "no velocity up to {hi} m/s carries a bed weight of {weight} Pa/m with {model} drag"
        )));
    }
    while hi - lo > 1e-9 * hi {
        let mid = 0.5 * (lo + hi);
        if excess(mid)? < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic noise in [−1, 1] (a linear congruential generator).
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            })
            .collect()
    }

    /// The seed's kind of curve: Δp rising linearly to 3500 Pa at `u_mf`, flat beyond,
    /// plus noise of amplitude `amp`, over 20 velocities from 3.2 down to 0.2 m/s.
    fn curve(u_mf: f64, amp: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let u: Vec<f64> = (0..20).map(|k| 3.2 - 3.0 * k as f64 / 19.0).collect();
        let e = noise(u.len(), seed);
        let dp = u
            .iter()
            .zip(e)
            .map(|(&x, r)| 3500.0 * (x / u_mf).min(1.0) + amp * r)
            .collect();
        (u, dp)
    }

    #[test]
    fn a_known_intersection_is_recovered_within_its_uncertainty() {
        for (u_true, seed) in [(1.75, 1), (1.8, 2), (1.93, 3), (1.2, 4)] {
            let (u, dp) = curve(u_true, 60.0, seed);
            let fit = fit_umf(&u, &dp).unwrap();
            assert!(
                fit.u_mf_std > 0.0 && fit.u_mf_std < 0.1,
                "{u_true}: std {}",
                fit.u_mf_std
            );
            assert!(
                (fit.u_mf - u_true).abs() < 3.0 * fit.u_mf_std,
                "{u_true}: fitted {} ± {}",
                fit.u_mf,
                fit.u_mf_std
            );
        }
        // Without noise the break is found exactly, with zero uncertainty.
        let (u, dp) = curve(1.8, 0.0, 1);
        let fit = fit_umf(&u, &dp).unwrap();
        assert!((fit.u_mf - 1.8).abs() < 1e-9, "{}", fit.u_mf);
        assert!(fit.u_mf_std < 1e-9);
    }

    #[test]
    fn a_curve_with_no_packed_branch_or_no_plateau_gives_no_number() {
        // Fluidized everywhere: the plateau alone, with noise.
        let u: Vec<f64> = (0..20).map(|k| 3.2 - 3.0 * k as f64 / 19.0).collect();
        let flat: Vec<f64> = noise(20, 7).iter().map(|r| 3500.0 + 60.0 * r).collect();
        let e = fit_umf(&u, &flat).unwrap_err();
        assert!(matches!(e, UmfError::NoPackedBranch(_)), "{e}");
        // Exactly flat.
        assert!(fit_umf(&u, &[3500.0; 20]).is_err());
        // Packed everywhere: one straight line.
        let line: Vec<f64> = u.iter().map(|x| 1000.0 * x).collect();
        assert!(matches!(
            fit_umf(&u, &line),
            Err(UmfError::NoPackedBranch(_))
        ));
        assert_eq!(
            fit_umf(&u[..4], &flat[..4]),
            Err(UmfError::TooFewPoints { points: 4 })
        );
        assert!(matches!(
            fit_umf(&[1.0, 2.0, 3.0, 4.0, f64::NAN], &[1.0; 5]),
            Err(UmfError::BadPoint(_))
        ));
    }

    #[test]
    fn the_ergun_balance_is_ergun_s_equation() {
        let bed = PackedBedProps {
            eps_g: 0.42,
            d_p: 4e-3,
            rho_p: 2700.0,
            rho_g: 1.205,
            mu_g: 1.8e-5,
            g: 9.81,
        };
        let u = umf_balance(DragModel::Ergun, &bed).unwrap();
        let (e, d) = (bed.eps_g, bed.d_p);
        let ergun = 150.0 * (1.0 - e).powi(2) * bed.mu_g * u / (e.powi(3) * d * d)
            + 1.75 * (1.0 - e) * bed.rho_g * u * u / (e.powi(3) * d);
        let weight = (1.0 - e) * (bed.rho_p - bed.rho_g) * bed.g;
        assert!((ergun / weight - 1.0).abs() < 1e-6, "{ergun} vs {weight}");
        let wen_yu = umf_balance(DragModel::WenYu, &bed).unwrap();
        assert!(wen_yu.is_finite() && wen_yu > 0.0 && (wen_yu - u).abs() > 1e-3);
    }
}
