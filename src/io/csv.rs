//! CSV output of a [`Figure`] in long format, one sample or marker per row:
//!
//! ```text
//! curve,param,lambda,e
//! e0,s=0.5,1.4142,0
//! ...
//! crossing,s=0.5,2.41,1.02
//! hessian,s=0.5,1.93,0.97
//! ```
//!
//! `curve` is `ec-normalised`, `e0` or `ec` for curve samples and `crossing` or `hessian` for
//! markers; `param` names the sibling (material spec, dead load `s=`, or `lambda1=`); `lambda` is
//! the loading stretch (lambda2 for fixed-lambda1); `e` the dimensionless field (E_c / sqrt(2/3)
//! for `ec-normalised`). A figure in physical units ([`FigureUnits`]) names its columns by their
//! units instead: `voltage_kv` for `e`, and `dead_load_kpa` for `param` where each branch is a dead
//! load (`curve,dead_load_kpa,lambda,voltage_kv`). Numbers are written in Rust's shortest
//! round-trip form.
//!
//! The linear theory's figures ([`crate::paper::theory`]) have a table each: the dispersion
//! relation `k,sigma`, the landscape `e,lambda3,grad,psi`, the threshold map
//! `lambda1,lambda2,e_c,direction` and the failure map
//! `dead_load,PARAMETER,e_failure,mechanism,e_c,e_hessian`; a map in physical units writes its fields
//! in kV and its dead loads in kPa, the columns named so (`v_c_kv`, `dead_load_kpa`, `v_failure_kv`,
//! `v_hessian_kv`). Fields are quoted by [`field`] and split back by [`records`].

use std::io::{self, Write};

use crate::paper::figures::{Figure, FigureUnits};
use crate::paper::theory::{direction_name, FailureMap, Landscape, ThresholdMap};
use crate::paper::units::{field_in, load_in};

/// The header line of a dimensionless figure.
pub const HEADER: &str = "curve,param,lambda,e";

/// Quote a field if it holds a comma, a quote or a line break (RFC 4180).
pub fn field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// A CSV text that is not one: a quoted field left open. Its message leaves the line to the
/// caller, who names the file with it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("a quoted field is not closed")]
pub struct UnclosedQuote {
    /// the line (from 1) the field starts on
    pub line: usize,
}

/// The records of a CSV text, each a list of its fields unquoted: the inverse of [`field`]
/// (RFC 4180: a field in double quotes may hold commas, line breaks and doubled quotes). A final
/// line break ends the last record; `\r\n` ends a record as `\n` does; blank lines are skipped.
pub fn records(text: &str) -> Result<Vec<Vec<String>>, UnclosedQuote> {
    let mut records = Vec::new();
    let mut record = Vec::new();
    let mut current = String::new();
    let (mut line, mut opened_on) = (1, None);
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (opened_on.is_some(), c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                current.push('"');
            }
            (true, '"') => opened_on = None,
            (true, c) => {
                line += usize::from(c == '\n');
                current.push(c);
            }
            (false, '"') if current.is_empty() => opened_on = Some(line),
            (false, ',') => record.push(std::mem::take(&mut current)),
            (false, '\r') if chars.peek() == Some(&'\n') => {}
            (false, '\n') => {
                line += 1;
                record.push(std::mem::take(&mut current));
                if record.len() > 1 || !record[0].is_empty() {
                    records.push(std::mem::take(&mut record));
                }
                record.clear();
            }
            (false, c) => current.push(c),
        }
    }
    if let Some(line) = opened_on {
        return Err(UnclosedQuote { line });
    }
    if !current.is_empty() || !record.is_empty() {
        record.push(current);
        records.push(record);
    }
    Ok(records)
}

/// Write `figure` as CSV; returns the number of data rows written.
pub fn write_figure<W: Write>(figure: &Figure, mut out: W) -> io::Result<usize> {
    match figure.units {
        None => writeln!(out, "{HEADER}")?,
        Some(FigureUnits { param, value, .. }) => writeln!(out, "curve,{param},lambda,{value}")?,
    }
    let mut rows = 0;
    for c in &figure.curves {
        let param = field(&c.param);
        for (lambda, e) in &c.points {
            writeln!(out, "{},{param},{lambda},{e}", c.kind.name())?;
            rows += 1;
        }
    }
    for m in &figure.markers {
        writeln!(out, "{},{},{},{}", m.kind.name(), field(&m.param), m.lambda, m.e)?;
        rows += 1;
    }
    out.flush()?;
    Ok(rows)
}

/// The dispersion relation as CSV `k,sigma`; the number of rows.
pub fn write_dispersion<W: Write>(points: &[(f64, f64)], mut out: W) -> io::Result<usize> {
    writeln!(out, "k,sigma")?;
    for (k, s) in points {
        writeln!(out, "{k},{s}")?;
    }
    out.flush()?;
    Ok(points.len())
}

