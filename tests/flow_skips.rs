//! The flow's shortcuts, each against the same run with the shortcut off
//! ([`Skips`]): one-dimensional grids run 4 transforms per evaluation instead of 6 with no D2
//! derivative and no a2 flux; equal pre-stretch computes one gradient coefficient per point.
//! Both shortcuts drop terms that are exactly zero (D2 on ny = 1) or exactly equal (a2 = a1, the
//! same operations on the same operands), so the runs agree bit for bit. The tabulated closure
//! (the film's densities as piecewise polynomials) rounds differently from the closed forms: the
//! runs agree to round-off.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex64;
use thinning::engine::fft::Strategy;
use thinning::engine::{lookup, Advance, Flow, Grid, Skips, StepSize, Stepper};
use thinning::model::{Film, Material};
use thinning::protocol::Voltage;

/// `steps` fixed steps of `scheme` from noise around the homogeneous state on a ramp through
/// the onset; the final spectrum and the transforms per evaluation.
fn run(film: Film, grid: &Grid, skips: Skips, scheme: &str, steps: usize) -> (Vec<Complex64>, usize) {
    run_from(film, grid, skips, scheme, steps, 1e-2)
}

/// [`run`] from noise of amplitude `noise`.
fn run_from(film: Film, grid: &Grid, skips: Skips, scheme: &str, steps: usize, noise: f64) -> (Vec<Complex64>, usize) {
    let dt = 1e-2;
    let voltage = Voltage::new(vec![(0.0, 0.7), (steps as f64 * dt, 0.9)]).unwrap();
    let l3 = film.homogeneous_lambda3(voltage.at(0.0)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let u0: Vec<f64> = (0..grid.len())
        .map(|_| l3 + noise * (2.0 * rng.gen::<f64>() - 1.0))
        .collect();
    let strategy = Strategy::fastest_for(grid.n[0], grid.n[1]);
    let flow = Flow::with(film, 1e-3, grid.clone(), strategy, skips);
    let transforms = flow.transforms_per_evaluation();
    let scheme = lookup(scheme).unwrap();
    let mut st = Stepper::new(flow, scheme, voltage, &u0, StepSize::Fixed(dt)).unwrap();
    for k in 1..=steps {
        assert_eq!(
            st.advance_to(k as f64 * dt, k % 10 == 0, 0.0).unwrap(),
            Advance::Reached
        );
    }
    (st.spectrum().to_vec(), transforms)
}

fn all_on() -> Skips {
    Skips::default()
}

#[test]
fn one_dimensional_grids_skip_d2_with_the_same_result() {
    // anisotropic pre-stretch, so a2 != a1 and the a2 flux would matter if D2 u were not zero
    let film = Film::constrained(Material::arruda_boyce(3.0).unwrap(), 1.3, 0.8, 2.0).unwrap();
    let grid = Grid::new([128, 1], [16.0, 1.0]).unwrap();
    let off = Skips {
        one_dimensional: false,
        ..all_on()
    };
    for scheme in ["euler", "etdrk4"] {
        let (fast, t_fast) = run(film, &grid, all_on(), scheme, 60);
        let (full, t_full) = run(film, &grid, off, scheme, 60);
        assert_eq!((t_fast, t_full), (4, 6), "transforms per evaluation");
        assert_eq!(fast, full, "{scheme}: 1D shortcut changed the result");
        // and the run did something: the spectrum is not just the mean
        assert!(fast[1..].iter().any(|c| c.norm() > 1e-6), "{scheme}");
    }
}

#[test]
fn equal_prestretch_computes_one_coefficient_with_the_same_result() {
    for (material, stretch) in [(Material::NeoHookean, 1.0), (Material::gent(40.0).unwrap(), 1.4)] {
        let film = Film::constrained(material, stretch, stretch, 2.0).unwrap();
        assert!(film.pointwise(0.8).equal_coefficients());
        let grid = Grid::new([32, 32], [8.0, 8.0]).unwrap();
        let off = Skips {
            equal_coefficients: false,
            ..all_on()
        };
        // noise 1e-4 as well, so that the blocks lie in pieces of the tables
        for (scheme, noise) in [("euler", 1e-2), ("etdrk2", 1e-2), ("euler", 1e-4)] {
            let (fast, _) = run_from(film, &grid, all_on(), scheme, 40, noise);
            let (full, _) = run_from(film, &grid, off, scheme, 40, noise);
            assert_eq!(fast, full, "{material} {scheme}: shared coefficient changed the result");
        }
    }
    // unequal stretches do not take the shortcut
    let film = Film::constrained(Material::NeoHookean, 1.2, 1.0, 2.0).unwrap();
    assert!(!film.pointwise(0.8).equal_coefficients());
}

#[test]
fn the_tabulated_closure_steps_the_state_of_the_closed_forms_to_round_off() {
    // small noise, so that the blocks' values lie inside a piece and the tables are used
    let films = [
        Film::constrained(Material::NeoHookean, 1.0, 1.0, 2.0).unwrap(),
        Film::constrained(Material::arruda_boyce(3.0).unwrap(), 1.3, 0.8, 2.0).unwrap(),
    ];
    let grid = Grid::new([64, 64], [8.0, 8.0]).unwrap();
    let off = Skips {
        tabulated_closure: false,
        ..all_on()
    };
    for film in films {
        for scheme in ["euler", "etdrk4"] {
            let (tables, _) = run_from(film, &grid, all_on(), scheme, 40, 1e-4);
            let (closed, _) = run_from(film, &grid, off, scheme, 40, 1e-4);
            // the mean mode (1e4 times the others) to itself, the others to the largest of them
            let mean = (tables[0] - closed[0]).norm() / closed[0].norm();
            let largest = closed[1..].iter().map(|c| c.norm()).fold(0.0, f64::max);
            let worst = tables[1..]
                .iter()
                .zip(&closed[1..])
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(mean <= 1e-14, "{film:?} {scheme}: the mean mode to {mean:e}");
            assert!(worst <= 1e-11 * largest, "{film:?} {scheme}: {worst:e} of {largest:e}");
            if thinning::engine::Lanes::detect().fuses() {
                // the tables were used: they round differently
                assert!(worst > 0.0, "{film:?} {scheme}: the tables were not used");
            }
        }
    }
}
