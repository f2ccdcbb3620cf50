//! The voltage protocol E(t): piecewise linear through (t, E) points, held after the last point
//! (and before the first).

use crate::model::ModelError;

/// A piecewise-linear field history.
#[derive(Clone, Debug, PartialEq)]
pub struct Voltage {
    points: Vec<(f64, f64)>,
}

impl Voltage {
    /// Points with strictly increasing, finite times and finite E >= 0.
    pub fn new(points: Vec<(f64, f64)>) -> Result<Self, ModelError> {
        if points.is_empty() {
            return Err(ModelError::InvalidParameter {
                name: "voltage.points",
                value: 0.0,
                allowed: "at least one (t, E) point",
            });
        }
        for (k, &(t, e)) in points.iter().enumerate() {
            if !t.is_finite() || (k > 0 && t <= points[k - 1].0) {
                return Err(ModelError::InvalidParameter {
                    name: "voltage.points (time)",
                    value: t,
                    allowed: "times must be finite and strictly increasing",
                });
            }
            if !(e.is_finite() && e >= 0.0) {
                return Err(ModelError::InvalidParameter {
                    name: "voltage.points (E)",
                    value: e,
                    allowed: "E must be finite and >= 0",
                });
            }
        }
        Ok(Self { points })
    }

    /// A constant field.
    pub fn constant(e: f64) -> Result<Self, ModelError> {
        Self::new(vec![(0.0, e)])
    }

    /// E(t).
    pub fn at(&self, t: f64) -> f64 {
        let p = &self.points;
        let k = p.partition_point(|&(tk, _)| tk <= t);
        if k == 0 {
            return p[0].1;
        }
        if k == p.len() {
            return p[k - 1].1;
        }
        let ((t0, e0), (t1, e1)) = (p[k - 1], p[k]);
        e0 + (e1 - e0) * (t - t0) / (t1 - t0)
    }

    /// The steepest |dE/dt| over the segments that meet the open interval (t0, t1); 0 where E
    /// is held. A step from t0 of at most `de / max_rate(t0, t0 + trial)` (and at most the
    /// trial) changes E by at most `de`.
    pub fn max_rate(&self, t0: f64, t1: f64) -> f64 {
        self.points
            .windows(2)
            .filter(|w| w[0].0 < t1 && w[1].0 > t0)
            .map(|w| ((w[1].1 - w[0].1) / (w[1].0 - w[0].0)).abs())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piecewise_linear_and_held() {
        let v = Voltage::new(vec![(1.0, 0.5), (3.0, 1.5), (4.0, 1.0)]).unwrap();
        assert_eq!(v.at(0.0), 0.5);
        assert_eq!(v.at(2.0), 1.0);
        assert_eq!(v.at(3.5), 1.25);
        assert_eq!(v.at(9.0), 1.0);
        assert!(Voltage::new(vec![(1.0, 0.5), (1.0, 0.6)]).is_err());
        assert!(Voltage::new(vec![(0.0, -0.1)]).is_err());
    }

    #[test]
    fn max_rate_is_the_steepest_segment_met() {
        let v = Voltage::new(vec![(1.0, 0.5), (3.0, 1.5), (4.0, 0.5)]).unwrap();
        assert_eq!(v.max_rate(0.0, 0.5), 0.0);
        assert_eq!(v.max_rate(0.0, 2.0), 0.5);
        assert_eq!(v.max_rate(2.5, 3.0), 0.5);
        assert_eq!(v.max_rate(2.5, 3.5), 1.0);
        assert_eq!(v.max_rate(3.0, 3.5), 1.0);
        assert_eq!(v.max_rate(0.0, 10.0), 1.0);
        assert_eq!(v.max_rate(4.0, 9.0), 0.0);
        assert_eq!(Voltage::constant(0.7).unwrap().max_rate(0.0, 1e9), 0.0);
    }
}
