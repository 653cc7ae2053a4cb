//! The identifier shipped in `models/field-physics` loads in a clone and identifies
//! its example record (case 1316 of the field preset's paper-protocol test set, a sea
//! it never trained on) as its model card says: every truth inside its 90 % interval,
//! the damaged line named, the record inside the training distribution — and the
//! folder within the 20 MB a repository can carry.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use train::physics::{Identifier, IdentifierFile, Verdict};

/// Most bytes the shipped model folder may hold.
const MAX_MODEL_BYTES: u64 = 20 * 1024 * 1024;
/// The example record's reductions [%] (models/field-physics/MODEL.md).
const TRUTH_PERCENT: [f64; 3] = [51.183_931, 7.031_582, 5.319_918];
/// The prediction the model card's command printed when the model was made
/// (`--sensor default`, sensor seed 20261218) [%]; faer's kernels may pick other SIMD
/// paths on another CPU, far below this tolerance.
const RECORDED_PERCENT: [f64; 3] = [53.286_78, 7.452_254, 0.240_421];
const RECORDED_TOLERANCE_PERCENT: f64 = 1e-3;

fn model_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/field-physics")
}

#[test]
fn the_shipped_field_identifier_identifies_its_example_record() {
    let dir = model_dir();
    let bytes: u64 = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    assert!(bytes <= MAX_MODEL_BYTES, "{bytes} bytes");
    let file: IdentifierFile = train::artifacts::read_json(&dir.join("identifier.json")).unwrap();
    let identifier = Identifier::from_file(file).unwrap();
    let trace = proto::trace_file::read(&dir.join("example.mftr")).unwrap();
    assert_eq!(trace.len(), 18_001);
    let measured =
        proto::sensor::SensorModel::default().apply(&trace, proto::training::DEFAULT_SENSOR_SEED);
    let channels: Vec<&[f32]> = measured.channels.iter().map(Vec::as_slice).collect();
    let out = identifier.identify(&channels, None, measured.dt_s).unwrap();
    for (l, line) in out.lines.iter().enumerate() {
        assert!(
            line.lower <= TRUTH_PERCENT[l] && TRUTH_PERCENT[l] <= line.upper,
            "line {}: {} outside [{}, {}]",
            l + 1,
            TRUTH_PERCENT[l],
            line.lower,
            line.upper
        );
        assert!(
            (line.percent - RECORDED_PERCENT[l]).abs() < RECORDED_TOLERANCE_PERCENT,
            "line {}: {} against the recorded {}",
            l + 1,
            line.percent,
            RECORDED_PERCENT[l]
        );
    }
    match &out.verdict {
        Verdict::Damaged { lines, .. } => assert!(lines.contains(&1), "{:?}", out.verdict),
        Verdict::Intact { .. } => panic!("line 1 has lost half its stiffness: {:?}", out.verdict),
    }
    assert!(out.lines[0].p_damaged > 0.99, "{:?}", out.lines[0]);
    assert!(!out.out_of_distribution, "score {}", out.ood_score);
}
