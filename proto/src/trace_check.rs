//! Validation of a binary trace ([`crate::Trace::to_bytes`]) fed in pieces.
//!
//! [`TraceCheck`] runs the checks of [`crate::Trace::check_bytes`] — layout, checksum,
//! channel count, step, finiteness of every sample — on a trace that is never whole in
//! memory: the coordinator validates a packed upload while it undoes the packing a
//! few kilobytes at a time ([`crate::packed::check`]), so the 648 KB unpacked trace is
//! neither allocated nor written. The verdict is the same as `check_bytes`'s for the
//! same bytes, including which error wins when several checks fail (the checksum
//! first, then the channel count, the step, the first non-finite sample).

use crate::trace_layout::{
    BINARY_HEADER_BYTES, BINARY_MAGIC, BINARY_TRAILER_BYTES, BINARY_VERSION, CHANNELS,
    TraceFormatError,
};

/// Bits of an IEEE-754 single's exponent; all set means infinite or NaN.
const F32_EXPONENT_BITS: u32 = 0x7f80_0000;

/// What a valid trace is: its samples per channel, its step [s] and its CRC-32.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checked {
    /// Samples per channel.
    pub samples: usize,
    /// Output step [s].
    pub dt_s: f64,
    /// The trace's CRC-32 (its trailer).
    pub crc32: u32,
    /// Length of the binary trace [bytes] (unpacked, for a packed one).
    pub bytes: usize,
}

/// A binary trace being validated: started from its header, fed its sample bytes in
/// order, finished with its trailer.
#[derive(Debug, Clone)]
pub struct TraceCheck {
    channels: usize,
    samples: usize,
    dt_s: f64,
    /// Length of the whole binary trace [bytes].
    len: usize,
    hasher: crc32fast::Hasher,
    /// Sample words fed so far.
    seen: usize,
    /// Index (channel-major) of the first NaN or infinite sample.
    first_non_finite: Option<usize>,
}

impl TraceCheck {
    /// Starts on a trace of `total_len` bytes whose first bytes are `header`.
    ///
    /// # Errors
    /// Too short for a header, bad magic or version, a length that disagrees with the
    /// header's shape.
    pub fn start(header: &[u8], total_len: usize) -> Result<Self, TraceFormatError> {
        let min = BINARY_HEADER_BYTES + BINARY_TRAILER_BYTES;
        if total_len < min || header.len() < BINARY_HEADER_BYTES {
            return Err(TraceFormatError::Length {
                expected: min,
                got: total_len,
            });
        }
        if header[..4] != BINARY_MAGIC {
            return Err(TraceFormatError::Magic);
        }
        let u16_at = |i: usize| u16::from_le_bytes([header[i], header[i + 1]]);
        let version = u16_at(4);
        if version != BINARY_VERSION {
            return Err(TraceFormatError::Version(version));
        }
        let channels = usize::from(u16_at(6));
        let samples = u32::from_le_bytes([header[8], header[9], header[10], header[11]]) as usize;
        let expected = BINARY_HEADER_BYTES + 4 * channels * samples + BINARY_TRAILER_BYTES;
        if total_len != expected {
            return Err(TraceFormatError::Length {
                expected,
                got: total_len,
            });
        }
        let mut dt = [0u8; 8];
        dt.copy_from_slice(&header[12..BINARY_HEADER_BYTES]);
        let mut hasher = crc32fast::Hasher::new();
        hasher.update(&header[..BINARY_HEADER_BYTES]);
        Ok(Self {
            channels,
            samples,
            dt_s: f64::from_le_bytes(dt),
            len: total_len,
            hasher,
            seen: 0,
            first_non_finite: None,
        })
    }

    /// Bytes of samples the trace has (what [`Self::feed`] must be given in all).
    pub fn sample_bytes(&self) -> usize {
        4 * self.channels * self.samples
    }

    /// Feeds the next sample bytes (whole little-endian `f32` words).
    pub fn feed(&mut self, bytes: &[u8]) {
        debug_assert_eq!(bytes.len() % 4, 0, "sample bytes come in whole words");
        self.hasher.update(bytes);
        if self.first_non_finite.is_none() {
            let non_finite = |b: &[u8]| {
                u32::from_le_bytes([b[0], b[1], b[2], b[3]]) & F32_EXPONENT_BITS
                    == F32_EXPONENT_BITS
            };
            // A branch-free pass first (it vectorises), the search only when needed.
            let any = bytes
                .chunks_exact(4)
                .fold(false, |acc, b| acc | non_finite(b));
            if any {
                self.first_non_finite = bytes
                    .chunks_exact(4)
                    .position(non_finite)
                    .map(|k| self.seen + k);
            }
        }
        self.seen += bytes.len() / 4;
    }

