//! The `train` command line, for use without the coordinator.
//!
//! - `train fit --dataset DIR --out RUN [--epochs 600 --lr 0.01 --batch 32 --seed S --validation 200]`:
//!   trains on the grid cases (validation split held out for the best epoch), tests on
//!   the LHS cases, writes the run folder (see [`crate::artifacts`]).
//! - `train cv --dataset DIR --folds 5 [...] [--out cv.json]`: k-fold cross-validation
//!   over the grid cases, printed in the layout of the paper's Table 3.
//! - `train predict --model RUN --trace FILE [--json]`: the three reductions of a trace
//!   (binary `.bin`/`.mftr`, packed `.mftz` or CSV).
//! - `train evaluate --model RUN --dataset DIR [--cases lhs|grid|all] [--json]`: a
//!   trained model's scores on another dataset's cases (e.g. `coordinator export
//!   --format dir` of a campaign in other wave trains).
//! - `train monitor --model RUN --trace LONG [--window S --step 300] [--json]`: a
//!   physics identifier on every window of a long record, and each line's onset.
//! - `train physics --dataset DIR --out RUN [--calibration 200 --seed S --model-spec
//!   FILE.toml]`: the physics-guided identifier ([`crate::physics`]): trains on the
//!   grid cases, calibrates its intervals on held-out damage states, tests on the LHS
//!   cases. `predict` and `evaluate` recognise its run folder (`identifier.json`) and
//!   add the 90 % intervals, the verdict and the out-of-distribution flag.
//!
//! `--sensor perfect|default|FILE.json` (with `--sensor-seed S`) reads every record of
//! a dataset through modelled instruments (docs/sensors.md) for `fit`, `cv`,
//! `physics` and `evaluate`, as a training request's `sensor` does in the coordinator,
//! and the trace of `predict` (a simulated record measured as the model was trained).

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};
use proto::CaseKind;
use sim::progress::Progress;

use crate::artifacts::{load_trained, write_json};
use crate::fit::{TrainConfig, predict};

/// Command line.
#[derive(Debug, Parser)]
#[command(
    name = "train",
    version,
    about = "moorfarm CNN: train, cross-validate, predict"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Backend: flex (CPU), or cuda, cuda:N, wgpu in builds with that feature.
    #[arg(long, global = true, env = crate::device::DEVICE_ENV, default_value = "flex")]
    device: String,
    /// The instruments the dataset's records are read through (docs/sensors.md):
    /// `perfect` (the simulated truth), `default` (the documented sensor model), or a
    /// JSON file of a sensor model.
    #[arg(long, global = true, default_value = "perfect")]
    sensor: String,
    /// Seed of the instruments' errors (each record's own from it and the case).
    #[arg(long = "sensor-seed", global = true, default_value_t = proto::training::DEFAULT_SENSOR_SEED)]
    sensor_seed: u64,
}

/// The sensor model `--sensor` names (`None`: perfect instruments).
fn sensor_model(name: &str) -> anyhow::Result<Option<proto::sensor::SensorModel>> {
    let model = match name {
        "perfect" => return Ok(None),
        "default" => proto::sensor::SensorModel::default(),
        path => {
            let text = std::fs::read_to_string(path).with_context(|| format!("--sensor {path}"))?;
            serde_json::from_str(&text)
                .with_context(|| format!("--sensor {path}: not a sensor model"))?
        }
    };
    model
        .validate("--sensor ")
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(Some(model))
}

#[derive(Debug, clap::Args)]
struct Hyper {
    /// Epochs.
    #[arg(long, default_value_t = crate::fit::PAPER_EPOCHS)]
    epochs: usize,
    /// Adam learning rate.
    #[arg(long, default_value_t = crate::fit::PAPER_LEARNING_RATE)]
    lr: f64,
    /// Batch size.
    #[arg(long, default_value_t = crate::fit::PAPER_BATCH_SIZE)]
    batch: usize,
    /// Seed of initialisation, shuffles and splits.
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    /// Stop after this many epochs without a better validation loss (0: never, as the
    /// paper).
    #[arg(long, default_value_t = 0)]
    early_stop: usize,
    /// Halve the learning rate after this many epochs without a better validation
    /// loss (0: constant, as the paper).
    #[arg(long, default_value_t = 0)]
    plateau: usize,
}

