//! The linear theory (docs/model.md 5.2) against closed forms, finite differences and a run:
//! `thinning precursor`, `thinning landscape` and `thinning map`.

use std::f64::consts::TAU;

use thinning::diagnostics::for_each_growth_rate;
use thinning::engine::{lookup, Flow, Grid, StepSize, Stepper};
use thinning::model::stability::{paper_omega, Linearisation};
use thinning::model::{Branch, Closure, Direction, Film, Material, Mechanism, Precursor, Shape};
use thinning::paper::theory::{FailureMap, Landscape, ThresholdMap};
use thinning::protocol::Voltage;

use crate::common::{json, ok, scratch};

const SQRT_TWO_THIRDS: f64 = 0.816_496_580_927_726;

fn constrained(l1: f64, l2: f64, kappa: f64) -> Film {
    Film::constrained(Material::NeoHookean, l1, l2, kappa).unwrap()
}

/// Nearly incompressible neo-Hookean: E_c tends to (4.1), sqrt(2/3)/max(l1, l2), and at E_c the
/// unstable coefficient is zero while the other one is not (unless l1 = l2).
#[test]
fn threshold_of_the_linearisation_is_the_incompressible_formula() {
    for (l1, l2) in [(1.0, 1.0), (2.0, 1.0), (1.0, 1.5), (1.3, 1.3)] {
        let film = constrained(l1, l2, 1e7);
        let e_c = film.onset_field().unwrap();
        let want = SQRT_TWO_THIRDS / f64::max(l1, l2);
        assert!((e_c - want).abs() < 1e-6 * want, "({l1}, {l2}): E_c {e_c} vs {want}");
        let lin = Linearisation::at(&film, e_c).unwrap();
        let a = lin.unstable_coefficient();
        assert!(a.abs() < 1e-12, "({l1}, {l2}): a = {a} at E_c");
        assert_eq!(lin.direction, Direction::from_stretches(l1, l2));
        if l1 != l2 {
            assert!(
                lin.a1.max(lin.a2) > 1e-3,
                "the other coefficient stays positive: {lin:?}"
            );
        }
        // just below: no precursor; just above: one
        let below = Precursor::new(&film, 0.999 * e_c, Some(1e-3)).unwrap();
        assert_eq!((below.neutral_wavenumber, below.shape), (None, None));
        let f = below.fastest.unwrap();
        assert_eq!((f.fastest_wavenumber, f.fastest_growth_rate), (None, None));
        let above = Precursor::new(&film, 1.001 * e_c, None).unwrap();
        assert!(above.neutral_wavenumber.is_some() && above.fastest.is_none());
    }
}

/// sigma(k_n) = 0 to round-off; the fastest mode is the maximum of sigma (central differences
/// vanish, both neighbours lower) and its rate is sigma(k_f).
#[test]
fn neutral_and_fastest_modes_are_the_zero_and_the_maximum_of_sigma() {
    for (film, e) in [
        (constrained(1.0, 1.0, 2.0), 1.0),
        (constrained(1.5, 1.0, 1000.0), 0.7),
        (constrained(1.0, 2.0, 50.0), 0.6),
        (
            Film::unconstrained(Material::NeoHookean, Closure::Equibiaxial { dead_load: 0.0 }).unwrap(),
            0.684,
        ),
    ] {
        let lin = Linearisation::at(&film, e).unwrap();
        let k_n = lin.neutral_wavenumber().expect("above E_c");
        let s = lin.sigma_along(0.0, k_n);
        assert!(s.abs() < 1e-12 * lin.phi2, "{film:?}: sigma(k_n) = {s}");
        // the unstable direction's wavevector gives the same sigma in (5.2)
        let (k1, k2) = match lin.direction {
            Direction::X2 => (0.0, k_n),
            _ => (k_n, 0.0),
        };
        assert!((lin.sigma(0.0, k1, k2) - lin.sigma_along(0.0, k_n)).abs() < 1e-12 * lin.phi2);
        for beta in [1e-4, 1e-3, 1e-2] {
            let f = lin.fastest(beta).unwrap();
            let (k, h) = (f.wavenumber, 1e-4 * f.wavenumber);
            let sig = |k: f64| lin.sigma_along(beta, k);
            assert!((f.growth_rate - sig(k)).abs() < 1e-12 * lin.phi2.max(f.growth_rate.abs()));
            let slope = (sig(k + h) - sig(k - h)) / (2.0 * h);
            let curvature = (sig(k + h) - 2.0 * sig(k) + sig(k - h)) / (h * h);
            assert!(
                slope.abs() < 1e-6 * curvature.abs() * k,
                "{film:?} beta {beta}: slope {slope}"
            );
            assert!(sig(k + h) < sig(k) && sig(k - h) < sig(k) && curvature < 0.0);
        }
    }
}

