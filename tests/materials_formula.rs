//! Every material's W, W', W'' and W''' against its closed form of docs/model.md section 2, typed
//! out apart from src/ ([`crate::typed::material`], where the forms' provenance is), at a dozen
//! invariants from near I = 3 to near the lock (or the 8-chain lock I = 3n of Arruda-Boyce),
//! through the spec strings the command line and the fit parse.

use thinning::model::material::MATERIALS;
use thinning::model::{Material, ModelError};

use crate::typed::material::Mat;

/// Relative tolerance of a library value against its typed form.
const RTOL: f64 = 1e-13;
/// Ulps of the terms a direct evaluation of the form cancels, allowed on top of [`RTOL`]: where
/// a form subtracts terms of size `cancelled` (1 - x/Jm near the reference state, the two
/// logarithms of WLC-Gent, I^k - 3^k of Arruda-Boyce), their rounding alone is
/// ~eps `cancelled`, however the value is computed.
const ULPS: f64 = 8.0;

/// The materials checked, as the command line spells them: every family of the table, the
/// paper's parameters (Arruda-Boyce N = 2 and 7 of Fig. 4, WLC-Gent B = -5, Jm = 65 of Fig. 5),
/// a Gent with a far and one with a near lock, a WLC-Gent with B > 0 and one with -1 < B < -1/2,
/// whose lock is the first logarithm's (A + Bx = 0 at x = -(1+B) Jm/B = Jm/3 < Jm).
const SPECS: [&str; 8] = [
    "neo-hookean",
    "arruda-boyce:n=2",
    "arruda-boyce:n=7",
    "gent:jm=97.2",
    "wlc-gent:b=-5,jm=65",
    "wlc-gent:b=2.5,jm=40",
    "wlc-gent:b=-0.75,jm=30",
    "gent:jm=2.3",
];

/// The span of I - 3 checked: up to the lock of the typed forms ([`Mat::lock`]), the 8-chain lock
/// x = 3n - 3 of Arruda-Boyce (the series goes on past it), up to x = 100 for neo-Hookean.
fn span(material: &Material) -> f64 {
    match Mat::from(material) {
        Mat::ArrudaBoyce { n } => 3.0 * n - 3.0,
        form => form.lock().unwrap_or(100.0),
    }
}

/// Twelve fractions of the span, from near the reference state to near the lock.
const FRACTIONS: [f64; 12] = [1e-4, 1e-3, 0.01, 0.05, 0.15, 0.3, 0.45, 0.6, 0.75, 0.9, 0.97, 0.999];

fn materials() -> Vec<Material> {
    SPECS.iter().map(|s| s.parse().unwrap()).collect()
}

#[test]
fn every_family_of_the_table_is_checked() {
    for info in MATERIALS {
        assert!(
            materials().iter().any(|m| m.info().name == info.name),
            "{} has no typed form",
            info.name
        );
    }
}

/// The typed forms' own normalisation, mu = 2 W'(3) = 1, and W(3) = 0: a check of their
/// transcription (and of the docs' c0 against its series) before they judge the library.
#[test]
fn the_typed_forms_have_unit_shear_modulus() {
    for m in materials() {
        let [w, w1, ..] = Mat::from(&m).forms(3.0);
        assert_eq!(w.value, 0.0, "{m}");
        assert!(
            (2.0 * w1.value - 1.0).abs() <= 4.0 * f64::EPSILON,
            "{m}: 2 W'(3) = {}",
            2.0 * w1.value
        );
    }
}

/// W, W', W'' and W''' of every material at twelve invariants against the typed forms, to 1e-13
/// relative plus eight ulps of the terms the form cancels.
#[test]
fn energies_and_derivatives_match_the_typed_forms() {
    let names = ["W", "W'", "W''", "W'''"];
    for m in materials() {
        for f in FRACTIONS {
            let i = 3.0 + f * span(&m);
            let got = m.derivatives(i).unwrap();
            for (k, want) in Mat::from(&m).forms(i).into_iter().enumerate() {
                let tolerance = RTOL * want.value.abs() + ULPS * f64::EPSILON * want.cancelled;
                let error = (got[k] - want.value).abs();
                assert!(
                    error <= tolerance,
                    "{m}: {} at I = {i}: {} against the typed {} (error {error:e}, tolerance {tolerance:e})",
                    names[k],
                    got[k],
                    want.value
                );
            }
        }
    }
}

/// A locking material refuses I - 3 at its lock, as a typed error naming the material, and
/// reports the lock of the typed forms.
#[test]
fn the_lock_is_where_the_typed_forms_end() {
    for m in materials().into_iter().filter(|m| m.lock_excess().is_some()) {
        let lock = span(&m);
        assert!(
            (m.lock_excess().unwrap() - lock).abs() <= 4.0 * f64::EPSILON * lock,
            "{m}: lock {:?} against {lock}",
            m.lock_excess()
        );
        match m.derivatives(3.0 + lock) {
            Err(ModelError::OutsideDomain { material, .. }) => assert_eq!(material, m.to_string()),
            other => panic!("{m} at its lock: {other:?}"),
        }
    }
}
