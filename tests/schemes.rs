//! The schemes of `src/engine/scheme/` against theory (equation and section numbers are
//! docs/model.md's):
//!
//! - energy stability of the stabilised Euler scheme (section 6): the mean of psi (3.1) never rises
//!   at fixed E, for dt = 1e-4 .. 10, below and above E_c, beta = 0 and beta > 0, both films;
//!   and the fact that proof rests on: the flow G (+ 2 beta Lap^2 u) is the gradient of the very
//!   discrete energy the stepper reports, checked by central differences;
//! - measured convergence orders in dt, on a ramp of E, against each scheme's declared order;
//! - adaptive stepping (PI control on ETDRK2's embedded estimate): reaches t_end, rejects
//!   oversize steps, and its error falls in proportion to the tolerance.
//!
//! Why the Euler scheme must decrease the energy: with Psi the discrete energy, grad Psi = G_full,
//! and d = u^{n+1} - u^n, the scheme reads (1/dt + Lambda) d = -G_full(u^n), so
//! Psi(u^{n+1}) - Psi(u^n) <= <G_full(u^n), d> + (1/2) <H d, d> = -<(1/dt + Lambda - H/2) d, d>,
//! where H bounds the second variation (flow.rs `Bounds`); the stepper keeps Lambda >= H/2 (it
//! rejects a step whose needs exceed twice the constants in force). This holds for every dt, but
//! only if G_full is exactly the gradient of the discrete energy, hence the gradient check.

use crate::common;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex64;
use thinning::engine::{lookup, Advance, Flow, Grid, StepSize, Stepper, SCHEMES};
use thinning::model::{constrained_onset, Branch, Closure, Film, Material};
use thinning::protocol::Voltage;

/// kappa/mu of the constrained films here: phi'' (kappa + 4/3 at the reference state) is then
/// O(1), comparable to the gradient terms 2 a k^2 at the grid scales used, so both matter.
const KAPPA: f64 = 2.0;

fn constrained(lambda1: f64) -> (Film, f64) {
    let m = Material::NeoHookean;
    let ec = constrained_onset(&m, lambda1, 1.0, Some(KAPPA)).unwrap().e_c;
    (Film::constrained(m, lambda1, 1.0, KAPPA).unwrap(), ec)
}

fn equibiaxial() -> (Film, f64) {
    let film = Film::unconstrained(Material::NeoHookean, Closure::Equibiaxial { dead_load: 0.0 }).unwrap();
    let ec = Branch::of(&film).unwrap().onset().unwrap().e_c;
    (film, ec)
}

/// The homogeneous state at `e` plus uniform noise in [-amp, amp] (ChaCha8, fixed seed).
fn noisy(film: &Film, e: f64, n: [usize; 2], amp: f64, seed: u64) -> Vec<f64> {
    let l3 = film.homogeneous_lambda3(e).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n[0] * n[1])
        .map(|_| l3 + amp * (2.0 * rng.gen::<f64>() - 1.0))
        .collect()
}

fn stepper(film: Film, beta: f64, grid: &Grid, voltage: Voltage, u0: &[f64], scheme: &str, step: StepSize) -> Stepper {
    common::stepper(Flow::new(film, beta, grid.clone()), scheme, voltage, u0, step)
}

// ---------------------------------------------------------------------------------------------
// energy stability

/// Per-step outputs first, then every `SPARSE_EVERY` steps.
const DENSE_OUTPUTS: usize = 20;
const SPARSE_OUTPUTS: usize = 60;
const SPARSE_EVERY: f64 = 5.0;

/// The energy at t = 0 and at every output time of a fixed-dt Euler run at constant `e`.
fn euler_energies(film: Film, beta: f64, e: f64, dt: f64) -> Vec<f64> {
    let n = [32, 32];
    // spacing 1/4 of a thickness: above E_c the beta = 0 film has unstable modes out to the
    // grid's corner, and the beta > 0 films have their fastest mode resolved
    let grid = Grid::new(n, [8.0, 8.0]).unwrap();
    let u0 = noisy(&film, e, n, 1e-2, 7);
    let mut st = stepper(
        film,
        beta,
        &grid,
        Voltage::constant(e).unwrap(),
        &u0,
        "euler",
        StepSize::Fixed(dt),
    );
    let mut energy = vec![st.evaluation().energy.unwrap()];
    let mut t = 0.0;
    for k in 0..DENSE_OUTPUTS + SPARSE_OUTPUTS {
        t += if k < DENSE_OUTPUTS { dt } else { SPARSE_EVERY * dt };
        let how = st.advance_to(t, true, 0.0).unwrap();
        energy.push(st.evaluation().energy.unwrap());
        if how != Advance::Reached {
            break;
        }
    }
    energy
}

