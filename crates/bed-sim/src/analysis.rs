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

/// The power spectrum of a signal sampled every `dt` (s): a Hann-windowed periodogram
/// of the mean-removed signal, block-averaged to a sampling interval of at most 1 ms
/// first (the fluid step is far finer than any bubble frequency), zero-padded eightfold.
/// Returns the bin width `df` (Hz) and the power of bins `0..nfft/2` (arbitrary units);
/// `None` for fewer than 8 blocks.
#[must_use]
pub fn spectrum(x: &[f64], dt: f64) -> Option<(f64, Vec<f64>)> {
    let block = ((1e-3 / dt).floor() as usize).max(1);
    let y: Vec<f64> = x
        .chunks_exact(block)
        .map(|c| c.iter().sum::<f64>() / block as f64)
        .collect();
    let h = dt * block as f64;
    let n = y.len();
    if n < 8 {
        return None;
    }
    let (m, _) = mean_std(&y);
    let nfft = (8 * n).next_power_of_two();
    let mut buf: Vec<Complex<f64>> = (0..nfft)
        .map(|k| {
            if k < n {
                let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64).cos();
                Complex::new(w * (y[k] - m), 0.0)
            } else {
                Complex::new(0.0, 0.0)
            }
        })
        .collect();
    FftPlanner::new().plan_fft_forward(nfft).process(&mut buf);
    let power = buf[..nfft / 2].iter().map(|c| c.norm_sqr()).collect();
    Some((1.0 / (nfft as f64 * h), power))
}

/// The dominant frequency (Hz) of a signal sampled every `dt` (s), between `f_min` and
/// `f_max`: the peak of [`spectrum`] in the band, with parabolic interpolation of the
/// peak bin. `None` if the band holds no bin.
#[must_use]
pub fn dominant_frequency(x: &[f64], dt: f64, f_min: f64, f_max: f64) -> Option<f64> {
    let (df, power) = spectrum(x, dt)?;
    let lo = ((f_min / df).ceil() as usize).max(1);
    let hi = ((f_max / df).floor() as usize).min(power.len() - 2);
    if lo >= hi {
        return None;
    }
    let k = (lo..=hi).max_by(|&a, &b| power[a].total_cmp(&power[b]))?;
    let (a, b, c) = (power[k - 1], power[k], power[k + 1]);
    let den = a - 2.0 * b + c;
    let shift = if den != 0.0 { 0.5 * (a - c) / den } else { 0.0 };
    Some((k as f64 + shift.clamp(-0.5, 0.5)) * df)
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let f = dominant_frequency(&x, dt, 0.5, 20.0).unwrap();
        assert!((f - 2.45).abs() < 0.02, "{f}");
        // Mean: 2500 plus the drift's own mean over 8 s, 100 (1 - cos 4.8)/4.8 = 19.0.
        // Std: the sine's 300/sqrt(2) = 212 with the drift and noise added in quadrature.
        let (m, sd) = mean_std(&x);
        assert!(
            (m - 2519.0).abs() < 6.0 && (sd - 212.1).abs() < 20.0,
            "{m} {sd}"
        );
    }
}
