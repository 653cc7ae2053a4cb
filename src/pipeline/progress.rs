//! What `coordinator run` shows while it works: indicatif bars on a terminal (cases
//! done/failed/total with rate and ETA, then epochs with losses), a log line when
//! something changed (at most every few seconds, and once a minute while nothing does)
//! when stderr is not a terminal or logs are JSON, nothing but the summary in quiet mode.

use std::io::IsTerminal as _;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Shortest interval of progress log lines in non-interactive mode.
const LINE_EVERY: Duration = Duration::from_secs(5);
/// Interval of a repeated line while nothing changes (an epoch of the paper-scale
/// training takes about a minute on a 2-core CPU: one line per epoch, not twelve).
const UNCHANGED_EVERY: Duration = Duration::from_secs(60);

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Bars on the terminal.
    Bars,
    /// `tracing` lines (JSON when logs are JSON).
    Lines,
    /// Nothing until the summary.
    Quiet,
}

impl Mode {
    /// Bars on a terminal unless quiet or JSON logs were asked for.
    pub fn pick(quiet: bool, log_json: bool) -> Self {
        if quiet {
            Self::Quiet
        } else if log_json || !std::io::stderr().is_terminal() {
            Self::Lines
        } else {
            Self::Bars
        }
    }
}

/// The current stage's display.
#[derive(Debug)]
pub struct Progress {
    mode: Mode,
    bar: Option<ProgressBar>,
    /// When the last line was logged, and what it said.
    last_line: Option<(Instant, String)>,
}

impl Progress {
    /// Nothing shown yet.
    pub fn new(mode: Mode) -> Self {
        Self {
            mode,
            bar: None,
            last_line: None,
        }
    }

    /// A message between stages (always printed unless quiet).
    pub fn say(&self, message: &str) {
        match (self.mode, &self.bar) {
            (Mode::Quiet, _) => {}
            (Mode::Bars, Some(bar)) => bar.println(message),
            (Mode::Bars, None) => eprintln!("{message}"),
            (Mode::Lines, _) => tracing::info!("{message}"),
        }
    }

    fn bar(&mut self, len: u64, template: &str) -> Option<&ProgressBar> {
        if self.mode != Mode::Bars {
            return None;
        }
        let bar = self.bar.get_or_insert_with(|| {
            let b = ProgressBar::new(len);
            b.set_style(
                ProgressStyle::with_template(template)
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            );
            b.enable_steady_tick(Duration::from_millis(250));
            b
        });
        bar.set_length(len);
        Some(bar)
    }

    fn line_due(&mut self, what: &str) -> bool {
        self.mode == Mode::Lines && self.line_due_at(what, Instant::now())
    }

    /// Whether a line saying `what` is due at `now` (and if so, records it).
    fn line_due_at(&mut self, what: &str, now: Instant) -> bool {
        let due = self.last_line.as_ref().is_none_or(|(at, said)| {
            let since = now.saturating_duration_since(*at);
            since >= UNCHANGED_EVERY || (since >= LINE_EVERY && said != what)
        });
        if due {
            self.last_line = Some((now, what.to_owned()));
        }
        due
    }

    /// Simulation progress.
    pub fn cases(&mut self, done: u64, failed: u64, total: u64, rate: f64, eta_s: Option<f64>) {
        let eta = eta_s.map_or_else(|| "—".to_owned(), |s| format!("{s:.0} s"));
        if let Some(bar) = self.bar(
            total,
            "cases {bar:40.cyan/blue} {pos}/{len} {msg} [{elapsed_precise}]",
        ) {
            bar.set_position(done + failed);
            bar.set_message(format!("({failed} failed, {rate:.2} cases/s, ETA {eta})"));
        } else if self.line_due(&format!("{done} {failed} {total}")) {
            tracing::info!(done, failed, total, rate_per_s = rate, eta = %eta, "cases");
        }
    }

    /// Training progress: `phase` (training, a CV fold…), epochs of the main run.
    pub fn epochs(&mut self, phase: &str, epoch: u64, max: u64, losses: Option<(f64, f64)>) {
        let msg = match losses {
            Some((t, v)) => format!("{phase}: train {t:.3}, validation {v:.3} %²"),
            None => phase.to_owned(),
        };
        if let Some(bar) = self.bar(
            max,
            "epochs {bar:40.green/blue} {pos}/{len} {msg} [{elapsed_precise}]",
        ) {
            bar.set_position(epoch);
            bar.set_message(msg);
        } else if self.line_due(&format!("{epoch} {msg}")) {
            tracing::info!(epoch, max, "{msg}");
        }
    }

    /// Ends the current stage's bar.
    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish();
        }
        self.last_line = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_follow_changes_and_repeat_only_once_a_minute() {
        let mut p = Progress::new(Mode::Lines);
        let t0 = Instant::now();
        assert!(p.line_due_at("epoch 1", t0), "the first line is always due");
        assert!(
            !p.line_due_at("epoch 1", t0 + LINE_EVERY),
            "unchanged: not after 5 s"
        );
        assert!(
            !p.line_due_at("epoch 2", t0 + LINE_EVERY / 2),
            "changed, but too soon"
        );
        assert!(
            p.line_due_at("epoch 2", t0 + LINE_EVERY),
            "changed and 5 s on"
        );
        let t1 = t0 + LINE_EVERY;
        assert!(!p.line_due_at("epoch 2", t1 + UNCHANGED_EVERY / 2));
        assert!(
            p.line_due_at("epoch 2", t1 + UNCHANGED_EVERY),
            "a minute unchanged"
        );
    }
}