#[test]
fn euler_never_increases_the_energy_at_fixed_field() {
    let (iso, ec) = constrained(1.0);
    let (aniso, ec_aniso) = constrained(1.5);
    let (eq, ec_eq) = equibiaxial();
    // (film, beta, E, what); the beta > 0 film above E_c has its unstable band inside the grid:
    // onset at a = -sqrt(2 beta phi'') = -0.062 < a(1.2 E_c) = -0.087, fastest |k| = 9.3 < k_Nyquist
    let cases = [
        (iso, 0.0, 0.9 * ec, "constrained, below E_c, beta = 0"),
        (iso, 1e-3, 0.9 * ec, "constrained, below E_c, beta > 0"),
        (iso, 0.0, 1.2 * ec, "constrained, above E_c, beta = 0"),
        (iso, 5e-4, 1.2 * ec, "constrained, above E_c, beta > 0"),
        (
            aniso,
            0.0,
            1.2 * ec_aniso,
            "constrained lambda1 = 1.5, above E_c, beta = 0",
        ),
        (eq, 0.0, 0.9 * ec_eq, "unconstrained equibiaxial, below onset, beta = 0"),
    ];
    let mut failures = Vec::new();
    for (film, beta, e, what) in cases {
        for dt in [1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0] {
            let energy = euler_energies(film, beta, e, dt);
            let released = energy[0] - energy[energy.len() - 1];
            if released.is_nan() || released <= 0.0 {
                failures.push(format!("{what}, dt {dt}: released {released:.3e}, no energy released"));
            }
            for (k, w) in energy.windows(2).enumerate() {
                if w[1] > w[0] + 1e-12 * w[0].abs() {
                    failures.push(format!(
                        "{what}, dt {dt}: energy rose from {:.12e} to {:.12e} at output {}",
                        w[0],
                        w[1],
                        k + 1
                    ));
                    break;
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "the stabilised Euler scheme raised the energy in {} runs:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Mean over the grid of f g for two real fields given by their half spectra (Parseval).
fn mean_product(grid: &Grid, f: &[Complex64], g: &[Complex64]) -> f64 {
    let ny = grid.n[1];
    let n = grid.len() as f64;
    let mut sum = 0.0;
    for (m1, (fr, gr)) in f.chunks(ny).zip(g.chunks(ny)).enumerate() {
        let w = grid.half_weight(m1);
        sum += w * fr.iter().zip(gr).map(|(a, b)| (a * b.conj()).re).sum::<f64>();
    }
    sum / (n * n)
}

#[test]
fn flow_is_the_gradient_of_the_discrete_energy() {
    let (iso, ec) = constrained(1.0);
    let (aniso, ec_aniso) = constrained(1.5);
    let (eq, ec_eq) = equibiaxial();
    let cases = [
        (iso, 0.0, 1.2 * ec, [32, 1], "constrained 1D"),
        (iso, 5e-4, 1.2 * ec, [16, 16], "constrained isotropic 2D, beta > 0"),
        (aniso, 0.0, 1.2 * ec_aniso, [16, 16], "constrained anisotropic 2D"),
        (
            eq,
            1e-3,
            0.9 * ec_eq,
            [16, 16],
            "unconstrained equibiaxial 2D, beta > 0",
        ),
    ];
    let mut failures = Vec::new();
    for (film, beta, e, n, what) in cases {
        let grid = Grid::new(n, [4.0, if n[1] > 1 { 4.0 } else { 1.0 }]).unwrap();
        let ns = grid.nc() * n[1];
        let mut flow = Flow::new(film, beta, grid.clone());
        let u = noisy(&film, e, n, 1e-2, 11);
        let v: Vec<f64> = noisy(&film, e, n, 1.0, 12).iter().map(|x| x - 1.0).collect();
        let (mut u_hat, mut v_hat, mut g_hat) = (
            vec![Complex64::default(); ns],
            vec![Complex64::default(); ns],
            vec![Complex64::default(); ns],
        );
        flow.forward_copy(&u, &mut u_hat);
        flow.forward_copy(&v, &mut v_hat);
        flow.evaluate_stage(&u_hat, e, &mut g_hat).unwrap();
        // the full gradient: G^ + 2 beta |k|^4 u^ (k^2 with the Nyquist modes kept, as in Lambda)
        for m1 in 0..grid.nc() {
            for m2 in 0..n[1] {
                let q = grid.k1sq[m1] + grid.k2sq[m2];
                g_hat[m1 * n[1] + m2] += u_hat[m1 * n[1] + m2] * (2.0 * beta * q * q);
            }
        }
        let analytic = mean_product(&grid, &g_hat, &v_hat);
        let h = 1e-5;
        let mut energy_at = |s: f64| {
            let w: Vec<f64> = u.iter().zip(&v).map(|(a, b)| a + s * b).collect();
            let mut w_hat = vec![Complex64::default(); ns];
            let mut scratch = vec![Complex64::default(); ns];
            flow.forward_copy(&w, &mut w_hat);
            flow.evaluate(&w_hat, e, &mut scratch, true).unwrap().energy.unwrap()
        };
        let fd = (energy_at(h) - energy_at(-h)) / (2.0 * h);
        println!("{what}: d Psi[v] by differences {fd:.10e}, by G {analytic:.10e}");
        if (fd - analytic).abs() > 1e-6 * fd.abs() {
            failures.push(format!(
                "{what}: d Psi[v] = {fd:.10e} by differences, mean(G v) = {analytic:.10e}"
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "G is not the gradient of the discrete energy the stepper reports:\n{}",
        failures.join("\n")
    );
}

// ---------------------------------------------------------------------------------------------
// convergence orders

/// A smooth, nonlinear, non-autonomous problem: a 1D constrained film (N = 32, L = 10) with E
/// ramping linearly from 0.5 E_c to 0.9 E_c over [0, t_end], starting from the homogeneous state
/// at E(0) plus three modes of amplitude 1e-2. Returns lambda3 at t_end, accepted and rejected steps.
fn ramp_run(scheme: &str, step: StepSize) -> (Vec<f64>, u64, u64) {
    let (film, ec) = constrained(1.0);
    let t_end = T_END;
    let grid = Grid::new([32, 1], [10.0, 1.0]).unwrap();
    let voltage = Voltage::new(vec![(0.0, 0.5 * ec), (t_end, 0.9 * ec)]).unwrap();
    let l3 = film.homogeneous_lambda3(voltage.at(0.0)).unwrap();
    let u0: Vec<f64> = (0..32)
        .map(|i| {
            let x = 2.0 * std::f64::consts::PI * i as f64 / 32.0;
            l3 + 1e-2 * (x.cos() + 0.7 * (2.0 * x + 0.3).sin() + 0.5 * (3.0 * x + 1.0).cos())
        })
        .collect();
    let mut st = stepper(film, 0.0, &grid, voltage, &u0, scheme, step);
    assert_eq!(st.advance_to(t_end, false, 0.0).unwrap(), Advance::Reached);
    assert_eq!(st.time(), t_end);
    (st.lambda3().iter().copied().collect(), st.steps(), st.rejected())
}

const T_END: f64 = 1.0;

/// Relative L2 distance of `a` from `b`.
fn rel_l2(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

/// Reference: ETDRK4 with 4096 steps (its error, extrapolated from the ladder, is ~1e-17:
/// round-off, ~1e-15, dominates; the smallest error fitted below is 1e-11), checked against an
/// independent scheme, ETDRK2 with 16384 steps (error ~3e-10 by its own ladder), so that a fault
/// in ETDRK4 cannot hide in the reference.
fn reference() -> Vec<f64> {
    let reference = ramp_run("etdrk4", StepSize::Fixed(T_END / 4096.0)).0;
    let independent = ramp_run("etdrk2", StepSize::Fixed(T_END / 16384.0)).0;
    let gap = rel_l2(&independent, &reference);
    println!("reference: ETDRK4 (4096 steps) vs ETDRK2 (16384 steps): {gap:.3e}");
    assert!(gap < 1e-9, "ETDRK4 and ETDRK2 references differ by {gap:.3e}");
    reference
}

/// Least-squares slope of log(err) against log(dt).
fn fitted_order(ladder: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = ladder.iter().map(|&(dt, e)| (dt.ln(), e.ln())).collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

#[test]
fn measured_orders_match_declared_orders() {
    let reference = reference();
    // step counts: the last three points of each ladder are in the asymptotic regime (local orders
    // log2(e(2 dt) / e(dt)) within 0.1 of p) and far above round-off (etdrk4: 2e-9 .. 1e-11)
    let ladders: [(&str, [usize; 3]); 4] = [
        ("euler", [128, 256, 512]),
        ("sbdf2", [128, 256, 512]),
        ("etdrk2", [128, 256, 512]),
        ("etdrk4", [32, 64, 128]),
    ];
    let mut seen = Vec::new();
    for (name, counts) in ladders {
        let declared = lookup(name).unwrap().order;
        let ladder: Vec<(f64, f64)> = counts
            .iter()
            .map(|&c| {
                let dt = T_END / c as f64;
                (dt, rel_l2(&ramp_run(name, StepSize::Fixed(dt)).0, &reference))
            })
            .collect();
        let order = fitted_order(&ladder);
        let shown: Vec<String> = ladder.iter().map(|(dt, e)| format!("dt {dt:.3e}: {e:.3e}")).collect();
        println!("{name}: declared {declared}, measured {order:.4}; {}", shown.join(", "));
        assert!(
            ladder.iter().all(|&(_, e)| e > 1e-12),
            "{name}: errors reach round-off: {ladder:?}"
        );
        assert!(
            (order - declared as f64).abs() <= 0.15,
            "{name}: measured order {order:.4}, declared {declared}; ladder {ladder:?}"
        );
        seen.push(name);
    }
    assert_eq!(seen.len(), SCHEMES.len(), "every registered scheme is measured");
}

// ---------------------------------------------------------------------------------------------
// adaptive stepping

#[test]
fn adaptive_stepping_reaches_t_end_and_its_error_follows_the_tolerance() {
    let reference = reference();
    let mut runs = Vec::new();
    for tolerance in [1e-4, 1e-5, 1e-6] {
        // the first trial step, half the run, is far too large: the controller must reject it
        let step = StepSize::Adaptive {
            tolerance,
            initial: 0.5 * T_END,
        };
        let (u, steps, rejected) = ramp_run("etdrk2", step);
        let err = rel_l2(&u, &reference);
        println!("tolerance {tolerance:e}: error {err:.3e}, steps {steps}, rejected {rejected}");
        assert!(
            rejected >= 1,
            "tolerance {tolerance}: the oversize first step was accepted"
        );
        assert!(
            rejected < steps / 4,
            "tolerance {tolerance}: {rejected} rejections in {steps} steps"
        );
        assert!(
            err < tolerance,
            "tolerance {tolerance}: global error {err:.3e} exceeds it"
        );
        runs.push((tolerance, err, steps));
    }
    let (first, last) = (runs[0], runs[runs.len() - 1]);
    assert!(
        first.1 / last.1 >= 10.0,
        "tolerance {} -> {}: error only fell from {:.3e} to {:.3e}",
        first.0,
        last.0,
        first.1,
        last.1
    );
    // the embedded ETD1 estimate is a local error ~ dt^2: steps grow like tolerance^(-1/2),
    // i.e. by sqrt(10) = 3.16 per decade
    for w in runs.windows(2) {
        let growth = w[1].2 as f64 / w[0].2 as f64;
        assert!(
            (2.5..=4.0).contains(&growth),
            "steps grew {growth:.2}x for a decade of tolerance ({} -> {})",
            w[0].2,
            w[1].2
        );
    }
}
