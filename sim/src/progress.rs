//! Progress of a long command — frequencies solved, runs of a study, epochs, cases
//! exported: a bar with rate and ETA on a terminal, plain lines on stderr otherwise
//! (a log file, CI, a pipe), so that a command that runs for minutes is never silent.
//!
//! Lines are written for the first item, the last, and in between at most every
//! [`LINE_EVERY`]: `hydro: 3/40 frequencies (8 %), 6 s, ETA 1 min 14 s`. The counter
//! is shared by the threads that do the work (`&Progress` is `Sync`).

use std::io::IsTerminal as _;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Shortest interval between two plain progress lines.
pub const LINE_EVERY: Duration = Duration::from_secs(2);

/// Environment variable that forces plain lines (`lines`) or no progress (`off`)
/// whatever stderr is.
pub const PROGRESS_ENV: &str = "MOORFARM_PROGRESS";

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// An indicatif bar (stderr is a terminal).
    Bar,
    /// Plain lines on stderr.
    Lines,
    /// Nothing.
    Off,
}

impl Style {
    /// A bar on a terminal, lines otherwise; [`PROGRESS_ENV`] overrides.
    pub fn detect() -> Self {
        match std::env::var(PROGRESS_ENV).as_deref() {
            Ok("off") => Self::Off,
            Ok("lines") => Self::Lines,
            _ if std::io::stderr().is_terminal() => Self::Bar,
            _ => Self::Lines,
        }
    }
}

/// A count of `total` items of one kind of work.
#[derive(Debug)]
pub struct Progress {
    label: String,
    unit: String,
    total: u64,
    done: AtomicU64,
    start: Instant,
    style: Style,
    bar: Option<ProgressBar>,
    last_line: Mutex<Option<Instant>>,
}

impl Progress {
    /// `total` items called `unit` (plural) of the work `label`, shown in the style
    /// [`Style::detect`] picks.
    pub fn new(label: &str, unit: &str, total: u64) -> Self {
        Self::with_style(label, unit, total, Style::detect())
    }

    /// The same in a given style.
    pub fn with_style(label: &str, unit: &str, total: u64, style: Style) -> Self {
        let bar = (style == Style::Bar).then(|| {
            let bar = ProgressBar::new(total);
            bar.set_style(
                ProgressStyle::with_template(&format!(
                    "{label} [{{bar:30}}] {{pos}}/{{len}} {unit} ({{percent}} %), {{elapsed}}, ETA {{eta}} {{msg}}"
                ))
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            bar
        });
        Self {
            label: label.to_owned(),
            unit: unit.to_owned(),
            total,
            done: AtomicU64::new(0),
            start: Instant::now(),
            style,
            bar,
            last_line: Mutex::new(None),
        }
    }

    /// One more item done, with an optional note for the display (`train 44.5,
    /// validation 31.8 %²`).
    pub fn inc(&self, note: &str) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        self.show(done, note);
    }

    /// `n` more items done (a block of records scored at once).
    pub fn add(&self, n: u64, note: &str) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        self.show(done, note);
    }

    /// `done` items done in all (a resumed training starts past 0; concurrent folds
    /// add up their epochs); never moves back.
    pub fn set(&self, done: u64, note: &str) {
        let done = self.done.fetch_max(done, Ordering::Relaxed).max(done);
        self.show(done, note);
    }

    fn show(&self, done: u64, note: &str) {
        match self.style {
            Style::Off => {}
            Style::Bar => {
                if let Some(bar) = &self.bar {
                    bar.set_message(note.to_owned());
                    bar.set_position(done);
                }
            }
            Style::Lines => {
                let now = Instant::now();
                let Ok(mut last) = self.last_line.lock() else {
                    return;
                };
                let due = last.is_none_or(|t| now.duration_since(t) >= LINE_EVERY);
                if done == 1 || done >= self.total || due {
                    *last = Some(now);
                    eprintln!("{}", self.line(done, note));
                }
            }
        }
    }

    /// Items done so far.
    pub fn done(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }

    /// The plain line for `done` items.
    fn line(&self, done: u64, note: &str) -> String {
        let elapsed = self.start.elapsed();
        let percent = (100 * done).checked_div(self.total).unwrap_or(100);
        let eta = if done > 0 && done < self.total {
            let per_item = elapsed.as_secs_f64() / done as f64;
            format!(", ETA {}", duration((self.total - done) as f64 * per_item))
        } else {
            String::new()
        };
        let note = if note.is_empty() {
            String::new()
        } else {
            format!(" — {note}")
        };
        format!(
            "{}: {done}/{} {} ({percent} %), {}{eta}{note}",
            self.label,
            self.total,
            self.unit,
            duration(elapsed.as_secs_f64())
        )
    }

    /// Ends the display: the bar is left on screen, or cleared when nothing was done
    /// (a database that came from the cache shows nothing).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            if self.done() == 0 {
                bar.finish_and_clear();
            } else {
                bar.finish();
            }
        }
    }

    /// Prints `message` above the bar, or as a line.
    pub fn say(&self, message: &str) {
        match (&self.bar, self.style) {
            (_, Style::Off) => {}
            (Some(bar), _) => bar.println(message),
            (None, _) => eprintln!("{message}"),
        }
    }
}

/// `74.2` → `1 min 14 s`; under a minute in seconds, over an hour in hours and minutes.
pub fn duration(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {} s", s / 60, s % 60),
        _ => format!("{} h {} min", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_say_count_share_elapsed_and_eta() {
        let p = Progress::with_style("hydro", "frequencies", 40, Style::Off);
        let line = p.line(10, "");
        assert!(
            line.starts_with("hydro: 10/40 frequencies (25 %), "),
            "{line}"
        );
        assert!(line.contains(", ETA "), "{line}");
        assert!(!p.line(40, "").contains("ETA"), "no ETA when done");
        assert!(p.line(3, "loss 1.2").ends_with(" — loss 1.2"));
        assert_eq!(duration(5.4), "5 s");
        assert_eq!(duration(74.2), "1 min 14 s");
        assert_eq!(duration(7_380.0), "2 h 3 min");
    }

    #[test]
    fn the_count_is_shared_by_threads() {
        let p = Progress::with_style("t", "items", 1_000, Style::Off);
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| (0..250).for_each(|_| p.inc("")));
            }
        });
        assert_eq!(p.done(), 1_000);
        // Blocks add up with single items; `set` never moves the count back.
        let p = Progress::with_style("t", "records", 600, Style::Off);
        p.add(256, "");
        p.inc("");
        p.add(256, "");
        p.set(100, "");
        assert_eq!(p.done(), 513);
    }
}
