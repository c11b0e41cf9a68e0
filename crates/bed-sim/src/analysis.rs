//! Statistics of the pressure-drop signal (seed §3.4): mean and standard deviation after
//! the start-up, and the dominant fluctuation frequency.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// Mean and (population) standard deviation of `x`.
#[must_use]
pub fn mean_std(x: &[f64]) -> (f64, f64) {
    if x.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n;
    (m, v.sqrt())
}

/// Longest Welch segment (s).
pub const SEGMENT_S: f64 = 4.0;

/// The power spectrum of a signal sampled every `dt` (s), by Welch's method: the
/// signal is block-averaged to a sampling interval of at most 1 ms (the fluid step is
/// far finer than any bubble frequency), cut into segments of `min(SEGMENT_S, T/2)`
/// overlapping by half (at least three), each linearly detrended, Hann-windowed and
/// zero-padded eightfold, and their periodograms averaged: averaging is what lets a
/// real peak stand above noise, whose single periodogram scatters by its own size.
/// Returns the bin width `df` (Hz), the power of bins `0..nfft/2` (arbitrary units) and
/// the resolution `1 / segment` (Hz); `None` for fewer than 16 blocks.
#[must_use]
pub fn spectrum(x: &[f64], dt: f64) -> Option<(f64, Vec<f64>, f64)> {
    let (y, h) = block_average(x, dt)?;
    let seg = ((SEGMENT_S / h).round() as usize).min(y.len() / 2).max(8);
    let step = seg / 2;
    let nfft = (8 * seg).next_power_of_two();
    let fft = FftPlanner::new().plan_fft_forward(nfft);
    let window: Vec<f64> = (0..seg)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (seg - 1) as f64).cos())
        .collect();
    let mut power = vec![0.0; nfft / 2];
    let mut buf = vec![Complex::new(0.0, 0.0); nfft];
    let mut count = 0;
    let mut start = 0;
    while start + seg <= y.len() {
        let part = detrend(&y[start..start + seg]);
        for (k, b) in buf.iter_mut().enumerate() {
            *b = Complex::new(if k < seg { window[k] * part[k] } else { 0.0 }, 0.0);
        }
        fft.process(&mut buf);
        for (p, c) in power.iter_mut().zip(&buf) {
            *p += c.norm_sqr();
        }
        count += 1;
        start += step;
    }
    power.iter_mut().for_each(|p| *p /= count as f64);
    Some((1.0 / (nfft as f64 * h), power, 1.0 / (seg as f64 * h)))
}

/// `x` sampled every `dt` averaged over blocks of at most 1 ms (the fluid step is far
/// finer than any bubble frequency), with the new sampling interval; `None` for fewer
/// than 16 blocks.
fn block_average(x: &[f64], dt: f64) -> Option<(Vec<f64>, f64)> {
    let block = ((1e-3 / dt).floor() as usize).max(1);
    let y: Vec<f64> = x
        .chunks_exact(block)
        .map(|c| c.iter().sum::<f64>() / block as f64)
        .collect();
    (y.len() >= 16).then_some((y, dt * block as f64))
}

/// `y` minus its least-squares straight line.
fn detrend(y: &[f64]) -> Vec<f64> {
    let n = y.len() as f64;
    let xm = 0.5 * (n - 1.0);
    let ym = y.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, &v) in y.iter().enumerate() {
        let dx = k as f64 - xm;
        sxy += dx * (v - ym);
        sxx += dx * dx;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    y.iter()
        .enumerate()
        .map(|(k, &v)| v - ym - slope * (k as f64 - xm))
        .collect()
}

/// Lowest and highest frequency searched for a dominant fluctuation (Hz): bubbling
/// beds of Geldart B/D particles fluctuate at 1–10 Hz.
pub const BAND_HZ: (f64, f64) = (0.5, 20.0);
/// Fewest periods of a frequency the window must hold for it to be reported.
pub const MIN_PERIODS: f64 = 4.0;
/// How many times the band's median power a peak must reach to count as one.
pub const MIN_PROMINENCE: f64 = 4.0;

/// The dominant frequency of a signal, or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyEstimate {
    /// The frequency (Hz), if the spectrum has a peak that counts (see
    /// [`frequency_estimate`]).
    pub frequency_hz: Option<f64>,
    /// Spectral resolution: 1 / the Welch segment's length (Hz); `None` without a
    /// spectrum.
    pub resolution_hz: Option<f64>,
    /// Periods of the frequency in the window.
    pub periods: Option<f64>,
    /// Empty when a frequency is reported; otherwise why not.
    pub note: String,
}

