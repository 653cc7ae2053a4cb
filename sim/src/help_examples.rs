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
