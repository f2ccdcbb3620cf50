//! Thermal fluctuations (`[fluctuations]`): equipartition of the linearised flow below E_c,
//! reproducibility from the seed on any number of threads, and the steps and keys refused.

use std::ops::ControlFlow;

use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use thinning::diagnostics::{amplitude, for_each_growth_rate, thermal_amplitude};
use thinning::engine::{lookup, Advance, Flow, Noise, StepSize, Stepper, SCHEMES};
use thinning::run::{initial_field, run, Problem};
use thinning::scene::{Scene, DEFAULT_SCENE};

use crate::common::{adaptive_scene, fails, scratch};

const T: f64 = 1e-6;
const DT: f64 = 0.004;

/// The default scene's film with beta = 2e-4 on a `n` x `n` grid of spacing 1 at constant
/// E = `e_over_ec` E_c, from the homogeneous state, with `extra` overrides.
fn problem(n: usize, e_over_ec: f64, extra: &[&str]) -> Problem {
    let ec = Scene::parse(DEFAULT_SCENE, &[])
        .unwrap()
        .problem
        .film
        .threshold()
        .unwrap();
    let mut sets = vec![
        "film.beta=2e-4".to_string(),
        format!("grid.length=[{0}.0,{0}.0]", n),
        format!("grid.n=[{n},{n}]"),
        "initial.noise=0".to_string(),
        format!("voltage.points=[[0.0,{}]]", e_over_ec * ec),
        format!("time.dt={DT}"),
        format!("fluctuations.temperature={T}"),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    Scene::parse(DEFAULT_SCENE, &sets).unwrap().problem
}

/// Without `fluctuations.seed` the noise's seed is `initial.seed + 1`.
#[test]
fn the_noise_seed_defaults_to_the_initial_seed_plus_one() {
    let text = DEFAULT_SCENE.replace("temperature = 1e-8\nseed = 2\n", "temperature = 1e-8\n");
    assert_ne!(text, DEFAULT_SCENE, "the default scene sets the noise's seed");
    let p = Scene::parse(&text, &["initial.seed=6".into()]).unwrap().problem;
    assert_eq!(p.fluctuations.seed, 7);
}

/// Noise that settles from a quieter initial field to its stationary level is no onset: on the
/// default scene at 64^2 with T = 1e-6 the thermal amplitude at E(0) is more than ten times the
/// initial noise's, and the amplitude onset still comes after E_c, next to the linear onset.
#[test]
fn thermal_noise_settling_is_no_amplitude_onset() {
    let p = Scene::parse(
        DEFAULT_SCENE,
        &["grid.n=[64,64]".into(), "fluctuations.temperature=1e-6".into()],
    )
    .unwrap()
    .problem;
    let e0 = p.voltage.at(0.0);
    let l3 = p.film.homogeneous_lambda3(e0).unwrap();
    let thermal = thermal_amplitude(&p.film, p.beta, &p.grid, l3, e0, 1e-6).unwrap();
    let s = run(&p, &mut |_| ControlFlow::Continue(())).unwrap();
    let first = s.series.first().unwrap().diagnostics.amplitude;
    assert!(thermal > 10.0 * first, "thermal {thermal} vs initial {first}");
    let (e_onset, e_linear) = (s.e_onset.unwrap(), s.e_linear_onset.unwrap());
    assert!(e_onset > s.e_c.unwrap(), "onset {e_onset}");
    assert!(
        (e_onset - e_linear).abs() < 0.03,
        "onset {e_onset} vs linear {e_linear}"
    );
}

/// The stationary variance of a linear mode under `scheme`'s step, over the Langevin equation's
/// T / (A s): `a` = dt Lambda, `b` = dt s (the closed forms of the schemes' docs).
fn stationary_ratio(scheme: &str, a: f64, b: f64) -> f64 {
    match scheme {
        "euler" => 1.0 / (1.0 + a - 0.5 * b),
        "sbdf2" => (4.0 + 4.0 * a + b) / ((1.0 + b) * (4.0 + 4.0 * a - 3.0 * b)),
        "etdrk2" => {
            let p1 = -(-a).exp_m1() / a;
            let p2 = ((-a).exp_m1() + a) / (a * a);
            let rho = p1 * (2.0 - p1);
            2.0 * rho / ((rho - b * p1 * p2) * (2.0 - b * rho + b * b * p1 * p2))
        }
        "etdrk4" => {
            // rho = -dR/db at b = 0; R is a polynomial of degree 4 in b, so the central
            // difference is exact but for the O(h^2) term and rounding
            let h = 1e-4;
            let rho = (etdrk4_amplification(a, -h) - etdrk4_amplification(a, h)) / (2.0 * h);
            2.0 * b * rho / (1.0 - etdrk4_amplification(a, b).powi(2))
        }
        _ => unreachable!("no scheme {scheme}"),
    }
}

/// ETDRK4's amplification of a linear mode, u^{n+1} = R u^n, through its stages (the closed
/// forms of the coefficients; their cancellation at a ~ 0.02 costs about 1e-10).
fn etdrk4_amplification(a: f64, b: f64) -> f64 {
    let (z, n) = (-a, a - b);
    let (e, e2) = (z.exp(), (0.5 * z).exp());
    let q = (e2 - 1.0) / z;
    let f1 = (-4.0 - z + e * (4.0 - 3.0 * z + z * z)) / z.powi(3);
    let f2 = (2.0 + z + e * (z - 2.0)) / z.powi(3);
    let f3 = (-4.0 - 3.0 * z - z * z + e * (4.0 - z)) / z.powi(3);
    let sa = e2 + q * n;
    let sb = e2 + q * n * sa;
    let sc = e2 * sa + q * n * (2.0 * sb - 1.0);
    e + n * (f1 + 2.0 * f2 * (sa + sb) + f3 * sc)
}

/// Equipartition at one field: (measured <amplitude^2>, the `scheme` step's exact stationary
/// value, the Langevin equation's (T/A) sum_{k != 0} 1/s_k).
fn equipartition(scheme: &str, e_over_ec: f64) -> (f64, f64, f64) {
    let p = problem(16, e_over_ec, &[]);
    let e = p.voltage.at(0.0);
    let flow = Flow::new(p.film, p.beta, p.grid.clone());
    let stepper_scheme = lookup(scheme).unwrap();
    let noise = Noise::new(&flow, T, p.fluctuations.seed);
    let mut st = Stepper::new(
        flow,
        stepper_scheme,
        p.voltage.clone(),
        &initial_field(&p).unwrap(),
        StepSize::Fixed(DT),
    )
    .unwrap()
    .with_noise(Some(noise));
    let (burn_in, samples, every) = (5_000u64, 6_000u64, 5u64);
    let mut sum = 0.0;
    for k in 1..=burn_in + samples * every {
        assert_eq!(st.advance_to(k as f64 * DT, false, 0.0).unwrap(), Advance::Reached);
        if k > burn_in && k % every == 0 {
            sum += amplitude(&p.grid, st.spectrum()).powi(2);
        }
    }
    assert_eq!(st.rejected(), 0);
    let measured = sum / samples as f64;
    // the prediction per mode: T / (A s_k), and the scheme's stationary ratio of it
    let lambda: Vec<f64> = st.operator().lambda().collect();
    let [lx, ly] = p.grid.length;
    let ny = p.grid.n[1];
    let l3 = p.film.homogeneous_lambda3(e).unwrap();
    let (mut exact, mut langevin) = (0.0, 0.0);
    for_each_growth_rate(&p.film, p.beta, &p.grid, l3, e, |m1, m2, sigma| {
        if m1 == 0 && m2 == 0 {
            return;
        }
        let s = -sigma;
        assert!(s > 0.0, "below E_c every mode decays");
        let v = p.grid.half_weight(m1) * T / (lx * ly * s);
        langevin += v;
        exact += v * stationary_ratio(scheme, DT * lambda[m1 * ny + m2], DT * s);
    })
    .unwrap();
    // the run's onset reference is the same sum
    let thermal = thermal_amplitude(&p.film, p.beta, &p.grid, l3, e, T).unwrap();
    assert!(
        (thermal * thermal / langevin - 1.0).abs() < 1e-12,
        "{thermal} vs {langevin}"
    );
    (measured, exact, langevin)
}

/// Below E_c the time-averaged amplitude^2 is the equipartition value, for every scheme: within
/// 3% of the step's exact stationary variance, which is within the scheme's bias of the Langevin
/// equation's (euler 2.5%, O(dt (Lambda - s/2)); sbdf2 0.5%, O(dt^2 s Lambda); etdrk2 and etdrk4
/// +1.5..+2%, O(dt s)); the ratio between 0.5 E_c and 0.9 E_c as predicted, within 2%. The
/// same noise drives every scheme, so the ratio of each scheme's measured value to euler's is
/// sharp: it is the ratio of their exact values within 0.3% (sbdf2 with 2 c xi^n alone is 1.4%
/// off; etdrk2 and etdrk4 with the exponential-Euler weight g = phi1(-a) 2.4%).
#[test]
fn amplitude_squared_is_the_equipartition_value() {
    let schemes = [
        ("euler", -0.025..0.0),
        ("sbdf2", -0.005..0.0),
        ("etdrk2", 0.015..0.02),
        ("etdrk4", 0.015..0.02),
    ];
    let runs: Vec<Vec<(f64, f64, f64)>> = schemes
        .par_iter()
        .map(|(scheme, _)| [0.5, 0.9].into_par_iter().map(|e| equipartition(scheme, e)).collect())
        .collect();
    for ((scheme, bias), runs) in schemes.iter().zip(&runs) {
        for (i, &(measured, exact, langevin)) in runs.iter().enumerate() {
            eprintln!("{scheme}, field {i}: measured {measured:e}, exact {exact:e}, Langevin {langevin:e}");
            assert!((measured / exact - 1.0).abs() < 0.03, "{scheme}: {measured} vs {exact}");
            assert!(
                bias.contains(&(exact / langevin - 1.0)),
                "{scheme}: {exact} vs {langevin}"
            );
        }
        let (measured, predicted) = (runs[1].0 / runs[0].0, runs[1].1 / runs[0].1);
        assert!(predicted > 1.1, "the fields are told apart: {predicted}");
        assert!(
            (measured / predicted - 1.0).abs() < 0.02,
            "{scheme}: ratio {measured} vs {predicted}"
        );
    }
    for ((scheme, _), other) in schemes.iter().zip(&runs).skip(1) {
        for (euler, other) in runs[0].iter().zip(other) {
            let (measured, predicted) = (other.0 / euler.0, other.1 / euler.1);
            assert!(predicted > 1.01, "{scheme} and euler are told apart: {predicted}");
            assert!(
                (measured / predicted - 1.0).abs() < 0.003,
                "{scheme} over euler: {measured} vs {predicted}"
            );
        }
    }
}

/// The final field of `p` run through the library, on a pool of `threads`.
fn final_field(p: &Problem, threads: usize) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut last = Vec::new();
        run(p, &mut |f| {
            last = f.lambda3.iter().map(|v| v.to_bits()).collect();
            ControlFlow::Continue(())
        })
        .unwrap();
        last
    })
}