/// The dominant frequency of `x` sampled every `dt` (s) in [`BAND_HZ`]: the peak of
/// the Welch [`spectrum`] with parabolic interpolation of its bin. No frequency is reported (and
/// `note` says why) when the signal is flat, when the spectrum's maximum in the band
/// lies on the band's edge (a trend, not a peak), when the peak is below
/// [`MIN_PROMINENCE`] times the band's median power (noise), or when the window holds
/// fewer than [`MIN_PERIODS`] periods of it.
#[must_use]
pub fn frequency_estimate(x: &[f64], dt: f64) -> FrequencyEstimate {
    let length = x.len() as f64 * dt;
    let mut est = FrequencyEstimate {
        frequency_hz: None,
        resolution_hz: None,
        periods: None,
        note: String::new(),
    };
    let (m, sd) = mean_std(x);
    if sd.is_nan() || sd <= 1e-9 * m.abs().max(1.0) {
        est.note = "the signal is flat (or empty): no fluctuation".into();
        return est;
    }
    let Some((df, power, resolution)) = spectrum(x, dt) else {
        est.note = format!("the window ({length} s) is too short for a spectrum");
        return est;
    };
    est.resolution_hz = Some(resolution);
    let lo = ((BAND_HZ.0 / df).ceil() as usize).max(1);
    let hi = ((BAND_HZ.1 / df).floor() as usize).min(power.len().saturating_sub(2));
    if lo + 2 > hi {
        est.note = format!("the window ({length} s) is too short for the band");
        return est;
    }
    let k = (lo..=hi)
        .max_by(|&a, &b| power[a].total_cmp(&power[b]))
        .unwrap_or(lo);
    if k == lo || k == hi {
        est.note = format!(
            "no peak: the spectrum's maximum in {}-{} Hz is at the band's edge",
            BAND_HZ.0, BAND_HZ.1
        );
        return est;
    }
    let mut band: Vec<f64> = power[lo..=hi].to_vec();
    band.sort_by(f64::total_cmp);
    let median = band[band.len() / 2];
    if power[k] < MIN_PROMINENCE * median {
        est.note = format!(
            "no peak: the largest is {:.1} times the median power, below {MIN_PROMINENCE}",
            power[k] / median
        );
        return est;
    }
    let (a, b, c) = (power[k - 1], power[k], power[k + 1]);
    let den = a - 2.0 * b + c;
    let shift = if den != 0.0 { 0.5 * (a - c) / den } else { 0.0 };
    let f = (k as f64 + shift.clamp(-0.5, 0.5)) * df;
    let periods = f * length;
    est.periods = Some(periods);
    if periods < MIN_PERIODS {
        est.note = format!(
            "the window holds {periods:.2} periods of {f:.2} Hz, fewer than {MIN_PERIODS}: no frequency can be read"
        );
        return est;
    }
    est.frequency_hz = Some(f);
    est
}

/// The dominant frequency (Hz) of `x` sampled every `dt` (s) in [`BAND_HZ`], if
/// [`frequency_estimate`] finds one.
#[must_use]
pub fn dominant_frequency(x: &[f64], dt: f64) -> Option<f64> {
    frequency_estimate(x, dt).frequency_hz
}

