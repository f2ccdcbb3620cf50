//! Kernel `packed` (even nx): the real field read as a complex field of half the width, one
//! complex 2D FFT of `ny x nx/2`, and one pass that splits the result into the real field's half
//! spectrum. Against `strided`/`transposed` this replaces realfft's per-row post-processing
//! (a scalar twiddle loop that costs about as much as the row FFT itself) by plain batched complex
//! row FFTs done in place in the field, and saves one column FFT (nx/2 columns instead of nx/2 + 1).
//!
//! With z[y, j] = f[y, 2j] + i f[y, 2j+1] and Z its 2D DFT (transposed, `Z[m1][m2]`, m1 < h = nx/2),
//! the even and odd samples have `Fe = (Z[m1][m2] + conj Z[h-m1][-m2]) / 2` and
//! `Fo = -i (Z[m1][m2] - conj Z[h-m1][-m2]) / 2`, and the spectrum is
//!
//! ```text
//! X[m1][m2] = Fe[m1][m2] + w^m1 Fo[m1][m2],   w = exp(-2 pi i / nx),   X[h] = Fe[0] - Fo[0]
//! ```
//!
//! (indices of Z modulo h and ny). The inverse undoes it,
//!
//! ```text
//! Z' = (X[m1] + conj X[h-m1](-m2)) + i conj(w^m1) (X[m1] - conj X[h-m1](-m2))  (= 2 Z)
//! ```
//!
//! so the unnormalised inverse complex FFT of size `ny x h` gives nx ny f. Rows m1 = 0 and h are first replaced by their Hermitian
//! parts in m2, which is what dropping the imaginary parts of those modes after the column pass
//! means in the other kernels.
//!
//! Passes, forward: complex FFTs along the rows in place in the field; bands of `block` columns
//! gathered into padded buffers and transformed out of place into the spectrum's rows 0..h; the
//! split pass in place over row pairs (m1, h - m1). Inverse: the merge pass; column FFTs in place;
//! blocks of `block` field rows gathered from the spectrum straight into the field, FFT in place.
//! An odd nx has no such packing: the plan falls back to `strided`.

use std::sync::Arc;

use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::split::{parts, split1};
use super::Pair;

/// Padding between gathered columns (see the `strided` kernel).
const PAD: usize = 8;

/// One part's buffers: the gathered band and the FFT scratch.
struct Work {
    band: Vec<Complex64>,
    fft: Vec<Complex64>,
}

/// Plans and buffers of the `packed` kernel.
pub(super) struct Packed {
    h: usize,
    ny: usize,
    block: usize,
    row_fwd: Arc<dyn Fft<f64>>,
    row_inv: Arc<dyn Fft<f64>>,
    col_fwd: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
    /// w^m1 for m1 = 0..=h
    twiddles: Vec<Complex64>,
    work: Vec<Work>,
}

/// The field `[rows, 2h]` as complex `[rows, h]`: z[y, j] = f[y, 2j] + i f[y, 2j+1].
fn as_complex(real: &mut [f64]) -> &mut [Complex64] {
    assert!(real.len().is_multiple_of(2), "packed rows have even length");
    // SAFETY: num_complex::Complex<f64> is #[repr(C)] { re: f64, im: f64 }: size 16, alignment
    // that of f64, so pairs of consecutive f64 of the slice are valid Complex64 values; the new
    // slice covers exactly the same memory and borrows `real` mutably for its lifetime.
    unsafe { std::slice::from_raw_parts_mut(real.as_mut_ptr().cast::<Complex64>(), real.len() / 2) }
}

