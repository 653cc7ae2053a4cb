//! A dataset on disk, readable without the coordinator: `cases.json` and one binary
//! trace per case (the farm's upload format).
//!
//! ```text
//! DIR/cases.json        [{"id", "kind": "grid"|"lhs", "index", "reductions": [r1, r2, r3],
//!                         "wave_seed" (optional), "trace": "traces/…"}]
//! DIR/traces/ID.mftr    proto::Trace binary
//! ```

use std::path::Path;

use proto::Trace;

use crate::artifacts::{ArtifactError, read_json, write_json};
use crate::data::Dataset;

/// One case of a dataset folder: the contract's case record.
pub use proto::CaseRecord as DatasetCase;

/// Writes `cases` with their traces into `dir`.
///
/// # Errors
/// Files cannot be written.
pub fn write(dir: &Path, cases: &[(DatasetCase, Trace)]) -> Result<(), ArtifactError> {
    let traces = dir.join("traces");
    std::fs::create_dir_all(&traces).map_err(|source| ArtifactError::Io {
        path: traces.clone(),
        source,
    })?;
    let mut index = Vec::with_capacity(cases.len());
    for (case, trace) in cases {
        let path = dir.join(&case.trace);
        std::fs::write(&path, trace.to_bytes()).map_err(|source| ArtifactError::Io {
            path: path.clone(),
            source,
        })?;
        index.push(case.clone());
    }
    write_json(&dir.join("cases.json"), &index)
}

/// The traces of a dataset folder as simulated, in file order (records of unequal
/// length allowed: commissioning records).
///
/// # Errors
/// Missing files, invalid traces.
pub fn read_traces(dir: &Path) -> Result<Vec<Trace>, ArtifactError> {
    let cases: Vec<DatasetCase> = read_json(&dir.join("cases.json"))?;
    cases.iter().map(|c| read_case_trace(dir, c)).collect()
}

fn read_case_trace(dir: &Path, c: &DatasetCase) -> Result<Trace, ArtifactError> {
    let path = dir.join(&c.trace);
    proto::trace_file::read(&path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::InvalidData {
            ArtifactError::Corrupt {
                path: path.clone(),
                reason: source.to_string(),
            }
        } else {
            ArtifactError::Io {
                path: path.clone(),
                source,
            }
        }
    })
}

/// Reads a dataset folder: the dataset (all cases, in file order) and the cases.
///
/// # Errors
/// Missing files, invalid traces, unequal lengths.
pub fn read(dir: &Path) -> Result<(Dataset, Vec<DatasetCase>), ArtifactError> {
    read_through(dir, None)
}

/// [`read`], every record read through `sensor` with its seed (the instruments'
/// errors of docs/sensors.md, each record's from the seed and its case).
///
/// # Errors
/// As [`read`].
pub fn read_through(
    dir: &Path,
    sensor: Option<(&proto::sensor::SensorModel, u64)>,
) -> Result<(Dataset, Vec<DatasetCase>), ArtifactError> {
    let cases: Vec<DatasetCase> = read_json(&dir.join("cases.json"))?;
    let mut traces = Vec::with_capacity(cases.len());
    for c in &cases {
        let trace = read_case_trace(dir, c)?;
        let (model, seed) = sensor.map_or((None, 0), |(m, s)| (Some(m), s));
        traces.push(proto::sensor::measured(model, seed, trace, c.kind, c.index));
    }
    let labels: Vec<[f64; 3]> = cases.iter().map(|c| c.reductions).collect();
    let data = Dataset::from_traces(&traces, &labels).map_err(|e| ArtifactError::Corrupt {
        path: dir.join("cases.json"),
        reason: e.to_string(),
    })?;
    Ok((data, cases))
}
