//! The packed form of a binary trace: lossless, about 1.8× smaller, for the wire and
//! the coordinator's disk.
//!
//! A full-size trace is 648 KB of `f32` samples. At the farm's design load (500
//! uploads a second) that is 324 MB/s of disk writes, which is what the 2-core
//! machine's disk sustains at best (330 MB/s measured with `dd … conv=fdatasync`);
//! the coordinator then waits on page-cache writeback. Packed, the same traces are
//! ≈ 360 KB. Measured on 40 traces of the paper-scale campaign (900 s, 20 Hz) with a
//! Python prototype (lz4 frames); [`pack`] itself gives 1.79× on the same traces:
//!
//! | transform of the samples | lz4 | zstd -1 | deflate -1 |
//! |---|---|---|---|
//! | none | 1.00 | 1.13 | 1.15 |
//! | byte planes | 1.50 | 1.56 | 1.59 |
//! | XOR with the previous sample + planes | 1.57 | 1.66 | 1.68 |
//! | difference with the previous sample + planes | **1.80** | 1.94 | 1.99 |
//!
//! Smooth signals sampled at 20 Hz change little from one sample to the next, so the
//! difference of consecutive `u32` words (wrapping) has its high bytes all 0 or all
//! 0xFF; grouping the words' bytes into four planes (all byte 0s, then all byte 1s, …)
//! puts those runs together for lz4 (`lz4_flex`, block format), which costs far less
//! CPU than zstd or deflate (≈ 1 ms to pack a trace, a fraction of that to unpack).
//!
//! Layout (little-endian): `"MFTZ"`, version `u16`, `u16` 0, the binary trace's length
//! `u32`, then the lz4 block of the binary trace with its samples transformed: the
//! 20-byte header and the CRC trailer as they are, the samples as byte planes of the
//! word differences. [`unpack`] restores the exact bytes of [`crate::Trace::to_bytes`],
//! so the trace's own CRC-32 checks the whole round trip; [`check`] gives
//! [`crate::Trace::check_bytes`]'s verdict on a packed trace without making the
//! unpacked one (what the coordinator does with every upload, which it stores packed).

use thiserror::Error;

use crate::trace::{BINARY_HEADER_BYTES, BINARY_TRAILER_BYTES, TraceFormatError};
use crate::trace_check::{Checked, TraceCheck};

/// Magic bytes opening a packed trace.
pub const PACKED_MAGIC: [u8; 4] = *b"MFTZ";
/// Version of the packed layout written by [`pack`].
pub const PACKED_VERSION: u16 = 1;
/// Bytes before the lz4 block: magic, version, reserved, unpacked length.
pub const PACKED_HEADER_BYTES: usize = 4 + 2 + 2 + 4;
/// MIME type of a packed trace on the wire.
pub const PACKED_MIME: &str = "application/x-moorfarm-trace-lz4";
/// File extension of a packed trace.
pub const PACKED_EXTENSION: &str = "mftz";

/// Why bytes cannot be packed or unpacked.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum PackError {
    /// The input is not a binary trace's shape (header + whole `f32` words + trailer).
    #[error("{0} bytes is not the length of a binary trace")]
    Length(usize),
    /// Not a packed trace.
    #[error("not a packed moorfarm trace (bad magic bytes)")]
    Magic,
    /// Written by a newer layout.
    #[error("unsupported packed trace version {0}")]
    Version(u16),
    /// The unpacked length exceeds what the caller accepts.
    #[error("packed trace unpacks to {got} bytes, more than the {limit} allowed")]
    TooLarge {
        /// Length in the header.
        got: usize,
        /// The caller's limit.
        limit: usize,
    },
    /// The lz4 block is corrupt or does not unpack to the announced length.
    #[error("corrupt packed trace: {0}")]
    Corrupt(String),
}

/// Whether `bytes` start like a packed trace.
pub fn is_packed(bytes: &[u8]) -> bool {
    bytes.len() >= 4 && bytes[..4] == PACKED_MAGIC
}

