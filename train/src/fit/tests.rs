//! The loop's behaviour on tiny datasets: schedule, resume, early stopping, overfitting
//! and saved weights.

use super::*;
use crate::data::Dataset;

/// Four random traces of 40 samples with labels far from zero.
fn tiny() -> Dataset {
    crate::data::random_dataset(4, 40)
}

#[test]
fn the_schedule_halves_the_rate_on_a_plateau_and_stops_after_its_patience() {
    let config = TrainConfig {
        learning_rate: 0.01,
        plateau_patience: 2,
        early_stopping_patience: 5,
        ..TrainConfig::default()
    };
    let mut s = Schedule::new(&config);
    let losses = [5.0, 4.0, 4.5, 4.2, 3.9, 4.0, 4.0, 4.0, 4.0, 4.0];
    let steps: Vec<ScheduleStep> = losses.iter().map(|&l| s.after_epoch(l)).collect();
    let improved: Vec<bool> = steps.iter().map(|x| x.improved).collect();
    assert_eq!(
        improved,
        [
            true, true, false, false, true, false, false, false, false, false
        ]
    );
    // Plateaus of 2 epochs after epochs 4 (→ 0.005), 7 and 9 (→ 0.00125).
    assert!(
        (s.learning_rate - 0.00125).abs() < 1e-12,
        "{}",
        s.learning_rate
    );
    // Five epochs without improvement after epoch 5: stop at epoch 10, not before.
    assert!(steps[..9].iter().all(|x| !x.stop));
    assert!(steps[9].stop);
    // The paper's constant schedule never changes the rate nor stops.
    let mut paper = Schedule::new(&TrainConfig::default());
    for _ in 0..100 {
        assert!(!paper.after_epoch(1.0).stop);
    }
    assert_eq!(paper.learning_rate, PAPER_LEARNING_RATE);
}

