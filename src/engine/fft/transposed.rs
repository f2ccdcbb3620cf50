//! Kernel `transposed`: realfft along the rows into a row-major `[ny, nc]` buffer, a
//! cache-blocked transpose into the spectrum `[nc, ny]`, then rustfft in place along its
//! contiguous rows (X2), all of a part's rows in one call. The inverse runs the same passes
//! backwards. Two transposes per pair; the spectrum stays transposed.
//!
//! The three pairs of an evaluation ([`super::Fft2::evaluate`]) run in three passes: the column
//! FFTs of the spectra's rows (each written just before); per block of `block` field rows, the
//! block's columns of the spectra gathered (the transpose) and c2r into the fields, the
//! pointwise work, r2c of the block and the transpose back into the same columns of the spectra;
//! the column FFTs of the spectra's rows. The spectra are read and written in place, the parts of
//! the middle pass each on their own columns, so no `[ny, nc]` buffer is needed. Of the four
//! fields only field 0 is written whole: fields 1 to 3 live one block at a time in the part's
//! own rows (`Scratch::fields`), which stay in cache, so they never cross memory (at 1024^2 each
//! would be 8 MiB written, and as much read for ownership, per evaluation).
//!
//! The derivative pair of [`Stages`] shares its column transforms: the column inverse of
//! i a(m1) times a spectrum row is i a(m1) times the row's column inverse, so field 1's half
//! spectra are made from field 0's in the gathered band, and field 1's row forwards are added,
//! times i b(m1), to field 3's in the band before the one column forward of both. Four column
//! transforms per evaluation instead of six, the same spectra to round-off (the factors multiply
//! before the column transforms instead of after).

use std::marker::PhantomData;
use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::rows::Rows;
use super::split::{chunks_each, parts, split1, split2, split_each};
use super::transpose::transpose;
use super::{plus_times_i, times_i, Derivative, Pair, Stages};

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
    /// one per part
    scratch: Vec<Scratch>,
}

/// One part's buffers.
struct Scratch {
    /// the FFTs' scratch
    fft: Vec<Complex64>,
    /// `[block, nc]` half spectra of a block of field rows ([`Pair::evaluate`])
    band: Vec<Complex64>,
    /// the same for field 1 of the derivative pair ([`Stages`])
    pair: Vec<Complex64>,
    /// fields 1, 2, 3 of a block of field rows, `[block, nx]` each, one after another
    fields: Vec<f64>,
}

/// The two spectra `[nc, ny]` shared by the parts of the field-row pass of
/// [`Pair::evaluate`], each part reading and writing only the columns y of its own field rows.
struct Columns<'a> {
    spectra: [*mut Complex64; 2],
    nc: usize,
    ny: usize,
    _borrow: PhantomData<&'a mut [Complex64]>,
}

// SAFETY: the pointers come from three exclusive borrows held for 'a; the parts access disjoint
// columns (the safety contract of `exchange`), so sharing them between threads
// creates no data race.
unsafe impl Sync for Columns<'_> {}

impl<'a> Columns<'a> {
    fn new(spec: [&'a mut [Complex64]; 2], nc: usize, ny: usize) -> Self {
        assert!(spec.iter().all(|s| s.len() == nc * ny), "spectra are [nc, ny]");
        Self {
            spectra: spec.map(|s| s.as_mut_ptr()),
            nc,
            ny,
            _borrow: PhantomData,
        }
    }

    /// `f(m1, v, k)` for every value `v` of the columns from y0 of spectrum `s`, `height` of
    /// them, with k = i * nc + m1 its place in a band (row i of the band is column y0 + i).
    ///
    /// # Safety
    /// No other thread accesses those columns of spectrum `s` during the call.
    unsafe fn visit(&self, s: usize, y0: usize, height: usize, mut f: impl FnMut(usize, *mut Complex64, usize)) {
        let (nc, ny) = (self.nc, self.ny);
        assert!(y0 + height <= ny, "columns inside the spectrum");
        for m1 in 0..nc {
            // SAFETY: m1 * ny + y0 + i < nc * ny, inside the spectrum; no other thread touches
            // it (the contract)
            let column = unsafe { self.spectra[s].add(m1 * ny + y0) };
            for i in 0..height {
                f(m1, unsafe { column.add(i) }, i * nc + m1);
            }
        }
    }

    /// The columns from y0 of spectrum `s` into `band` (`band[i * nc + m1] = spectrum s [m1][y0 +
    /// i]` for the `band.len() / nc` columns), or, unless `into_band`, back.
    ///
    /// # Safety
    /// As [`Self::visit`].
    unsafe fn exchange(&self, s: usize, y0: usize, band: &mut [Complex64], into_band: bool) {
        let height = band.len() / self.nc;
        // SAFETY: the caller's contract; v is inside the spectrum
        unsafe {
            self.visit(s, y0, height, |_, v, k| {
                if into_band {
                    band[k] = v.read();
                } else {
                    v.write(band[k]);
                }
            })
        }
    }

    /// The columns from y0 of spectrum 0 into `band`, and i a(m1) times them into `pair`
    /// (a = `d.a(m1)`, [`Stages`]).
    ///
    /// # Safety
    /// As [`Self::visit`].
    unsafe fn gather_pair(&self, y0: usize, band: &mut [Complex64], pair: &mut [Complex64], d: Derivative<'_>) {
        let height = band.len() / self.nc;
        // SAFETY: the caller's contract; v is inside the spectrum
        unsafe {
            self.visit(0, y0, height, |m1, v, k| {
                let z = v.read();
                band[k] = z;
                pair[k] = times_i(d.a(m1), z);
            })
        }
    }

    /// `band` plus i b(m1) times `pair` into the columns from y0 of spectrum 0
    /// (b = `d.b(m1)`).
    ///
    /// # Safety
    /// As [`Self::visit`].
    unsafe fn scatter_pair(&self, y0: usize, band: &[Complex64], pair: &[Complex64], d: Derivative<'_>) {
        let height = band.len() / self.nc;
        // SAFETY: the caller's contract; v is inside the spectrum
        unsafe {
            self.visit(0, y0, height, |m1, v, k| {
                v.write(plus_times_i(band[k], d.b(m1), pair[k]))
            })
        }
    }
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
            scratch: (0..parts(parallel))
                .map(|_| Scratch {
                    fft: vec![Complex64::default(); scratch_len],
                    band: vec![Complex64::default(); block.max(1) * nc],
                    pair: vec![Complex64::default(); block.max(1) * nc],
                    fields: vec![0.0; 3 * block.max(1) * nx],
                })
                .collect(),
        }
    }
}