impl Packed {
    /// Plans for an `nx x ny` grid, nx even and ny > 1.
    pub(super) fn new(nx: usize, ny: usize, block: usize, parallel: bool) -> Self {
        debug_assert!(nx.is_multiple_of(2) && ny > 1);
        let h = nx / 2;
        let block = block.max(1);
        let mut cp = FftPlanner::<f64>::new();
        let (row_fwd, row_inv) = (cp.plan_fft_forward(h), cp.plan_fft_inverse(h));
        let (col_fwd, col_inv) = (cp.plan_fft_forward(ny), cp.plan_fft_inverse(ny));
        let fft_len = [
            row_fwd.get_inplace_scratch_len(),
            row_inv.get_inplace_scratch_len(),
            col_fwd.get_outofplace_scratch_len(),
            col_inv.get_inplace_scratch_len(),
        ]
        .into_iter()
        .max()
        .unwrap_or(0);
        let twiddles = (0..=h)
            .map(|m| Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * m as f64 / nx as f64))
            .collect();
        let work = (0..parts(parallel))
            .map(|_| Work {
                band: vec![Complex64::default(); block * (ny + PAD)],
                fft: vec![Complex64::default(); fft_len],
            })
            .collect();
        Self {
            h,
            ny,
            block,
            row_fwd,
            row_inv,
            col_fwd,
            col_inv,
            twiddles,
            work,
        }
    }

    /// The rows of the spectrum in the groups the split and merge passes need: row 0, rows
    /// 1..=q, the self-paired row h/2 (h even), rows h-q..h-1, and the Nyquist row h.
    fn groups<'a>(&self, spec: &'a mut [Complex64]) -> Groups<'a> {
        let (h, ny) = (self.h, self.ny);
        let q = (h - 1) / 2;
        let (zero, rest) = spec.split_at_mut(ny);
        let (lower, rest) = rest.split_at_mut(q * ny);
        let (middle, rest) = rest.split_at_mut((h - 1 - 2 * q) * ny);
        let (upper, nyquist) = rest.split_at_mut(q * ny);
        Groups {
            zero,
            lower,
            middle,
            upper,
            nyquist,
        }
    }
}

struct Groups<'a> {
    zero: &'a mut [Complex64],
    lower: &'a mut [Complex64],
    middle: &'a mut [Complex64],
    upper: &'a mut [Complex64],
    nyquist: &'a mut [Complex64],
}

/// -i z
fn minus_i(z: Complex64) -> Complex64 {
    Complex64::new(z.im, -z.re)
}

/// i z
fn times_i(z: Complex64) -> Complex64 {
    Complex64::new(-z.im, z.re)
}

/// X = Fe + w Fo from z = Z[m1][m2] and zc = conj Z[h-m1][-m2].
#[inline(always)]
fn split(z: Complex64, zc: Complex64, w: Complex64) -> Complex64 {
    let fe = (z + zc) * 0.5;
    let fo = minus_i(z - zc) * 0.5;
    fe + w * fo
}

/// 2 Z = (x + xc) + i conj(w) (x - xc) from x = X[m1][m2] and xc = conj X[h-m1][-m2].
#[inline(always)]
fn merge(x: Complex64, xc: Complex64, w: Complex64) -> Complex64 {
    (x + xc) + times_i(w.conj() * (x - xc))
}

/// Index of -m2 on ny points.
fn neg(m2: usize, ny: usize) -> usize {
    (ny - m2) % ny
}

/// Apply `op` (split or merge) to the row pair a = row m1, b = row h - m1, in place.
fn pair_rows<F: Fn(Complex64, Complex64, Complex64) -> Complex64>(
    a: &mut [Complex64],
    b: &mut [Complex64],
    wa: Complex64,
    wb: Complex64,
    op: F,
) {
    let ny = a.len();
    for m2 in 0..=ny / 2 {
        let n2 = neg(m2, ny);
        let (am, an, bm, bn) = (a[m2], a[n2], b[m2], b[n2]);
        a[m2] = op(am, bn.conj(), wa);
        b[n2] = op(bn, am.conj(), wb);
        if n2 != m2 {
            a[n2] = op(an, bm.conj(), wa);
            b[m2] = op(bm, an.conj(), wb);
        }
    }
}

/// [`pair_rows`] for the self-paired row m1 = h/2.
fn self_row<F: Fn(Complex64, Complex64, Complex64) -> Complex64>(a: &mut [Complex64], w: Complex64, op: F) {
    let ny = a.len();
    for m2 in 0..=ny / 2 {
        let n2 = neg(m2, ny);
        let (am, an) = (a[m2], a[n2]);
        a[m2] = op(am, an.conj(), w);
        a[n2] = op(an, am.conj(), w);
    }
}

