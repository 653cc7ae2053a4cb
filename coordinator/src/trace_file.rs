//! Reading a stored trace file on the async runtime: the file read asynchronously,
//! decoded by the one trace-file reader, `proto::trace_file` (the unpacking takes well
//! under a millisecond). Blocking code calls `proto::trace_file` directly.

use std::path::Path;

/// The binary trace in the file at `path` (packed or plain).
///
/// # Errors
/// The file cannot be read or its packed form is corrupt.
pub async fn read_async(path: &Path) -> std::io::Result<Vec<u8>> {
    proto::trace_file::binary_of(tokio::fs::read(path).await?, path)
}
