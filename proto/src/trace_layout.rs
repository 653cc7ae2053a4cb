//! The binary trace layout's constants and its format errors, shared by the encoder
//! and decoder ([`crate::trace`]) and the piecewise validator
//! ([`crate::trace_check`]); `crate::trace` re-exports them.

use thiserror::Error;

/// Number of channels: surge, sway, heave, roll, pitch, yaw, T1, T2, T3.
pub const CHANNELS: usize = 9;
/// Channel names as in the CSV header.
pub const CHANNEL_NAMES: [&str; CHANNELS] = [
    "surge", "sway", "heave", "roll", "pitch", "yaw", "T1", "T2", "T3",
];

/// Magic bytes opening a binary trace.
pub const BINARY_MAGIC: [u8; 4] = *b"MFTR";
/// Version of the binary layout written by [`crate::Trace::to_bytes`].
pub const BINARY_VERSION: u16 = 1;
/// Bytes before the samples: magic, version, channels, samples, dt.
pub const BINARY_HEADER_BYTES: usize = 4 + 2 + 2 + 4 + 8;
/// Bytes after the samples: the CRC-32 (IEEE) of everything before it.
pub const BINARY_TRAILER_BYTES: usize = 4;
/// MIME type of the binary trace on the wire.
pub const BINARY_MIME: &str = "application/x-moorfarm-trace";

/// Why bytes are not a valid binary trace.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TraceFormatError {
    /// Shorter than a header, or the length disagrees with the header's shape.
    #[error("trace is {got} bytes, expected {expected} for its header")]
    Length {
        /// Bytes expected.
        expected: usize,
        /// Bytes given.
        got: usize,
    },
    /// Not a moorfarm trace.
    #[error("not a moorfarm trace (bad magic bytes)")]
    Magic,
    /// Written by a newer layout.
    #[error("unsupported trace format version {0}")]
    Version(u16),
    /// The trailer checksum does not match the content.
    #[error("trace checksum mismatch: stored {stored:#010x}, computed {computed:#010x}")]
    Checksum {
        /// CRC in the file.
        stored: u32,
        /// CRC of the content.
        computed: u32,
    },
    /// A channel count other than [`CHANNELS`].
    #[error("trace has {0} channels, expected {CHANNELS}")]
    Channels(usize),
    /// A non-positive or non-finite sampling step.
    #[error("trace sampling step {0} s is not a positive finite number")]
    Step(f64),
    /// A NaN or infinite sample.
    #[error("trace sample {sample} of channel {channel} is not finite")]
    NonFinite {
        /// Channel index.
        channel: usize,
        /// Sample index.
        sample: usize,
    },
}
