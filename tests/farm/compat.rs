//! Data written before the typed contract still loads.
//!
//! `tests/fixtures/pre-typed-contract/` is what the smoke preset left behind with the
//! code of commit a8d3401, before the training run's request, history and metrics and
//! a campaign's model became typed (`proto::training`): the SQLite database (schema,
//! campaign spec, cases, the hydrodynamic payload, a finished training run with its
//! cross-validation), the packed traces of its data directory and the trained model's
//! folder (without its resume checkpoints). Everything must read into today's types,
//! pass the start-up audit, and the model must predict what it predicted then.

use std::path::Path;

use proto::api::CaseStatus;
use proto::training::TrainingStatus;

use super::Scratch;

/// The fixture folder.
fn fixture() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pre-typed-contract")
}

/// Copies `from` into `to`, recursively (the store writes beside its database).
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// Largest difference tolerated between today's and the recorded prediction [%]: the
/// same weights and kernels give the same numbers; this leaves room for a summation
/// order that may change with the thread count.
const PREDICTION_TOL_PERCENT: f32 = 1e-3;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_campaign_database_its_traces_and_its_model_from_before_the_typed_contract_load() {
    let scratch = Scratch::new("compat");
    copy_dir(&fixture(), &scratch.0);
    let data_dir = scratch.0.join("moorfarm-data");
    let store = coordinator::store::Store::open(&scratch.0.join("moorfarm.db"), &data_dir)
        .await
        .unwrap();

    // The campaign and every case, typed.
    let campaign = store.campaign(1).await.unwrap().expect("campaign 1");
    assert_eq!(campaign.counts.done, 31, "{:?}", campaign.counts);
    assert_eq!(campaign.hydro, proto::api::HydroStatus::Ready);
    assert!(campaign.spec.model.is_some(), "the stored model spec");
    let cases = store.all_cases(1, Some(CaseStatus::Done)).await.unwrap();
    assert_eq!(cases.len(), 31);

    // Every stored trace passes the start-up audit and reads back.
    let audit = store.audit_traces().await.unwrap();
    assert_eq!(audit.checked, 31);
    assert!(audit.requeued.is_empty(), "{:?}", audit.requeued);
    assert!(
        audit.orphans_deleted.is_empty(),
        "{:?}",
        audit.orphans_deleted
    );
    let done = store.done_cases(1).await.unwrap();
    let trace = proto::trace_file::read(Path::new(&done[0].trace)).unwrap();
    assert_eq!(trace.channels.len(), proto::trace::CHANNELS);
    assert_eq!(trace.len(), campaign.spec.settings.sample_count());

    // The finished training run, typed: request, history, metrics with the CV.
    let run = store.training_run(1).await.unwrap().expect("run 1");
    assert_eq!(run.status, TrainingStatus::Done);
    assert_eq!(run.request.cross_validation_folds, 2);
    // The history moved from a JSON column to a row per epoch (migration 0004).
    let history = store.training_history(1, 0, 10_000).await.unwrap();
    assert_eq!(history.len(), run.request.config.epochs);
    assert_eq!(
        history.iter().map(|r| r.epoch).collect::<Vec<_>>(),
        (1..=run.request.config.epochs).collect::<Vec<_>>()
    );
    assert_eq!(run.last_epoch, history.last().copied());
    let metrics = run.metrics.as_ref().expect("metrics");
    assert!(metrics.run.test_lhs.is_some());
    let cv = metrics
        .cross_validation
        .as_ref()
        .and_then(proto::training::CrossValidationState::complete)
        .expect("a finished cross-validation");
    assert_eq!(cv.folds.len(), 2);
    // Written back, the typed metrics are the stored JSON.
    let stored: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(data_dir.join("runs/1/metrics.json")).unwrap(),
    )
    .unwrap();
    let main_fit = serde_json::to_value(&metrics.run).unwrap();
    assert_eq!(main_fit, stored, "metrics.json is the main fit's scores");

    // The model loads and predicts the LHS cases as it did.
    let trained = train::artifacts::load_trained(&data_dir.join("runs/1")).unwrap();
    let recorded: Vec<proto::training::CasePrediction> =
        train::artifacts::read_json(&data_dir.join("runs/1/predictions.json")).unwrap();
    assert!(!recorded.is_empty());
    for p in &recorded {
        let case = done
            .iter()
            .find(|c| c.id == p.id)
            .expect("the case's trace");
        let trace = proto::trace_file::read(Path::new(&case.trace)).unwrap();
        let now = train::fit::predict(&trained, &trace).unwrap();
        for (a, b) in now.iter().zip(&p.predicted_percent) {
            assert!(
                (a - b).abs() < PREDICTION_TOL_PERCENT,
                "case {}: {now:?} vs {:?}",
                p.id,
                p.predicted_percent
            );
        }
    }
    store.close().await;
}
