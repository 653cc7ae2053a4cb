//! Monitoring: a long record (hours of a platform's life) cut into overlapping windows,
//! each identified on its own, so an operator sees when a line started to lose
//! stiffness.
//!
//! Each window is as long as the records the identifier was trained on (its features
//! are only calibrated for that length); consecutive windows start `step_s` apart. A
//! line's onset is the first window from which the verdict calls it damaged in every
//! later window, so a single noisy window does not raise an alarm
//! that the next one withdraws. Windows flagged out of distribution do not count: a
//! window that a change cuts in two is no stationary record, and says so (in the tests
//! its score is thousands of times the threshold), so the onset is the first clean
//! window that holds the damaged platform — one starting within a step of the change.
//!
//! An identifier referenced to commissioning compares every window with the
//! platform's baseline; without one given, the record's first window is taken as its
//! commissioning record (the record then has to start from the intact platform).

use super::features::FeatureError;
use super::identifier::Identifier;

pub use proto::identification::{Verdict, WindowIdentification};

/// Window when the identifier does not record its training record length [s]: the
/// field preset's.
pub const DEFAULT_WINDOW_S: f64 = 900.0;

/// The window an identifier is calibrated for: the duration of its training records
/// (`samples − 1` steps).
pub fn default_window_s(identifier: &Identifier) -> f64 {
    let file = identifier.file();
    if file.record_samples > 1 {
        (file.record_samples - 1) as f64 * file.dt_s
    } else {
        DEFAULT_WINDOW_S
    }
}

/// Why a record cannot be monitored.
#[derive(Debug, thiserror::Error)]
pub enum MonitorError {
    /// Window or step not positive, or the record shorter than one window.
    #[error("{0}")]
    Invalid(String),
    /// The caller asked it to stop ([`monitor_until`]).
    #[error("stopped before every window was identified")]
    Stopped,
    /// A window gives no features.
    #[error("window at {start_s} s: {source}")]
    Features {
        /// The window's start [s].
        start_s: f64,
        /// Why.
        source: FeatureError,
    },
}

/// Identifies every window of `window_s` seconds, `step_s` apart, of a record
/// (`channels` in the trace layout at `dt_s`), each against the platform's `baseline`
/// where the identifier is referenced to commissioning (default: the baseline of the
/// record's first window).
///
/// # Errors
/// A window or step that is not positive, a record shorter than one window, a window
/// without features.
pub fn monitor(
    identifier: &Identifier,
    channels: &[&[f32]],
    baseline: Option<&super::features::Baseline>,
    dt_s: f64,
    window_s: f64,
    step_s: f64,
) -> Result<Vec<WindowIdentification>, MonitorError> {
    monitor_reporting(
        identifier,
        channels,
        baseline,
        dt_s,
        (window_s, step_s),
        &|_| {},
    )
}

/// The number of windows [`monitor`] identifies in a record of `samples` samples at
/// `dt_s` (none when the record is shorter than one window).
pub fn window_count(samples: usize, dt_s: f64, window_s: f64, step_s: f64) -> usize {
    if !(window_s > 0.0 && step_s > 0.0 && dt_s > 0.0) {
        return 0;
    }
    let window = (window_s / dt_s).round() as usize;
    let step = ((step_s / dt_s).round() as usize).max(1);
    match samples.checked_sub(window) {
        Some(rest) if window > 0 => rest / step + 1,
        _ => 0,
    }
}

/// As [`monitor`] (`(window_s, step_s)` as a pair), calling `on_window` with each
/// window's start [s] as it is identified (from the worker threads; for a progress
/// display).
///
/// # Errors
/// As [`monitor`].
pub fn monitor_reporting(
    identifier: &Identifier,
    channels: &[&[f32]],
    baseline: Option<&super::features::Baseline>,
    dt_s: f64,
    (window_s, step_s): (f64, f64),
    on_window: &(dyn Fn(f64) + Sync),
) -> Result<Vec<WindowIdentification>, MonitorError> {
    monitor_until(
        identifier,
        channels,
        baseline,
        dt_s,
        (window_s, step_s),
        on_window,
        &|| false,
    )
}

