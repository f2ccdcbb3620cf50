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

/// The constrained neo-Hookean film without pre-stretch (lambda1 = lambda2 = 1, bulk modulus
/// `kappa`) at its homogeneous state x = lambda3 = J, from (3.2)-(3.3) with W' = 1/2, j = 1:
/// Ibar = 2 x^(-2/3) + x^(4/3), phi' = Ibar'/2 + kappa (x - x^-3)/4 + E^2/(2 x^2),
/// phi'' = Ibar''/2 + kappa (1 + 3 x^-4)/4 - E^2/x^3, a1 = a2 = (2 x^(1/3) - 3 E^2)/(12 x).
pub struct ConstrainedNeoHookean {
    /// kappa / mu
    pub kappa: f64,
}

impl ConstrainedNeoHookean {
    /// d phi / d lambda3 at `x` with the field `e`.
    fn phi1(&self, x: f64, e: f64) -> f64 {
        let ibar1 = 4.0 / 3.0 * (x.cbrt() - x.powf(-5.0 / 3.0));
        ibar1 / 2.0 + self.kappa * (x - x.powi(-3)) / 4.0 + e * e / (2.0 * x * x)
    }

    /// phi'' at `x` with the field `e`.
    pub fn phi2(&self, x: f64, e: f64) -> f64 {
        let ibar2 = 20.0 / 9.0 * x.powf(-8.0 / 3.0) + 4.0 / 9.0 * x.powf(-2.0 / 3.0);
        ibar2 / 2.0 + self.kappa * (1.0 + 3.0 * x.powi(-4)) / 4.0 - e * e / x.powi(3)
    }

    /// a1 = a2 at `x` with the field `e`.
    pub fn a(&self, x: f64, e: f64) -> f64 {
        (2.0 * x.cbrt() - 3.0 * e * e) / (12.0 * x)
    }

    /// The homogeneous lambda3 at `e` (phi' = 0 on the branch from lambda3 = 1, in [1/2, 1]).
    pub fn lambda3(&self, e: f64) -> f64 {
        bisect(|x| self.phi1(x, e), 0.5, 1.0)
    }

    /// E_c: a = 0 at the homogeneous state, E^2 = (2/3) x^(1/3) with phi'(x) = 0 there, i.e.
    /// E_c = sqrt(2/3) x^(1/6) ((4.1) compressible).
    pub fn e_c(&self) -> f64 {
        let e = |x: f64| (2.0 / 3.0 * x.cbrt()).sqrt();
        let x = bisect(|x| self.phi1(x, e(x)), 0.5, 1.0 - 1e-12);
        e(x)
    }

    /// The field at which the fastest mode of the continuum first grows with the regularisation
    /// `beta` > 0: sigma_max = a^2 / (2 beta) - phi'' of (5.2) at |k|^2 = -a / (2 beta) turns
    /// positive above E_c (a < 0 there), solved on [E_c, 1.2 E_c].
    pub fn linear_onset(&self, beta: f64) -> f64 {
        let sigma_max = |e: f64| {
            let x = self.lambda3(e);
            let a = self.a(x, e).min(0.0);
            a * a / (2.0 * beta) - self.phi2(x, e)
        };
        let e_c = self.e_c();
        bisect(sigma_max, e_c, 1.2 * e_c)
    }
}
