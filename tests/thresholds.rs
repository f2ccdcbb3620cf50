//! The paper's analytic results against their closed forms (MODEL 4, Table 1, Fig. 4).

use thinning::model::{constrained_onset, ec_uniaxial_creasing, Branch, Closure, Direction, Material, Mechanism};

fn nh() -> Material {
    Material::NeoHookean
}

#[test]
fn creasing_without_prestretch_is_sqrt_two_thirds() {
    let o = constrained_onset(&nh(), 1.0, 1.0, None).unwrap();
    assert!((o.e_c - (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
    assert_eq!(o.unstable_direction, Direction::Both);
}

#[test]
fn pull_in_without_dead_load_matches_table_one() {
    let b = Branch::new(nh(), Closure::Equibiaxial { dead_load: 0.0 }).unwrap();
    let o = b.onset().unwrap();
    assert!((o.e_c - 2f64.sqrt() / 3f64.powf(2.0 / 3.0)).abs() < 1e-9, "{}", o.e_c);
    assert!((o.lambda_at_onset - 3f64.powf(1.0 / 6.0)).abs() < 1e-9);
    let eh = 0.75f64.sqrt() * 2f64.powf(-1.0 / 3.0);
    assert!((o.e_hessian.unwrap() - eh).abs() < 1e-9, "{:?}", o.e_hessian);
    assert!((o.e_hessian.unwrap() - 0.687_36).abs() < 1e-5);
    assert!((o.lambda_hessian.unwrap() - 2f64.powf(1.0 / 3.0)).abs() < 1e-9);
    assert_eq!(o.mechanism, Mechanism::CatastrophicThinning);
    assert_eq!(o.unstable_direction, Direction::Both);
    assert!((o.lambda_unloaded - 1.0).abs() < 1e-14);
}

/// SM: E0(l2) = (l1 l2)^-2 sqrt(l1^2 l2^3 (l2 - s2) - 1) for neo-Hookean, fixed lambda1.
#[test]
fn fixed_lambda1_branch_is_the_supplementary_closed_form() {
    for (l1, s2) in [(1.5, 0.0), (2.0, 0.3), (3.0, 1.0)] {
        let b = Branch::new(
            nh(),
            Closure::FixedLambda1 {
                lambda1: l1,
                traction: s2,
            },
        )
        .unwrap();
        for l2 in [1.0, 1.3, 2.0, 4.0] {
            let arg: f64 = l1 * l1 * l2 * l2 * l2 * (l2 - s2) - 1.0;
            if arg < 0.0 {
                continue;
            }
            let exact = arg.sqrt() / (l1 * l2).powi(2);
            let e0 = b.e0(l2).unwrap().unwrap();
            assert!((e0 - exact).abs() < 1e-13, "l1={l1} l2={l2}: {e0} vs {exact}");
        }
        // the SM: phi'' >= 0 along the branch, so the Hessian approach never predicts failure
        assert!(b.hessian_peak(b.unloaded_stretch().unwrap()).unwrap().is_none());
        let o = b.onset().unwrap();
        assert_eq!(o.mechanism, Mechanism::CatastrophicThinning);
    }
}

/// Fig. 4: n = 2 dips below 1 and recovers before lambda = 4; larger n recover later.
#[test]
fn fig4_shape() {
    let norm = (2.0f64 / 3.0).sqrt();
    let mut previous_recovery = 0.0;
    let mut previous_argmin = 0.0;
    for n in 2..=7 {
        let m = Material::arruda_boyce(n as f64).unwrap();
        let lambdas: Vec<f64> = (0..=5000).map(|k| 1.0 + 5.0 * k as f64 / 5000.0).collect();
        let e: Vec<f64> = lambdas
            .iter()
            .map(|&l| ec_uniaxial_creasing(&m, l).unwrap() / norm)
            .collect();
        assert!((e[0] - 1.0).abs() < 1e-12);
        let dip = e.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(dip < 1.0, "n={n} never dips: {dip}");
        let first_below = e.iter().position(|&v| v < 1.0).unwrap();
        let recovery = (first_below..e.len()).find(|&k| e[k] > 1.0).map(|k| lambdas[k]);
        let recovery = recovery.unwrap_or(f64::INFINITY);
        if n == 2 {
            assert!(recovery < 4.0, "n=2 recovers at {recovery}");
        }
        // larger n rise later: strictly, or both past the plotted range lambda = 6
        assert!(
            recovery > previous_recovery || (recovery.is_infinite() && previous_recovery.is_infinite()),
            "n={n} recovers at {recovery}, n-1 at {previous_recovery}"
        );
        previous_recovery = recovery;
        // and the dip itself moves to larger lambda
        let argmin = lambdas[e.iter().position(|&v| v == dip).unwrap()];
        assert!(
            argmin > previous_argmin,
            "n={n}: dip at {argmin}, n-1 at {previous_argmin}"
        );
        previous_argmin = argmin;
    }
}

#[test]
fn compressible_threshold_tends_to_incompressible() {
    for (l1, l2) in [(1.0, 1.0), (1.5, 1.0), (1.2, 2.0)] {
        let inc = constrained_onset(&nh(), l1, l2, None).unwrap().e_c;
        let mut prev_gap = f64::INFINITY;
        for kappa in [1e2, 1e3, 1e4, 1e5, 1e6] {
            let c = constrained_onset(&nh(), l1, l2, Some(kappa)).unwrap();
            let gap = (c.e_c - inc).abs();
            assert!(
                gap < prev_gap,
                "kappa={kappa}: gap {gap} did not shrink from {prev_gap}"
            );
            // the gap is O(1/kappa)
            assert!(gap < 2.0 / kappa, "kappa={kappa}: gap {gap}");
            prev_gap = gap;
        }
    }
}

/// The self-consistent root really satisfies a_i(lambda3^0(E_c), E_c) = 0 to 1e-12.
#[test]
fn compressible_threshold_zeroes_the_gradient_coefficient() {
    use thinning::model::Film;
    for (l1, l2, kappa) in [(1.0, 1.0, 1000.0), (1.5, 1.0, 10.0), (1.0, 2.0, 3.0)] {
        let o = constrained_onset(&nh(), l1, l2, Some(kappa)).unwrap();
        let film = Film::constrained(nh(), l1, l2, kappa).unwrap();
        let d = film.density(o.lambda3, o.e_c).unwrap();
        assert!(d.phi.d.abs() < 1e-12, "not homogeneous: phi' = {}", d.phi.d);
        let a = if l1 >= l2 { d.a2.v } else { d.a1.v };
        assert!(a.abs() < 1e-12, "a = {a} at E_c = {}", o.e_c);
    }
}