/// As [`monitor_reporting`], asking `stop` before each window: once it says yes
/// (the client went away, the job was cancelled) no further window is started and
/// the answer is [`MonitorError::Stopped`].
///
/// # Errors
/// As [`monitor`], and [`MonitorError::Stopped`].
pub fn monitor_until(
    identifier: &Identifier,
    channels: &[&[f32]],
    baseline: Option<&super::features::Baseline>,
    dt_s: f64,
    (window_s, step_s): (f64, f64),
    on_window: &(dyn Fn(f64) + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<WindowIdentification>, MonitorError> {
    use rayon::prelude::*;
    if !(window_s > 0.0 && step_s > 0.0 && dt_s > 0.0) {
        return Err(MonitorError::Invalid(format!(
            "window ({window_s} s), step ({step_s} s) and sampling step ({dt_s} s) must be > 0"
        )));
    }
    let samples = channels.iter().map(|c| c.len()).min().unwrap_or(0);
    let window = (window_s / dt_s).round() as usize;
    let step = ((step_s / dt_s).round() as usize).max(1);
    if window == 0 || samples < window {
        return Err(MonitorError::Invalid(format!(
            "the record ({:.1} s) is shorter than one window ({window_s} s)",
            samples as f64 * dt_s
        )));
    }
    let starts: Vec<usize> = (0..=samples - window).step_by(step).collect();
    let first: Vec<&[f32]> = channels.iter().map(|c| &c[..window]).collect();
    let own =
        match (identifier.needs_commissioning(), baseline) {
            (true, None) => Some(identifier.baseline(&[first], dt_s).map_err(|source| {
                MonitorError::Features {
                    start_s: 0.0,
                    source,
                }
            })?),
            _ => None,
        };
    let baseline = own.as_ref().or(baseline);
    starts
        .par_iter()
        .map(|&start| {
            if stop() {
                return Err(MonitorError::Stopped);
            }
            let view: Vec<&[f32]> = channels.iter().map(|c| &c[start..start + window]).collect();
            let start_s = start as f64 * dt_s;
            identifier
                .identify(&view, baseline, dt_s)
                .map(|identification| WindowIdentification {
                    start_s,
                    end_s: (start + window) as f64 * dt_s,
                    identification,
                })
                .map_err(|source| MonitorError::Features { start_s, source })
                .inspect(|_| on_window(start_s))
        })
        .collect()
}

/// The window from which `line` (1-based) is judged damaged for good among the windows
/// inside the training distribution (see the module documentation), or `None` when
/// the last such window does not judge it damaged.
pub fn onset(windows: &[WindowIdentification], line: usize) -> Option<&WindowIdentification> {
    let clean: Vec<&WindowIdentification> = windows
        .iter()
        .filter(|w| !w.identification.out_of_distribution)
        .collect();
    let damaged = |w: &WindowIdentification| match &w.identification.verdict {
        Verdict::Damaged { lines, .. } => lines.contains(&line),
        Verdict::Intact { .. } => false,
    };
    let healthy_after = clean.iter().rposition(|w| !damaged(w));
    match healthy_after {
        None => clean.first().copied(),
        Some(k) => clean.get(k + 1).copied(),
    }
}

/// A whole monitoring answer: every window, and each line's onset.
pub fn report(
    windows: Vec<WindowIdentification>,
    window_s: f64,
    step_s: f64,
) -> proto::identification::Monitoring {
    let onset_s = std::array::from_fn(|l| onset(&windows, l + 1).map(|w| w.start_s));
    proto::identification::Monitoring {
        window_s,
        step_s,
        onset_s,
        windows,
    }
}

#[cfg(test)]
mod tests {
    use super::window_count;

    #[test]
    fn windows_are_counted_as_the_monitor_cuts_them() {
        // An hour at 0.05 s (72,001 samples), 900 s windows 300 s apart: starts at
        // 0, 300, …, 2,700 s — ten windows; the eleventh would end past the record.
        assert_eq!(window_count(72_001, 0.05, 900.0, 300.0), 10);
        // Exactly one window's length, and one sample short of it.
        assert_eq!(window_count(18_000, 0.05, 900.0, 300.0), 1);
        assert_eq!(window_count(17_999, 0.05, 900.0, 300.0), 0);
        // Nonsense windows count none (monitor refuses them with a reason).
        assert_eq!(window_count(72_001, 0.05, 0.0, 300.0), 0);
        assert_eq!(window_count(72_001, 0.05, 900.0, -1.0), 0);
    }
}
