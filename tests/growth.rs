//! Single-mode growth and decay rates measured from runs against sigma(k) of (5.2).

use thinning::engine::{lookup, Flow, Grid, StepSize, Stepper};
use thinning::model::{constrained_onset, Branch, Closure, Film, Material};
use thinning::protocol::Voltage;

/// sigma(k) = -[phi'' + 2 a1 k1^2 + 2 a2 k2^2 + 2 beta |k|^4] at the homogeneous state.
fn sigma(film: &Film, e: f64, beta: f64, k1: f64, k2: f64) -> (f64, f64) {
    let l3 = film.homogeneous_lambda3(e).unwrap();
    let d = film.density(l3, e).unwrap();
    let k2sum = k1 * k1 + k2 * k2;
    (
        -(d.phi.dd + 2.0 * d.a1.v * k1 * k1 + 2.0 * d.a2.v * k2 * k2 + 2.0 * beta * k2sum * k2sum),
        l3,
    )
}

/// Run a single mode (m1, m2) of amplitude 1e-7 and measure its rate over [t1, t2].
fn measured_rate(film: Film, e: f64, beta: f64, n: [usize; 2], length: [f64; 2], m: [usize; 2], t_end: f64) -> f64 {
    let grid = Grid::new(n, length).unwrap();
    let l3 = film.homogeneous_lambda3(e).unwrap();
    let (nx, ny) = (n[0], n[1]);
    let mut u0 = vec![0.0; nx * ny];
    for y in 0..ny {
        for x in 0..nx {
            let ph = 2.0 * std::f64::consts::PI * ((m[0] * x) as f64 / nx as f64 + (m[1] * y) as f64 / ny as f64);
            u0[y * nx + x] = l3 + 1e-7 * ph.cos();
        }
    }
    let flow = Flow::new(film, beta, grid.clone());
    let scheme = lookup("etdrk4").unwrap();
    let dt = t_end / 400.0;
    let mut st = Stepper::new(flow, scheme, Voltage::constant(e).unwrap(), &u0, StepSize::Fixed(dt)).unwrap();
    let amp = |st: &Stepper| st.spectrum()[m[0] * ny + m[1]].norm();
    st.advance_to(0.25 * t_end, false, 0.0).unwrap();
    let a1 = amp(&st);
    st.advance_to(t_end, false, 0.0).unwrap();
    let a2 = amp(&st);
    (a2 / a1).ln() / (0.75 * t_end)
}

fn check(film: Film, e: f64, beta: f64, n: [usize; 2], length: [f64; 2], m: [usize; 2]) -> f64 {
    let k1 = 2.0 * std::f64::consts::PI * m[0] as f64 / length[0];
    let k2 = 2.0 * std::f64::consts::PI * m[1] as f64 / length[1];
    let (s, _) = sigma(&film, e, beta, k1, k2);
    // run for a few e-folds of the mode
    let t_end = 3.0 / s.abs();
    let r = measured_rate(film, e, beta, n, length, m, t_end);
    assert!((r - s).abs() <= 0.005 * s.abs(), "mode {m:?}: measured {r}, sigma {s}");
    s
}

#[test]
fn constrained_rates_match_sigma_both_signs_beta_zero_and_positive() {
    let film = Film::constrained(Material::NeoHookean, 1.0, 1.0, 2.0).unwrap();
    let ec = constrained_onset(&Material::NeoHookean, 1.0, 1.0, Some(2.0))
        .unwrap()
        .e_c;
    let (mut grew, mut decayed) = (0, 0);
    for beta in [0.0, 1e-3] {
        for e in [0.9 * ec, 1.1 * ec] {
            for m in [[2, 0], [7, 0], [13, 0], [15, 0]] {
                let s = check(film, e, beta, [32, 1], [10.0, 1.0], m);
                if s > 0.0 {
                    grew += 1
                } else {
                    decayed += 1
                }
            }
        }
    }
    assert!(grew >= 2 && decayed >= 6, "grew {grew}, decayed {decayed}");
}

#[test]
fn anisotropic_two_dimensional_rates_match_sigma() {
    let film = Film::constrained(Material::NeoHookean, 1.5, 1.0, 2.0).unwrap();
    let ec = constrained_onset(&Material::NeoHookean, 1.5, 1.0, Some(2.0))
        .unwrap()
        .e_c;
    for m in [[3, 0], [0, 4], [2, 3]] {
        check(film, 1.15 * ec, 0.0, [16, 16], [8.0, 8.0], m);
    }
}

#[test]
fn unconstrained_rates_match_sigma() {
    let m = Material::NeoHookean;
    let eq = Film::unconstrained(m, Closure::Equibiaxial { dead_load: 0.0 }).unwrap();
    let ec = Branch::of(&eq).unwrap().onset().unwrap().e_c;
    for e in [0.6, 0.5 * (ec + 0.6873)] {
        for mm in [[1, 0], [6, 0]] {
            check(eq, e, 0.0, [32, 1], [10.0, 1.0], mm);
            check(eq, e, 2e-3, [32, 1], [10.0, 1.0], mm);
        }
    }
    let fx = Film::unconstrained(
        m,
        Closure::FixedLambda1 {
            lambda1: 2.0,
            traction: 0.0,
        },
    )
    .unwrap();
    let onset = Branch::of(&fx).unwrap().onset().unwrap();
    for mm in [[0, 2], [3, 1]] {
        check(fx, 0.9 * onset.e_c, 0.0, [8, 16], [10.0, 10.0], mm);
        check(fx, 1.03 * onset.e_c, 0.0, [8, 16], [10.0, 10.0], mm);
    }
}
