//! Value parsers for clap: lists of numbers, material specs with an integer range, plot targets.

use std::path::PathBuf;

use thinning::io::plot::PlotFormat;
use thinning::model::{Material, ModelError};
use thiserror::Error;

/// Longest material range accepted (one curve each).
const MAX_RANGE: i64 = 20;

/// Why a flag's value could not be read; clap prefixes the flag and the value.
#[derive(Debug, Error)]
pub enum ParseError {
    /// An item of a list that is not a number.
    #[error("'{item}' is not a number (expected {expected})")]
    NotANumber {
        /// the item
        item: String,
        /// what the flag takes
        expected: &'static str,
    },
    /// A list of the wrong length.
    #[error("{count} value(s) given (expected {expected})")]
    Count {
        /// how many were given
        count: usize,
        /// what the flag takes
        expected: &'static str,
    },
    /// A range that is not `A..B` with integers A <= B.
    #[error("range '{range}' is not allowed (expected integers A..B with A <= B, at most {MAX_RANGE} values)")]
    Range {
        /// the range as given
        range: String,
    },
    /// A real range that is not `A..B` with finite A < B.
    #[error("range '{range}' is not allowed (expected finite numbers A..B with A < B)")]
    Span {
        /// the range as given
        range: String,
    },
    /// A plot file that is neither PNG nor SVG.
    #[error("plot format of '{path}' is not known (allowed: .png, .svg)")]
    PlotFormat {
        /// the path as given
        path: String,
    },
    /// The material spec itself.
    #[error(transparent)]
    Material(#[from] ModelError),
}

/// Two numbers `L1,L2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair(pub f64, pub f64);

/// A non-empty list of numbers `A,B,...`.
#[derive(Clone, Debug, PartialEq)]
pub struct List(pub Vec<f64>);

/// One or more materials, from a spec with at most one integer range (`arruda-boyce:n=2..7`).
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialSet(pub Vec<Material>);

/// A plot file and its format.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotTarget {
    /// where
    pub path: PathBuf,
    /// PNG or SVG
    pub format: PlotFormat,
}

fn numbers(text: &str, expected: &'static str) -> Result<Vec<f64>, ParseError> {
    text.split(',')
        .map(|item| {
            item.trim().parse::<f64>().map_err(|_| ParseError::NotANumber {
                item: item.to_string(),
                expected,
            })
        })
        .collect()
}

/// `L1,L2`: exactly two numbers (their admissibility is the model's to check).
pub fn pair(text: &str) -> Result<Pair, ParseError> {
    const EXPECTED: &str = "two stretches L1,L2";
    match numbers(text, EXPECTED)?.as_slice() {
        [a, b] => Ok(Pair(*a, *b)),
        other => Err(ParseError::Count {
            count: other.len(),
            expected: EXPECTED,
        }),
    }
}

/// `A,B,...`: one or more numbers.
pub fn list(text: &str) -> Result<List, ParseError> {
    numbers(text, "a comma-separated list of numbers, e.g. 0.5,1,2").map(List)
}

/// A material spec, where one parameter may be an integer range `A..B` (e.g. `arruda-boyce:n=2..7`).
pub fn material_set(spec: &str) -> Result<MaterialSet, ParseError> {
    let Some((head, tail)) = spec.split_once("..") else {
        return Ok(MaterialSet(vec![spec.parse()?]));
    };
    // head ends in `key=A`, tail starts with `B` up to the next parameter
    let a_start = head.rfind(['=', ',', ':']).map_or(0, |k| k + 1);
    let b_end = tail.find(',').unwrap_or(tail.len());
    let range = || ParseError::Range {
        range: format!("{}..{}", &head[a_start..], &tail[..b_end]),
    };
    let a: i64 = head[a_start..].trim().parse().map_err(|_| range())?;
    let b: i64 = tail[..b_end].trim().parse().map_err(|_| range())?;
    if a > b || b - a >= MAX_RANGE {
        return Err(range());
    }
    let materials = (a..=b)
        .map(|k| format!("{}{k}{}", &head[..a_start], &tail[b_end..]).parse::<Material>())
        .collect::<Result<Vec<_>, _>>()?;
    Ok(MaterialSet(materials))
}

