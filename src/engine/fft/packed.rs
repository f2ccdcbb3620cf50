//! Kernel `packed` (even nx): the real field read as a complex field of half the width, one
//! complex 2D FFT of `ny x nx/2`, and a split of the result into the real field's half spectrum,
//! fused into the column pass. Against `strided`/`transposed` this replaces realfft's per-row
//! post-processing (a scalar twiddle loop that costs about as much as the row FFT itself) by plain
//! batched complex row FFTs done in place in the field, and saves one column FFT (nx/2 columns
//! instead of nx/2 + 1).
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
//! so the unnormalised inverse complex FFT of size `ny x h` gives nx ny f. Rows m1 = 0 and h are
//! first replaced by their Hermitian parts in m2, which is what dropping the imaginary parts of
//! those modes after the column pass means in the other kernels.
//!
//! Both formulas couple only the column pair (m1, h - m1), so the column pass works on *units*
//! m1 = 0..=h/2, each the columns m1 and h - m1 (unit 0: column 0, which gives rows 0 and h; unit
//! h/2, h even: one self-paired column). A part of the pass owns a range of units, i.e. a
//! contiguous range of low spectrum rows and the mirrored contiguous range of high rows, so the
//! split (merge) runs on rows that the column FFT has just written (is about to read) while they
//! are in cache. Passes, forward: complex FFTs along the rows in place in the field; for bands
//! of `block` units, both column groups gathered into a padded buffer, transformed out of place
//! into the spectrum's rows and split in place. Inverse: per unit, merge in place and column FFTs
//! in place; then blocks of `block` field rows gathered from the spectrum straight into the field,
//! FFT in place. Two passes over the data per transform. An odd nx has no such packing: the plan
//! falls back to `strided`.
//!
//! The three pairs of an evaluation ([`super::Fft2::evaluate`]) run in three passes: per unit,
//! the spectra's rows written, merged and column-transformed; per block of field rows, the three
//! row inverses, the pointwise work and the three row forwards in place in the fields; per band
//! of units, the three column forwards and splits, then the spectra's rows read and written.

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::split::{chunks_each, cut, gather_columns, parts, prefetch_range, split1, split_each};
use super::{Pair, Stages};

/// Padding between gathered columns (see the `strided` kernel).
const PAD: usize = 8;

/// One part's buffers: the gathered band and the FFT scratch.
struct PairBandBuffers {
    band: Vec<Complex64>,
    fft: Vec<Complex64>,
}

/// The field `[rows, 2h]` as complex `[rows, h]`: z[y, j] = f[y, 2j] + i f[y, 2j+1].
fn as_complex(real: &mut [f64]) -> &mut [Complex64] {
    assert!(real.len().is_multiple_of(2), "packed rows have even length");
    // SAFETY: num_complex::Complex<f64> is #[repr(C)] { re: f64, im: f64 }: size 16, alignment
    // that of f64, so pairs of consecutive f64 of the slice are valid Complex64 values; the new
    // slice covers exactly the same memory and borrows `real` mutably for its lifetime.
    unsafe { std::slice::from_raw_parts_mut(real.as_mut_ptr().cast::<Complex64>(), real.len() / 2) }
}

/// First unit of each of `parts` parts of the units 0..=h/2, balanced by columns (unit 0 and
/// the self-paired unit h/2 carry one column, the others two), and h/2 + 1 at the end.
fn unit_bounds(h: usize, parts: usize) -> Vec<usize> {
    let units = h / 2 + 1;
    let mut b: Vec<usize> = (0..parts)
        .map(|t| if t == 0 { 0 } else { t * h / parts / 2 + 1 })
        .map(|u| u.min(units))
        .collect();
    b.push(units);
    b
}

/// The spectrum's rows owned by units `a..b`: low rows a..b and high rows
/// `high_start(b)..high_start(a)` (row h belongs to unit 0).
fn high_start(h: usize, u: usize) -> usize {
    if u == 0 {
        h + 1
    } else {
        (h + 1 - u).max(h / 2 + 1)
    }
}

