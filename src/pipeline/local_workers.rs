//! The local worker processes of `coordinator run`: the coordinator's own executable
//! started as `coordinator worker --join URL …`, i.e. exactly the worker a remote
//! machine runs, joined over HTTP. Their logs go to files in the run folder; a worker
//! that dies is restarted (its lease expires and the case is handed out again).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use anyhow::Context as _;

/// Restarts allowed per worker slot before the run gives up on it.
pub const MAX_RESTARTS: u32 = 3;

/// What a worker slot needs to (re)start its process.
#[derive(Debug)]
struct Slot {
    name: String,
    child: Option<Child>,
    restarts: u32,
    cache_dir: PathBuf,
    log: PathBuf,
}

/// The local workers of one run.
#[derive(Debug)]
pub struct LocalWorkers {
    url: String,
    token: String,
    jobs: usize,
    log_json: bool,
    slots: Vec<Slot>,
}

impl LocalWorkers {
    /// Starts `count` workers of `jobs` concurrent cases each, joined to `url`; caches
    /// and logs under `dir`.
    ///
    /// # Errors
    /// The executable cannot be found or started.
    pub fn start(
        url: &str,
        token: &str,
        count: usize,
        jobs: usize,
        dir: &Path,
        log_json: bool,
    ) -> anyhow::Result<Self> {
        let mut me = Self {
            url: url.to_owned(),
            token: token.to_owned(),
            jobs,
            log_json,
            slots: (0..count)
                .map(|k| Slot {
                    name: format!("local-{}", k + 1),
                    child: None,
                    restarts: 0,
                    cache_dir: dir.join("workers").join(format!("{}", k + 1)),
                    log: dir.join("logs").join(format!("worker-{}.log", k + 1)),
                })
                .collect(),
        };
        std::fs::create_dir_all(dir.join("logs"))?;
        for k in 0..count {
            me.spawn(k)?;
        }
        Ok(me)
    }

    fn spawn(&mut self, k: usize) -> anyhow::Result<()> {
        let exe = std::env::current_exe().context("locating the coordinator executable")?;
        let slot = &mut self.slots[k];
        let log = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&slot.log)
            .with_context(|| slot.log.display().to_string())?;
        let mut cmd = Command::new(exe);
        cmd.arg("worker")
            .arg("--join")
            .arg(&self.url)
            .arg("--jobs")
            .arg(self.jobs.to_string())
            .arg("--exit-when-idle")
            .arg("--name")
            .arg(&slot.name)
            .arg("--cache-dir")
            .arg(&slot.cache_dir)
            .env("MOORFARM_WORKER_TOKEN", &self.token)
            .stdin(Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log);
        if self.log_json {
            cmd.arg("--log-json");
        }
        slot.child = Some(cmd.spawn().context("starting a local worker")?);
        Ok(())
    }

    /// Restarts workers that died (not those that finished: they exit 0 when the
    /// campaign has no work left). Returns the number still running.
    ///
    /// # Errors
    /// A slot exceeded [`MAX_RESTARTS`], or a restart failed.
    pub fn supervise(&mut self) -> anyhow::Result<usize> {
        let mut running = 0;
        for k in 0..self.slots.len() {
            let status = match self.slots[k].child.as_mut() {
                Some(c) => c.try_wait()?,
                None => continue,
            };
            match status {
                None => running += 1,
                Some(s) if s.success() => self.slots[k].child = None,
                Some(s) => {
                    let slot = &mut self.slots[k];
                    slot.restarts += 1;
                    anyhow::ensure!(
                        slot.restarts <= MAX_RESTARTS,
                        "worker {} died {} times (last: {s}); see {}",
                        slot.name,
                        slot.restarts,
                        slot.log.display()
                    );
                    tracing::warn!(worker = %slot.name, status = %s, "local worker died: restarting");
                    self.spawn(k)?;
                    running += 1;
                }
            }
        }
        Ok(running)
    }

    /// Asks every worker to stop (SIGTERM: they release their leases) and waits.
    pub fn stop(&mut self) {
        for slot in &mut self.slots {
            if let Some(mut child) = slot.child.take() {
                terminate(&mut child);
            }
        }
    }
}

impl Drop for LocalWorkers {
    fn drop(&mut self) {
        self.stop();
    }
}

/// SIGTERM, a grace period, then SIGKILL.
fn terminate(child: &mut Child) {
    /// Time a worker gets to release its leases.
    const GRACE: std::time::Duration = std::time::Duration::from_secs(10);
    #[cfg(unix)]
    {
        // kill(1) rather than libc: the workspace denies unsafe code.
        let _ = Command::new("kill")
            .arg("-TERM")
            .arg(child.id().to_string())
            .status();
        let start = std::time::Instant::now();
        while start.elapsed() < GRACE {
            if matches!(child.try_wait(), Ok(Some(_))) {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
    }
    let _ = child.kill();
    let _ = child.wait();
}
