//! Every material's W, W', W'' and W''' of docs/model.md section 2, typed out here apart from
//! src/: the forms the library's values are judged against (`materials_formula`), and the W', W''
//! the linear-theory values (`linear_values`) and the fit's synthetic data (`fit`) are built on.
//!
//! Provenance of the forms (docs/model.md section 2, the table of W(I)/mu):
//! - neo-Hookean, W = (I - 3)/2;
//! - five-term Arruda-Boyce, W = c0 sum_k a_k (I^k - 3^k) with a = 1/2, 1/(20N), 11/(1050N^2),
//!   19/(7000N^3), 519/(673750N^4) and 1/c0 = 1 + 3/(5N) + 99/(175N^2) + 513/(875N^3) +
//!   42039/(67375N^4) (the series of Arruda and Boyce, J. Mech. Phys. Solids 41, 389 (1993), with
//!   N = lambda_m^2, normalised so that 2 W'(3) = 1);
//! - Gent, W = -(Jm/2) ln(1 - (I-3)/Jm) (Gent, Rubber Chem. Technol. 69, 59 (1996));
//! - WLC-Gent, W = (1/2) (1+B)/(1+2B) Jm ln( B/(1+B) (I-3)/(Jm-(I-3)) + Jm/(Jm-(I-3)) ), the
//!   paper's supplementary form with the factor 1/2 of docs/model.md's correction 2a.
//!
//! docs/model.md gives W only; the derivatives are derived below, each in a form of its own where
//! one avoids a cancellation, and written with x = I - 3.

use thinning::model::Material;

/// A material of docs/model.md section 2, normalised to mu = 2 W'(3) = 1: its parameters only,
/// apart from the library's [`Material`] (whose Arruda-Boyce carries its own c0).
#[derive(Clone, Copy, Debug)]
pub enum Mat {
    NeoHookean,
    ArrudaBoyce { n: f64 },
    Gent { jm: f64 },
    WlcGent { b: f64, jm: f64 },
}

/// A match on the library's variants: a new material does not compile until it has its form here.
impl From<&Material> for Mat {
    fn from(material: &Material) -> Mat {
        match *material {
            Material::NeoHookean => Mat::NeoHookean,
            Material::ArrudaBoyce { n, .. } => Mat::ArrudaBoyce { n },
            Material::Gent { jm } => Mat::Gent { jm },
            Material::WlcGent { b, jm } => Mat::WlcGent { b, jm },
        }
    }
}

/// A typed value and the size of the terms a direct evaluation of its form cancels (0: none).
#[derive(Clone, Copy, Debug)]
pub struct Typed {
    /// the value
    pub value: f64,
    /// the size of the cancelled terms
    pub cancelled: f64,
}

const fn exact(value: f64) -> Typed {
    Typed { value, cancelled: 0.0 }
}

impl Mat {
    /// [W, W', W'', W'''] at the invariant `i`.
    pub fn forms(self, i: f64) -> [Typed; 4] {
        let x = i - 3.0;
        match self {
            Mat::NeoHookean => [exact(0.5 * x), exact(0.5), exact(0.0), exact(0.0)],
            Mat::ArrudaBoyce { n } => arruda_boyce(n, x),
            Mat::Gent { jm } => gent(jm, x),
            Mat::WlcGent { b, jm } => wlc_gent(b, jm, x),
        }
    }

    /// W(I).
    pub fn w(self, i: f64) -> f64 {
        self.forms(i)[0].value
    }

    /// W'(I).
    pub fn w1(self, i: f64) -> f64 {
        self.forms(i)[1].value
    }

    /// W''(I).
    pub fn w2(self, i: f64) -> f64 {
        self.forms(i)[2].value
    }

    /// The I - 3 where the forms end, if they lock: Gent's x < Jm; WLC-Gent's log argument
    /// (A + Bx)/((1+B)(Jm - x)) stays positive from x = 0 up to Jm, or up to -(1+B) Jm/B where
    /// B/(1+B) < 0 makes A + Bx vanish first. Neo-Hookean and the Arruda-Boyce series go on.
    pub fn lock(self) -> Option<f64> {
        match self {
            Mat::NeoHookean | Mat::ArrudaBoyce { .. } => None,
            Mat::Gent { jm } => Some(jm),
            Mat::WlcGent { b, jm } if b / (1.0 + b) < 0.0 => Some(jm.min(-(1.0 + b) * jm / b)),
            Mat::WlcGent { jm, .. } => Some(jm),
        }
    }

    /// Whether I is inside the forms' domain (below the lock).
    pub fn admits(self, i: f64) -> bool {
        self.lock().is_none_or(|lock| i - 3.0 < lock)
    }
}

