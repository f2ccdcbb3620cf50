//! Every closed-form or jet derivative of the model against a central finite difference
//! on random admissible states drawn by proptest from a fixed seed.
//!
//! - Materials (MODEL 2): W', W'', W''' of [`Material::derivatives`] against central differences
//!   of W, W', W''.
//! - Films (MODEL 3): phi, a1, a2 of [`Film::density`] (constrained (3.2)-(3.3), unconstrained
//!   (3.4)-(3.5) through both closures): `.d` against the difference of `.v`, `.dd` against the
//!   difference of `.d`.
//! - Branches (MODEL 4.2): d(E0^2)/dlambda of [`Branch::e0_squared`] against the difference of E0^2.
//! - Two identities: the branch solves phi' = 0 of the film with the same closure, and the
//!   constrained film's reference state has phi = phi' = 0, phi'' = kappa + 4/3 (worked out below).
//!
//! Error model of the checks. A central difference with step h = STEP x (x the length scale of
//! the variable) has truncation error ~ C (h/x)^2 and round-off ~ eps / (h/x), both relative to
//! the natural scale |f|/x + |f'| + |f''| x of the derivative; C is of order one to a few hundred
//! here (powers like lambda3^(-8/3) in Ibar, and the log singularity of the locking materials,
//! which grows like (x / distance to the lock)^2). With STEP = 1e-5 the worst relative error seen
//! over 20 seeds x 2000 cases of every test was 2e-8 (a_i'' of stiff compressible films), so
//! RTOL = 1e-6 leaves a margin of ~50 and still fails for any formula error larger than a part in
//! 1e6. Film and branch states whose +-20% neighbourhood (LOCK_MARGIN) leaves the material's
//! domain are rejected (proptest draws another); for the materials alone, the length scale x is
//! the smaller of I and the distance to the lock, so the whole range I - 3 <= 0.9 lock is covered.
//!
//! The seed is fixed (override with `PROPTEST_RNG_SEED`), so a failure reproduces on every run;
//! failure persistence is off because the seed already pins the cases.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError};
use thinning::model::{Branch, Closure, Film, Jet, Material, ModelError};

/// Relative step of the central differences.
const STEP: f64 = 1e-5;
/// Relative tolerance, in units of the natural scale of the derivative (module docs).
const RTOL: f64 = 1e-6;
/// Absolute floor of the tolerance, for derivatives whose natural scale vanishes (e.g. a constant).
const ATOL: f64 = 1e-12;
/// Relative neighbourhood (in the differentiated variable) that must lie inside the domain.
const LOCK_MARGIN: f64 = 0.2;

fn config() -> Config {
    let mut c = Config {
        cases: 512,
        max_global_rejects: 1 << 20,
        max_local_rejects: 1 << 20,
        failure_persistence: None,
        ..Config::default()
    };
    if c.rng_seed == RngSeed::Random {
        c.rng_seed = RngSeed::Fixed(0x7417_2024);
    }
    c
}

// ---------------------------------------------------------------------------------------------
// random states

fn neo_hookean() -> impl Strategy<Value = Material> {
    Just(Material::NeoHookean)
}

fn arruda_boyce() -> impl Strategy<Value = Material> {
    (1.5..10.0f64).prop_map(|n| Material::arruda_boyce(n).unwrap())
}

fn gent() -> impl Strategy<Value = Material> {
    (5.0..200.0f64).prop_map(|jm| Material::gent(jm).unwrap())
}

/// B in [-8, -1.5] or [0.1, 5] (both signs of the WLC correction), Jm in [10, 150].
fn wlc_gent() -> impl Strategy<Value = Material> {
    (prop_oneof![-8.0..-1.5f64, 0.1..5.0f64], 10.0..150.0f64).prop_map(|(b, jm)| Material::wlc_gent(b, jm).unwrap())
}

fn any_material() -> impl Strategy<Value = Material> {
    prop_oneof![neo_hookean(), arruda_boyce(), gent(), wlc_gent()]
}

/// An invariant I in [3, 3 + 0.9 lock] (lock-free materials: I in [3, 50]).
fn material_state() -> impl Strategy<Value = (Material, f64)> {
    any_material().prop_flat_map(|m| {
        let top = m.lock_excess().map_or(47.0, |x| 0.9 * x);
        (Just(m), (0.0..=1.0f64).prop_map(move |u| 3.0 + u * top))
    })
}

