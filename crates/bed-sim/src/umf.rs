//! The minimum fluidization velocity u_mf: from a defluidization curve (mean Δp
//! against superficial velocity, the seed's Fig. 5) as the intersection of a fitted
//! packed-bed branch with a fitted fluidized plateau, and from a drag law's force
//! balance for a packed bed.
//!
//! **The fit.** The points, sorted by velocity, are split into a packed-bed branch (the
//! slowest `k`) and a fluidized plateau (the rest), each with at least two points. The
//! plateau is a straight line, `Δp = c + d U`. The packed branch has one of two forms
//! ([`BranchForm`]), each linear in two coefficients and fitted by least squares:
//! - [`BranchForm::Ergun`], the default: `Δp = a U + b U²`, Ergun's form (a viscous and
//!   an inertial term, no pressure drop without flow). The seed's 4 mm beads reach a
//!   particle Reynolds number of about 450 at u_mf, so their packed branch bends
//!   upwards, and a straight line through it meets the plateau late.
//! - [`BranchForm::Line`]: `Δp = a + b U`, the classic two-line reading (right where the
//!   packed branch is straight, i.e. viscous).
//!
//! The split kept is the one with the least total squared residual over all splits.
//! u_mf is where the two branches meet: the root of `P(U) = c + d U` nearest the
//! packed branch's side (for Ergun's form, `U = 2c / ((a − d) + √((a − d)² + 4 b c))`).
//!
//! **Its uncertainty** is propagated from the two fits' standard errors: the residual
//! variance is pooled over both branches (`s² = SSR / (n − 4)`, the same Δp noise
//! everywhere, so it needs at least 5 points), each fit's coefficient covariance is
//! `s² (XᵀX)⁻¹`, and `σ(u_mf) = √(Var P̂(u_mf) + Var ŷ_fluid(u_mf)) / (P'(u_mf) − d)` (first
//! order, by the implicit function theorem). The choice of the split is not part of it.
//!
//! A curve with no packed branch (or no plateau) is refused rather than given a number:
//! - the two-branch fit must beat the best single curve through every point (a straight
//!   line, or the packed form alone) by an F test, `F = ((SSR₀ − SSR)/2) / s²` on 2 and
//!   `n − 4` degrees of freedom, with `P(F) < 0.001` ([`BREAK_P`]; the best of the
//!   `n − 3` splits is taken, so the test is looser than its level by up to that factor);
//! - at u_mf the packed branch must rise faster than the plateau by more than three
//!   standard errors of the slope difference;
//! - the branches must meet within the measured velocities.

use crate::ensemble::f_upper_tail;
use drag_correlations::{DragCorrelation, DragModel, DragState};

/// The level of the F test that a curve has a break (see the module documentation).
pub const BREAK_P: f64 = 1e-3;

/// The form fitted to the packed-bed branch (the plateau is always a straight line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BranchForm {
    /// `Δp = a U + b U²` (Ergun's form: zero at U = 0).
    #[default]
    Ergun,
    /// `Δp = a + b U` (a straight line).
    Line,
}

impl BranchForm {
    /// The two basis functions at `x`, `(f_a(x), f_b(x))`.
    fn basis(self, x: f64) -> (f64, f64) {
        match self {
            Self::Ergun => (x, x * x),
            Self::Line => (1.0, x),
        }
    }

    /// Their derivatives at `x`.
    fn basis_slope(self, x: f64) -> (f64, f64) {
        match self {
            Self::Ergun => (1.0, 2.0 * x),
            Self::Line => (0.0, 1.0),
        }
    }
}

/// A branch `y = a f_a(x) + b f_b(x)` of the curve ([`BranchForm`] names the basis)
/// fitted by least squares, with the covariance of its coefficients (from the pooled
/// residual variance). For a line, `a` is the intercept (Pa) and `b` the slope (Pa per
/// m/s); for Ergun's form, `a` is in Pa per m/s and `b` in Pa per (m/s)².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Branch {
    /// The basis.
    pub form: BranchForm,
    /// First coefficient.
    pub a: f64,
    /// Second coefficient.
    pub b: f64,
    /// Variance of `a`.
    pub var_a: f64,
    /// Variance of `b`.
    pub var_b: f64,
    /// Covariance of `a` and `b`.
    pub cov: f64,
}

impl Branch {
    /// The branch's value at `x`.
    #[must_use]
    pub fn at(&self, x: f64) -> f64 {
        let (fa, fb) = self.form.basis(x);
        self.a * fa + self.b * fb
    }

    /// Its slope at `x`.
    #[must_use]
    pub fn slope_at(&self, x: f64) -> f64 {
        let (ga, gb) = self.form.basis_slope(x);
        self.a * ga + self.b * gb
    }

