//! Welch's averaged periodogram for auto- and cross-spectra of equal-length records.
//!
//! A record is cut into segments of `segment` samples overlapping by half, each segment
//! has its mean removed and a Hann window applied, and the one-sided spectra of all
//! segments are averaged (Welch 1967, doi:10.1109/TAU.1967.1161901). The cross-spectrum
//! of x and y is `S_xy(f) = E[conj(X(f)) Y(f)]` scaled to a one-sided density, so that
//! `S_xx` integrates over frequency to the variance of x (Parseval) and a linear
//! system `y = H x` gives `S_xy = H S_xx`.

use std::sync::Arc;

use num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

/// Welch estimator for one segment length and sampling step.
pub struct Welch {
    segment: usize,
    dt_s: f64,
    window: Vec<f64>,
    /// `2 / (fs · Σ w²)`: the one-sided density scale of one segment.
    scale: f64,
    fft: Arc<dyn Fft<f64>>,
}

/// Every segment's spectrum of one signal: `[segment][bin]`, bins 0..=segment/2.
pub struct SegmentSpectra(Vec<Vec<Complex64>>);

impl Welch {
    /// An estimator with `segment` samples per segment (≥ 4) at step `dt_s`.
    pub fn new(segment: usize, dt_s: f64) -> Self {
        let segment = segment.max(4);
        let window: Vec<f64> = (0..segment)
            .map(|k| {
                let phase = 2.0 * std::f64::consts::PI * k as f64 / segment as f64;
                0.5 * (1.0 - phase.cos())
            })
            .collect();
        let power: f64 = window.iter().map(|w| w * w).sum();
        let scale = 2.0 * dt_s / power;
        let fft = FftPlanner::new().plan_fft_forward(segment);
        Self {
            segment,
            dt_s,
            window,
            scale,
            fft,
        }
    }

    /// Frequency of bin `k` [Hz].
    pub fn frequency_hz(&self, k: usize) -> f64 {
        k as f64 / (self.segment as f64 * self.dt_s)
    }

    /// Number of one-sided bins.
    pub fn bins(&self) -> usize {
        self.segment / 2 + 1
    }

    /// The bins whose frequency lies in `[low_hz, high_hz)`.
    pub fn band(&self, low_hz: f64, high_hz: f64) -> std::ops::Range<usize> {
        let df = 1.0 / (self.segment as f64 * self.dt_s);
        let first = (low_hz / df).ceil().max(1.0) as usize;
        let last = ((high_hz / df).ceil() as usize).min(self.bins());
        first..last.max(first)
    }

    /// The segments' spectra of `x` (half-overlapping; a record shorter than one
    /// segment gives none).
    pub fn segments(&self, x: &[f64]) -> SegmentSpectra {
        let step = self.segment / 2;
        let mut out = Vec::new();
        let mut start = 0;
        while start + self.segment <= x.len() {
            let seg = &x[start..start + self.segment];
            let mean = seg.iter().sum::<f64>() / self.segment as f64;
            let mut buf: Vec<Complex64> = seg
                .iter()
                .zip(&self.window)
                .map(|(v, w)| Complex64::new((v - mean) * w, 0.0))
                .collect();
            self.fft.process(&mut buf);
            buf.truncate(self.bins());
            out.push(buf);
            start += step;
        }
        SegmentSpectra(out)
    }

    /// The averaged one-sided cross-spectral density `S_xy` [unit_x·unit_y/Hz] of two
    /// signals' segment spectra (empty when there are no segments).
    pub fn cross(&self, x: &SegmentSpectra, y: &SegmentSpectra) -> Vec<Complex64> {
        let segments = x.0.len().min(y.0.len());
        let mut s = vec![Complex64::new(0.0, 0.0); if segments == 0 { 0 } else { self.bins() }];
        for (a, b) in x.0.iter().zip(&y.0) {
            for ((acc, xa), yb) in s.iter_mut().zip(a).zip(b) {
                *acc += xa.conj() * yb;
            }
        }
        let norm = self.scale / segments.max(1) as f64;
        for (k, v) in s.iter_mut().enumerate() {
            // The zero and Nyquist bins are not doubled in a one-sided density.
            let edge = if k == 0 || (self.segment % 2 == 0 && k == self.segment / 2) {
                0.5
            } else {
                1.0
            };
            *v *= norm * edge;
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(n: usize, dt: f64, f: f64, amplitude: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|k| amplitude * (2.0 * std::f64::consts::PI * f * k as f64 * dt + phase).sin())
            .collect()
    }

    #[test]
    fn the_auto_spectrum_integrates_to_the_variance() {
        // Parseval: Σ S_xx Δf = var(x); a sine of amplitude a has variance a²/2. The
        // Hann window spreads it over neighbouring bins but keeps the power (to the
        // 1/segment-count edge loss of overlapping windows, well under 1 %).
        let dt = 0.05;
        let welch = Welch::new(2048, dt);
        let x = sine(18_000, dt, 0.1, 2.0, 0.3);
        let s = welch.cross(&welch.segments(&x), &welch.segments(&x));
        let df = welch.frequency_hz(1);
        let power: f64 = s.iter().map(|v| v.re * df).sum();
        assert!((power - 2.0).abs() < 0.02, "{power}");
        assert!(s.iter().all(|v| v.im.abs() < 1e-9 * (1.0 + v.re.abs())));
    }

    #[test]
    fn the_cross_spectrum_of_a_gain_and_delay_returns_them() {
        // y = 3 x delayed by a quarter period at 0.1 Hz: S_xy / S_xx = 3 e^{-iπ/2} at
        // the peak bin.
        let dt = 0.05;
        let welch = Welch::new(2048, dt);
        let f = 0.1;
        let x = sine(18_000, dt, f, 1.0, 0.0);
        let y = sine(18_000, dt, f, 3.0, -std::f64::consts::FRAC_PI_2);
        let (sx, sy) = (welch.segments(&x), welch.segments(&y));
        let sxx = welch.cross(&sx, &sx);
        let sxy = welch.cross(&sx, &sy);
        let band = welch.band(0.07, 0.12);
        let peak = band
            .clone()
            .max_by(|&a, &b| sxx[a].re.total_cmp(&sxx[b].re))
            .unwrap();
        let h = sxy[peak] / sxx[peak].re;
        // The negative-frequency image leaks through the Hann side lobes (≈ 1e-5 ten
        // bins away) with the opposite phase: the ratio is exact to that leakage.
        assert!((h.norm() - 3.0).abs() < 1e-3, "{h}");
        assert!((h.arg() + std::f64::consts::FRAC_PI_2).abs() < 1e-3, "{h}");
    }

    #[test]
    fn a_band_holds_the_bins_between_its_edges() {
        let welch = Welch::new(2048, 0.05);
        let band = welch.band(0.07, 0.12);
        assert!(welch.frequency_hz(band.start) >= 0.07);
        assert!(welch.frequency_hz(band.start - 1) < 0.07);
        assert!(welch.frequency_hz(band.end - 1) < 0.12);
        assert!(welch.frequency_hz(band.end) >= 0.12);
    }
}
