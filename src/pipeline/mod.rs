//! `coordinator run`: the whole study on one machine in one command.
//!
//! 1. Starts the coordinator in-process (embedded SQLite, loopback unless `--listen`
//!    says otherwise) with tokens kept beside the database, so a rerun resumes.
//! 2. Creates the preset's campaign — or finds it in the database and resumes it.
//! 3. Starts local worker processes that join over HTTP exactly as remote ones do
//!    (remote workers may join too, with the printed worker token).
//! 4. Waits for the dataset, then starts (or follows, or reuses) the training run with
//!    cross-validation and the LHS test — and, in the field presets, the physics
//!    identifier's run beside it.
//! 5. Writes the report and the model into `--out`.
//!
//! Every step goes through the public HTTP API with the admin token; the report reads
//! the store directly (it is also served by `coordinator serve`).

mod local_workers;
pub mod preset;
mod progress;
mod tokens;

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context as _, bail};
use proto::api::{CampaignInfo, CampaignSpec, HydroStatus};

use coordinator::config::Config;
pub use preset::Preset;
use progress::{Mode, Progress};
use proto::training::{MAX_CV_FOLDS, TrainingRequest, TrainingRun, TrainingStatus, valid_folds};
use worker::client::Client;

/// How often the run polls the API for progress.
const POLL: Duration = Duration::from_millis(500);

/// Flags of `coordinator run`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Which setup (quick: minutes, not the paper's numbers; paper: the paper's study).
    #[arg(long, value_enum, default_value_t = Preset::Quick)]
    pub preset: Preset,
    /// Local worker processes (default: one per core; 0: remote workers only).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Concurrent cases per local worker.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// SQLite database (default: OUT/moorfarm.db); rerunning with it resumes.
    #[arg(long)]
    pub db: Option<PathBuf>,
    /// Report folder (default: moorfarm-PRESET).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Listen address; a public interface (e.g. 0.0.0.0:8080) lets remote workers join.
    #[arg(long, default_value = "127.0.0.1:0")]
    pub listen: SocketAddr,
    /// Worker token (default: generated once and kept in DB.tokens.json).
    #[arg(long, env = "MOORFARM_WORKER_TOKEN", hide_env_values = true)]
    pub worker_token: Option<String>,
    /// Admin token (default: generated once and kept in DB.tokens.json).
    #[arg(long, env = "MOORFARM_ADMIN_TOKEN", hide_env_values = true)]
    pub admin_token: Option<String>,
    /// No progress display: only the summary.
    #[arg(long)]
    pub quiet: bool,
    /// Keep serving the dashboard after the report is written, until Ctrl-C.
    #[arg(long)]
    pub keep_serving: bool,
    /// Each case in its own wave realisation (same sea state, other random phases)
    /// instead of the paper's one shared wave train: the detector must then find the
    /// damage in any wave train, and its LHS test is on wave trains it never saw.
    /// Another campaign (default folder moorfarm-PRESET-per-case-waves).
    #[arg(long)]
    pub per_case_waves: bool,
    /// Cross-validation folds after the main fit (default: the preset's, 5 for the
    /// paper presets; 0: none — at paper scale on a CPU the folds take about a day).
    /// Another number than an existing training run's starts a new run.
    #[arg(long, value_parser = parse_folds)]
    pub cv_folds: Option<usize>,
    /// Cross-validation folds trained at once (default: one per core on the CPU, one
    /// on a GPU; ≈ 2 GB of memory each at paper scale). Results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub concurrent_folds: Option<u16>,
    /// Epochs each cross-validation fold trains at most (default: the main fit's, 600
    /// with early stopping for `paper-cpu`). A CPU budget for the folds: on this 2-core
    /// machine a `paper-cpu` fold takes ≈ 1 min per epoch, two folds at once.
    /// Another number than an existing training run's starts a new run.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub cv_epochs: Option<u32>,
}

impl RunArgs {
    /// The campaign this run creates or resumes.
    fn campaign(&self) -> CampaignSpec {
        let mut spec = self.preset.campaign();
        if self.per_case_waves {
            spec.sea_state.seeds = proto::WaveSeeds::PerCase;
            spec.name.push_str(", a wave realisation per case");
        }
        spec
    }