impl Hyper {
    fn config(&self) -> TrainConfig {
        TrainConfig {
            learning_rate: self.lr,
            batch_size: self.batch,
            epochs: self.epochs,
            seed: self.seed,
            early_stopping_patience: self.early_stop,
            plateau_patience: self.plateau,
            ..TrainConfig::default()
        }
    }
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Train on the grid cases and test on the LHS cases.
    #[command(
        after_help = "Examples:\n  train fit --dataset dataset --out run\n  train fit --dataset dataset --out run --epochs 200 --lr 0.001 --early-stop 30 --plateau 10"
    )]
    Fit {
        /// Dataset folder (cases.json + traces/).
        #[arg(long)]
        dataset: PathBuf,
        /// Run folder to write.
        #[arg(long)]
        out: PathBuf,
        /// Grid cases held out for validation (paper: 200 of 1,000).
        #[arg(long, default_value_t = 200)]
        validation: usize,
        #[command(flatten)]
        hyper: Hyper,
    },
    /// k-fold cross-validation over the grid cases.
    #[command(
        after_help = "Examples:\n  train cv --dataset dataset --folds 5\n  train cv --dataset dataset --folds 5 --epochs 40 --dir cv --out cv.json"
    )]
    Cv {
        /// Dataset folder.
        #[arg(long)]
        dataset: PathBuf,
        /// Folds.
        #[arg(long, default_value_t = 5)]
        folds: usize,
        /// Folds trained at once (default: one per core on the CPU, one on a GPU).
        #[arg(long)]
        concurrent_folds: Option<usize>,
        /// Write the result as JSON here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Keep each fold's checkpoints, model, history and result in this folder; run
        /// again with the same folder to resume an interrupted cross-validation.
        #[arg(long)]
        dir: Option<PathBuf>,
        #[command(flatten)]
        hyper: Hyper,
    },
    /// Score a trained model on the cases of a dataset folder.
    #[command(
        after_help = "Examples:\n  train evaluate --model run --dataset other-dataset\n  train evaluate --model run --dataset other-dataset --cases all --json"
    )]
    Evaluate {
        /// Run folder of `train fit` (or of a coordinator training run).
        #[arg(long)]
        model: PathBuf,
        /// Dataset folder (`coordinator export --format dir`).
        #[arg(long)]
        dataset: PathBuf,
        /// Which cases.
        #[arg(long, value_enum, default_value_t = Cases::Lhs)]
        cases: Cases,
        /// Print JSON (metrics and per-case predictions).
        #[arg(long)]
        json: bool,
    },
    /// Train the physics-guided identifier (per-line signatures + a Gaussian process
    /// per line, calibrated 90 % intervals) on the grid cases; calibrate on part of the
    /// LHS cases (or of the grid's, `--calibrate-on grid`), test on the other LHS cases.
    #[command(
        after_help = "Examples:\n  train physics --dataset dataset --out physics-run\n  train physics --dataset dataset --out physics-run --sensor default"
    )]
    Physics {
        /// Dataset folder (cases.json + traces/).
        #[arg(long)]
        dataset: PathBuf,
        /// Run folder to write.
        #[arg(long)]
        out: PathBuf,
        /// Cases (whole damage states) held out to calibrate the intervals: LHS cases,
        /// or grid cases with `--calibrate-on grid`.
        #[arg(long, default_value_t = 200)]
        calibration: usize,
        /// Which held-out cases calibrate: `lhs` (between the grid's levels, as the
        /// platform meets them) or `grid`.
        #[arg(long = "calibrate-on", value_parser = snake_case::<proto::identification::CalibrationSet>, default_value = "lhs")]
        calibrate_on: proto::identification::CalibrationSet,
        /// Seed of the calibration split.
        #[arg(long, default_value_t = 2024)]
        seed: u64,
        /// The floating system's model file (TOML; default: the OC4 system) for the
        /// lines' geometry.
        #[arg(long = "model-spec")]
        model_spec: Option<PathBuf>,
        /// Iterations of the GPs' likelihood climb.
        #[arg(long, default_value_t = crate::physics::gp::FitConfig::default().iterations)]
        iterations: usize,
        /// Leave out the extended sea descriptors (offset variance and coherence per
        /// band).
        #[arg(long)]
        basic_features: bool,
        /// How tension per unit motion is read per band (`siso` with
        /// `--basic-features` and `--target reduction`: docs/identification.md's data
        /// point).
        #[arg(long, value_parser = snake_case::<crate::physics::features::Transfer>, default_value = "mimo")]
        transfer: crate::physics::features::Transfer,
        /// The scale the GPs regress on.
        #[arg(long, value_parser = snake_case::<crate::physics::identifier::Target>, default_value = "log_stiffness")]
        target: crate::physics::identifier::Target,
        /// Leave out the quasi-static signature (mean tension and offsets), which the
        /// instruments' constant biases shift.
        #[arg(long)]
        no_quasi_static: bool,
        /// The whole configuration as JSON (`PhysicsConfig`: features, gp, target;
        /// missing fields take their defaults); the flags above are then ignored.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Reference every record to a platform's commissioning record: a dataset
        /// folder of intact records in seas of the envelope (a campaign with
        /// `grid_levels` 1). Each record becomes a platform whose instruments'
        /// constant offsets it shares with the commissioning record it is paired
        /// with (docs/identification.md).
        #[arg(long)]
        commissioning: Option<PathBuf>,
        /// Commissioning records per platform, averaged into its baseline.
        #[arg(long, default_value_t = crate::physics::commissioning::DEFAULT_RECORDS_PER_PLATFORM)]
        commissioning_records: usize,
    },
    /// Identify a long record window by window (a physics identifier's run folder):
    /// when did a line start to lose stiffness?
    #[command(
        after_help = "Examples:\n  train monitor --model models/field-physics --trace long.mftr --window 900 --step 300"
    )]
    Monitor {
        /// Run folder of `train physics` (or `models/NAME`).
        #[arg(long)]
        model: PathBuf,
        /// The long record (.bin/.mftr binary, packed .mftz or CSV).
        #[arg(long)]
        trace: PathBuf,
        /// Window length [s] (default: the identifier's training record length).
        #[arg(long)]
        window: Option<f64>,
        /// Seconds between window starts.
        #[arg(long, default_value_t = 300.0)]
        step: f64,
        /// Print JSON (every window, and each line's onset).
        #[arg(long)]
        json: bool,
        /// The platform's commissioning records (repeat the flag for several), for
        /// an identifier referenced to commissioning (default: the record's first
        /// window).
        #[arg(long)]
        commissioning: Vec<PathBuf>,
    },
    /// Predict the reductions of one trace.
    #[command(
        after_help = "Examples:\n  train predict --model run --trace trace.bin\n  train predict --model models/field-physics --trace models/field-physics/example.mftr --sensor default --json"
    )]
    Predict {
        /// Run folder of `train fit`.
        #[arg(long)]
        model: PathBuf,
        /// Trace file (.bin/.mftr binary, a packed .mftz trace, else CSV).
        #[arg(long)]
        trace: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// The platform's commissioning records (intact lines, the same instruments;
        /// repeat the flag for several), which an identifier referenced to
        /// commissioning needs.
        #[arg(long)]
        commissioning: Vec<PathBuf>,
    },
}