/// A cross-check of the dominant frequency: `1 / lag` of the autocorrelation's highest
/// maximum after its first zero crossing, on the signal block-averaged to 1 ms and
/// linearly detrended, searched for lags in `1/BAND_HZ.1 .. T/2` (Hz). `None` for a flat
/// signal, one that never decorrelates, or a maximum below 0.2 (no periodicity).
#[must_use]
pub fn autocorrelation_frequency(x: &[f64], dt: f64) -> Option<f64> {
    let (y, h) = block_average(x, dt)?;
    let y = detrend(&y);
    let var: f64 = y.iter().map(|v| v * v).sum();
    if var <= 0.0 || !var.is_finite() {
        return None;
    }
    let acf = |lag: usize| -> f64 {
        y[..y.len() - lag]
            .iter()
            .zip(&y[lag..])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / var
    };
    let max_lag = y.len() / 2;
    let first_zero = (1..max_lag).find(|&l| acf(l) <= 0.0)?;
    let min_lag = ((1.0 / BAND_HZ.1 / h).ceil() as usize).max(first_zero);
    let (lag, r) = (min_lag..max_lag)
        .map(|l| (l, acf(l)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    (r >= 0.2 && lag > min_lag && lag + 1 < max_lag).then(|| 1.0 / (lag as f64 * h))
}

/// Moving-average window of [`cycle_frequency`] (s).
pub const CYCLE_SMOOTHING_S: f64 = 0.02;
/// Hysteresis of [`cycle_frequency`], in standard deviations of the smoothed signal.
pub const CYCLE_HYSTERESIS: f64 = 0.25;

/// A time-domain cross-check of the dominant frequency: the average cycle frequency
/// of pressure-fluctuation analysis (Johnsson, Zijerveld, Schouten, van den Bleek &
/// Leckner, Int. J. Multiphase Flow 26 (2000) 663: the number of cycles per second
/// from the signal's crossings of its mean). Here on the signal block-averaged to 1 ms,
/// linearly detrended and smoothed by a [`CYCLE_SMOOTHING_S`] moving average, a cycle
/// counted each time it rises above `+h` after having been below `−h`, `h` =
/// [`CYCLE_HYSTERESIS`] of its standard deviation, so that noise around the mean does
/// not count. It counts every cycle, small ones too, so on a signal of several scales
/// it lies at or above the spectral peak; it does not test periodicity (noise has a
/// cycle rate too, set by the smoothing). Resolution: one cycle over the window. `None`
/// for a flat signal, one shorter than two smoothing windows, or fewer than 2 cycles.
#[must_use]
pub fn cycle_frequency(x: &[f64], dt: f64) -> Option<f64> {
    let (m_raw, sd_raw) = mean_std(x);
    if sd_raw.is_nan() || sd_raw <= 1e-9 * m_raw.abs().max(1.0) {
        return None;
    }
    let (y, h) = block_average(x, dt)?;
    let y = detrend(&y);
    let k = ((CYCLE_SMOOTHING_S / h).round() as usize).max(1);
    if y.len() < 2 * k {
        return None;
    }
    let mut prefix = Vec::with_capacity(y.len() + 1);
    prefix.push(0.0);
    for v in &y {
        prefix.push(prefix[prefix.len() - 1] + v);
    }
    let smooth: Vec<f64> = (0..=y.len() - k)
        .map(|i| (prefix[i + k] - prefix[i]) / k as f64)
        .collect();
    let (m, sd) = mean_std(&smooth);
    let band = CYCLE_HYSTERESIS * sd;
    let (mut below, mut cycles) = (false, 0u64);
    for &v in &smooth {
        if v < m - band {
            below = true;
        } else if v > m + band && below {
            cycles += 1;
            below = false;
        }
    }
    (cycles >= 2).then(|| cycles as f64 / (smooth.len() as f64 * h))
}

/// Bubbles passing a probe, from its porosity series `eps` sampled every `dt` (s): the
/// number of times the porosity rises above `high` after having been below `low` (a
/// hysteresis, so that noise around one threshold does not count twice), per second.
/// The seed's §3.4 relates the Δp frequency to such a bubbling frequency.
#[must_use]
pub fn bubble_frequency(eps: &[f64], dt: f64, low: f64, high: f64) -> Option<f64> {
    if eps.len() < 2 || low.is_nan() || high.is_nan() || low >= high {
        return None;
    }
    let mut armed = false;
    let mut count = 0u64;
    for &e in eps {
        if e < low {
            armed = true;
        } else if e > high && armed {
            count += 1;
            armed = false;
        }
    }
    Some(count as f64 / (eps.len() as f64 * dt))
}

/// The statistics of a run's Δp over its window `[t_startup, t_end]`.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowStats {
    /// Start of the window (s).
    pub t_startup: f64,
    /// End of the run (s).
    pub t_end: f64,
    /// Mean Δp (Pa).
    pub mean: f64,
    /// Standard deviation (Pa).
    pub std: f64,
    /// Smallest and largest Δp (Pa).
    pub min: f64,
    /// Largest Δp (Pa).
    pub max: f64,
    /// Largest change between two consecutive fluid steps (Pa).
    pub largest_jump: f64,
    /// Mean change between two consecutive fluid steps (Pa).
    pub mean_jump: f64,
    /// The dominant frequency, or why there is none.
    pub frequency: FrequencyEstimate,
    /// The autocorrelation's cross-check of it ([`autocorrelation_frequency`]).
    pub frequency_autocorrelation_hz: Option<f64>,
    /// The average cycle frequency, a time-domain cross-check ([`cycle_frequency`]).
    pub frequency_cycles_hz: Option<f64>,
    /// Index of the window's first row in the series.
    pub first_row: usize,
}

/// The first row and the end time (s) of the window of `series` from `t_startup` on;
/// refuses a series of fewer than two rows, and a start that is not finite or not
/// within the run (naming both).
fn window_rows(series: &crate::io::Series, t_startup: f64) -> Result<(usize, f64), String> {
    let t = &series.t;
    if t.len() < 2 {
        return Err(format!("{} rows: at least two are needed", t.len()));
    }
    let t_end = t[t.len() - 1];
    if !(t_startup.is_finite() && t_startup >= 0.0 && t_startup < t_end) {
        return Err(format!(
            "{t_startup} s: the statistics window must start in [0, {t_end}) s, within the run"
        ));
    }
    Ok((t.partition_point(|&x| x < t_startup), t_end))
}

/// The statistics of `series` from `t_startup` on; refuses a series of fewer than two
/// rows, and a start that is not finite or not within the run (naming both).
pub fn window_stats(series: &crate::io::Series, t_startup: f64) -> Result<WindowStats, String> {
    let (first_row, t_end) = window_rows(series, t_startup)?;
    let (t, dp) = (&series.t, &series.dp);
    let dt = t[1] - t[0];
    let w = &dp[first_row..];
    let (mean, std) = mean_std(w);
    let jumps: Vec<f64> = w.windows(2).map(|p| (p[1] - p[0]).abs()).collect();
    Ok(WindowStats {
        t_startup,
        t_end,
        mean,
        std,
        min: w.iter().copied().fold(f64::INFINITY, f64::min),
        max: w.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        largest_jump: jumps.iter().copied().fold(0.0, f64::max),
        mean_jump: mean_std(&jumps).0,
        frequency: frequency_estimate(w, dt),
        frequency_autocorrelation_hz: autocorrelation_frequency(w, dt),
        frequency_cycles_hz: cycle_frequency(w, dt),
        first_row,
    })
}

/// Mean, standard deviation and average cycle frequency of one half of a statistics
/// window ([`window_halves`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfStats {
    /// Start of the half (s).
    pub t_from: f64,
    /// End of the half (s).
    pub t_to: f64,
    /// Mean Δp (Pa).
    pub mean: f64,
    /// Standard deviation of Δp (Pa).
    pub std: f64,
    /// Average cycle frequency ([`cycle_frequency`]), if the half has cycles.
    pub frequency_cycles_hz: Option<f64>,
}

