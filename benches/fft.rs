//! The 2D real transform pair (r2c + c2r, f64) of every strategy at N = 64..1024 on 1 and 2
//! threads (and FFTW with `--features fftw`). Throughput is in flops: criterion's "elem/s" reads
//! as flop/s at 2 x 2.5 N^2 log2(N^2) per pair. Plans are made inside the pool they run in.
//!
//! `cargo bench --bench fft [-- FILTER]`; `thinning bench fft` prints the same comparison in
//! seconds without criterion.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use thinning::study::fft_timing::{default_subjects, flops_per_pair, Planned};

const SIZES: [usize; 5] = [64, 128, 256, 512, 1024];
const THREADS: [usize; 2] = [1, 2];

fn pair(c: &mut Criterion) {
    for threads in THREADS {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut group = c.benchmark_group(format!("pair/{threads}t"));
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(200))
            .measurement_time(Duration::from_millis(600));
        for n in SIZES {
            group.throughput(Throughput::Elements(flops_per_pair(n, n) as u64));
            for subject in default_subjects() {
                // planned once, outside the samples (criterion calls the closure once per sample)
                let mut p = pool.install(|| Planned::new(subject, n));
                group.bench_with_input(BenchmarkId::new(subject.label(), n), &n, |b, _| {
                    pool.install(|| b.iter(|| p.pair()))
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, pair);
criterion_main!(benches);
