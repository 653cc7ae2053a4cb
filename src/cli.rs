//! The command lines of the two binaries.
//!
//! `coordinator serve | run | export` (flags and environment variables: `coordinator
//! --help`; those of `serve` are `coordinator::cli::ServeArgs`) and `worker --join
//! URL` (`worker::args::Args`). Two hidden subcommands are the child processes the
//! programs start themselves: `coordinator worker` (the local workers of `coordinator
//! run`, the same executable) and `coordinator train-run` (one training run, see
//! `coordinator::training::process`).

use std::io::Write as _;

use clap::{Parser, Subcommand};

use crate::runtime::{SHUTDOWN_GRACE, init_tracing, multi_thread, wait_for_signal};

/// The coordinator's command line.
#[derive(Debug, Parser)]
#[command(
    name = "coordinator",
    version,
    about = "moorfarm coordinator: campaigns, cases and traces over HTTP"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Log as JSON lines.
    #[arg(long, global = true)]
    log_json: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Serve the API and the dashboard (migrations applied at start).
    #[command(
        after_help = "Examples:\n  coordinator serve --db farm.db\n  coordinator serve --db farm.db --listen 0.0.0.0:8080 --data-dir traces"
    )]
    Serve(coordinator::cli::ServeArgs),
    /// The whole pipeline on this machine: coordinator, local workers, campaign,
    /// training, cross-validation, LHS test and report (resumes from its database).
    #[command(
        after_help = "Examples:\n  coordinator run --preset quick\n  coordinator run --preset paper-cpu --cv-folds 0 --db paper.db\n  coordinator run --preset field --listen 0.0.0.0:8080"
    )]
    Run(crate::pipeline::RunArgs),
    /// Export a campaign's dataset (traces, labels, case metadata) for numpy/pandas.
    #[command(
        after_help = "Examples:\n  coordinator export --db farm.db --campaign 1 --format npz --out dataset.npz\n  coordinator export --db farm.db --campaign 1 --format dir --out dataset"
    )]
    Export(crate::export::ExportArgs),
    /// Run a worker (what `coordinator run` starts locally; same as the `worker` binary).
    #[command(hide = true)]
    Worker(worker::args::Args),
    /// Train one run: the job on stdin, progress on stdout (what the coordinator starts
    /// for each training run; see `coordinator::training::process`).
    #[command(name = "train-run", hide = true)]
    TrainRun,
}

/// Entry point of the `coordinator` binary.
///
/// # Errors
/// Bad flags, or the server fails to start.
pub fn coordinator_main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let default_filter = match cli.command {
        // Requests are not news while a progress display runs.
        Command::Run(_) if !cli.log_json => "warn,moorfarm::pipeline=info",
        _ => "info",
    };
    if let Command::Worker(args) = cli.command {
        return run_worker(args);
    }
    if let Command::TrainRun = cli.command {
        // Before any thread: the training keeps every thread on glibc's main arena.
        train::alloc::one_arena();
        init_tracing(cli.log_json, "info");
        return coordinator::training::process::child_main();
    }
    init_tracing(cli.log_json, default_filter);
    let runtime = multi_thread()?;
    let outcome = match cli.command {
        Command::Worker(_) | Command::TrainRun => unreachable!("handled above"),
        Command::Run(args) => runtime.block_on(crate::pipeline::run(args, cli.log_json)),
        Command::Export(args) => runtime.block_on(crate::export::run(args)),
        Command::Serve(args) => {
            let mut config = args.config()?;
            config.training_process = Some(std::env::current_exe()?);
            runtime.block_on(coordinator::server::serve(
                config,
                |listening| {
                    announce(listening);
                    let _ = std::io::stdout().flush();
                },
                wait_for_signal(),
            ))
        }
    };
    // Whatever the outcome: a training run's blocking thread may still be inside an
    // epoch, and dropping the runtime would wait for it (hours at paper scale). Its
    // last epoch checkpoint is whole (see `train::fit`), the database still says
    // `running`, and the next start resumes it from there.
    runtime.shutdown_timeout(SHUTDOWN_GRACE);
    outcome
}

/// What `coordinator serve` prints once it listens: its address, the dashboard and
/// how to sign in (the link with the worker token when this process knows it), and
/// the command that joins a worker.
fn announce(listening: &coordinator::server::Listening) {
    print!("{}", announcement(listening));
}

fn announcement(listening: &coordinator::server::Listening) -> String {
    let addr = listening.addr;
    let mut out = format!("moorfarm coordinator listening on http://{addr}\n");
    match &listening.worker_token {
        Some(token) => {
            out += &format!(
                "dashboard: http://{addr}/?token={token} (signs in with the worker token)\n"
            );
            out += &format!(
                "join a worker: MOORFARM_WORKER_TOKEN={token} worker --join http://{addr}\n"
            );
        }
        None => {
            out += &format!(
                "dashboard: http://{addr}/ (sign in with this database's worker or admin token)\n"
            );
            out += &format!("join a worker: MOORFARM_WORKER_TOKEN=… worker --join http://{addr}\n");
        }
    }
    out
}

/// Entry point of the `worker` binary.
///
/// # Errors
/// Registration fails for good, or the cache folder cannot be made.
pub fn worker_main() -> anyhow::Result<()> {
    run_worker(<worker::args::Args as Parser>::parse())
}

/// Runs a worker with parsed `args` until SIGTERM/SIGINT (or idleness with
/// `--exit-when-idle`).
fn run_worker(args: worker::args::Args) -> anyhow::Result<()> {
    init_tracing(args.log_json, "info");
    multi_thread()?.block_on(worker::run::run(args, wait_for_signal()))
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory as _;

    use super::*;

    #[test]
    fn serve_says_where_the_dashboard_is_and_how_to_sign_in() {
        let addr = "127.0.0.1:8080".parse().unwrap();
        let known = announcement(&coordinator::server::Listening {
            addr,
            worker_token: Some("abc".into()),
        });
        // The first line is what the farm tests wait for.
        assert!(known.starts_with("moorfarm coordinator listening on http://127.0.0.1:8080\n"));
        assert!(
            known.contains("dashboard: http://127.0.0.1:8080/?token=abc "),
            "{known}"
        );
        let stored = announcement(&coordinator::server::Listening {
            addr,
            worker_token: None,
        });
        assert!(
            stored.contains("dashboard: http://127.0.0.1:8080/ (sign in"),
            "{stored}"
        );
        assert!(!stored.contains("token="), "{stored}");
    }

    /// Every visible subcommand's help (and the worker's) ends with examples, and
    /// each example parses.
    #[test]
    fn every_command_has_examples_that_parse() {
        let problems =
            sim::help_examples::unparsed_examples(&Cli::command(), "coordinator", |example| {
                Cli::try_parse_from(&example.args)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            });
        assert!(problems.is_empty(), "{}", problems.join("\n"));
        let worker = <worker::args::Args as clap::CommandFactory>::command();
        let help = worker
            .get_after_help()
            .map(ToString::to_string)
            .unwrap_or_default();
        let examples = sim::help_examples::examples(&help, "worker");
        assert_eq!(examples.len(), 2, "{help}");
        for example in examples {
            // The token comes by environment, which clap reads as `--token`.
            let mut words = example.args.clone();
            for (name, value) in &example.env {
                if name == "MOORFARM_WORKER_TOKEN" {
                    words.extend(["--token".to_owned(), value.clone()]);
                }
            }
            if let Err(e) = <worker::args::Args as Parser>::try_parse_from(&words) {
                panic!("`{}` does not parse: {e}", words.join(" "));
            }
        }
    }
}
