//! What a record says about each line, whatever wave train produced it.
//!
//! Damage changes the system, not the sea (docs/identification.md). Per line i the
//! record gives the fairlead's displacement along the line, `dᵢ` (small rotations:
//! `δ = x + θ × r_f`, projected on the horizontal direction from the anchor to the
//! fairlead, so `dᵢ > 0` pulls the line taut), its vertical displacement `zᵢ` and
//! the tension `Tᵢ`. From them:
//!
//! - the quasi-static signature: mean `Tᵢ` at mean `dᵢ` and mean `zᵢ`;
//! - the dynamic signature, per frequency band: the gain `Σ|S_dT| / Σ S_dd` and phase
//!   `arg Σ S_dT` of tension per unit along-line motion, and the vertical gain
//!   `Σ|S_zT| / Σ S_zz` (Welch spectra, [`super::spectra`]); a line's dynamic
//!   stiffness scales with its EA, and a transfer function does not depend on the
//!   wave train that excited it;
//! - the sea that excited the system, for the model to normalise by: the heave
//!   standard deviation, and (extended set) per band the log variance of `dᵢ` and the
//!   coherence of `dᵢ` and `Tᵢ`.
//!
//! The bands: slow drift (0.004–0.03 Hz, the surge/sway natural periods of ≈ 100 s),
//! and the wave band split at 0.12 Hz (8.3 s) into its long- and short-period halves.

use serde::{Deserialize, Serialize};

pub use proto::identification::{FeatureConfig, Transfer};

use super::spectra::Welch;

/// Newtons per kilonewton (tensions enter the features in kN, of order 10³).
const N_PER_KN: f64 = 1e3;

/// Where a line is: its fairlead in the body frame and the horizontal unit vector
/// from its anchor towards its fairlead.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineGeometry {
    /// Fairlead [m], body frame.
    pub fairlead_m: [f64; 3],
    /// Horizontal unit vector from the anchor to the fairlead [-].
    pub outward: [f64; 2],
}

impl LineGeometry {
    /// A line's geometry from its spec (`None` when anchor and fairlead are on one
    /// vertical).
    pub fn from_spec(line: &proto::model::LineSpec) -> Option<Self> {
        let dx = line.fairlead_m[0] - line.anchor_m[0];
        let dy = line.fairlead_m[1] - line.anchor_m[1];
        let length = dx.hypot(dy);
        (length > 0.0 && length.is_finite()).then(|| Self {
            fairlead_m: line.fairlead_m,
            outward: [dx / length, dy / length],
        })
    }

    /// Every line's geometry of a floating system's model (`None` when a line's
    /// anchor lies vertically below its fairlead).
    pub fn of_model(spec: &proto::model::ModelSpec) -> Option<Vec<Self>> {
        spec.mooring.lines.iter().map(Self::from_spec).collect()
    }

    /// Along-line and vertical displacement of the fairlead for platform motion
    /// `(surge, sway, heave)` [m] and rotations `(roll, pitch, yaw)` [rad].
    fn displacement(&self, x: [f64; 3], theta: [f64; 3]) -> (f64, f64) {
        let [xf, yf, zf] = self.fairlead_m;
        let dx = x[0] + theta[1] * zf - theta[2] * yf;
        let dy = x[1] + theta[2] * xf - theta[0] * zf;
        let dz = x[2] + theta[0] * yf - theta[1] * xf;
        (dx * self.outward[0] + dy * self.outward[1], dz)
    }
}

/// Relative regularisation of a band's 2 × 2 motion spectral matrix: keeps `H`
/// finite where the sea moves d and z almost in proportion.
const MIMO_RIDGE: f64 = 1e-9;

/// The features of a record, as a [`FeatureConfig`] takes them.
pub trait RecordFeatures {
    /// The features of a record: `channels` in the trace layout (surge, sway, heave
    /// [m], roll, pitch, yaw [deg], tensions [N]) sampled at `dt_s`.
    ///
    /// # Errors
    /// Too few channels for the lines, or a record shorter than one segment after
    /// the skipped start.
    fn features(
        &self,
        channels: &[&[f32]],
        dt_s: f64,
        lines: &[LineGeometry],
    ) -> Result<Vec<f64>, FeatureError>;
}

