//! What every moorfarm process sets up the same way: its log output and what stops
//! it. The libraries take their shutdown as a future and never install a signal
//! handler of their own.

use std::time::Duration;

/// How long a runtime waits for blocking tasks (a training epoch) at exit.
pub const SHUTDOWN_GRACE: Duration = Duration::from_secs(1);

/// Logs to stderr, filtered by `RUST_LOG` or else `default_filter`; JSON lines with
/// `json`, colours only on a terminal.
pub fn init_tracing(json: bool, default_filter: &str) {
    use tracing_subscriber::EnvFilter;
    let filter =
        EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(default_filter));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()));
    if json {
        builder.json().init();
    } else {
        builder.init();
    }
}

/// A multi-threaded tokio runtime with I/O and timers.
///
/// # Errors
/// The runtime cannot be built (no threads).
pub fn multi_thread() -> std::io::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
}

/// Resolves at the first SIGTERM or SIGINT (Ctrl-C).
pub async fn wait_for_signal() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        if let Ok(mut term) = signal(SignalKind::terminate()) {
            tokio::select! {
                _ = term.recv() => {}
                _ = tokio::signal::ctrl_c() => {}
            }
            return;
        }
    }
    let _ = tokio::signal::ctrl_c().await;
}
