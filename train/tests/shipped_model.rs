//! The identifiers shipped in `models/field-physics` and
//! `models/field-physics-commissioned` load in a clone and identify their example
//! record (case 1316 of the field preset's paper-protocol test set, a sea they never
//! trained on) as their model cards say — and each folder stays within the 20 MB a
//! repository can carry.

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

fn folder_bytes(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum()
}

#[test]
fn the_shipped_field_identifier_identifies_its_example_record() {
    let dir = model_dir();
    let bytes = folder_bytes(&dir);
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

/// What `models/field-physics-commissioned/MODEL.md`'s command printed when the model
/// was made (`--sensor default`, sensor seed 20261218) [%].
const COMMISSIONED_DEFAULT_PERCENT: [f64; 3] = [51.394_596, 10.330_844, 8.920_67];

/// The commissioned identifier's example record and commissioning records as one
/// platform's instruments read them (`train predict --commissioning … --sensor`).
fn commissioned_platform(
    dir: &Path,
    sensor: &proto::sensor::SensorModel,
    seed: u64,
) -> (proto::Trace, Vec<proto::Trace>) {
    let record = proto::trace_file::read(&dir.join("example.mftr")).unwrap();
    let commissioning: Vec<proto::Trace> = [1475, 1478, 1481, 1484]
        .iter()
        .map(|k| proto::trace_file::read(&dir.join(format!("commissioning-{k}.mftr"))).unwrap())
        .collect();
    let biases = sensor.biases(&commissioning[0], seed);
    // The noise seeds of `train predict`: the record's, and each commissioning
    // record's salted with its position.
    let measured = commissioning
        .iter()
        .enumerate()
        .map(|(k, r)| sensor.apply_with(r, seed ^ 0xC0_3315 ^ k as u64, &biases))
        .collect();
    (sensor.apply_with(&record, seed, &biases), measured)
}

#[test]
fn the_commissioned_field_identifier_identifies_its_example_record_with_its_baseline() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/field-physics-commissioned");
    let bytes = folder_bytes(&dir);
    assert!(bytes <= MAX_MODEL_BYTES, "{bytes} bytes");
    let file: IdentifierFile = train::artifacts::read_json(&dir.join("identifier.json")).unwrap();
    let identifier = Identifier::from_file(file).unwrap();
    assert!(identifier.needs_commissioning());
    let identify = |sensor: &proto::sensor::SensorModel| {
        let (record, commissioning) =
            commissioned_platform(&dir, sensor, proto::training::DEFAULT_SENSOR_SEED);
        let views: Vec<Vec<&[f32]>> = commissioning
            .iter()
            .map(|t| t.channels.iter().map(Vec::as_slice).collect())
            .collect();
        let baseline = identifier.baseline(&views, record.dt_s).unwrap();
        let channels: Vec<&[f32]> = record.channels.iter().map(Vec::as_slice).collect();
        (
            identifier
                .identify(&channels, Some(&baseline), record.dt_s)
                .unwrap(),
            identifier.identify(&channels, None, record.dt_s),
        )
    };
    // Exact instruments: every truth inside its interval, line 1 alone named.
    let (exact, _) = identify(&proto::sensor::SensorModel::perfect());
    for (l, line) in exact.lines.iter().enumerate() {
        assert!(
            line.lower <= TRUTH_PERCENT[l] && TRUTH_PERCENT[l] <= line.upper,
            "line {}: {} outside [{}, {}]",
            l + 1,
            TRUTH_PERCENT[l],
            line.lower,
            line.upper
        );
    }
    assert!(
        matches!(&exact.verdict, Verdict::Damaged { lines, .. } if lines == &[1]),
        "{:?}",
        exact.verdict
    );
    // The documented instruments, as the model card's command reads them: the numbers
    // it records (lines 2 and 3 just above their truths: the card says so).
    let (measured, without) = identify(&proto::sensor::SensorModel::default());
    for (l, line) in measured.lines.iter().enumerate() {
        assert!(
            (line.percent - COMMISSIONED_DEFAULT_PERCENT[l]).abs() < RECORDED_TOLERANCE_PERCENT,
            "line {}: {} against the recorded {}",
            l + 1,
            line.percent,
            COMMISSIONED_DEFAULT_PERCENT[l]
        );
    }
    assert!(measured.lines[0].p_damaged > 0.99 && !measured.out_of_distribution);
    // Without its platform's baseline it refuses the record.
    assert!(without.is_err());
}