impl RecordFeatures for FeatureConfig {
    fn features(
        &self,
        channels: &[&[f32]],
        dt_s: f64,
        lines: &[LineGeometry],
    ) -> Result<Vec<f64>, FeatureError> {
        if channels.len() < 6 + lines.len() {
            return Err(FeatureError::Channels {
                got: channels.len(),
                needed: 6 + lines.len(),
            });
        }
        let samples = channels.iter().map(|c| c.len()).min().unwrap_or(0);
        let skip = ((self.skip_s / dt_s).round() as usize).min(samples);
        let kept = samples - skip;
        if kept < self.segment {
            return Err(FeatureError::TooShort {
                seconds: kept as f64 * dt_s,
                needed: self.segment as f64 * dt_s,
            });
        }
        let at = |c: usize, k: usize| f64::from(channels[c][skip + k]);
        let welch = Welch::new(self.segment, dt_s);
        let bands: Vec<_> = self
            .bands_hz
            .iter()
            .map(|[lo, hi]| welch.band(*lo, *hi))
            .collect();
        let df = welch.frequency_hz(1);
        let mut out = Vec::with_capacity(self.names(lines.len()).len());
        for (i, line) in lines.iter().enumerate() {
            let mut d = Vec::with_capacity(kept);
            let mut z = Vec::with_capacity(kept);
            let mut t = Vec::with_capacity(kept);
            for k in 0..kept {
                let x = [at(0, k), at(1, k), at(2, k)];
                let theta = [at(3, k), at(4, k), at(5, k)].map(f64::to_radians);
                let (along, vertical) = line.displacement(x, theta);
                d.push(along);
                z.push(vertical);
                t.push(at(6 + i, k) / N_PER_KN);
            }
            if self.quasi_static {
                out.extend([mean(&t), mean(&d), mean(&z)]);
            }
            let (sd, sz, st) = (welch.segments(&d), welch.segments(&z), welch.segments(&t));
            let sdd = welch.cross(&sd, &sd);
            let sdt = welch.cross(&sd, &st);
            let sdz = welch.cross(&sd, &sz);
            let szz = welch.cross(&sz, &sz);
            let szt = welch.cross(&sz, &st);
            let stt = welch.cross(&st, &st);
            for band in &bands {
                let sum_re = |s: &[num_complex::Complex64]| {
                    s[band.clone()].iter().map(|v| v.re).sum::<f64>()
                };
                let sum_abs = |s: &[num_complex::Complex64]| {
                    s[band.clone()].iter().map(|v| v.norm()).sum::<f64>()
                };
                let sum = |s: &[num_complex::Complex64]| {
                    s[band.clone()].iter().sum::<num_complex::Complex64>()
                };
                let (dd, zz, tt) = (sum_re(&sdd), sum_re(&szz), sum_re(&stt));
                let coherence = match self.transfer {
                    Transfer::Siso => {
                        out.push(sum_abs(&sdt) / dd.max(f64::MIN_POSITIVE));
                        out.push(sum(&sdt).arg());
                        out.push(sum_abs(&szt) / zz.max(f64::MIN_POSITIVE));
                        sum(&sdt).norm_sqr() / (dd * tt).max(f64::MIN_POSITIVE)
                    }
                    Transfer::Mimo => {
                        let ridge = MIMO_RIDGE * (dd + zz);
                        let (a11, a22, a12) = (dd + ridge, zz + ridge, sum(&sdz));
                        let (b1, b2) = (sum(&sdt), sum(&szt));
                        let det = (a11 * a22 - a12.norm_sqr()).max(f64::MIN_POSITIVE);
                        let hd = (b1 * a22 - a12 * b2) / det;
                        let hz = (b2 * a11 - a12.conj() * b1) / det;
                        out.extend([hd.norm(), hd.arg(), hz.norm(), hz.arg()]);
                        (hd.conj() * b1 + hz.conj() * b2).re / tt.max(f64::MIN_POSITIVE)
                    }
                };
                if self.extended {
                    out.push((dd * df).max(f64::MIN_POSITIVE).log10());
                    out.push(coherence);
                }
            }
        }
        let heave: Vec<f64> = (0..kept).map(|k| at(2, k)).collect();
        let m = mean(&heave);
        out.push((heave.iter().map(|h| (h - m) * (h - m)).sum::<f64>() / kept as f64).sqrt());
        Ok(out)
    }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

/// Why a record gives no features.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeatureError {
    /// The trace lacks channels.
    #[error("the record has {got} channels, the identifier needs {needed}")]
    Channels {
        /// Channels present.
        got: usize,
        /// Channels needed.
        needed: usize,
    },
    /// Too short for one spectral segment.
    #[error(
        "the record has {seconds:.1} s after the skipped start, the identifier needs at least {needed:.1} s"
    )]
    TooShort {
        /// Usable seconds.
        seconds: f64,
        /// Seconds needed.
        needed: f64,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oc4_line_1() -> LineGeometry {
        LineGeometry::from_spec(&proto::model::LineSpec {
            anchor_m: [418.8, 725.383, -200.0],
            fairlead_m: [20.434, 35.393, -14.0],
            length_m: 835.5,
        })
        .unwrap()
    }

    #[test]
    fn a_surge_along_a_line_is_its_full_offset_and_a_yaw_moves_it_sideways() {
        let line = oc4_line_1();
        // Line 1 points at 60° (to the 4 decimals of the OC4 coordinates): a surge of
        // 1 m moves its fairlead cos 60° = 0.5 m towards the anchor (d = −0.5: slack).
        let (d, z) = line.displacement([1.0, 0.0, 0.0], [0.0; 3]);
        assert!((d + 0.5).abs() < 1e-6 && z.abs() < 1e-12, "{d} {z}");
        // A yaw about the centre moves a fairlead on a radial line perpendicular to
        // it: no along-line component (of the 0.41 m it moves, 4e-6 of it along the
        // line: the coordinates' rounding).
        let (d, _) = line.displacement([0.0; 3], [0.0, 0.0, 0.01]);
        assert!(d.abs() < 1e-5, "{d}");
        // A bow-down pitch swings a fairlead 14 m below the origin aft (−x), away
        // from line 1's anchor ahead: taut by 0.14 m × cos 60°.
        let (d, z) = line.displacement([0.0; 3], [0.0, 0.01, 0.0]);
        assert!((d - 0.07).abs() < 1e-7, "{d}");
        assert!((z + 0.01 * 20.434).abs() < 1e-9, "{z}");
    }

    #[test]
    fn a_linear_tension_response_is_read_back_as_its_gain() {
        // Surge drives line 2 (anchor straight astern, outward direction +x)
        // directly: d₂ = surge. A tension T₂ = T₀ + k d₂ with k = 80 kN/m gives gain 80 in every band with power, phase
        // 0, and the mean tension T₀ at mean offset 0.
        let dt = 0.05;
        let n = 18_001;
        let mut rng = 1u64;
        let mut noise = || {
            rng = rng
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((rng >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let surge: Vec<f32> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                (0.5 * (2.0 * std::f64::consts::PI * 0.01 * t).sin()
                    + 0.3 * (2.0 * std::f64::consts::PI * 0.09 * t).sin()
                    + 0.2 * (2.0 * std::f64::consts::PI * 0.15 * t).sin()
                    + 0.01 * noise()) as f32
            })
            .collect();
        let zero = vec![0.0f32; n];
        let heave: Vec<f32> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                (0.4 * (2.0 * std::f64::consts::PI * 0.012 * t + 1.0).sin()
                    + 0.5 * (2.0 * std::f64::consts::PI * 0.085 * t + 2.0).sin()
                    + 0.3 * (2.0 * std::f64::consts::PI * 0.16 * t + 0.5).sin()
                    + 0.01 * noise()) as f32
            })
            .collect();
        let t2: Vec<f32> = surge
            .iter()
            .zip(&heave)
            .map(|(s, h)| (1.1e6 + 80e3 * f64::from(*s) + 30e3 * f64::from(*h)) as f32)
            .collect();
        let line2 = LineGeometry::from_spec(&proto::model::LineSpec {
            anchor_m: [-837.6, 0.0, -200.0],
            fairlead_m: [-40.868, 0.0, -14.0],
            length_m: 835.5,
        })
        .unwrap();
        let config = FeatureConfig::default();
        let channels: Vec<&[f32]> = vec![&surge, &zero, &heave, &zero, &zero, &zero, &t2];
        let f = config.features(&channels, dt, &[line2]).unwrap();
        assert_eq!(f.len(), config.names(1).len());
        // The record holds a non-integer number of periods of the slow components, so
        // its mean offsets are not zero; the mean tension sits on the plane through
        // them.
        assert!(
            (f[0] - (1100.0 + 80.0 * f[1] + 30.0 * f[2])).abs() < 0.01,
            "mean tension {} at {}, {}",
            f[0],
            f[1],
            f[2]
        );
        for b in 0..3 {
            let [hd, phase_d, hz, phase_z, _, coherence] =
                std::array::from_fn(|k| f[3 + 6 * b + k]);
            // Both transfer functions come back although d and z move together in
            // every band; f32 storage of a 1.1 MN tension quantises it to 0.06 N, far
            // below the response (tens of kN).
            assert!((hd - 80.0).abs() < 0.05, "band {b}: |H_d| {hd}");
            assert!((hz - 30.0).abs() < 0.05, "band {b}: |H_z| {hz}");
            assert!(
                phase_d.abs() < 1e-3 && phase_z.abs() < 1e-3,
                "band {b}: phases {phase_d} {phase_z}"
            );
            assert!(coherence > 0.999, "band {b}: coherence {coherence}");
        }
        // One input at a time, the along-line gain picks up part of the vertical
        // response wherever the two motions are correlated within the band.
        let siso = FeatureConfig {
            transfer: Transfer::Siso,
            ..FeatureConfig::default()
        };
        let g = siso.features(&channels, dt, &[line2]).unwrap();
        assert_eq!(g.len(), siso.names(1).len());
    }

    #[test]
    fn a_record_shorter_than_a_segment_is_refused() {
        let config = FeatureConfig::default();
        let short = vec![0.0f32; 3000];
        let channels: Vec<&[f32]> = vec![&short; 9];
        let err = config
            .features(&channels, 0.05, &[oc4_line_1()])
            .unwrap_err();
        assert!(matches!(err, FeatureError::TooShort { .. }), "{err}");
    }
}
