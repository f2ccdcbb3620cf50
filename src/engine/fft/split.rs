//! Static splitting of a pass into one contiguous part per thread, each part with its own
//! scratch, so that a transform allocates nothing. One part runs inline, without rayon.

use rayon::prelude::*;

/// Run `f(first_unit, a_part, b_part, scratch)` over `scratch.len()` parts of whole units:
/// `a` is made of units of `ua` elements, `b` of units of `ub` elements, the same number of units
/// (the last unit may be short, as with `chunks`).
pub(super) fn split2<A: Send, B: Send, S: Send>(
    a: &mut [A],
    ua: usize,
    b: &mut [B],
    ub: usize,
    scratch: &mut [S],
    f: impl Fn(usize, &mut [A], &mut [B], &mut S) + Sync,
) {
    let units = a.len().div_ceil(ua);
    if scratch.len() == 1 || units <= 1 {
        f(0, a, b, &mut scratch[0]);
        return;
    }
    let per = units.div_ceil(scratch.len());
    a.par_chunks_mut(per * ua)
        .zip(b.par_chunks_mut(per * ub))
        .zip(scratch.par_iter_mut())
        .enumerate()
        .for_each(|(i, ((a, b), s))| f(i * per, a, b, s));
}

/// [`split2`] over one slice.
pub(super) fn split1<A: Send, S: Send>(
    a: &mut [A],
    ua: usize,
    scratch: &mut [S],
    f: impl Fn(usize, &mut [A], &mut S) + Sync,
) {
    let units = a.len().div_ceil(ua);
    if scratch.len() == 1 || units <= 1 {
        f(0, a, &mut scratch[0]);
        return;
    }
    let per = units.div_ceil(scratch.len());
    a.par_chunks_mut(per * ua)
        .zip(scratch.par_iter_mut())
        .enumerate()
        .for_each(|(i, (a, s))| f(i * per, a, s));
}

/// [`split1`] over `N` slices of the same shape, cut at the same units, by recursive halving
/// (one rayon job per part, nothing allocated): `f(part, first_unit, parts_of_slices, scratch)`.
/// A part may be empty when there are fewer units than parts.
pub(super) fn split_each<T: Send, S: Send, const N: usize>(
    slices: [&mut [T]; N],
    unit: usize,
    scratch: &mut [S],
    f: &(impl Fn(usize, usize, [&mut [T]; N], &mut S) + Sync),
) {
    let units = slices[0].len().div_ceil(unit);
    let per = units.div_ceil(scratch.len()).max(1);
    halves(0, slices, unit * per, per, scratch, f);
}

/// The parts `part..part + scratch.len()` of [`split_each`], `len` elements (`per` units) each.
fn halves<T: Send, S: Send, const N: usize>(
    part: usize,
    slices: [&mut [T]; N],
    len: usize,
    per: usize,
    scratch: &mut [S],
    f: &(impl Fn(usize, usize, [&mut [T]; N], &mut S) + Sync),
) {
    if scratch.len() == 1 {
        return f(part, part * per, slices, &mut scratch[0]);
    }
    let m = scratch.len() / 2;
    let (a, b) = cut(slices, m * len);
    let (sa, sb) = scratch.split_at_mut(m);
    rayon::join(
        || halves(part, a, len, per, sa, f),
        || halves(part + m, b, len, per, sb, f),
    );
}

/// The `unit`-long chunks of `N` slices of the same length, together (the last may be short).
pub(super) fn chunks_each<T, const N: usize>(
    slices: [&mut [T]; N],
    unit: usize,
) -> impl Iterator<Item = [&mut [T]; N]> {
    let mut rest = slices;
    std::iter::from_fn(move || {
        if rest.iter().all(|s| s.is_empty()) {
            return None;
        }
        let (head, tail) = cut(
            std::mem::replace(&mut rest, std::array::from_fn(|_| <&mut [T]>::default())),
            unit,
        );
        rest = tail;
        Some(head)
    })
}

