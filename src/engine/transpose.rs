//! Cache-blocked out-of-place transpose of row-major matrices, parallel over row blocks.

use rayon::prelude::*;

/// Edge of the square tiles: 16 x 16 complex f64 = 4 KiB per tile, two tiles in L1.
const BLOCK: usize = 16;

/// `dst[c * rows + r] = src[r * cols + c]` for a `rows x cols` source.
pub fn transpose<T: Copy + Send + Sync>(src: &[T], dst: &mut [T], rows: usize, cols: usize) {
    debug_assert_eq!(src.len(), rows * cols);
    debug_assert_eq!(dst.len(), rows * cols);
    // parallel over bands of BLOCK destination rows (= source columns)
    dst.par_chunks_mut(BLOCK * rows).enumerate().for_each(|(band, out)| {
        let c0 = band * BLOCK;
        let c1 = (c0 + BLOCK).min(cols);
        for r0 in (0..rows).step_by(BLOCK) {
            let r1 = (r0 + BLOCK).min(rows);
            for c in c0..c1 {
                let o = &mut out[(c - c0) * rows..(c - c0 + 1) * rows];
                for r in r0..r1 {
                    o[r] = src[r * cols + c];
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transpose_of_odd_shapes_is_exact() {
        for (rows, cols) in [(1, 7), (7, 1), (17, 33), (64, 40)] {
            let src: Vec<usize> = (0..rows * cols).collect();
            let mut dst = vec![0; rows * cols];
            transpose(&src, &mut dst, rows, cols);
            for r in 0..rows {
                for c in 0..cols {
                    assert_eq!(dst[c * rows + r], src[r * cols + c]);
                }
            }
        }
    }
}