#[test]
fn train_monitor_follows_a_damaged_record_window_by_window_and_reports_progress() {
    // The example record twice over (1,800 s; the junction at 900 s is no stationary
    // record), 900 s windows 300 s apart: four windows, the first and the last the
    // example itself.
    let example = proto::trace_file::read(&model_dir().join("example.mftr")).unwrap();
    let twice = proto::Trace {
        dt_s: example.dt_s,
        channels: example
            .channels
            .iter()
            .map(|c| [&c[..c.len() - 1], &c[..]].concat())
            .collect(),
    };
    let dir = std::env::temp_dir().join(format!("moorfarm-monitor-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("twice.bin");
    std::fs::write(&path, twice.to_bytes()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_train"))
        .args(["monitor", "--step", "300", "--model"])
        .arg(model_dir())
        .arg("--trace")
        .arg(&path)
        .env("MOORFARM_PROGRESS", "lines")
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{said}");
    // Progress as plain lines: the first window and the last at least.
    assert!(said.contains("monitor: 1/4 windows (25 %)"), "{said}");
    assert!(said.contains("monitor: 4/4 windows (100 %)"), "{said}");
    let table = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| window"))
        .collect();
    assert_eq!(rows.len(), 4, "{table}");
    // The windows that hold the example whole call line 1 damaged, in words.
    for row in [rows[0], rows[3]] {
        let verdict = row.split('|').nth(5).unwrap().trim();
        assert!(
            verdict.starts_with("damaged: line 1 ") || verdict.starts_with("damaged: lines 1,"),
            "{row}"
        );
    }
    assert!(
        table.contains("line 1: damaged from the window starting at 0 s"),
        "{table}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn train_evaluate_scores_a_folder_with_the_shipped_identifier_and_reports_progress() {
    // A dataset folder of the example record as it is and as the documented
    // instruments read it (one damage state, two records).
    use train::dataset_dir::{DatasetCase, write};
    let example = proto::trace_file::read(&model_dir().join("example.mftr")).unwrap();
    let measured =
        proto::sensor::SensorModel::default().apply(&example, proto::training::DEFAULT_SENSOR_SEED);
    let entries: Vec<(DatasetCase, proto::Trace)> = [example, measured]
        .into_iter()
        .enumerate()
        .map(|(id, trace)| {
            (
                DatasetCase {
                    id: id as i64,
                    kind: proto::CaseKind::Lhs,
                    index: id as u32,
                    reductions: TRUTH_PERCENT.map(|p| p / 100.0),
                    wave_seed: None,
                    sea_state: None,
                    trace: format!("traces/{id}.mftr"),
                },
                trace,
            )
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("moorfarm-evaluate-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    write(&dir, &entries).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_train"))
        .args(["evaluate", "--json", "--cases", "all", "--model"])
        .arg(model_dir())
        .arg("--dataset")
        .arg(&dir)
        .env("MOORFARM_PROGRESS", "lines")
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{said}");
    assert!(said.contains("evaluate: 1/2 records (50 %)"), "{said}");
    assert!(said.contains("evaluate: 2/2 records (100 %)"), "{said}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["cases"], 2);
    // Both records: line 1 (51 % lost) found within the identifier's MAE of it.
    for p in v["predictions"].as_array().unwrap() {
        let line1 = p["predicted_percent"][0].as_f64().unwrap();
        assert!((line1 - TRUTH_PERCENT[0]).abs() < 10.0, "{p}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
