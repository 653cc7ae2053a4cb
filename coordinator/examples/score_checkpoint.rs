//! Scores the best checkpoint of a training run that is still going on its held-out
//! validation cases and on the campaign's LHS cases, the way the finished run will be
//! scored (same split, same training-split standardisation), without disturbing it.
//!
//! `cargo run --release -p moorfarm-coordinator --example score_checkpoint -- DB DATA_DIR CAMPAIGN RUN`
//!
//! Reads the database (SQLite WAL allows a second reader process), the trace files and
//! `DATA_DIR/runs/RUN/best/`; prints MSE / MAE / R² per line and overall.

use std::path::PathBuf;

use anyhow::Context;
use coordinator::store::Store;

#[tokio::main(flavor = "current_thread")]
async fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(
        args.len() == 4,
        "usage: score_checkpoint DB DATA_DIR CAMPAIGN RUN"
    );
    let (db, data_dir) = (PathBuf::from(&args[0]), PathBuf::from(&args[1]));
    let (campaign, run): (i64, i64) = (args[2].parse()?, args[3].parse()?);
    let store = Store::open(&db, &data_dir).await?;
    let request = store
        .training_run(run)
        .await?
        .context("no such training run")?
        .request;
    let done = store.done_cases(campaign).await?;
    let mut traces = Vec::with_capacity(done.len());
    for c in &done {
        traces.push(proto::trace_file::read(std::path::Path::new(&c.trace))?);
    }
    let labels: Vec<[f64; 3]> = done.iter().map(|c| c.reductions).collect();
    let data = train::data::Dataset::from_traces(&traces, &labels)?;
    drop(traces);
    let grid: Vec<usize> = (0..done.len())
        .filter(|&i| done[i].kind == proto::CaseKind::Grid)
        .collect();
    let lhs: Vec<usize> = (0..done.len())
        .filter(|&i| done[i].kind == proto::CaseKind::Lhs)
        .collect();
    let validation = (grid.len() as f64 * request.validation_fraction).round() as usize;
    let (tr, va) =
        train::data::train_validation_split(grid.len(), validation, request.config.seed)?;
    let train_ids: Vec<usize> = tr.iter().map(|&k| grid[k]).collect();
    let val_ids: Vec<usize> = va.iter().map(|&k| grid[k]).collect();
    let normalisation = train::data::Normalisation::fit(&data, &train_ids);
    let device = train::device::inference()?;
    let best = data_dir.join("runs").join(run.to_string()).join("best");
    let model = train::artifacts::load_weights(&best, data.samples, &device)?;
    for (name, ids) in [("validation", &val_ids), ("LHS test", &lhs)] {
        let (m, _) = train::fit::score(&model, &normalisation, &data, ids, &device);
        println!(
            "{name} ({} cases): {}",
            ids.len(),
            serde_json::to_string(&m)?
        );
    }
    Ok(())
}