/// log-uniform in [lo, hi]
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..=hi.ln()).prop_map(f64::exp)
}

fn constrained_film() -> impl Strategy<Value = Film> {
    (any_material(), 0.6..=3.0f64, 0.6..=3.0f64, log_uniform(1.0, 1e4))
        .prop_map(|(m, l1, l2, kappa)| Film::constrained(m, l1, l2, kappa).unwrap())
}

fn equibiaxial_film() -> impl Strategy<Value = Film> {
    (any_material(), 0.0..=3.0f64)
        .prop_map(|(m, s)| Film::unconstrained(m, Closure::Equibiaxial { dead_load: s }).unwrap())
}

fn fixed_lambda1_film() -> impl Strategy<Value = Film> {
    (any_material(), 1.0..=3.0f64, 0.0..=2.0f64).prop_map(|(m, l1, s2)| {
        Film::unconstrained(
            m,
            Closure::FixedLambda1 {
                lambda1: l1,
                traction: s2,
            },
        )
        .unwrap()
    })
}

/// A film, a field E in [0, 1.2] and lambda3 in [0.7, 1.3] times the film's reference lambda3.
fn film_state(film: impl Strategy<Value = Film>) -> impl Strategy<Value = (Film, f64, f64)> {
    (film, 0.0..=1.2f64, 0.7..=1.3f64).prop_map(|(f, e, r)| (f, e, r * f.reference_lambda3()))
}

// ---------------------------------------------------------------------------------------------
// the checks

/// Central difference of `f` at `x` with step h = STEP x.
fn central(f: impl Fn(f64) -> f64, x: f64) -> f64 {
    central_with_step(f, x, STEP * x)
}

/// Central difference of `f` at `x` with step `h`.
fn central_with_step(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x + h) - f(x - h)) / (2.0 * h)
}

/// `exact` against the central difference `fd`, with tolerance RTOL * scale + ATOL.
fn agree(what: &str, exact: f64, fd: f64, scale: f64) -> Result<(), TestCaseError> {
    let tol = RTOL * scale + ATOL;
    prop_assert!(
        exact.is_finite() && (exact - fd).abs() <= tol,
        "{what}: exact {exact:e} vs central difference {fd:e} (|diff| = {:e} > tol {tol:e})",
        (exact - fd).abs()
    );
    Ok(())
}

/// Reject a state whose neighbourhood of relative size LOCK_MARGIN leaves the domain; keep any
/// other error (a bug in the state generator or in the model).
fn admissible<T>(r: Result<T, ModelError>) -> Result<T, TestCaseError> {
    match r {
        Ok(t) => Ok(t),
        Err(ModelError::OutsideDomain { .. }) => Err(TestCaseError::reject("outside the material's domain")),
        Err(e) => Err(TestCaseError::fail(format!("unexpected error: {e}"))),
    }
}

/// `.d` of a jet-valued `f` against the difference of `.v`, `.dd` against the difference of `.d`.
fn check_jet(what: &str, f: impl Fn(f64) -> Jet, x: f64) -> Result<(), TestCaseError> {
    let j = f(x);
    let scale_d = j.v.abs() / x + j.d.abs() + j.dd.abs() * x;
    agree(&format!("{what}.d"), j.d, central(|y| f(y).v, x), scale_d)?;
    let scale_dd = j.d.abs() / x + j.dd.abs();
    agree(&format!("{what}.dd"), j.dd, central(|y| f(y).d, x), scale_dd)
}

/// phi, a1, a2 of `film` at (lambda3, E): every first and second lambda3-derivative.
fn check_film(film: &Film, l3: f64, e: f64) -> Result<(), TestCaseError> {
    // the whole interval [l3 (1 - margin), l3 (1 + margin)] is admissible: I (or Ibar) is convex
    // in lambda3 for every film, so its sublevel sets are intervals and the ends suffice
    for y in [l3 * (1.0 - LOCK_MARGIN), l3, l3 * (1.0 + LOCK_MARGIN)] {
        admissible(film.density(y, e))?;
    }
    let density = |y: f64| film.density(y, e).expect("admissible neighbourhood");
    check_jet("phi", |y| density(y).phi, l3)?;
    check_jet("a1", |y| density(y).a1, l3)?;
    check_jet("a2", |y| density(y).a2, l3)
}

