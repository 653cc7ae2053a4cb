//! A training run in a process of its own: `coordinator train-run`, started by the
//! coordinator for every run, fed its [`Job`] on stdin and reporting [`Event`]s on
//! stdout, one JSON line each.
//!
//! Why a process: glibc gives every thread but the main one an arena of 64 MiB heaps,
//! and the network's activations (74 MB each at paper scale) do not fit one, so a
//! training on a server thread maps and faults in its activations again every step,
//! and its steps are markedly slower (BENCHMARKS.md, "Training"). One arena for the
//! whole server would fix the training but slows the worker protocol under load. The training process keeps every thread on the main arena (`train::alloc`),
//! the server keeps its arenas, and a crash of the training (out of memory, a panic
//! in a backend) fails the run instead of taking the server down.
//!
//! The protocol, on the child's stdin: the job as one JSON line, then `cancel` (stop
//! after this epoch, recorded as cancelled; a child still running [`CANCEL_GRACE`]
//! later is killed, so a cancel acts within about a second whatever the stage) or `stop` (the coordinator is stopping:
//! end after this epoch, record nothing). On its stdout: lines `EVENT_PREFIX` + a
//! [`Message`], the last an [`Outcome`]. When its stdin closes — the coordinator
//! exited or was killed — the child exits at once: its last epoch checkpoint is whole,
//! and the next coordinator resumes the run from it (never two processes on one run
//! folder).

use std::io::{BufRead as _, Write as _};
use std::path::Path;
use std::process::Stdio;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use tokio::io::{AsyncBufReadExt as _, AsyncWriteExt as _};

use super::job::{Control, Event, Job, Outcome};
use crate::store::Store;

/// The hidden subcommand of the `coordinator` binary that runs one training job.
pub const SUBCOMMAND: &str = "train-run";

/// Marks the child's stdout lines that carry a [`Message`] (anything else a library
/// might print there is passed over).
const EVENT_PREFIX: &str = "moorfarm-training ";

/// How often the coordinator passes a cancel or stop on to the child.
const CONTROL_POLL: Duration = Duration::from_millis(200);

/// How long a cancelled child may take to stop on its own (at the end of an epoch or
/// a stage) before it is killed.
pub const CANCEL_GRACE: Duration = Duration::from_secs(1);

/// Exit status of a child whose coordinator went away.
const ORPHANED_EXIT: i32 = 3;

/// One line of the child's report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Message {
    /// Progress to record.
    Event(Event),
    /// The run's end (the last line).
    End(Outcome),
}

