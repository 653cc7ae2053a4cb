//! Server paths taken out of texts that clients read (a run's or a solve's error):
//! a file under one of the server's folders is named relative to it, and any other
//! absolute path by its file name alone, so that nobody who can read a run learns
//! where the server keeps its data, its binaries or its temporary files.

use std::path::Path;

/// `text` with every path under `roots` named relative to its root, the roots
/// themselves as `<server folder>`, and every other absolute path (a word that
/// starts with `/` and names a folder) by its last component.
#[must_use]
pub fn server_paths(text: &str, roots: &[&Path]) -> String {
    let mut out = text.to_owned();
    for root in roots {
        let Some(r) = root.to_str().map(|r| r.trim_end_matches('/')) else {
            continue;
        };
        if r.is_empty() {
            continue;
        }
        out = out
            .replace(&format!("{r}/"), "")
            .replace(r, "<server folder>");
    }
    out.split_inclusive(char::is_whitespace)
        .map(|word| {
            let trimmed = word.trim_end();
            let lead = trimmed
                .find(|c: char| !matches!(c, '"' | '\'' | '(' | '`' | '['))
                .unwrap_or(trimmed.len());
            let (quote, path) = trimmed.split_at(lead);
            if path.starts_with('/') && path[1..].contains('/') {
                let tail = path.trim_end_matches(|c: char| {
                    matches!(c, '"' | '\'' | ')' | '`' | ']' | ':' | ',' | '.')
                });
                let rest = &path[tail.len()..];
                let name = tail.rsplit('/').find(|p| !p.is_empty()).unwrap_or("");
                format!("{quote}{name}{rest}{}", &word[trimmed.len()..])
            } else {
                word.to_owned()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_under_a_root_become_relative_and_others_lose_their_folders() {
        let data = Path::new("/srv/moorfarm/data");
        let text = "/srv/moorfarm/data/traces/1/2-1.mftz: No such file; cannot start the \
                    training process /usr/local/bin/coordinator: denied (\"/tmp/x/y.json\")";
        assert_eq!(
            server_paths(text, &[data]),
            "traces/1/2-1.mftz: No such file; cannot start the training process \
             coordinator: denied (\"y.json\")"
        );
        assert_eq!(
            server_paths("in /srv/moorfarm/data", &[data]),
            "in <server folder>"
        );
        // Words that are not absolute paths stay as they are.
        let plain = "lines 1/2 and 3 (a/b) at 0.5 m/s";
        assert_eq!(server_paths(plain, &[data]), plain);
    }
}