/// Which cases of a dataset `train evaluate` scores.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Cases {
    /// The Latin-hypercube (test) cases.
    Lhs,
    /// The grid cases.
    Grid,
    /// Every case.
    All,
}

/// Entry point of the `train` binary.
///
/// # Errors
/// Bad input or a failed run.
pub fn main() -> anyhow::Result<()> {
    crate::alloc::one_arena();
    let cli = Cli::parse();
    crate::device::select(cli.device.parse()?)?;
    let sensor = sensor_model(&cli.sensor)?;
    let read = |dir: &std::path::Path| {
        crate::dataset_dir::read_through(dir, sensor.as_ref().map(|s| (s, cli.sensor_seed)))
            .context("dataset")
    };
    match cli.command {
        Command::Fit {
            dataset,
            out,
            validation,
            hyper,
        } => {
            let (data, cases) = read(&dataset)?;
            let config = hyper.config();
            // The ETA is to the epoch budget: early stopping may end sooner.
            let progress = Progress::new("fit", "epochs (at most)", config.epochs as u64);
            let (_, summary, _) = crate::run::run(&data, &cases, &config, validation, &out, |r| {
                progress.set(
                    r.epoch as u64,
                    &format!(
                        "train {:.4}, validation {:.4} %² ({:.1} s)",
                        r.train_loss, r.validation_loss, r.seconds
                    ),
                );
                true
            })?;
            progress.finish();
            println!("{}", serde_json::to_string_pretty(&summary)?);
        }
        Command::Cv {
            dataset,
            folds,
            concurrent_folds,
            out,
            dir,
            hyper,
        } => {
            let (data, cases) = read(&dataset)?;
            let grid: Vec<usize> = (0..cases.len())
                .filter(|&i| cases[i].kind == CaseKind::Grid)
                .collect();
            let config = hyper.config();
            // Every fold's epochs against all folds' budget (folds train at once).
            let progress = Progress::new(
                "cv",
                "fold epochs (at most)",
                (folds * config.epochs) as u64,
            );
            let epochs_of_fold = std::sync::Mutex::new(vec![0u64; folds + 1]);
            let cv = crate::cv::cross_validate(
                &data,
                &grid,
                folds,
                &config,
                dir.as_deref(),
                crate::cv::concurrency(concurrent_folds, folds),
                |fold, r| {
                    let total = epochs_of_fold.lock().map_or(0, |mut e| {
                        if let Some(slot) = e.get_mut(fold) {
                            *slot = r.epoch as u64;
                        }
                        e.iter().sum()
                    });
                    progress.set(
                        total,
                        &format!(
                            "fold {fold} epoch {}: train {:.4}, selection {:.4} ({:.1} s)",
                            r.epoch, r.train_loss, r.validation_loss, r.seconds
                        ),
                    );
                    true
                },
                |f| {
                    progress.say(&format!(
                        "fold {}: overall R² {:.4}",
                        f.fold, f.metrics.overall.r2
                    ));
                },
            )?;
            progress.finish();
            print!("{}", crate::cv::table_3_markdown(&cv));
            if let Some(path) = out {
                write_json(&path, &cv)?;
            }
        }
        Command::Physics {
            dataset,
            out,
            calibration,
            calibrate_on,
            seed,
            model_spec,
            iterations,
            basic_features,
            transfer,
            target,
            no_quasi_static,
            config: config_file,
            commissioning,
            commissioning_records,
        } => {
            let lines = geometry(model_spec.as_deref())?;
            let mut config = crate::physics::PhysicsConfig::default();
            config.gp.iterations = iterations;
            config.features.extended = !basic_features;
            config.features.transfer = transfer;
            config.target = target;
            config.features.quasi_static = !no_quasi_static;
            config.calibrate_on = calibrate_on;
            config.features.commissioning = commissioning.is_some();
            if let Some(path) = config_file {
                config = crate::artifacts::read_json(&path).context("--config")?;
            }
            config.validate().context("--config")?;
            // Platforms: the records as simulated, read here beside their
            // commissioning records by instruments they share.
            let platforms = commissioning
                .as_deref()
                .map(|dir| {
                    crate::dataset_dir::read_traces(dir)
                        .context("--commissioning")
                        .map(|traces| crate::physics::commissioning::Commissioning { traces })
                })
                .transpose()?;
            let (data, cases) = if platforms.is_some() {
                crate::dataset_dir::read(&dataset).context("dataset")?
            } else {
                read(&dataset)?
            };
            let started = std::time::Instant::now();
            let inputs = crate::physics::run::RunInputs {
                data: &data,
                cases: &cases,
                config: &config,
                lines: &lines,
                calibration,
                seed,
                platforms: platforms.as_ref().map(|c| crate::physics::run::Platforms {
                    commissioning: c,
                    sensor: sensor.as_ref(),
                    sensor_seed: cli.sensor_seed,
                    records_per_platform: commissioning_records,
                }),
            };
            let stages = crate::physics::run::RUN_STAGES;
            let progress = Progress::new("physics", "stages", stages.len() as u64);
            let (_, summary, _) =
                crate::physics::run::run_reporting(&inputs, &out, &|stage| progress.inc(stage))?;
            progress.finish();
            eprintln!(
                "trained and scored in {:.1} s",
                started.elapsed().as_secs_f64()
            );
            println!("{}", serde_json::to_string_pretty(&summary)?);
        }
        Command::Evaluate {
            model,
            dataset,
            cases: which,
            json,
        } if model.join(crate::physics::run::IDENTIFIER_FILE).exists() => {
            let identifier = load_identifier(&model)?;
            let (data, cases) = read(&dataset)?;
            let ids = select(&cases, which)?;
            anyhow::ensure!(
                !identifier.needs_commissioning(),
                "this identifier is referenced to commissioning: score it with `train physics --commissioning`"
            );
            let progress = Progress::new("evaluate", "records", ids.len() as u64);
            let (m, predictions) = crate::physics::run::evaluate_reporting(
                &identifier,
                &data,
                &cases,
                &ids,
                None,
                &|| progress.inc(""),
            )?;
            progress.finish();
            print_evaluation(json, &m, &predictions);
        }
        Command::Evaluate {
            model,
            dataset,
            cases: which,
            json,
        } => {
            let trained = load_trained(&model).context("model")?;
            let (data, cases) = read(&dataset)?;
            let ids = select(&cases, which)?;
            let progress = Progress::new("evaluate", "records", ids.len() as u64);
            let (m, predictions) =
                crate::run::evaluate_reporting(&trained, &data, &cases, &ids, &|n| {
                    progress.add(n as u64, "")
                })?;
            progress.finish();
            print_evaluation(json, &m, &predictions);
        }
        Command::Monitor {
            model,
            trace,
            window,
            step,
            json,
            commissioning,
        } => {
            let identifier = load_identifier(&model)?;
            let (t, baseline) = measured_platform(
                &identifier,
                &trace,
                &commissioning,
                sensor.as_ref(),
                cli.sensor_seed,
            )?;
            let window =
                window.unwrap_or_else(|| crate::physics::monitor::default_window_s(&identifier));
            let channels: Vec<&[f32]> = t.channels.iter().map(Vec::as_slice).collect();
            let samples = channels.iter().map(|c| c.len()).min().unwrap_or(0);
            let progress = Progress::new(
                "monitor",
                "windows",
                crate::physics::monitor::window_count(samples, t.dt_s, window, step) as u64,
            );
            let windows = crate::physics::monitor::monitor_reporting(
                &identifier,
                &channels,
                baseline.as_ref(),
                t.dt_s,
                (window, step),
                &|_| progress.inc(""),
            )?;
            progress.finish();
            let report = crate::physics::monitor::report(windows, window, step);
            let (windows, onsets) = (&report.windows, &report.onset_s);
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                println!(
                    "| window [s] | line 1 [%] | line 2 [%] | line 3 [%] | verdict | out of distribution |\n|---|---|---|---|---|---|"
                );
                for w in windows {
                    let cell = |l: usize| {
                        let x = &w.identification.lines[l];
                        format!("{:.1} ({:.1}–{:.1})", x.percent, x.lower, x.upper)
                    };
                    println!(
                        "| {:.0}–{:.0} | {} | {} | {} | {} | {} |",
                        w.start_s,
                        w.end_s,
                        cell(0),
                        cell(1),
                        cell(2),
                        w.identification.verdict,
                        w.identification.out_of_distribution
                    );
                }
                for (l, o) in onsets.iter().enumerate() {
                    match o {
                        Some(s) => println!(
                            "line {}: damaged from the window starting at {s:.0} s",
                            l + 1
                        ),
                        None => println!("line {}: not damaged at the end of the record", l + 1),
                    }
                }
            }
        }
        Command::Predict {
            model,
            trace,
            json,
            commissioning,
        } if model.join(crate::physics::run::IDENTIFIER_FILE).exists() => {
            let identifier = load_identifier(&model)?;
            let (t, baseline) = measured_platform(
                &identifier,
                &trace,
                &commissioning,
                sensor.as_ref(),
                cli.sensor_seed,
            )?;
            let channels: Vec<&[f32]> = t.channels.iter().map(Vec::as_slice).collect();
            let id = identifier.identify(&channels, baseline.as_ref(), t.dt_s)?;
            if json {
                let answer = proto::training::Prediction::identified(&id);
                println!("{}", serde_json::to_string(&answer)?);
            } else {
                for (i, l) in id.lines.iter().enumerate() {
                    println!(
                        "line {}: {:.1} %  (90 %: {:.1} … {:.1})  P(damaged) {:.3}",
                        i + 1,
                        l.percent,
                        l.lower,
                        l.upper,
                        l.p_damaged
                    );
                }
                println!("verdict: {}", id.verdict);
                if id.out_of_distribution {
                    println!(
                        "out of distribution (score {:.2}): the record is unlike the training records",
                        id.ood_score
                    );
                }
            }
        }
        Command::Predict {
            model, trace, json, ..
        } => {
            let trained = load_trained(&model).context("model")?;
            let t = read_trace(&trace)?;
            let t = match sensor {
                Some(s) => s.apply(&t, cli.sensor_seed),
                None => t,
            };
            let p = predict(&trained, &t)?;
            if json {
                let answer = proto::training::Prediction::point(p);
                println!("{}", serde_json::to_string(&answer)?);
            } else {
                println!(
                    "line 1: {:.1} %   line 2: {:.1} %   line 3: {:.1} %",
                    p[0], p[1], p[2]
                );
            }
        }
    }
    Ok(())
}