/// Runs `job` in a child process of `exe` (the `coordinator` binary), recording its
/// events for run `job.id` in `store`, and returns how it ended.
pub async fn run(exe: &Path, job: &Job, control: &Control, store: &Store) -> Outcome {
    let spawned = tokio::process::Command::new(exe)
        .arg(SUBCOMMAND)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .kill_on_drop(true)
        .spawn();
    let mut child = match spawned {
        Ok(child) => child,
        Err(e) => {
            return Outcome::Failed(format!(
                "cannot start the training process {}: {e}",
                exe.display()
            ));
        }
    };
    let (Some(mut stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
        return Outcome::Failed("the training process has no pipes".into());
    };
    let mut first = match serde_json::to_string(job) {
        Ok(json) => json,
        Err(e) => return Outcome::Failed(format!("the training job: {e}")),
    };
    first.push('\n');
    if let Err(e) = stdin.write_all(first.as_bytes()).await {
        return Outcome::Failed(format!("the training process did not take its job: {e}"));
    }
    let mut lines = tokio::io::BufReader::new(stdout).lines();
    let mut tick = tokio::time::interval(CONTROL_POLL);
    let (mut cancel_sent, mut stop_sent) = (None::<Instant>, false);
    let mut last_epoch = 0;
    let end = loop {
        tokio::select! {
            line = lines.next_line() => match line {
                Ok(Some(line)) => match parse(&line) {
                    Some(Message::End(outcome)) => break Some(outcome),
                    Some(Message::Event(event)) => {
                        if let Event::Epoch { epoch, .. } = &event {
                            last_epoch = *epoch;
                        }
                        super::record(store, job.id, control, event).await;
                    }
                    None => tracing::debug!(run = job.id, %line, "training process output"),
                },
                Ok(None) => break None,
                Err(e) => {
                    tracing::warn!(run = job.id, error = %e, "training process output unreadable");
                    break None;
                }
            },
            _ = tick.tick() => {
                if cancel_sent.is_none() && control.cancel.load(Ordering::SeqCst) {
                    // Sent or not, the clock starts: a child that cannot read it is
                    // killed as one that does not act on it.
                    let _ = stdin.write_all(b"cancel\n").await;
                    cancel_sent = Some(Instant::now());
                }
                if cancel_sent.is_some_and(|at| at.elapsed() >= CANCEL_GRACE) {
                    // Inside a stage that does not look at the flag (an epoch, a
                    // feature pass, a test set): end it here. Its last checkpoint is
                    // whole; a cancelled run is never resumed.
                    tracing::info!(run = job.id, "training process killed on cancel");
                    let _ = child.start_kill();
                    break Some(Outcome::Cancelled(last_epoch));
                }
                if !stop_sent && control.is_stopping() {
                    stop_sent = stdin.write_all(b"stop\n").await.is_ok();
                }
            }
        }
    };
    drop(stdin);
    let status = child.wait().await;
    end.unwrap_or_else(|| {
        Outcome::Failed(match status {
            Ok(s) => format!("the training process ended without a result ({s})"),
            Err(e) => format!("the training process: {e}"),
        })
    })
}

fn parse(line: &str) -> Option<Message> {
    serde_json::from_str(line.strip_prefix(EVENT_PREFIX)?).ok()
}

fn send(message: &Message) {
    let Ok(json) = serde_json::to_string(message) else {
        return;
    };
    let mut out = std::io::stdout().lock();
    // A closed pipe means the coordinator is gone; the stdin watcher exits for it.
    let _ = writeln!(out, "{EVENT_PREFIX}{json}").and_then(|()| out.flush());
}

/// `coordinator train-run`: reads a job from stdin, trains it, reports on stdout (the
/// caller keeps every thread on glibc's main arena first: `train::alloc::one_arena`).
///
/// # Errors
/// No job on stdin, or one that does not parse.
pub fn child_main() -> anyhow::Result<()> {
    let mut first = String::new();
    std::io::stdin().lock().read_line(&mut first)?;
    let job: Job = serde_json::from_str(&first)
        .map_err(|e| anyhow::anyhow!("{SUBCOMMAND} expects a training job on stdin: {e}"))?;
    let control = Control::default();
    let (cancel, stopping) = (control.cancel.clone(), control.stopping.clone());
    std::thread::spawn(move || {
        for line in std::io::stdin().lines() {
            match line.as_deref().map(str::trim) {
                Ok("cancel") => cancel.store(true, Ordering::SeqCst),
                Ok("stop") => stopping.store(true, Ordering::SeqCst),
                Ok(_) => {}
                Err(_) => break,
            }
        }
        std::process::exit(ORPHANED_EXIT);
    });
    let outcome = super::job::run(&job, &control, &|event| send(&Message::Event(event)));
    send(&Message::End(outcome));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A main fit's scores with a cross-validation under way.
    fn metrics() -> proto::training::TrainingMetrics {
        let s = proto::training::Scores {
            mse: 0.25,
            mae: 0.5,
            r2: 0.99,
        };
        let m = proto::training::Metrics {
            lines: [s; 3],
            overall: s,
            detection: None,
            uncertainty: None,
        };
        proto::training::TrainingMetrics {
            run: proto::training::RunMetrics {
                best_epoch: 3,
                validation: m,
                test_lhs: Some(m),
                test_lhs_by_sea: Vec::new(),
                test_sets: Vec::new(),
            },
            cross_validation: Some(proto::training::CrossValidationState::planned(5)),
        }
    }

    #[test]
    fn messages_round_trip_and_other_lines_are_passed_over() {
        let messages = [
            Message::Event(Event::Phase("cross-validation (5 folds)".into())),
            Message::Event(Event::Metrics(Box::new(metrics()))),
            Message::End(Outcome::Done(Box::new(metrics()))),
            Message::End(Outcome::Cancelled(7)),
            Message::End(Outcome::Stopped),
            Message::End(Outcome::Failed("out of memory".into())),
        ];
        for m in messages {
            let line = format!("{EVENT_PREFIX}{}", serde_json::to_string(&m).unwrap());
            assert!(!line.contains('\n'), "one line: {line}");
            assert_eq!(parse(&line), Some(m));
        }
        assert_eq!(parse("Epoch 3 done"), None);
        assert_eq!(parse(&format!("{EVENT_PREFIX}{{not json")), None);
    }
}
