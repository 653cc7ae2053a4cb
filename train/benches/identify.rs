//! One 900 s record identified by the shipped field identifier
//! (`models/field-physics`): features, three GP predictions with their intervals, the
//! verdict and the out-of-distribution score — the "≤ 50 ms on one core" — and,
//! apart, what loading the model costs (reading its JSON and re-conditioning its GPs).
//!
//! `cargo bench -p moorfarm-train --bench identify [-- RECORDS]`. Prints the median
//! and the fastest of RECORDS (default 20) identifications, on the calling thread (the
//! identification itself runs on one core: it spawns no threads).

use std::path::Path;
use std::time::Instant;

use train::physics::{Identifier, IdentifierFile};

type BenchResult = Result<(), Box<dyn std::error::Error + Send + Sync>>;

fn main() -> BenchResult {
    let records: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(20);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/field-physics");
    let started = Instant::now();
    let file: IdentifierFile = train::artifacts::read_json(&dir.join("identifier.json"))?;
    let read_s = started.elapsed().as_secs_f64();
    let identifier = Identifier::from_file(file)?;
    let load_s = started.elapsed().as_secs_f64();
    let trace = proto::trace_file::read(&dir.join("example.mftr"))?;
    let measured =
        proto::sensor::SensorModel::default().apply(&trace, proto::training::DEFAULT_SENSOR_SEED);
    let channels: Vec<&[f32]> = measured.channels.iter().map(Vec::as_slice).collect();
    let mut times = Vec::with_capacity(records);
    for _ in 0..records.max(1) {
        let t = Instant::now();
        let out = identifier.identify(&channels, None, measured.dt_s)?;
        times.push(t.elapsed().as_secs_f64());
        std::hint::black_box(out);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "model: read {:.1} ms, conditioned {:.1} ms ({} training records, {} features)",
        1e3 * read_s,
        1e3 * (load_s - read_s),
        identifier.file().x.len(),
        identifier.file().feature_names.len()
    );
    println!(
        "identify one 900 s record ({} samples): median {:.2} ms, fastest {:.2} ms over {} runs",
        trace.len(),
        1e3 * times[times.len() / 2],
        1e3 * times[0],
        times.len()
    );
    Ok(())
}