/// A trace file: binary (`.bin`/`.mftr`), packed (`.mftz`) or CSV.
/// A record read through `sensor`, and (given commissioning records) its platform's
/// baseline: the commissioning records carry the record's constant instrument
/// offsets (one platform's instruments, drawn from the seed), each its own noise.
fn measured_platform(
    identifier: &crate::physics::Identifier,
    trace: &std::path::Path,
    commissioning: &[PathBuf],
    sensor: Option<&proto::sensor::SensorModel>,
    seed: u64,
) -> anyhow::Result<(proto::Trace, Option<proto::identification::Baseline>)> {
    let t = read_trace(trace)?;
    if commissioning.is_empty() {
        let t = match sensor {
            Some(s) => s.apply(&t, seed),
            None => t,
        };
        return Ok((t, None));
    }
    let records = commissioning
        .iter()
        .map(|p| read_trace(p).with_context(|| format!("--commissioning {}", p.display())))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let (t, records) = match sensor {
        Some(s) => {
            let biases = s.biases(&records[0], seed);
            let measured = records
                .iter()
                .enumerate()
                .map(|(k, r)| s.apply_with(r, seed ^ COMMISSIONING_NOISE_SALT ^ k as u64, &biases))
                .collect();
            (s.apply_with(&t, seed, &biases), measured)
        }
        None => (t, records),
    };
    let views: Vec<Vec<&[f32]>> = records
        .iter()
        .map(|r| r.channels.iter().map(Vec::as_slice).collect())
        .collect();
    let dt = records[0].dt_s;
    let baseline = identifier.baseline(&views, dt).context("--commissioning")?;
    Ok((t, Some(baseline)))
}

