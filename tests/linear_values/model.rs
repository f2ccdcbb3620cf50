//! The model of docs/model.md typed out apart from src/, for the values the linear-theory commands
//! print: on the materials' W, W', W'' of section 2 ([`crate::typed::material`]), the constrained
//! film's phi and a_i (3.2)-(3.3), the free equibiaxial film's branch (4.2) with its phi'' and a
//! (3.4)-(3.5), E_c (4.1) and sigma(k) (5.2). Derivatives are written out by hand; roots come by
//! bisection on a scanned bracket, the fastest mode by golden section, none of them through the
//! library.

use crate::common::bisect;
use crate::typed::material::Mat;

/// (4.1): E_c = (2/sqrt 3) sqrt(W'(I)) / max(lambda1, lambda2) of an incompressible film.
pub fn ec_41(m: Mat, l1: f64, l2: f64) -> f64 {
    let i = l1 * l1 + l2 * l2 + (l1 * l2).powi(-2);
    2.0 / 3f64.sqrt() * m.w1(i).sqrt() / l1.max(l2)
}

/// sigma(k) of (5.2) for the wavevector (k1, k2).
pub fn sigma(phi2: f64, [a1, a2]: [f64; 2], beta: f64, k1: f64, k2: f64) -> f64 {
    let q = k1 * k1 + k2 * k2;
    -(phi2 + 2.0 * a1 * k1 * k1 + 2.0 * a2 * k2 * k2 + 2.0 * beta * q * q)
}

/// The first sign change of `f` on the geometric grid from `from` (ratio `ratio`) while `inside`
/// holds: the bracketing pair, none if `f` keeps its sign.
pub fn first_change(f: impl Fn(f64) -> f64, from: f64, ratio: f64, inside: impl Fn(f64) -> bool) -> Option<(f64, f64)> {
    let (mut x, mut fx) = (from, f(from));
    loop {
        let y = x * ratio;
        if !inside(y) {
            return None;
        }
        let fy = f(y);
        if (fx < 0.0) != (fy < 0.0) {
            return Some((x, y));
        }
        (x, fx) = (y, fy);
    }
}

/// The maximum of a unimodal `f` on [lo, hi] by golden section: its abscissa to about sqrt(eps)
/// relative (a maximum is flat: f varies there only at second order).
pub fn golden_max(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    while hi - lo > 1e-12 * hi {
        if f1 < f2 {
            (lo, x1, f1) = (x1, x2, f2);
            x2 = lo + r * (hi - lo);
            f2 = f(x2);
        } else {
            (hi, x2, f2) = (x2, x1, f1);
            x1 = hi - r * (hi - lo);
            f1 = f(x1);
        }
    }
    0.5 * (lo + hi)
}

/// The one-side constrained film of section 3a.
#[derive(Clone, Copy, Debug)]
pub struct Constrained {
    pub m: Mat,
    pub l1: f64,
    pub l2: f64,
    pub kappa: f64,
}

impl Constrained {
    /// j, J, I and Ibar = I J^(-2/3) at lambda3 = `l3`.
    fn kin(&self, l3: f64) -> (f64, f64, f64, f64) {
        let j = self.l1 * self.l2;
        let i = self.l1 * self.l1 + self.l2 * self.l2 + l3 * l3;
        (j, j * l3, i, i * (j * l3).powf(-2.0 / 3.0))
    }

    /// dIbar/dlambda3 = J^(-2/3) (2 l3 - 2 I / (3 l3)) and its derivative.
    fn dibar(&self, l3: f64) -> (f64, f64) {
        let (_, big_j, i, _) = self.kin(l3);
        let s = big_j.powf(-2.0 / 3.0);
        let g = s * (2.0 * l3 - 2.0 * i / (3.0 * l3));
        (g, -2.0 / (3.0 * l3) * g + s * (2.0 / 3.0 + 2.0 * i / (3.0 * l3 * l3)))
    }

    /// phi of (3.2), Phi(J) = (J^2 + J^-2 - 2)/8.
    pub fn phi(&self, l3: f64, e: f64) -> f64 {
        let (j, big_j, _, ibar) = self.kin(l3);
        self.m.w(ibar) + self.kappa * (big_j * big_j + big_j.powi(-2) - 2.0) / 8.0 - e * e * j / (2.0 * l3)
    }

    /// d phi / d lambda3.
    pub fn dphi(&self, l3: f64, e: f64) -> f64 {
        let (j, big_j, _, ibar) = self.kin(l3);
        let (g, _) = self.dibar(l3);
        self.m.w1(ibar) * g + self.kappa * j * (big_j - big_j.powi(-3)) / 4.0 + e * e * j / (2.0 * l3 * l3)
    }

    /// d^2 phi / d lambda3^2.
    pub fn phi2(&self, l3: f64, e: f64) -> f64 {
        let (j, big_j, _, ibar) = self.kin(l3);
        let (g, dg) = self.dibar(l3);
        self.m.w2(ibar) * g * g + self.m.w1(ibar) * dg + self.kappa * j * j * (1.0 + 3.0 * big_j.powi(-4)) / 4.0
            - e * e * j / l3.powi(3)
    }

    /// [a1, a2] of (3.3).
    pub fn a(&self, l3: f64, e: f64) -> [f64; 2] {
        let (_, big_j, _, ibar) = self.kin(l3);
        let w = 4.0 * big_j.cbrt() * self.m.w1(ibar);
        [self.l2, self.l1].map(|l| (w - 3.0 * e * e * l * l) / (12.0 * big_j))
    }

