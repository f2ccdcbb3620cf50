//! `thinning precursor` (its JSON and its CSV of sigma(k)) and `thinning landscape` against the
//! model evaluated here.

use crate::common::{bisect, json};
use crate::typed::material::Mat;

use super::model::{first_change, golden_max, sigma, Constrained, Free};
use super::{close, csv, f, num};

/// The film of a precursor case, as the test models it.
#[derive(Clone, Copy, Debug)]
enum Film {
    Constrained(Constrained),
    Free(Free),
}

/// What the test finds at the homogeneous state of one field.
struct State {
    lambda3: f64,
    phi2: f64,
    a: [f64; 2],
    /// the coefficient of the unstable direction
    a_u: f64,
    e_c: f64,
    direction: &'static str,
}

impl Film {
    fn state(&self, e: f64) -> State {
        match *self {
            Film::Constrained(c) => {
                let x = c.state(e);
                let a = c.a(x, e);
                let direction = match c.l1.total_cmp(&c.l2) {
                    std::cmp::Ordering::Greater => "x2",
                    std::cmp::Ordering::Less => "x1",
                    std::cmp::Ordering::Equal => "both",
                };
                State {
                    lambda3: x,
                    phi2: c.phi2(x, e),
                    a,
                    a_u: c.unstable(a),
                    e_c: c.e_c(),
                    direction,
                }
            }
            Film::Free(fr) => {
                let l = fr.state(e);
                let a = fr.a(l, e);
                State {
                    lambda3: l.powi(-2),
                    phi2: fr.phi2(l, e),
                    a: [a, a],
                    a_u: a,
                    e_c: fr.crossing().1,
                    direction: "both",
                }
            }
        }
    }
}

/// The neutral wavenumber: the zero of the test's sigma(k) along the unstable direction with
/// beta = 0, bracketed by doubling from k = 1e-3 (sigma(0) = -phi'' < 0 rises like -2 a k^2).
fn neutral(s: &State) -> f64 {
    let along = |k: f64| sigma(s.phi2, [s.a_u, s.a_u], 0.0, k, 0.0);
    let (lo, hi) = first_change(along, 1e-3, 2.0, |k| k < 1e12).expect("sigma changes sign");
    bisect(along, lo, hi)
}

/// The fastest mode with beta: the maximum of sigma(k) along the unstable direction by golden
/// section, bracketed by doubling while sigma still rises; (k_f, sigma(k_f), the relative
/// resolution of k_f). Near its maximum sigma = sigma_f + sigma''/2 (k - k_f)^2, which golden section
/// tells apart from sigma_f only where that exceeds sigma's rounding, eps times its largest term
/// S: dk = sqrt(2 eps S / |sigma''|), sigma'' by a second difference.
fn fastest(s: &State, beta: f64) -> (f64, f64, f64) {
    let along = |k: f64| sigma(s.phi2, [s.a_u, s.a_u], beta, k, 0.0);
    let mut k = 1e-3;
    while along(2.0 * k) > along(k) {
        k *= 2.0;
    }
    let k_f = golden_max(along, 0.5 * k, 2.0 * k);
    let h = 1e-3 * k_f;
    let curvature = ((along(k_f + h) - 2.0 * along(k_f) + along(k_f - h)) / (h * h)).abs();
    let terms = s.phi2.abs() + 2.0 * s.a_u.abs() * k_f * k_f + 2.0 * beta * k_f.powi(4);
    let dk = (2.0 * f64::EPSILON * terms / curvature).sqrt();
    (k_f, along(k_f), dk / k_f)
}

