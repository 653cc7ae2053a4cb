//! The 9-channel response trace of one case: the CNN's input, the farm's upload and
//! the dataset's unit.
//!
//! Three encodings: the compact binary layout of [`Trace::to_bytes`] (what workers
//! upload and the coordinator stores: little-endian `f32`, a CRC-32 trailer so a
//! truncated or corrupted file is detected), CSV for people and spreadsheets
//! ([`Trace::to_csv`] / [`Trace::from_csv`]) and JSON through serde.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::trace_check::{Checked, TraceCheck};
pub use crate::trace_layout::{
    BINARY_HEADER_BYTES, BINARY_MAGIC, BINARY_MIME, BINARY_TRAILER_BYTES, BINARY_VERSION,
    CHANNEL_NAMES, CHANNELS, TraceFormatError,
};

/// Platform motions (surge, sway, heave [m]; roll, pitch, yaw [deg]) and fairlead
/// tensions of lines 1–3 [N], sampled every `dt_s` from t = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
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

impl Trace {
    /// The binary layout (all little-endian): `"MFTR"`, version `u16`, channels `u16`,
    /// samples `u32`, `dt_s` `f64`, then the samples as `f32` channel after channel,
    /// then the CRC-32 of all preceding bytes. 9 × 18,001 samples: 648,060 bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let samples = self.len();
        let mut out = Vec::with_capacity(
            BINARY_HEADER_BYTES + 4 * samples * self.channels.len() + BINARY_TRAILER_BYTES,
        );
        out.extend_from_slice(&BINARY_MAGIC);
        out.extend_from_slice(&BINARY_VERSION.to_le_bytes());
        out.extend_from_slice(&(self.channels.len() as u16).to_le_bytes());
        out.extend_from_slice(&(samples as u32).to_le_bytes());
        out.extend_from_slice(&self.dt_s.to_le_bytes());
        for c in &self.channels {
            for v in c {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// Validates [`Self::to_bytes`] output in place, without decoding it: layout,
    /// checksum, channel count, step and finiteness of every sample. Returns the
    /// number of samples per channel and the step [s].
    ///
    /// # Errors
    /// The first check that fails.
    pub fn check_bytes(bytes: &[u8]) -> Result<(usize, f64), TraceFormatError> {
        let checked = TraceCheck::whole(bytes)?;
        Ok((checked.samples, checked.dt_s))
    }

    /// Parses and validates [`Self::to_bytes`] output: layout, checksum, channel count,
    /// step and finiteness of every sample.
    ///
    /// # Errors
    /// The first check that fails.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, TraceFormatError> {
        let Checked { samples, dt_s, .. } = TraceCheck::whole(bytes)?;
        let data = &bytes[BINARY_HEADER_BYTES..bytes.len() - BINARY_TRAILER_BYTES];
        let out = (0..CHANNELS)
            .map(|c| {
                data[4 * c * samples..4 * (c + 1) * samples]
                    .chunks_exact(4)
                    .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                    .collect()
            })
            .collect();
        Ok(Self {
            dt_s,
            channels: out,
        })
    }

    /// Checks the trace in memory as [`Self::from_bytes`] checks a file: 9 channels of
    /// equal length, a positive step, finite samples.
    ///
    /// # Errors
    /// The first check that fails.
    pub fn validate(&self) -> Result<(), TraceFormatError> {
        if self.channels.len() != CHANNELS {
            return Err(TraceFormatError::Channels(self.channels.len()));
        }
        if !(self.dt_s.is_finite() && self.dt_s > 0.0) {
            return Err(TraceFormatError::Step(self.dt_s));
        }
        let n = self.len();
        for (channel, c) in self.channels.iter().enumerate() {
            if c.len() != n {
                return Err(TraceFormatError::Length {
                    expected: n,
                    got: c.len(),
                });
            }
            if let Some(sample) = c.iter().position(|v| !v.is_finite()) {
                return Err(TraceFormatError::NonFinite { channel, sample });
            }
        }
        Ok(())
    }

    /// Parses [`Self::to_csv`] output (a `t` column first, then the 9 channels); the
    /// step is taken from the first two times.
    ///
    /// # Errors
    /// A malformed row, or the checks of [`Self::validate`].
    pub fn from_csv(text: &str) -> Result<Self, TraceCsvError> {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header = lines.next().ok_or(TraceCsvError::Empty)?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        if names.len() != CHANNELS + 1 {
            return Err(TraceCsvError::Header(header.to_owned()));
        }
        let mut trace = Self::with_capacity(1.0, 0);
        let mut times = Vec::with_capacity(2);
        for (row, line) in lines.enumerate() {
            let values: Vec<f64> = line
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| TraceCsvError::Row(row + 2))?;
            if values.len() != CHANNELS + 1 {
                return Err(TraceCsvError::Row(row + 2));
            }
            if times.len() < 2 {
                times.push(values[0]);
            }
            let mut sample = [0.0; CHANNELS];
            sample.copy_from_slice(&values[1..]);
            trace.push(sample);
        }
        if times.len() < 2 {
            return Err(TraceCsvError::Empty);
        }
        trace.dt_s = times[1] - times[0];
        trace.validate()?;
        Ok(trace)
    }
}