    /// The training run this run starts or follows.
    fn training(&self) -> TrainingRequest {
        let mut request = self.preset.training();
        if let Some(k) = self.cv_folds {
            request.cross_validation_folds = k;
        }
        request.concurrent_folds = self.concurrent_folds.map(usize::from);
        request.cross_validation_epochs = self.cv_epochs.map(|e| e as usize);
        request
    }

    /// The default output folder.
    fn default_out(&self) -> PathBuf {
        let suffix = if self.per_case_waves {
            "-per-case-waves"
        } else {
            ""
        };
        PathBuf::from(format!("moorfarm-{}{suffix}", self.preset.name()))
    }
}

/// `--cv-folds`: 0, or 2 to [`MAX_CV_FOLDS`].
fn parse_folds(text: &str) -> Result<usize, String> {
    let k: usize = text.parse().map_err(|e| format!("{e}"))?;
    if valid_folds(k) {
        Ok(k)
    } else {
        Err(format!("{k} folds: use 0 (none) or 2 to {MAX_CV_FOLDS}"))
    }
}

/// Whether two campaign specs describe the same study (the stored spec has its model
/// filled in; a preset leaves it to the default).
fn same_study(stored: &CampaignSpec, wanted: &CampaignSpec) -> bool {
    stored.name == wanted.name
        && stored.sea_state == wanted.sea_state
        && stored.settings == wanted.settings
        && stored.sea_envelope == wanted.sea_envelope
        && stored.design == wanted.design
        && (wanted.model.is_none() || stored.model == wanted.model)
}

/// Entry point of `coordinator run`.
///
/// # Errors
/// The coordinator cannot start, a worker keeps dying, training fails, or the report
/// cannot be written. An interrupted run (Ctrl-C/SIGTERM) resumes when rerun.
pub async fn run(args: RunArgs, log_json: bool) -> anyhow::Result<()> {
    let started = Instant::now();
    // A backend this build lacks fails now, not after the simulations.
    let backend = train::device::backend().context(train::device::DEVICE_ENV)?;
    let out = args.out.clone().unwrap_or_else(|| args.default_out());
    std::fs::create_dir_all(&out).with_context(|| out.display().to_string())?;
    let db = args.db.clone().unwrap_or_else(|| out.join("moorfarm.db"));
    let tokens = tokens::Tokens::load_or_create(
        &db,
        args.worker_token.as_deref(),
        args.admin_token.as_deref(),
    )?;
    let mut config = Config::new(db.clone());
    config.listen = args.listen;
    config.worker_token = Some(tokens.worker.clone());
    config.admin_token = Some(tokens.admin.clone());
    // Trainings in a process of their own, as `coordinator serve`'s.
    config.training_process = Some(std::env::current_exe()?);
    let (addr_tx, addr_rx) = tokio::sync::oneshot::channel();
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(coordinator::server::serve(
        config,
        move |listening| {
            let _ = addr_tx.send(listening.addr);
        },
        async move {
            let _ = stop_rx.await;
        },
    ));
    let Ok(addr) = addr_rx.await else {
        return match server.await {
            Ok(Err(e)) => Err(e.context("starting the coordinator")),
            _ => bail!("the coordinator stopped before listening"),
        };
    };
    let local = if addr.ip().is_unspecified() {
        SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), addr.port())
    } else {
        addr
    };
    let url = format!("http://{local}");
    let mode = Mode::pick(args.quiet, log_json);
    let progress = Progress::new(mode);
    progress.say(&format!("training backend: {backend:?}"));
    progress.say(&format!(
        "moorfarm {} preset — dashboard http://{local}/?token={} (tokens in {})",
        args.preset.name(),
        tokens.worker,
        tokens.path.display()
    ));
    if !addr.ip().is_loopback() {
        progress.say(&format!(
            "remote workers: MOORFARM_WORKER_TOKEN={} worker --join http://<this-host>:{}",
            tokens.worker,
            addr.port()
        ));
    }
    // The client retries until this is set; the pipeline ends by its own select below,
    // so it never is (the sender stays alive for the client's whole life).
    let (_no_shutdown, never) = tokio::sync::watch::channel(false);
    let api = Client::new(&url, &tokens.admin, never)?;
    let session = Session {
        api: &api,
        args: &args,
        out: &out,
        db: &db,
        url: &url,
        worker_token: &tokens.worker,
        log_json,
        started,
    };
    let outcome = tokio::select! {
        r = pipeline(&session, progress) => r,
        () = crate::runtime::wait_for_signal() => Err(anyhow::anyhow!(
            "interrupted: rerun the same command to resume (database {})", db.display()
        )),
    };
    if outcome.is_ok() && args.keep_serving {
        eprintln!("serving http://{addr}/ until Ctrl-C");
        crate::runtime::wait_for_signal().await;
    }
    let _ = stop_tx.send(());
    match tokio::time::timeout(Duration::from_secs(20), server).await {
        Ok(Ok(Err(e))) => tracing::warn!(error = %e, "coordinator shutdown"),
        Err(_) => tracing::warn!("coordinator did not stop within 20 s"),
        _ => {}
    }
    outcome
}

