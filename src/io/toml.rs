//! TOML read into typed values, every error located as compilers show theirs: the key path of a
//! key that is unknown or of the wrong type (`film.betta`, `voltage.points[1]`), the message, and
//! where the text has a span for it, the file, line and column, then the line itself with a caret
//! under the column:
//!
//! ```text
//! invalid array; expected `]`
//!  --> scene.toml:2:9
//!   |
//! 2 | n = [64 64]
//!   |         ^
//! ```

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

/// Where in a text an error is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// the line, from 1
    pub line: usize,
    /// the column, in characters from 1
    pub column: usize,
    /// the length of the span on that line, in characters (at least 1)
    pub width: usize,
    /// the text of the line
    pub text: String,
}

impl Location {
    /// The location of the byte range `span` of `text` (its start clamped to the text).
    pub fn of(text: &str, span: std::ops::Range<usize>) -> Self {
        let mut start = span.start.min(text.len());
        while !text.is_char_boundary(start) {
            start -= 1;
        }
        let line_start = text[..start].rfind('\n').map_or(0, |k| k + 1);
        let line_end = text[start..].find('\n').map_or(text.len(), |k| start + k);
        let line_text = text[line_start..line_end].trim_end_matches('\r');
        let end = span.end.clamp(start, line_start + line_text.len());
        Location {
            line: text[..start].matches('\n').count() + 1,
            column: text[line_start..start].chars().count() + 1,
            width: text[start..end].chars().count().max(1),
            text: line_text.to_string(),
        }
    }
}

/// A TOML text that cannot be read as the type asked for.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct TomlError {
    /// the file the text is, if it is one
    pub file: Option<PathBuf>,
    /// the dotted path of the key the error is about; empty for a syntax error
    pub key: String,
    /// what is wrong, on one line
    pub message: String,
    /// where, if the parser knows
    pub at: Option<Location>,
}

impl TomlError {
    /// An error of no key and no place (e.g. a tree that cannot be written back).
    pub fn unlocated(message: String) -> Self {
        TomlError {
            file: None,
            key: String::new(),
            message,
            at: None,
        }
    }

    /// The error, its text being the file `path`.
    pub fn in_file(self, path: &Path) -> Self {
        TomlError {
            file: Some(path.to_path_buf()),
            ..self
        }
    }

    /// The key and the message, without the location: `film.betta: unknown field ...`.
    pub fn summary(&self) -> String {
        if self.key.is_empty() {
            self.message.clone()
        } else {
            format!("{}: {}", self.key, self.message)
        }
    }
}

impl fmt::Display for TomlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.summary())?;
        let Some(at) = &self.at else { return Ok(()) };
        let number = at.line.to_string();
        let gutter = " ".repeat(number.len());
        match &self.file {
            Some(file) => write!(f, "\n{gutter}--> {}:{}:{}", file.display(), at.line, at.column)?,
            None => write!(f, "\n{gutter}--> line {}, column {}", at.line, at.column)?,
        }
        // the caret under the column: the line's tabs kept, so that it lines up
        let indent: String = (at.text.chars().take(at.column - 1))
            .map(|c| if c == '\t' { '\t' } else { ' ' })
            .collect();
        write!(
            f,
            "\n{gutter} |\n{number} | {}\n{gutter} | {indent}{}",
            at.text,
            "^".repeat(at.width)
        )
    }
}

/// `text` read as a `T`: every TOML read of the crate's goes through here.
pub fn parse<T: DeserializeOwned>(text: &str) -> Result<T, TomlError> {
    serde_path_to_error::deserialize(toml::Deserializer::new(text)).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        TomlError {
            file: None,
            // serde_path_to_error's path of the root
            key: if key == "." { String::new() } else { key },
            message: inner
                .message()
                .trim()
                .lines()
                .map(str::trim)
                .collect::<Vec<_>>()
                .join("; "),
            at: inner.span().map(|span| Location::of(text, span)),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Doc {
        grid: Grid,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Grid {
        n: [u32; 2],
    }

    #[test]
    fn a_syntax_error_gives_its_line_column_and_a_caret() {
        let e = parse::<toml::Table>("# a scene\n[grid]\nn = [64 64]\n").unwrap_err();
        assert_eq!(e.key, "");
        assert_eq!((e.at.as_ref().unwrap().line, e.at.as_ref().unwrap().column), (3, 9));
        let shown = e.in_file(Path::new("s.toml")).to_string();
        assert_eq!(
            shown,
            "invalid array; expected `]`\n --> s.toml:3:9\n  |\n3 | n = [64 64]\n  |         ^"
        );
    }

    #[test]
    fn a_wrong_type_names_its_key_and_marks_the_value() {
        let e = parse::<Doc>("[grid]\nn = \"x\"\n").unwrap_err();
        assert_eq!(e.key, "grid.n");
        let at = e.at.unwrap();
        assert_eq!((at.line, at.column, at.width), (2, 5, 3));
    }

    #[test]
    fn a_caret_past_the_last_line_and_after_a_tab() {
        let at = Location::of("a = [1,\n", 8..8);
        assert_eq!((at.line, at.column, at.text.as_str()), (2, 1, ""));
        let e = TomlError {
            file: None,
            key: String::new(),
            message: "m".to_string(),
            at: Some(Location::of("\tx = é y", 8..9)),
        };
        assert_eq!(
            e.to_string(),
            "m\n --> line 1, column 8\n  |\n1 | \tx = é y\n  | \t      ^"
        );
    }
}
