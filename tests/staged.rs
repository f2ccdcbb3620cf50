//! The evaluation in the transforms' stages ([`Skips::separate_passes`]) against the same
//! evaluation with each transform on its own between separate passes, for every solver kernel,
//! on even and odd nx, one-dimensional grids, sizes around the kernels' switches in
//! [`Strategy::fastest_for`], blocks larger than a part's rows, and 1, 2 and 3 threads: G^ and
//! the bounds bit for bit where the staged transforms are the separate ones (`packed`, and every
//! kernel that does not stage), to round-off where `transposed` shares the column transforms of
//! the derivative pair ([`thinning::engine::fft::Stages`]); the energy to round-off (its sum runs
//! in another order).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex64;
use thinning::engine::fft::{Kernel, Strategy};
use thinning::engine::{Evaluation, Flow, Grid, Skips};
use thinning::model::{Film, Material};

const E: f64 = 0.7;

/// A flow on `n` with `strategy`, staged or not, planned in the current pool.
fn flow(film: Film, n: [usize; 2], strategy: Strategy, staged: bool) -> Flow {
    let grid = Grid::new(n, [n[0] as f64 / 4.0, n[1] as f64 / 4.0]).unwrap();
    let skips = Skips {
        separate_passes: staged,
        ..Skips::default()
    };
    Flow::with(film, 1e-3, grid, strategy, skips)
}

/// The spectrum of noise of amplitude 2e-2 about the homogeneous state (seeded by the size).
fn state(flow: &mut Flow) -> Vec<Complex64> {
    let n = flow.grid().n;
    let l3 = flow.film().homogeneous_lambda3(E).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64((n[0] * 1000 + n[1]) as u64);
    let u: Vec<f64> = (0..n[0] * n[1])
        .map(|_| l3 + 2e-2 * (2.0 * rng.gen::<f64>() - 1.0))
        .collect();
    let mut u_hat = vec![Complex64::default(); flow.grid().nc() * n[1]];
    flow.forward_copy(&u, &mut u_hat);
    u_hat
}

/// G^ and the evaluation of `flow` at the state `u_hat`, with the energy: first G^ alone as a
/// scheme's inner stage takes it (no bounds), then the full evaluation twice, each on the
/// buffers the one before left; the three G^ are checked to be the same bit for bit.
fn evaluate(flow: &mut Flow, u_hat: &[Complex64]) -> (Vec<Complex64>, Evaluation) {
    let mut g_stage = vec![Complex64::default(); u_hat.len()];
    flow.evaluate_stage(u_hat, E, &mut g_stage).unwrap();
    let mut g_hat = vec![Complex64::default(); u_hat.len()];
    let first = flow.evaluate(u_hat, E, &mut g_hat, true).unwrap();
    assert_eq!(bits(&g_stage), bits(&g_hat), "the inner stage's G^");
    let mut g_again = vec![Complex64::default(); u_hat.len()];
    let again = flow.evaluate(u_hat, E, &mut g_again, true).unwrap();
    assert_eq!(bits(&g_again), bits(&g_hat), "G^ evaluated again");
    assert_eq!(first.bounds, again.bounds);
    (g_hat, again)
}

fn bits(g: &[Complex64]) -> Vec<(u64, u64)> {
    g.iter().map(|c| (c.re.to_bits(), c.im.to_bits())).collect()
}

/// Largest |a - b| over the largest |a|.
fn relative(a: &[Complex64], b: &[Complex64]) -> f64 {
    let worst = a.iter().zip(b).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max);
    worst / a.iter().map(|x| x.norm()).fold(0.0, f64::max)
}

/// Staged and separate evaluations of `film` on `n` with `strategy` in a pool of `threads`:
/// the same G^ and bounds, bit for bit unless the staged `transposed` kernel shares the column
/// transforms (then G^ within 1e-14 of its largest mode, each bound within 1e-14 relative),
/// energies within 1e-14 relative. Returns whether the staged flow ran staged.
fn compare(film: Film, n: [usize; 2], strategy: Strategy, threads: usize) -> bool {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut separate = flow(film, n, strategy, false);
        let mut staged = flow(film, n, strategy, true);
        assert!(!separate.staged());
        let u_hat = state(&mut separate);
        let (g_sep, ev_sep) = evaluate(&mut separate, &u_hat);
        let (g_st, ev_st) = evaluate(&mut staged, &u_hat);
        let label = format!("{strategy} {n:?} {threads} threads");
        assert!(g_sep.iter().any(|c| c.norm() > 1e-8), "{label}: G^ is not zero");
        if staged.staged() && strategy.kernel == Kernel::Transposed {
            let err = relative(&g_sep, &g_st);
            assert!(err < 1e-14, "{label}: G^ differs by {err:e} of its largest mode");
            let (a, b) = (ev_sep.bounds, ev_st.bounds);
            for (x, y) in [
                (a.s_need, b.s_need),
                (a.a1_need, b.a1_need),
                (a.a2_need, b.a2_need),
                (a.min_u, b.min_u),
                (a.max_u, b.max_u),
            ] {
                assert!((x - y).abs() <= 1e-14 * x.abs(), "{label}: bounds {a:?} vs {b:?}");
            }
        } else {
            assert!(bits(&g_sep) == bits(&g_st), "{label}: G^ differs");
            assert_eq!(ev_sep.bounds, ev_st.bounds, "{label}: bounds");
        }
        let (a, b) = (ev_sep.energy.unwrap(), ev_st.energy.unwrap());
        assert!((a - b).abs() <= 1e-14 * a.abs(), "{label}: energy {a} vs {b}");
        staged.staged()
    })
}