/// The SM's closed form: close to the exact k_n for a nearly incompressible film, closer as
/// kappa grows (it takes lambda3 = 1/(l1 l2)); absent where it does not apply.
#[test]
fn paper_omega_approaches_the_exact_neutral_wavenumber() {
    for (l1, l2, e) in [(1.0, 1.0, 0.9), (2.0, 1.0, 0.6)] {
        let mut last = f64::INFINITY;
        for kappa in [1e2, 1e3, 1e4] {
            let film = constrained(l1, l2, kappa);
            let p = Precursor::new(&film, e, None).unwrap();
            let (omega, k_n) = (p.paper_omega.unwrap(), p.neutral_wavenumber.unwrap());
            let rel = (omega / k_n - 1.0).abs();
            assert!(
                rel < 2.0 / kappa && rel < last,
                "({l1}, {l2}) kappa {kappa}: {omega} vs {k_n}"
            );
            last = rel;
        }
    }
    // the paper's spots: omega = sqrt(Gamma/(E^2 - 2/3)), Gamma = (8 + 6 kappa + 5 E^2)/3
    let (kappa, e) = (1000.0, 0.9);
    let gamma: f64 = (8.0 + 6.0 * kappa + 5.0 * e * e) / 3.0;
    let want = (gamma / (e * e - 2.0 / 3.0)).sqrt();
    assert!((paper_omega(&constrained(1.0, 1.0, kappa), e).unwrap() - want).abs() < 1e-12 * want);
    assert_eq!(paper_omega(&constrained(1.0, 1.0, kappa), 0.8), None);
    let gent = Film::constrained(Material::gent(97.0).unwrap(), 1.0, 1.0, kappa).unwrap();
    assert_eq!(paper_omega(&gent, 0.9), None);
    let free = Film::unconstrained(Material::NeoHookean, Closure::Equibiaxial { dead_load: 0.0 }).unwrap();
    assert_eq!(paper_omega(&free, 0.69), None);
}

/// Shapes by direction: J0 rings for l1 = l2, cosine stripes across the unstable direction.
#[test]
fn precursor_shapes_follow_the_direction() {
    for (l1, l2, dir, shape) in [
        (1.0, 1.0, Direction::Both, Shape::BesselJ0),
        (2.0, 1.0, Direction::X2, Shape::Cosine),
        (1.0, 2.0, Direction::X1, Shape::Cosine),
    ] {
        let p = Precursor::new(&constrained(l1, l2, 1000.0), 0.9, None).unwrap();
        assert_eq!((p.direction, p.shape), (dir, Some(shape)));
        let k = p.neutral_wavenumber.unwrap();
        assert!((p.neutral_wavelength.unwrap() * k - TAU).abs() < 1e-12);
        // unit amplitude at the origin; stripes constant along their crests
        assert!((shape.field(dir, k, 0.0, 0.0) - 1.0).abs() < 1e-15);
        if shape == Shape::Cosine {
            let along = if dir == Direction::X2 { (0.37, 0.0) } else { (0.0, 0.37) };
            assert!((shape.field(dir, k, along.0, along.1) - 1.0).abs() < 1e-15);
        }
    }
}