// ---------------------------------------------------------------------------------------------
// materials

/// [W, W', W'', W'''] at I: each derivative against the difference of the one before.
///
/// The length scale is the smaller of I and the distance to the lock, so that the truncation
/// error (h / distance)^2 stays ~1e-10 up to the edge of the sampled range I - 3 <= 0.9 lock.
fn check_material(m: &Material, i: f64) -> Result<(), TestCaseError> {
    let w = |x: f64| m.derivatives(x).expect("inside the domain");
    let x = m.lock_excess().map_or(i, |lock| i.min(lock - (i - 3.0)));
    let d = w(i);
    for k in 1..4 {
        // natural scale of the k-th derivative: |W^(k-1)|/x + |W^(k)| (+ |W^(k+1)| x when known)
        let next = if k < 3 { d[k + 1].abs() * x } else { 0.0 };
        let scale = d[k - 1].abs() / x + d[k].abs() + next;
        let fd = central_with_step(|y| w(y)[k - 1], i, STEP * x);
        agree(&format!("{m}: W^({k}) at I = {i}"), d[k], fd, scale)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn material_derivatives_match_central_differences((m, i) in material_state()) {
        check_material(&m, i)?;
    }

    /// Each family on its own too, so that none is starved by the mixed strategy.
    #[test]
    fn neo_hookean_derivatives(i in 3.0..50.0f64) {
        check_material(&Material::NeoHookean, i)?;
    }

    #[test]
    fn arruda_boyce_derivatives(m in arruda_boyce(), i in 3.0..50.0f64) {
        check_material(&m, i)?;
    }

    #[test]
    fn gent_derivatives(m in gent(), u in 0.0..=1.0f64) {
        check_material(&m, 3.0 + 0.9 * u * m.lock_excess().unwrap())?;
    }

    #[test]
    fn wlc_gent_derivatives(m in wlc_gent(), u in 0.0..=1.0f64) {
        check_material(&m, 3.0 + 0.9 * u * m.lock_excess().unwrap())?;
    }
}

// ---------------------------------------------------------------------------------------------
// films

proptest! {
    #![proptest_config(config())]

    #[test]
    fn constrained_film_jets_match_central_differences((film, e, l3) in film_state(constrained_film())) {
        check_film(&film, l3, e)?;
    }

    #[test]
    fn equibiaxial_film_jets_match_central_differences((film, e, l3) in film_state(equibiaxial_film())) {
        check_film(&film, l3, e)?;
    }

    #[test]
    fn fixed_lambda1_film_jets_match_central_differences((film, e, l3) in film_state(fixed_lambda1_film())) {
        check_film(&film, l3, e)?;
    }
}

// ---------------------------------------------------------------------------------------------
// the flow's closed forms (Film::pointwise) against the jets

/// Relative tolerance of the closed forms against the jets, in units of each component's scale:
/// both are exact formulas evaluated in different orders, so they agree to round-off, amplified
/// at most by the cancellations inside a_i (the elastic and electric parts nearly cancel near
/// the onset). A wrong term of relative size 1e-10 fails.
const CLOSED_FORM_RTOL: f64 = 1e-10;

fn check_pointwise(film: &Film, l3: f64, e: f64) -> Result<(), TestCaseError> {
    let jets = match film.density(l3, e) {
        Ok(d) => d,
        Err(_) => return Err(TestCaseError::reject("outside the domain")),
    };
    let kernel = film.pointwise(e);
    let closed = kernel
        .closed_form(l3)
        .expect("the closed forms take every state the jets accept");
    let unshared = kernel.without_shortcut().closed_form(l3).expect("as above");
    prop_assert_eq!(kernel.density(l3), Ok(closed));
    prop_assert_eq!(closed, unshared, "the equal-coefficient shortcut changed a value");
    for (name, a, b) in [
        ("phi", jets.phi, closed.phi),
        ("a1", jets.a1, closed.a1),
        ("a2", jets.a2, closed.a2),
    ] {
        let scale = a.v.abs() + a.d.abs() * l3 + a.dd.abs() * l3 * l3 + ATOL;
        for (part, x, y, s) in [
            ("", a.v, b.v, scale),
            ("'", a.d, b.d, scale / l3),
            ("''", a.dd, b.dd, scale / (l3 * l3)),
        ] {
            prop_assert!(
                (x - y).abs() <= CLOSED_FORM_RTOL * s,
                "{}{} at lambda3 = {}, E = {}: jets {} closed form {} ({:?})",
                name,
                part,
                l3,
                e,
                x,
                y,
                film
            );
        }
    }
    Ok(())
}

/// A constrained film with equal pre-stretch (a1 = a2).
fn equal_stretch_film() -> impl Strategy<Value = Film> {
    (any_material(), 0.6..=3.0f64, log_uniform(1.0, 1e4))
        .prop_map(|(m, l, kappa)| Film::constrained(m, l, l, kappa).unwrap())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn constrained_closed_forms_match_the_jets((film, e, l3) in film_state(constrained_film())) {
        check_pointwise(&film, l3, e)?;
    }

    #[test]
    fn equal_stretch_closed_forms_match_the_jets((film, e, l3) in film_state(equal_stretch_film())) {
        prop_assert!(film.pointwise(e).equal_coefficients());
        check_pointwise(&film, l3, e)?;
    }

    #[test]
    fn equibiaxial_closed_forms_match_the_jets((film, e, l3) in film_state(equibiaxial_film())) {
        check_pointwise(&film, l3, e)?;
    }

    #[test]
    fn fixed_lambda1_closed_forms_match_the_jets((film, e, l3) in film_state(fixed_lambda1_film())) {
        check_pointwise(&film, l3, e)?;
    }
}

#[test]
fn closed_forms_reject_what_the_jets_reject() {
    let gent = Film::constrained(Material::gent(5.0).unwrap(), 1.0, 1.0, 2.0).unwrap();
    for l3 in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-3] {
        let (a, b) = (gent.density(l3, 0.5), gent.pointwise(0.5).density(l3));
        assert!(a.is_err() && b.is_err(), "lambda3 = {l3}: {a:?} {b:?}");
        assert_eq!(gent.pointwise(0.5).closed_form(l3), None, "lambda3 = {l3}");
    }
}

