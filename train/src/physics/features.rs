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

pub use proto::identification::{Baseline, FeatureConfig, Transfer};

use super::spectra::Welch;

/// Newtons per kilonewton (tensions enter the features in kN, of order 10³).
const N_PER_KN: f64 = 1e3;

/// Where a line is: its fairlead in the body frame and the horizontal unit vector
/// from its anchor towards its fairlead; with the model's line data, the intact
/// line's quasi-static catenary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineGeometry {
    /// Fairlead [m], body frame.
    pub fairlead_m: [f64; 3],
    /// Horizontal unit vector from the anchor to the fairlead [-].
    pub outward: [f64; 2],
    /// The intact line as a quasi-static catenary (identifier files written before
    /// it have none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub catenary: Option<IntactCatenary>,
}

/// An intact line as a quasi-static elastic catenary (`sim::mooring::catenary`):
/// what its fairlead tension is with the fairlead at a given place.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IntactCatenary {
    /// Anchor [m], earth frame.
    pub anchor_m: [f64; 3],
    /// Unstretched length [m].
    pub length_m: f64,
    /// Weight in water per length [N/m].
    pub weight_n_m: f64,
    /// Intact axial stiffness EA [N].
    pub ea_n: f64,
    /// Seabed friction coefficient [-].
    pub seabed_friction: f64,
}

impl IntactCatenary {
    /// Fairlead tension [N] with the fairlead at `fairlead` (earth frame) [m], or
    /// `None` where the catenary has no solution (a fairlead beyond the line's
    /// reach).
    pub fn tension_n(&self, fairlead: [f64; 3]) -> Option<f64> {
        sim::mooring::CatenaryProblem {
            horizontal_span_m: (fairlead[0] - self.anchor_m[0])
                .hypot(fairlead[1] - self.anchor_m[1]),
            vertical_span_m: fairlead[2] - self.anchor_m[2],
            length_m: self.length_m,
            weight_n_m: self.weight_n_m,
            ea_n: self.ea_n,
            seabed_friction: self.seabed_friction,
        }
        .solve()
        .ok()
        .map(|s| s.fairlead_tension_n())
    }
}

impl LineGeometry {
    /// A line's geometry from its spec (`None` when anchor and fairlead are on one
    /// vertical), without its catenary.
    pub fn from_spec(line: &proto::model::LineSpec) -> Option<Self> {
        let dx = line.fairlead_m[0] - line.anchor_m[0];
        let dy = line.fairlead_m[1] - line.anchor_m[1];
        let length = dx.hypot(dy);
        (length > 0.0 && length.is_finite()).then(|| Self {
            fairlead_m: line.fairlead_m,
            outward: [dx / length, dy / length],
            catenary: None,
        })
    }

    /// Every line's geometry of a floating system's model, with the intact lines'
    /// catenaries (`None` when a line's anchor lies vertically below its fairlead).
    pub fn of_model(spec: &proto::model::ModelSpec) -> Option<Vec<Self>> {
        let props = &spec.mooring.line_type;
        spec.mooring
            .lines
            .iter()
            .map(|line| {
                Self::from_spec(line).map(|g| Self {
                    catenary: Some(IntactCatenary {
                        anchor_m: line.anchor_m,
                        length_m: line.length_m,
                        weight_n_m: props.submerged_weight_n_m(&spec.environment),
                        ea_n: props.ea_n,
                        seabed_friction: props.seabed_friction,
                    }),
                    ..g
                })
            })
            .collect()
    }

    /// The fairlead's displacement `(dx, dy, dz)` [m] for platform motion `x` [m] and
    /// small rotations `theta` [rad] (`δ = x + θ × r_f`).
    fn offset(&self, x: [f64; 3], theta: [f64; 3]) -> [f64; 3] {
        let [xf, yf, zf] = self.fairlead_m;
        [
            x[0] + theta[1] * zf - theta[2] * yf,
            x[1] + theta[2] * xf - theta[0] * zf,
            x[2] + theta[0] * yf - theta[1] * xf,
        ]
    }