/// A run at fixed E above E_c with beta > 0, from equal small amplitudes in every mode, grows
/// the fastest-growing wavevector of `thinning precursor` (along X2 for l1 > l2) within one mode
/// spacing of the grid.
#[test]
fn a_run_grows_the_fastest_mode_of_the_command() {
    let (e, beta, kappa, length, n) = (1.0, 1e-2, 2.0, 16.0, 32);
    let v = json(&[
        "precursor",
        "--film",
        "constrained",
        "--stretch",
        "1.5,1",
        "--kappa",
        "2",
        "--e",
        "1.0",
        "--beta",
        "1e-2",
        "--json",
    ]);
    let k_f = v["fastest_wavenumber"].as_f64().unwrap();
    let rate = v["fastest_growth_rate"].as_f64().unwrap();
    assert!(rate > 0.0);
    let film = constrained(1.5, 1.0, kappa);
    let grid = Grid::new([n, n], [length, length]).unwrap();
    let l3 = film.homogeneous_lambda3(e).unwrap();
    // every real Fourier mode at amplitude 1e-10, phases from a fixed LCG
    let mut seed: u64 = 12345;
    let mut phase = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * TAU
    };
    let modes: Vec<(f64, f64, f64)> = (0..=n / 2)
        .flat_map(|m1| (0..n).map(move |m2| (m1, m2)))
        // each real mode once: (0, -m2) is (0, m2)
        .filter(|&(m1, m2)| m1 > 0 || (1..=n / 2).contains(&m2))
        .map(|(m1, m2)| {
            let m2 = if m2 <= n / 2 { m2 as f64 } else { m2 as f64 - n as f64 };
            (TAU * m1 as f64 / length, TAU * m2 / length, phase())
        })
        .collect();
    let h = length / n as f64;
    let mut u0 = vec![l3; n * n];
    for (p, u) in u0.iter_mut().enumerate() {
        let (x, y) = ((p % n) as f64 * h, (p / n) as f64 * h);
        *u += modes
            .iter()
            .map(|&(k1, k2, ph)| 1e-10 * (k1 * x + k2 * y + ph).cos())
            .sum::<f64>();
    }
    let flow = Flow::new(film, beta, grid.clone());
    let scheme = lookup("etdrk4").unwrap();
    let voltage = Voltage::constant(e).unwrap();
    let mut st = Stepper::new(flow, scheme, voltage, &u0, StepSize::Fixed(1e-2)).unwrap();
    // 18 e-folds of the fastest mode: still linear (amplitude about 1e-2)
    st.advance_to(18.0 / rate, false, 0.0).unwrap();
    // the strongest mode: equal starting amplitudes, so the one that grew fastest
    let spec = st.spectrum();
    let (mut top, mut grown) = (0.0, [0.0, 0.0]);
    for m1 in 0..grid.nc() {
        for m2 in 0..n {
            let c = spec[m1 * n + m2].norm();
            if (m1, m2) != (0, 0) && c > top {
                (top, grown) = (c, [grid.k1[m1], grid.k2[m2]]);
            }
        }
    }
    let spacing = TAU / length;
    let [k1, k2] = grown;
    let k = k1.hypot(k2);
    assert!(
        (k - k_f).abs() <= spacing,
        "grew |k| = {k}, fastest {k_f}, spacing {spacing}"
    );
    // mostly along X2 (a1 < 0 too at this E, so the grid's best mode may lean one column off)
    assert!(
        k1.abs() <= spacing + 1e-12 && k2.abs() > 10.0 * k1.abs(),
        "grew {grown:?}"
    );
    // and it is the grid's fastest mode of (5.2)
    let mut best = (f64::NEG_INFINITY, 0.0);
    for_each_growth_rate(&film, beta, &grid, l3, e, |m1, m2, s| {
        if s > best.0 {
            best = (s, grid.k1[m1].hypot(grid.k2[m2]));
        }
    })
    .unwrap();
    assert!(
        (best.1 - k).abs() < 1e-12,
        "the grid's fastest |k| is {}, grew {k}",
        best.1
    );
}

