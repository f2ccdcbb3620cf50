//! Every number `thinning precursor`, `landscape`, `map`, `threshold`, `table` and `curve` print in
//! JSON or CSV, against the model of docs/model.md evaluated here ([`model`]): the homogeneous
//! state, phi'', a_i and E_c solved in the test, the neutral and fastest modes as the zero and the
//! maximum of the test's own sigma(k) (5.2), the landscape's psi (3.1) at each row, each map point
//! against (4.1) or the branch (4.2) solved here, and the figures' rows against their formulas.
//!
//! Tolerances: 1e-12 relative where both sides evaluate the same closed form (rounding only);
//! 1e-10 where a side solves a root (the library's Brent to 1e-14 in its variable, the test's
//! bisection to the last bit, the difference amplified by the slope of what is evaluated there);
//! the fastest wavenumber to four times the resolution of golden section at a flat maximum
//! (`precursor::fastest`), about sqrt(eps) relative.

mod figures;
pub mod model;
mod precursor;
mod thresholds;

use serde_json::Value;

use crate::common::{ok, scratch};

/// `got` equals `want` to `rel` relative.
pub fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs().max(1e-300),
        "{what}: {got} against {want} (relative {:e})",
        (got - want).abs() / want.abs()
    );
}

/// The number at `key` of a JSON object.
pub fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

/// Run `thinning ARGS --out FILE.csv` in a scratch directory `name`: the header and the rows,
/// split at commas (no quoted fields in these tests).
pub fn csv(name: &str, args: &[&str]) -> (String, Vec<Vec<String>>) {
    let path = scratch(name).join("out.csv");
    let mut all = args.to_vec();
    all.extend(["--out", path.to_str().unwrap()]);
    ok(&all);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    (
        header,
        lines.map(|l| l.split(',').map(String::from).collect()).collect(),
    )
}

/// A CSV field as a number.
pub fn f(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}
