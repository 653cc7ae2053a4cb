//! The 9-channel response trace of one case: the CNN's input.

use serde::{Deserialize, Serialize};

/// Number of channels: surge, sway, heave, roll, pitch, yaw, T1, T2, T3.
pub const CHANNELS: usize = 9;
/// Channel names as in the CSV header.
pub const CHANNEL_NAMES: [&str; CHANNELS] = [
    "surge", "sway", "heave", "roll", "pitch", "yaw", "T1", "T2", "T3",
];

/// Platform motions (surge, sway, heave [m]; roll, pitch, yaw [deg]) and fairlead
/// tensions of lines 1–3 [N], sampled every `dt_s` from t = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Sampling step [s].
    pub dt_s: f64,
    /// `channels[c][k]`: channel c at time k·dt.
    pub channels: Vec<Vec<f32>>,
}

impl Trace {
    /// An empty trace with room for `samples` samples.
    pub fn with_capacity(dt_s: f64, samples: usize) -> Self {
        Self {
            dt_s,
            channels: (0..CHANNELS).map(|_| Vec::with_capacity(samples)).collect(),
        }
    }

    /// Appends one sample.
    pub fn push(&mut self, values: [f64; CHANNELS]) {
        for (c, v) in self.channels.iter_mut().zip(values) {
            c.push(v as f32);
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.channels.first().map_or(0, Vec::len)
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Mean of channel `c` over samples from `from` on.
    pub fn mean(&self, c: usize, from: usize) -> f64 {
        let s = &self.channels[c][from.min(self.len())..];
        s.iter().map(|v| f64::from(*v)).sum::<f64>() / s.len().max(1) as f64
    }

    /// CSV with header `t,surge,sway,heave,roll,pitch,yaw,T1,T2,T3`.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("t,");
        out.push_str(&CHANNEL_NAMES.join(","));
        out.push('\n');
        for k in 0..self.len() {
            out.push_str(&format!("{:.4}", k as f64 * self.dt_s));
            for c in &self.channels {
                out.push_str(&format!(",{}", c[k]));
            }
            out.push('\n');
        }
        out
    }
}