    /// Variance of the fitted value at `x`.
    #[must_use]
    pub fn var_at(&self, x: f64) -> f64 {
        let (fa, fb) = self.form.basis(x);
        self.quadratic(fa, fb)
    }

    /// Variance of the fitted slope at `x`.
    #[must_use]
    pub fn var_slope_at(&self, x: f64) -> f64 {
        let (ga, gb) = self.form.basis_slope(x);
        self.quadratic(ga, gb)
    }

    /// `gᵀ Σ g` for `g = (ga, gb)`.
    fn quadratic(&self, ga: f64, gb: f64) -> f64 {
        ga * ga * self.var_a + 2.0 * ga * gb * self.cov + gb * gb * self.var_b
    }

    /// The coefficients' covariance scaled by the residual variance `s2`.
    fn scaled(self, s2: f64) -> Self {
        Self {
            var_a: self.var_a * s2,
            var_b: self.var_b * s2,
            cov: self.cov * s2,
            ..self
        }
    }
}

/// u_mf from a defluidization curve (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UmfFit {
    /// Where the two branches meet (m/s).
    pub u_mf: f64,
    /// Its standard uncertainty (m/s), propagated from the fits' standard errors.
    pub u_mf_std: f64,
    /// The packed-bed branch (the slowest points).
    pub packed: Branch,
    /// The fluidized plateau's line.
    pub fluidized: Branch,
    /// Points in the packed branch (the `packed_points` slowest).
    pub packed_points: usize,
    /// Total squared residual of the chosen split (Pa²).
    pub residual: f64,
    /// The F test's probability that a single curve explains the points as well.
    pub break_p: f64,
}

/// Why a u_mf could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UmfError {
    /// Too few points for two branches and their uncertainty.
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

/// Least-squares fit of `form` through `(x, y)`: `(branch with unit residual variance,
/// squared residual)`; `None` for a degenerate set (the basis not independent on `x`).
fn least_squares(form: BranchForm, x: &[f64], y: &[f64]) -> Option<(Branch, f64)> {
    let (mut saa, mut sab, mut sbb, mut ra, mut rb) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&xi, &yi) in x.iter().zip(y) {
        let (fa, fb) = form.basis(xi);
        saa += fa * fa;
        sab += fa * fb;
        sbb += fb * fb;
        ra += fa * yi;
        rb += fb * yi;
    }
    let det = saa * sbb - sab * sab;
    if det <= 1e-12 * saa * sbb {
        return None;
    }
    // (XᵀX)⁻¹ for unit variance.
    let branch = Branch {
        form,
        a: (sbb * ra - sab * rb) / det,
        b: (saa * rb - sab * ra) / det,
        var_a: sbb / det,
        var_b: saa / det,
        cov: -sab / det,
    };
    let ssr = x
        .iter()
        .zip(y)
        .map(|(&xi, &yi)| (yi - branch.at(xi)).powi(2))
        .sum();
    Some((branch, ssr))
}

/// Where `packed` meets the line `fluid` on the packed branch's side: the root of
/// `A U² + B U + C = 0` taken as `−2C / (B + √(B² − 4AC))` (the root continuous with
/// the straight lines' as `A → 0`); `None` when they do not meet.
fn meeting(packed: &Branch, fluid: &Branch) -> Option<f64> {
    let (c, d) = (fluid.a, fluid.b);
    let (qa, qb, qc) = match packed.form {
        BranchForm::Ergun => (packed.b, packed.a - d, -c),
        BranchForm::Line => (0.0, packed.b - d, packed.a - c),
    };
    let disc = qb * qb - 4.0 * qa * qc;
    let den = qb + disc.max(0.0).sqrt();
    (disc >= 0.0 && den > 0.0).then(|| -2.0 * qc / den)
}