/// A range `A..B` of real numbers, A < B.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span(pub f64, pub f64);

/// `A..B`: two numbers with A < B.
pub fn span(text: &str) -> Result<Span, ParseError> {
    const EXPECTED: &str = "a range A..B with A < B";
    let bad = || ParseError::Span {
        range: text.to_string(),
    };
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let number = |item: &str| {
        item.trim().parse::<f64>().map_err(|_| ParseError::NotANumber {
            item: item.to_string(),
            expected: EXPECTED,
        })
    };
    let (a, b) = (number(a)?, number(b)?);
    if a.is_finite() && b.is_finite() && a < b {
        Ok(Span(a, b))
    } else {
        Err(ParseError::Span {
            range: text.to_string(),
        })
    }
}

/// Where a CSV goes: a file, or standard output (`-`).
#[derive(Clone, Debug, PartialEq)]
pub enum CsvTarget {
    /// standard output, given as `-`
    Stdout,
    /// this file
    File(PathBuf),
}

/// A CSV path, `-` meaning standard output.
pub fn csv_target(text: &str) -> Result<CsvTarget, std::convert::Infallible> {
    Ok(match text {
        "-" => CsvTarget::Stdout,
        path => CsvTarget::File(PathBuf::from(path)),
    })
}

/// A `.png` or `.svg` path.
pub fn plot_target(text: &str) -> Result<PlotTarget, ParseError> {
    let path = PathBuf::from(text);
    let format = PlotFormat::from_path(&path).ok_or_else(|| ParseError::PlotFormat { path: text.to_string() })?;
    Ok(PlotTarget { path, format })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_and_pairs() {
        assert_eq!(pair("1.5, 2").unwrap(), Pair(1.5, 2.0));
        assert!(matches!(pair("1"), Err(ParseError::Count { count: 1, .. })));
        assert!(matches!(pair("1,2,3"), Err(ParseError::Count { count: 3, .. })));
        assert!(matches!(pair("1,x"), Err(ParseError::NotANumber { .. })));
        assert_eq!(list("0.5,1,2,3").unwrap(), List(vec![0.5, 1.0, 2.0, 3.0]));
        assert_eq!(span("1..2.5").unwrap(), Span(1.0, 2.5));
        assert!(matches!(span("2..1"), Err(ParseError::Span { .. })));
        assert!(matches!(span("2"), Err(ParseError::Span { .. })));
        assert!(matches!(span("1..x"), Err(ParseError::NotANumber { .. })));
        assert!(matches!(list("0.5,,1"), Err(ParseError::NotANumber { .. })));
    }

    #[test]
    fn material_ranges_expand() {
        let set = material_set("arruda-boyce:n=2..7").unwrap();
        let names: Vec<String> = set.0.iter().map(|m| m.to_string()).collect();
        assert_eq!(names[0], "arruda-boyce:n=2");
        assert_eq!(names.len(), 6);
        assert_eq!(names[5], "arruda-boyce:n=7");
        let set = material_set("wlc-gent:b=-5,jm=60..62").unwrap();
        assert_eq!(set.0.len(), 3);
        assert_eq!(set.0[2], Material::wlc_gent(-5.0, 62.0).unwrap());
        assert_eq!(material_set("neo-hookean").unwrap().0, vec![Material::NeoHookean]);
        assert!(matches!(
            material_set("arruda-boyce:n=7..2"),
            Err(ParseError::Range { .. })
        ));
        assert!(matches!(
            material_set("arruda-boyce:n=1..x"),
            Err(ParseError::Range { .. })
        ));
        assert!(matches!(
            material_set("arruda-boyce:n=0..2"),
            Err(ParseError::Material(_))
        ));
        assert!(matches!(
            material_set("arruda-boyce:n=1..100"),
            Err(ParseError::Range { .. })
        ));
    }
}
