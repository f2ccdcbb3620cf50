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
//! for `ec-normalised`). Numbers are written in Rust's shortest round-trip form.

use std::io::{self, Write};

use super::figures::Figure;

/// The header line.
pub const HEADER: &str = "curve,param,lambda,e";

/// Quote a field if it holds a comma, a quote or a line break (RFC 4180).
pub fn field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Write `figure` as CSV; returns the number of data rows written.
pub fn write_figure<W: Write>(figure: &Figure, mut out: W) -> io::Result<usize> {
    writeln!(out, "{HEADER}")?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::figures::{Curve, CurveKind, Marker, MarkerKind};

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
        };
        let mut buf = Vec::new();
        assert_eq!(write_figure(&fig, &mut buf).unwrap(), 3);
        assert_eq!(
            String::from_utf8(buf).unwrap(),
            "curve,param,lambda,e\ne0,\"wlc-gent:b=-5,jm=65\",1,0\ne0,\"wlc-gent:b=-5,jm=65\",1.5,0.25\nhessian,s=1,2,0.5\n"
        );
    }
}