fn films() -> [Film; 2] {
    [
        // a2 != a1: the D2 flux matters
        Film::constrained(Material::arruda_boyce(3.0).unwrap(), 1.3, 0.8, 2.0).unwrap(),
        // equal coefficients (the shortcut of the pointwise pass)
        Film::constrained(Material::NeoHookean, 1.0, 1.0, 2.0).unwrap(),
    ]
}

#[test]
fn staged_evaluation_gives_the_separate_passes() {
    let strategies = [
        Strategy::new(Kernel::Transposed),
        Strategy::new(Kernel::Transposed).with_block(5),
        Strategy::new(Kernel::Transposed).with_block(64).serial(),
        Strategy::new(Kernel::Packed),
        Strategy::new(Kernel::Packed).with_block(3),
        Strategy::new(Kernel::Packed).with_block(16).serial(),
        Strategy::new(Kernel::Strided),
    ];
    let grids = [
        [8, 6],
        [7, 5],
        [34, 21],
        [6, 40],
        [4, 9],
        [2, 3],
        // fewer field rows than threads: empty parts in the middle pass
        [8, 2],
        [16, 1],
        [5, 1],
        [33, 32],
    ];
    for film in films() {
        for strategy in strategies {
            for n in grids {
                for threads in [1, 2, 3] {
                    let ran_staged = compare(film, n, strategy, threads);
                    // where the kernels stage: transposed on 2D grids, packed with even nx
                    let stages = n[1] > 1
                        && match strategy.kernel {
                            Kernel::Transposed => true,
                            Kernel::Packed => n[0] % 2 == 0,
                            _ => false,
                        };
                    assert_eq!(ran_staged, stages, "{strategy} {n:?}");
                }
            }
        }
    }
}

/// Around the switch of [`Strategy::fastest_for`] (64^2) and the former ones (128^2, 256^2) with its default
/// strategies and the other solver kernels, on 1 and 2 threads.
#[test]
fn staged_evaluation_agrees_at_the_default_sizes() {
    let film = films()[0];
    for n in [
        [64, 64],
        [66, 64],
        [128, 128],
        [130, 128],
        [256, 256],
        [258, 256],
        [255, 256],
    ] {
        for threads in [1, 2] {
            let default = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| Strategy::fastest_for(n[0], n[1]));
            for strategy in [
                default,
                Strategy::new(Kernel::Transposed),
                Strategy::new(Kernel::Packed),
            ] {
                let stages = match strategy.kernel {
                    Kernel::Transposed => true,
                    Kernel::Packed => n[0] % 2 == 0,
                    _ => false,
                };
                assert_eq!(compare(film, n, strategy, threads), stages, "{strategy} {n:?}");
            }
        }
    }
}

/// A point outside the film's domain (lambda3 < 0) in the last part's rows makes the staged
/// evaluation an error, as the separate passes; the next evaluation of a good state on the same
/// flow gives what a fresh flow gives, bit for bit (no part's result of the failed one is left).
#[test]
fn a_point_outside_the_domain_fails_the_staged_evaluation_and_leaves_nothing_behind() {
    let film = films()[0];
    let n = [16, 12];
    for kernel in [Kernel::Transposed, Kernel::Packed] {
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let strategy = Strategy::new(kernel);
                let mut used = flow(film, n, strategy, true);
                let mut fresh = flow(film, n, strategy, true);
                assert!(used.staged());
                let good = state(&mut used);
                let l3 = film.homogeneous_lambda3(E).unwrap();
                let mut u = vec![l3; n[0] * n[1]];
                u[n[0] * n[1] - 3] = -0.5;
                let mut bad = vec![Complex64::default(); good.len()];
                used.forward_copy(&u, &mut bad);
                let mut g_hat = vec![Complex64::default(); good.len()];
                let label = format!("{strategy} {threads} threads");
                assert!(used.evaluate(&bad, E, &mut g_hat, true).is_err(), "{label}: no error");
                assert!(
                    used.evaluate_stage(&bad, E, &mut g_hat).is_err(),
                    "{label}: no stage error"
                );
                let mut separate = flow(film, n, strategy, false);
                let failed = separate.evaluate_stage(&bad, E, &mut g_hat).is_err();
                assert!(failed, "{label}: no stage error with separate passes");
                let (g_used, ev_used) = evaluate(&mut used, &good);
                let (g_fresh, ev_fresh) = evaluate(&mut fresh, &good);
                assert!(bits(&g_used) == bits(&g_fresh), "{label}: G^ differs after the failure");
                assert_eq!(ev_used, ev_fresh, "{label}");
            });
        }
    }
}
