//! Statistics over replicas: runs of one setting that differ only in the lattice jitter
//! seed. One run of a bubbling bed is one sample of a chaotic flow; its mean Δp or
//! frequency scatters from replica to replica, so a setting is given as the mean over its
//! replicas with a 95 % confidence interval (Student's t for N − 1 degrees of freedom),
//! and two settings differ only when the interval of their difference (Welch) excludes
//! zero.

/// Confidence level of the intervals (two-sided).
pub const CONFIDENCE: f64 = 0.95;

/// Mean, sample standard deviation and confidence half-width of replicas' values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Number of values.
    pub n: usize,
    /// Their mean (NaN for none).
    pub mean: f64,
    /// Sample standard deviation (divided by n − 1); `None` for fewer than two values.
    pub std: Option<f64>,
    /// Half-width of the [`CONFIDENCE`] interval of the mean, `t(1 − α/2, n − 1) s / √n`;
    /// `None` for fewer than two values.
    pub half_width: Option<f64>,
}

/// The mean of `x` with its [`CONFIDENCE`] interval.
#[must_use]
pub fn interval(x: &[f64]) -> Interval {
    let n = x.len();
    let mean = if n == 0 {
        f64::NAN
    } else {
        x.iter().sum::<f64>() / n as f64
    };
    let std = sample_variance(x, mean).map(f64::sqrt);
    let half_width = std
        .map(|s| student_t_quantile(two_sided(CONFIDENCE), (n - 1) as f64) * s / (n as f64).sqrt());
    Interval {
        n,
        mean,
        std,
        half_width,
    }
}

/// The upper quantile of a two-sided interval of `confidence`: 0.975 for 0.95.
fn two_sided(confidence: f64) -> f64 {
    0.5 + 0.5 * confidence
}

/// Sum of squared deviations from `mean` over n − 1; `None` for fewer than two values.
fn sample_variance(x: &[f64], mean: f64) -> Option<f64> {
    (x.len() >= 2).then(|| x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (x.len() - 1) as f64)
}

/// The difference of two settings' means, `b − a`, with its [`CONFIDENCE`] interval by
/// Welch's method (unequal variances).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Difference {
    /// `mean(b) − mean(a)`.
    pub delta: f64,
    /// Half-width of its interval, `t(1 − α/2, ν) · √(s_a²/n_a + s_b²/n_b)`; `None`
    /// unless both have at least two values.
    pub half_width: Option<f64>,
    /// Welch–Satterthwaite degrees of freedom ν; `None` unless both have two values and
    /// not both are constant.
    pub dof: Option<f64>,
    /// Whether the interval excludes zero; `None` when there is no interval.
    pub differs: Option<bool>,
}

/// `b − a` with Welch's interval: the settings differ when it excludes zero.
#[must_use]
pub fn welch_difference(a: &[f64], b: &[f64]) -> Difference {
    let (ia, ib) = (interval(a), interval(b));
    let delta = ib.mean - ia.mean;
    let none = Difference {
        delta,
        half_width: None,
        dof: None,
        differs: None,
    };
    let (Some(sa), Some(sb)) = (ia.std, ib.std) else {
        return none;
    };
    let (va, vb) = (sa * sa / ia.n as f64, sb * sb / ib.n as f64);
    let se2 = va + vb;
    if se2 == 0.0 {
        // Both constant: any difference at all is one.
        return Difference {
            half_width: Some(0.0),
            differs: Some(delta != 0.0),
            ..none
        };
    }
    let dof = se2 * se2 / (va * va / (ia.n - 1) as f64 + vb * vb / (ib.n - 1) as f64);
    let hw = student_t_quantile(two_sided(CONFIDENCE), dof) * se2.sqrt();
    Difference {
        delta,
        half_width: Some(hw),
        dof: Some(dof),
        differs: Some(delta.abs() > hw),
    }
}

/// A dominant frequency over replicas: the replicas with a peak and the interval of
/// their frequencies. A replica with no dominant frequency is counted, not averaged as
/// zero.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyEnsemble {
    /// Replicas whose Δp had a dominant frequency.
    pub with_peak: usize,
    /// All replicas.
    pub replicas: usize,
    /// The interval over the replicas with a peak (Hz).
    pub interval: Interval,
    /// Those replicas' frequencies (Hz), for a [`welch_difference`].
    pub values: Vec<f64>,
}

/// The frequencies of replicas, `None` for one with no dominant frequency.
#[must_use]
pub fn frequency_ensemble(freqs: &[Option<f64>]) -> FrequencyEnsemble {
    let values: Vec<f64> = freqs.iter().flatten().copied().collect();
    FrequencyEnsemble {
        with_peak: values.len(),
        replicas: freqs.len(),
        interval: interval(&values),
        values,
    }
}

