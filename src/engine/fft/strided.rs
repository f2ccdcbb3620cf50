//! Kernel `strided`: the transposes are folded into the column passes, so the data cross
//! memory twice per transform instead of three times.
//!
//! Forward: realfft along the rows into a row-major `[ny, nc]` buffer; then, for each band of
//! `block` columns, the band is gathered (strided reads of `block` contiguous modes per row) into
//! a small buffer of `block` columns (padded apart) that stays in L1/L2, and rustfft transforms
//! each out of place straight into its row of the spectrum `[nc, ny]`.
//! Inverse: rustfft in place along the spectrum's rows; then, for each block of `block` output
//! rows, the block's modes are gathered from the spectrum (strided reads of `block` contiguous
//! X2 values per mode) into row-major half spectra and transformed by c2r straight into the field.
//! No separate transpose pass and no second full-size buffer in the inverse.

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::rows::Rows;
use super::split::{gather_columns, parts, split1, split2};
use super::Pair;

/// Padding (complex values) between the gathered columns of a band: a power-of-two ny would put
/// them a multiple of 4 KiB apart, so that every column's store of one row hits the same L1 set
/// (and 4K aliasing stalls the loads); 8 values = two cache lines break that.
const PAD: usize = 8;

/// One part's buffers: the gathered band (`block` columns or rows) and the FFT scratch.
struct BandBuffers {
    band: Vec<Complex64>,
    fft: Vec<Complex64>,
}

/// Plans and buffers of the `strided` kernel.
pub(super) struct Strided {
    nx: usize,
    ny: usize,
    nc: usize,
    block: usize,
    rows: Rows,
    col_fwd: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
    /// row-major `[ny, nc]` half spectra of the forward row pass
    tmp: Vec<Complex64>,
    work: Vec<BandBuffers>,
}

impl Strided {
    pub(super) fn new(nx: usize, ny: usize, block: usize, parallel: bool) -> Self {
        let nc = nx / 2 + 1;
        let block = block.max(1);
        let rows = Rows::new(nx);
        let mut cp = FftPlanner::<f64>::new();
        let col_fwd = cp.plan_fft_forward(ny);
        let col_inv = cp.plan_fft_inverse(ny);
        let fft_len = rows
            .scratch_len()
            .max(col_fwd.get_outofplace_scratch_len())
            .max(col_inv.get_inplace_scratch_len());
        let work = (0..parts(parallel))
            .map(|_| BandBuffers {
                band: vec![Complex64::default(); block * (ny + PAD).max(nc)],
                fft: vec![Complex64::default(); fft_len],
            })
            .collect();
        Self {
            nx,
            ny,
            nc,
            block,
            rows,
            col_fwd,
            col_inv,
            tmp: vec![Complex64::default(); ny * nc],
            work,
        }
    }
}

impl Pair for Strided {
    fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]) {
        let (nx, ny, nc, k, rows) = (self.nx, self.ny, self.nc, self.block, &self.rows);
        split2(real, nx, &mut self.tmp, nc, &mut self.work, |_, r, o, w| {
            rows.forward(r, o, &mut w.fft)
        });
        let (tmp, col) = (&self.tmp, &self.col_fwd);
        let stride = ny + PAD;
        // units: bands of k columns = k rows of the spectrum
        split1(spec, k * ny, &mut self.work, |first_band, out, w| {
            for (b, out) in out.chunks_mut(k * ny).enumerate() {
                let c0 = (first_band + b) * k;
                gather_columns(tmp, nc, c0, out.len() / ny, &mut w.band, stride);
                for (j, o) in out.chunks_exact_mut(ny).enumerate() {
                    col.process_outofplace_with_scratch(&mut w.band[j * stride..j * stride + ny], o, &mut w.fft);
                }
            }
        });
    }

    fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]) {
        let (nx, ny, nc, k, rows) = (self.nx, self.ny, self.nc, self.block, &self.rows);
        let col = &self.col_inv;
        split1(spec, ny, &mut self.work, |_, c, w| {
            col.process_with_scratch(c, &mut w.fft)
        });
        let spec: &[Complex64] = spec;
        // units: blocks of k rows of the field
        split1(real, k * nx, &mut self.work, |first_block, out, w| {
            for (b, out) in out.chunks_mut(k * nx).enumerate() {
                let y0 = (first_block + b) * k;
                let height = out.len() / nx;
                let band = &mut w.band[..height * nc];
                for m1 in 0..nc {
                    let src = &spec[m1 * ny + y0..m1 * ny + y0 + height];
                    for (i, v) in src.iter().enumerate() {
                        band[i * nc + m1] = *v;
                    }
                }
                rows.inverse(band, out, &mut w.fft);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::check_every_block;
    use super::super::Kernel;

    #[test]
    fn strided_matches_naive_dft_for_every_block() {
        check_every_block(Kernel::Strided, &[1, 3, 8, 32]);
    }
}
