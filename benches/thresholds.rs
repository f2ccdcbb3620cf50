//! Threshold benchmarks (results and machine in BENCHMARKS.md).
//!
//! - `ec_single`: one E_c evaluation: the incompressible formula (4.1) directly and through
//!   `constrained_onset`, and (for information, no target) the self-consistent compressible root
//!   of MODEL 4 with kappa = 1000. Target: under 1 microsecond for the incompressible evaluation.
//! - `fig4_set`: the data of the paper's Fig. 4: Arruda-Boyce n = 2..7 times 1000 uniaxial
//!   pre-stretches in [1, 6] through `ec_uniaxial_creasing`. Target: under 10 ms on one core.
//! - `unconstrained_onset`: `Branch::onset` of the neo-Hookean equibiaxial film without dead load
//!   (unloaded stretch, crossing with the E_c curve, Hessian peak). No target.
//!
//! Run with `cargo bench --bench thresholds`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use thinning::model::{constrained_onset, ec_incompressible, ec_uniaxial_creasing, Branch, Closure, Material};

/// Uniaxial pre-stretch of the single evaluations: lambda1 = 2, lambda2 = 2^(-1/2).
const LAMBDA1: f64 = 2.0;
const LAMBDA2: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Number of stretches per material of the Fig. 4 set, and their range.
const FIG4_POINTS: usize = 1000;
const FIG4_RANGE: (f64, f64) = (1.0, 6.0);

fn ec_single(c: &mut Criterion) {
    let ab = Material::arruda_boyce(4.0).unwrap();
    let nh = Material::NeoHookean;
    let mut g = c.benchmark_group("ec_single");
    g.bench_function("ec_incompressible/neo-hookean", |b| {
        b.iter(|| ec_incompressible(black_box(&nh), black_box(LAMBDA1), black_box(LAMBDA2)).unwrap())
    });
    g.bench_function("ec_incompressible/arruda-boyce:n=4", |b| {
        b.iter(|| ec_incompressible(black_box(&ab), black_box(LAMBDA1), black_box(LAMBDA2)).unwrap())
    });
    g.bench_function("constrained_onset/incompressible/arruda-boyce:n=4", |b| {
        b.iter(|| constrained_onset(black_box(&ab), black_box(LAMBDA1), black_box(LAMBDA2), None).unwrap())
    });
    g.bench_function("constrained_onset/kappa=1000/arruda-boyce:n=4", |b| {
        b.iter(|| constrained_onset(black_box(&ab), black_box(LAMBDA1), black_box(LAMBDA2), Some(1000.0)).unwrap())
    });
    g.finish();
}

fn fig4_set(c: &mut Criterion) {
    let (lo, hi) = FIG4_RANGE;
    let step = (hi - lo) / (FIG4_POINTS - 1) as f64;
    c.bench_function("fig4_set/arruda-boyce:n=2..7x1000", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for n in 2..=7 {
                let m = Material::arruda_boyce(black_box(n as f64)).unwrap();
                for k in 0..FIG4_POINTS {
                    sum += ec_uniaxial_creasing(&m, lo + step * k as f64).unwrap();
                }
            }
            sum
        })
    });
}

fn unconstrained_onset(c: &mut Criterion) {
    let branch = Branch::new(Material::NeoHookean, Closure::Equibiaxial { dead_load: 0.0 }).unwrap();
    c.bench_function("unconstrained_onset/neo-hookean/equibiaxial:s=0", |b| {
        b.iter(|| black_box(&branch).onset().unwrap())
    });
}

criterion_group!(benches, ec_single, fig4_set, unconstrained_onset);
criterion_main!(benches);
