//! How numbers are written in messages and reports, below every layer: Rust's shortest decimal
//! that reads back to the same f64 where that is short (1e-4 <= |v| < 1e16, and 0), the same
//! digits in exponent form outside that range (`1e300`, `2.5e-9`), never hundreds of digits. A
//! precision (`{:.4}`) is kept: `{:.4}` inside the range, `{:.4e}` outside.

use std::fmt;

/// `v` written as the module doc says: `format!("{}", Num(v))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        let plain = a == 0.0 || !a.is_finite() || (1e-4..1e16).contains(&a);
        match (plain, f.precision()) {
            (true, None) => write!(f, "{}", self.0),
            (true, Some(p)) => write!(f, "{:.p$}", self.0),
            (false, None) => write!(f, "{:e}", self.0),
            (false, Some(p)) => write!(f, "{:.p$e}", self.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_and_small_magnitudes_in_exponent_form() {
        let shown = |v: f64| Num(v).to_string();
        assert_eq!(shown(1e300), "1e300");
        assert_eq!(shown(-2.5e-9), "-2.5e-9");
        assert_eq!(shown(1e-9), "1e-9");
        assert_eq!(shown(20.5), "20.5");
        assert_eq!(shown(0.816496580927726), "0.816496580927726");
        assert_eq!(shown(1e15), "1000000000000000");
        assert_eq!(shown(1e16), "1e16");
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(f64::INFINITY), "inf");
        assert_eq!(shown(1e-4), "0.0001");
        assert_eq!(format!("{:.4}", Num(12.345678)), "12.3457");
        assert_eq!(format!("{:.4}", Num(1.5e200)), "1.5000e200");
    }
}