    /// Along-line and vertical displacement of the fairlead for platform motion
    /// `(surge, sway, heave)` [m] and rotations `(roll, pitch, yaw)` [rad].
    fn displacement(&self, x: [f64; 3], theta: [f64; 3]) -> (f64, f64) {
        let [dx, dy, dz] = self.offset(x, theta);
        (dx * self.outward[0] + dy * self.outward[1], dz)
    }

    /// The line's catenary signature over a record: per block of `block` samples
    /// the mean measured tension (`tension_kn`) against the intact catenary's at the
    /// block's mean fairlead position (`offsets`, the fairlead's displacement per
    /// sample). Gives the mean deficit below the intact catenary [kN] and the
    /// stiffness loss `ln(EA/EA')` of the catenary of stiffness `EA'` that best fits
    /// the blocks' tensions (least squares, Gauss–Newton on `ln EA'`): the
    /// regression target's own scale, with the catenary's dependence on the offset
    /// taken out by physics. `None` without a catenary or a block it solves.
    fn catenary_signature(
        &self,
        offsets: &[[f64; 3]],
        tension_kn: &[f64],
        block: usize,
    ) -> Option<(f64, f64)> {
        let catenary = self.catenary?;
        let blocks: Vec<([f64; 3], f64)> = offsets
            .chunks(block)
            .zip(tension_kn.chunks(block))
            .map(|(o, t)| {
                let n = o.len() as f64;
                let position: [f64; 3] = std::array::from_fn(|k| {
                    self.fairlead_m[k] + o.iter().map(|v| v[k]).sum::<f64>() / n
                });
                (position, t.iter().sum::<f64>() / n)
            })
            .collect();
        let at = |ln_ratio: f64, position: [f64; 3]| {
            IntactCatenary {
                ea_n: catenary.ea_n * ln_ratio.exp(),
                ..catenary
            }
            .tension_n(position)
            .map(|t| t / N_PER_KN)
        };
        let intact: Vec<Option<f64>> = blocks.iter().map(|(p, _)| at(0.0, *p)).collect();
        let solved: Vec<(f64, f64)> = intact
            .iter()
            .zip(&blocks)
            .filter_map(|(c, (_, t))| c.map(|c| (*t, c)))
            .collect();
        if solved.is_empty() {
            return None;
        }
        let deficit = solved.iter().map(|(t, c)| t - c).sum::<f64>() / solved.len() as f64;
        // ln(EA'/EA) by Gauss–Newton, the slope by a forward difference.
        let mut u = 0.0f64;
        for _ in 0..EA_FIT_ITERATIONS {
            let (mut jr, mut jj) = (0.0, 0.0);
            for (p, t) in &blocks {
                let (Some(c0), Some(c1)) = (at(u, *p), at(u + EA_FIT_STEP, *p)) else {
                    continue;
                };
                let j = (c1 - c0) / EA_FIT_STEP;
                jr += j * (t - c0);
                jj += j * j;
            }
            if jj <= 0.0 {
                break;
            }
            let step = (jr / jj).clamp(-EA_FIT_MAX_STEP, EA_FIT_MAX_STEP);
            u = (u + step).clamp(EA_FIT_LN_MIN, EA_FIT_LN_MAX);
            if step.abs() < EA_FIT_TOLERANCE {
                break;
            }
        }
        Some((deficit, -u))
    }
}

/// Catenary features per line: the deficit and the fitted stiffness loss.
const CATENARY_FEATURES: usize = 2;
/// Gauss–Newton iterations of the catenary stiffness fit.
const EA_FIT_ITERATIONS: usize = 12;
/// Forward-difference step of the fit on `ln EA'` [-].
const EA_FIT_STEP: f64 = 1e-3;
/// Largest step of one iteration on `ln EA'` [-] (a factor of e^0.5).
const EA_FIT_MAX_STEP: f64 = 0.5;
/// Range of the fitted `ln(EA'/EA)` [-]: from a line with 2 % of its stiffness left
/// to one three times stiffer.
const EA_FIT_LN_MIN: f64 = -3.912;
/// See [`EA_FIT_LN_MIN`].
const EA_FIT_LN_MAX: f64 = 1.0986;
/// Step below which the fit has converged [-].
const EA_FIT_TOLERANCE: f64 = 1e-5;

