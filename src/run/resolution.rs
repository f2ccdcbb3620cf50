//! Whether a run's grid resolves what grew, and whether what grew is inside the model's
//! long-wave range: the linear theory (docs/model.md 5.2) at the state where the run failed.
//!
//! Along the unstable direction a mode of wavenumber k grows at
//! sigma(k) = -(phi'' + 2 a k^2 + 2 beta k^4). The reference state is the homogeneous state of
//! the first failure event's output (of the last output when nothing failed); when that output
//! is past the fold, the last state on the branch before it.
//! - beta > 0, a < 0 and sigma(k_f) = -phi'' + a^2 / (2 beta) > 0: the fastest mode is
//!   k_f = sqrt(-a / (2 beta)), of wavelength 2 pi / k_f (in undeformed thicknesses, the unit of
//!   lengths). The unstable band is k^2 < k_f^2 (1 + sqrt(1 - 2 beta phi'' / a^2)) <= 2 k_f^2;
//!   the quadratic terms of the flow make from two unstable modes their sum, up to 2 sqrt 2 k_f.
//!   The grid resolves the mode when its Nyquist wavenumber pi / dx (dx the coarser spacing)
//!   holds that: at least [`RESOLVED_POINTS`] = 4 sqrt 2 points per fastest wavelength.
//! - beta = 0, a < 0: every k above the neutral k_n grows, the faster the shorter; the fastest
//!   mode is the grid's own cut-off, and the grid decides the outcome: not resolved, no
//!   wavelength.
//! - nothing unstable (a >= 0, or sigma(k_f) <= 0): nothing to resolve.
//!
//! The thin-film energy is the long-wave expansion of the 3-D film's (k h << 1); the run's
//! prediction is inside that range when the fastest wavelength is at least 2 pi thicknesses
//! (k_f h <= 1), or nothing short grew.

use serde::Serialize;

use super::Output;
use crate::engine::Grid;
use crate::model::stability::{Linearisation, LONG_WAVE_K};
use crate::model::Film;

/// Grid points per fastest wavelength at or above which the grid resolves the fastest mode:
/// 4 sqrt 2, so that the Nyquist wavenumber is at least 2 sqrt 2 k_f (see the module's text).
pub const RESOLVED_POINTS: f64 = 4.0 * std::f64::consts::SQRT_2;

/// The shortest fastest wavelength, in undeformed thicknesses, inside the long-wave range:
/// 2 pi / [`LONG_WAVE_K`] (k_f h <= 1).
pub const LONG_WAVE: f64 = std::f64::consts::TAU / LONG_WAVE_K;

/// What the linear theory says of the run's grid (the summary's keys).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Resolution {
    /// 2 pi / k_f in thicknesses; null when nothing is unstable or the fastest mode is the
    /// grid's cut-off (beta = 0)
    pub fastest_wavelength: Option<f64>,
    /// grid points per fastest wavelength along the coarser axis (null likewise)
    pub points_per_wavelength: Option<f64>,
    /// the fastest mode has at least [`RESOLVED_POINTS`] points (true when nothing is unstable,
    /// false when the fastest mode is the cut-off)
    pub resolved: bool,
    /// the fastest wavelength is at least [`LONG_WAVE`] thicknesses (true when nothing short grew)
    pub long_wave: bool,
    /// E of the state the linear theory was taken at (null without one: no homogeneous state
    /// at or before the reference output)
    pub resolution_field: Option<f64>,
}

impl Resolution {
    /// Nothing unstable, or no state to ask: nothing to resolve.
    const NOTHING: Self = Self {
        fastest_wavelength: None,
        points_per_wavelength: None,
        resolved: true,
        long_wave: true,
        resolution_field: None,
    };

    /// The resolution of `grid` for `film` and `beta` at the homogeneous state of `series`'s
    /// output `reference` (or the last before it that has one, never the output `fold` past the
    /// fold).
    pub fn of(film: &Film, beta: f64, grid: &Grid, series: &[Output], reference: usize, fold: Option<usize>) -> Self {
        let state = series
            .iter()
            .enumerate()
            .take(reference + 1)
            .rev()
            .filter(|&(i, _)| Some(i) != fold)
            .find_map(|(_, o)| o.lambda3_homogeneous.map(|l3| (l3, o.diagnostics.e)));
        let Some((l3, e)) = state else {
            return Self::NOTHING;
        };
        let Ok(lin) = Linearisation::of_state(film, e, l3) else {
            return Self::NOTHING;
        };
        Self {
            resolution_field: Some(e),
            ..Self::at(&lin, beta, grid)
        }
    }

