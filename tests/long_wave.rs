//! The model's long-wave range (k h <= 1): `thinning precursor`'s `long_wave_onset` against
//! closed forms and roots solved here, for free, regularised, pre-stretched and constrained films.

use std::f64::consts::TAU;

use thinning::model::long_wave::long_wave_onset;
use thinning::model::stability::Linearisation;
use thinning::model::{Closure, Film, Material, ModelError};

use crate::common::closed_form::bisect;
use crate::common::{json, ok};

/// The free neo-Hookean equibiaxial film without dead load, in u = lambda3^3 at its homogeneous
/// state: E^2 = lambda3 - lambda3^4 (d phi / d lambda3 = 0 of (3.4)), phi'' = 4 - 1/u through the
/// closure and a = (2 - 3 E^2 / lambda3) / 48 = (3 u - 1) / 48 of (3.5); the fold phi'' = 0 is at
/// u = 1/4. The field of the state u.
fn free_field(u: f64) -> f64 {
    (u.cbrt() * (1.0 - u)).sqrt()
}

fn free_phi2(u: f64) -> f64 {
    4.0 - 1.0 / u
}

fn free_a(u: f64) -> f64 {
    (3.0 * u - 1.0) / 48.0
}

fn precursor_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["precursor"];
    all.extend(args);
    all.push("--json");
    json(&all)
}

const FREE: [&str; 4] = ["--film", "unconstrained", "--closure", "equibiaxial"];

/// With beta = 0 the fastest long mode is k h = 1: the onset is phi'' + 2 a = 0, i.e.
/// 3 u^2 + 95 u - 24 = 0, E = 0.687364, a hair below the fold E_h = sqrt(3)/2 2^(-1/3);
/// the state at the reported field, solved here from E^2 = lambda3 - lambda3^4 on the stable side
/// of the fold, has phi'' + 2 a = 0, and so does the model's own homogeneous state of that field.
#[test]
fn the_free_neo_hookean_film_has_a_long_mode_growing_only_just_below_its_fold() {
    let v = precursor_json(&[&FREE[..], &["--e", "0.6"]].concat());
    let onset = v["long_wave_onset"].as_f64().unwrap();
    assert!((onset - 0.687364).abs() < 1e-6, "{onset}");
    let u = (-95.0 + 9313f64.sqrt()) / 6.0;
    assert!((onset - free_field(u)).abs() < 1e-9, "{onset} vs {}", free_field(u));
    let fold = 0.25f64.cbrt();
    let lambda3 = bisect(|x| x - x.powi(4) - onset * onset, fold, 1.0);
    let u = lambda3.powi(3);
    let rate = free_phi2(u) + 2.0 * free_a(u);
    assert!(rate.abs() < 1e-8, "phi'' + 2a = {rate} at lambda3 = {lambda3}");
    let e_h = 3f64.sqrt() / 2.0 * 2f64.powf(-1.0 / 3.0);
    assert!(onset < e_h && e_h - onset < 2e-6, "E_h {e_h}, onset {onset}");
    let th = json(&["threshold", FREE[0], FREE[1], FREE[2], FREE[3], "--json"]);
    assert!(th["e_hessian"].as_f64().unwrap() > onset, "{th}");
    let film = Film::unconstrained(Material::NeoHookean, Closure::Equibiaxial { dead_load: 0.0 }).unwrap();
    let lin = Linearisation::of_state(&film, onset, lambda3).unwrap();
    assert!(lin.long_wave_growth(0.0).abs() < 1e-8, "{lin:?}");
    let text = ok(&[&["precursor"], &FREE[..], &["--e", "0.6"]].concat());
    assert!(text.contains("a mode in it first grows at E = 0.687364"), "{text}");
}

/// With beta = 0.01 the fastest long mode is the vertex q = k^2 = -a/(2 beta) inside (0, 1]:
/// the onset is phi'' = a^2 / (2 beta), solved here in u; it lies above beta = 0's and below the
/// fold.
#[test]
fn a_regularised_free_film_enters_the_range_where_its_fastest_mode_grows() {
    let beta = 0.01;
    let v = precursor_json(&[&FREE[..], &["--e", "0.6", "--beta", "0.01"]].concat());
    let onset = v["long_wave_onset"].as_f64().unwrap();
    let u = bisect(|u| free_phi2(u) - free_a(u).powi(2) / (2.0 * beta), 0.25, 1.0 / 3.0);
    let vertex = -free_a(u) / (2.0 * beta);
    assert!(vertex > 0.0 && vertex < 1.0, "q_f = {vertex}");
    assert!((onset - free_field(u)).abs() < 1e-9, "{onset} vs {}", free_field(u));
    let unregularised = precursor_json(&[&FREE[..], &["--e", "0.6"]].concat())["long_wave_onset"]
        .as_f64()
        .unwrap();
    assert!(
        unregularised < onset && onset < free_field(0.25),
        "{unregularised} {onset}"
    );
}