/// What every stage of one `coordinator run` shares.
struct Session<'a> {
    api: &'a Client,
    args: &'a RunArgs,
    out: &'a std::path::Path,
    db: &'a std::path::Path,
    url: &'a str,
    worker_token: &'a str,
    log_json: bool,
    started: Instant,
}

async fn pipeline(session: &Session<'_>, mut progress: Progress) -> anyhow::Result<()> {
    let Session {
        api,
        args,
        out,
        db,
        log_json,
        started,
        ..
    } = *session;
    let campaign = find_or_create(api, &args.campaign(), &mut progress).await?;
    let info = simulate(session, campaign, &mut progress).await?;
    // The protocol's named test sets, simulated after the campaign.
    let mut tests = Vec::new();
    for (name, spec) in args.preset.test_campaigns() {
        let id = find_or_create(api, &spec, &mut progress).await?;
        simulate(session, id, &mut progress).await?;
        tests.push(proto::training::TestCampaign {
            name,
            campaign_id: id,
        });
    }
    // Long records with a damage event part-way, for the physics identifier to
    // follow window by window.
    let mut monitoring = Vec::new();
    for (name, spec) in args.preset.monitoring_campaigns() {
        let id = find_or_create(api, &spec, &mut progress).await?;
        simulate(session, id, &mut progress).await?;
        monitoring.push(proto::training::TestCampaign {
            name,
            campaign_id: id,
        });
    }
    // Intact records in seas of the envelope, which commission the physics
    // identifier's platforms.
    let commissioning = match args.preset.commissioning_campaign() {
        Some(spec) => {
            let id = find_or_create(api, &spec, &mut progress).await?;
            simulate(session, id, &mut progress).await?;
            Some(proto::training::CommissioningRequest {
                campaign_id: id,
                records_per_platform: proto::training::DEFAULT_RECORDS_PER_PLATFORM,
            })
        }
        None => None,
    };
    // Intact platforms in seas of their own: the physics identifier's test set of
    // how often an intact platform is called damaged.
    let intact = match args.preset.intact_test_campaign() {
        Some((name, spec)) => {
            let id = find_or_create(api, &spec, &mut progress).await?;
            simulate(session, id, &mut progress).await?;
            Some(proto::training::TestCampaign {
                name,
                campaign_id: id,
            })
        }
        None => None,
    };
    let mut request = args.training();
    request.test_campaigns = tests.clone();
    let run = train(api, campaign, &info, request, &mut progress).await?;
    // The physics identifier beside the CNN, on the same records and test sets.
    let physics = match args.preset.physics_training() {
        Some(mut request) => {
            request.test_campaigns = tests;
            request.test_campaigns.extend(intact);
            request.monitoring = monitoring;
            request.commissioning = commissioning;
            Some(train(api, campaign, &info, request, &mut progress).await?)
        }
        None => None,
    };
    progress.say("writing the report");
    let store = coordinator::store::Store::open(
        db,
        &coordinator::config::Config::new(db.to_owned()).data_dir,
    )
    .await?;
    let written = coordinator::report::write(&store, campaign, run.id, out).await?;
    store.close().await;
    let summary = serde_json::json!({
        "preset": args.preset,
        "campaign": campaign,
        "training_run": run.id,
        "physics_run": physics.as_ref().map(|r| r.id),
        "physics_model": written.companion_model,
        "cases_done": info.counts.done,
        "cases_failed": info.counts.failed,
        "report_html": written.html,
        "report_md": written.markdown,
        "model": written.model,
        "wall_s": started.elapsed().as_secs_f64(),
        "metrics": run.metrics,
    });
    if log_json {
        tracing::info!(summary = %summary, "run finished");
    } else {
        println!(
            "report: {}\n        {}\nmodel:  {}\npredict a trace: {}",
            written.html.display(),
            written.markdown.display(),
            written.model.display(),
            written.predict_command,
        );
        if let Some(folder) = &written.companion_model {
            println!("physics identifier: {}", folder.display());
        }
        println!("wall time {:.0} s", started.elapsed().as_secs_f64());
    }
    Ok(())
}

