//! Below E_c the homogeneous state is the unique minimiser; above E_c with beta = 0 there is no
//! bounded minimiser (docs/model.md section 5; equation numbers are that document's), shown
//! three ways:
//!
//! 1. runs: below E_c noise decays on every grid, as linear theory (5.2) says;
//! 2. runs: above E_c the energy released by a fixed time grows at least 3x per doubling of N,
//!    the film's energy falls below the homogeneous state's (impossible below E_c), and the
//!    release is the linear-theory value on every grid. The second statement is the one that
//!    separates the two sides of E_c: white noise of a fixed pointwise size carries more gradient
//!    energy on a finer grid, so below E_c too the release grows with N (about 4.5x per doubling
//!    here), but there it is bounded by the noise's own energy and the film stays above the
//!    homogeneous state. In this pre-runaway (linear) regime the release above E_c grows much
//!    faster than 4x per doubling, because the fastest growth rate grows like N^2;
//! 3. linear algebra (faer): the smallest eigenvalue of the discrete second variation of Psi at the
//!    homogeneous state is positive and the same on every grid below E_c, negative above, falling
//!    without bound (about 4x per doubling of N) when beta = 0, and bounded again when beta > 0.
//!
//! Film: constrained, neo-Hookean, lambda1 = lambda2 = 1, kappa = 2 (phi'' = 3.6 .. 3.7 near
//! E_c, a = +0.018 at 0.95 E_c, -0.019 at 1.05 E_c).

use std::f64::consts::PI;

use crate::common;
use faer::{Mat, Side};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex64;
use thinning::diagnostics::amplitude;
use thinning::engine::{Advance, Flow, Grid, StepSize, Stepper};
use thinning::model::{constrained_onset, Density, Film, Material};
use thinning::protocol::Voltage;

const KAPPA: f64 = 2.0;
/// Period of the 1D grids: even N = 32 resolves strongly unstable modes at 1.05 E_c
/// (2 |a| k^2 > phi'' for k > 9.8; k = 15.7 at m = 15).
const LENGTH: f64 = 6.0;

fn film() -> (Film, f64) {
    let m = Material::NeoHookean;
    let ec = constrained_onset(&m, 1.0, 1.0, Some(KAPPA)).unwrap().e_c;
    (Film::constrained(m, 1.0, 1.0, KAPPA).unwrap(), ec)
}

/// lambda3^0(E) and phi, a1, a2 there.
fn homogeneous(film: &Film, e: f64) -> (f64, Density) {
    let l3 = film.homogeneous_lambda3(e).unwrap();
    (l3, film.density(l3, e).unwrap())
}

fn stepper(film: Film, grid: &Grid, e: f64, u0: &[f64], dt: f64) -> Stepper {
    let voltage = Voltage::constant(e).unwrap();
    common::stepper(
        Flow::new(film, 0.0, grid.clone()),
        "etdrk4",
        voltage,
        u0,
        StepSize::Fixed(dt),
    )
}

// ---------------------------------------------------------------------------------------------
// 1. below E_c noise decays

/// RMS of lambda3 - mean at time t by linear theory: every mode of the initial (unnormalised,
/// half) spectrum decays like exp(-h t), h = phi'' + 2 a1 k1^2 + 2 a2 k2^2 with the discrete
/// first-derivative wavenumbers of the flow (zero at Nyquist; beta = 0 here).
fn linear_amplitude(grid: &Grid, d: &Density, spectrum: &[Complex64], t: f64) -> f64 {
    let ny = grid.n[1];
    let mut sum = 0.0;
    for (m1, row) in spectrum.chunks(ny).enumerate() {
        for (m2, c) in row.iter().enumerate() {
            if m1 == 0 && m2 == 0 {
                continue;
            }
            let (p1, p2) = (grid.k1[m1] * grid.k1[m1], grid.k2[m2] * grid.k2[m2]);
            let h = d.phi.dd + 2.0 * d.a1.v * p1 + 2.0 * d.a2.v * p2;
            sum += grid.half_weight(m1) * c.norm_sqr() * (-2.0 * h * t).exp();
        }
    }
    sum.sqrt() / grid.len() as f64
}