/// The sample region of a binary trace of `len` bytes, or why it has none.
fn sample_region(len: usize) -> Result<std::ops::Range<usize>, PackError> {
    let frame = BINARY_HEADER_BYTES + BINARY_TRAILER_BYTES;
    if len < frame || (len - frame) % 4 != 0 {
        return Err(PackError::Length(len));
    }
    Ok(BINARY_HEADER_BYTES..len - BINARY_TRAILER_BYTES)
}

/// Packs a binary trace (the bytes of [`crate::Trace::to_bytes`]; only its length is
/// checked here — validate it before or after).
///
/// # Errors
/// [`PackError::Length`] when the length cannot be a binary trace's.
pub fn pack(binary: &[u8]) -> Result<Vec<u8>, PackError> {
    let region = sample_region(binary.len())?;
    let len = u32::try_from(binary.len()).map_err(|_| PackError::Length(binary.len()))?;
    let mut staged = Vec::with_capacity(binary.len());
    staged.extend_from_slice(&binary[..region.start]);
    staged.resize(region.end, 0);
    to_planes(&binary[region.clone()], &mut staged[region.clone()]);
    staged.extend_from_slice(&binary[region.end..]);
    let block = lz4_flex::block::compress(&staged);
    let mut out = Vec::with_capacity(PACKED_HEADER_BYTES + block.len());
    out.extend_from_slice(&PACKED_MAGIC);
    out.extend_from_slice(&PACKED_VERSION.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(&block);
    Ok(out)
}

/// Unpacks [`pack`]'s output back into the exact binary trace, refusing to allocate
/// more than `limit` bytes (a hostile header cannot make it allocate gigabytes).
///
/// # Errors
/// Bad magic or version, a length over `limit`, a corrupt block.
pub fn unpack(packed: &[u8], limit: usize) -> Result<Vec<u8>, PackError> {
    let len = unpacked_len(packed, limit)?;
    let region = sample_region(len)?;
    let staged = lz4_flex::block::decompress(&packed[PACKED_HEADER_BYTES..], len)
        .map_err(|e| PackError::Corrupt(e.to_string()))?;
    if staged.len() != len {
        return Err(PackError::Corrupt(format!(
            "{} bytes unpacked, {len} announced",
            staged.len()
        )));
    }
    let mut out = Vec::with_capacity(len);
    out.extend_from_slice(&staged[..region.start]);
    out.resize(region.end, 0);
    let mut previous = 0u32;
    from_planes(
        &staged[region.clone()],
        0..,
        &mut previous,
        &mut out[region.clone()],
    );
    out.extend_from_slice(&staged[region.end..]);
    Ok(out)
}

/// The binary trace's length announced by a packed header, checked against `limit`.
fn unpacked_len(packed: &[u8], limit: usize) -> Result<usize, PackError> {
    if packed.len() < PACKED_HEADER_BYTES {
        return Err(PackError::Length(packed.len()));
    }
    if !is_packed(packed) {
        return Err(PackError::Magic);
    }
    let version = u16::from_le_bytes([packed[4], packed[5]]);
    if version != PACKED_VERSION {
        return Err(PackError::Version(version));
    }
    let len = u32::from_le_bytes([packed[8], packed[9], packed[10], packed[11]]) as usize;
    if len > limit {
        return Err(PackError::TooLarge { got: len, limit });
    }
    Ok(len)
}

/// Why a packed upload is refused by [`check`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CheckError {
    /// Not a packed trace, or a corrupt one.
    #[error(transparent)]
    Pack(#[from] PackError),
    /// It unpacks, but not to a valid binary trace.
    #[error(transparent)]
    Trace(#[from] TraceFormatError),
}

/// Sample words undone and checked per piece by [`check`] (16 KB: stays in L1/L2).
const CHECK_PIECE_WORDS: usize = 4096;
/// Largest lz4 staging buffer a thread keeps between calls of [`check`] (a
/// full-size trace is 648 KB; larger uploads use a buffer of their own).
const KEPT_STAGING_BYTES: usize = 4 << 20;

thread_local! {
    /// The lz4 block's output, reused: no allocation or zeroing per upload.
    static STAGING: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Validates a packed trace as [`crate::Trace::check_bytes`] validates the unpacked
/// one — the same checks and the same verdict — without making the unpacked trace:
/// the lz4 block is decoded into a reused per-thread buffer and the samples are
/// restored a piece at a time, each piece checked (finite, CRC) while in cache.
/// What the coordinator does with every upload, which it stores packed.
///
/// # Errors
/// [`CheckError::Pack`] as [`unpack`]; [`CheckError::Trace`] as `check_bytes`.
pub fn check(packed: &[u8], limit: usize) -> Result<Checked, CheckError> {
    let len = unpacked_len(packed, limit)?;
    let region = sample_region(len)?;
    let block = &packed[PACKED_HEADER_BYTES..];
    let verdict = |staged: &mut Vec<u8>| -> Result<Checked, CheckError> {
        if staged.len() < len {
            staged.resize(len, 0);
        }
        let staged = &mut staged[..len];
        let got = lz4_flex::block::decompress_into(block, staged)
            .map_err(|e| PackError::Corrupt(e.to_string()))?;
        if got != len {
            return Err(
                PackError::Corrupt(format!("{got} bytes unpacked, {len} announced")).into(),
            );
        }
        let mut trace = TraceCheck::start(&staged[..region.start], len)?;
        let planes = &staged[region.clone()];
        let words = planes.len() / 4;
        let mut piece = [0u8; 4 * CHECK_PIECE_WORDS];
        let mut previous = 0u32;
        for first in (0..words).step_by(CHECK_PIECE_WORDS) {
            let count = CHECK_PIECE_WORDS.min(words - first);
            let out = &mut piece[..4 * count];
            from_planes(planes, first..first + count, &mut previous, out);
            trace.feed(out);
        }
        Ok(trace.finish(&staged[region.end..])?)
    };
    if len > KEPT_STAGING_BYTES {
        return verdict(&mut Vec::new());
    }
    STAGING.with(|s| match s.try_borrow_mut() {
        Ok(mut staged) => verdict(&mut staged),
        // Not reentrant in practice; a fresh buffer if it ever were.
        Err(_) => verdict(&mut Vec::new()),
    })
}

/// The binary trace in `bytes`, unpacked when they are packed and returned as they
/// are otherwise (so readers take either form).
///
/// # Errors
/// As [`unpack`] for packed input.
pub fn binary_of(bytes: Vec<u8>, limit: usize) -> Result<Vec<u8>, PackError> {
    if is_packed(&bytes) {
        unpack(&bytes, limit)
    } else {
        Ok(bytes)
    }
}

/// Little-endian `u32` words → byte planes of their wrapping differences.
fn to_planes(words: &[u8], planes: &mut [u8]) {
    let n = words.len() / 4;
    let (p0, rest) = planes.split_at_mut(n);
    let (p1, rest) = rest.split_at_mut(n);
    let (p2, p3) = rest.split_at_mut(n);
    let mut previous = 0u32;
    // Zipped iterators, no indexing: no bounds checks in the loop.
    let bytes = p0.iter_mut().zip(p1.iter_mut()).zip(p2.iter_mut()).zip(p3);
    for (w, (((b0, b1), b2), b3)) in words.chunks_exact(4).zip(bytes) {
        let word = u32::from_le_bytes([w[0], w[1], w[2], w[3]]);
        [*b0, *b1, *b2, *b3] = word.wrapping_sub(previous).to_le_bytes();
        previous = word;
    }
}

/// Inverse of [`to_planes`] for the words `range` of the planes: each difference
/// gathered from the four planes and added to the running value `previous` (the word
/// before `range.start`), written to `words` (`4 × range.len()` bytes). Zipped
/// iterators, so no bounds checks; the only chain between iterations is one add.
fn from_planes(
    planes: &[u8],
    range: impl std::ops::RangeBounds<usize>,
    previous: &mut u32,
    words: &mut [u8],
) {
    let n = planes.len() / 4;
    let (p0, rest) = planes.split_at(n);
    let (p1, rest) = rest.split_at(n);
    let (p2, p3) = rest.split_at(n);
    let range = (range.start_bound().cloned(), range.end_bound().cloned());
    let bytes = p0[range]
        .iter()
        .zip(&p1[range])
        .zip(&p2[range])
        .zip(&p3[range]);
    let mut value = *previous;
    for (w, (((b0, b1), b2), b3)) in words.chunks_exact_mut(4).zip(bytes) {
        let delta = u32::from(*b0)
            | (u32::from(*b1) << 8)
            | (u32::from(*b2) << 16)
            | (u32::from(*b3) << 24);
        value = value.wrapping_add(delta);
        w.copy_from_slice(&value.to_le_bytes());
    }
    *previous = value;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Trace;
    use proptest::prelude::*;

    /// A smooth 9-channel trace like the farm's (a few periods of waves and tension).
    fn smooth(samples: usize) -> Vec<u8> {
        let mut t = Trace::with_capacity(0.05, samples);
        for k in 0..samples {
            let s = k as f64 * 0.05;
            t.push(std::array::from_fn(|c| {
                let scale = if c < 6 { 1.0 } else { 1.0e6 };
                scale * (1.0 + 0.3 * (0.6 * s + c as f64).sin() + 0.05 * (2.1 * s).cos())
            }));
        }
        t.to_bytes()
    }

    #[test]
    fn round_trip_is_exact_and_smaller() {
        let binary = smooth(18_001);
        let packed = pack(&binary).unwrap();
        assert!(is_packed(&packed));
        // Smooth f32 signals: at least the 1.5× the byte planes alone give.
        assert!(
            packed.len() * 3 < binary.len() * 2,
            "{} → {}",
            binary.len(),
            packed.len()
        );
        let unpacked = unpack(&packed, binary.len()).unwrap();
        assert_eq!(unpacked, binary);
        assert!(Trace::check_bytes(&unpacked).is_ok());
    }

    #[test]
    fn refuses_lengths_over_the_limit_and_corrupt_blocks() {
        let binary = smooth(101);
        let packed = pack(&binary).unwrap();
        assert_eq!(
            unpack(&packed, binary.len() - 1),
            Err(PackError::TooLarge {
                got: binary.len(),
                limit: binary.len() - 1
            })
        );
        let mut cut = packed.clone();
        cut.truncate(packed.len() - 10);
        assert!(matches!(
            unpack(&cut, usize::MAX),
            Err(PackError::Corrupt(_))
        ));
        assert_eq!(unpack(&binary, usize::MAX), Err(PackError::Magic));
        assert_eq!(
            pack(&binary[..binary.len() - 1]),
            Err(PackError::Length(binary.len() - 1))
        );
    }

    #[test]
    fn a_flipped_bit_in_the_block_is_caught_by_the_traces_crc() {
        let binary = smooth(2_001);
        let mut packed = pack(&binary).unwrap();
        let k = PACKED_HEADER_BYTES + packed.len() / 2;
        packed[k] ^= 0x10;
        // Either lz4 notices or the unpacked trace fails its checksum; never silent.
        if let Ok(bytes) = unpack(&packed, usize::MAX) {
            assert_ne!(bytes, binary);
            assert!(Trace::check_bytes(&bytes).is_err());
        }
    }

    /// A binary trace of 9 channels × `samples` with the given words as samples
    /// (wrapped or cut to fit), the right CRC unless `bad_crc`.
    fn trace_of_words(samples: usize, words: &[u32], bad_crc: bool) -> Vec<u8> {
        let mut t = Trace::with_capacity(0.05, samples);
        for _ in 0..samples {
            t.push([0.0; 9]);
        }
        let mut binary = t.to_bytes();
        let end = binary.len() - BINARY_TRAILER_BYTES;
        for (k, w) in binary[BINARY_HEADER_BYTES..end]
            .chunks_exact_mut(4)
            .enumerate()
        {
            if !words.is_empty() {
                w.copy_from_slice(&words[k % words.len()].to_le_bytes());
            }
        }
        let crc = crc32fast::hash(&binary[..end]) ^ u32::from(bad_crc);
        binary[end..].copy_from_slice(&crc.to_le_bytes());
        binary
    }

    #[test]
    fn check_gives_check_bytes_verdict_on_a_full_size_trace() {
        let binary = smooth(18_001);
        let packed = pack(&binary).unwrap();
        let checked = check(&packed, binary.len()).unwrap();
        assert_eq!(
            (checked.samples, checked.dt_s),
            Trace::check_bytes(&binary).unwrap()
        );
        assert_eq!(checked.crc32, crc32fast::hash(&binary[..binary.len() - 4]));
        // A NaN past the first piece is found at its place.
        let mut nan = Trace::from_bytes(&binary).unwrap();
        nan.channels[7][12_345] = f32::NAN;
        let packed = pack(&nan.to_bytes()).unwrap();
        assert_eq!(
            check(&packed, usize::MAX),
            Err(CheckError::Trace(TraceFormatError::NonFinite {
                channel: 7,
                sample: 12_345
            }))
        );
        assert_eq!(
            check(&packed, 100),
            Err(CheckError::Pack(PackError::TooLarge {
                got: binary.len(),
                limit: 100
            }))
        );
    }

    proptest! {
        /// Any samples (NaNs and infinities included), right or wrong CRC: `check` of
        /// the packed trace says what `check_bytes` says of the trace.
        #[test]
        fn check_agrees_with_check_bytes(
            samples in 0usize..1200,
            words in proptest::collection::vec(
                prop_oneof![any::<u32>(), Just(0x7fc0_0000u32), Just(0x3f80_0000u32)],
                0..50,
            ),
            bad_crc in any::<bool>(),
        ) {
            let binary = trace_of_words(samples, &words, bad_crc);
            let packed = pack(&binary).unwrap();
            let expected = Trace::check_bytes(&binary);
            let got = check(&packed, usize::MAX);
            match (expected, got) {
                (Ok((n, dt)), Ok(c)) => {
                    prop_assert_eq!((c.samples, c.dt_s), (n, dt));
                    prop_assert_eq!(c.crc32, crc32fast::hash(&binary[..binary.len() - 4]));
                }
                (Err(e), Err(CheckError::Trace(g))) => prop_assert_eq!(e, g),
                (e, g) => prop_assert!(false, "check_bytes {:?}, check {:?}", e, g),
            }
        }

        /// Bytes that are not a trace (wrong header) are refused by both alike.
        #[test]
        fn check_refuses_what_check_bytes_refuses(
            header in proptest::collection::vec(any::<u8>(), BINARY_HEADER_BYTES),
            tail in proptest::collection::vec(any::<u8>(), 4..64),
        ) {
            let mut binary = header;
            binary.extend_from_slice(&tail[..tail.len() / 4 * 4]);
            let packed = pack(&binary).unwrap();
            let expected = Trace::check_bytes(&binary).map(|_| ());
            let got = check(&packed, usize::MAX).map(|_| ());
            match got {
                Err(CheckError::Trace(g)) => prop_assert_eq!(expected, Err(g)),
                other => prop_assert!(false, "check {:?} for {:?}", other, expected),
            }
        }

        #[test]
        fn any_words_round_trip(words in proptest::collection::vec(any::<u32>(), 0..600)) {
            let mut binary = vec![7u8; BINARY_HEADER_BYTES];
            for w in &words {
                binary.extend_from_slice(&w.to_le_bytes());
            }
            binary.extend_from_slice(&[1, 2, 3, 4]);
            let packed = pack(&binary).unwrap();
            prop_assert_eq!(unpack(&packed, binary.len()).unwrap(), binary);
        }
    }
}
