//! Reading a stored trace file, packed (`.mftz`, what workers upload) or plain
//! (`.mftr`, from clients that send the binary layout as it is).
//!
//! Every reader of the data directory's traces — the trace endpoint, training,
//! export, the report — goes through here and gets the exact binary layout of
//! `proto::trace`, whatever form the file has.

use std::path::Path;

/// Unpacked size accepted for a stored file [bytes]: files were validated at upload
/// against their campaign's shape, so this only stops a damaged header.
const STORED_TRACE_LIMIT_BYTES: usize = 1 << 30;

fn binary(bytes: Vec<u8>, path: &Path) -> std::io::Result<Vec<u8>> {
    proto::packed::binary_of(bytes, STORED_TRACE_LIMIT_BYTES).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("{}: {e}", path.display()),
        )
    })
}

/// The binary trace in the file at `path`.
///
/// # Errors
/// The file cannot be read or its packed form is corrupt.
pub fn read(path: &Path) -> std::io::Result<Vec<u8>> {
    binary(std::fs::read(path)?, path)
}

/// [`read`] on the async runtime (the unpacking takes well under a millisecond).
///
/// # Errors
/// As [`read`].
pub async fn read_async(path: &Path) -> std::io::Result<Vec<u8>> {
    binary(tokio::fs::read(path).await?, path)
}