/// `s (z + zc) + c (z - zc)`: the split (s = 1/2, c = -i w / 2) or the merge (s = 1, c = i conj w)
/// of z = row[m2] with zc = conj mirror[-m2].
#[inline(always)]
fn combine(z: Complex64, zc: Complex64, s: f64, c: Complex64) -> Complex64 {
    let (p, m) = (z + zc, z - zc);
    Complex64::new(
        s * p.re + c.re * m.re - c.im * m.im,
        s * p.im + c.re * m.im + c.im * m.re,
    )
}

/// [`combine`] in place over the row pair a = row m1, b = row h - m1 (distinct rows): a[m2]
/// pairs with b[-m2], and each pair is read and written by one iteration only.
#[inline(always)]
fn pair_rows_body(a: &mut [Complex64], b: &mut [Complex64], s: f64, ca: Complex64, cb: Complex64) {
    let (a0, b0) = (a[0], b[0]);
    a[0] = combine(a0, b0.conj(), s, ca);
    b[0] = combine(b0, a0.conj(), s, cb);
    for (x, y) in a[1..].iter_mut().zip(b[1..].iter_mut().rev()) {
        let (p, q) = (*x, *y);
        *x = combine(p, q.conj(), s, ca);
        *y = combine(q, p.conj(), s, cb);
    }
}

/// [`pair_rows_body`] compiled for AVX2 + FMA, where LLVM vectorises the loop two complex values
/// per register (the same operations in the same order: the same bits as the generic build).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn pair_rows_avx(a: &mut [Complex64], b: &mut [Complex64], s: f64, ca: Complex64, cb: Complex64) {
    pair_rows_body(a, b, s, ca, cb)
}

/// [`pair_rows_body`], through the AVX2 build when `avx` (the CPU has AVX2 and FMA).
fn pair_rows(avx: bool, a: &mut [Complex64], b: &mut [Complex64], s: f64, ca: Complex64, cb: Complex64) {
    #[cfg(target_arch = "x86_64")]
    if avx {
        // SAFETY: `avx` is true only when the CPU was detected to have AVX2 and FMA
        return unsafe { pair_rows_avx(a, b, s, ca, cb) };
    }
    let _ = avx;
    pair_rows_body(a, b, s, ca, cb)
}

/// Does this CPU run [`pair_rows_avx`]?
fn has_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// [`combine`] in place over the self-paired row m1 = h/2: a[m2] pairs with a[-m2].
fn self_row(a: &mut [Complex64], s: f64, c: Complex64) {
    let ny = a.len();
    a[0] = combine(a[0], a[0].conj(), s, c);
    for m2 in 1..=ny / 2 {
        let n2 = ny - m2;
        let (am, an) = (a[m2], a[n2]);
        a[m2] = combine(am, an.conj(), s, c);
        a[n2] = combine(an, am.conj(), s, c);
    }
}

/// Forward split of unit 0: row 0 holds Z[0]; X[0] = Fe + Fo goes to row 0, X[h] = Fe - Fo to
/// `nyquist`.
fn split_zero(zero: &mut [Complex64], nyquist: &mut [Complex64]) {
    let ny = zero.len();
    let (c0, ch) = (Complex64::new(0.0, -0.5), Complex64::new(0.0, 0.5));
    let z = zero[0];
    zero[0] = combine(z, z.conj(), 0.5, c0);
    nyquist[0] = combine(z, z.conj(), 0.5, ch);
    for m2 in 1..=ny / 2 {
        let n2 = ny - m2;
        let (zm, zn) = (zero[m2], zero[n2]);
        zero[m2] = combine(zm, zn.conj(), 0.5, c0);
        nyquist[m2] = combine(zm, zn.conj(), 0.5, ch);
        zero[n2] = combine(zn, zm.conj(), 0.5, c0);
        nyquist[n2] = combine(zn, zm.conj(), 0.5, ch);
    }
}

