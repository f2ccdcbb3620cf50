//! A run's results in the physical units its scene was written in ([`Units`]): voltages in kV,
//! the nominal field in MV/m, times in s.

use serde::{Deserialize, Serialize};

use crate::io::units::Units;

use super::Summary;

/// The summary's fields and thresholds in physical units; each null where the dimensionless
/// value is, and every time null without a relaxation time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Physical {
    /// V_c = E_c h sqrt(mu/(eps_r eps_0)), kV
    pub v_c_kv: Option<f64>,
    /// the nominal field V_c/h, MV/m
    pub e_c_mv_per_m: Option<f64>,
    /// the voltage at the onset, kV
    pub v_onset_kv: Option<f64>,
    /// the time of the onset, s
    pub t_onset_s: Option<f64>,
    /// the voltage at the failure, kV
    pub v_failure_kv: Option<f64>,
    /// the time of the failure, s
    pub t_failure_s: Option<f64>,
    /// the voltage at the end, kV
    pub v_final_kv: Option<f64>,
    /// the time at the end, s
    pub t_final_s: Option<f64>,
}

impl Summary {
    /// The summary with its `physical` results, in its `units` (none without them).
    pub fn with_physical(mut self) -> Self {
        self.physical = self.units.map(|u| Physical::of(&u, &self));
        self
    }
}

impl Physical {
    /// The fields' names, in order, as serialised (the summary's keys, the columns of a table).
    pub const KEYS: [&'static str; 8] = [
        "v_c_kv",
        "e_c_mv_per_m",
        "v_onset_kv",
        "t_onset_s",
        "v_failure_kv",
        "t_failure_s",
        "v_final_kv",
        "t_final_s",
    ];

    /// The fields' values in the order of [`Physical::KEYS`].
    pub fn values(&self) -> [Option<f64>; 8] {
        [
            self.v_c_kv,
            self.e_c_mv_per_m,
            self.v_onset_kv,
            self.t_onset_s,
            self.v_failure_kv,
            self.t_failure_s,
            self.v_final_kv,
            self.t_final_s,
        ]
    }

    /// `summary`'s values in `units`.
    pub fn of(units: &Units, summary: &Summary) -> Self {
        let kv = |e: Option<f64>| e.map(|e| units.kilovolts(e));
        let s = |t: Option<f64>| t.and_then(|t| units.seconds(t));
        Physical {
            v_c_kv: kv(summary.e_c),
            e_c_mv_per_m: summary.e_c.map(|e| units.megavolts_per_metre(e)),
            v_onset_kv: kv(summary.e_onset),
            t_onset_s: s(summary.t_onset),
            v_failure_kv: kv(summary.failure.e_failure),
            t_failure_s: s(summary.failure.t_failure),
            v_final_kv: kv(Some(summary.e_final)),
            t_final_s: s(Some(summary.t_final)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_keys_are_the_serialised_names_of_the_values_in_order() {
        let values = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
        let physical = Physical {
            v_c_kv: Some(values[0]),
            e_c_mv_per_m: Some(values[1]),
            v_onset_kv: Some(values[2]),
            t_onset_s: Some(values[3]),
            v_failure_kv: Some(values[4]),
            t_failure_s: Some(values[5]),
            v_final_kv: Some(values[6]),
            t_final_s: Some(values[7]),
        };
        let json = serde_json::to_value(physical).unwrap();
        let object = json.as_object().unwrap();
        assert_eq!(object.keys().count(), Physical::KEYS.len());
        for ((key, value), expected) in Physical::KEYS.iter().zip(physical.values()).zip(values) {
            assert_eq!(object[*key].as_f64(), Some(expected), "{key}");
            assert_eq!(value, Some(expected), "{key}");
        }
    }
}