/// `thinning precursor FILM --e E [--beta B] --json` against the state, the modes and the SM's
/// closed form found here; `paper_omega` given as the SM's formula for the case, or none.
fn check_precursor(film: Film, args: &[&str], e: f64, beta: f64, omega: Option<f64>) {
    let (e_s, b_s) = (e.to_string(), beta.to_string());
    let mut all = vec!["precursor"];
    all.extend(args);
    all.extend(["--e", &e_s, "--beta", &b_s, "--json"]);
    let v = json(&all);
    let s = film.state(e);
    assert_eq!((num(&v, "e"), num(&v, "beta")), (e, beta), "{v}");
    close(num(&v, "lambda3"), s.lambda3, 1e-12, "lambda3");
    close(num(&v, "phi2"), s.phi2, 1e-10, "phi''");
    close(num(&v, "a1"), s.a[0], 1e-10, "a1");
    close(num(&v, "a2"), s.a[1], 1e-10, "a2");
    close(num(&v, "e_c"), s.e_c, 1e-10, "E_c");
    assert_eq!(v["direction"], s.direction, "{v}");
    match omega {
        Some(w) => close(num(&v, "paper_omega"), w, 1e-12, "paper_omega"),
        None => assert!(v["paper_omega"].is_null(), "{v}"),
    }
    if beta == 0.0 {
        assert!(
            v.get("fastest_wavenumber").is_none() && v.get("fastest_growth_rate").is_none(),
            "{v}"
        );
    }
    if s.a_u >= 0.0 {
        assert!(
            v["neutral_wavenumber"].is_null() && v["neutral_wavelength"].is_null(),
            "{v}"
        );
        assert!(v["shape"].is_null(), "{v}");
        assert!(
            v["fastest_wavenumber"].is_null() && v["fastest_growth_rate"].is_null(),
            "{v}"
        );
        return;
    }
    let k_n = neutral(&s);
    close(num(&v, "neutral_wavenumber"), k_n, 1e-10, "k_n");
    close(
        num(&v, "neutral_wavelength"),
        std::f64::consts::TAU / k_n,
        1e-10,
        "2 pi / k_n",
    );
    let shape = if s.direction == "both" { "bessel-j0" } else { "cosine" };
    assert_eq!(v["shape"], shape, "{v}");
    if beta > 0.0 {
        let (k_f, rate, resolution) = fastest(&s, beta);
        close(num(&v, "fastest_wavenumber"), k_f, 4.0 * resolution, "k_f");
        close(num(&v, "fastest_growth_rate"), rate, 1e-10, "sigma(k_f)");
    }
}

/// The SM's closed form for the precursor wavenumber of a compressible neo-Hookean constrained
/// film (lambda3^0 taken as 1/(l1 l2)): omega = sqrt(Gamma / (E^2 - 2/(3 l^2))) / l, l = max(l1, l2),
/// Gamma = [16 + l1^2 l2^2 (6 kappa - 4 l1^2 - 4 l2^2 + 5 l1^2 l2^2 E^2)] / 3, which is the paper's
/// Gamma = (8 + 6 kappa + 5 E^2)/3 of the spots at l1 = l2 = 1.
fn sm_omega(l1: f64, l2: f64, kappa: f64, e: f64) -> f64 {
    let (s1, s2) = (l1 * l1, l2 * l2);
    let gamma = (16.0 + s1 * s2 * (6.0 * kappa - 4.0 * s1 - 4.0 * s2 + 5.0 * s1 * s2 * e * e)) / 3.0;
    let l = l1.max(l2);
    (gamma / (e * e - 2.0 / (3.0 * l * l))).sqrt() / l
}

fn constrained(m: Mat, l1: f64, l2: f64, kappa: f64) -> Film {
    Film::Constrained(Constrained { m, l1, l2, kappa })
}