/// The statistics window of `series` from `t_startup` on, cut into two halves of equal
/// length, each half's mean, standard deviation and cycle frequency. A bed still in
/// its start-up shows it as a first half that fluctuates more or cycles more slowly
/// than the second (the seed's bed does for its first 4 s: docs/validation.md, "The
/// seed's 20 s window, replicated"). One run's halves are two samples of a chaotic
/// signal, not an interval: they flag a window to look at, they do not decide. Refuses
/// what [`window_stats`] refuses, and a window of fewer than four rows.
pub fn window_halves(series: &crate::io::Series, t_startup: f64) -> Result<[HalfStats; 2], String> {
    // Only the window's rows: its spectrum and cross-checks are not needed here.
    let (first_row, t_end) = window_rows(series, t_startup)?;
    let (t, dp) = (&series.t[first_row..], &series.dp[first_row..]);
    if t.len() < 4 {
        return Err(format!(
            "{} rows from {t_startup} s: at least four are needed to halve the window",
            t.len()
        ));
    }
    let dt = series.t[1] - series.t[0];
    let t_mid = 0.5 * (t_startup + t_end);
    let mid = t.partition_point(|&x| x < t_mid);
    let half = |rows: std::ops::Range<usize>, t_from: f64, t_to: f64| {
        let (mean, std) = mean_std(&dp[rows.clone()]);
        HalfStats {
            t_from,
            t_to,
            mean,
            std,
            frequency_cycles_hz: cycle_frequency(&dp[rows], dt),
        }
    };
    Ok([
        half(0..mid, t_startup, t_mid),
        half(mid..t.len(), t_mid, t_end),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A signal that fluctuates twice as strongly, at half the frequency, in the first
    /// half of its window: the halves say so, and each half's mean is its own.
    #[test]
    fn the_halves_of_a_window_show_a_start_up() {
        let dt = 1e-3;
        let n = 8000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let dp: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 4.0 {
                    2600.0 + 400.0 * (2.0 * std::f64::consts::PI * 1.5 * t).sin()
                } else {
                    2500.0 + 200.0 * (2.0 * std::f64::consts::PI * 3.0 * t).sin()
                }
            })
            .collect();
        let series = crate::io::Series { t, dp };
        let [first, second] = window_halves(&series, 0.0).unwrap();
        assert!((first.t_to - 3.9995).abs() < 1e-9 && second.t_from == first.t_to);
        assert!((first.mean - 2600.0).abs() < 5.0 && (second.mean - 2500.0).abs() < 5.0);
        assert!(
            (first.std / second.std - 2.0).abs() < 0.05,
            "{first:?} {second:?}"
        );
        let (f1, f2) = (
            first.frequency_cycles_hz.unwrap(),
            second.frequency_cycles_hz.unwrap(),
        );
        assert!(
            (f1 - 1.5).abs() < 0.3 && (f2 - 3.0).abs() < 0.3,
            "{f1} {f2}"
        );
        // Too short to halve, and a start outside the run, are refused.
        let short = crate::io::Series {
            t: vec![0.0, 0.1, 0.2],
            dp: vec![1.0, 2.0, 3.0],
        };
        assert!(window_halves(&short, 0.0).unwrap_err().contains("four"));
        assert!(window_halves(&series, 9.0).is_err());
    }

    #[test]
    fn finds_the_frequency_of_a_noisy_sine() {
        // 2.45 Hz (the seed's Gidaspow frequency) plus a 0.3 Hz drift and 10 % noise,
        // sampled at the fluid step for 8 s.
        let dt = 1e-5;
        let mut s = 1u64;
        let x: Vec<f64> = (0..800_000)
            .map(|i| {
                let t = i as f64 * dt;
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
                let noise = ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2;
                2500.0
                    + 300.0 * (2.0 * std::f64::consts::PI * 2.45 * t).sin()
                    + 100.0 * (0.6 * t).sin()
                    + 300.0 * noise
            })
            .collect();
        let f = dominant_frequency(&x, dt).unwrap();
        assert!((f - 2.45).abs() < 0.02, "{f}");
        // Mean: 2500 plus the drift's own mean over 8 s, 100 (1 - cos 4.8)/4.8 = 19.0.
        // Std: the sine's 300/sqrt(2) = 212 with the drift and noise added in quadrature.
        let (m, sd) = mean_std(&x);
        assert!(
            (m - 2519.0).abs() < 6.0 && (sd - 212.1).abs() < 20.0,
            "{m} {sd}"
        );
    }

    /// A quasi-periodic signal like a bubbling bed's: periods drawn around 1/f0 with
    /// `jitter` relative scatter, a sawtooth-like shape (a harmonic of `h2` relative
    /// amplitude), plus white noise of `noise` relative amplitude; sampled every `dt`.
    fn bubbling(f0: f64, jitter: f64, h2: f64, noise: f64, seconds: f64, dt: f64) -> Vec<f64> {
        let mut s = 99u64;
        let mut uniform = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = (seconds / dt) as usize;
        let mut out = Vec::with_capacity(n);
        let (mut phase, mut period) = (0.0, 1.0 / f0);
        for _ in 0..n {
            phase += dt / period;
            if phase >= 1.0 {
                phase -= 1.0;
                period = (1.0 + jitter * (2.0 * uniform() - 1.0)) / f0;
            }
            let w = 2.0 * std::f64::consts::PI * phase;
            out.push(
                2500.0
                    + 400.0 * (w.sin() + h2 * (2.0 * w).sin())
                    + 400.0 * noise * (2.0 * uniform() - 1.0),
            );
        }
        out
    }

    #[test]
    fn a_quasi_periodic_signal_is_found_within_its_resolution_by_both_estimators() {
        let dt = 1e-4;
        // 2.45 Hz (the seed's Gidaspow frequency), periods scattered by ±15 %, noise.
        let x = bubbling(2.45, 0.15, 0.3, 0.5, 20.0, dt);
        let e = frequency_estimate(&x, dt);
        let f = e.frequency_hz.expect("a peak");
        let res = e.resolution_hz.expect("a spectrum");
        assert!((f - 2.45).abs() <= res, "Welch {f} Hz, resolution {res}");
        let fa = autocorrelation_frequency(&x, dt).expect("periodic");
        assert!((fa - 2.45).abs() < 0.1 * 2.45, "autocorrelation {fa} Hz");
        // Every period one cycle: the count within one cycle over the 20 s.
        let fc = cycle_frequency(&x, dt).expect("cycles");
        assert!((fc - 2.45).abs() <= 1.0 / 20.0 + 1e-9, "cycles {fc} Hz");
        // A strong second harmonic (0.8 of the fundamental): still the fundamental.
        let x = bubbling(2.9, 0.1, 0.8, 0.3, 20.0, dt);
        let f = frequency_estimate(&x, dt).frequency_hz.expect("a peak");
        assert!((f - 2.9).abs() < 0.3, "{f} Hz with a strong harmonic");
        let fa = autocorrelation_frequency(&x, dt).expect("periodic");
        assert!(
            (fa - 2.9).abs() < 0.3,
            "autocorrelation {fa} Hz with a strong harmonic"
        );
        // The harmonic does not cross the mean on its own: one cycle per period.
        let fc = cycle_frequency(&x, dt).expect("cycles");
        assert!(
            (fc - 2.9).abs() <= 0.1,
            "cycles {fc} Hz with a strong harmonic"
        );
        // Small fast wiggles on a slow swing are cycles too: the count sees both
        // scales, the spectral peak the larger one (why it lies at or above it).
        let two: Vec<f64> = (0..200_000)
            .map(|i| {
                let t = i as f64 * dt;
                let w = 2.0 * std::f64::consts::PI * t;
                (1.5 * w).sin() + 0.8 * (7.3 * w).sin()
            })
            .collect();
        let f = frequency_estimate(&two, dt).frequency_hz.expect("a peak");
        let fc = cycle_frequency(&two, dt).expect("cycles");
        assert!((f - 1.5).abs() < 0.3, "spectral {f} Hz");
        assert!(fc > f + 1.0, "cycles {fc} Hz against the spectral {f} Hz");
        // Pure noise: neither estimator reports a frequency.
        let noise = bubbling(2.45, 0.0, 0.0, 1.0, 20.0, dt)
            .iter()
            .zip(bubbling(2.45, 0.0, 0.0, 0.0, 20.0, dt))
            .map(|(a, b)| a - b)
            .collect::<Vec<_>>();
        assert_eq!(frequency_estimate(&noise, dt).frequency_hz, None);
        assert_eq!(autocorrelation_frequency(&noise, dt), None);
    }

    #[test]
    fn bubbles_are_counted_once_each_with_hysteresis() {
        // Porosity 0.45 with a bubble (0.95) twice a second, noise around 0.5 between.
        let dt = 1e-3;
        let eps: Vec<f64> = (0..10_000)
            .map(|i| {
                let t = i as f64 * dt;
                let in_bubble = (t * 2.0).fract() < 0.2;
                if in_bubble {
                    0.95
                } else {
                    0.45 + 0.1 * ((i % 7) as f64 / 7.0)
                }
            })
            .collect();
        let f = bubble_frequency(&eps, dt, 0.6, 0.8).unwrap();
        assert!((f - 2.0).abs() < 0.11, "{f} bubbles per second");
    }

    #[test]
    fn a_flat_or_trending_or_noisy_signal_has_no_frequency() {
        let dt = 1e-5;
        let flat = vec![1000.0; 300_000];
        let e = frequency_estimate(&flat, dt);
        assert_eq!(e.frequency_hz, None);
        assert!(e.note.contains("flat"), "{}", e.note);
        assert_eq!(e.resolution_hz, None, "no spectrum of a flat signal");
        assert_eq!(cycle_frequency(&flat, dt), None);
        // A slow decline (a start-up transient): the maximum sits at the band's edge.
        let decline: Vec<f64> = (0..300_000).map(|i| 4000.0 - 0.01 * i as f64).collect();
        let e = frequency_estimate(&decline, dt);
        assert_eq!(e.frequency_hz, None, "{}", e.note);
        // Three periods of 1 Hz in 3 s: a peak, but too few periods.
        let short: Vec<f64> = (0..300_000)
            .map(|i| (2.0 * std::f64::consts::PI * i as f64 * dt).sin())
            .collect();
        let e = frequency_estimate(&short, dt);
        assert_eq!(e.frequency_hz, None);
        assert!(e.note.contains("periods"), "{}", e.note);
        // Uniform white noise, block-averaged to 1 ms: no peak stands out.
        let mut s = 7u64;
        let noise: Vec<f64> = (0..800_000)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect();
        let e = frequency_estimate(&noise, dt);
        assert_eq!(e.frequency_hz, None, "noise gave {:?}", e.frequency_hz);
    }
}
