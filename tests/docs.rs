//! The documentation a clone carries: every link in the front page and in `docs/` (and
//! the other top-level documents) resolves inside the repository — a file or folder
//! that exists and, for `#fragment`, a heading of that file — and the front page stays
//! a front page (at most [`FRONT_PAGE_MAX_LINES`] lines).
//!
//! Links are Markdown's inline form, `[text](target)` and `![alt](target)`, outside
//! fenced code blocks and inline code. A link out of the repository (`http…`) is
//! refused: a clone may be read without the internet, and what the pages rely on is
//! meant to be in `docs/` with its sources named.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

/// The front page's budget: what it is, why, the two commands, what you get, where to
/// go next.
const FRONT_PAGE_MAX_LINES: usize = 150;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The documents whose links are checked.
fn documents() -> Vec<PathBuf> {
    let root = root();
    let mut out: Vec<PathBuf> = [
        "README.md",
        "BENCHMARKS.md",
        "ARCHITECTURE.md",
        "deploy/README.md",
    ]
    .iter()
    .map(|p| root.join(p))
    .filter(|p| p.exists())
    .collect();
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/ exists")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    out.extend(docs);
    out
}

/// The text outside fenced code blocks and inline code spans, line by line.
fn prose(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut fenced = false;
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        // Drop inline code: every other backtick-delimited piece.
        let kept: String = line
            .split('`')
            .enumerate()
            .filter(|(i, _)| i % 2 == 0)
            .map(|(_, s)| s)
            .collect::<Vec<_>>()
            .join(" ");
        out.push((n + 1, kept));
    }
    out
}

/// The targets of the inline links of one line.
fn link_targets(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let bytes = line.as_bytes();
    let mut i = 0;
    while let Some(pos) = line[i..].find("](") {
        let start = i + pos + 2;
        // The link text must open with '[' somewhere before on the line.
        if !line[..i + pos].contains('[') {
            i = start;
            continue;
        }
        let mut depth = 1;
        let mut end = start;
        while end < bytes.len() {
            match bytes[end] {
                b'(' => depth += 1,
                b')' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            end += 1;
        }
        let target = line[start..end.min(line.len())].trim();
        // An optional title: `(path "title")`.
        let target = target.split_whitespace().next().unwrap_or("");
        out.push(target.trim_matches(|c| c == '<' || c == '>').to_owned());
        i = end.min(line.len());
    }
    out
}

/// GitHub's anchor of a heading: lower case, punctuation other than '-' and '_'
/// dropped, spaces to '-'.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let mut fenced = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        }
        if !fenced && line.starts_with('#') {
            out.push(slug(line.trim_start_matches('#').replace('`', "").as_str()));
        }
    }
    out
}

fn broken_links() -> Vec<String> {
    let root = root();
    let mut broken = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("readable document");
        let shown = doc
            .strip_prefix(&root)
            .unwrap_or(&doc)
            .display()
            .to_string();
        for (line, kept) in prose(&text) {
            for target in link_targets(&kept) {
                let at = format!("{shown}:{line}: ({target})");
                if target.contains("://") || target.starts_with("mailto:") {
                    broken.push(format!("{at} leaves the repository"));
                    continue;
                }
                let (file, fragment) = match target.split_once('#') {
                    Some((f, a)) => (f, Some(a)),
                    None => (target.as_str(), None),
                };
                let resolved = if file.is_empty() {
                    doc.clone()
                } else {
                    doc.parent().unwrap_or(&root).join(file)
                };
                let Ok(canonical) = resolved.canonicalize() else {
                    broken.push(format!("{at} names no file"));
                    continue;
                };
                if !canonical.starts_with(root.canonicalize().unwrap_or_else(|_| root.clone())) {
                    broken.push(format!("{at} points outside the repository"));
                    continue;
                }
                if let Some(fragment) = fragment {
                    if !anchors(&canonical).iter().any(|a| a == fragment) {
                        broken.push(format!("{at} names no heading #{fragment}"));
                    }
                }
            }
        }
    }
    broken
}

#[test]
fn every_link_in_the_documentation_resolves_inside_the_repository() {
    let broken = broken_links();
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_checker_finds_links_and_their_anchors() {
    // The parser itself: a link, an image with a title, a nested parenthesis, and
    // code spans that are not links.
    let kept = prose(
        "see [a](docs/a.md#x) and ![i](img.png \"t\") `[no](n.md)`\n```\n[no](fenced.md)\n```",
    );
    let targets: Vec<String> = kept.iter().flat_map(|(_, l)| link_targets(l)).collect();
    assert_eq!(targets, ["docs/a.md#x", "img.png"]);
    assert_eq!(slug(" 4. Hydrostatics"), "4-hydrostatics");
    assert_eq!(
        slug("The pipeline: coordinator run"),
        "the-pipeline-coordinator-run"
    );
}

#[test]
fn the_front_page_stays_short() {
    let text = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let lines = text.lines().count();
    assert!(
        lines <= FRONT_PAGE_MAX_LINES,
        "README.md has {lines} lines; the reference belongs in docs/ (at most {FRONT_PAGE_MAX_LINES})"
    );
}
