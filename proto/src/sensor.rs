//! What the instruments on a platform do to a record: white noise, a constant bias
//! per channel (a miscalibrated load cell, a GNSS antenna offset), a slow drift of the
//! zero, quantisation and dropouts.
//!
//! The stored traces are the simulation's truth and stay so: a [`SensorModel`] is
//! applied when a record is read for training, evaluation or prediction, seeded per
//! record, so the same record always gets the same errors and two records get
//! independent ones. The defaults and where their figures come from are in
//! `docs/sensors.md`.
//!
//! Channel groups follow the trace layout: surge and sway (horizontal position [m]),
//! heave [m], roll and pitch [deg], yaw [deg], tensions of lines 1–3 [N].

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{ProtoError, Trace};

/// Default white noise: 2 % of each channel's standard deviation.
pub const DEFAULT_NOISE_FRACTION: f64 = 0.02;
/// Default tension bias: 1 % of the channel's mean tension (1σ), a load cell's
/// calibration accuracy.
pub const DEFAULT_TENSION_BIAS_FRACTION: f64 = 0.01;
/// Default horizontal position bias (surge, sway) [m] (1σ): RTK-class GNSS with its
/// antenna lever arm calibrated.
pub const DEFAULT_POSITION_BIAS_M: f64 = 0.1;
/// Default heave bias [m] (1σ).
pub const DEFAULT_HEAVE_BIAS_M: f64 = 0.05;
/// Default roll and pitch bias [deg] (1σ): a motion reference unit's mounting
/// misalignment.
pub const DEFAULT_TILT_BIAS_DEG: f64 = 0.05;
/// Default yaw bias [deg] (1σ): a GNSS compass or gyrocompass.
pub const DEFAULT_YAW_BIAS_DEG: f64 = 0.5;
/// Default zero drift of the tensions per hour, as a fraction of the mean (1σ).
pub const DEFAULT_TENSION_DRIFT_FRACTION_PER_H: f64 = 0.002;
/// Default quantisation of the tensions [N].
pub const DEFAULT_TENSION_STEP_N: f64 = 100.0;
/// Default quantisation of positions [m].
pub const DEFAULT_POSITION_STEP_M: f64 = 0.001;
/// Default quantisation of angles [deg].
pub const DEFAULT_ANGLE_STEP_DEG: f64 = 0.001;
/// Default dropouts per channel and hour.
pub const DEFAULT_DROPOUTS_PER_H: f64 = 2.0;
/// Default mean dropout length [s].
pub const DEFAULT_DROPOUT_MEAN_S: f64 = 2.0;
/// Seconds per hour.
const S_PER_H: f64 = 3600.0;

/// The largest value of each figure of a [`SensorModel`], in field order, with why:
/// each is far past any instrument a platform carries, and small enough that
/// applying the model costs what reading the record costs (the dropout rate and
/// length bound the gaps per channel: at most one a second).
pub const SENSOR_BOUNDS: [(&str, f64, &str); 12] = [
    ("noise_fraction", 1.0, "noise as large as the signal"),
    ("tension_bias_fraction", 0.5, "half the mean tension"),
    ("position_bias_m", 100.0, "a GNSS without corrections"),
    ("heave_bias_m", 10.0, "m"),
    ("tilt_bias_deg", 10.0, "deg"),
    ("yaw_bias_deg", 180.0, "deg"),
    (
        "tension_drift_fraction_per_h",
        0.5,
        "half the mean per hour",
    ),
    ("tension_step_n", 1.0e6, "a 1 MN quantisation step"),
    ("position_step_m", 10.0, "m"),
    ("angle_step_deg", 10.0, "deg"),
    ("dropouts_per_h", S_PER_H, "one a second"),
    ("dropout_mean_s", S_PER_H, "an hour"),
];

/// The channel groups of a trace: index ranges of the trace layout.
const POSITION: [usize; 2] = [0, 1];
const HEAVE: usize = 2;
const TILT: [usize; 2] = [3, 4];
const YAW: usize = 5;
const TENSIONS: std::ops::Range<usize> = 6..9;

