//! The one reader of trace files: packed (`.mftz`, what workers upload and the
//! coordinator stores) or plain (`.mftr`/`.bin`, the binary layout of [`crate::trace`])
//! — told apart by the packed form's magic, not by the name.
//!
//! The coordinator's data directory, a dataset folder written by `coordinator export
//! --format dir`, and any single file given to the `train` CLI are read through here.
//! This and nothing else in the crate touches the file system.

use std::path::Path;

use crate::Trace;

/// Unpacked size accepted for a stored file [bytes]: stored files were validated
/// against their campaign's shape when they were written, so this only stops a
/// damaged header from allocating without bound.
pub const STORED_TRACE_LIMIT_BYTES: usize = 1 << 30;

/// The binary layout of the trace in `bytes`, the contents of the file at `path` (for
/// the error message): unpacked when packed, else as it is.
///
/// # Errors
/// A corrupt packed form (`InvalidData`, naming the file).
pub fn binary_of(bytes: Vec<u8>, path: &Path) -> std::io::Result<Vec<u8>> {
    crate::packed::binary_of(bytes, STORED_TRACE_LIMIT_BYTES)
        .map_err(|e| invalid(path, &e.to_string()))
}

/// The binary layout of the trace in the file at `path`.
///
/// # Errors
/// The file cannot be read, or its packed form is corrupt.
pub fn read_binary(path: &Path) -> std::io::Result<Vec<u8>> {
    binary_of(std::fs::read(path)?, path)
}

/// The trace in the file at `path`.
///
/// # Errors
/// The file cannot be read, or it holds no valid trace (`InvalidData`, naming the
/// file and the fault).
pub fn read(path: &Path) -> std::io::Result<Trace> {
    let binary = read_binary(path)?;
    Trace::from_bytes(&binary).map_err(|e| invalid(path, &e.to_string()))
}

fn invalid(path: &Path, reason: &str) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        format!("{}: {reason}", path.display()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace() -> Trace {
        Trace {
            dt_s: 0.05,
            channels: (0..9)
                .map(|c| (0..50).map(|k| (c * 100 + k) as f32 * 0.5).collect())
                .collect(),
        }
    }

    #[test]
    fn packed_and_plain_files_read_back_the_same_trace() {
        let dir = std::env::temp_dir().join(format!("proto-trace-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t = trace();
        let plain = t.to_bytes();
        let packed = crate::packed::pack(&plain).unwrap();
        assert_ne!(plain, packed);
        std::fs::write(dir.join("a.mftr"), &plain).unwrap();
        std::fs::write(dir.join("b.mftz"), &packed).unwrap();
        // The name does not decide: a packed file under a plain name still reads.
        std::fs::write(dir.join("c.mftr"), &packed).unwrap();
        for name in ["a.mftr", "b.mftz", "c.mftr"] {
            assert_eq!(read(&dir.join(name)).unwrap(), t, "{name}");
            assert_eq!(read_binary(&dir.join(name)).unwrap(), plain, "{name}");
        }
        let mut bad = packed;
        let last = bad.len() - 1;
        bad[last] ^= 0xff;
        std::fs::write(dir.join("d.mftz"), &bad).unwrap();
        let e = read(&dir.join("d.mftz")).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
        assert!(e.to_string().contains("d.mftz"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
