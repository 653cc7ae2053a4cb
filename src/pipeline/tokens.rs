//! The tokens of a `coordinator run` database, kept beside it (`DB.tokens.json`, mode
//! 0600) so that a rerun resumes with the same credentials and remote workers can be
//! given the worker token. `coordinator serve` itself stores only hashes.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde::{Deserialize, Serialize};

use coordinator::store::random_hex;

/// Random bytes per generated token.
const TOKEN_BYTES: usize = 24;

/// Worker and admin tokens and the file they live in.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Tokens {
    /// Worker bearer token.
    pub worker: String,
    /// Admin bearer token.
    pub admin: String,
    /// The file (not serialised).
    #[serde(skip)]
    pub path: PathBuf,
}

impl Tokens {
    /// Flags first, then the file, else new tokens written to the file.
    ///
    /// # Errors
    /// Unreadable or unwritable token file.
    pub fn load_or_create(
        db: &Path,
        worker: Option<&str>,
        admin: Option<&str>,
    ) -> anyhow::Result<Self> {
        let mut name = db.as_os_str().to_owned();
        name.push(".tokens.json");
        let path = PathBuf::from(name);
        let stored: Option<Tokens> = match std::fs::read(&path) {
            Ok(bytes) => Some(
                serde_json::from_slice(&bytes)
                    .with_context(|| format!("{}: not a token file", path.display()))?,
            ),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(e).with_context(|| path.display().to_string()),
        };
        let mut tokens = stored.unwrap_or_else(|| Tokens {
            worker: random_hex(TOKEN_BYTES),
            admin: random_hex(TOKEN_BYTES),
            path: PathBuf::new(),
        });
        if let Some(w) = worker {
            w.clone_into(&mut tokens.worker);
        }
        if let Some(a) = admin {
            a.clone_into(&mut tokens.admin);
        }
        tokens.path = path;
        tokens.save()?;
        Ok(tokens)
    }

    fn save(&self) -> anyhow::Result<()> {
        use std::io::Write as _;
        let mut options = std::fs::OpenOptions::new();
        options.create(true).write(true).truncate(true);
        #[cfg(unix)]
        std::os::unix::fs::OpenOptionsExt::mode(&mut options, 0o600);
        let mut f = options
            .open(&self.path)
            .with_context(|| self.path.display().to_string())?;
        f.write_all(serde_json::to_string_pretty(self)?.as_bytes())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_are_kept_for_the_next_run_and_flags_win() {
        let dir = std::env::temp_dir().join(format!("moorfarm-tokens-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let db = dir.join("x.db");
        let first = Tokens::load_or_create(&db, None, None).unwrap();
        assert_eq!(first.worker.len(), 2 * TOKEN_BYTES);
        let again = Tokens::load_or_create(&db, None, None).unwrap();
        assert_eq!(
            (again.worker, again.admin.clone()),
            (first.worker, first.admin)
        );
        let flagged = Tokens::load_or_create(&db, Some("w"), None).unwrap();
        assert_eq!((flagged.worker.as_str(), flagged.admin), ("w", again.admin));
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            let mode = std::fs::metadata(&flagged.path)
                .unwrap()
                .permissions()
                .mode();
            assert_eq!(mode & 0o077, 0, "readable by others: {mode:o}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