/// Inverse merge of unit 0: Hermitian parts x0 of X[0] and xh of X[h], then
/// Z'[0] = (x0 + xh) + i (x0 - xh) into row 0.
fn merge_zero(zero: &mut [Complex64], nyquist: &[Complex64]) {
    let ny = zero.len();
    let i = Complex64::new(0.0, 1.0);
    for m2 in 0..=ny / 2 {
        let n2 = (ny - m2) % ny;
        let x0 = (zero[m2] + zero[n2].conj()) * 0.5;
        let xh = (nyquist[m2] + nyquist[n2].conj()) * 0.5;
        zero[m2] = (x0 + xh) + i * (x0 - xh);
        zero[n2] = (x0.conj() + xh.conj()) + i * (x0.conj() - xh.conj());
    }
}

/// [`for_units`] over whole spectra (`[h + 1, ny]` each).
fn over_units<F, const N: usize>(
    p: &Plans,
    bounds: &[usize],
    spec: [&mut [Complex64]; N],
    work: &mut [PairBandBuffers],
    f: &F,
) where
    F: Fn(usize, usize, [&mut [Complex64]; N], [&mut [Complex64]; N], &mut PairBandBuffers) + Sync,
{
    let (low, high) = cut(spec, (p.h / 2 + 1) * p.ny);
    for_units(p.h, p.ny, bounds, low, high, work, f);
}

/// Run `f(a, b, low, high, work)` for each part: units a..b, `low` the spectra's rows a..b and
/// `high` their rows `high_start(b)..high_start(a)`, in parallel by recursive halving (one rayon
/// job per part, nothing allocated).
fn for_units<F, const N: usize>(
    h: usize,
    ny: usize,
    bounds: &[usize],
    low: [&mut [Complex64]; N],
    high: [&mut [Complex64]; N],
    work: &mut [PairBandBuffers],
    f: &F,
) where
    F: Fn(usize, usize, [&mut [Complex64]; N], [&mut [Complex64]; N], &mut PairBandBuffers) + Sync,
{
    let (a, b) = (bounds[0], bounds[bounds.len() - 1]);
    if work.len() == 1 {
        f(a, b, low, high, &mut work[0]);
        return;
    }
    let m = work.len() / 2;
    let mid = bounds[m];
    let (low_a, low_b) = cut(low, (mid - a) * ny);
    let (high_b, high_a) = cut(high, (high_start(h, mid) - high_start(h, b)) * ny);
    let (work_a, work_b) = work.split_at_mut(m);
    rayon::join(
        || for_units(h, ny, &bounds[..=m], low_a, high_a, work_a, f),
        || for_units(h, ny, &bounds[m..], low_b, high_b, work_b, f),
    );
}

/// The spectrum rows unit u owns: u, and h - u (or h for unit 0; none for the self-paired unit).
fn owned_rows(h: usize, u: usize) -> impl Iterator<Item = usize> {
    let other = match u {
        0 => Some(h),
        _ if 2 * u == h => None,
        _ => Some(h - u),
    };
    std::iter::once(u).chain(other)
}

/// Row m1 of each of three spectra cut for a part of units from `a` ([`for_units`]): in `low`
/// (rows from a) for m1 <= h/2, else in `high` (rows from `hb`).
fn rows_of<'s>(
    h: usize,
    ny: usize,
    (a, hb): (usize, usize),
    low: &'s mut [&mut [Complex64]; 3],
    high: &'s mut [&mut [Complex64]; 3],
    m1: usize,
) -> [&'s mut [Complex64]; 3] {
    /// Row `r` of each of `spectra`.
    fn row<'s>(spectra: &'s mut [&mut [Complex64]; 3], r: usize, ny: usize) -> [&'s mut [Complex64]; 3] {
        let [s0, s1, s2] = spectra;
        [
            &mut s0[r * ny..(r + 1) * ny],
            &mut s1[r * ny..(r + 1) * ny],
            &mut s2[r * ny..(r + 1) * ny],
        ]
    }
    if 2 * m1 <= h {
        row(low, m1 - a, ny)
    } else {
        row(high, m1 - hb, ny)
    }
}