/// Every number of `thinning precursor --json`: constrained films (stripes with a fastest rate
/// that beta makes negative, a soft film whose fastest mode grows, a Gent film along X1, one below
/// E_c) and free films (neo-Hookean, and a Gent film under dead load between E_c and its peak).
#[test]
fn precursor_json_is_the_dispersion_relation_solved_here() {
    let nh = Mat::NeoHookean;
    let c = ["--film", "constrained", "--stretch"];
    check_precursor(
        constrained(nh, 2.0, 1.0, 1000.0),
        &[&c[..], &["2,1", "--kappa", "1000"]].concat(),
        0.6,
        1e-4,
        Some(sm_omega(2.0, 1.0, 1000.0, 0.6)),
    );
    check_precursor(
        constrained(nh, 1.0, 1.0, 2.0),
        &[&c[..], &["1,1", "--kappa", "2"]].concat(),
        1.0,
        1e-3,
        Some(sm_omega(1.0, 1.0, 2.0, 1.0)),
    );
    // the paper's Gamma of the spots, typed apart: the general form reduces to it
    let spots = ((8.0f64 + 6.0 * 2.0 + 5.0) / 3.0 / (1.0 - 2.0 / 3.0)).sqrt();
    close(
        sm_omega(1.0, 1.0, 2.0, 1.0),
        spots,
        1e-15,
        "the SM's omega of the spots",
    );
    let gent = Mat::Gent { jm: 20.0 };
    let g = [&c[..], &["1,1.5", "--kappa", "50", "--material", "gent:jm=20"]].concat();
    check_precursor(constrained(gent, 1.0, 1.5, 50.0), &g, 0.7, 1e-3, None);
    for beta in [0.0, 1e-3] {
        check_precursor(
            constrained(nh, 1.0, 1.0, 1000.0),
            &[&c[..], &["1,1"]].concat(),
            0.5,
            beta,
            None,
        );
    }
    let free = ["--film", "unconstrained", "--closure", "equibiaxial"];
    let nh_free = Free { m: nh, s: 0.0 };
    check_precursor(Film::Free(nh_free), &free, 0.684, 0.0, None);
    let gent_free = Free {
        m: Mat::Gent { jm: 30.0 },
        s: 0.2,
    };
    let (e_c, e_h) = (gent_free.crossing().1, gent_free.peak().unwrap().1);
    let e = 0.5 * (e_c + e_h);
    assert!(e_c < e && e < e_h, "a field on the branch above E_c: {e_c} {e_h}");
    let args = [&free[..], &["--material", "gent:jm=30", "--dead-load", "0.2"]].concat();
    check_precursor(Film::Free(gent_free), &args, e, 1e-2, None);
}

/// `thinning precursor --out`: sigma(k) of (5.2) along the unstable direction at every row, the
/// wavenumbers evenly spaced from 0 to twice k_n (beta = 0) or to 1.3 times the growing band's
/// upper edge, the larger zero of the test's sigma (beta > 0).
#[test]
fn precursor_csv_is_the_dispersion_relation_at_every_row() {
    let film = constrained(Mat::NeoHookean, 2.0, 1.0, 1000.0);
    let s = film.state(0.6);
    let base = [
        "precursor",
        "--film",
        "constrained",
        "--stretch",
        "2,1",
        "--kappa",
        "1000",
        "--e",
        "0.6",
    ];
    for (beta, points) in [(0.0, 400), (1e-6, 57)] {
        let (b, p) = (beta.to_string(), points.to_string());
        let args = [&base[..], &["--beta", &b, "--points", &p]].concat();
        let (header, rows) = csv("linear-values-sigma", &args);
        assert_eq!(header, "k,sigma");
        assert_eq!(rows.len(), points);
        let along = |k: f64| sigma(s.phi2, [s.a_u, s.a_u], beta, k, 0.0);
        let k_end = if beta == 0.0 {
            2.0 * neutral(&s)
        } else {
            let (k_f, rate, _) = fastest(&s, beta);
            assert!(rate > 0.0, "the band is open at beta = {beta}");
            let (lo, hi) = first_change(along, k_f, 1.01, |k| k < 1e12).unwrap();
            1.3 * bisect(along, lo, hi)
        };
        for (i, r) in rows.iter().enumerate() {
            let (k, sig) = (f(&r[0]), f(&r[1]));
            let want_k = k_end * i as f64 / (points - 1) as f64;
            assert!((k - want_k).abs() <= 1e-10 * k_end, "row {i}: k = {k}, want {want_k}");
            // sigma's rounding is eps times its largest term, phi''
            assert!(
                (sig - along(k)).abs() <= 1e-12 * s.phi2,
                "row {i}: sigma({k}) = {sig}, want {}",
                along(k)
            );
        }
    }
}

/// The psi/mu surface of `thinning landscape`: (e, lambda3, grad, psi) rows, lambda3 fastest.
struct Surface {
    fields: Vec<f64>,
    lambda3: Vec<f64>,
    grad: Vec<f64>,
    psi: Vec<f64>,
}

