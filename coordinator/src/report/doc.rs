//! A tiny document model rendered twice: Markdown (figures as files beside it) and a
//! self-contained HTML page (figures inlined as SVG, styles inline, no external
//! resource), so the report opens offline from a single file.

use std::fmt::Write as _;

/// One block of the report.
#[derive(Debug, Clone)]
pub enum Block {
    /// A heading of level 1–3.
    Heading(u8, String),
    /// A paragraph (plain text; `code` spans in backticks are kept as code).
    Para(String),
    /// A note set apart (warnings such as "not the paper's numbers").
    Note(String),
    /// A table: header and rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// A figure: file name (under `figures/`), caption, SVG text.
    Figure(String, String, String),
    /// A code block (commands).
    Code(String),
}

/// HTML-escapes text.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Escaped text with `backtick` spans as `<code>`.
fn inline_html(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{}</code>", escape(part));
        } else {
            out.push_str(&escape(part));
        }
    }
    out
}

/// Markdown rendering (figures referenced as `figures/NAME`).
pub fn markdown(blocks: &[Block]) -> String {
    let mut out = String::new();
    for b in blocks {
        match b {
            Block::Heading(level, text) => {
                let _ = writeln!(out, "{} {text}\n", "#".repeat(usize::from(*level)));
            }
            Block::Para(text) => {
                let _ = writeln!(out, "{text}\n");
            }
            Block::Note(text) => {
                let _ = writeln!(out, "> **Note.** {text}\n");
            }
            Block::Table(header, rows) => {
                let _ = writeln!(out, "| {} |", header.join(" | "));
                let _ = writeln!(out, "|{}", "---|".repeat(header.len()));
                for r in rows {
                    let _ = writeln!(out, "| {} |", r.join(" | "));
                }
                out.push('\n');
            }
            Block::Figure(name, caption, _) => {
                let _ = writeln!(out, "![{caption}](figures/{name})\n\n*{caption}*\n");
            }
            Block::Code(text) => {
                let _ = writeln!(out, "```sh\n{text}\n```\n");
            }
        }
    }
    out
}

/// Style sheet of the HTML page.
const CSS: &str = "body{font-family:system-ui,sans-serif;max-width:1180px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}\
th{background:#f2f2f2}td:first-child,th:first-child{text-align:left}figure{margin:1.5em 0}figure svg{max-width:100%;height:auto}\
figcaption{font-style:italic;color:#555}.note{background:#fff4d6;border-left:4px solid #e0a800;padding:0.6em 1em}\
pre{background:#f6f6f6;padding:0.8em;overflow-x:auto}";

/// Self-contained HTML rendering.
pub fn html(title: &str, blocks: &[Block]) -> String {
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{CSS}</style></head><body>\n",
        escape(title)
    );
    for b in blocks {
        match b {
            Block::Heading(level, text) => {
                let _ = writeln!(out, "<h{level}>{}</h{level}>", inline_html(text));
            }
            Block::Para(text) => {
                let _ = writeln!(out, "<p>{}</p>", inline_html(text));
            }
            Block::Note(text) => {
                let _ = writeln!(
                    out,
                    "<p class=\"note\"><b>Note.</b> {}</p>",
                    inline_html(text)
                );
            }
            Block::Table(header, rows) => {
                out.push_str("<table><tr>");
                for h in header {
                    let _ = write!(out, "<th>{}</th>", inline_html(h));
                }
                out.push_str("</tr>\n");
                for r in rows {
                    out.push_str("<tr>");
                    for c in r {
                        let _ = write!(out, "<td>{}</td>", inline_html(c));
                    }
                    out.push_str("</tr>\n");
                }
                out.push_str("</table>\n");
            }
            Block::Figure(_, caption, svg) => {
                let body = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
                let _ = writeln!(
                    out,
                    "<figure>{body}<figcaption>{}</figcaption></figure>",
                    inline_html(caption)
                );
            }
            Block::Code(text) => {
                let _ = writeln!(out, "<pre><code>{}</code></pre>", escape(text));
            }
        }
    }
    out.push_str("</body></html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_renderings_carry_every_block_and_html_is_escaped() {
        let blocks = vec![
            Block::Heading(1, "Report <1>".into()),
            Block::Para("run `train predict` & see".into()),
            Block::Table(
                vec!["a".into(), "b".into()],
                vec![vec!["1".into(), "2".into()]],
            ),
            Block::Figure("f.svg".into(), "cap".into(), "<?xml?><svg></svg>".into()),
        ];
        let md = markdown(&blocks);
        assert!(md.contains("# Report <1>") && md.contains("| 1 | 2 |"));
        assert!(md.contains("![cap](figures/f.svg)"));
        let h = html("t", &blocks);
        assert!(h.contains("<h1>Report &lt;1&gt;</h1>"));
        assert!(h.contains("<code>train predict</code> &amp; see"));
        assert!(
            h.contains("<figure><svg></svg>"),
            "SVG inlined without its XML prolog"
        );
        assert!(!h.contains("src=\"http"), "no external resource");
    }
}