/// The plans of the `packed` kernel, shared by its parts.
struct Plans {
    h: usize,
    ny: usize,
    block: usize,
    row_fwd: Arc<dyn Fft<f64>>,
    row_inv: Arc<dyn Fft<f64>>,
    col_fwd: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
    /// per m1 = 0..=h, the split's c = -i w^m1 / 2 (w = exp(-2 pi i / nx))
    split_c: Vec<Complex64>,
    /// per m1 = 0..=h, the merge's c = i conj(w^m1)
    merge_c: Vec<Complex64>,
    /// the CPU has AVX2 and FMA (see [`pair_rows`])
    avx: bool,
}

impl Plans {
    /// Forward column pass of the units u0..u1 (a band of the part of units a..; its high rows
    /// from `hb`): the columns of `z` gathered, transformed into the spectrum's rows and split.
    fn forward_band(
        &self,
        z: &[Complex64],
        (u0, u1): (usize, usize),
        (a, hb): (usize, usize),
        low: &mut [Complex64],
        high: &mut [Complex64],
        w: &mut PairBandBuffers,
    ) {
        let (h, ny, col, sc) = (self.h, self.ny, &self.col_fwd, &self.split_c);
        let stride = ny + PAD;
        // columns u0..u1, and their mirrors h0..h1 (= h - u for u in u0..u1, u >= 1)
        let (h0, h1) = (high_start(h, u1), high_start(h, u0).min(h));
        let (nl, nh) = (u1 - u0, h1.saturating_sub(h0));
        gather_columns(z, h, u0, nl, &mut w.band, stride);
        gather_columns(z, h, h0, nh, &mut w.band[nl * stride..], stride);
        let lows = &mut low[(u0 - a) * ny..(u1 - a) * ny];
        for (j, o) in lows.chunks_exact_mut(ny).enumerate() {
            col.process_outofplace_with_scratch(&mut w.band[j * stride..j * stride + ny], o, &mut w.fft);
        }
        let highs = &mut high[(h0 - hb) * ny..(h0 - hb + nh) * ny];
        for (j, o) in highs.chunks_exact_mut(ny).enumerate() {
            let c = (nl + j) * stride;
            col.process_outofplace_with_scratch(&mut w.band[c..c + ny], o, &mut w.fft);
        }
        for u in u0..u1 {
            let row = &mut low[(u - a) * ny..(u - a + 1) * ny];
            if u == 0 {
                split_zero(row, &mut high[(h - hb) * ny..(h + 1 - hb) * ny]);
            } else if 2 * u == h {
                self_row(row, 0.5, sc[u]);
            } else {
                let mirror = &mut high[(h - u - hb) * ny..(h - u + 1 - hb) * ny];
                pair_rows(self.avx, row, mirror, 0.5, sc[u], sc[h - u]);
            }
        }
    }

    /// Inverse column pass of unit u (of the part of units a..; its high rows from `hb`): merge
    /// in place, column FFTs in place.
    fn inverse_unit(
        &self,
        u: usize,
        (a, hb): (usize, usize),
        low: &mut [Complex64],
        high: &mut [Complex64],
        fft: &mut [Complex64],
    ) {
        let (h, ny, col, mc) = (self.h, self.ny, &self.col_inv, &self.merge_c);
        let row = &mut low[(u - a) * ny..(u - a + 1) * ny];
        if u == 0 {
            merge_zero(row, &high[(h - hb) * ny..(h + 1 - hb) * ny]);
        } else if 2 * u == h {
            self_row(row, 1.0, mc[u]);
        } else {
            let mirror = &mut high[(h - u - hb) * ny..(h - u + 1 - hb) * ny];
            pair_rows(self.avx, row, mirror, 1.0, mc[u], mc[h - u]);
            self.col_inv.process_with_scratch(mirror, fft);
        }
        col.process_with_scratch(row, fft);
    }

