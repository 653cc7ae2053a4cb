//! The example lines that end a command's `--help` (clap's `after_help`), as argument
//! vectors, so that each binary's tests can parse every example it shows a user: a
//! line of the text is an example when, after any `NAME=value` environment
//! assignments, it starts with the program's name.

/// One example: its environment assignments and its words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Example {
    /// `NAME=value` pairs before the program.
    pub env: Vec<(String, String)>,
    /// The program and its arguments.
    pub args: Vec<String>,
}

/// The examples for `program` in `help`. Words are separated by whitespace: examples
/// use no quoting.
pub fn examples(help: &str, program: &str) -> Vec<Example> {
    help.lines()
        .filter_map(|line| {
            let mut words = line.split_whitespace().peekable();
            let mut env = Vec::new();
            while let Some((name, value)) = words
                .peek()
                .filter(|w| !w.starts_with('-'))
                .and_then(|w| w.split_once('='))
            {
                env.push((name.to_owned(), value.to_owned()));
                words.next();
            }
            let args: Vec<String> = words.map(str::to_owned).collect();
            (args.first().map(String::as_str) == Some(program)).then_some(Example { env, args })
        })
        .collect()
}

/// Every example of every visible subcommand of `command` (whose program is
/// `program`), given to `parse`: the commands whose help has none, and the examples
/// `parse` refuses with its reason. For each binary's test that its help examples
/// parse.
pub fn unparsed_examples(
    command: &clap::Command,
    program: &str,
    parse: impl Fn(&Example) -> Result<(), String>,
) -> Vec<String> {
    let mut problems = Vec::new();
    for sub in command.get_subcommands().filter(|s| !s.is_hide_set()) {
        let help = sub
            .get_after_help()
            .map(ToString::to_string)
            .unwrap_or_default();
        let found = examples(&help, program);
        if found.is_empty() {
            problems.push(format!("`{program} {}` has no examples", sub.get_name()));
        }
        for example in found {
            if let Err(e) = parse(&example) {
                problems.push(format!("`{}` does not parse: {e}", example.args.join(" ")));
            }
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn example_lines_and_their_words() {
        let help = "Examples:\n  moorsim case --out t.csv\n  TOKEN=x moorsim hydro --out h\nnot one: moorsim\n";
        let found = examples(help, "moorsim");
        assert_eq!(found.len(), 2);
        assert_eq!(found[0].args, ["moorsim", "case", "--out", "t.csv"]);
        assert!(found[0].env.is_empty());
        assert_eq!(found[1].args, ["moorsim", "hydro", "--out", "h"]);
        assert_eq!(found[1].env, [("TOKEN".to_owned(), "x".to_owned())]);
        assert!(examples(help, "train").is_empty());
    }
}