/// u_mf of the defluidization curve `(u, dp)` (superficial velocity in m/s, mean
/// pressure drop in Pa; any order), with the packed branch of `form` and its
/// uncertainty: see the module documentation for the method and when it refuses.
pub fn fit_umf(u: &[f64], dp: &[f64], form: BranchForm) -> Result<UmfFit, UmfError> {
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
            let (p, rp) = least_squares(form, &x[..k], &y[..k])?;
            let (f, rf) = least_squares(BranchForm::Line, &x[k..], &y[k..])?;
            Some((k, p, f, rp + rf))
        })
        .min_by(|a, b| a.3.total_cmp(&b.3));
    let Some((k, p, f, residual)) = best else {
        return Err(UmfError::NoPackedBranch(
            "every split has a branch with all velocities equal".into(),
        ));
    };
    let break_p = break_test(&x, &y, form, residual)?;
    let s2 = residual / (n - 4) as f64;
    let (packed, fluidized) = (p.scaled(s2), f.scaled(s2));
    let Some(u_mf) = meeting(&packed, &fluidized) else {
        return Err(UmfError::NoPackedBranch(format!(
            "the slowest {k} points' branch never meets the plateau"
        )));
    };
    let rise = packed.slope_at(u_mf) - fluidized.b;
    let rise_se = (packed.var_slope_at(u_mf) + fluidized.var_b).sqrt();
    if !(rise > 0.0 && rise > 3.0 * rise_se) {
        return Err(UmfError::NoPackedBranch(format!(
            "where they meet the slowest {k} points rise {:.4} Pa per m/s faster than the rest, not more than 3 standard errors ({:.4})",
            rise, rise_se
        )));
    }
    if !(x[0]..=x[n - 1]).contains(&u_mf) {
        return Err(UmfError::NoPackedBranch(format!(
            "the two branches meet at {u_mf:.4} m/s, outside the measured {:.4} to {:.4} m/s",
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
        break_p,
    })
}

/// The F test that the two-branch fit (squared residual `residual`) explains the sorted
/// points `(x, y)` better than one curve through them all (a line, or `form` alone):
/// its probability, or the refusal when it is not below [`BREAK_P`].
fn break_test(x: &[f64], y: &[f64], form: BranchForm, residual: f64) -> Result<f64, UmfError> {
    let n = x.len();
    let single = [BranchForm::Line, form]
        .into_iter()
        .filter_map(|g| least_squares(g, x, y).map(|(_, r)| r))
        .fold(f64::INFINITY, f64::min);
    let scale: f64 = y.iter().map(|v| v * v).sum();
    // One curve through every point to rounding: nothing for a break to explain.
    if single.is_nan() || single <= 1e-20 * scale {
        return Err(UmfError::NoPackedBranch(
            "one curve passes through every point".into(),
        ));
    }
    let f = 0.5 * (single - residual) / (residual / (n - 4) as f64);
    let p = f_upper_tail(f, 2.0, (n - 4) as f64);
    if p < BREAK_P {
        Ok(p)
    } else {
        Err(UmfError::NoPackedBranch(format!(
            "two branches explain the curve no better than one curve through every point (F test P = {p:.3}, needs < {BREAK_P})"
        )))
    }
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

    /// Both forms represent exactly a straight packed branch through the origin.
    const FORMS: [BranchForm; 2] = [BranchForm::Ergun, BranchForm::Line];

    #[test]
    fn a_known_intersection_is_recovered_within_its_uncertainty() {
        for form in FORMS {
            straight_branch(form);
        }
    }

    /// The errors of `fits` (u_mf, σ) from `u_true` in units of their σ: (root mean
    /// square, share beyond 3σ, mean error in m/s).
    fn z_scores(fits: &[(f64, f64)], u_true: f64) -> (f64, f64, f64) {
        let n = fits.len() as f64;
        let z2: f64 = fits.iter().map(|(u, s)| ((u - u_true) / s).powi(2)).sum();
        let beyond = fits
            .iter()
            .filter(|(u, s)| (u - u_true).abs() > 3.0 * s)
            .count();
        let bias = fits.iter().map(|(u, _)| u - u_true).sum::<f64>() / n;
        ((z2 / n).sqrt(), beyond as f64 / n, bias)
    }

    /// 300 noisy curves: every one gives a number with a positive σ under 0.1 m/s.
    fn fits_of(form: BranchForm, curve: impl Fn(u64) -> (Vec<f64>, Vec<f64>)) -> Vec<(f64, f64)> {
        (1..=300)
            .map(|seed| {
                let (u, dp) = curve(seed);
                let fit = fit_umf(&u, &dp, form).unwrap();
                assert!(fit.u_mf_std > 0.0 && fit.u_mf_std < 0.1, "{seed}: {fit:?}");
                (fit.u_mf, fit.u_mf_std)
            })
            .collect()
    }

    fn straight_branch(form: BranchForm) {
        // The uncertainty leaves out the choice of the split, so it is somewhat small
        // where the break lies near a measured velocity (1.8 lies 0.02 m/s above one):
        // the errors' root mean square in units of σ is 1.06-1.24 for both forms.
        for u_true in [1.75, 1.8, 1.93, 1.2] {
            let fits = fits_of(form, |seed| curve(u_true, 60.0, seed));
            let (rms, beyond, bias) = z_scores(&fits, u_true);
            assert!(
                rms < 1.35 && beyond < 0.05 && bias.abs() < 0.01,
                "{form:?} {u_true}: rms z {rms}, {beyond} beyond 3 sigma, bias {bias}"
            );
        }
        // Without noise the break is found exactly, with zero uncertainty.
        let (u, dp) = curve(1.8, 0.0, 1);
        let fit = fit_umf(&u, &dp, form).unwrap();
        assert!((fit.u_mf - 1.8).abs() < 1e-9, "{}", fit.u_mf);
        assert!(fit.u_mf_std < 1e-9);
    }

    /// Ergun's packed branch `a U + b U²` with the seed's Gidaspow run's coefficients
    /// (241 Pa per m/s, 665 Pa per (m/s)²) under a plateau of 2600 Pa: it meets the
    /// plateau at 1.8044 m/s.
    fn ergun_curve(amp: f64, seed: u64) -> (Vec<f64>, Vec<f64>, f64) {
        let (a, b, top) = (241.0_f64, 665.0, 2600.0);
        let u_true = 2.0 * top / (a + (a * a + 4.0 * b * top).sqrt());
        let u: Vec<f64> = (0..20).map(|k| 3.2 - 3.0 * k as f64 / 19.0).collect();
        let e = noise(u.len(), seed);
        let dp = u
            .iter()
            .zip(e)
            .map(|(&x, r)| (a * x + b * x * x).min(top) + amp * r)
            .collect();
        (u, dp, u_true)
    }

    #[test]
    fn ergun_s_form_follows_a_bending_packed_branch_and_a_line_reads_it_late() {
        let (u, dp, u_true) = ergun_curve(0.0, 1);
        assert!((u_true - 1.8044).abs() < 1e-4, "{u_true}");
        let fit = fit_umf(&u, &dp, BranchForm::Ergun).unwrap();
        assert!((fit.u_mf - u_true).abs() < 1e-9, "{}", fit.u_mf);
        assert!((fit.packed.a - 241.0).abs() < 1e-6 && (fit.packed.b - 665.0).abs() < 1e-6);
        // The straight line through the bending branch meets the plateau late.
        let line = fit_umf(&u, &dp, BranchForm::Line).unwrap();
        assert!(line.u_mf > u_true + 0.1, "{}", line.u_mf);
        // With noise, Ergun's form is unbiased within its uncertainty; every straight
        // line reads u_mf more than 3σ late.
        let ergun = fits_of(BranchForm::Ergun, |seed| {
            let (u, dp, _) = ergun_curve(20.0, seed);
            (u, dp)
        });
        let (rms, beyond, bias) = z_scores(&ergun, u_true);
        assert!(
            rms < 1.2 && beyond < 0.03 && bias.abs() < 0.005,
            "rms z {rms}, {beyond} beyond 3 sigma, bias {bias}"
        );
        let lines = fits_of(BranchForm::Line, |seed| {
            let (u, dp, _) = ergun_curve(20.0, seed);
            (u, dp)
        });
        let (_, beyond, bias) = z_scores(&lines, u_true);
        assert!(
            beyond == 1.0 && bias > 0.2,
            "{beyond} beyond 3 sigma, bias {bias}"
        );
    }

    #[test]
    fn a_curve_with_no_packed_branch_or_no_plateau_gives_no_number() {
        for form in FORMS {
            no_branch(form);
        }
        // Packed everywhere on Ergun's curve: no plateau to meet.
        let u: Vec<f64> = (0..20).map(|k| 3.2 - 3.0 * k as f64 / 19.0).collect();
        let e = noise(20, 9);
        let bend: Vec<f64> = u
            .iter()
            .zip(&e)
            .map(|(x, r)| 241.0 * x + 665.0 * x * x + 20.0 * r)
            .collect();
        let got = fit_umf(&u, &bend, BranchForm::Ergun);
        assert!(matches!(got, Err(UmfError::NoPackedBranch(_))), "{got:?}");
    }

    fn no_branch(form: BranchForm) {
        // Fluidized everywhere: the plateau alone, with noise.
        let u: Vec<f64> = (0..20).map(|k| 3.2 - 3.0 * k as f64 / 19.0).collect();
        let flat: Vec<f64> = noise(20, 7).iter().map(|r| 3500.0 + 60.0 * r).collect();
        let e = fit_umf(&u, &flat, form).unwrap_err();
        assert!(matches!(e, UmfError::NoPackedBranch(_)), "{e}");
        // Exactly flat.
        assert!(fit_umf(&u, &[3500.0; 20], form).is_err());
        // Packed everywhere: one straight line.
        let line: Vec<f64> = u.iter().map(|x| 1000.0 * x).collect();
        assert!(matches!(
            fit_umf(&u, &line, form),
            Err(UmfError::NoPackedBranch(_))
        ));
        assert_eq!(
            fit_umf(&u[..4], &flat[..4], form),
            Err(UmfError::TooFewPoints { points: 4 })
        );
        assert!(matches!(
            fit_umf(&[1.0, 2.0, 3.0, 4.0, f64::NAN], &[1.0; 5], form),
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