impl Pair for Transposed {
    fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]) {
        let (nx, ny, nc, rows) = (self.nx, self.ny, self.nc, &self.rows);
        split2(real, nx, &mut self.tmp, nc, &mut self.scratch, |_, r, o, s| {
            rows.forward(r, o, &mut s.fft)
        });
        transpose(&self.tmp, spec, ny, nc, self.block, self.scratch.len() > 1);
        let col = &self.col_fwd;
        split1(spec, ny, &mut self.scratch, |_, c, s| {
            col.process_with_scratch(c, &mut s.fft)
        });
    }

    fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]) {
        let (nx, ny, nc, rows) = (self.nx, self.ny, self.nc, &self.rows);
        let col = &self.col_inv;
        split1(spec, ny, &mut self.scratch, |_, c, s| {
            col.process_with_scratch(c, &mut s.fft)
        });
        transpose(spec, &mut self.tmp, nc, ny, self.block, self.scratch.len() > 1);
        split2(&mut self.tmp, nc, real, nx, &mut self.scratch, |_, i, o, s| {
            rows.inverse(i, o, &mut s.fft)
        });
    }

    fn stages(&self) -> bool {
        true
    }

    fn evaluate(&mut self, spec: [&mut [Complex64]; 3], fields: [&mut [f64]; 4], work: &dyn Stages) {
        let (nx, ny, nc, block, rows) = (self.nx, self.ny, self.nc, self.block, &self.rows);
        let d = work.derivative();
        let col = &self.col_inv;
        // spectrum 1 (`spec[1]`) is not used: field 1 comes from spectrum 0's column inverses
        let [a, _, c] = spec;
        split_each([&mut *a, &mut *c], ny, &mut self.scratch, &|_, m1, spec, s| {
            for (j, mut spec) in chunks_each(spec, ny).enumerate() {
                work.spectra_in(m1 + j, spec.each_mut().map(|r| &mut **r));
                for row in spec {
                    col.process_with_scratch(row, &mut s.fft);
                }
            }
        });
        let columns = Columns::new([&mut *a, &mut *c], nc, ny);
        // fields 1 to 3 are the part's own rows (the module doc)
        let [f0, ..] = fields;
        split_each([f0], nx, &mut self.scratch, &|part, y_first, [f0], s| {
            for (j, f0) in f0.chunks_mut(block * nx).enumerate() {
                let y0 = y_first + j * block;
                let len = f0.len() / nx * nc;
                let (band, pair) = (&mut s.band[..len], &mut s.pair[..len]);
                let mut own = s.fields.chunks_exact_mut(block * nx).map(|f| &mut f[..f0.len()]);
                let [f1, f2, f3] = std::array::from_fn(|_| own.next().expect("three fields"));
                // SAFETY: the columns y0.. of this block are this part's field rows
                unsafe { columns.gather_pair(y0, band, pair, d) };
                rows.inverse(band, f0, &mut s.fft);
                rows.inverse(pair, f1, &mut s.fft);
                // SAFETY: as above
                unsafe { columns.exchange(1, y0, band, true) };
                rows.inverse(band, f2, &mut s.fft);
                work.fields(part, [&mut *f0, &mut *f1, &mut *f2, &mut *f3]);
                rows.forward(f3, band, &mut s.fft);
                rows.forward(f1, pair, &mut s.fft);
                // SAFETY: as above
                unsafe { columns.scatter_pair(y0, band, pair, d) };
                rows.forward(f2, band, &mut s.fft);
                // SAFETY: as above
                unsafe { columns.exchange(1, y0, band, false) };
            }
        });
        let col = &self.col_fwd;
        split_each([a, c], ny, &mut self.scratch, &|_, _, spec, s| {
            for mut spec in chunks_each(spec, ny) {
                for row in spec.each_mut() {
                    col.process_with_scratch(row, &mut s.fft);
                }
                work.spectra_out(spec);
            }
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
