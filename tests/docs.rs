//! The documentation: every relative link in README.md, BENCHMARKS.md and docs/*.md resolves to
//! a file of the repository (and a `#anchor` to one of its headings, by GitHub's slug rules), and
//! every `thinning ...` command line they quote, in code blocks and in inline code, names
//! subcommands the built binary has and flags its `--help` lists.

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use crate::common::thinning;

/// The Markdown files checked: README.md, BENCHMARKS.md and every docs/*.md.
fn pages() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut v = vec![root.join("README.md"), root.join("BENCHMARKS.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    v.extend(docs);
    v
}

/// A page as its parts: code-block lines with the block's info string, and prose paragraphs
/// (consecutive lines outside code blocks, joined by spaces), and its headings' text.
#[derive(Default)]
struct Page {
    code: Vec<(String, String)>,
    prose: Vec<String>,
    headings: Vec<String>,
}

fn split(text: &str) -> Page {
    let mut page = Page::default();
    let mut fence: Option<String> = None;
    let mut paragraph: Vec<&str> = Vec::new();
    for line in text.lines() {
        let trimmed = line.trim_start();
        if let Some(info) = trimmed.strip_prefix("```") {
            fence = match fence {
                Some(_) => None,
                None => Some(info.trim().to_string()),
            };
            page.prose.push(paragraph.join(" "));
            paragraph.clear();
        } else if let Some(info) = &fence {
            page.code.push((info.clone(), line.to_string()));
        } else if trimmed.is_empty() {
            page.prose.push(paragraph.join(" "));
            paragraph.clear();
        } else {
            if trimmed.starts_with('#') {
                page.headings.push(trimmed.trim_start_matches('#').trim().to_string());
            }
            paragraph.push(trimmed);
        }
    }
    page.prose.push(paragraph.join(" "));
    page
}

/// The inline code spans of a paragraph, and the paragraph with them blanked out.
fn code_spans(paragraph: &str) -> (Vec<String>, String) {
    let mut spans = Vec::new();
    let mut rest = String::new();
    let mut parts = paragraph.split('`');
    rest.push_str(parts.next().unwrap_or(""));
    while let Some(code) = parts.next() {
        spans.push(code.to_string());
        rest.push_str("``");
        rest.push_str(parts.next().unwrap_or(""));
    }
    (spans, rest)
}

/// GitHub's anchor of a heading: lower case, every character that is not a letter, a digit, a
/// space, `-` or `_` dropped, spaces turned into `-`; the n-th repeat of a slug gets `-n`.
fn slugs(headings: &[String]) -> BTreeSet<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = BTreeSet::new();
    for h in headings {
        let slug: String = h
            .to_lowercase()
            .chars()
            .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let n = seen.entry(slug.clone()).or_insert(0);
        out.insert(if *n == 0 { slug.clone() } else { format!("{slug}-{n}") });
        *n += 1;
    }
    out
}

/// The targets of the `[text](target)` and `![alt](target)` links of a paragraph (code spans
/// blanked out beforehand).
fn link_targets(text: &str) -> Vec<String> {
    text.match_indices("](")
        .filter_map(|(i, _)| {
            let rest = &text[i + 2..];
            rest.find(')').map(|end| rest[..end].trim().to_string())
        })
        .collect()
}

/// Every relative link's problem, as `page: target: what is wrong`.
fn broken_links(page: &Path, parts: &Page) -> Vec<String> {
    let mut bad = Vec::new();
    let own_slugs = slugs(&parts.headings);
    for paragraph in &parts.prose {
        let (_, text) = code_spans(paragraph);
        for target in link_targets(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let file = page.parent().unwrap().join(path);
            let where_ = format!("{}: ({target})", page.display());
            if !path.is_empty() && !file.exists() {
                bad.push(format!("{where_}: no file {}", file.display()));
                continue;
            }
            let Some(anchor) = anchor else { continue };
            let anchors = if path.is_empty() {
                own_slugs.clone()
            } else {
                let text = std::fs::read_to_string(&file).unwrap_or_default();
                slugs(&split(&text).headings)
            };
            if !anchors.contains(anchor) {
                bad.push(format!("{where_}: no heading with anchor #{anchor}"));
            }
        }
    }
    bad
}

#[test]
fn every_relative_link_resolves() {
    let mut bad = Vec::new();
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        bad.extend(broken_links(&page, &split(&text)));
    }
    assert!(bad.is_empty(), "broken links:\n{}", bad.join("\n"));
}

#[test]
fn every_manual_page_is_in_the_manual_index() {
    let index = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/README.md");
    let parts = split(&std::fs::read_to_string(&index).unwrap());
    let linked: BTreeSet<String> = parts
        .prose
        .iter()
        .flat_map(|p| link_targets(&code_spans(p).1))
        .collect();
    let missing: Vec<String> = pages()
        .iter()
        .filter(|p| p.parent() == index.parent() && **p != index)
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .filter(|name| !linked.contains(name))
        .collect();
    assert!(missing.is_empty(), "not linked from docs/README.md: {missing:?}");
}