    /// The resolution of `grid` for the linearisation `lin` and `beta` (see the module's text).
    pub fn at(lin: &Linearisation, beta: f64, grid: &Grid) -> Self {
        if lin.unstable_coefficient() >= 0.0 {
            return Self::NOTHING;
        }
        if beta <= 0.0 {
            // a < 0 without regularisation: the cut-off grows fastest
            return Self {
                resolved: false,
                long_wave: false,
                resolution_field: Some(lin.e),
                ..Self::NOTHING
            };
        }
        let Some(wavelength) = lin.fastest_wavelength(beta) else {
            return Self::NOTHING;
        };
        let [dx, dy] = grid.spacing();
        let points = wavelength / dx.max(dy);
        Self {
            fastest_wavelength: Some(wavelength),
            points_per_wavelength: Some(points),
            resolved: points >= RESOLVED_POINTS,
            long_wave: wavelength >= LONG_WAVE,
            resolution_field: Some(lin.e),
        }
    }

    /// The least grid.n along the coarser axis of `grid` that resolves the fastest mode, if
    /// there is one to resolve.
    pub fn least_n(&self, grid: &Grid) -> Option<usize> {
        let [dx, dy] = grid.spacing();
        let (n, length) = if dx >= dy {
            (grid.n[0], grid.length[0])
        } else {
            (grid.n[1], grid.length[1])
        };
        let wavelength = self.fastest_wavelength?;
        let least = (RESOLVED_POINTS * length / wavelength).ceil() as usize;
        Some(least.max(n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::threshold::Direction;

    /// A linearisation of coefficient `a` and phi'' `phi2` at E = 1, both directions alike.
    fn lin(a: f64, phi2: f64) -> Linearisation {
        Linearisation {
            e: 1.0,
            lambda3: 0.9,
            phi2,
            a1: a,
            a2: a,
            direction: Direction::Both,
        }
    }

    /// a = -0.02, beta = 1e-5: k_f = sqrt(0.02 / 2e-5) = sqrt(1000), wavelength
    /// 2 pi / 31.623 = 0.19869; on 4 / 128 = 0.03125 that is 6.358 points (resolved, at least
    /// 5.657), on 4 / 64 3.179 (not); short of 2 pi, so outside the long-wave range.
    #[test]
    fn the_fastest_wavelength_counts_grid_points_against_four_root_two() {
        let l = lin(-0.02, 1.0);
        let fine = Resolution::at(&l, 1e-5, &Grid::new([128, 128], [4.0, 4.0]).unwrap());
        let w = 2.0 * std::f64::consts::PI / 1000f64.sqrt();
        assert!((fine.fastest_wavelength.unwrap() - w).abs() < 1e-12);
        assert!((fine.points_per_wavelength.unwrap() - w / 0.03125).abs() < 1e-10);
        assert!(fine.resolved && !fine.long_wave);
        let coarse = Resolution::at(&l, 1e-5, &Grid::new([64, 128], [4.0, 4.0]).unwrap());
        assert!((coarse.points_per_wavelength.unwrap() - w / 0.0625).abs() < 1e-10);
        assert!(!coarse.resolved);
        assert_eq!(coarse.least_n(&Grid::new([64, 128], [4.0, 4.0]).unwrap()), Some(114));
    }

    /// sigma(k_f) = -phi'' + a^2 / (2 beta): with phi'' = 21 > 0.0004 / 2e-5 = 20 nothing grows;
    /// with beta = 0 and a < 0 the cut-off does; a >= 0 grows nothing; a long mode (a = -0.5,
    /// beta = 0.5: k_f = 1/sqrt 2, wavelength 8.886) is in the long-wave range.
    #[test]
    fn nothing_unstable_is_resolved_and_the_cut_off_is_not() {
        let grid = Grid::new([64, 64], [16.0, 16.0]).unwrap();
        assert_eq!(Resolution::at(&lin(-0.02, 21.0), 1e-5, &grid), Resolution::NOTHING);
        assert!(Resolution::at(&lin(-0.02, 19.0), 1e-5, &grid)
            .fastest_wavelength
            .is_some());
        let cut = Resolution::at(&lin(-0.02, 1.0), 0.0, &grid);
        assert_eq!(
            (cut.resolved, cut.long_wave, cut.fastest_wavelength),
            (false, false, None)
        );
        assert_eq!(Resolution::at(&lin(0.01, 1.0), 0.0, &grid), Resolution::NOTHING);
        let long = Resolution::at(&lin(-0.5, 0.1), 0.5, &grid);
        assert!((long.fastest_wavelength.unwrap() - 2.0 * std::f64::consts::PI * 2f64.sqrt()).abs() < 1e-12);
        assert!(long.long_wave && long.resolved);
    }
}