/// The stored campaign of the same study as `spec` (resumed), or a new one.
async fn find_or_create(
    api: &Client,
    spec: &CampaignSpec,
    progress: &mut Progress,
) -> anyhow::Result<i64> {
    let campaigns = api.campaigns().await?;
    Ok(match campaigns.iter().find(|c| same_study(&c.spec, spec)) {
        Some(c) => {
            progress.say(&format!(
                "resuming campaign {} ({} of {} cases done)",
                c.id,
                c.counts.done,
                c.counts.total()
            ));
            c.id
        }
        None => {
            let created = api.create_campaign(spec).await?;
            progress.say(&format!(
                "campaign {}: {} cases ({} s records at {} s)",
                created.id, created.cases, spec.settings.duration_s, spec.settings.dt_s
            ));
            created.id
        }
    })
}

/// Runs the campaign's cases to the end with the local workers (if any).
async fn simulate(
    session: &Session<'_>,
    campaign: i64,
    progress: &mut Progress,
) -> anyhow::Result<CampaignInfo> {
    let Session {
        api,
        args,
        out,
        url,
        worker_token,
        log_json,
        ..
    } = *session;
    let mut info = api.campaign(campaign).await?;
    let unfinished = |i: &CampaignInfo| i.counts.queued + i.counts.leased;
    if unfinished(&info) == 0 {
        return Ok(info);
    }
    let count = args
        .workers
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
    let mut workers = local_workers::LocalWorkers::start(
        url,
        worker_token,
        count,
        args.jobs.max(1),
        out,
        log_json,
    )?;
    if count == 0 {
        progress.say("no local workers: waiting for remote workers to join");
    }
    let mut announced = false;
    loop {
        info = api.campaign(campaign).await?;
        if info.hydro == HydroStatus::Failed {
            bail!(
                "campaign {campaign}: hydrodynamic database {}",
                info.hydro_summary()
            );
        }
        if info.hydro != HydroStatus::Ready && !announced {
            progress.say("solving the campaign's hydrodynamic database (once; cached by hash)");
            announced = true;
        }
        progress.cases(
            info.counts.done,
            info.counts.failed,
            info.counts.total(),
            info.throughput_cases_per_s,
            info.eta_s,
        );
        if unfinished(&info) == 0 {
            break;
        }
        workers.supervise()?;
        tokio::time::sleep(POLL).await;
    }
    progress.finish();
    workers.stop();
    progress.say(&format!(
        "dataset: {} cases done, {} failed",
        info.counts.done, info.counts.failed
    ));
    Ok(info)
}

