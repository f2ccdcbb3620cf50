//! The real transforms along X1 shared by every kernel: realfft r2c of each row of `nx` reals
//! into `nc = nx/2 + 1` modes, and c2r back. On one-dimensional grids (ny = 1) this is the
//! whole pair.

use std::sync::Arc;

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex64;

use super::split::{parts, split2};
use super::Pair;

/// r2c and c2r plans for rows of `nx` reals.
pub(super) struct Rows {
    nx: usize,
    nc: usize,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
}

impl Rows {
    pub(super) fn new(nx: usize) -> Self {
        let mut rp = RealFftPlanner::<f64>::new();
        Self {
            nx,
            nc: nx / 2 + 1,
            r2c: rp.plan_fft_forward(nx),
            c2r: rp.plan_fft_inverse(nx),
        }
    }

    /// Scratch (complex) that [`Rows::forward`] and [`Rows::inverse`] need.
    pub(super) fn scratch_len(&self) -> usize {
        self.r2c.get_scratch_len().max(self.c2r.get_scratch_len())
    }

    /// r2c of every row of `real` (`[rows, nx]`, destroyed) into `out` (`[rows, nc]`).
    pub(super) fn forward(&self, real: &mut [f64], out: &mut [Complex64], scratch: &mut [Complex64]) {
        for (i, o) in real.chunks_exact_mut(self.nx).zip(out.chunks_exact_mut(self.nc)) {
            self.r2c
                .process_with_scratch(i, o, scratch)
                .expect("row lengths fixed at planning");
        }
    }

    /// c2r of every row of `spec` (`[rows, nc]`, destroyed) into `real` (`[rows, nx]`). The
    /// imaginary parts of the m1 = 0 and Nyquist modes, round-off for a real field, are zeroed
    /// first (realfft requires it).
    pub(super) fn inverse(&self, spec: &mut [Complex64], real: &mut [f64], scratch: &mut [Complex64]) {
        let (nc, even) = (self.nc, self.nx.is_multiple_of(2));
        for (i, o) in spec.chunks_exact_mut(nc).zip(real.chunks_exact_mut(self.nx)) {
            i[0].im = 0.0;
            if even {
                i[nc - 1].im = 0.0;
            }
            self.c2r
                .process_with_scratch(i, o, scratch)
                .expect("row lengths fixed at planning");
        }
    }
}

/// The pair on a one-dimensional grid (ny = 1): the row transforms only (their output is both
/// the natural and the transposed layout).
pub(super) struct RowsOnly {
    rows: Rows,
    scratch: Vec<Vec<Complex64>>,
}

impl RowsOnly {
    pub(super) fn new(nx: usize, parallel: bool) -> Self {
        let rows = Rows::new(nx);
        let scratch = vec![vec![Complex64::default(); rows.scratch_len()]; parts(parallel)];
        Self { rows, scratch }
    }
}

impl Pair for RowsOnly {
    fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]) {
        let rows = &self.rows;
        split2(real, rows.nx, spec, rows.nc, &mut self.scratch, |_, r, s, w| {
            rows.forward(r, s, w)
        });
    }

    fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]) {
        let rows = &self.rows;
        split2(spec, rows.nc, real, rows.nx, &mut self.scratch, |_, s, r, w| {
            rows.inverse(s, r, w)
        });
    }
}