/// Why a CSV is not a trace.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TraceCsvError {
    /// Fewer than two samples.
    #[error("trace CSV has fewer than two samples")]
    Empty,
    /// A header without 10 columns.
    #[error("trace CSV header must have t and 9 channels, got `{0}`")]
    Header(String),
    /// A row that is not 10 numbers.
    #[error("trace CSV row {0} is not 10 numbers")]
    Row(usize),
    /// The parsed trace is invalid.
    #[error(transparent)]
    Invalid(#[from] TraceFormatError),
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sample_trace(samples: usize) -> Trace {
        let mut t = Trace::with_capacity(0.05, samples);
        for k in 0..samples {
            let x = k as f64 * 0.05;
            t.push(std::array::from_fn(|c| (x * (c + 1) as f64).sin() * 1e6));
        }
        t
    }

    #[test]
    fn full_size_trace_has_the_documented_byte_length() {
        let t = sample_trace(18_001);
        assert_eq!(t.to_bytes().len(), 648_060);
    }

    #[test]
    fn corruption_truncation_and_nan_are_rejected() {
        let t = sample_trace(50);
        let bytes = t.to_bytes();
        let mut flipped = bytes.clone();
        flipped[100] ^= 0x01;
        assert!(matches!(
            Trace::from_bytes(&flipped),
            Err(TraceFormatError::Checksum { .. })
        ));
        assert!(matches!(
            Trace::from_bytes(&bytes[..bytes.len() - 1]),
            Err(TraceFormatError::Length { .. })
        ));
        let mut bad = t.clone();
        bad.channels[7][3] = f32::NAN;
        assert_eq!(
            Trace::from_bytes(&bad.to_bytes()),
            Err(TraceFormatError::NonFinite {
                channel: 7,
                sample: 3
            })
        );
        assert!(Trace::check_bytes(&flipped).is_err());
        assert_eq!(
            Trace::check_bytes(&bad.to_bytes()),
            Err(TraceFormatError::NonFinite {
                channel: 7,
                sample: 3
            })
        );
        assert_eq!(Trace::check_bytes(&bytes), Ok((50, 0.05)));
        let mut magic = bytes;
        magic[0] = b'X';
        assert_eq!(Trace::from_bytes(&magic), Err(TraceFormatError::Magic));
    }

    #[test]
    fn wrong_channel_count_is_rejected() {
        let mut t = sample_trace(10);
        t.channels.pop();
        assert_eq!(
            Trace::from_bytes(&t.to_bytes()),
            Err(TraceFormatError::Channels(8))
        );
    }

    #[test]
    fn csv_round_trip_keeps_shape_and_values() {
        let t = sample_trace(40);
        let back = Trace::from_csv(&t.to_csv()).unwrap();
        assert_eq!(back.len(), 40);
        assert!((back.dt_s - 0.05).abs() < 1e-9);
        assert_eq!(back.channels, t.channels);
        assert!(Trace::from_csv("t,a\n0,1\n").is_err());
    }

    proptest! {
        #[test]
        fn binary_round_trip_is_bit_exact(
            values in proptest::collection::vec(-1e7f32..1e7, 9 * 3..9 * 60),
            dt in 1e-3f64..1.0,
        ) {
            let samples = values.len() / 9;
            let trace = Trace {
                dt_s: dt,
                channels: (0..9).map(|c| values[c * samples..(c + 1) * samples].to_vec()).collect(),
            };
            prop_assert_eq!(Trace::from_bytes(&trace.to_bytes()).unwrap(), trace);
        }
    }
}
