//! Every `armtwin` command line in `README.md` and `docs/*.md`, checked
//! against the binary's flags: a flag renamed or dropped fails a test naming
//! the file and line where the docs still use it.
//!
//! Two kinds of lines are found. A *command* is what a user copies and
//! runs (`armtwin sweep scenes/seed.toml --layouts 1000 ...`, with `$ `,
//! `# ` or `cargo run --release -- ` before it and `\` continuations
//! joined): it must parse exactly as the binary parses its arguments. A
//! *synopsis* shows a command's form with placeholders (`[--seed S]`,
//! `SCENE`, `...`, `A|B`): each subcommand and `--flag` it names must
//! exist. Commands of the examples (`cargo run --example ...`) are their
//! own programs and are not checked here.

use clap::{CommandFactory, Parser};

/// A command line found in a document.
#[derive(Debug, Clone, PartialEq)]
struct Found {
    /// Where it starts (1-based).
    line: usize,
    /// The words after `armtwin`, continuations joined and a trailing
    /// `# comment` dropped.
    text: String,
    /// Whether it is prose's inline code, which names a command or shows
    /// its form (`armtwin gen --scene SCENE ...`) rather than one to run:
    /// read as a synopsis.
    inline: bool,
}

/// Every `armtwin` command line in `doc`: those in code (indented or
/// fenced) and those in inline code spans of its prose.
fn found_in(doc: &str) -> Vec<Found> {
    let lines: Vec<&str> = doc.lines().collect();
    let mut found = Vec::new();
    let mut fenced = false;
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            i += 1;
            continue;
        }
        let in_code = fenced || line.starts_with("    ");
        if in_code && let Some(start) = command_start(line.trim_start()) {
            let first = i;
            let mut text = start.to_string();
            while text.ends_with('\\') && i + 1 < lines.len() {
                text.pop();
                i += 1;
                text.push(' ');
                text.push_str(lines[i].trim());
            }
            found.push(Found {
                line: first + 1,
                text: without_comment(&text).trim().to_string(),
                inline: false,
            });
        } else if !in_code {
            found.extend(inline_spans(line, i + 1));
        }
        i += 1;
    }
    found
}

/// The words after `armtwin` when `line` (code, leading blanks removed)
/// runs armtwin, behind a prompt or a comment sign or through `cargo run`.
fn command_start(line: &str) -> Option<&str> {
    let line = line
        .strip_prefix("$ ")
        .or_else(|| line.strip_prefix('#').map(str::trim_start))
        .unwrap_or(line);
    let line = line.strip_prefix("exec ").unwrap_or(line);
    line.strip_prefix("armtwin ")
        .or_else(|| line.strip_prefix("cargo run --release -- "))
}

/// `text` up to a `#` that starts a shell comment.
fn without_comment(text: &str) -> &str {
    match text.find(" #") {
        Some(at) => &text[..at],
        None => text,
    }
}

/// The inline code spans of one prose line that name armtwin commands. A
/// span broken across lines is found from the line it starts on, as far
/// as that line goes.
fn inline_spans(line: &str, number: usize) -> Vec<Found> {
    line.split('`')
        .enumerate()
        .filter(|(k, _)| k % 2 == 1)
        .filter_map(|(_, span)| span.strip_prefix("armtwin "))
        .map(|text| Found {
            line: number,
            text: text.trim().to_string(),
            inline: true,
        })
        .chain(
            // An odd count of backticks: the last span goes on to the next line.
            (line.matches('`').count() % 2 == 1)
                .then(|| line.rsplit('`').next())
                .flatten()
                .and_then(|tail| tail.strip_prefix("armtwin "))
                .map(|text| Found {
                    line: number,
                    text: text.trim().to_string(),
                    inline: true,
                }),
        )
        .collect()
}

/// Whether `text` shows a form (placeholders, options in brackets,
/// alternatives, an ellipsis) rather than a command to copy.
fn is_synopsis(text: &str) -> bool {
    text.contains('[')
        || text.contains('|')
        || text.split_whitespace().any(|w| {
            w == "..."
                || w == ".."
                || (!w.starts_with('$')
                    && w.starts_with(|c: char| c.is_ascii_uppercase())
                    && w.chars()
                        .take_while(|c| c.is_ascii_alphabetic())
                        .all(|c| c.is_ascii_uppercase()))
        })
}

/// What is wrong with one documented line, if anything.
fn problem(found: &Found) -> Option<String> {
    if found.inline {
        return synopsis_problem(&found.text);
    }
    command_problem(&found.text)
}