/// The `p` quantile of Student's t distribution with `dof` degrees of freedom (any real
/// `dof > 0`, as Welch's are): the root of the distribution function, found by bisection
/// to a relative 1e-13. NaN for `p` outside (0, 1) or `dof` not positive.
#[must_use]
pub fn student_t_quantile(p: f64, dof: f64) -> f64 {
    if !(p > 0.0 && p < 1.0 && dof > 0.0) {
        return f64::NAN;
    }
    if p < 0.5 {
        return -student_t_quantile(1.0 - p, dof);
    }
    let tail = 1.0 - p;
    if tail == 0.5 {
        return 0.0;
    }
    let mut hi = 1.0;
    while student_t_upper_tail(hi, dof) > tail {
        hi *= 2.0;
        if !hi.is_finite() {
            return f64::INFINITY;
        }
    }
    let mut lo = 0.0;
    while hi - lo > 1e-13 * hi {
        let mid = 0.5 * (lo + hi);
        if student_t_upper_tail(mid, dof) > tail {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `P(F > f)` for Fisher's F with `d1` and `d2` degrees of freedom, `f ≥ 0`:
/// `I_x(d2/2, d1/2)` with `x = d2 / (d2 + d1 f)` (Abramowitz & Stegun 26.6.2); 1 for
/// `f ≤ 0`, NaN for a NaN `f`.
#[must_use]
pub fn f_upper_tail(f: f64, d1: f64, d2: f64) -> f64 {
    if f.is_nan() {
        return f64::NAN;
    }
    if f <= 0.0 {
        return 1.0;
    }
    if f.is_infinite() {
        return 0.0;
    }
    regularized_beta(d2 / (d2 + d1 * f), 0.5 * d2, 0.5 * d1)
}

/// `P(T > t)` for `t ≥ 0`: `I_x(ν/2, 1/2) / 2` with `x = ν / (ν + t²)`.
fn student_t_upper_tail(t: f64, dof: f64) -> f64 {
    0.5 * regularized_beta(dof / (dof + t * t), 0.5 * dof, 0.5)
}

/// The regularized incomplete beta function `I_x(a, b)`, by its continued fraction
/// (Numerical Recipes §6.4) on the side where it converges fast.
fn regularized_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(x, a, b) / a
    } else {
        1.0 - front * beta_fraction(1.0 - x, b, a) / b
    }
}

/// The continued fraction of the incomplete beta function (modified Lentz).
fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    d = 1.0 / if d.abs() < TINY { TINY } else { d };
    let mut h = d;
    for m in 1..=500 {
        let m = m as f64;
        let even = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
        let odd = -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
        for coef in [even, odd] {
            d = 1.0 + coef * d;
            d = 1.0 / if d.abs() < TINY { TINY } else { d };
            c = 1.0 + coef / c;
            if c.abs() < TINY {
                c = TINY;
            }
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// `ln Γ(x)` for `x > 0` by Lanczos' approximation (g = 7, nine terms; relative error
/// about 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const COEF: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let sum = COEF[1..]
        .iter()
        .enumerate()
        .fold(COEF[0], |s, (i, &c)| s + c / (x + i as f64 + 1.0));
    let t = x + G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_tables_and_the_closed_forms() {
        // Two-sided 95 % (p = 0.975) and others, from standard tables (3 decimals).
        for (p, dof, t) in [
            (0.975, 1.0, 12.706),
            (0.975, 2.0, 4.303),
            (0.975, 3.0, 3.182),
            (0.975, 4.0, 2.776),
            (0.975, 5.0, 2.571),
            (0.975, 9.0, 2.262),
            (0.975, 10.0, 2.228),
            (0.975, 30.0, 2.042),
            (0.975, 120.0, 1.980),
            (0.95, 1.0, 6.314),
            (0.95, 7.0, 1.895),
            (0.995, 5.0, 4.032),
            (0.995, 20.0, 2.845),
        ] {
            let got = student_t_quantile(p, dof);
            assert!((got - t).abs() < 6e-4, "t({p}, {dof}) = {got}, table {t}");
        }
        // Closed forms: dof 1 (Cauchy) tan(pi (p - 1/2)); dof 2 (2p - 1) / sqrt(2p(1 - p)).
        for p in [0.6, 0.9, 0.975, 0.999] {
            let cauchy = (std::f64::consts::PI * (p - 0.5)).tan();
            assert!(
                (student_t_quantile(p, 1.0) / cauchy - 1.0).abs() < 1e-10,
                "{p}"
            );
            let two = (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
            assert!(
                (student_t_quantile(p, 2.0) / two - 1.0).abs() < 1e-10,
                "{p}"
            );
        }
        // Symmetric; towards the normal's 1.95996 for many degrees of freedom; fractional
        // degrees of freedom lie between their neighbours.
        assert_eq!(
            student_t_quantile(0.025, 4.0),
            -student_t_quantile(0.975, 4.0)
        );
        assert!((student_t_quantile(0.975, 1e7) - 1.959_964).abs() < 1e-5);
        let mid = student_t_quantile(0.975, 5.5);
        assert!(mid < 2.571 && mid > 2.447, "{mid}");
        assert!(student_t_quantile(1.0, 3.0).is_nan() && student_t_quantile(0.9, 0.0).is_nan());
    }

    #[test]
    fn f_tail_matches_the_closed_form_and_the_tables() {
        // d1 = 2: P(F > f) = (1 + 2 f / d2)^(-d2 / 2).
        for (f, d2) in [(0.5_f64, 4.0_f64), (3.0, 16.0), (10.0, 7.0), (50.0, 30.0)] {
            let exact = (1.0 + 2.0 * f / d2).powf(-0.5 * d2);
            let got = f_upper_tail(f, 2.0, d2);
            assert!(
                (got / exact - 1.0).abs() < 1e-9,
                "F({f}; 2, {d2}): {got} vs {exact}"
            );
        }
        // Table upper 1 % and 0.1 % points (3 significant figures).
        for (f, d1, d2, p) in [
            (6.23, 2.0, 16.0, 0.01),
            (10.97, 2.0, 16.0, 0.001),
            (3.71, 3.0, 10.0, 0.05),
            (6.55, 3.0, 10.0, 0.01),
        ] {
            let got = f_upper_tail(f, d1, d2);
            assert!(
                (got / p - 1.0).abs() < 0.02,
                "F({f}; {d1}, {d2}) = {got}, table {p}"
            );
        }
        assert_eq!(f_upper_tail(0.0, 2.0, 5.0), 1.0);
        assert_eq!(f_upper_tail(f64::INFINITY, 2.0, 5.0), 0.0);
        assert!(f_upper_tail(f64::NAN, 2.0, 5.0).is_nan());
    }

    #[test]
    fn interval_of_known_numbers() {
        // Mean 5, sample variance 32/7.
        let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        let i = interval(&x);
        assert_eq!((i.n, i.mean), (8, 5.0));
        let s = (32.0f64 / 7.0).sqrt();
        assert!((i.std.unwrap() - s).abs() < 1e-12);
        // t(0.975, 7) = 2.364624 (tables: 2.365).
        let hw = i.half_width.unwrap();
        assert!((hw - 2.364_624 * s / 8f64.sqrt()).abs() < 1e-5, "{hw}");
        // Two replicas: t(0.975, 1) = 12.706 times s / sqrt 2, s = |a - b| / sqrt 2.
        let two = interval(&[10.0, 12.0]);
        assert!((two.half_width.unwrap() - 12.706_2).abs() < 1e-3);
        // One value: a mean, no spread, no interval.
        let one = interval(&[3.0]);
        assert_eq!((one.mean, one.std, one.half_width), (3.0, None, None));
        assert!(interval(&[]).mean.is_nan());
    }

    #[test]
    fn welch_difference_of_known_numbers() {
        // Means 3 and 6, variances 2.5 and 10 over 5 each: se^2 = 0.5 + 2 = 2.5,
        // dof = 2.5^2 / (0.5^2/4 + 2^2/4) = 5.882353.
        let a = [1.0, 2.0, 3.0, 4.0, 5.0];
        let b = [2.0, 4.0, 6.0, 8.0, 10.0];
        let d = welch_difference(&a, &b);
        assert_eq!(d.delta, 3.0);
        assert!((d.dof.unwrap() - 5.882_353).abs() < 1e-6);
        let hw = d.half_width.unwrap();
        // t(0.975, 5.88) lies between t(6) = 2.447 and t(5) = 2.571.
        let se = 2.5f64.sqrt();
        assert!(hw > 2.447 * se && hw < 2.571 * se, "{hw}");
        assert_eq!(d.differs, Some(false), "3 within ±{hw}");
        // Well separated replicas differ; the sign follows b − a.
        let c = [20.0, 21.0, 19.0, 20.5, 19.5];
        let d = welch_difference(&c, &a);
        assert!(d.delta < 0.0 && d.differs == Some(true), "{d:?}");
        // Constant replicas: any difference is one, none is none.
        assert_eq!(
            welch_difference(&[1.0, 1.0], &[2.0, 2.0]).differs,
            Some(true)
        );
        assert_eq!(
            welch_difference(&[1.0, 1.0], &[1.0, 1.0]).differs,
            Some(false)
        );
        // One replica: no interval, no verdict.
        assert_eq!(welch_difference(&[1.0], &[2.0, 3.0]).differs, None);
    }

    #[test]
    fn replicas_without_a_peak_are_counted_not_averaged() {
        let f = frequency_ensemble(&[Some(2.4), None, Some(2.6), None]);
        assert_eq!((f.with_peak, f.replicas), (2, 4));
        assert!((f.interval.mean - 2.5).abs() < 1e-12);
        assert_eq!(f.interval.n, 2);
        let none = frequency_ensemble(&[None, None]);
        assert_eq!((none.with_peak, none.interval.n), (0, 0));
        assert!(none.interval.mean.is_nan());
    }
}