/// A free neo-Hookean film pre-stretched to lambda1 = 2: at its homogeneous state
/// lambda3^4 = 1/4 - E^2 and phi'' = 4, and the film spreads along X2 until lambda2 = 1/(2 lambda3)
/// passes lambda1 and a1 = (2 - 3 E^2 lambda2^2)/48 is the coefficient that is negative: stripes
/// across X1, and the onset phi'' + 2 a1 = 0 is sqrt(1/4 - E^2) = 3 E^2 / 392, just below the
/// branch's bound E0 -> 1/2.
#[test]
fn a_pre_stretched_free_film_grows_long_stripes_just_below_its_bound() {
    let args = [
        "--film",
        "unconstrained",
        "--closure",
        "fixed-lambda1",
        "--lambda1",
        "2",
    ];
    let v = precursor_json(&[&args[..], &["--e", "0.45"]].concat());
    let onset = v["long_wave_onset"].as_f64().unwrap();
    let want = bisect(|e| (0.25 - e * e).sqrt() - 3.0 * e * e / 392.0, 0.4, 0.5);
    assert!((onset - want).abs() < 1e-9, "{onset} vs {want}");
    assert_eq!(v["direction"], "x2", "at E = 0.45 lambda2 < lambda1: {v}");
    let e = format!("{onset}");
    let at = precursor_json(&[&args[..], &["--e", &e]].concat());
    assert_eq!(
        (&at["direction"], &at["shape"]),
        (&"x1".into(), &"cosine".into()),
        "{at}"
    );
    let lambda2 = 1.0 / (2.0 * at["lambda3"].as_f64().unwrap());
    let a1 = (2.0 - 3.0 * onset * onset * lambda2 * lambda2) / 48.0;
    assert!((at["a1"].as_f64().unwrap() - a1).abs() < 1e-9, "{at} vs a1 = {a1}");
    assert!((4.0 + 2.0 * a1).abs() < 1e-6, "phi'' + 2 a1 = {}", 4.0 + 2.0 * a1);
}

/// The constrained neo-Hookean film (1, 1), kappa = 1000, from (3.2)-(3.3) with j = 1, J = x:
/// d phi / dx, phi'' and a at the homogeneous state, written out here.
struct Creasing {
    kappa: f64,
}

impl Creasing {
    fn dphi(&self, x: f64, e: f64) -> f64 {
        let dibar = 2.0 * x.cbrt() - 2.0 / 3.0 * (2.0 + x * x) * x.powf(-5.0 / 3.0);
        0.5 * dibar + self.kappa * (x - x.powi(-3)) / 4.0 + e * e / (2.0 * x * x)
    }

    fn phi2(&self, x: f64, e: f64) -> f64 {
        let d2ibar = -2.0 / 3.0 * x.powf(-2.0 / 3.0) + 10.0 / 9.0 * (2.0 + x * x) * x.powf(-8.0 / 3.0);
        0.5 * d2ibar + self.kappa * (1.0 + 3.0 * x.powi(-4)) / 4.0 - e * e / x.powi(3)
    }

    fn a(&self, x: f64, e: f64) -> f64 {
        (2.0 * x.cbrt() - 3.0 * e * e) / (12.0 * x)
    }

    /// The homogeneous thickness stretch of field `e` (near 1 for kappa = 1000).
    fn lambda3(&self, e: f64) -> f64 {
        bisect(|x| self.dphi(x, e), 0.5, 1.5)
    }
}

/// The constrained film (1, 1), kappa 1000: no long mode grows at any field up to the search's
/// cap (phi'' + 2 a > 0 at every one of 400 fields from E_c to 10, evaluated here), and at
/// E = 1.03 its neutral wavelength, from k_n^2 = phi''/(-2 a) here, is 0.09 thicknesses, which the
/// text report says is outside the long-wave range. kappa = 2 has none either.
#[test]
fn a_constrained_film_has_no_long_mode_and_says_its_precursor_is_short() {
    let film = ["--film", "constrained", "--stretch", "1,1", "--kappa", "1000"];
    let v = precursor_json(&[&film[..], &["--e", "1.03"]].concat());
    assert!(v["long_wave_onset"].is_null(), "{v}");
    let c = Creasing { kappa: 1000.0 };
    let x = c.lambda3(1.03);
    assert!((v["lambda3"].as_f64().unwrap() - x).abs() < 1e-12, "{v} vs {x}");
    let k_n = (c.phi2(x, 1.03) / (-2.0 * c.a(x, 1.03))).sqrt();
    let wavelength = TAU / k_n;
    let got = v["neutral_wavelength"].as_f64().unwrap();
    assert!((got - wavelength).abs() < 1e-9 * wavelength, "{got} vs {wavelength}");
    assert!((wavelength - 0.09).abs() < 0.005, "{wavelength}");
    for i in 0..400 {
        let e = 0.8165 + (10.0 - 0.8165) * i as f64 / 399.0;
        let x = c.lambda3(e);
        assert!(c.phi2(x, e) + 2.0 * c.a(x, e) > 0.0, "a long mode grows at E = {e}");
    }
    let text = ok(&[&["precursor"], &film[..], &["--e", "1.03"]].concat());
    assert!(text.contains("no mode in it grows at any E up to 10"), "{text}");
    assert!(
        text.contains(&format!(
            "outside the long-wave range: the neutral wavelength {got:.6} is below 2 pi"
        )),
        "{text}"
    );
    let soft = precursor_json(&["--film", "constrained", "--stretch", "1,1", "--kappa", "2", "--e", "1"]);
    assert!(soft["long_wave_onset"].is_null(), "{soft}");
}

/// A negative or non-finite beta is refused by name.
#[test]
fn the_long_wave_onset_refuses_a_negative_beta() {
    let film = Film::constrained(Material::NeoHookean, 1.0, 1.0, 1000.0).unwrap();
    for beta in [-1e-3, f64::NAN] {
        match long_wave_onset(&film, beta) {
            Err(ModelError::InvalidParameter { name: "beta", .. }) => {}
            other => panic!("beta = {beta}: {other:?}"),
        }
    }
}