/// Below E_c the landscape's grid minimum is the homogeneous state (lambda3^0, 0) and psi is
/// convex along the gradient; above E_c psi falls along the gradient at lambda3^0.
#[test]
fn landscape_is_convex_below_and_falls_above_the_threshold() {
    let film = constrained(1.0, 1.0, 1000.0);
    let e_c = film.onset_field().unwrap();
    for e in [0.6, 1.0] {
        // one field: the lambda3 axis is centred on lambda3^0 (odd points: a sample sits there)
        let l = Landscape::new(String::new(), &film, &[e], 41).unwrap();
        let (n, p) = (l.lambda3.len(), &l.panels[0]);
        let h = l.lambda3[1] - l.lambda3[0];
        let psi = |i: usize, j: usize| p.psi[j * n + i];
        let i0 = (0..n)
            .min_by(|&a, &b| {
                (l.lambda3[a] - p.lambda3_0)
                    .abs()
                    .total_cmp(&(l.lambda3[b] - p.lambda3_0).abs())
            })
            .unwrap();
        assert!((l.lambda3[i0] - p.lambda3_0).abs() < 1e-9 * h, "lambda3^0 is a sample");
        let along: Vec<f64> = (0..l.grad.len()).map(|j| psi(i0, j)).collect();
        if e < e_c {
            let k = (0..p.psi.len()).min_by(|&a, &b| p.psi[a].total_cmp(&p.psi[b])).unwrap();
            assert_eq!((k % n, k / n), (i0, 0), "the minimum is the homogeneous state");
            // psi = phi + a g^2 with a > 0: convex, second differences positive and equal
            let g = l.grad[1] - l.grad[0];
            for w in along.windows(3) {
                let d2 = (w[0] - 2.0 * w[1] + w[2]) / (g * g);
                assert!(d2 > 0.0, "not convex along grad: {d2}");
            }
        } else {
            assert!(
                along.windows(2).all(|w| w[1] < w[0]),
                "psi does not fall along grad above E_c"
            );
        }
        // the Hessian plane stays convex in lambda3 at both fields
        for i in 1..n - 1 {
            assert!(psi(i - 1, 0) - 2.0 * psi(i, 0) + psi(i + 1, 0) > 0.0);
        }
    }
}

/// The map against (4.1) for a nearly incompressible neo-Hookean film, and the direction rule
/// (its CSV through the command: tests/linear_values).
#[test]
fn map_follows_the_threshold_formula_and_the_direction_rule() {
    let m = Material::NeoHookean;
    for kappa in [None, Some(1e7)] {
        let map = ThresholdMap::constrained(&m, (1.0, 3.0), (1.0, 2.0), 5, kappa).unwrap();
        assert_eq!(map.points.len(), 25);
        for p in &map.points {
            let want = SQRT_TWO_THIRDS / p.lambda1.max(p.lambda2);
            let tol = if kappa.is_some() { 1e-6 } else { 1e-14 };
            assert!((p.e_c - want).abs() < tol * want, "{p:?} vs {want}");
            let rule = if p.lambda1 > p.lambda2 {
                Direction::X2
            } else if p.lambda2 > p.lambda1 {
                Direction::X1
            } else {
                Direction::Both
            };
            assert_eq!(p.direction, rule, "{p:?}");
        }
    }
}