/// A [`Landscape`] as CSV `e,lambda3,grad,psi`, one row per field and sample; the number of rows.
pub fn write_landscape<W: Write>(landscape: &Landscape, mut out: W) -> io::Result<usize> {
    writeln!(out, "e,lambda3,grad,psi")?;
    let mut rows = 0;
    for p in &landscape.panels {
        for (j, g) in landscape.grad.iter().enumerate() {
            for (i, x) in landscape.lambda3.iter().enumerate() {
                writeln!(out, "{},{x},{g},{}", p.e, p.psi[j * landscape.lambda3.len() + i])?;
                rows += 1;
            }
        }
    }
    out.flush()?;
    Ok(rows)
}

/// A [`ThresholdMap`] as CSV `lambda1,lambda2,e_c,direction` (`v_c_kv` for `e_c` in physical
/// units); the number of rows.
pub fn write_threshold_map<W: Write>(map: &ThresholdMap, mut out: W) -> io::Result<usize> {
    let threshold = if map.units.is_some() { "v_c_kv" } else { "e_c" };
    writeln!(out, "lambda1,lambda2,{threshold},direction")?;
    for p in &map.points {
        writeln!(
            out,
            "{},{},{},{}",
            p.lambda1,
            p.lambda2,
            field_in(map.units, p.e_c),
            direction_name(p.direction)
        )?;
    }
    out.flush()?;
    Ok(map.points.len())
}

/// A [`FailureMap`] as CSV `dead_load,PARAMETER,e_failure,mechanism,e_c,e_hessian` (empty cells where there is
/// no onset or no Hessian peak; in physical units `dead_load_kpa,PARAMETER,v_failure_kv,mechanism,v_c_kv,v_hessian_kv`);
/// the number of rows.
pub fn write_failure_map<W: Write>(map: &FailureMap, mut out: W) -> io::Result<usize> {
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| field_in(map.units, v).to_string());
    let [load, failure, threshold, hessian] = if map.units.is_some() {
        ["dead_load_kpa", "v_failure_kv", "v_c_kv", "v_hessian_kv"]
    } else {
        ["dead_load", "e_failure", "e_c", "e_hessian"]
    };
    writeln!(
        out,
        "{load},{},{failure},mechanism,{threshold},{hessian}",
        map.parameter
    )?;
    for p in &map.points {
        let mechanism = p.onset.map_or("", |o| o.mechanism.name());
        writeln!(
            out,
            "{},{},{},{mechanism},{},{}",
            load_in(map.units, p.dead_load),
            p.parameter,
            opt(p.e_failure()),
            opt(p.onset.map(|o| o.e_c)),
            opt(p.onset.and_then(|o| o.e_hessian))
        )?;
    }
    out.flush()?;
    Ok(map.points.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::figures::{Curve, CurveKind, Marker, MarkerKind};

    #[test]
    fn records_undo_field() {
        let texts = ["plain", "a,b", "say \"hi\"", "two\nlines", "", "[1.25, 1.0]"];
        let line: Vec<String> = texts.iter().map(|t| field(t)).collect();
        let csv = format!("index,value\r\n{}\n\n7,\n", line.join(","));
        let parsed = records(&csv).unwrap();
        assert_eq!(parsed.len(), 3);
        assert_eq!(parsed[0], ["index", "value"]);
        assert_eq!(parsed[1], texts);
        assert_eq!(parsed[2], ["7", ""]);
        // without a final line break
        assert_eq!(records("a,\"b,c\"").unwrap(), [["a", "b,c"]]);
        assert_eq!(records("x\n\"open,\nstill").unwrap_err(), UnclosedQuote { line: 2 });
    }

    #[test]
    fn long_format_with_quoted_params() {
        let fig = Figure {
            title: String::new(),
            x_name: "lambda",
            x_label: "",
            y_label: "",
            x_range: (0.0, 1.0),
            y_range: (0.0, 1.0),
            curves: vec![Curve {
                kind: CurveKind::E0,
                param: "wlc-gent:b=-5,jm=65".to_string(),
                legend: String::new(),
                points: vec![(1.0, 0.0), (1.5, 0.25)],
            }],
            markers: vec![Marker {
                kind: MarkerKind::Hessian,
                param: "s=1".to_string(),
                lambda: 2.0,
                e: 0.5,
            }],
            units: None,
        };
        let mut buf = Vec::new();
        assert_eq!(write_figure(&fig, &mut buf).unwrap(), 3);
        assert_eq!(
            String::from_utf8(buf).unwrap(),
            "curve,param,lambda,e\ne0,\"wlc-gent:b=-5,jm=65\",1,0\ne0,\"wlc-gent:b=-5,jm=65\",1.5,0.25\nhessian,s=1,2,0.5\n"
        );
    }
}