/// How a record's instruments err. Every field has the documented default; all zeros
/// is a perfect instrument ([`SensorModel::perfect`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SensorModel {
    /// White noise, as a fraction of each channel's standard deviation [-].
    pub noise_fraction: f64,
    /// Constant tension bias per record and line, as a fraction of the mean (1σ) [-].
    pub tension_bias_fraction: f64,
    /// Constant surge and sway bias per record (1σ) [m].
    pub position_bias_m: f64,
    /// Constant heave bias per record (1σ) [m].
    pub heave_bias_m: f64,
    /// Constant roll and pitch bias per record (1σ) [deg].
    pub tilt_bias_deg: f64,
    /// Constant yaw bias per record (1σ) [deg].
    pub yaw_bias_deg: f64,
    /// Zero drift of each tension, a linear ramp over the record, as a fraction of the
    /// mean per hour (1σ) [-/h].
    pub tension_drift_fraction_per_h: f64,
    /// Quantisation step of the tensions [N] (0: none).
    pub tension_step_n: f64,
    /// Quantisation step of surge, sway and heave [m] (0: none).
    pub position_step_m: f64,
    /// Quantisation step of roll, pitch and yaw [deg] (0: none).
    pub angle_step_deg: f64,
    /// Dropouts per channel and hour of record (a Poisson process) [1/h].
    pub dropouts_per_h: f64,
    /// Mean dropout length (exponentially distributed) [s]; the logger holds the last
    /// value through a gap.
    pub dropout_mean_s: f64,
}

impl Default for SensorModel {
    fn default() -> Self {
        Self {
            noise_fraction: DEFAULT_NOISE_FRACTION,
            tension_bias_fraction: DEFAULT_TENSION_BIAS_FRACTION,
            position_bias_m: DEFAULT_POSITION_BIAS_M,
            heave_bias_m: DEFAULT_HEAVE_BIAS_M,
            tilt_bias_deg: DEFAULT_TILT_BIAS_DEG,
            yaw_bias_deg: DEFAULT_YAW_BIAS_DEG,
            tension_drift_fraction_per_h: DEFAULT_TENSION_DRIFT_FRACTION_PER_H,
            tension_step_n: DEFAULT_TENSION_STEP_N,
            position_step_m: DEFAULT_POSITION_STEP_M,
            angle_step_deg: DEFAULT_ANGLE_STEP_DEG,
            dropouts_per_h: DEFAULT_DROPOUTS_PER_H,
            dropout_mean_s: DEFAULT_DROPOUT_MEAN_S,
        }
    }
}

/// The seed of one record's instrument errors: from the run's `seed` and the case's
/// design and index, so a record gets the same errors in every run with that seed
/// (training, testing, a resumed run) and different records independent ones.
#[must_use]
pub fn record_seed(seed: u64, kind: crate::CaseKind, index: u32) -> u64 {
    let design: u64 = match kind {
        crate::CaseKind::Grid => 1,
        crate::CaseKind::Lhs => 2,
    };
    crate::sea_state::splitmix64(
        crate::sea_state::splitmix64(seed ^ (design << 48) ^ SENSOR_SALT) ^ u64::from(index),
    )
}

/// `trace` as `sensor` measures it — the errors of record `(kind, index)` under the
/// run's `seed` ([`record_seed`]) — or unchanged without a sensor model.
#[must_use]
pub fn measured(
    sensor: Option<&SensorModel>,
    seed: u64,
    trace: Trace,
    kind: crate::CaseKind,
    index: u32,
) -> Trace {
    match sensor {
        Some(model) => model.apply(&trace, record_seed(seed, kind, index)),
        None => trace,
    }
}

/// Salt that separates the instruments' seeds from the sea's.
const SENSOR_SALT: u64 = 0x5E_4507;
/// Salt that separates a platform's bias draws from its records' noise.
const BIAS_SALT: u64 = 0xB1A5_0FF5;