/// The unconstrained map is the onset of each branch: the pull-in of Table 1 for a Gent film that
/// is nearly neo-Hookean without dead load, and each point as `thinning threshold` finds it.
#[test]
fn failure_map_is_the_onset_of_each_branch() {
    let map = FailureMap::equibiaxial(
        String::new(),
        "jm".to_string(),
        Material::gent,
        (0.0, 2.0),
        (1e5, 2e5),
        3,
    )
    .unwrap();
    let unloaded = map.points[0];
    assert_eq!(unloaded.dead_load, 0.0);
    let table1 = 2f64.sqrt() / 3f64.powf(2.0 / 3.0);
    assert!((unloaded.e_failure().unwrap() - table1).abs() < 1e-4, "{unloaded:?}");
    for p in &map.points {
        let onset = Branch::new(
            Material::gent(p.parameter).unwrap(),
            Closure::Equibiaxial { dead_load: p.dead_load },
        )
        .unwrap()
        .onset()
        .unwrap();
        assert_eq!(p.onset, Some(onset));
        let want = match onset.mechanism {
            Mechanism::SnapThrough => onset.e_hessian.unwrap(),
            Mechanism::CatastrophicThinning => onset.e_c,
        };
        assert_eq!(p.e_failure(), Some(want));
    }
    // s = 1 fails by snap-through, s = 0 by catastrophic thinning (Fig. 5)
    assert_eq!(map.points[0].onset.unwrap().mechanism, Mechanism::CatastrophicThinning);
    assert_eq!(map.points[1].onset.unwrap().mechanism, Mechanism::SnapThrough);
}

/// Every command's plot is written, as PNG and as SVG, below and above E_c.
#[test]
fn plots_are_written() {
    let dir = scratch("linear-plots");
    let precursors: [&[&str]; 3] = [
        &["precursor", "--film", "constrained", "--stretch", "2,1", "--e", "0.6"],
        &[
            "precursor",
            "--film",
            "constrained",
            "--stretch",
            "1,1",
            "--kappa",
            "2",
            "--e",
            "1",
            "--beta",
            "1e-3",
        ],
        &["precursor", "--film", "constrained", "--stretch", "1,1", "--e", "0.5"],
    ];
    let runs = precursors.iter().chain(&crate::common::CSV_COMMANDS);
    for (k, args) in runs.enumerate() {
        for ext in ["png", "svg"] {
            let plot = dir.join(format!("{k}.{ext}"));
            let mut all: Vec<String> = args.iter().map(|s| s.to_string()).collect();
            all.extend(["--plot".to_string(), plot.to_str().unwrap().to_string()]);
            if args[0] != "precursor" {
                all.extend([
                    "--out".to_string(),
                    dir.join(format!("{k}-{ext}.csv")).to_str().unwrap().to_string(),
                ]);
            }
            ok(&all);
            let bytes = std::fs::read(&plot).unwrap();
            if ext == "png" {
                assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{args:?}");
            } else {
                assert!(String::from_utf8(bytes).unwrap().contains("<svg"), "{args:?}");
            }
        }
    }
}

/// The gradient of each panel runs along that field's own unstable direction: a fixed-lambda1
/// film (lambda1 = 2) is unstable along X1 at E = 0.42 and along X2 at 0.499, and each panel is
/// the same whichever order the fields come in.
#[test]
fn each_landscape_panel_takes_its_own_fields_direction() {
    let closure = Closure::FixedLambda1 {
        lambda1: 2.0,
        traction: 0.0,
    };
    let film = Film::unconstrained(Material::NeoHookean, closure).unwrap();
    let forward = Landscape::new(String::new(), &film, &[0.42, 0.499], 21).unwrap();
    let backward = Landscape::new(String::new(), &film, &[0.499, 0.42], 21).unwrap();
    for (p, e) in forward.panels.iter().zip([0.42, 0.499]) {
        let lin = Linearisation::at(&film, e).unwrap();
        assert_eq!(p.direction, lin.direction, "E = {e}");
        let q = backward.panels.iter().find(|q| q.e == e).unwrap();
        assert_eq!(p, q, "E = {e}: the panel depends on the order of the fields");
    }
    assert_ne!(forward.panels[0].direction, forward.panels[1].direction);
}
