//! The periodic grid and its wavenumbers.
//!
//! Conventions: a real field has shape `[ny, nx]` (row-major, X1 contiguous). Its spectrum is
//! the real-to-complex transform along X1 (`nc = nx/2 + 1` modes m1 = 0..nx/2) followed by the
//! complex transform along X2, stored *transposed*, shape `[nc, ny]`, X2 modes contiguous in the
//! FFT order m2 = 0, 1, .., ny/2, -(ny/2 - 1), .., -1. Wavenumbers k = 2 pi m / L.
//!
//! Nyquist modes (m1 = nx/2 for even nx, m2 = ny/2 for even ny) are real cosine modes on the
//! grid: first derivatives (odd in k) are set to zero there, second derivatives keep k^2. A
//! one-dimensional scene has ny = 1: k2 = 0 and no transform along X2 is done.

use std::f64::consts::PI;

use thiserror::Error;

use crate::number::Num;

/// A grid that cannot be made; each variant holds what was asked for.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum GridError {
    /// a point count of zero
    #[error("both entries must be >= 1 (got [{}, {}])", n[0], n[1])]
    NoPoints {
        /// the point counts asked for
        n: [usize; 2],
    },
    /// more points than a field of f64 (or its spectrum) can address: more than `isize::MAX` bytes
    #[error("[{}, {}] points: a field of them would exceed the largest possible allocation ({} bytes)", n[0], n[1], isize::MAX)]
    TooLarge {
        /// the point counts asked for
        n: [usize; 2],
    },
    /// a period that is not finite and > 0
    #[error("both entries must be finite and > 0 (got [{}, {}])", Num(length[0]), Num(length[1]))]
    BadLength {
        /// the periods asked for
        length: [f64; 2],
    },
}

/// A periodic rectangle of `length[0] x length[1]` thicknesses on `n[0] x n[1]` points.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// points along X1, X2
    pub n: [usize; 2],
    /// periods along X1, X2 (in film thicknesses)
    pub length: [f64; 2],
    /// k1 for m1 = 0..nc (first-derivative multiplier: zero at Nyquist)
    pub k1: Vec<f64>,
    /// k2 in FFT order (first-derivative multiplier: zero at Nyquist)
    pub k2: Vec<f64>,
    /// k1^2 (Nyquist kept)
    pub k1sq: Vec<f64>,
    /// k2^2 (Nyquist kept)
    pub k2sq: Vec<f64>,
}

/// Signed FFT-order mode number of index `i` on `n` points.
pub fn mode_number(i: usize, n: usize) -> i64 {
    if i <= n / 2 {
        i as i64
    } else {
        i as i64 - n as i64
    }
}

impl Grid {
    /// A grid of `n` >= 1 points with periods `length` > 0. The point counts are checked before
    /// anything is allocated: a field (and its spectrum) must be addressable. That the run it is
    /// for fits in memory is [`super::memory`]'s question, asked before this.
    pub fn new(n: [usize; 2], length: [f64; 2]) -> Result<Self, GridError> {
        let [nx, ny] = n;
        if nx == 0 || ny == 0 {
            return Err(GridError::NoPoints { n });
        }
        let nc = nx / 2 + 1;
        // the spectrum (16 bytes a mode) is the larger of the two, at most one field plus a column
        let spectrum_bytes = nc.checked_mul(ny).and_then(|m| m.checked_mul(16));
        let field_bytes = nx.checked_mul(ny).and_then(|p| p.checked_mul(8));
        if spectrum_bytes
            .zip(field_bytes)
            .is_none_or(|(s, f)| s.max(f) > isize::MAX as usize)
        {
            return Err(GridError::TooLarge { n });
        }
        if !length.iter().all(|l| l.is_finite() && *l > 0.0) {
            return Err(GridError::BadLength { length });
        }
        let wave = |m: i64, l: f64| 2.0 * PI * m as f64 / l;
        let k1sq: Vec<f64> = (0..nc).map(|i| wave(i as i64, length[0]).powi(2)).collect();
        let k1: Vec<f64> = (0..nc)
            .map(|i| {
                if nx.is_multiple_of(2) && i == nx / 2 {
                    0.0
                } else {
                    wave(i as i64, length[0])
                }
            })
            .collect();
        let k2sq: Vec<f64> = (0..ny).map(|i| wave(mode_number(i, ny), length[1]).powi(2)).collect();
        let k2: Vec<f64> = (0..ny)
            .map(|i| {
                if ny.is_multiple_of(2) && i == ny / 2 {
                    0.0
                } else {
                    wave(mode_number(i, ny), length[1])
                }
            })
            .collect();
        Ok(Self {
            n,
            length,
            k1,
            k2,
            k1sq,
            k2sq,
        })
    }

    /// Number of X1 modes of the half spectrum, nx/2 + 1.
    pub fn nc(&self) -> usize {
        self.n[0] / 2 + 1
    }

    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.n[0] * self.n[1]
    }

    /// Never empty: n >= 1 along both axes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Is this a one-dimensional scene (ny = 1)?
    pub fn is_1d(&self) -> bool {
        self.n[1] == 1
    }

    /// Grid spacings.
    pub fn spacing(&self) -> [f64; 2] {
        [self.length[0] / self.n[0] as f64, self.length[1] / self.n[1] as f64]
    }

    /// Is column `m1` of the half spectrum its own conjugate column (m1 = 0, and m1 = nx/2 for
    /// even nx)? Its X1 transform is real, so the column of a real field is Hermitian in m2:
    /// (m1, m2) and (m1, -m2) are conjugates, and m2 = 0 (and ny/2 for even ny) are real.
    pub fn is_real_column(&self, m1: usize) -> bool {
        m1 == 0 || (self.n[0].is_multiple_of(2) && m1 == self.n[0] / 2)
    }

    /// Weight of X1 mode `m1` in sums over the full spectrum from the half spectrum: modes
    /// 0 < m1 < nx/2 stand for themselves and their conjugates.
    pub fn half_weight(&self, m1: usize) -> f64 {
        if self.is_real_column(m1) {
            1.0
        } else {
            2.0
        }
    }
}