/// Separates a commissioning record's noise from its platform's record's.
const COMMISSIONING_NOISE_SALT: u64 = 0xC0_3315;

fn read_trace(trace: &std::path::Path) -> anyhow::Result<proto::Trace> {
    let bytes = std::fs::read(trace).with_context(|| trace.display().to_string())?;
    let binary = proto::packed::is_packed(&bytes)
        || matches!(
            trace.extension().and_then(|e| e.to_str()),
            Some("bin" | "mftr")
        );
    Ok(if binary {
        proto::Trace::from_bytes(&proto::trace_file::binary_of(bytes, trace)?)?
    } else {
        proto::Trace::from_csv(&String::from_utf8_lossy(&bytes))?
    })
}

/// The cases of `cases` that `which` names.
fn select(cases: &[crate::dataset_dir::DatasetCase], which: Cases) -> anyhow::Result<Vec<usize>> {
    let ids: Vec<usize> = (0..cases.len())
        .filter(|&i| match which {
            Cases::Lhs => cases[i].kind == CaseKind::Lhs,
            Cases::Grid => cases[i].kind == CaseKind::Grid,
            Cases::All => true,
        })
        .collect();
    anyhow::ensure!(!ids.is_empty(), "the dataset has no {which:?} case");
    Ok(ids)
}