    /// Inverse row pass of the field rows from y0 (`out`, whole rows): gathered from the
    /// spectrum straight into the field, FFT in place.
    fn inverse_rows(&self, spec: &[Complex64], y0: usize, out: &mut [f64], fft: &mut [Complex64]) {
        let (h, ny) = (self.h, self.ny);
        let z = as_complex(out);
        let height = z.len() / h;
        for m1 in 0..h {
            if m1 + 8 < h {
                prefetch_range(&spec[(m1 + 8) * ny + y0..(m1 + 8) * ny + y0 + height]);
            }
            for (i, v) in spec[m1 * ny + y0..m1 * ny + y0 + height].iter().enumerate() {
                z[i * h + m1] = *v;
            }
        }
        self.row_inv.process_with_scratch(z, fft);
    }
}

/// Plans and buffers of the `packed` kernel.
pub(super) struct Packed {
    plans: Plans,
    /// first unit of each part, and h/2 + 1 at the end
    bounds: Vec<usize>,
    work: Vec<PairBandBuffers>,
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
        let w = |m: usize| Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * m as f64 / nx as f64);
        let split_c = (0..=h).map(|m| Complex64::new(0.0, -0.5) * w(m)).collect();
        let merge_c = (0..=h).map(|m| Complex64::new(0.0, 1.0) * w(m).conj()).collect();
        let n = parts(parallel).min(h / 2 + 1);
        let work = (0..n)
            .map(|_| PairBandBuffers {
                band: vec![Complex64::default(); 2 * block * (ny + PAD)],
                fft: vec![Complex64::default(); fft_len],
            })
            .collect();
        Self {
            plans: Plans {
                h,
                ny,
                block,
                row_fwd,
                row_inv,
                col_fwd,
                col_inv,
                split_c,
                merge_c,
                avx: has_avx2_fma(),
            },
            bounds: unit_bounds(h, n),
            work,
        }
    }
}

impl Pair for Packed {
    fn forward(&mut self, real: &mut [f64], spec: &mut [Complex64]) {
        let p = &self.plans;
        let (h, k) = (p.h, p.block);
        let z = as_complex(real);
        split1(z, h, &mut self.work, |_, rows, w| {
            p.row_fwd.process_with_scratch(rows, &mut w.fft)
        });
        let z: &[Complex64] = z;
        over_units(
            p,
            &self.bounds,
            [&mut *spec],
            &mut self.work,
            &|a, b, [low], [high], w| {
                for u0 in (a..b).step_by(k) {
                    p.forward_band(z, (u0, (u0 + k).min(b)), (a, high_start(h, b)), low, high, w);
                }
            },
        );
    }

    fn inverse(&mut self, spec: &mut [Complex64], real: &mut [f64]) {
        let p = &self.plans;
        let (h, k) = (p.h, p.block);
        over_units(
            p,
            &self.bounds,
            [&mut *spec],
            &mut self.work,
            &|a, b, [low], [high], w| {
                for u in a..b {
                    p.inverse_unit(u, (a, high_start(h, b)), low, high, &mut w.fft);
                }
            },
        );
        let spec: &[Complex64] = spec;
        // units: blocks of k field rows (2h reals each), gathered straight into the field
        split1(real, k * 2 * h, &mut self.work, |first_block, out, w| {
            for (b, out) in out.chunks_mut(k * 2 * h).enumerate() {
                p.inverse_rows(spec, (first_block + b) * k, out, &mut w.fft);
            }
        });
    }

    fn stages(&self) -> bool {
        true
    }

