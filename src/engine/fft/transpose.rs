//! Cache-blocked out-of-place transpose of row-major matrices.

use rayon::prelude::*;

/// Edge of the square tiles used by the solver's kernels: 16 x 16 complex f64 = 4 KiB per
/// tile, so a source and a destination tile sit in L1 together (the block-size sweep of
/// `thinning bench fft` and BENCHMARKS.md compare 8..64).
pub const BLOCK: usize = 16;

/// `dst[c * rows + r] = src[r * cols + c]` for a `rows x cols` source, in `block x block`
/// tiles; parallel over bands of `block` destination rows when `parallel`.
pub fn transpose<T: Copy + Send + Sync>(
    src: &[T],
    dst: &mut [T],
    rows: usize,
    cols: usize,
    block: usize,
    parallel: bool,
) {
    debug_assert_eq!(src.len(), rows * cols);
    debug_assert_eq!(dst.len(), rows * cols);
    let block = block.max(1);
    // one band: `block` destination rows (= source columns) starting at column `band * block`
    let band = |(band, out): (usize, &mut [T])| {
        let c0 = band * block;
        let c1 = (c0 + block).min(cols);
        for r0 in (0..rows).step_by(block) {
            let r1 = (r0 + block).min(rows);
            for c in c0..c1 {
                let o = &mut out[(c - c0) * rows..(c - c0 + 1) * rows];
                for r in r0..r1 {
                    o[r] = src[r * cols + c];
                }
            }
        }
    };
    if parallel {
        dst.par_chunks_mut(block * rows).enumerate().for_each(band);
    } else {
        dst.chunks_mut(block * rows).enumerate().for_each(band);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transpose_of_odd_shapes_is_exact_for_every_block_and_both_modes() {
        for (rows, cols) in [(1, 7), (7, 1), (17, 33), (64, 40)] {
            for block in [1, 8, 16, 64] {
                for parallel in [false, true] {
                    let src: Vec<usize> = (0..rows * cols).collect();
                    let mut dst = vec![0; rows * cols];
                    transpose(&src, &mut dst, rows, cols, block, parallel);
                    for r in 0..rows {
                        for c in 0..cols {
                            assert_eq!(dst[c * rows + r], src[r * cols + c]);
                        }
                    }
                }
            }
        }
    }
}