/// Prints an evaluation: JSON (case count, metrics, per-case predictions) or the
/// scores' table.
fn print_evaluation(
    json: bool,
    m: &crate::metrics::Metrics,
    predictions: &[impl serde::Serialize],
) {
    if json {
        println!(
            "{}",
            serde_json::json!({"cases": predictions.len(), "metrics": m, "predictions": predictions})
        );
    } else {
        print_metrics(predictions.len(), m);
    }
}

/// Prints the scores as a Markdown table (and the intervals' where there are).
fn print_metrics(cases: usize, m: &crate::metrics::Metrics) {
    println!("{cases} cases");
    println!("| line | MSE [%²] | MAE [%] | R² |\n|---|---|---|---|");
    let rows = [
        ("1", &m.lines[0]),
        ("2", &m.lines[1]),
        ("3", &m.lines[2]),
        ("overall", &m.overall),
    ];
    for (name, s) in rows {
        println!("| {name} | {:.4} | {:.4} | {:.5} |", s.mse, s.mae, s.r2);
    }
    if let Some(u) = &m.uncertainty {
        println!(
            "90 % intervals: coverage {:.3} / {:.3} / {:.3}, mean width {:.2} / {:.2} / {:.2} points; out of distribution {:.1} %",
            u.coverage[0],
            u.coverage[1],
            u.coverage[2],
            u.mean_width[0],
            u.mean_width[1],
            u.mean_width[2],
            100.0 * u.out_of_distribution_share
        );
        if let Some(v) = &u.verdict {
            println!(
                "verdict: recall {:.1} % of lines ≥ 10 %, false alarms {:.1} % of lines < 5 %, {:.1} % of intact platforms called damaged",
                100.0 * v.recall,
                100.0 * v.false_alarm_rate,
                100.0 * v.platform_false_alarm_rate
            );
        }
    }
}