/// sbdf2 with noise where dt does not divide the output interval: the step that lands on an
/// output is shorter, the one after it starts again with euler (no previous state at its dt),
/// and the noise of every step is still that of its index: the same bits on 1 and 2 threads
/// (and another field than with a dt that divides the interval).
#[test]
fn sbdf2_noise_through_shortened_steps_is_reproducible() {
    let sets = [
        "time.scheme=sbdf2",
        "time.dt=0.003",
        "output.every=0.01",
        "time.t_end=0.2",
    ];
    let p = problem(32, 0.8, &sets);
    let one = final_field(&p, 1);
    assert_eq!(one, final_field(&p, 2));
    let steady = problem(
        32,
        0.8,
        &[
            "time.scheme=sbdf2",
            "time.dt=0.0025",
            "output.every=0.01",
            "time.t_end=0.2",
        ],
    );
    assert_ne!(one, final_field(&steady, 1), "the landings change the steps");
}

/// For every scheme: the same seeds give the same bits, on 1 and 2 threads; another
/// fluctuations.seed another field; the noise is there (the field is not the T = 0 one); the
/// schemes' fields differ (each runs its own step).
#[test]
fn fluctuations_are_reproducible_from_the_seed() {
    let mut fields = Vec::new();
    for scheme in SCHEMES.map(|s| s.name) {
        let scheme = format!("time.scheme={scheme}");
        let steps = ["time.t_end=0.5", "output.every=0.1", &scheme];
        let p = problem(64, 0.8, &steps);
        let one = final_field(&p, 1);
        assert_eq!(one.len(), 64 * 64);
        assert_eq!(one, final_field(&p, 1), "{scheme}");
        assert_eq!(one, final_field(&p, 2), "{scheme}");
        let reseeded = problem(64, 0.8, &[&steps[..], &["fluctuations.seed=3"]].concat());
        assert_ne!(one, final_field(&reseeded, 2), "{scheme}");
        let cold = problem(64, 0.8, &[&steps[..], &["fluctuations.temperature=0"]].concat());
        let cold = final_field(&cold, 2);
        assert!(
            cold.par_iter().all(|&b| b == cold[0]),
            "{scheme}: T = 0 from the homogeneous state stays so"
        );
        assert_ne!(one, cold, "{scheme}");
        fields.push(one);
    }
    for (i, field) in fields.iter().enumerate() {
        assert!(fields[..i].iter().all(|other| other != field), "scheme {i}");
    }
}

