//! End to end on physics: a small dataset made by the simulation (4 levels per line,
//! 64 cases, 60 s records of the coarse OC4 model) trains the Table-2 network, which
//! then predicts held-out cases with R² ≥ 0.9 per line.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rayon::prelude::*;
use sim::platform::simulate::{SeaInput, simulate};
use train::data::{Dataset, train_validation_split};
use train::fit::{TrainConfig, fit, predict_cases};

/// Levels per line of the small grid.
const LEVELS: u32 = 4;
/// Record length [s] (1,201 samples at 0.05 s).
const DURATION_S: f64 = 60.0;
/// Held-out cases.
const HELD_OUT: usize = 16;

fn dataset() -> Dataset {
    let mut spec = sim::model::ModelSpec::oc4();
    spec.hull = sim::model::HullSpec::Oc4 { panel_size_m: 8.0 };
    spec.omega_step_rad_s = 0.1;
    spec.omega_count = 20;
    let model = spec.build(0.0, 10, None).unwrap();
    let sea = SeaInput::default();
    let cases = proto::doe::full_factorial_grid(LEVELS);
    let traces: Vec<proto::Trace> = cases
        .par_iter()
        .map(|c| simulate(&model, &c.reductions, &sea, DURATION_S, 0.05).unwrap())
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
    let trained = fit(&data, &train, &held_out, &config, None, |_| {}).unwrap();
    let inputs: Vec<Vec<f32>> = data
        .examples
        .iter()
        .map(|e| trained.normalisation.apply(&e.input, data.samples))
        .collect();
    let predicted = predict_cases(
        &trained.model,
        &inputs,
        &data,
        &held_out,
        16,
        &burn::tensor::Device::flex(),
    );
    let actual: Vec<[f32; 3]> = held_out.iter().map(|&i| data.examples[i].label).collect();
    let m = train::metrics::metrics(&actual, &predicted);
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
