//! The steering spectrum of the paper's FFT analysis: the one-sided amplitude spectrum of a
//! uniformly sampled signal, mean removed, no window: `A_k = 2 |X_k| / N` for 0 < k < N/2,
//! `|X_0| / N` and (N even) `|X_{N/2}| / N` at the ends, `X = FFT(x - mean(x))` (rustfft),
//! at frequencies `k / (N dt)`. Checked against numpy.fft.rfft in CI. RMSE between spectra
//! compares conditions with the expert's.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Hz.
    pub frequency: Vec<f64>,
    pub amplitude: Vec<f64>,
}

/// The amplitude spectrum of `x` sampled every `dt` seconds; empty for an empty signal.
pub fn amplitude_spectrum(x: &[f64], dt: f64) -> Spectrum {
    let n = x.len();
    if n == 0 {
        return Spectrum {
            frequency: Vec::new(),
            amplitude: Vec::new(),
        };
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = x.iter().map(|v| Complex::new(v - mean, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let half = n / 2;
    let amplitude = (0..=half)
        .map(|k| {
            let a = buf[k].norm() / n as f64;
            if k == 0 || (n.is_multiple_of(2) && k == half) {
                a
            } else {
                2.0 * a
            }
        })
        .collect();
    let frequency = (0..=half).map(|k| k as f64 / (n as f64 * dt)).collect();
    Spectrum {
        frequency,
        amplitude,
    }
}

/// Root-mean-square difference of two spectra over their common bins.
pub fn rmse(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len().min(b.len());
    (n > 0).then(|| {
        (a.iter()
            .zip(b)
            .take(n)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_shows_its_amplitude_at_its_frequency() {
        // 2 Hz, amplitude 0.3, sampled at 20 Hz for 10 s, plus an offset the mean removes.
        let dt = 0.05;
        let x: Vec<f64> = (0..200)
            .map(|i| 0.5 + 0.3 * (std::f64::consts::TAU * 2.0 * i as f64 * dt).sin())
            .collect();
        let s = amplitude_spectrum(&x, dt);
        assert_eq!(s.frequency.len(), 101);
        let k = s
            .amplitude
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap()
            .0;
        assert!((s.frequency[k] - 2.0).abs() < 1e-12);
        assert!((s.amplitude[k] - 0.3).abs() < 1e-9, "{}", s.amplitude[k]);
        assert!(s.amplitude[0].abs() < 1e-12, "mean removed");
        assert_eq!(rmse(&s.amplitude, &s.amplitude), Some(0.0));
        assert!(amplitude_spectrum(&[], dt).amplitude.is_empty());
    }
}