    /// The verdict, given the trace's last [`BINARY_TRAILER_BYTES`] bytes.
    ///
    /// # Errors
    /// The checksum, the channel count, the step or a non-finite sample, in that order.
    pub fn finish(self, trailer: &[u8]) -> Result<Checked, TraceFormatError> {
        debug_assert_eq!(self.seen * 4, self.sample_bytes(), "every sample fed");
        let stored = match trailer {
            [a, b, c, d] => u32::from_le_bytes([*a, *b, *c, *d]),
            _ => {
                return Err(TraceFormatError::Length {
                    expected: BINARY_TRAILER_BYTES,
                    got: trailer.len(),
                });
            }
        };
        let computed = self.hasher.finalize();
        if stored != computed {
            return Err(TraceFormatError::Checksum { stored, computed });
        }
        if self.channels != CHANNELS {
            return Err(TraceFormatError::Channels(self.channels));
        }
        if !(self.dt_s.is_finite() && self.dt_s > 0.0) {
            return Err(TraceFormatError::Step(self.dt_s));
        }
        if let Some(k) = self.first_non_finite {
            let per_channel = self.samples.max(1);
            return Err(TraceFormatError::NonFinite {
                channel: k / per_channel,
                sample: k % per_channel,
            });
        }
        Ok(Checked {
            samples: self.samples,
            dt_s: self.dt_s,
            crc32: stored,
            bytes: self.len,
        })
    }

    /// Validates a whole binary trace in memory.
    ///
    /// # Errors
    /// As [`Self::start`] and [`Self::finish`].
    pub fn whole(bytes: &[u8]) -> Result<Checked, TraceFormatError> {
        let mut check = Self::start(bytes, bytes.len())?;
        let end = bytes.len() - BINARY_TRAILER_BYTES;
        check.feed(&bytes[BINARY_HEADER_BYTES..end]);
        check.finish(&bytes[end..])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Trace;
    use proptest::prelude::*;

    proptest! {
        /// Fed in any pieces, the verdict is the whole trace's.
        #[test]
        fn pieces_give_the_whole_verdict(
            samples in 1usize..300,
            nan_at in proptest::option::of(0usize..2700),
            cuts in proptest::collection::vec(0usize..2700, 0..6),
        ) {
            let mut t = Trace::with_capacity(0.1, samples);
            for k in 0..samples {
                t.push(std::array::from_fn(|c| (k * 9 + c) as f64 * 0.25));
            }
            if let Some(k) = nan_at.filter(|k| *k < 9 * samples) {
                t.channels[k / samples][k % samples] = f32::INFINITY;
            }
            let bytes = t.to_bytes();
            let whole = TraceCheck::whole(&bytes);
            let end = bytes.len() - BINARY_TRAILER_BYTES;
            let mut check = TraceCheck::start(&bytes, bytes.len()).unwrap();
            let mut cuts: Vec<usize> = cuts.into_iter().map(|c| c.min(9 * samples)).collect();
            cuts.push(9 * samples);
            cuts.sort_unstable();
            let mut from = 0;
            for to in cuts {
                check.feed(&bytes[BINARY_HEADER_BYTES + 4 * from..BINARY_HEADER_BYTES + 4 * to]);
                from = to;
            }
            prop_assert_eq!(check.finish(&bytes[end..]), whole.clone());
            match nan_at.filter(|k| *k < 9 * samples) {
                Some(k) => prop_assert_eq!(whole, Err(TraceFormatError::NonFinite {
                    channel: k / samples,
                    sample: k % samples,
                })),
                None => prop_assert!(whole.is_ok()),
            }
        }
    }

    #[test]
    fn short_input_and_a_bad_trailer_are_length_errors() {
        assert!(matches!(
            TraceCheck::whole(b"MFTR"),
            Err(TraceFormatError::Length { .. })
        ));
        let bytes = Trace::with_capacity(0.1, 0).to_bytes();
        let check = TraceCheck::start(&bytes, bytes.len()).unwrap();
        assert_eq!(
            check.finish(&[0, 0]),
            Err(TraceFormatError::Length {
                expected: 4,
                got: 2
            })
        );
    }
}