/// Each slice cut at `at` (or its end).
pub(super) fn cut<T, const N: usize>(slices: [&mut [T]; N], at: usize) -> ([&mut [T]; N], [&mut [T]; N]) {
    let mut tails: [&mut [T]; N] = std::array::from_fn(|_| <&mut [T]>::default());
    let mut i = 0;
    let heads = slices.map(|s| {
        let (a, b) = s.split_at_mut(at.min(s.len()));
        tails[i] = b;
        i += 1;
        a
    });
    (heads, tails)
}

/// Gather columns `c0..c0 + width` of the row-major matrix `src` (rows of `cols` values) into
/// `band`, column j at `band[j * stride..]` (the column passes of `strided` and `packed`).
pub(super) fn gather_columns<T: Copy>(src: &[T], cols: usize, c0: usize, width: usize, band: &mut [T], stride: usize) {
    if width == 0 {
        return;
    }
    let rows = src.len() / cols;
    for (y, row) in src.chunks_exact(cols).enumerate() {
        if y + AHEAD < rows {
            prefetch_range(&src[(y + AHEAD) * cols + c0..(y + AHEAD) * cols + c0 + width]);
        }
        for (j, v) in row[c0..c0 + width].iter().enumerate() {
            band[j * stride + y] = *v;
        }
    }
}

/// Rows ahead that [`gather_columns`] prefetches.
const AHEAD: usize = 8;

/// Prefetch the cache lines of `s` into L1. The column gathers read a few cache lines from each
/// of many rows 4 KiB or more apart; the hardware prefetchers do not follow strides across pages,
/// so the gathers ask for the rows a few iterations ahead themselves.
#[inline(always)]
pub(super) fn prefetch_range<T>(s: &[T]) {
    #[cfg(not(target_arch = "x86_64"))]
    let _ = s;
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let p = s.as_ptr().cast::<i8>();
        let bytes = std::mem::size_of_val(s);
        let mut o = 0;
        while o < bytes {
            // SAFETY: a prefetch is a hint; it never faults, whatever the address
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(o)) };
            o += 64;
        }
        if bytes > 0 {
            // SAFETY: as above
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(bytes - 1)) };
        }
    }
}

/// Parts for a plan made now: one per thread of the current rayon pool when `parallel`.
pub(super) fn parts(parallel: bool) -> usize {
    if parallel {
        rayon::current_num_threads().max(1)
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every unit is visited once, with its own index, in parts of whole units.
    #[test]
    fn parts_cover_every_unit_once() {
        for parts in [1, 2, 3, 7] {
            let (ua, ub) = (3, 2);
            let mut a = vec![0usize; 10 * ua];
            let mut b = vec![0usize; 10 * ub];
            let mut scratch = vec![0usize; parts];
            split2(&mut a, ua, &mut b, ub, &mut scratch, |first, a, b, _| {
                for (u, (x, y)) in a.chunks_mut(ua).zip(b.chunks_mut(ub)).enumerate() {
                    x.fill(first + u + 1);
                    y.fill(first + u + 1);
                }
            });
            for u in 0..10 {
                assert!(
                    a[u * ua..(u + 1) * ua].iter().all(|&v| v == u + 1),
                    "{parts} parts, unit {u}"
                );
                assert!(b[u * ub..(u + 1) * ub].iter().all(|&v| v == u + 1));
            }
            let mut c = vec![0usize; 10 * ua];
            split1(&mut c, ua, &mut scratch, |first, c, _| {
                for (u, x) in c.chunks_mut(ua).enumerate() {
                    x.fill(first + u + 1);
                }
            });
            assert_eq!(a, c);
            let (mut d, mut e) = (vec![0usize; 10 * ua], vec![0usize; 10 * ua]);
            split_each([&mut d, &mut e], ua, &mut scratch, &|part, first, [d, e], _| {
                assert!(part < parts);
                for (u, (x, y)) in d.chunks_mut(ua).zip(e.chunks_mut(ua)).enumerate() {
                    x.fill(first + u + 1);
                    y.fill(first + u + 1);
                }
            });
            assert_eq!((&a, &a), (&d, &e), "{parts} parts");
        }
    }
}