#[test]
fn an_interrupted_run_resumed_from_its_checkpoint_ends_as_an_uninterrupted_one() {
    let data = tiny();
    let config = TrainConfig {
        learning_rate: 3e-3,
        batch_size: 2,
        epochs: 6,
        plateau_patience: 2,
        ..TrainConfig::default()
    };
    let dir = std::env::temp_dir().join(format!(
        "moorfarm-resume-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let straight = fit(
        &data,
        &[0, 1, 2],
        &[3],
        &config,
        Checkpoints::Fresh(&dir.join("a")),
        |_| true,
    )
    .unwrap();
    // Stopped after epoch 3 (as a cancel or a crash would leave it), then resumed.
    let b = dir.join("b");
    let stopped = fit(
        &data,
        &[0, 1, 2],
        &[3],
        &config,
        Checkpoints::Fresh(&b),
        |r| r.epoch < 3,
    );
    assert!(matches!(stopped, Err(FitError::Cancelled(3))));
    // As if killed between the two renames of the checkpoint swap.
    std::fs::rename(b.join("last"), b.join("last.old")).unwrap();
    assert_eq!(checkpoint_history(&b).len(), 3);
    let mut seen = Vec::new();
    let resumed = fit(
        &data,
        &[0, 1, 2],
        &[3],
        &config,
        Checkpoints::Resume(&b),
        |r| {
            seen.push(r.epoch);
            true
        },
    )
    .unwrap();
    assert_eq!(seen, [4, 5, 6], "only the missing epochs run");
    let losses = |t: &Trained| {
        t.history
            .iter()
            .map(|r| (r.epoch, r.train_loss, r.validation_loss, r.learning_rate))
            .collect::<Vec<_>>()
    };
    // Adam's moments and the schedule were restored: the same numbers, not just close.
    assert_eq!(losses(&resumed), losses(&straight));
    assert_eq!(resumed.best_epoch, straight.best_epoch);
    let w = |t: &Trained| {
        t.model
            .tensors()
            .into_iter()
            .flat_map(|t| t.2)
            .collect::<Vec<f32>>()
    };
    assert_eq!(w(&resumed), w(&straight));
    // Other hyper-parameters cannot resume it.
    let other = TrainConfig {
        learning_rate: 1e-2,
        ..config.clone()
    };
    assert!(
        fit(
            &data,
            &[0, 1, 2],
            &[3],
            &other,
            Checkpoints::Resume(&b),
            |_| true
        )
        .is_err()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn early_stopping_ends_training_before_the_epoch_budget() {
    let data = tiny();
    let config = TrainConfig {
        learning_rate: 1e-12,
        batch_size: 4,
        epochs: 50,
        early_stopping_patience: 3,
        ..TrainConfig::default()
    };
    // A vanishing rate cannot improve the validation loss for long.
    let trained = fit(&data, &[0, 1, 2], &[3], &config, Checkpoints::None, |_| {
        true
    })
    .unwrap();
    assert!(trained.history.len() < 50, "{}", trained.history.len());
    assert_eq!(trained.history.len(), trained.best_epoch + 3);
}

#[test]
fn a_tiny_network_overfits_a_tiny_batch() {
    let data = tiny();
    let all = [0, 1, 2, 3];
    let config = TrainConfig {
        learning_rate: 3e-3,
        batch_size: 4,
        epochs: 300,
        ..TrainConfig::default()
    };
    let trained = fit(&data, &all, &all, &config, Checkpoints::None, |_| true).unwrap();
    let first = trained.history[0].train_loss;
    let best = trained.history[trained.best_epoch - 1].validation_loss;
    assert!(first > 500.0, "initial loss {first}");
    assert!(best < 1e-2 * first, "loss {first} → {best}");
    // The kept model is the best epoch's, and predicts its training cases.
    let p = predict(
        &trained,
        &proto::Trace {
            dt_s: 0.05,
            channels: data.examples[2]
                .input
                .chunks(40)
                .map(<[f32]>::to_vec)
                .collect(),
        },
    )
    .unwrap();
    assert!(
        (p[0] - 20.0).abs() < 3.0 && (p[1] - 50.0).abs() < 3.0,
        "{p:?}"
    );
}

#[test]
fn weights_saved_up_to_the_instant_between_the_renames_load_as_the_new_ones() {
    // A save killed after the weights' rename and before the manifest's leaves the new
    // weights, the old manifest and the new one in `manifest.json.tmp`: loading takes
    // the new pair (and finishes the save); a torn weights file is still refused.
    let device = crate::device::inference().unwrap();
    let dir = std::env::temp_dir().join(format!("moorfarm-torn-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let old = crate::model::Cnn::new(40, &device);
    let new = crate::model::Cnn::new(40, &device);
    assert_ne!(old.tensors(), new.tensors());
    crate::artifacts::save_weights(&old, &dir).unwrap();
    let staged = dir.join("staged");
    crate::artifacts::save_weights(&new, &staged).unwrap();
    std::fs::copy(staged.join("weights.bin"), dir.join("weights.bin")).unwrap();
    std::fs::copy(staged.join("manifest.json"), dir.join("manifest.json.tmp")).unwrap();
    let loaded = crate::artifacts::load_weights(&dir, 40, &device).unwrap();
    assert_eq!(loaded.tensors(), new.tensors());
    assert!(
        !dir.join("manifest.json.tmp").exists(),
        "the save was finished"
    );
    let back = crate::artifacts::load_weights(&dir, 40, &device).unwrap();
    assert_eq!(back.tensors(), new.tensors());
    // Weights that match neither manifest: the checksum error, as before.
    let mut bytes = std::fs::read(dir.join("weights.bin")).unwrap();
    bytes[0] ^= 1;
    std::fs::write(dir.join("weights.bin"), &bytes).unwrap();
    std::fs::copy(staged.join("manifest.json"), dir.join("manifest.json.tmp")).unwrap();
    let err = crate::artifacts::load_weights(&dir, 40, &device).unwrap_err();
    assert!(err.to_string().contains("checksum mismatch"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn saved_weights_predict_the_same() {
    let data = tiny();
    let config = TrainConfig {
        epochs: 2,
        batch_size: 2,
        ..TrainConfig::default()
    };
    let dir = std::env::temp_dir().join(format!("moorfarm-train-{}", std::process::id()));
    let trained = fit(
        &data,
        &[0, 1, 2],
        &[3],
        &config,
        Checkpoints::Fresh(&dir),
        |_| true,
    )
    .unwrap();
    crate::artifacts::save_config(
        &dir,
        &crate::artifacts::RunConfig {
            train: config,
            samples: 40,
            train_cases: 3,
            validation_cases: 1,
        },
    )
    .unwrap();
    crate::artifacts::save_trained(&dir, &trained).unwrap();
    let back = crate::artifacts::load_trained(&dir).unwrap();
    let trace = proto::Trace {
        dt_s: 0.05,
        channels: data.examples[3]
            .input
            .chunks(40)
            .map(<[f32]>::to_vec)
            .collect(),
    };
    assert_eq!(
        predict(&trained, &trace).unwrap(),
        predict(&back, &trace).unwrap()
    );
    assert!(dir.join("last/weights.bin").exists());
    // Wrong length: a clear error.
    let short = proto::Trace {
        dt_s: 0.05,
        channels: vec![vec![0.0; 30]; 9],
    };
    assert!(predict(&back, &short).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_cpu_engine_trains_as_burns_autodiff_does() {
    use train_loop::{Engine, fit_from};
    let data = tiny();
    let (train, validation) = ([0, 1, 2], [3]);
    let config = TrainConfig {
        learning_rate: 3e-3,
        batch_size: 2,
        epochs: 8,
        ..TrainConfig::default()
    };
    let run = |engine: Engine| {
        fit_from(
            &data,
            &train,
            &validation,
            &config,
            Checkpoints::None,
            engine,
            |_| true,
        )
        .unwrap()
    };
    let native = run(Engine::Native);
    let burn = run(Engine::Burn);
    // Gradients equal to ~1e-6 of their scale and the same Adam arithmetic
    // (crate::native's tests); over 8 epochs of 2 steps the rounding differences grow
    // but stay far below the loss's change per epoch (a wrong gradient or update
    // changes the first epoch's loss already).
    for (a, b) in native.history.iter().zip(&burn.history) {
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
        assert!(
            rel(a.train_loss, b.train_loss) < 1e-4,
            "epoch {}: {a:?} vs {b:?}",
            a.epoch
        );
        assert!(
            rel(a.validation_loss, b.validation_loss) < 1e-4,
            "epoch {}: {a:?} vs {b:?}",
            a.epoch
        );
    }
    assert_eq!(native.history.len(), burn.history.len());
    let first = burn.history[0].train_loss;
    let last = burn.history[burn.history.len() - 1].train_loss;
    assert!(last < 0.9 * first, "it learns: {first} → {last}");
}

#[test]
fn a_cpu_checkpoint_is_not_resumed_by_the_other_engine() {
    use train_loop::{Engine, fit_from};
    let data = tiny();
    let config = TrainConfig {
        batch_size: 2,
        epochs: 2,
        ..TrainConfig::default()
    };
    let dir = std::env::temp_dir().join(format!(
        "moorfarm-engine-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    // Cancelled after its first epoch, whose checkpoint is written.
    let _ = fit_from(
        &data,
        &[0, 1, 2],
        &[3],
        &config,
        Checkpoints::Fresh(&dir),
        Engine::Native,
        |_| false,
    );
    let err = fit_from(
        &data,
        &[0, 1, 2],
        &[3],
        &config,
        Checkpoints::Resume(&dir),
        Engine::Burn,
        |_| true,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("written by a training on the CPU"), "{err}");
    assert!(err.contains("MOORFARM_DEVICE=flex"), "{err}");
    // The same engine resumes it.
    let done = fit_from(
        &data,
        &[0, 1, 2],
        &[3],
        &config,
        Checkpoints::Resume(&dir),
        Engine::Native,
        |_| true,
    )
    .unwrap();
    assert_eq!(done.history.len(), 2);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_checkpoint_of_burns_engine_resumes_on_the_cpu_with_it() {
    use train_loop::{Engine, fit_from};
    let data = tiny();
    let config = TrainConfig {
        batch_size: 2,
        epochs: 3,
        ..TrainConfig::default()
    };
    let dir = std::env::temp_dir().join(format!(
        "moorfarm-burn-resume-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let uninterrupted = fit_from(
        &data,
        &[0, 1, 2],
        &[3],
        &config,
        Checkpoints::None,
        Engine::Burn,
        |_| true,
    )
    .unwrap();
    // Written by burn's engine (as every CPU training before the native one), cancelled
    // after its first epoch, then resumed where the CPU's engine is the default.
    let _ = fit_from(
        &data,
        &[0, 1, 2],
        &[3],
        &config,
        Checkpoints::Fresh(&dir),
        Engine::Burn,
        |_| false,
    );
    let resumed = fit_from(
        &data,
        &[0, 1, 2],
        &[3],
        &config,
        Checkpoints::Resume(&dir),
        Engine::Native,
        |_| true,
    )
    .unwrap();
    assert_eq!(resumed.history.len(), 3);
    // burn's engine went on from burn's Adam state: the run ends as the uninterrupted
    // one did (same engine, same steps).
    for (a, b) in resumed.history.iter().zip(&uninterrupted.history) {
        assert_eq!(a.train_loss, b.train_loss, "epoch {}", a.epoch);
    }
    let _ = std::fs::remove_dir_all(dir);
}
