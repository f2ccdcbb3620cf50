//! The 2D real transform pair on the grid's layout (see [`super::grid`]).
//!
//! Forward: realfft r2c along every row (X1), a blocked transpose, then rustfft along every row
//! of the transposed array (X2). Inverse: the same backwards. Two transposes per pair; the
//! spectrum stays transposed, which costs nothing because every spectral operation is diagonal.
//! Neither direction normalises: inverse(forward(f)) = nx ny f. Rows are split into one chunk
//! per rayon thread, each chunk with its own scratch, so a transform allocates nothing.
//! One-dimensional grids (ny = 1) run the row transforms only.

use std::sync::Arc;

use rayon::prelude::*;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::transpose::transpose;

/// Plans and buffers of the 2D real transform pair for one grid size.
pub struct Fft2 {
    nx: usize,
    ny: usize,
    nc: usize,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    col_fwd: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
    /// row-major `[ny, nc]` half spectra between the row pass and the transpose
    tmp: Vec<Complex64>,
    /// one scratch buffer per chunk
    scratch: Vec<Vec<Complex64>>,
    /// rows of the real field per chunk
    row_chunk: usize,
    /// rows of the transposed spectrum per chunk
    col_chunk: usize,
}

impl Fft2 {
    /// Plans for an `nx x ny` grid, chunked for the current rayon pool.
    pub fn new(nx: usize, ny: usize) -> Self {
        let nc = nx / 2 + 1;
        let mut rp = RealFftPlanner::<f64>::new();
        let r2c = rp.plan_fft_forward(nx);
        let c2r = rp.plan_fft_inverse(nx);
        let mut cp = FftPlanner::<f64>::new();
        let col_fwd = cp.plan_fft_forward(ny);
        let col_inv = cp.plan_fft_inverse(ny);
        let threads = rayon::current_num_threads().max(1);
        let row_chunk = ny.div_ceil(threads).max(1);
        let col_chunk = nc.div_ceil(threads).max(1);
        let scratch_len = [
            r2c.get_scratch_len(),
            c2r.get_scratch_len(),
            col_fwd.get_inplace_scratch_len(),
            col_inv.get_inplace_scratch_len(),
        ]
        .into_iter()
        .max()
        .unwrap_or(0);
        Self {
            nx,
            ny,
            nc,
            r2c,
            c2r,
            col_fwd,
            col_inv,
            tmp: vec![Complex64::default(); if ny > 1 { ny * nc } else { 0 }],
            scratch: vec![vec![Complex64::default(); scratch_len]; threads],
            row_chunk,
            col_chunk,
        }
    }

    /// Length of a real field.
    pub fn real_len(&self) -> usize {
        self.nx * self.ny
    }

    /// Length of a (transposed half) spectrum.
    pub fn spectral_len(&self) -> usize {
        self.nc * self.ny
    }

    /// Forward transform of `real` (`[ny, nx]`, used as scratch: garbage afterwards) into
    /// `spec` (`[nc, ny]`).
    pub fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]) {
        let (nx, nc) = (self.nx, self.nc);
        let r2c = &self.r2c;
        let rows_out: &mut [Complex64] = if self.ny > 1 { &mut self.tmp } else { spec };
        real.par_chunks_mut(self.row_chunk * nx)
            .zip(rows_out.par_chunks_mut(self.row_chunk * nc))
            .zip(self.scratch.par_iter_mut())
            .for_each(|((input, output), scratch)| {
                for (i, o) in input.chunks_exact_mut(nx).zip(output.chunks_exact_mut(nc)) {
                    r2c.process_with_scratch(i, o, scratch)
                        .expect("row lengths fixed at planning");
                }
            });
        if self.ny == 1 {
            return;
        }
        transpose(&self.tmp, spec, self.ny, nc);
        let (ny, col) = (self.ny, &self.col_fwd);
        spec.par_chunks_mut(self.col_chunk * ny)
            .zip(self.scratch.par_iter_mut())
            .for_each(|(rows, scratch)| {
                for r in rows.chunks_exact_mut(ny) {
                    col.process_with_scratch(r, scratch);
                }
            });
    }

    /// Inverse transform of `spec` (`[nc, ny]`, used as scratch) into `real` (`[ny, nx]`),
    /// unnormalised. The imaginary parts of the m1 = 0 and Nyquist columns, round-off for a real
    /// field, are set to zero before the c2r pass.
    pub fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]) {
        let (nx, nc, ny) = (self.nx, self.nc, self.ny);
        let rows_in: &mut [Complex64] = if ny > 1 {
            let col = &self.col_inv;
            spec.par_chunks_mut(self.col_chunk * ny)
                .zip(self.scratch.par_iter_mut())
                .for_each(|(rows, scratch)| {
                    for r in rows.chunks_exact_mut(ny) {
                        col.process_with_scratch(r, scratch);
                    }
                });
            transpose(spec, &mut self.tmp, nc, ny);
            &mut self.tmp
        } else {
            spec
        };
        let c2r = &self.c2r;
        let even = nx.is_multiple_of(2);
        rows_in
            .par_chunks_mut(self.row_chunk * nc)
            .zip(real.par_chunks_mut(self.row_chunk * nx))
            .zip(self.scratch.par_iter_mut())
            .for_each(|((input, output), scratch)| {
                for (i, o) in input.chunks_exact_mut(nc).zip(output.chunks_exact_mut(nx)) {
                    i[0].im = 0.0;
                    if even {
                        i[nc - 1].im = 0.0;
                    }
                    c2r.process_with_scratch(i, o, scratch)
                        .expect("row lengths fixed at planning");
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Against a naive 2D DFT, in the transposed layout, for even and odd sizes.
    #[test]
    fn forward_matches_naive_dft_and_inverse_round_trips() {
        for (nx, ny) in [(8, 6), (7, 5), (16, 1), (5, 1), (4, 9)] {
            let nc = nx / 2 + 1;
            let f: Vec<f64> = (0..nx * ny).map(|i| ((i * 7919) % 13) as f64 / 13.0 - 0.4).collect();
            let mut fft = Fft2::new(nx, ny);
            let mut spec = vec![Complex64::default(); nc * ny];
            let mut work = f.clone();
            fft.forward(&mut work, &mut spec);
            for m1 in 0..nc {
                for m2 in 0..ny {
                    let mut s = Complex64::default();
                    for y in 0..ny {
                        for x in 0..nx {
                            let ph = -2.0 * PI * ((m1 * x) as f64 / nx as f64 + (m2 * y) as f64 / ny as f64);
                            s += f[y * nx + x] * Complex64::from_polar(1.0, ph);
                        }
                    }
                    assert!((spec[m1 * ny + m2] - s).norm() < 1e-12, "({nx},{ny}) mode ({m1},{m2})");
                }
            }
            let mut back = vec![0.0; nx * ny];
            fft.inverse(&mut spec, &mut back);
            for (b, a) in back.iter().zip(&f) {
                assert!((b / (nx * ny) as f64 - a).abs() < 1e-14);
            }
        }
    }
}