    /// The coefficient of the unstable direction: a2 for lambda1 > lambda2, else a1.
    pub fn unstable(&self, a: [f64; 2]) -> f64 {
        if self.l1 > self.l2 {
            a[1]
        } else {
            a[0]
        }
    }

    /// The homogeneous state lambda3^0(E): the largest root of d phi / d lambda3, scanned down
    /// from twice the incompressible 1/(l1 l2) (where the bulk term makes d phi / d lambda3 > 0).
    pub fn state(&self, e: f64) -> f64 {
        let f = |x: f64| self.dphi(x, e);
        let (above, below) =
            first_change(f, 2.0 / (self.l1 * self.l2), 0.999, |x| x > 1e-3).expect("a homogeneous state");
        bisect(f, below, above)
    }

    /// E_c of the compressible film: the unstable a vanishes at the homogeneous state of the same E.
    pub fn e_c(&self) -> f64 {
        let e_inc = ec_41(self.m, self.l1, self.l2);
        bisect(|e| self.unstable(self.a(self.state(e), e)), 0.5 * e_inc, 1.5 * e_inc)
    }
}

/// The free film of section 3b with the equibiaxial closure lambda1 = lambda2 = lambda under dead
/// load `s`, along its homogeneous branch (4.2).
#[derive(Clone, Copy, Debug)]
pub struct Free {
    pub m: Mat,
    pub s: f64,
}

/// The scanning ratio along the branch, and its largest stretch.
const RATIO: f64 = 1.0005;
const LAMBDA_END: f64 = 100.0;

impl Free {
    fn i(l: f64) -> f64 {
        2.0 * l * l + l.powi(-4)
    }

    fn inside(&self, l: f64) -> bool {
        l < LAMBDA_END && self.m.admits(Self::i(l))
    }

    /// E0^2 of (4.2).
    pub fn e0_sq(&self, l: f64) -> f64 {
        2.0 * (l.powi(-2) - l.powi(-8)) * self.m.w1(Self::i(l)) - self.s * l.powi(-3)
    }

    /// d E0^2 / d lambda.
    fn de0_sq(&self, l: f64) -> f64 {
        let i = Self::i(l);
        let di = 4.0 * l - 4.0 * l.powi(-5);
        2.0 * (-2.0 * l.powi(-3) + 8.0 * l.powi(-9)) * self.m.w1(i)
            + 2.0 * (l.powi(-2) - l.powi(-8)) * self.m.w2(i) * di
            + 3.0 * self.s * l.powi(-4)
    }

    /// E_c(lambda)^2 of (4.1) on the branch: (4/3) W'(I) / lambda^2.
    pub fn ec_sq(&self, l: f64) -> f64 {
        4.0 / 3.0 * self.m.w1(Self::i(l)) / (l * l)
    }

    /// The unloaded stretch: E0 = 0, at lambda = 1 without dead load.
    pub fn unloaded(&self) -> f64 {
        if self.s == 0.0 {
            return 1.0;
        }
        let f = |l: f64| self.e0_sq(l);
        let (lo, hi) = first_change(f, 1.0, RATIO, |l| self.inside(l)).expect("an unloaded state");
        bisect(f, lo, hi)
    }

    /// The first root of `f` along the branch above the unloaded stretch.
    fn first_root(&self, f: impl Fn(f64) -> f64) -> Option<f64> {
        let from = self.unloaded() * RATIO;
        first_change(&f, from, RATIO, |l| self.inside(l)).map(|(lo, hi)| bisect(&f, lo, hi))
    }

    /// The first crossing of E0 with E_c: (lambda, E).
    pub fn crossing(&self) -> (f64, f64) {
        let l = self.first_root(|l| self.e0_sq(l) - self.ec_sq(l)).expect("a crossing");
        (l, self.ec_sq(l).sqrt())
    }

    /// The first local maximum of E0: (lambda, E), none if E0 rises to the end of the scan.
    pub fn peak(&self) -> Option<(f64, f64)> {
        self.first_root(|l| self.de0_sq(l)).map(|l| (l, self.e0_sq(l).sqrt()))
    }

    /// The stretch of the branch's state at field `e` (below its peak).
    pub fn state(&self, e: f64) -> f64 {
        self.first_root(|l| self.e0_sq(l) - e * e).expect("a state at E")
    }

    /// phi'' in lambda3 = lambda^-2 through the closure: phi = W(I) - E^2 lambda3^-2 / 2 - 2 s
    /// lambda3^(-1/2), I = 2 / lambda3 + lambda3^2.
    pub fn phi2(&self, l: f64, e: f64) -> f64 {
        let x = l.powi(-2);
        let i = Self::i(l);
        let (di, ddi) = (2.0 * x - 2.0 / (x * x), 2.0 + 4.0 / x.powi(3));
        self.m.w2(i) * di * di + self.m.w1(i) * ddi - 3.0 * e * e / x.powi(4) - 1.5 * self.s * x.powf(-2.5)
    }

    /// a1 = a2 of (3.5) at lambda1 = lambda2 = `l`.
    pub fn a(&self, l: f64, e: f64) -> f64 {
        (4.0 * self.m.w1(Self::i(l)) - 3.0 * e * e * l * l) / 48.0
    }
}