/// The unit noise of a step and of the step before (kept for a two-step scheme) depend on the
/// step index alone: handed on (step n after step n - 1), drawn afresh (step n first) or asked
/// again (a retried step, with another dt), they are the same bits; step 0 has no previous unit,
/// and a noise that keeps none hands none.
#[test]
fn a_step_gets_the_same_noise_however_it_is_reached() {
    let bits = |v: &[Complex64]| -> Vec<[u64; 2]> { v.iter().map(|c| [c.re.to_bits(), c.im.to_bits()]).collect() };
    let p = problem(8, 0.5, &[]);
    let flow = Flow::new(p.film, p.beta, p.grid.clone());
    let mut handed_on = Noise::new(&flow, T, 7).keeping_previous(true);
    let mut units = Vec::new();
    for step in 0..4u64 {
        let inc = handed_on.increment(&flow, step, DT);
        match units.last() {
            None => assert!(inc.previous.is_none(), "step 0"),
            Some(last) => assert_eq!(&bits(inc.previous.unwrap()), last, "step {step}"),
        }
        units.push(bits(inc.unit));
    }
    assert_ne!(units[2], units[3]);
    let retried = handed_on.increment(&flow, 3, 0.25 * DT);
    assert_eq!(bits(retried.unit), units[3]);
    assert_eq!(bits(retried.previous.unwrap()), units[2]);
    let full = (2.0 * T * DT / p.grid.spacing().iter().product::<f64>()).sqrt();
    assert!((retried.scale / full - 0.5).abs() < 1e-15, "scaled by sqrt(dt)");
    let mut afresh = Noise::new(&flow, T, 7).keeping_previous(true);
    let first = afresh.increment(&flow, 3, DT);
    assert_eq!(bits(first.unit), units[3]);
    assert_eq!(bits(first.previous.unwrap()), units[2]);
    let mut plain = Noise::new(&flow, T, 7);
    let alone = plain.increment(&flow, 2, DT);
    assert_eq!(bits(alone.unit), units[2]);
    assert!(alone.previous.is_none());
}

