//! End to end on physics: a small dataset made by the simulation (4 levels per line,
//! 64 cases, 60 s records of the coarse OC4 model) trains the Table-2 network, which
//! then predicts held-out cases with R² ≥ 0.9 per line.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rayon::prelude::*;
use sim::model::{BuildModel, ModelFile};
use sim::platform::simulate::{IntegrationParameters, SeaInput, simulate};
use train::data::{Dataset, train_validation_split};
use train::fit::{Checkpoints, TrainConfig, fit, score};

/// Levels per line of the small grid.
const LEVELS: u32 = 4;
/// Record length [s] (1,201 samples at 0.05 s).
const DURATION_S: f64 = 60.0;
/// Held-out cases.
const HELD_OUT: usize = 16;

fn dataset() -> Dataset {
    let model = sim::model::ModelSpec::oc4_coarse()
        .build(0.0, 10, None)
        .unwrap();
    let sea = SeaInput::default();
    let cases = proto::doe::full_factorial_grid(LEVELS);
    let traces: Vec<proto::Trace> = cases
        .par_iter()
        .map(|c| {
            simulate(
                &model,
                &c.reductions,
                &sea,
                &IntegrationParameters::new(DURATION_S, 0.05),
            )
            .unwrap()
        })
        .collect();
    let labels: Vec<[f64; 3]> = cases.iter().map(|c| c.reductions.as_fractions()).collect();
    Dataset::from_traces(&traces, &labels).unwrap()
}

#[test]
fn a_small_physics_dataset_trains_to_r2_above_0_9_per_line() {
    let start = std::time::Instant::now();
    let data = dataset();
    let simulated = start.elapsed().as_secs_f64();
    let (train, held_out) = train_validation_split(data.len(), HELD_OUT, 3).unwrap();
    let config = TrainConfig {
        learning_rate: 1e-3,
        batch_size: 8,
        epochs: 120,
        ..TrainConfig::default()
    };
    let trained = fit(&data, &train, &held_out, &config, Checkpoints::None, |_| {
        true
    })
    .unwrap();
    let (m, _) = score(
        &trained.model,
        &trained.normalisation,
        &data,
        &held_out,
        &burn::tensor::Device::flex(),
    );
    eprintln!(
        "simulated {} cases in {simulated:.1} s, trained {} epochs in {:.1} s; best epoch {}; held-out {m:?}",
        data.len(),
        config.epochs,
        start.elapsed().as_secs_f64() - simulated,
        trained.best_epoch
    );
    for (l, s) in m.lines.iter().enumerate() {
        assert!(
            s.r2 >= 0.9,
            "line {}: R² {:.3} (MAE {:.2} %)",
            l + 1,
            s.r2,
            s.mae
        );
    }
}

#[test]
fn the_cli_trains_from_a_dataset_folder_tests_on_lhs_and_predicts_a_trace() {
    // A dataset folder as the coordinator exports it: 27 grid + 6 LHS cases of 30 s.
    use train::dataset_dir::{DatasetCase, write};
    let model = sim::model::ModelSpec::oc4_coarse()
        .build(0.0, 10, None)
        .unwrap();
    let sea = SeaInput::default();
    let mut cases = proto::doe::full_factorial_grid(3);
    cases.extend(proto::doe::latin_hypercube(6, 9));
    let entries: Vec<(DatasetCase, proto::Trace)> = cases
        .par_iter()
        .enumerate()
        .map(|(id, c)| {
            let trace = simulate(
                &model,
                &c.reductions,
                &sea,
                &IntegrationParameters::new(30.0, 0.05),
            )
            .unwrap();
            (
                DatasetCase {
                    id: id as i64,
                    kind: c.kind,
                    index: c.index,
                    reductions: c.reductions.as_fractions(),
                    wave_seed: None,
                    sea_state: None,
                    trace: format!("traces/{id}.mftr"),
                },
                trace,
            )
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("moorfarm-train-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    write(&dir.join("data"), &entries).unwrap();
    let run = dir.join("run");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_train"))
        .args([
            "fit",
            "--epochs",
            "3",
            "--batch",
            "8",
            "--lr",
            "0.001",
            "--validation",
            "5",
        ])
        .arg("--dataset")
        .arg(dir.join("data"))
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Not a terminal: progress as plain lines, the first and the last epoch at least.
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(said.contains("fit: 1/3 epochs (at most) (33 %)"), "{said}");
    assert!(said.contains("fit: 3/3 epochs (at most) (100 %)"), "{said}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        summary["test_lhs"]["overall"]["mse"]
            .as_f64()
            .unwrap()
            .is_finite()
    );
    for f in [
        "config.json",
        "normalisation.json",
        "history.json",
        "metrics.json",
        "predictions.json",
        "best/weights.bin",
        "last/manifest.json",
    ] {
        assert!(run.join(f).exists(), "{f} missing");
    }
    let predictions: Vec<serde_json::Value> =
        serde_json::from_slice(&std::fs::read(run.join("predictions.json")).unwrap()).unwrap();
    assert_eq!(predictions.len(), 6);
    // The trained network scored on the whole folder, with progress over its records.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_train"))
        .args(["evaluate", "--cases", "all", "--model"])
        .arg(&run)
        .arg("--dataset")
        .arg(dir.join("data"))
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{said}");
    assert!(said.contains("evaluate: 33/33 records (100 %)"), "{said}");
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("| overall |"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let trace = dir.join("data").join(&entries[30].0.trace);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_train"))
        .args(["predict", "--json", "--model"])
        .arg(&run)
        .arg("--trace")
        .arg(&trace)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let p: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(p["reductions"].as_array().unwrap().len(), 3);
    // Cross-validation path: 3 folds of the 27 grid cases, Table-3 layout printed.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_train"))
        .args(["cv", "--folds", "3", "--epochs", "2", "--batch", "8"])
        .arg("--dataset")
        .arg(dir.join("data"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        table.lines().filter(|l| l.starts_with("| ")).count(),
        1 + 3 + 1 + 1,
        "{table}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