/// What is wrong with a command line in code, if anything: a synopsis's
/// names, or a command's parse.
fn command_problem(text: &str) -> Option<String> {
    if is_synopsis(text) {
        return synopsis_problem(text);
    }
    let words = match shlex::split(text) {
        Some(words) => words,
        None => return Some("unbalanced quotes".into()),
    };
    let args = std::iter::once("armtwin".to_string()).chain(words);
    match crate::Cli::try_parse_from(args) {
        Ok(_) => None,
        Err(e) if !e.use_stderr() => None,
        Err(e) => Some(e.to_string().lines().next().unwrap_or_default().to_string()),
    }
}

/// The first subcommand or flag a synopsis names that does not exist.
fn synopsis_problem(text: &str) -> Option<String> {
    let cli = crate::Cli::command();
    let name = text.split_whitespace().next().unwrap_or_default();
    let Some(sub) = cli.find_subcommand(name) else {
        return Some(format!("no subcommand `{name}`"));
    };
    let longs: Vec<&str> = sub
        .get_arguments()
        .flat_map(|a| {
            a.get_long()
                .into_iter()
                .chain(a.get_all_aliases().into_iter().flatten())
        })
        .chain(["help"])
        .collect();
    let mut rest = text;
    while let Some(at) = rest.find("--") {
        let flag: String = rest[at + 2..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
            .collect();
        rest = &rest[at + 2 + flag.len()..];
        if flag.is_empty() {
            continue;
        }
        if !longs.contains(&flag.as_str()) {
            return Some(format!("`armtwin {name}` has no flag --{flag}"));
        }
    }
    None
}

/// Every problem in `doc` (named `file`), as `file:line: ...`.
fn problems(file: &str, doc: &str) -> Vec<String> {
    found_in(doc)
        .into_iter()
        .filter_map(|f| {
            problem(&f).map(|p| format!("{file}:{}: `armtwin {}`: {p}", f.line, f.text))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// README.md and every page of docs/.
    fn documents() -> Vec<(String, String)> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut files = vec![root.join("README.md")];
        let mut pages: Vec<_> = std::fs::read_dir(root.join("docs"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "md"))
            .collect();
        pages.sort();
        files.extend(pages);
        files
            .into_iter()
            .map(|p| {
                let name = p.strip_prefix(root).unwrap().display().to_string();
                (name, std::fs::read_to_string(&p).unwrap())
            })
            .collect()
    }

    #[test]
    fn every_documented_command_line_parses_with_todays_flags() {
        let mut all = Vec::new();
        let mut counted = 0;
        for (file, doc) in documents() {
            counted += found_in(&doc).len();
            all.extend(problems(&file, &doc));
        }
        assert!(all.is_empty(), "{}", all.join("\n"));
        // The docs show dozens; finding none would mean the finder broke.
        assert!(counted > 30, "found only {counted} command lines");
    }

    #[test]
    fn a_misspelt_or_dropped_flag_is_named_with_its_file_and_line() {
        let doc = "Run it:\n\n    armtwin run scenes/seed.toml --json\n    \
                   $ armtwin sweep scenes/seed.toml --layout 10 \\\n        --planner astar\n\n\
                   and `armtwin gen --obstacles N --sizes MIN..MAX` in prose.\n\n\
                   ```\narmtwin merge SHARD.json ... [--allow-partial] [--plots FILE]\n```\n";
        let found = problems("doc.md", doc);
        assert_eq!(found.len(), 3, "{found:#?}");
        assert!(
            found[0].starts_with("doc.md:4:") && found[0].contains("--layout"),
            "{found:#?}"
        );
        assert!(
            found[1].starts_with("doc.md:7:") && found[1].contains("--sizes"),
            "{found:#?}"
        );
        assert!(
            found[2].starts_with("doc.md:10:") && found[2].contains("--plots"),
            "{found:#?}"
        );
    }

    #[test]
    fn a_bad_value_in_a_command_fails_but_placeholders_in_a_synopsis_do_not() {
        let problem = command_problem;
        assert!(problem("sweep scenes/seed.toml --layouts ten").is_some());
        assert!(problem("sweep scenes/seed.toml --layouts 9 --planner nope").is_some());
        assert!(
            problem("sweep scenes/seed.toml").is_some(),
            "--layouts is required"
        );
        assert!(problem("sweep SCENE --layouts N [--seed S]").is_none());
        assert!(problem("merge shard-*.json --csv all.csv --plot all.png").is_none());
        assert!(
            problem(
                "sweep scenes/seed.toml --layouts 1000 --out shard-$SLURM_ARRAY_TASK_ID.json --resume"
            )
            .is_none()
        );
        assert!(problem("frobnicate SCENE").is_some());
    }
}
