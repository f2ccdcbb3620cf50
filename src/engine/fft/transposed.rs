//! Kernel `transposed`: realfft along the rows into a row-major `[ny, nc]` buffer, a
//! cache-blocked transpose into the spectrum `[nc, ny]`, then rustfft in place along its
//! contiguous rows (X2), all of a part's rows in one call. The inverse runs the same passes
//! backwards. Two transposes per pair; the spectrum stays transposed.

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::rows::Rows;
use super::split::{parts, split1, split2};
use super::Pair;
use crate::engine::transpose::transpose;

/// Plans and buffers of the `transposed` kernel.
pub(super) struct Transposed {
    nx: usize,
    ny: usize,
    nc: usize,
    block: usize,
    rows: Rows,
    col_fwd: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
    /// row-major `[ny, nc]` half spectra between the row pass and the transpose
    tmp: Vec<Complex64>,
    /// one scratch buffer per part
    scratch: Vec<Vec<Complex64>>,
}

impl Transposed {
    pub(super) fn new(nx: usize, ny: usize, block: usize, parallel: bool) -> Self {
        let nc = nx / 2 + 1;
        let rows = Rows::new(nx);
        let mut cp = FftPlanner::<f64>::new();
        let col_fwd = cp.plan_fft_forward(ny);
        let col_inv = cp.plan_fft_inverse(ny);
        let scratch_len = rows
            .scratch_len()
            .max(col_fwd.get_inplace_scratch_len())
            .max(col_inv.get_inplace_scratch_len());
        Self {
            nx,
            ny,
            nc,
            block,
            rows,
            col_fwd,
            col_inv,
            tmp: vec![Complex64::default(); ny * nc],
            scratch: vec![vec![Complex64::default(); scratch_len]; parts(parallel)],
        }
    }
}

impl Pair for Transposed {
    fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]) {
        let (nx, ny, nc, rows) = (self.nx, self.ny, self.nc, &self.rows);
        split2(real, nx, &mut self.tmp, nc, &mut self.scratch, |_, r, o, s| {
            rows.forward(r, o, s)
        });
        transpose(&self.tmp, spec, ny, nc, self.block, self.scratch.len() > 1);
        let col = &self.col_fwd;
        split1(spec, ny, &mut self.scratch, |_, c, s| col.process_with_scratch(c, s));
    }

    fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]) {
        let (nx, ny, nc, rows) = (self.nx, self.ny, self.nc, &self.rows);
        let col = &self.col_inv;
        split1(spec, ny, &mut self.scratch, |_, c, s| col.process_with_scratch(c, s));
        transpose(spec, &mut self.tmp, nc, ny, self.block, self.scratch.len() > 1);
        split2(&mut self.tmp, nc, real, nx, &mut self.scratch, |_, i, o, s| {
            rows.inverse(i, o, s)
        });
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::check_every_block;
    use super::super::Kernel;

    #[test]
    fn transposed_matches_naive_dft_for_every_block() {
        check_every_block(Kernel::Transposed, &[1, 4, 16, 64]);
    }
}