/// A platform's constant instrument offsets, per channel in the channel's unit (the
/// trace layout): what a miscalibrated load cell or a misaligned motion reference
/// adds to every record of that platform alike.
#[derive(Debug, Clone, PartialEq)]
pub struct Biases(pub Vec<f64>);

/// A standard normal draw (Box–Muller).
fn normal(rng: &mut impl Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn mean_and_std(x: &[f32]) -> (f64, f64) {
    let n = x.len().max(1) as f64;
    let mean = x.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let var = x
        .iter()
        .map(|&v| (f64::from(v) - mean).powi(2))
        .sum::<f64>()
        / n;
    (mean, var.sqrt())
}

fn quantise(v: f64, step: f64) -> f64 {
    if step > 0.0 {
        // A step far below the value (a subnormal one) would overflow the quotient:
        // such a converter resolves the value exactly.
        let q = (v / step).round() * step;
        if q.is_finite() { q } else { v }
    } else {
        v
    }
}

impl SensorModel {
    /// A perfect instrument: the record as simulated.
    #[must_use]
    pub fn perfect() -> Self {
        Self {
            noise_fraction: 0.0,
            tension_bias_fraction: 0.0,
            position_bias_m: 0.0,
            heave_bias_m: 0.0,
            tilt_bias_deg: 0.0,
            yaw_bias_deg: 0.0,
            tension_drift_fraction_per_h: 0.0,
            tension_step_n: 0.0,
            position_step_m: 0.0,
            angle_step_deg: 0.0,
            dropouts_per_h: 0.0,
            dropout_mean_s: 0.0,
        }
    }

    /// Whether it changes nothing.
    #[must_use]
    pub fn is_perfect(&self) -> bool {
        *self == Self::perfect()
    }

    /// Checks that every figure is finite and inside its bound ([`SENSOR_BOUNDS`];
    /// `field` prefixes the names).
    ///
    /// # Errors
    /// [`ProtoError::Invalid`] naming the first field at fault.
    pub fn validate(&self, field: &str) -> Result<(), ProtoError> {
        let figures = [
            self.noise_fraction,
            self.tension_bias_fraction,
            self.position_bias_m,
            self.heave_bias_m,
            self.tilt_bias_deg,
            self.yaw_bias_deg,
            self.tension_drift_fraction_per_h,
            self.tension_step_n,
            self.position_step_m,
            self.angle_step_deg,
            self.dropouts_per_h,
            self.dropout_mean_s,
        ];
        for (v, (name, max, why)) in figures.into_iter().zip(SENSOR_BOUNDS) {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err(ProtoError::Invalid {
                    field: format!("{field}{name}"),
                    reason: format!("= {v} must be in [0, {max}] ({why})"),
                });
            }
        }
        Ok(())
    }

    /// The record as these instruments would have measured it, with errors drawn from
    /// `seed` (one seed per record: the same record always gets the same errors).
    #[must_use]
    pub fn apply(&self, trace: &Trace, seed: u64) -> Trace {
        self.measure(trace, seed, None)
    }

    /// One platform's constant offsets per channel ([`Biases`]), drawn from `seed`,
    /// the tensions' scaled by the mean tensions of `scale` (the platform's intact,
    /// commissioning record: a load cell's offset is a share of its calibrated
    /// range, not of the load it happens to carry).
    #[must_use]
    pub fn biases(&self, scale: &Trace, seed: u64) -> Biases {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ BIAS_SALT);
        Biases(
            scale
                .channels
                .iter()
                .enumerate()
                .map(|(c, channel)| self.bias_sigma(c, mean_and_std(channel).0) * normal(&mut rng))
                .collect(),
        )
    }

    /// The record as a platform's instruments measured it: their constant offsets
    /// `biases` (the same in every record of that platform), every other error
    /// (noise, drift, quantisation, dropouts) drawn from `seed`.
    #[must_use]
    pub fn apply_with(&self, trace: &Trace, seed: u64, biases: &Biases) -> Trace {
        self.measure(trace, seed, Some(biases))
    }

    /// 1σ of channel `c`'s constant bias, the tensions' as a share of `mean`.
    fn bias_sigma(&self, c: usize, mean: f64) -> f64 {
        if TENSIONS.contains(&c) {
            self.tension_bias_fraction * mean.abs()
        } else if POSITION.contains(&c) {
            self.position_bias_m
        } else if c == HEAVE {
            self.heave_bias_m
        } else if TILT.contains(&c) {
            self.tilt_bias_deg
        } else if c == YAW {
            self.yaw_bias_deg
        } else {
            0.0
        }
    }

    /// [`Self::apply`] (`biases` drawn per record, from `seed`) or
    /// [`Self::apply_with`]. The draws happen in the same order either way, so a
    /// record's noise does not depend on where its biases came from.
    fn measure(&self, trace: &Trace, seed: u64, biases: Option<&Biases>) -> Trace {
        if self.is_perfect() {
            return trace.clone();
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let duration_h = trace.len() as f64 * trace.dt_s / S_PER_H;
        let mut out = trace.clone();
        for (c, channel) in out.channels.iter_mut().enumerate() {
            let (mean, std) = mean_and_std(channel);
            let tension = TENSIONS.contains(&c);
            let drawn = self.bias_sigma(c, mean) * normal(&mut rng);
            let bias = biases.map_or(drawn, |b| b.0.get(c).copied().unwrap_or(0.0));
            let drift_total = if tension {
                self.tension_drift_fraction_per_h * mean.abs() * duration_h * normal(&mut rng)
            } else {
                0.0
            };
            let step = if tension {
                self.tension_step_n
            } else if POSITION.contains(&c) || c == HEAVE {
                self.position_step_m
            } else {
                self.angle_step_deg
            };
            let n = channel.len().max(1) as f64;
            let noise_sigma = self.noise_fraction * std;
            for (k, v) in channel.iter_mut().enumerate() {
                let drift = drift_total * k as f64 / n;
                let x = f64::from(*v) + bias + drift + noise_sigma * normal(&mut rng);
                *v = quantise(x, step) as f32;
            }
            self.drop_out(channel, trace.dt_s, &mut rng);
        }
        out
    }

    /// Holds the last value through Poisson-timed gaps of exponential length.
    fn drop_out(&self, channel: &mut [f32], dt_s: f64, rng: &mut impl Rng) {
        if self.dropouts_per_h <= 0.0 || self.dropout_mean_s <= 0.0 || channel.is_empty() {
            return;
        }
        let rate_per_s = self.dropouts_per_h / S_PER_H;
        let end_s = channel.len() as f64 * dt_s;
        let mut t = -(1.0 - rng.random::<f64>()).ln() / rate_per_s;
        while t < end_s {
            let length = -(1.0 - rng.random::<f64>()).ln() * self.dropout_mean_s;
            let first = ((t / dt_s) as usize).min(channel.len() - 1);
            let last = (((t + length) / dt_s) as usize).clamp(first, channel.len() - 1);
            let held = channel[first.saturating_sub(1)];
            for v in &mut channel[first..=last] {
                *v = held;
            }
            t += length - (1.0 - rng.random::<f64>()).ln() / rate_per_s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::CHANNELS;

    /// A record of `samples` at 0.05 s: sines about realistic means (surge 2 m, heave
    /// 0, tensions 1.1 MN), so that standard deviations and means are known.
    fn record(samples: usize) -> Trace {
        let mut t = Trace::with_capacity(0.05, samples);
        for k in 0..samples {
            let s = (k as f64 * 0.05 * 0.6).sin();
            let mut v = [0.0; CHANNELS];
            v[0] = 2.0 + s;
            v[2] = 0.5 * s;
            v[4] = 1.0 + 0.5 * s;
            for (i, x) in v[TENSIONS].iter_mut().enumerate() {
                *x = 1.1e6 + 5e4 * (i as f64 + 1.0) * s;
            }
            t.push(v);
        }
        t
    }

    fn only(f: impl FnOnce(&mut SensorModel)) -> SensorModel {
        let mut m = SensorModel::perfect();
        f(&mut m);
        m
    }

    #[test]
    fn a_perfect_instrument_changes_nothing() {
        let r = record(1000);
        assert_eq!(SensorModel::perfect().apply(&r, 1), r);
        SensorModel::default().validate("").unwrap();
    }

    #[test]
    fn white_noise_has_the_configured_standard_deviation() {
        let r = record(40_000);
        let m = only(|m| m.noise_fraction = 0.05);
        let noisy = m.apply(&r, 7);
        for c in 0..CHANNELS {
            let (_, std) = mean_and_std(&r.channels[c]);
            if std == 0.0 {
                continue;
            }
            let residual: Vec<f32> = noisy.channels[c]
                .iter()
                .zip(&r.channels[c])
                .map(|(a, b)| (f64::from(*a) - f64::from(*b)) as f32)
                .collect();
            let (mean, s) = mean_and_std(&residual);
            // 40,000 samples: the sample std is within 1 % (3σ ≈ 1.1 %) of the truth
            // up to f32 rounding of the tensions.
            assert!(
                (s / (0.05 * std) - 1.0).abs() < 0.015,
                "channel {c}: {s} vs {}",
                0.05 * std
            );
            assert!(
                mean.abs() < 4.0 * 0.05 * std / 200.0,
                "channel {c}: mean {mean}"
            );
        }
    }

    #[test]
    fn bias_is_constant_per_record_with_the_configured_spread() {
        let r = record(200);
        let m = only(|m| {
            m.tension_bias_fraction = 0.01;
            m.position_bias_m = 0.1;
        });
        let n = 4_000;
        let mut tension = Vec::with_capacity(n);
        let mut surge = Vec::with_capacity(n);
        for seed in 0..n as u64 {
            let b = m.apply(&r, seed);
            let d: Vec<f64> = b.channels[6]
                .iter()
                .zip(&r.channels[6])
                .map(|(a, x)| f64::from(*a) - f64::from(*x))
                .collect();
            // Constant within the record (to f32 resolution of 1.1 MN: 0.125 N).
            assert!(d.iter().all(|v| (v - d[0]).abs() < 0.26), "{:?}", &d[..3]);
            tension.push(d[0] as f32);
            surge.push(b.channels[0][0] - r.channels[0][0]);
        }
        let (tm, ts) = mean_and_std(&tension);
        let (sm, ss) = mean_and_std(&surge);
        // σ of a sample std of 4,000 normals: 1.1 %; of the mean: σ/63.
        assert!(
            (ts / (0.01 * 1.1e6) - 1.0).abs() < 0.035,
            "tension bias σ {ts}"
        );
        assert!(
            tm.abs() < 3.0 * 0.01 * 1.1e6 / 63.0,
            "tension bias mean {tm}"
        );
        assert!((ss / 0.1 - 1.0).abs() < 0.035, "surge bias σ {ss}");
        assert!(sm.abs() < 3.0 * 0.1 / 63.0, "surge bias mean {sm}");
    }

    #[test]
    fn a_platforms_biases_are_the_same_in_each_of_its_records() {
        let commissioning = record(400);
        let later = record(400);
        let m = only(|m| {
            m.noise_fraction = 0.02;
            m.tension_bias_fraction = 0.01;
            m.position_bias_m = 0.1;
            m.yaw_bias_deg = 0.5;
        });
        let b = m.biases(&commissioning, 11);
        // Tensions' 1σ is 1 % of 1.1 MN: a draw beyond 5σ (55 kN) is a wrong scale.
        for c in TENSIONS {
            assert!(
                b.0[c] != 0.0 && b.0[c].abs() < 5.0 * 0.01 * 1.1e6,
                "{:?}",
                b.0
            );
        }
        assert_eq!(b.0[2], 0.0, "no heave bias configured");
        let a = m.apply_with(&commissioning, 1, &b);
        let c = m.apply_with(&later, 2, &b);
        for ch in [0, 5, 6, 8] {
            // Measured minus true, averaged: the bias plus the mean of 400 samples of
            // 2 % noise, within 4σ = 4 · 0.02 · std / √400 of zero (plus the f32
            // rounding of 1.1 MN, 0.125 N).
            let offset = |m: &Trace, t: &Trace| {
                m.channels[ch]
                    .iter()
                    .zip(&t.channels[ch])
                    .map(|(x, y)| f64::from(*x) - f64::from(*y))
                    .sum::<f64>()
                    / 400.0
            };
            let (oa, oc) = (offset(&a, &commissioning), offset(&c, &later));
            let rounding = if TENSIONS.contains(&ch) { 0.125 } else { 1e-5 };
            let tolerance = 4.0 * 0.02 * mean_and_std(&later.channels[ch]).1 / 20.0 + rounding;
            assert!(
                (oa - b.0[ch]).abs() < tolerance,
                "channel {ch}: {oa} vs {}",
                b.0[ch]
            );
            assert!(
                (oa - oc).abs() < 2.0 * tolerance,
                "channel {ch}: {oa} vs {oc}"
            );
        }
        // Given biases replace only the constant: the noise is the record's own draw,
        // the same as `apply` would give it.
        let own = m.apply(&later, 2);
        let d0 = f64::from(c.channels[6][0]) - f64::from(own.channels[6][0]);
        for k in 1..400 {
            let dk = f64::from(c.channels[6][k]) - f64::from(own.channels[6][k]);
            // f32 at 1.1 MN resolves 0.125 N.
            assert!((dk - d0).abs() < 0.5, "sample {k}: {dk} vs {d0}");
        }
    }

    #[test]
    fn quantisation_rounds_to_the_step() {
        let r = record(500);
        let m = only(|m| {
            m.tension_step_n = 100.0;
            m.position_step_m = 0.01;
        });
        let q = m.apply(&r, 3);
        for v in &q.channels[7] {
            let x = f64::from(*v) / 100.0;
            assert!((x - x.round()).abs() < 1e-3, "{v}");
        }
        for v in &q.channels[0] {
            let x = f64::from(*v) / 0.01;
            assert!((x - x.round()).abs() < 1e-3, "{v}");
        }
    }

    #[test]
    fn dropouts_hold_the_expected_fraction_of_samples() {
        // 20 h at 0.05 s; 30 dropouts per hour of 4 s mean: 1/30 of the time held.
        let r = record(1_440_000);
        let m = only(|m| {
            m.dropouts_per_h = 30.0;
            m.dropout_mean_s = 4.0;
        });
        let d = m.apply(&r, 11);
        let held =
            d.channels[6].windows(2).filter(|w| w[0] == w[1]).count() as f64 / r.len() as f64;
        let expected = 30.0 * 4.0 / 3600.0;
        // A Poisson number (mean 600) of exponential lengths: the held fraction's
        // relative spread is √(2/600) = 5.8 %; the bound is 4σ.
        assert!(
            (held / expected - 1.0).abs() < 0.23,
            "held {held} vs {expected}"
        );
    }

    #[test]
    fn errors_are_reproducible_per_seed_and_differ_between_seeds() {
        let r = record(2000);
        let m = SensorModel::default();
        assert_eq!(m.apply(&r, 5), m.apply(&r, 5));
        assert_ne!(m.apply(&r, 5), m.apply(&r, 6));
        let bad = only(|m| m.noise_fraction = -0.1);
        assert!(matches!(
            bad.validate("sensor."),
            Err(ProtoError::Invalid { field, .. }) if field == "sensor.noise_fraction"
        ));
    }
}