    fn evaluate(&mut self, spec: [&mut [Complex64]; 3], fields: [&mut [f64]; 4], work: &dyn Stages) {
        let p = &self.plans;
        let (h, ny, k) = (p.h, p.ny, p.block);
        let [s0, s1, s2] = spec;
        over_units(
            p,
            &self.bounds,
            [&mut *s0, &mut *s1, &mut *s2],
            &mut self.work,
            &|a, b, mut low, mut high, w| {
                let hb = high_start(h, b);
                for u in a..b {
                    for m1 in owned_rows(h, u) {
                        let [r0, r1, r2] = rows_of(h, ny, (a, hb), &mut low, &mut high, m1);
                        work.spectra_in(m1, [&mut *r0, r2]);
                        work.derivative().row_in(m1, r0, r1);
                    }
                    for (low, high) in low.iter_mut().zip(high.iter_mut()) {
                        p.inverse_unit(u, (a, hb), low, high, &mut w.fft);
                    }
                }
            },
        );
        let [f0, f1, f2, f3] = fields;
        let spec: [&[Complex64]; 3] = [&*s0, &*s1, &*s2];
        let rows = k * 2 * h;
        split_each(
            [&mut *f0, &mut *f1, &mut *f2, &mut *f3],
            rows,
            &mut self.work,
            &|part, first_block, fields, w| {
                for (b, [f0, f1, f2, f3]) in chunks_each(fields, rows).enumerate() {
                    for (s, f) in spec.iter().zip([&mut *f0, &mut *f1, &mut *f2]) {
                        p.inverse_rows(s, (first_block + b) * k, f, &mut w.fft);
                    }
                    work.fields(part, [&mut *f0, &mut *f1, &mut *f2, &mut *f3]);
                    for f in [f3, f1, f2] {
                        p.row_fwd.process_with_scratch(as_complex(f), &mut w.fft);
                    }
                }
            },
        );
        let z: [&[Complex64]; 3] = [&*as_complex(f3), &*as_complex(f1), &*as_complex(f2)];
        over_units(
            p,
            &self.bounds,
            [s0, s1, s2],
            &mut self.work,
            &|a, b, mut low, mut high, w| {
                let hb = high_start(h, b);
                for u0 in (a..b).step_by(k) {
                    let u1 = (u0 + k).min(b);
                    for ((z, low), high) in z.iter().zip(low.iter_mut()).zip(high.iter_mut()) {
                        p.forward_band(z, (u0, u1), (a, hb), low, high, w);
                    }
                    for m1 in (u0..u1).flat_map(|u| owned_rows(h, u)) {
                        let [r0, r1, r2] = rows_of(h, ny, (a, hb), &mut low, &mut high, m1);
                        work.derivative().row_out(m1, r0, r1);
                        work.spectra_out([r0, r2]);
                    }
                }
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::check_every_block;
    use super::super::Kernel;
    use super::*;

    #[test]
    fn packed_matches_naive_dft_for_every_block() {
        check_every_block(Kernel::Packed, &[1, 3, 8, 32]);
    }

    /// Parts cover the units once, in order, balanced by columns to within two.
    #[test]
    fn unit_bounds_balance_columns() {
        let columns =
            |h: usize, a: usize, b: usize| (a..b).map(|u| if u == 0 || 2 * u == h { 1 } else { 2 }).sum::<usize>();
        for h in [1, 2, 3, 4, 17, 64, 512] {
            for parts in 1..=4 {
                let b = unit_bounds(h, parts);
                assert_eq!((b[0], b[parts], b.len()), (0, h / 2 + 1, parts + 1));
                assert!(b.windows(2).all(|w| w[0] <= w[1]), "{h} {parts}: {b:?}");
                if h >= 2 * parts {
                    for w in b.windows(2) {
                        let c = columns(h, w[0], w[1]) as f64;
                        assert!((c - h as f64 / parts as f64).abs() <= 2.0, "{h} {parts}: {b:?}");
                    }
                }
            }
        }
    }
}
