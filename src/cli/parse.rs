//! Value parsers for clap: lists of numbers, material specs with an integer range, plot targets.

use std::path::PathBuf;

use thinning::io::plot::PlotFormat;
use thinning::model::{Material, ModelError};
use thiserror::Error;

/// Longest material range accepted (one curve each).
const MAX_RANGE: i64 = 20;

/// Why a flag's value could not be read; clap prefixes the flag and the value.
#[derive(Debug, Error)]
pub(crate) enum ParseError {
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
pub(crate) struct Pair(pub f64, pub f64);

/// A non-empty list of numbers `A,B,...`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct List(pub Vec<f64>);

/// One or more materials, from a spec with at most one integer range (`arruda-boyce:n=2..7`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MaterialSet(pub Vec<Material>);

/// A plot file and its format.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PlotTarget {
    /// where
    pub(crate) path: PathBuf,
    /// PNG or SVG
    pub(crate) format: PlotFormat,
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
pub(crate) fn pair(text: &str) -> Result<Pair, ParseError> {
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
pub(crate) fn list(text: &str) -> Result<List, ParseError> {
    numbers(text, "a comma-separated list of numbers, e.g. 0.5,1,2").map(List)
}

/// A spec split at its range `A..B`: (text before A, A, B, text after B); none without a range.
fn split_range(spec: &str) -> Option<(&str, &str, &str, &str)> {
    let (head, tail) = spec.split_once("..")?;
    // head ends in `key=A`, tail starts with `B` up to the next parameter
    let a_start = head.rfind(['=', ',', ':']).map_or(0, |k| k + 1);
    let b_end = tail.find(',').unwrap_or(tail.len());
    Some((&head[..a_start], &head[a_start..], &tail[..b_end], &tail[b_end..]))
}

/// A material spec, where one parameter may be an integer range `A..B` (e.g. `arruda-boyce:n=2..7`).
pub(crate) fn material_set(spec: &str) -> Result<MaterialSet, ParseError> {
    let Some((before, a, b, after)) = split_range(spec) else {
        return Ok(MaterialSet(vec![spec.parse()?]));
    };
    let range = || ParseError::Range {
        range: format!("{a}..{b}"),
    };
    let a: i64 = a.trim().parse().map_err(|_| range())?;
    let b: i64 = b.trim().parse().map_err(|_| range())?;
    if a > b || b - a >= MAX_RANGE {
        return Err(range());
    }
    let materials = (a..=b)
        .map(|k| format!("{before}{k}{after}").parse::<Material>())
        .collect::<Result<Vec<_>, _>>()?;
    Ok(MaterialSet(materials))
}

/// A material family: a spec with one parameter a real range `A..B` (e.g. `gent:jm=20..200`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MaterialFamily {
    /// the spec before the range, ending in `key=`
    before: String,
    /// the spec after the range
    after: String,
    /// the parameter's name
    pub(crate) parameter: String,
    /// its range
    pub(crate) range: Span,
}

impl MaterialFamily {
    /// The member with the parameter at `value`.
    pub(crate) fn at(&self, value: f64) -> Result<Material, ModelError> {
        format!("{}{value}{}", self.before, self.after).parse()
    }
}

/// A material spec with one real range, e.g. `gent:jm=20..200`; both ends must be materials.
pub(crate) fn material_family(spec: &str) -> Result<MaterialFamily, ParseError> {
    let (before, a, b, after) = split_range(spec).ok_or_else(|| ParseError::Span {
        range: spec.to_string(),
    })?;
    let range = span(&format!("{a}..{b}"))?;
    let parameter = before
        .trim_end_matches('=')
        .rsplit([',', ':'])
        .next()
        .unwrap_or_default()
        .to_string();
    let family = MaterialFamily {
        before: before.to_string(),
        after: after.to_string(),
        parameter,
        range,
    };
    family.at(range.0)?;
    family.at(range.1)?;
    Ok(family)
}

/// A range `A..B` of real numbers, A < B.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Span(pub f64, pub f64);

/// `A..B`: two numbers with A < B.
pub(crate) fn span(text: &str) -> Result<Span, ParseError> {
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
pub(crate) enum CsvTarget {
    /// standard output, given as `-`
    Stdout,
    /// this file
    File(PathBuf),
}

/// A CSV path, `-` meaning standard output.
pub(crate) fn csv_target(text: &str) -> Result<CsvTarget, std::convert::Infallible> {
    Ok(match text {
        "-" => CsvTarget::Stdout,
        path => CsvTarget::File(PathBuf::from(path)),
    })
}

/// A `.png` or `.svg` path.
pub(crate) fn plot_target(text: &str) -> Result<PlotTarget, ParseError> {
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
        let f = material_family("wlc-gent:b=-5,jm=20..200").unwrap();
        assert_eq!((f.parameter.as_str(), f.range), ("jm", Span(20.0, 200.0)));
        assert_eq!(f.at(65.0).unwrap(), Material::wlc_gent(-5.0, 65.0).unwrap());
        assert!(matches!(material_family("gent:jm=-1..2"), Err(ParseError::Material(_))));
        assert!(matches!(material_family("gent:jm=20"), Err(ParseError::Span { .. })));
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