/// Shell words of a command line, with quotes removed; operators (`|`, `;`, `&&`, `>`, `<`) and
/// comments end the command, whose words are returned.
fn shell_words(line: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut quote: Option<char> = None;
    for c in line.chars() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => word.push(c),
            None if c == '\'' || c == '"' => quote = Some(c),
            None if c.is_whitespace() => {
                if !word.is_empty() {
                    words.push(std::mem::take(&mut word));
                }
            }
            None if matches!(c, ';' | '>' | '<') => break,
            None if word.is_empty() && matches!(c, '|' | '&' | '#') => break,
            None => word.push(c),
        }
    }
    if !word.is_empty() {
        words.push(word);
    }
    words
}

/// The words after `thinning` (or `cargo run --release --`, or a path ending in `/thinning`) in
/// a command line, if it runs the tool.
fn thinning_args(line: &str) -> Option<Vec<String>> {
    let words = shell_words(line);
    let start = words.iter().position(|w| w == "thinning" || w.ends_with("/thinning"));
    let cargo = words.windows(4).position(|w| w == ["cargo", "run", "--release", "--"]);
    let first = match (start, cargo) {
        (Some(s), Some(c)) if c < s => c + 4,
        (Some(s), _) => s + 1,
        (None, Some(c)) => c + 4,
        (None, None) => return None,
    };
    Some(words[first..].to_vec())
}

/// The command lines a page quotes: the `$ `-prompted lines of its code blocks (every line of a
/// `sh` block), with `\` continuations joined, and its inline code spans.
fn quoted_commands(parts: &Page) -> Vec<String> {
    let mut lines = Vec::new();
    let mut pending = String::new();
    for (info, line) in &parts.code {
        let line = line.trim();
        let command = match line.strip_prefix("$ ") {
            Some(c) => c,
            None if !pending.is_empty() || info == "sh" => line,
            None => continue,
        };
        pending.push_str(command.trim_end_matches('\\'));
        pending.push(' ');
        if !command.ends_with('\\') {
            lines.push(std::mem::take(&mut pending));
        }
    }
    for paragraph in &parts.prose {
        lines.extend(code_spans(paragraph).0);
    }
    lines
}

/// `thinning CHAIN --help` for every chain asked for, run once each.
#[derive(Default)]
struct Helps(HashMap<Vec<String>, Option<String>>);

impl Helps {
    /// The help text of `chain`, `None` when `--help` does not exit 0.
    fn of(&mut self, chain: &[String]) -> Option<&str> {
        self.0
            .entry(chain.to_vec())
            .or_insert_with(|| {
                let mut args = chain.to_vec();
                args.push("--help".into());
                let out = thinning(&args);
                out.status.success().then(|| String::from_utf8(out.stdout).unwrap())
            })
            .as_deref()
    }

    /// The subcommands a help text lists in its "Commands:" section (`help` aside).
    fn subcommands(&mut self, chain: &[String]) -> Vec<String> {
        let Some(help) = self.of(chain) else { return Vec::new() };
        help.lines()
            .skip_while(|l| l.trim() != "Commands:")
            .skip(1)
            .take_while(|l| l.starts_with("  "))
            .filter_map(|l| l.split_whitespace().next())
            .filter(|name| *name != "help")
            .map(str::to_string)
            .collect()
    }
}

/// Whether `help` names `flag` as a whole word (`--out` is not `--outputs`).
fn names_flag(help: &str, flag: &str) -> bool {
    help.match_indices(flag).any(|(i, _)| {
        let next = help[i + flag.len()..].chars().next();
        !next.is_some_and(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    })
}

/// What is wrong with one quoted command's words (after `thinning`), if anything.
fn command_problem(helps: &mut Helps, args: &[String]) -> Option<String> {
    let words: Vec<String> = args
        .iter()
        .map(|w| w.trim_matches(|c| "[](),".contains(c)).to_string())
        .collect();
    let mut chain: Vec<String> = Vec::new();
    for word in &words {
        // a placeholder (SCENE, REC.mcap, ...) is a positional word, never a subcommand
        let placeholder = word.chars().any(|c| c.is_ascii_uppercase()) || !word.chars().any(|c| c.is_ascii_lowercase());
        if word.starts_with('-') || placeholder {
            break;
        }
        if !helps.subcommands(&chain).contains(word) {
            if chain.is_empty() {
                return Some(format!("'{word}' is not a subcommand"));
            }
            break;
        }
        chain.push(word.clone());
    }
    let Some(help) = helps.of(&chain) else {
        return Some(format!("`thinning {} --help` fails", chain.join(" ")));
    };
    let flags: Vec<&str> = words
        .iter()
        .filter(|w| w.starts_with("--") && w.len() > 2)
        .map(|w| w.split('=').next().unwrap())
        .filter(|f| !names_flag(help, f))
        .collect();
    (!flags.is_empty()).then(|| {
        format!(
            "`thinning {} --help` does not list {}",
            chain.join(" "),
            flags.join(", ")
        )
    })
}

#[test]
fn every_quoted_command_line_parses() {
    let mut helps = Helps::default();
    let mut bad = Vec::new();
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        for line in quoted_commands(&split(&text)) {
            let Some(args) = thinning_args(&line) else { continue };
            checked += 1;
            if let Some(problem) = command_problem(&mut helps, &args) {
                bad.push(format!("{}: `{}`: {problem}", page.display(), line.trim()));
            }
        }
    }
    assert!(checked > 50, "only {checked} command lines found");
    assert!(bad.is_empty(), "command lines that do not parse:\n{}", bad.join("\n"));
}
