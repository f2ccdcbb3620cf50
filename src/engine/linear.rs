//! The linear operator that every scheme treats implicitly or exactly (MODEL 6):
//!
//! ```text
//! Lambda(k) = Lambda_s(k) + 2 beta |k|^4,   Lambda_s(k) = S + 2 A1 k1^2 + 2 A2 k2^2
//! d u^/dt = -Lambda u^ + N^(u),             N^ = Lambda_s u^ - G^(u)
//! ```
//!
//! so that d u/dt = -(G + 2 beta Lap^2 u) exactly, whatever S, A1, A2 are. The stabilisation
//! constants follow the bounds of the second variation ([`super::flow::Bounds`]): they are
//! raised, with headroom, whenever a state needs more, and never lowered, so the factors of a
//! scheme are rebuilt rarely (and when dt changes).

use rayon::prelude::*;
use rustfft::num_complex::Complex64;

use super::flow::Bounds;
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

/// Lambda and Lambda_s per mode, in the transposed spectral layout.
pub struct Linear {
    stab: Stabilisation,
    beta: f64,
    lam_s: Vec<f64>,
    lam: Vec<f64>,
    version: u64,
    ny: usize,
}

impl Linear {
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
            lam: vec![0.0; n],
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
        let (st, beta, ny) = (self.stab, self.beta, self.ny);
        self.lam_s
            .par_chunks_mut(ny)
            .zip(self.lam.par_chunks_mut(ny))
            .enumerate()
            .for_each(|(m1, (ls, l))| {
                for m2 in 0..ny {
                    let (q1, q2) = (grid.k1sq[m1], grid.k2sq[m2]);
                    ls[m2] = st.s + 2.0 * st.a1 * q1 + 2.0 * st.a2 * q2;
                    l[m2] = ls[m2] + 2.0 * beta * (q1 + q2) * (q1 + q2);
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

    /// Lambda per mode.
    pub fn lambda(&self) -> &[f64] {
        &self.lam
    }

    /// `out = Lambda_s u^ - G^` (the explicit part N^).
    pub fn explicit(&self, u_hat: &[Complex64], g_hat: &[Complex64], out: &mut [Complex64]) {
        out.par_iter_mut()
            .zip(u_hat.par_iter().zip(g_hat.par_iter()))
            .zip(self.lam_s.par_iter())
            .for_each(|((o, (u, g)), ls)| *o = u * ls - g);
    }
}
