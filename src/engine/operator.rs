//! The linear operator that every scheme treats implicitly or exactly (MODEL 6):
//!
//! ```text
//! Lambda(k) = Lambda_s(k) + 2 beta |k|^4,   Lambda_s(k) = S + 2 A1 k1^2 + 2 A2 k2^2
//! d u^/dt = -Lambda u^ + N^(u),             N^ = Lambda_s u^ - G^(u)
//! ```
//!
//! so that d u/dt = -(G + 2 beta Lap^2 u) exactly, whatever S, A1, A2 are. The stabilisation
//! constants follow the bounds of the second variation ([`super::bounds::Bounds`]): they are
//! raised, with headroom, whenever a state needs more, and never lowered, so the factors of a
//! scheme are rebuilt rarely (and when dt changes).

use rayon::prelude::*;

use super::bounds::Bounds;
use super::grid::Grid;

/// Factor by which a constant is raised above what the state needs.
const HEADROOM: f64 = 1.25;

/// Stabilisation constants S, A1, A2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stabilisation {
    /// S >= max |phi''| + ...
    pub s: f64,
    /// A1 >= max |a1| + ...
    pub a1: f64,
    /// A2 >= max |a2| + ...
    pub a2: f64,
}

/// Lambda_s per mode, in the transposed spectral layout; Lambda from it on demand (half a
/// field-sized array: only the rare factor rebuilds of the schemes read Lambda).
pub struct Operator {
    stab: Stabilisation,
    beta: f64,
    lam_s: Vec<f64>,
    /// k1^2 per X1 mode and k2^2 per X2 mode, for Lambda
    k1sq: Vec<f64>,
    k2sq: Vec<f64>,
    version: u64,
    ny: usize,
}

impl Operator {
    /// The operator for `grid` with constants covering `bounds`.
    pub fn new(grid: &Grid, beta: f64, bounds: &Bounds) -> Self {
        let n = grid.nc() * grid.n[1];
        let mut lin = Self {
            stab: Stabilisation {
                s: 0.0,
                a1: 0.0,
                a2: 0.0,
            },
            beta,
            lam_s: vec![0.0; n],
            k1sq: grid.k1sq.clone(),
            k2sq: grid.k2sq.clone(),
            version: 0,
            ny: grid.n[1],
        };
        lin.cover(grid, bounds);
        lin
    }

    /// Raise the constants if `bounds` needs more; returns whether anything changed.
    pub fn cover(&mut self, grid: &Grid, b: &Bounds) -> bool {
        let raise = |have: f64, need: f64| if need > have { HEADROOM * need } else { have };
        let next = Stabilisation {
            s: raise(self.stab.s, b.s_need),
            a1: raise(self.stab.a1, b.a1_need),
            a2: raise(self.stab.a2, b.a2_need),
        };
        if next == self.stab && self.version > 0 {
            return false;
        }
        self.stab = next;
        self.version += 1;
        let (st, ny) = (self.stab, self.ny);
        self.lam_s.par_chunks_mut(ny).enumerate().for_each(|(m1, ls)| {
            let q1 = grid.k1sq[m1];
            for (l, &q2) in ls.iter_mut().zip(&grid.k2sq) {
                *l = st.s + 2.0 * st.a1 * q1 + 2.0 * st.a2 * q2;
            }
        });
        true
    }

    /// The constants in force.
    pub fn stabilisation(&self) -> Stabilisation {
        self.stab
    }

    /// Incremented whenever the constants change (schemes key their factors on it).
    pub fn version(&self) -> u64 {
        self.version
    }

    /// Lambda = Lambda_s + 2 beta |k|^4 per mode, computed as it is read.
    pub fn lambda(&self) -> impl IndexedParallelIterator<Item = f64> + '_ {
        let (beta, ny) = (self.beta, self.ny);
        self.lam_s.par_iter().enumerate().map(move |(i, &ls)| {
            let q = self.k1sq[i / ny] + self.k2sq[i % ny];
            ls + 2.0 * beta * q * q
        })
    }

    /// Lambda_s per mode (the explicit part is N^ = Lambda_s u^ - G^, formed mode by mode by the
    /// schemes, [`super::scheme`], so that no scheme stores it).
    pub fn lambda_s(&self) -> &[f64] {
        &self.lam_s
    }
}
