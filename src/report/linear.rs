//! The linear theory's reports of one film, as `thinning threshold --json` and `thinning precursor
//! --json` print them (and the Python module returns them): its onset of catastrophic thinning
//! (MODEL 4), with the threshold voltages in kV when a [`VoltageScale`] is given, and the precursor
//! of one homogeneous state (docs/model.md 5.2) with the film's long-wave onset.

use serde::Serialize;
use thiserror::Error;

use crate::io::units::{UnitError, VoltageScale};
use crate::model::long_wave::long_wave_onset;
use crate::model::{
    constrained_onset, Branch, Closure, ConstrainedOnset, Film, Material, ModelError, Precursor, UnconstrainedOnset,
};

/// The bulk modulus over mu of a constrained film whose bulk modulus is not given, where one is
/// needed (the precursor, the landscape): the paper's figures'.
pub const DEFAULT_KAPPA: f64 = 1000.0;

/// Why a report could not be made.
#[derive(Debug, Error)]
pub enum LinearError {
    /// The model refused the film or the field (or found no root for them).
    #[error(transparent)]
    Model(ModelError),
    /// The model refused the regularisation of the long-wave onset (or found no root for it).
    #[error(transparent)]
    LongWave(ModelError),
    /// A threshold voltage that cannot be written in kV.
    #[error(transparent)]
    Unit(#[from] UnitError),
}

/// The threshold of a constrained film.
#[derive(Clone, Debug, Serialize)]
pub struct ConstrainedThreshold {
    /// `constrained`
    pub film: &'static str,
    /// the material's spec
    pub material: String,
    /// the bulk modulus over mu (`None`: incompressible)
    pub kappa: Option<f64>,
    /// the onset
    #[serde(flatten)]
    pub onset: ConstrainedOnset,
    /// the onset's voltage in kV, with a voltage scale
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v_c_kv: Option<f64>,
}

/// The threshold of a constrained `material` film pre-stretched by (`l1`, `l2`), incompressible
/// without `kappa`.
pub fn constrained_threshold(
    material: &Material,
    (l1, l2): (f64, f64),
    kappa: Option<f64>,
    scale: Option<VoltageScale>,
) -> Result<ConstrainedThreshold, LinearError> {
    let onset = constrained_onset(material, l1, l2, kappa).map_err(LinearError::Model)?;
    Ok(ConstrainedThreshold {
        film: "constrained",
        material: material.to_string(),
        kappa,
        onset,
        v_c_kv: scale.map(|s| s.kilovolts("V_c", onset.e_c)).transpose()?,
    })
}

/// The threshold of an unconstrained film.
#[derive(Clone, Debug, Serialize)]
pub struct UnconstrainedThreshold {
    /// `unconstrained`
    pub film: &'static str,
    /// the material's spec
    pub material: String,
    /// the closure's name: `equibiaxial` or `fixed-lambda1`
    pub closure: &'static str,
    /// the equibiaxial closure's dead load
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dead_load: Option<f64>,
    /// the fixed-lambda1 closure's traction
    #[serde(skip_serializing_if = "Option::is_none")]
    pub traction: Option<f64>,
    /// the onset
    #[serde(flatten)]
    pub onset: UnconstrainedOnset,
    /// the onset's voltage in kV, with a voltage scale
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v_c_kv: Option<f64>,
    /// the Hessian peak's voltage in kV, with a voltage scale and a peak
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v_hessian_kv: Option<f64>,
}

/// The threshold of an unconstrained `material` film under `closure`.
pub fn unconstrained_threshold(
    material: Material,
    closure: Closure,
    scale: Option<VoltageScale>,
) -> Result<UnconstrainedThreshold, LinearError> {
    let onset = Branch::new(material, closure)
        .and_then(|b| b.onset())
        .map_err(LinearError::Model)?;
    let (closure_name, dead_load, traction) = match closure {
        Closure::Equibiaxial { dead_load } => ("equibiaxial", Some(dead_load), None),
        Closure::FixedLambda1 { traction, .. } => ("fixed-lambda1", None, Some(traction)),
    };
    Ok(UnconstrainedThreshold {
        film: "unconstrained",
        material: material.to_string(),
        closure: closure_name,
        dead_load,
        traction,
        onset,
        v_c_kv: scale.map(|s| s.kilovolts("V_c", onset.e_c)).transpose()?,
        v_hessian_kv: scale
            .zip(onset.e_hessian)
            .map(|(s, e)| s.kilovolts("V_hessian", e))
            .transpose()?,
    })
}

/// The precursor of one homogeneous state of a film.
#[derive(Clone, Debug, Serialize)]
pub struct PrecursorReport {
    /// `constrained` or `unconstrained`
    pub film: &'static str,
    /// the material's spec
    pub material: String,
    /// a constrained film's bulk modulus over mu
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kappa: Option<f64>,
    /// the regularisation of (3.1)
    pub beta: f64,
    /// the lowest field at which a mode with k h <= 1 grows, for this film and beta
    pub long_wave_onset: Option<f64>,
    /// the linear theory at the field
    #[serde(flatten)]
    pub precursor: Precursor,
}

/// The precursor of `film` at the field `e` with the regularisation `beta` (0 without), and the
/// film's long-wave onset for that beta.
pub fn precursor_report(film: &Film, e: f64, beta: Option<f64>) -> Result<PrecursorReport, LinearError> {
    let precursor = Precursor::new(film, e, beta).map_err(LinearError::Model)?;
    let beta = beta.unwrap_or(0.0);
    let long_wave_onset = long_wave_onset(film, beta).map_err(LinearError::LongWave)?;
    let (kind, material, kappa) = match film {
        Film::Constrained { material, kappa, .. } => ("constrained", material.to_string(), Some(*kappa)),
        Film::Unconstrained { material, .. } => ("unconstrained", material.to_string(), None),
    };
    Ok(PrecursorReport {
        film: kind,
        material,
        kappa,
        beta,
        long_wave_onset,
        precursor,
    })
}
