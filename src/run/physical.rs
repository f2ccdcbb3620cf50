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

impl Physical {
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