/// A value of a serde enum by its snake-case name (`mimo`, `log_stiffness`).
fn snake_case<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    serde_json::from_value(serde_json::Value::String(text.replace('-', "_")))
        .map_err(|e| e.to_string())
}

/// The lines' geometry of a model file (default: the OC4 system).
fn geometry(
    model_spec: Option<&std::path::Path>,
) -> anyhow::Result<Vec<crate::physics::LineGeometry>> {
    use sim::model::ModelFile;
    let spec = match model_spec {
        Some(path) => proto::model::ModelSpec::load(path)
            .map_err(|e| anyhow::anyhow!("--model-spec {}: {e}", path.display()))?,
        None => proto::model::ModelSpec::oc4(),
    };
    crate::physics::LineGeometry::of_model(&spec)
        .context("a line's anchor lies vertically below its fairlead")
}

/// A physics identifier from its run folder.
fn load_identifier(dir: &std::path::Path) -> anyhow::Result<crate::physics::Identifier> {
    let file: crate::physics::IdentifierFile =
        crate::artifacts::read_json(&dir.join(crate::physics::run::IDENTIFIER_FILE))
            .context("identifier")?;
    Ok(crate::physics::Identifier::from_file(file)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every subcommand's help ends with examples, and each example parses.
    #[test]
    fn every_subcommand_has_examples_that_parse() {
        use clap::CommandFactory as _;
        let problems = sim::help_examples::unparsed_examples(&Cli::command(), "train", |example| {
            Cli::try_parse_from(&example.args)
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
        assert!(problems.is_empty(), "{}", problems.join("\n"));
    }

    #[test]
    fn sensor_names_and_files() {
        assert_eq!(sensor_model("perfect").unwrap(), None);
        assert_eq!(
            sensor_model("default").unwrap(),
            Some(proto::sensor::SensorModel::default())
        );
        let dir = std::env::temp_dir().join(format!("train-sensor-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("s.json");
        std::fs::write(&file, r#"{"noise_fraction": 0.05}"#).unwrap();
        let read = sensor_model(file.to_str().unwrap()).unwrap().unwrap();
        assert_eq!(read.noise_fraction, 0.05);
        assert_eq!(
            read.tension_bias_fraction,
            proto::sensor::DEFAULT_TENSION_BIAS_FRACTION
        );
        std::fs::write(&file, r#"{"noise_fraction": -1}"#).unwrap();
        let bad = sensor_model(file.to_str().unwrap())
            .unwrap_err()
            .to_string();
        assert!(bad.contains("noise_fraction"), "{bad}");
        assert!(sensor_model("no/such/file.json").is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
