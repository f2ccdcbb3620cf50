//! Values the tests evaluate on their own, apart from the model's code: a bisection, and the free
//! neo-Hookean film under an equibiaxial field without dead load in closed form (docs/model.md
//! (4.2) with W' = 1/2 and lambda3 = lambda^-2: E0^2 = lambda^-2 - lambda^-8 = lambda3 - lambda3^4).

/// The root of `f` on [lo, hi] by bisection, f(lo) and f(hi) of opposite signs.
pub fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let f_lo = f(lo);
    assert!(f_lo * f(hi) < 0.0, "no bracket [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        if (f(mid) < 0.0) == (f_lo < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The free neo-Hookean film's Hessian peak, the maximum of E0 at lambda = 2^(1/3):
/// E_h = sqrt(3)/2 2^(-1/3) = 0.687365 (Table 1: 0.687).
pub fn free_neo_hookean_e_h() -> f64 {
    3f64.sqrt() / 2.0 * 2f64.powf(-1.0 / 3.0)
}

/// The free neo-Hookean film's onset, where E0 meets E_c(lambda) = sqrt(2/3)/lambda of (4.1), at
/// lambda = 3^(1/6): E_c = sqrt(2)/3^(2/3) = 0.679883 (Table 1: 0.680).
pub fn free_neo_hookean_e_c() -> f64 {
    2f64.sqrt() / 3f64.powf(2.0 / 3.0)
}

/// The free neo-Hookean film's homogeneous lambda3 at `e` <= E_h on the branch from lambda3 = 1:
/// the root of E^2 = lambda3 - lambda3^4 above the fold's lambda3 = 4^(-1/3).
pub fn free_neo_hookean_lambda3(e: f64) -> f64 {
    bisect(|x| x - x.powi(4) - e * e, 0.25f64.cbrt(), 1.0)
}