/// Every scheme takes T > 0 with a fixed dt; adaptive steps with T > 0 are bad input naming
/// `time.tolerance`, and so is a negative or non-finite temperature naming its key.
#[test]
fn fluctuations_refuse_what_cannot_take_them() {
    let hot = "fluctuations.temperature=1e-6";
    for scheme in SCHEMES.map(|s| s.name) {
        let set = format!("time.scheme={scheme}");
        assert!(Scene::parse(DEFAULT_SCENE, &[hot.to_string(), set]).is_ok(), "{scheme}");
    }
    let dir = scratch("fluctuations-adaptive");
    let scene = dir.join("adaptive.toml");
    std::fs::write(&scene, adaptive_scene()).unwrap();
    let scene = scene.to_str().unwrap();
    fails(
        2,
        &["run", scene, "--set", hot, "--set", "time.tolerance=1e-6"],
        &[
            "time.tolerance",
            "adaptive steps",
            "give a fixed time.dt",
            "fluctuations.temperature = 0",
        ],
    );
    for t in ["-1e-6", "nan", "inf"] {
        let set = format!("fluctuations.temperature={t}");
        fails(
            2,
            &["run", "creasing-spots", "--set", &set],
            &["fluctuations.temperature", "finite and >= 0"],
        );
    }
}