/// Block over which the fairlead position is averaged before the catenary is solved
/// for it [s]: longer than the wave periods, short against the slow drift's
/// (≈ 100 s), so that the blocks follow the line along its quasi-static curve.
const CATENARY_BLOCK_S: f64 = 10.0;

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
    ) -> Result<Vec<f64>, FeatureError> {
        self.features_against(channels, dt_s, lines, None)
    }

    /// The features of a record of a platform with `baseline`: each line's tension
    /// less its load cell's estimated constant offset before any feature is taken.
    ///
    /// # Errors
    /// As [`Self::features`].
    fn features_against(
        &self,
        channels: &[&[f32]],
        dt_s: f64,
        lines: &[LineGeometry],
        baseline: Option<&Baseline>,
    ) -> Result<Vec<f64>, FeatureError>;
}

/// Quasi-static features per line: mean tension, along-line and vertical offset.
const QUASI_STATIC: usize = 3;

impl RecordFeatures for FeatureConfig {
    fn features_against(
        &self,
        channels: &[&[f32]],
        dt_s: f64,
        lines: &[LineGeometry],
        baseline: Option<&Baseline>,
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
        let nyquist_hz = 0.5 / dt_s;
        if let Some(&[low_hz, high_hz]) = self.bands_hz.iter().find(|[_, hi]| *hi > nyquist_hz) {
            return Err(FeatureError::AboveNyquist {
                low_hz,
                high_hz,
                dt_s,
                nyquist_hz,
            });
        }
        let at = |c: usize, k: usize| f64::from(channels[c][skip + k]);
        let catenary = self.quasi_static && self.catenary;
        let offset_kn: Vec<f64> = (0..lines.len())
            .map(|i| {
                baseline
                    .and_then(|b| b.tension_offset_kn.get(i))
                    .copied()
                    .unwrap_or(0.0)
            })
            .collect();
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
            let mut offsets = Vec::with_capacity(if catenary { kept } else { 0 });
            for k in 0..kept {
                let x = [at(0, k), at(1, k), at(2, k)];
                let theta = [at(3, k), at(4, k), at(5, k)].map(f64::to_radians);
                let (along, vertical) = line.displacement(x, theta);
                d.push(along);
                z.push(vertical);
                t.push(at(6 + i, k) / N_PER_KN - offset_kn[i]);
                if catenary {
                    offsets.push(line.offset(x, theta));
                }
            }
            if self.quasi_static {
                out.extend([mean(&t), mean(&d), mean(&z)]);
            }
            if catenary {
                let block = ((CATENARY_BLOCK_S / dt_s).round() as usize).max(1);
                let (deficit, loss) = line
                    .catenary_signature(&offsets, &t, block)
                    .ok_or(FeatureError::NoCatenary { line: i + 1 })?;
                out.extend([deficit, loss]);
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

/// Features per line of [`RecordFeatures::features`]: the quasi-static signature
/// (mean tension and offsets, and the catenary deficit), then per band the transfer
/// and (extended) the sea descriptors.
trait LineBlock {
    fn quasi_static_len(&self) -> usize;
    fn line_block(&self) -> usize;
}

impl LineBlock for FeatureConfig {
    fn quasi_static_len(&self) -> usize {
        match (self.quasi_static, self.catenary) {
            (false, _) => 0,
            (true, false) => QUASI_STATIC,
            (true, true) => QUASI_STATIC + CATENARY_FEATURES,
        }
    }

    fn line_block(&self) -> usize {
        let per_band = match self.transfer {
            Transfer::Siso => 3,
            Transfer::Mimo => 4,
        } + if self.extended { 2 } else { 0 };
        self.quasi_static_len() + per_band * self.bands_hz.len()
    }
}

/// Where line `line`'s (0-based) catenary tension deficit sits in the features
/// `config` takes (`None` without the catenary features).
pub fn catenary_deficit_index(config: &FeatureConfig, line: usize) -> Option<usize> {
    (config.quasi_static && config.catenary).then(|| line * config.line_block() + QUASI_STATIC)
}

/// Where line `line`'s (0-based) catenary stiffness loss sits in the features
/// `config` takes (`None` without the catenary features).
pub fn stiffness_loss_index(config: &FeatureConfig, line: usize) -> Option<usize> {
    (config.quasi_static && config.catenary).then(|| line * config.line_block() + QUASI_STATIC + 1)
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
    /// A feature band reaches above the record's Nyquist frequency: the record is
    /// sampled too coarsely to hold it.
    #[error(
        "the record's step of {dt_s} s resolves frequencies up to {nyquist_hz:.4} Hz; the identifier reads a band of {low_hz}–{high_hz} Hz: it needs a step of at most {:.4} s",
        0.5 / high_hz
    )]
    AboveNyquist {
        /// The band's lower edge [Hz].
        low_hz: f64,
        /// The band's upper edge [Hz].
        high_hz: f64,
        /// The record's step [s].
        dt_s: f64,
        /// Its Nyquist frequency [Hz].
        nyquist_hz: f64,
    },
    /// The identifier references its features to commissioning and got no
    /// baseline (or a baseline was asked of no records, or of features without the
    /// quasi-static signature).
    #[error(
        "this identifier compares each record with the platform's commissioning records (intact lines, the same instruments): give at least one"
    )]
    NoCommissioning,
    /// The features include the catenary deficit and the line has no catenary (an
    /// identifier's geometry from a spec without line data), or the catenary solves
    /// for none of the record's positions.
    #[error("line {line}: no intact catenary for the fairlead's positions in this record")]
    NoCatenary {
        /// Which line (1-based).
        line: usize,
    },
    /// A baseline of other lines, or of no records.
    #[error(
        "the baseline has {lines} lines from {records} records; the identifier needs {needed} lines from at least one"
    )]
    Baseline {
        /// Lines in the baseline.
        lines: usize,
        /// Records it averages.
        records: usize,
        /// Lines the identifier has.
        needed: usize,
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
        // A linear spring has no catenary.
        let config = FeatureConfig {
            catenary: false,
            ..FeatureConfig::default()
        };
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
            ..config.clone()
        };
        let g = siso.features(&channels, dt, &[line2]).unwrap();
        assert_eq!(g.len(), siso.names(1).len());
    }

    /// OC4 line 2 (anchor straight astern) with its catenary.
    fn oc4_line_2_with_catenary() -> LineGeometry {
        use sim::model::ModelFile as _;
        let spec = proto::model::ModelSpec::oc4();
        LineGeometry::of_model(&spec).unwrap()[1]
    }

    /// A record of line 2 whose platform surges slowly about `mean_m` (d₂ = surge) and
    /// whose tension is `tension(position)` at each sample.
    fn quasi_static_record(
        line: &LineGeometry,
        mean_m: f64,
        tension: impl Fn([f64; 3]) -> f64,
    ) -> Vec<Vec<f32>> {
        let dt = 0.05;
        let n = 18_001;
        let surge: Vec<f32> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                (mean_m
                    + 1.5 * (std::f64::consts::TAU * 0.009 * t).sin()
                    + 0.3 * (std::f64::consts::TAU * 0.1 * t).sin()) as f32
            })
            .collect();
        let t2: Vec<f32> = surge
            .iter()
            .map(|s| {
                let f = line.fairlead_m;
                tension([f[0] + f64::from(*s), f[1], f[2]]) as f32
            })
            .collect();
        let zero = vec![0.0f32; n];
        vec![
            surge,
            zero.clone(),
            zero.clone(),
            zero.clone(),
            zero.clone(),
            zero.clone(),
            t2,
        ]
    }

    #[test]
    fn the_catenary_signature_reads_an_intact_line_as_intact_and_a_weak_one_by_its_stiffness() {
        let line = oc4_line_2_with_catenary();
        let catenary = line.catenary.unwrap();
        let config = FeatureConfig::default();
        let features = |r: &[Vec<f32>]| {
            let channels: Vec<&[f32]> = r.iter().map(Vec::as_slice).collect();
            config.features(&channels, 0.05, &[line]).unwrap()
        };
        let (deficit, loss) = (QUASI_STATIC, QUASI_STATIC + 1);
        // A line whose tension is the intact catenary's at every position: no deficit
        // and no stiffness loss, to the 10 s blocks' averaging of a curve (the
        // tension's mean over a block exceeds the tension at the mean position by
        // ½ T'' σ²: the stiffness grows by ≈ 5 kN/m per metre of offset, and the
        // 0.3 m wave-frequency motion has σ² = 0.045 m², so ≈ 0.11 kN) and the f32
        // storage of 1 MN (0.06 N).
        let intact = features(&quasi_static_record(&line, 0.0, |p| {
            catenary.tension_n(p).unwrap()
        }));
        assert!(
            intact[deficit].abs() < 0.2,
            "deficit {} kN",
            intact[deficit]
        );
        // At this position the tension moves ≈ 43 kN per unit of ln EA: the 0.11 kN
        // reads as a stiffness 0.003 higher.
        assert!(intact[loss].abs() < 5e-3, "loss {}", intact[loss]);
        // Half the stiffness (r = 0.5): ln 2, whatever the mean offset.
        for mean_m in [-3.0, 0.0, 4.0] {
            let weak = IntactCatenary {
                ea_n: 0.5 * catenary.ea_n,
                ..catenary
            };
            let f = features(&quasi_static_record(&line, mean_m, |p| {
                weak.tension_n(p).unwrap()
            }));
            assert!(
                (f[loss] - std::f64::consts::LN_2).abs() < 5e-3,
                "offset {mean_m} m: loss {} for ln 2",
                f[loss]
            );
            // Weaker at the same position: below the intact catenary.
            assert!(
                f[deficit] < -1.0,
                "offset {mean_m} m: deficit {} kN",
                f[deficit]
            );
        }
    }

    #[test]
    fn a_load_cells_offset_taken_off_by_the_baseline_leaves_the_features_as_without_it() {
        let line = oc4_line_2_with_catenary();
        let catenary = line.catenary.unwrap();
        let config = FeatureConfig::default();
        let offset_n = 15e3;
        let exact = quasi_static_record(&line, 1.0, |p| catenary.tension_n(p).unwrap());
        let biased = quasi_static_record(&line, 1.0, |p| catenary.tension_n(p).unwrap() + offset_n);
        fn view(r: &[Vec<f32>]) -> Vec<&[f32]> {
            r.iter().map(Vec::as_slice).collect()
        }
        let plain = config.features(&view(&exact), 0.05, &[line]).unwrap();
        let baseline = Baseline {
            records: 1,
            tension_offset_kn: vec![offset_n / N_PER_KN],
        };
        let corrected = config
            .features_against(&view(&biased), 0.05, &[line], Some(&baseline))
            .unwrap();
        assert_eq!(plain.len(), corrected.len());
        for (k, (a, b)) in plain.iter().zip(&corrected).enumerate() {
            // f32 storage of ~1 MN: 0.06 N per sample, far below a kN and a 1e-4 gain.
            assert!(
                (a - b).abs() < 1e-3 * a.abs().max(1.0),
                "feature {k}: {a} vs {b}"
            );
        }
        // Uncorrected, the offset reads as a stiffer line.
        let uncorrected = config.features(&view(&biased), 0.05, &[line]).unwrap();
        assert!(
            uncorrected[QUASI_STATIC + 1] < -0.01,
            "{}",
            uncorrected[QUASI_STATIC + 1]
        );
    }

    #[test]
    fn a_record_too_coarse_for_a_band_is_refused_not_sliced() {
        // 4 s steps: Nyquist 0.125 Hz, below the default upper band (0.12–0.2 Hz).
        // Before this check the band's first bin lay past the spectrum and slicing
        // it panicked.
        let config = FeatureConfig::default();
        let samples = 3 * config.segment;
        let record: Vec<Vec<f32>> = (0..9)
            .map(|c| {
                (0..samples)
                    .map(|k| (c as f32) + (k as f32 * 0.1).sin())
                    .collect()
            })
            .collect();
        let view: Vec<&[f32]> = record.iter().map(Vec::as_slice).collect();
        for dt_s in [4.0, 10.0, 1e300] {
            let err = config
                .features(&view, dt_s, &[oc4_line_1(), oc4_line_1(), oc4_line_1()])
                .unwrap_err();
            assert!(
                matches!(err, FeatureError::AboveNyquist { .. }),
                "{dt_s}: {err}"
            );
        }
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
