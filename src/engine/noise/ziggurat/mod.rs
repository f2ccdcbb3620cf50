//! Standard normal variates by the ziggurat of Marsaglia and Tsang (J. Stat. Softw. 5(8), 2000)
//! with 256 layers, in the variant of `rand_distr`'s `StandardNormal` (0.4; after Doornik 2005):
//! one u64 an attempt, its low 8 bits the layer i, its high 52 bits u uniform on [-1, 1), the
//! candidate x = u x_i accepted at once if |x| < x_{i+1}. Same tables (copied, [`tables`]),
//! same bits, same decisions, so the same stream from the same generator; written here so that the accepting
//! branch inlines into the caller's loop (the library's `sample` is an out-of-line call that
//! spills the generator's state for every variate) and the rare rest is a cold call.
//!
//! The density f(x) = exp(-x^2/2) is covered by 256 sets of area v each: layers
//! i = 1..255, [0, x_i] x [f(x_i), f(x_{i+1})], and the base, [0, r] x [0, f(r)] with the tail
//! x > r beside it, drawn as the rectangle [0, x_0] x [0, f(r)] with x_0 = v / f(r). So
//!
//! ```text
//! x_1 = r,   x_{i+1} = f^{-1}(v / x_i + f(x_i)),   x_256 = 0,   r f(r) + integral_r^inf f = v
//! ```
//!
//! with r = 3.6541528853610088 and v = 4.92867323399e-3 (Marsaglia and Tsang's values, 12 digits
//! of v: the top layer closes, x_255 (1 - f(x_255)) = v, to a relative 1e-9). A candidate
//! outside the inner rectangle is accepted in a layer's wedge with probability
//! (f(x) - f(x_i)) / (f(x_{i+1}) - f(x_i)), in the base's tail by Marsaglia's exponential
//! method (x = r + e / r, kept with probability exp(-e^2 / (2 r^2)) for e exponential), and a
//! rejection starts a new attempt.

mod tables;

use rand::distributions::Open01;
use rand::{Rng, RngCore};
use tables::{F, R, X};

/// Layers of the ziggurat (the bits of a u64 that pick one: 8).
#[cfg(test)]
const LAYERS: usize = 256;
/// The area of each layer (and of the base with the tail)
#[cfg(test)]
const V: f64 = 4.928_673_233_99e-3;

/// The unnormalised density exp(-x^2/2).
fn density(x: f64) -> f64 {
    (-x * x / 2.0).exp()
}

/// One N(0, 1) variate from `rng`: the first attempt's test inline, the rest out of line on a
/// copy of the generator (so that `rng`'s address never leaves the caller's loop, and its state
/// can stay in registers).
#[inline(always)]
pub(crate) fn sample<G: RngCore + Clone>(rng: &mut G) -> f64 {
    let (i, u, x) = attempt(rng);
    if x.abs() < X[i + 1] {
        return x;
    }
    let (x, next) = rejected(rng.clone(), i, u, x);
    *rng = next;
    x
}

/// One attempt: the layer i, u uniform on [-1, 1) (the high 52 bits with exponent 1, i.e.
/// [2, 4), less 3) and the candidate u x_i.
#[inline(always)]
fn attempt<G: RngCore>(rng: &mut G) -> (usize, f64, f64) {
    let bits = rng.next_u64();
    let i = (bits & 0xff) as usize;
    let u = f64::from_bits((bits >> 12) | (1024 << 52)) - 3.0;
    (i, u, u * X[i])
}

/// An attempt outside its layer's inner rectangle: the base's tail, a layer's wedge, or new
/// attempts until one is accepted; the variate and the generator after it.
#[cold]
#[inline(never)]
fn rejected<G: RngCore>(mut rng: G, mut i: usize, mut u: f64, mut x: f64) -> (f64, G) {
    loop {
        if i == 0 {
            return (tail(&mut rng, u < 0.0), rng);
        }
        if F[i + 1] + (F[i] - F[i + 1]) * rng.gen::<f64>() < density(x) {
            return (x, rng);
        }
        (i, u, x) = attempt(&mut rng);
        if x.abs() < X[i + 1] {
            return (x, rng);
        }
    }
}

/// A variate of the tail beyond `R` (below -R if `negative`): Marsaglia's method, x = -ln(u1) / R
/// kept when -2 ln(u2) >= x^2, u1 and u2 uniform on (0, 1).
fn tail<G: RngCore>(rng: &mut G, negative: bool) -> f64 {
    loop {
        let x = rng.sample::<f64, _>(Open01).ln() / R;
        let y = rng.sample::<f64, _>(Open01).ln();
        if -2.0 * y >= x * x {
            return if negative { x - R } else { R - x };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// Phi(x), the standard normal CDF, from erfc.
    fn cdf(x: f64) -> f64 {
        0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
    }

    /// Every layer has area v, and so do the base and the tail (the tail's integral
    /// sqrt(pi/2) erfc(r / sqrt 2)): to the relative 1e-8 that 12 digits of v allow.
    #[test]
    fn the_layers_have_equal_areas() {
        for i in 1..LAYERS {
            let area = X[i] * (F[i + 1] - F[i]);
            assert!((area / V - 1.0).abs() < 1e-8, "layer {i}: area {area} vs {V}");
        }
        let beyond = (std::f64::consts::PI / 2.0).sqrt() * libm::erfc(R / std::f64::consts::SQRT_2);
        let base = R * density(R) + beyond;
        assert!((base / V - 1.0).abs() < 1e-8, "base: {base} vs {V}");
        assert_eq!((X[LAYERS], F[LAYERS]), (0.0, 1.0));
    }

    /// 2^20 variates follow Phi: the Kolmogorov-Smirnov distance below 1.95 / sqrt(M) (p = 0.001)
    /// and the counts beyond r and beyond r + 1/2 (the tail's method) within 4 standard
    /// deviations of M P(|Z| > t).
    #[test]
    fn variates_follow_the_normal_cdf() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let m = 1 << 20;
        let mut v: Vec<f64> = (0..m).map(|_| sample(&mut rng)).collect();
        v.sort_by(f64::total_cmp);
        let d = v
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                let p = cdf(x);
                (p - k as f64 / m as f64).max((k + 1) as f64 / m as f64 - p)
            })
            .fold(0.0, f64::max);
        assert!(d * (m as f64).sqrt() < 1.95, "KS distance {d} over {m} variates");
        for t in [R, R + 0.5] {
            let p = 2.0 * cdf(-t);
            let count = v.iter().filter(|x| x.abs() > t).count() as f64;
            let (mean, sd) = (m as f64 * p, (m as f64 * p * (1.0 - p)).sqrt());
            assert!((count - mean).abs() < 4.0 * sd, "|x| > {t}: {count} vs {mean} +- {sd}");
        }
    }

    /// The stream is `rand_distr`'s `StandardNormal` from the same generator, bit for bit.
    #[test]
    fn the_stream_is_rand_distr_standard_normal() {
        let mut ours = Xoshiro256PlusPlus::seed_from_u64(17);
        let mut theirs = ours.clone();
        for k in 0..1 << 20 {
            let expected: f64 = theirs.sample(rand_distr::StandardNormal);
            assert_eq!(sample(&mut ours).to_bits(), expected.to_bits(), "variate {k}");
        }
    }
}
