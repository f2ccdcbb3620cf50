//! Reference kernel `complex` (benchmark only): the full complex 2D FFT of the real data, the
//! yardstick the real pair should beat by about 2x. The field is copied into a complex `[ny, nx]`
//! buffer, rustfft runs along its rows (a part's rows in one call), a blocked transpose gives
//! `[nx, ny]`, and rustfft runs along those rows. The spectrum is the full one, transposed:
//! `spec[m1 * ny + m2]` for m1 = 0..nx in FFT order. The inverse keeps the real part.

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::split::{parts, split1, split2};
use super::transpose::transpose;
use super::Pair;

/// Plans and buffers of the `complex` kernel.
pub(super) struct Complex {
    nx: usize,
    ny: usize,
    block: usize,
    row_fwd: Arc<dyn Fft<f64>>,
    row_inv: Arc<dyn Fft<f64>>,
    col_fwd: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
    /// the complex field `[ny, nx]`
    a: Vec<Complex64>,
    scratch: Vec<Vec<Complex64>>,
}

impl Complex {
    pub(super) fn new(nx: usize, ny: usize, block: usize, parallel: bool) -> Self {
        let mut cp = FftPlanner::<f64>::new();
        let (row_fwd, row_inv) = (cp.plan_fft_forward(nx), cp.plan_fft_inverse(nx));
        let (col_fwd, col_inv) = (cp.plan_fft_forward(ny), cp.plan_fft_inverse(ny));
        let len = [&row_fwd, &row_inv, &col_fwd, &col_inv]
            .iter()
            .map(|p| p.get_inplace_scratch_len())
            .max()
            .unwrap_or(0);
        Self {
            nx,
            ny,
            block,
            row_fwd,
            row_inv,
            col_fwd,
            col_inv,
            a: vec![Complex64::default(); nx * ny],
            scratch: vec![vec![Complex64::default(); len]; parts(parallel)],
        }
    }
}

impl Pair for Complex {
    fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]) {
        let (nx, ny, row) = (self.nx, self.ny, &self.row_fwd);
        split2(real, nx, &mut self.a, nx, &mut self.scratch, |_, r, a, s| {
            for (a, r) in a.iter_mut().zip(r.iter()) {
                *a = Complex64::new(*r, 0.0);
            }
            row.process_with_scratch(a, s);
        });
        transpose(&self.a, spec, ny, nx, self.block, self.scratch.len() > 1);
        let col = &self.col_fwd;
        split1(spec, ny, &mut self.scratch, |_, c, s| col.process_with_scratch(c, s));
    }

    fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]) {
        let (nx, ny, col) = (self.nx, self.ny, &self.col_inv);
        split1(spec, ny, &mut self.scratch, |_, c, s| col.process_with_scratch(c, s));
        transpose(spec, &mut self.a, nx, ny, self.block, self.scratch.len() > 1);
        let row = &self.row_inv;
        split2(&mut self.a, nx, real, nx, &mut self.scratch, |_, a, r, s| {
            row.process_with_scratch(a, s);
            for (r, a) in r.iter_mut().zip(a.iter()) {
                *r = a.re;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::check_against_naive;
    use super::super::{Kernel, Strategy};

    #[test]
    fn complex_matches_naive_dft() {
        for parallel in [false, true] {
            check_against_naive(Strategy {
                kernel: Kernel::Complex,
                block: 16,
                parallel,
            });
        }
    }
}