impl Pair for Packed {
    fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]) {
        let (h, ny, k) = (self.h, self.ny, self.block);
        let z = as_complex(real);
        let row = &self.row_fwd;
        split1(z, h, &mut self.work, |_, rows, w| {
            row.process_with_scratch(rows, &mut w.fft)
        });
        let z: &[Complex64] = z;
        let col = &self.col_fwd;
        let stride = ny + PAD;
        split1(&mut spec[..h * ny], k * ny, &mut self.work, |first_band, out, w| {
            for (b, out) in out.chunks_mut(k * ny).enumerate() {
                let c0 = (first_band + b) * k;
                let width = out.len() / ny;
                for y in 0..ny {
                    for (j, v) in z[y * h + c0..y * h + c0 + width].iter().enumerate() {
                        w.band[j * stride + y] = *v;
                    }
                }
                for (j, o) in out.chunks_exact_mut(ny).enumerate() {
                    col.process_outofplace_with_scratch(&mut w.band[j * stride..j * stride + ny], o, &mut w.fft);
                }
            }
        });
        let tw = &self.twiddles;
        let parallel = self.work.len() > 1;
        let g = self.groups(spec);
        // m1 = 0 gives X[0] = Fe + Fo and X[h] = Fe - Fo
        for m2 in 0..=ny / 2 {
            let n2 = neg(m2, ny);
            let (zm, zn) = (g.zero[m2], g.zero[n2]);
            for (m, z, zc) in [(m2, zm, zn.conj()), (n2, zn, zm.conj())] {
                let fe = (z + zc) * 0.5;
                let fo = minus_i(z - zc) * 0.5;
                g.zero[m] = fe + fo;
                g.nyquist[m] = fe - fo;
            }
        }
        if !g.middle.is_empty() {
            self_row(g.middle, tw[h / 2], split);
        }
        let pair = |(i, (a, b)): (usize, (&mut [Complex64], &mut [Complex64]))| {
            pair_rows(a, b, tw[1 + i], tw[h - 1 - i], split)
        };
        if parallel {
            g.lower
                .par_chunks_mut(ny)
                .zip(g.upper.par_chunks_mut(ny).rev())
                .enumerate()
                .for_each(pair);
        } else {
            g.lower
                .chunks_mut(ny)
                .zip(g.upper.chunks_mut(ny).rev())
                .enumerate()
                .for_each(pair);
        }
    }

    fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]) {
        let (h, ny, k) = (self.h, self.ny, self.block);
        let tw = &self.twiddles;
        let parallel = self.work.len() > 1;
        let g = self.groups(spec);
        // rows 0 and h: Hermitian parts, then Z'[0] = (X0 + Xh) + i (X0 - Xh)
        for m2 in 0..=ny / 2 {
            let n2 = neg(m2, ny);
            let x0 = (g.zero[m2] + g.zero[n2].conj()) * 0.5;
            let xh = (g.nyquist[m2] + g.nyquist[n2].conj()) * 0.5;
            g.zero[m2] = (x0 + xh) + times_i(x0 - xh);
            g.zero[n2] = (x0.conj() + xh.conj()) + times_i(x0.conj() - xh.conj());
        }
        if !g.middle.is_empty() {
            self_row(g.middle, tw[h / 2], merge);
        }
        let pair = |(i, (a, b)): (usize, (&mut [Complex64], &mut [Complex64]))| {
            pair_rows(a, b, tw[1 + i], tw[h - 1 - i], merge)
        };
        if parallel {
            g.lower
                .par_chunks_mut(ny)
                .zip(g.upper.par_chunks_mut(ny).rev())
                .enumerate()
                .for_each(pair);
        } else {
            g.lower
                .chunks_mut(ny)
                .zip(g.upper.chunks_mut(ny).rev())
                .enumerate()
                .for_each(pair);
        }
        let col = &self.col_inv;
        split1(&mut spec[..h * ny], ny, &mut self.work, |_, c, w| {
            col.process_with_scratch(c, &mut w.fft)
        });
        let spec: &[Complex64] = spec;
        let row = &self.row_inv;
        // units: blocks of k field rows (2h reals each), gathered straight into the field
        split1(real, k * 2 * h, &mut self.work, |first_block, out, w| {
            for (b, out) in out.chunks_mut(k * 2 * h).enumerate() {
                let y0 = (first_block + b) * k;
                let z = as_complex(out);
                let height = z.len() / h;
                for m1 in 0..h {
                    for (i, v) in spec[m1 * ny + y0..m1 * ny + y0 + height].iter().enumerate() {
                        z[i * h + m1] = *v;
                    }
                }
                row.process_with_scratch(z, &mut w.fft);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::check_against_naive;
    use super::super::{Kernel, Strategy};

    #[test]
    fn packed_matches_naive_dft_for_every_block() {
        for block in [1, 3, 8, 32] {
            for parallel in [false, true] {
                check_against_naive(Strategy {
                    kernel: Kernel::Packed,
                    block,
                    parallel,
                });
            }
        }
    }
}