/// Starts `request`'s training run — or follows the one in progress, or reuses a
/// finished one — and waits for it.
async fn train(
    api: &Client,
    campaign: i64,
    info: &CampaignInfo,
    mut request: TrainingRequest,
    progress: &mut Progress,
) -> anyhow::Result<TrainingRun> {
    let runs = api.training_runs(campaign).await?;
    // The same study: identifier, hyper-parameters and cross-validation (not how many
    // folds train at once, nor whether incomplete data was allowed).
    let same = |r: &TrainingRun| {
        r.request.physics == request.physics
            && r.request.monitoring == request.monitoring
            && r.request.commissioning == request.commissioning
            && r.request.config == request.config
            && r.request.cross_validation_folds == request.cross_validation_folds
            && r.request.cross_validation_epochs == request.cross_validation_epochs
            && r.request.test_campaigns == request.test_campaigns
    };
    let id = match runs.iter().find(|r| {
        same(r) && r.status != TrainingStatus::Failed && r.status != TrainingStatus::Cancelled
    }) {
        Some(r) => {
            progress.say(&format!("training run {} is {}", r.id, r.status));
            r.id
        }
        None => {
            if info.counts.failed > 0 {
                progress.say(&format!(
                    "{} cases failed (see the report): training on the {} done",
                    info.counts.failed, info.counts.done
                ));
                request.allow_incomplete = true;
            }
            let id = api.start_training(campaign, &request).await?.id;
            progress.say(&format!(
                "training run {id} started ({})",
                request.identifier_name()
            ));
            id
        }
    };
    let max = request.config.epochs as u64;
    loop {
        let run = api.training_run(id).await?;
        // The main fit's last losses; a cross-validation's phase carries its fold's.
        let last = run
            .last_epoch
            .map(|r| (r.train_loss, r.validation_loss))
            .filter(|_| !run.phase.starts_with("cross-validation"));
        let phase = if run.phase.is_empty() {
            run.status.to_string()
        } else {
            run.phase.clone()
        };
        progress.epochs(&phase, u64::try_from(run.epoch).unwrap_or(0), max, last);
        match run.status {
            TrainingStatus::Done => {
                progress.finish();
                return Ok(run);
            }
            TrainingStatus::Failed | TrainingStatus::Cancelled => {
                progress.finish();
                bail!(
                    "training run {id} {}: {}",
                    run.status,
                    run.error.unwrap_or_default()
                );
            }
            _ => tokio::time::sleep(POLL).await,
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser as _;

    use super::*;

    #[derive(Debug, clap::Parser)]
    struct Flags {
        #[command(flatten)]
        run: RunArgs,
    }

    fn parse(args: &[&str]) -> Result<RunArgs, clap::Error> {
        Flags::try_parse_from(std::iter::once("run").chain(args.iter().copied())).map(|f| f.run)
    }

    #[test]
    fn cv_flags_override_the_presets_and_reject_bad_values() {
        let default = parse(&["--preset", "paper-cpu"]).unwrap().training();
        assert_eq!(default.cross_validation_folds, preset::PAPER_FOLDS);
        let none = parse(&["--preset", "paper-cpu", "--cv-folds", "0"]).unwrap();
        let request = none.training();
        assert_eq!(request.cross_validation_folds, 0);
        assert_eq!(request.config, default.config, "only the folds change");
        assert_eq!(
            parse(&["--cv-folds", "10"])
                .unwrap()
                .training()
                .cross_validation_folds,
            10
        );
        for bad in ["1", "21", "-2", "five"] {
            assert!(parse(&["--cv-folds", bad]).is_err(), "{bad}");
        }
        assert_eq!(default.concurrent_folds, None, "one per core");
        let one = parse(&["--concurrent-folds", "1"]).unwrap().training();
        assert_eq!(one.concurrent_folds, Some(1));
        assert!(parse(&["--concurrent-folds", "0"]).is_err());
        assert_eq!(default.cross_validation_epochs, None, "the main fit's");
        assert_eq!(default.fold_config(), default.config);
        let capped = parse(&["--preset", "paper-cpu", "--cv-epochs", "40"])
            .unwrap()
            .training();
        assert_eq!(capped.cross_validation_epochs, Some(40));
        assert_eq!(capped.fold_config().epochs, 40);
        assert_eq!(
            capped.config, default.config,
            "the main fit keeps its epochs"
        );
        assert_eq!(
            capped.fold_config().learning_rate,
            default.config.learning_rate
        );
        for bad in ["0", "-1", "forty"] {
            assert!(parse(&["--cv-epochs", bad]).is_err(), "{bad}");
        }
    }
}