/// Arruda-Boyce. With x = I - 3, I^k - 3^k = x (I^(k-1) + 3 I^(k-2) + ... + 3^(k-1)), so W is
/// evaluated without the cancellation of I^k - 3^k (whose size is `cancelled`). Differentiating
/// term by term (k a_k and the like reduced by hand):
/// W'   = c0 [1/2 + I/(10N) + 11 I^2/(350N^2) + 19 I^3/(1750N^3) + 519 I^4/(134750N^4)],
/// W''  = c0 [1/(10N) + 11 I/(175N^2) + 57 I^2/(1750N^3) + 1038 I^3/(67375N^4)],
/// W''' = c0 [11/(175N^2) + 57 I/(875N^3) + 3114 I^2/(67375N^4)].
fn arruda_boyce(n: f64, x: f64) -> [Typed; 4] {
    let i = 3.0 + x;
    let inv_c0 =
        1.0 + 3.0 / (5.0 * n) + 99.0 / (175.0 * n * n) + 513.0 / (875.0 * n.powi(3)) + 42039.0 / (67375.0 * n.powi(4));
    let c0 = 1.0 / inv_c0;
    let a = [
        0.5,
        1.0 / (20.0 * n),
        11.0 / (1050.0 * n * n),
        19.0 / (7000.0 * n.powi(3)),
        519.0 / (673750.0 * n.powi(4)),
    ];
    // I^k - 3^k over x: 1, I + 3, I^2 + 3I + 9, (I + 3)(I^2 + 9), I^4 + 3I^3 + 9I^2 + 27I + 81
    let quotients = [
        1.0,
        i + 3.0,
        i * i + 3.0 * i + 9.0,
        (i + 3.0) * (i * i + 9.0),
        i.powi(4) + 3.0 * i.powi(3) + 9.0 * i * i + 27.0 * i + 81.0,
    ];
    let w: f64 = a.iter().zip(quotients).map(|(ak, q)| ak * x * q).sum();
    let cancelled: f64 = a
        .iter()
        .enumerate()
        .map(|(k, ak)| ak * (i.powi(k as i32 + 1) + 3f64.powi(k as i32 + 1)))
        .sum();
    let w1 = 0.5
        + i / (10.0 * n)
        + 11.0 * i * i / (350.0 * n * n)
        + 19.0 * i.powi(3) / (1750.0 * n.powi(3))
        + 519.0 * i.powi(4) / (134750.0 * n.powi(4));
    let w2 = 1.0 / (10.0 * n)
        + 11.0 * i / (175.0 * n * n)
        + 57.0 * i * i / (1750.0 * n.powi(3))
        + 1038.0 * i.powi(3) / (67375.0 * n.powi(4));
    let w3 = 11.0 / (175.0 * n * n) + 57.0 * i / (875.0 * n.powi(3)) + 3114.0 * i * i / (67375.0 * n.powi(4));
    [
        Typed {
            value: c0 * w,
            cancelled: c0 * cancelled,
        },
        exact(c0 * w1),
        exact(c0 * w2),
        exact(c0 * w3),
    ]
}

/// Gent. W = -(Jm/2) ln_1p(-x/Jm) (ln(1 - x/Jm) without the rounding of 1 - x/Jm, which costs
/// eps/(1 - x/Jm) in the logarithm: `cancelled` = (Jm/2)/(1 - x/Jm));
/// W' = (1/2)/(1 - x/Jm) = Jm/(2 (Jm - x)), W'' = Jm/(2 (Jm - x)^2), W''' = Jm/(Jm - x)^3.
fn gent(jm: f64, x: f64) -> [Typed; 4] {
    let d = jm - x;
    [
        Typed {
            value: -0.5 * jm * (-x / jm).ln_1p(),
            cancelled: 0.5 * jm * jm / d,
        },
        exact(jm / (2.0 * d)),
        exact(jm / (2.0 * d * d)),
        exact(jm / (d * d * d)),
    ]
}

/// WLC-Gent. With A = (1+B) Jm and K = (1/2)(1+B) Jm/(1+2B), the argument of the logarithm is
/// (A + Bx)/((1+B)(Jm - x)), so W = K [ln(1 + Bx/A) - ln(1 - x/Jm)] (each by ln_1p: the two
/// logarithms the form subtracts cost eps K each, `cancelled`), and term by term
/// W' = K [B/(A + Bx) + 1/(Jm - x)]. Over the common denominator D = (Jm - x)(A + Bx) the bracket's
/// numerator is B(Jm - x) + A + Bx = (1+2B) Jm, so
/// W'   = (1+B) Jm^2 / (2 D),                         (W'(0) = 1/2; B = 0: Gent's Jm/(2(Jm-x)))
/// and with D' = B(Jm - x) - (A + Bx) = -(Jm + 2Bx),
/// W''  = (1+B) Jm^2 (Jm + 2Bx) / (2 D^2),
/// W''' = (1+B) Jm^2 [B D + (Jm + 2Bx)^2] / D^3.
/// The sizes of the two terms of K [B^k (-1)^(k-1) (k-1)!/(A + Bx)^k + (k-1)!/(Jm - x)^k] are the
/// cancellation of the k-th derivative.
fn wlc_gent(b: f64, jm: f64, x: f64) -> [Typed; 4] {
    let a = (1.0 + b) * jm;
    let k = 0.5 * (1.0 + b) * jm / (1.0 + 2.0 * b);
    let (p, q) = (1.0 / (a + b * x).abs(), 1.0 / (jm - x));
    let d = (jm - x) * (a + b * x);
    let m = (1.0 + b) * jm * jm;
    let g = jm + 2.0 * b * x;
    let terms = |order: i32, factorial: f64| k.abs() * factorial * ((b.abs() * p).powi(order) + q.powi(order));
    [
        Typed {
            value: k * ((b * x / a).ln_1p() - (-x / jm).ln_1p()),
            cancelled: 2.0 * k.abs(),
        },
        Typed {
            value: m / (2.0 * d),
            cancelled: terms(1, 1.0),
        },
        Typed {
            value: m * g / (2.0 * d * d),
            cancelled: terms(2, 1.0),
        },
        Typed {
            value: m * (b * d + g * g) / (d * d * d),
            cancelled: terms(3, 2.0),
        },
    ]
}