fn landscape(name: &str, args: &[&str]) -> Surface {
    let (header, rows) = csv(name, args);
    assert_eq!(header, "e,lambda3,grad,psi");
    let mut s = Surface {
        fields: Vec::new(),
        lambda3: Vec::new(),
        grad: Vec::new(),
        psi: Vec::new(),
    };
    for r in &rows {
        let (e, x, g) = (f(&r[0]), f(&r[1]), f(&r[2]));
        if s.fields.last() != Some(&e) {
            s.fields.push(e);
        }
        if s.fields.len() == 1 && !s.lambda3.contains(&x) {
            s.lambda3.push(x);
        }
        if s.fields.len() == 1 && s.grad.last() != Some(&g) {
            s.grad.push(g);
        }
        s.psi.push(f(&r[3]));
    }
    assert_eq!(rows.len(), s.fields.len() * s.lambda3.len() * s.grad.len());
    s
}

/// Every row of `thinning landscape --out`, for each of the four materials, is psi = phi + a g^2
/// of (3.1) with (3.2)-(3.3) evaluated here, a of each field's own unstable direction; its axes are
/// the fields' homogeneous states widened by sqrt(2 / phi'') each side (at least half the state),
/// joined, and the gradient from 0 to 1 / sqrt(max |a|), both evenly sampled.
#[test]
fn landscape_csv_is_the_energy_density_at_every_row() {
    let (wlc, ab) = (Mat::WlcGent { b: -5.0, jm: 65.0 }, Mat::ArrudaBoyce { n: 3.0 });
    for (m, spec, [l1, l2], kappa, fields) in [
        (Mat::NeoHookean, "neo-hookean", [1.0, 1.0], 1000.0, [0.6, 1.0]),
        (Mat::Gent { jm: 20.0 }, "gent:jm=20", [1.5, 1.0], 20.0, [0.3, 0.7]),
        (wlc, "wlc-gent:b=-5,jm=65", [1.0, 1.2], 100.0, [0.4, 0.9]),
        (ab, "arruda-boyce:n=3", [1.2, 1.2], 30.0, [0.5, 0.8]),
    ] {
        let film = Constrained { m, l1, l2, kappa };
        let (stretch, k) = (format!("{l1},{l2}"), kappa.to_string());
        let e_list = format!("{},{}", fields[0], fields[1]);
        let args = ["--stretch", &stretch, "--kappa", &k, "--material", spec, "--e", &e_list];
        let n = 7;
        let sf = landscape(
            "linear-values-landscape",
            &[&["landscape", "--film", "constrained"][..], &args, &["--points", "7"]].concat(),
        );
        assert_eq!(
            (sf.fields.as_slice(), sf.lambda3.len(), sf.grad.len()),
            (&fields[..], n, n)
        );
        let (mut lo, mut hi, mut a_max) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for &e in &fields {
            let x = film.state(e);
            let width = (2.0 / film.phi2(x, e).abs()).sqrt();
            (lo, hi) = (lo.min((x - width).max(0.5 * x)), hi.max(x + width));
            a_max = a_max.max(film.unstable(film.a(x, e)).abs());
        }
        let g_end = 1.0 / a_max.sqrt();
        for i in 0..n {
            let t = i as f64 / (n - 1) as f64;
            close(sf.lambda3[i], lo + (hi - lo) * t, 1e-10, "lambda3 axis");
            assert!(
                (sf.grad[i] - g_end * t).abs() <= 1e-10 * g_end,
                "grad axis {i}: {}",
                sf.grad[i]
            );
        }
        let mut psi = sf.psi.iter();
        for &e in &fields {
            for &g in &sf.grad {
                for &x in &sf.lambda3 {
                    let want = film.phi(x, e) + film.unstable(film.a(x, e)) * g * g;
                    let got = *psi.next().unwrap();
                    // the bulk term's rounding: eps times kappa (J^2 + J^-2)/8 and its like
                    assert!(
                        (got - want).abs() <= 1e-12 * (1.0 + film.kappa),
                        "E {e}, ({x}, {g}): psi {got}, want {want}"
                    );
                }
            }
        }
    }
}