// ---------------------------------------------------------------------------------------------
// branches

/// d(E0^2)/dlambda against the difference of E0^2 at loading stretch `lambda`.
fn check_branch(branch: &Branch, lambda: f64) -> Result<(), TestCaseError> {
    for l in [lambda * (1.0 - LOCK_MARGIN), lambda, lambda * (1.0 + LOCK_MARGIN)] {
        admissible(branch.e0_squared(l))?;
    }
    let e0_squared = |l: f64| branch.e0_squared(l).expect("admissible neighbourhood");
    let (v, d) = e0_squared(lambda);
    let fd = central(|l| e0_squared(l).0, lambda);
    agree(
        &format!("d(E0^2)/dlambda at lambda = {lambda}"),
        d,
        fd,
        v.abs() / lambda + d.abs(),
    )
}

fn equibiaxial(s: f64) -> Closure {
    Closure::Equibiaxial { dead_load: s }
}

fn fixed_lambda1(lambda1: f64, traction: f64) -> Closure {
    Closure::FixedLambda1 { lambda1, traction }
}

/// Either closure with the film strategies' load ranges.
fn any_closure() -> impl Strategy<Value = Closure> {
    prop_oneof![
        (0.0..=3.0f64).prop_map(equibiaxial),
        (1.0..=3.0f64, 0.0..=2.0f64).prop_map(|(l1, s2)| fixed_lambda1(l1, s2)),
    ]
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn equibiaxial_branch_slope_matches_central_difference(
        m in any_material(), s in 0.0..=3.0f64, lambda in 0.7..=3.0f64,
    ) {
        check_branch(&Branch::new(m, equibiaxial(s)).unwrap(), lambda)?;
    }

    #[test]
    fn fixed_lambda1_branch_slope_matches_central_difference(
        m in any_material(), l1 in 1.0..=3.0f64, s2 in 0.0..=2.0f64, lambda in 0.5..=4.0f64,
    ) {
        check_branch(&Branch::new(m, fixed_lambda1(l1, s2)).unwrap(), lambda)?;
    }

    /// The branch (4.2) and the film (3.4) with the same closure are the same model: at E = E0(lambda)
    /// the film's phi' vanishes at lambda3 = branch.stretches(lambda).2, relative to the size of
    /// its three terms (elastic W'(I) dI/dlambda3, electric E^2/lambda3^3, work of the loads).
    #[test]
    fn branch_is_the_stationary_state_of_the_film(
        m in any_material(), closure in any_closure(), lambda in 0.7..=4.0f64,
    ) {
        let branch = Branch::new(m, closure).unwrap();
        let (e2, _) = admissible(branch.e0_squared(lambda))?;
        prop_assume!(e2 >= 0.0, "below the unloaded stretch");
        let e = e2.sqrt();
        let (l1, l2, l3) = branch.stretches(lambda);
        let film = Film::unconstrained(m, closure).unwrap();
        prop_assert!((film.in_plane(l3).0 - l1).abs() <= 1e-14 * l1 && (film.in_plane(l3).1 - l2).abs() <= 1e-14 * l2);
        let dphi = admissible(film.density(l3, e))?.phi.d;
        let unloaded = match closure {
            Closure::Equibiaxial { .. } => equibiaxial(0.0),
            Closure::FixedLambda1 { lambda1, .. } => fixed_lambda1(lambda1, 0.0),
        };
        let elastic = Film::unconstrained(m, unloaded).unwrap().density(l3, 0.0).unwrap().phi.d;
        let work = film.density(l3, 0.0).unwrap().phi.d - elastic;
        let electric = e2 / l3.powi(3);
        let scale = elastic.abs() + electric + work.abs();
        prop_assert!(
            dphi.abs() <= 1e-11 * scale,
            "phi' = {dphi:e} at lambda = {lambda}, E0 = {e} (terms: elastic {elastic:e}, electric {electric:e}, work {work:e})"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// the reference state of the constrained film

proptest! {
    #![proptest_config(config())]

    /// Constrained film (3.2)-(3.3) at E = 0, lambda1 = lambda2 = lambda3 = 1, any material, any kappa.
    ///
    /// With J = lambda3 and Ibar = (2 + lambda3^2) lambda3^(-2/3) = 2 lambda3^(-2/3) + lambda3^(4/3):
    ///   Ibar(1) = 3,  Ibar'(1) = -4/3 + 4/3 = 0,  Ibar''(1) = 20/9 + 4/9 = 8/3;
    ///   Phi(1) = 0, Phi'(1) = (2J - 2J^-3)/8 = 0, Phi''(1) = (2 + 6 J^-4)/8 = 1.
    /// Hence, with W(3) = 0 and W'(3) = 1/2 (mu = 1):
    ///   phi   = W(3) + kappa Phi(1) = 0,
    ///   phi'  = W'(3) Ibar'(1) + kappa Phi'(1) = 0,
    ///   phi'' = W''(3) Ibar'(1)^2 + W'(3) Ibar''(1) + kappa Phi''(1) = 4/3 + kappa.
    /// And a_i = W'(Ibar) J^(-2/3) / 3 at E = 0:
    ///   a_i   = W'(3)/3 = 1/6,
    ///   a_i'  = [W''(3) Ibar'(1) - (2/3) W'(3)] / 3 = -1/9,
    ///   a_i'' = [W'''(3) Ibar'^2 + W''(3) Ibar'' + 2 (-2/3) W''(3) Ibar' + (10/9) W'(3)] / 3
    ///         = 8 W''(3)/9 + 5/27.
    #[test]
    fn constrained_reference_state_by_hand(m in any_material(), kappa in log_uniform(1.0, 1e6)) {
        let d = Film::constrained(m, 1.0, 1.0, kappa).unwrap().density(1.0, 0.0).unwrap();
        let w2 = m.derivatives(3.0).unwrap()[2];
        let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-13 * scale;
        prop_assert!(close(d.phi.v, 0.0, kappa), "phi = {}", d.phi.v);
        prop_assert!(close(d.phi.d, 0.0, kappa), "phi' = {}", d.phi.d);
        prop_assert!(close(d.phi.dd, kappa + 4.0 / 3.0, kappa), "phi'' = {} vs {}", d.phi.dd, kappa + 4.0 / 3.0);
        for a in [d.a1, d.a2] {
            prop_assert!(close(a.v, 1.0 / 6.0, 1.0), "a = {}", a.v);
            prop_assert!(close(a.d, -1.0 / 9.0, 1.0), "a' = {}", a.d);
            prop_assert!(close(a.dd, 8.0 * w2 / 9.0 + 5.0 / 27.0, 1.0), "a'' = {} (W''(3) = {w2})", a.dd);
        }
    }
}