#[test]
fn below_threshold_noise_decays_on_every_grid() {
    let (film, ec) = film();
    let e = 0.95 * ec;
    let (l3, d) = homogeneous(&film, e);
    assert!(d.phi.dd > 0.0 && d.a1.v > 0.0, "0.95 E_c must be stable: {d:?}");
    let t_end = 2.5;
    for n in [32, 64, 128] {
        let grid = Grid::new([n, n], [16.0, 16.0]).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
        let u0: Vec<f64> = (0..n * n).map(|_| l3 + 1e-4 * (2.0 * rng.gen::<f64>() - 1.0)).collect();
        let mut st = stepper(film, &grid, e, &u0, 0.01);
        let start = amplitude(&grid, st.spectrum());
        let predicted = linear_amplitude(&grid, &d, st.spectrum(), t_end);
        let mean0 = st.spectrum()[0].re / (n * n) as f64;
        assert_eq!(st.advance_to(t_end, true, 0.0).unwrap(), Advance::Reached);
        let end = amplitude(&grid, st.spectrum());
        let mean = st.spectrum()[0].re / (n * n) as f64;
        // every mode decays at least at the rate phi'' (a > 0, beta = 0): the mean too
        let bound = (-d.phi.dd * t_end).exp();
        println!(
            "N = {n}: amplitude {start:.3e} -> {end:.3e} (linear theory {predicted:.3e}), ratio {:.3e}; \
             mean - lambda3^0 {:.1e} -> {:.1e}",
            end / start,
            mean0 - l3,
            mean - l3
        );
        assert!(
            end < 1e-3 * start,
            "N = {n}: amplitude only fell from {start:.3e} to {end:.3e}"
        );
        // nonlinear corrections are O(noise) = 1e-4 per e-fold
        assert!(
            (end - predicted).abs() <= 0.01 * predicted,
            "N = {n}: amplitude {end:.6e}, linear theory {predicted:.6e}"
        );
        assert!(
            (mean - l3).abs() <= 1.01 * bound * (mean0 - l3).abs() + 1e-12,
            "N = {n}: the mean {mean} does not relax to the homogeneous state {l3}"
        );
        // the flow's energy is summed from the closed forms, the minimiser's from the jets:
        // the two agree to round-off, a few ulps of phi
        let energy = st.evaluation().energy.unwrap();
        assert!(
            energy >= d.phi.v - 8.0 * f64::EPSILON * d.phi.v.abs(),
            "N = {n}: energy {energy:e} below the minimiser's {:e}",
            d.phi.v
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 2. above E_c the released energy grows with N

/// Grid modes seeded by the initial noise: 1 <= m < N/2, each a cosine of energy h A^2 / 4. The
/// Nyquist mode (a standing (-1)^j pattern, D1 zero there) is left out; that the flow and the
/// energy agree on it is checked in tests/schemes.rs (gradient check).
fn seeded_modes(n: usize) -> std::ops::Range<usize> {
    1..n / 2
}

/// lambda3^0 + white noise of RMS `rms`: every seeded mode with the same amplitude A and a
/// random phase (fixed seed), so the noise has the same pointwise size on every grid.
fn white_noise(l3: f64, n: usize, rms: f64, seed: u64) -> (Vec<f64>, f64) {
    let modes = seeded_modes(n).len() as f64;
    let amp = rms * (2.0 / modes).sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let phases: Vec<f64> = seeded_modes(n).map(|_| 2.0 * PI * rng.gen::<f64>()).collect();
    let u = (0..n)
        .map(|j| {
            let x = 2.0 * PI * j as f64 / n as f64;
            l3 + seeded_modes(n)
                .zip(&phases)
                .map(|(m, p)| amp * (m as f64 * x + p).cos())
                .sum::<f64>()
        })
        .collect();
    (u, amp)
}

/// The release Psi(0) - Psi(t) of linear theory for modes of amplitude A and rates
/// h(k) = phi'' + 2 a k^2 (the energy of A cos(k x) is h A^2 / 4 and decays like exp(-2 h t)).
fn linear_release(d: &Density, length: f64, n: usize, amp: f64, t: f64) -> f64 {
    seeded_modes(n)
        .map(|m| {
            let k = 2.0 * PI * m as f64 / length;
            let h = d.phi.dd + 2.0 * d.a1.v * k * k;
            h * amp * amp / 4.0 * (1.0 - (-2.0 * h * t).exp())
        })
        .sum()
}

#[test]
fn above_threshold_the_energy_released_grows_with_the_grid() {
    let (film, ec) = film();
    let length = LENGTH;
    // before runaway: by t_fix the fastest mode of N = 128 has grown ~10x, to an amplitude ~1e-4;
    // N = 32 has had just enough time for its unstable modes to outweigh the decay of the rest
    let t_fix = 0.03;
    let rms = 1e-5;
    let mut released = Vec::new();
    for ratio in [1.05, 0.95] {
        let e = ratio * ec;
        let (l3, d) = homogeneous(&film, e);
        let mut row = Vec::new();
        for n in [32, 64, 128] {
            let grid = Grid::new([n, 1], [length, 1.0]).unwrap();
            let (u0, amp) = white_noise(l3, n, rms, 5);
            let mut st = stepper(film, &grid, e, &u0, 1e-3);
            let psi0 = st.evaluation().energy.unwrap();
            assert_eq!(st.advance_to(t_fix, true, 0.0).unwrap(), Advance::Reached);
            let psi = st.evaluation().energy.unwrap();
            let (r, theory) = (psi0 - psi, linear_release(&d, length, n, amp, t_fix));
            let below_homogeneous = d.phi.v - psi;
            println!(
                "E = {ratio} E_c, N = {n}: released {r:.4e} (linear theory {theory:.4e}), \
                 Psi_hom - Psi = {below_homogeneous:.3e}, min lambda3 {:.6}",
                st.evaluation().bounds.min_u
            );
            assert!(
                (r - theory).abs() <= 0.01 * theory.abs(),
                "E = {ratio} E_c, N = {n}: released {r:.6e}, linear theory {theory:.6e}"
            );
            if ratio > 1.0 {
                assert!(
                    below_homogeneous > 0.0,
                    "N = {n}: the film did not go below the homogeneous energy"
                );
            } else {
                assert!(
                    below_homogeneous < 0.0,
                    "N = {n}: below E_c the film went below the minimiser"
                );
            }
            row.push(r);
        }
        released.push(row);
    }
    let above = &released[0];
    for w in above.windows(2) {
        assert!(
            w[1] >= 3.0 * w[0],
            "released energy grew only {:.2}x per doubling: {above:?}",
            w[1] / w[0]
        );
    }
    println!(
        "ratios per doubling above E_c: {:.3e}, {:.3e}; below E_c (white noise has more energy on finer grids, \
         but the film never goes below the homogeneous state): {:.2}, {:.2}",
        above[1] / above[0],
        above[2] / above[1],
        released[1][1] / released[1][0],
        released[1][2] / released[1][1]
    );
}

// ---------------------------------------------------------------------------------------------
// 3. the discrete second variation, by dense linear algebra

/// The spectral differentiation matrices of a periodic grid of N points on [0, L) in the
/// convention of src/engine/grid.rs: `d1` differentiates with the Nyquist mode's first derivative
/// set to zero (a real antisymmetric matrix), `d2` is the second derivative with the Nyquist mode
/// keeping -k^2 (symmetric). Both are circulant: entry (i, j) depends on i - j mod N.
fn differentiation_matrices(n: usize, length: f64) -> (Mat<f64>, Mat<f64>) {
    let nyquist = n / 2;
    let (mut c1, mut c2) = (vec![0.0; n], vec![0.0; n]);
    for (r, (c1, c2)) in c1.iter_mut().zip(c2.iter_mut()).enumerate() {
        let x = 2.0 * PI * r as f64 / n as f64;
        for m in 1..nyquist {
            let k = 2.0 * PI * m as f64 / length;
            // (1/N) sum over +-m of (i k)^p e^{i m x}
            *c1 -= 2.0 * k * (m as f64 * x).sin() / n as f64;
            *c2 -= 2.0 * k * k * (m as f64 * x).cos() / n as f64;
        }
        let kn = 2.0 * PI * nyquist as f64 / length;
        *c2 -= kn * kn * if r % 2 == 0 { 1.0 } else { -1.0 } / n as f64;
    }
    let at = |c: &[f64], i: usize, j: usize| c[(i + n - j) % n];
    (
        Mat::from_fn(n, n, |i, j| at(&c1, i, j)),
        Mat::from_fn(n, n, |i, j| at(&c2, i, j)),
    )
}

/// The second variation of the discrete energy Psi_N(u) = mean(phi(u) + a(u) (D1 u)^2 + beta (D2 u)^2)
/// (what src/engine/flow.rs evaluates, on a 1D grid) at a homogeneous state, as the matrix of the
/// quadratic form in the mean inner product <v, w> = mean(v w): N times the Hessian,
/// phi'' I + 2 a D1^T D1 + 2 beta D2^T D2. Its eigenvalues are those of sigma(k) of (5.2), negated,
/// on the grid: phi'' + 2 a k^2 + 2 beta k^4 (with k = 0 in the a-term at Nyquist).
fn second_variation(d: &Density, beta: f64, n: usize, length: f64) -> Mat<f64> {
    let (d1, d2) = differentiation_matrices(n, length);
    let d1td1 = d1.transpose() * &d1;
    let d2td2 = d2.transpose() * &d2;
    Mat::from_fn(n, n, |i, j| {
        let diag = if i == j { d.phi.dd } else { 0.0 };
        diag + 2.0 * d.a1.v * d1td1[(i, j)] + 2.0 * beta * d2td2[(i, j)]
    })
}

/// min over the grid's modes m = 0..N/2 of phi'' + 2 a k^2 + 2 beta k^4 (Nyquist: no a-term).
fn closed_form_minimum(d: &Density, beta: f64, n: usize, length: f64) -> f64 {
    (0..=n / 2)
        .map(|m| {
            let k = 2.0 * PI * m as f64 / length;
            let k_first = if m == n / 2 { 0.0 } else { k };
            d.phi.dd + 2.0 * d.a1.v * k_first * k_first + 2.0 * beta * k.powi(4)
        })
        .fold(f64::INFINITY, f64::min)
}

fn smallest_eigenvalue(h: &Mat<f64>) -> f64 {
    h.selfadjoint_eigenvalues(Side::Lower)
        .into_iter()
        .fold(f64::INFINITY, f64::min)
}

/// The matrix is the second variation of the energy the engine reports: for a random direction v,
/// (Psi(u0 + eps v) + Psi(u0 - eps v) - 2 Psi(u0)) / eps^2 = <v, H v>, with Psi from Flow::evaluate.
fn check_against_engine(film: &Film, e: f64, d: &Density, l3: f64, beta: f64, h: &Mat<f64>, length: f64) {
    let n = h.nrows();
    let grid = Grid::new([n, 1], [length, 1.0]).unwrap();
    let mut flow = Flow::new(*film, beta, grid.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let v: Vec<f64> = (0..n).map(|_| 2.0 * rng.gen::<f64>() - 1.0).collect();
    let eps = 1e-4;
    let mut psi = |s: f64| {
        let u: Vec<f64> = v.iter().map(|x| l3 + s * x).collect();
        let (mut u_hat, mut g_hat) = (
            vec![Complex64::default(); grid.nc()],
            vec![Complex64::default(); grid.nc()],
        );
        flow.forward_copy(&u, &mut u_hat);
        flow.evaluate(&u_hat, e, &mut g_hat, true).unwrap().energy.unwrap()
    };
    let fd = (psi(eps) + psi(-eps) - 2.0 * psi(0.0)) / (eps * eps);
    let quad: f64 = (0..n)
        .map(|i| v[i] * (0..n).map(|j| h[(i, j)] * v[j]).sum::<f64>())
        .sum::<f64>()
        / n as f64;
    assert!(
        (fd - quad).abs() <= 1e-4 * quad.abs(),
        "N = {n}: second difference of the engine's energy {fd:.8e}, <v, H v> = {quad:.8e} (phi {:?})",
        d.phi
    );
}

#[test]
fn smallest_eigenvalue_of_the_second_variation() {
    let (film, ec) = film();
    let length = LENGTH;
    let ns = [32, 64, 128, 256, 512];
    // (E / E_c, beta)
    // beta = 2e-5: unstable band at 1.05 E_c (|a| = 0.019 > sqrt(2 beta phi'') = 0.012), fastest
    // mode |k| = sqrt(-a / (2 beta)) = 22, i.e. m = 21 for L = 6: resolved from N = 64 on
    for (ratio, beta) in [(0.95, 0.0), (1.05, 0.0), (1.05, 2e-5)] {
        let e = ratio * ec;
        let (l3, d) = homogeneous(&film, e);
        let mut mins = Vec::new();
        for &n in &ns {
            let h = second_variation(&d, beta, n, length);
            if n <= 64 {
                check_against_engine(&film, e, &d, l3, beta, &h, length);
            }
            let lambda_min = smallest_eigenvalue(&h);
            let closed = closed_form_minimum(&d, beta, n, length);
            println!("E = {ratio} E_c, beta = {beta}, N = {n}: smallest eigenvalue {lambda_min:.12e} ({closed:.12e})");
            assert!(
                (lambda_min - closed).abs() <= 1e-10 * closed.abs().max(1.0),
                "N = {n}: eigen-solve {lambda_min:.15e}, closed form {closed:.15e}"
            );
            mins.push(lambda_min);
        }
        let same = |m: &[f64]| m.iter().all(|x| (x - m[0]).abs() <= 1e-8 * m[0].abs());
        if ratio < 1.0 {
            // the homogeneous mode (phi'') is the softest on every grid
            assert!(mins.iter().all(|&x| x > 0.0), "below E_c: {mins:?}");
            assert!(same(&mins), "below E_c the smallest eigenvalue depends on N: {mins:?}");
            assert!((mins[0] - d.phi.dd).abs() <= 1e-10 * d.phi.dd);
        } else if beta == 0.0 {
            assert!(mins.iter().all(|&x| x < 0.0), "above E_c: {mins:?}");
            for w in mins.windows(2) {
                assert!(
                    w[1] < 3.0 * w[0],
                    "doubling N multiplied the smallest eigenvalue by only {:.3}: {mins:?}",
                    w[1] / w[0]
                );
            }
        } else {
            // beta > 0: bounded below by phi'' - a^2 / (2 beta), the same on every grid that
            // resolves the fastest mode |k|^2 = -a / (2 beta)
            let floor = d.phi.dd - d.a1.v * d.a1.v / (2.0 * beta);
            assert!(
                mins.iter().all(|&x| x < 0.0 && x >= floor),
                "above E_c, beta > 0: {mins:?}, floor {floor}"
            );
            assert!(
                same(&mins[1..]),
                "beta > 0: the smallest eigenvalue depends on N: {mins:?}"
            );
            assert!(mins[0] >= mins[1], "the coarsest grid cannot go lower: {mins:?}");
        }
        let ratios: Vec<String> = mins.windows(2).map(|w| format!("{:.4}", w[1] / w[0])).collect();
        println!(
            "E = {ratio} E_c, beta = {beta}: ratios per doubling {}",
            ratios.join(", ")
        );
    }
}
