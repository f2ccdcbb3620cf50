//! The densities of one film as piecewise polynomials in lambda3, for the flow's pointwise
//! pass: at a fixed film, phi, a1, a2 and their first two lambda3-derivatives are functions of
//! lambda3 alone at each field E, and affine in E^2 (every E enters the closed forms of
//! [`super::pointwise`] as E^2 times a function of lambda3). So each is D0(x) + E^2 D1(x), and
//! on a short piece D0 and D1 are each a polynomial of degree [`DEGREE`] in the piece's own
//! variable to round-off. A block of points takes one piece's coefficients at its E^2 (a few
//! dozen FMAs, [`Piece::at`]), then six FMAs a value a point by Horner, where the closed forms
//! take a division, an inverse cube root and the material's derivatives.
//!
//! *Pieces.* lambda3 in [[`LOWEST`], [`HIGHEST`]) is cut by its bits: the exponent and the top
//! six bits of the mantissa name a piece, 64 an octave, each of relative width 1/128 to
//! 1/64. A second family is the first moved by half a piece, so that a block of values spanning
//! at most half a piece lies inside one piece of one family ([`Table::piece`]). A piece is made
//! the first time a block asks for it and kept for the table's life (the run): its coefficients
//! interpolate the closed forms at E = 0 and the difference of those at E = 1 and E = 0 at the
//! piece's Chebyshev points, written as polynomials in t = (x - centre) / half-width on [-1, 1].
//! The room for every piece is made with the table, so that making one allocates nothing.
//!
//! *Where the tables are not used.* A piece is made only if the closed forms take all of it and
//! both polynomials agree with them, at 8 points spread over the piece including its ends, to
//! [`TOLERANCE`] of each value's jet scale there (s = |f| + |f'| x + |f''| x^2 for f, s / x for
//! f', s / x^2 for f''). Ibar and I are each unimodal in lambda3 (one minimum), so a material's
//! domain I - 3 < Jm holds on the whole piece when it holds at its ends. Pieces next to a lock
//! (where Gent's W' has its pole), lambda3 outside [[`LOWEST`], [`HIGHEST`]), and blocks whose
//! values span two pieces of both families (a field varying by more than about half a percent
//! within a block) are left to the closed forms: the pass asks for a piece per block and takes
//! the closed forms when there is none.
//!
//! The convergence behind [`DEGREE`]: each value is analytic in lambda3 away from lambda3 = 0
//! (and the lock), so its Chebyshev series on a piece of relative half-width h converges like
//! rho^-k with rho ~ 2/h >= 256; the seventh term is then about 1e-17 of the first.

use std::sync::OnceLock;

use super::film::{Density, Film};
use super::jet::Jet;
use super::pointwise::Pointwise;

/// The degree of each polynomial.
pub const DEGREE: usize = 6;

/// Coefficients per value.
const COEFFS: usize = DEGREE + 1;

/// Mantissa bits that name a piece within its octave.
const BITS: u32 = 6;

/// The least lambda3 a piece covers.
pub const LOWEST: f64 = 1.0 / 16.0;

/// The greatest lambda3 a piece covers (excluded).
pub const HIGHEST: f64 = 16.0;

/// Pieces per family: 8 octaves of 2^[`BITS`].
const PIECES: usize = 8 << BITS;

// the pieces end at HIGHEST
const _: () = assert!(HIGHEST == LOWEST * (1u64 << (PIECES >> BITS)) as f64);

/// The shift that leaves a value's exponent and top [`BITS`] mantissa bits.
const SHIFT: u32 = 52 - BITS;

/// Half a piece, in the bits of a value (the second family's offset).
const HALF: u64 = 1 << (SHIFT - 1);

/// The largest difference from the closed forms a piece may have at its check points, relative
/// to each value's jet scale there (the module doc). The property test asks 1e-13 everywhere on a
/// piece; checking to 0.6 of that leaves room for the points between.
pub const TOLERANCE: f64 = 6e-14;

/// The values a piece tabulates, in the order of [`Piece`]'s coefficients.
const VALUES: usize = 9;

/// The densities of one film, tabulated piece by piece as blocks ask.
pub struct Table {
    film: Film,
    /// a2 from the shortcut a2 = a1 where the film has it ([`Pointwise::without_shortcut`] if not)
    shortcut: bool,
    /// `2 * PIECES` pieces, the first family then the second; `None` where not tabulated
    pieces: Vec<OnceLock<Option<Piece>>>,
}

/// The polynomials of one piece: D0 and D1 of the module doc.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// the middle of the piece
    centre: f64,
    /// 1 / half-width
    scale: f64,
    /// phi, phi', phi'', a1, a1', a1'', a2, a2', a2'' at E = 0 as polynomials in t, highest
    /// power first, then their parts per E^2
    coeffs: [[[f64; COEFFS]; VALUES]; 2],
}

/// A piece's polynomials at one field: D0 + E^2 D1.
#[derive(Clone, Debug, PartialEq)]
pub struct Polynomials {
    centre: f64,
    scale: f64,
    coeffs: [[f64; COEFFS]; VALUES],
}

impl Table {
    /// The table of `film`, with room for every piece and none made yet; a2 from the closed
    /// forms' shortcut a2 = a1 if `shortcut` (else as for any film, [`Pointwise::without_shortcut`]).
    pub fn new(film: Film, shortcut: bool) -> Self {
        Self {
            film,
            shortcut,
            pieces: (0..2 * PIECES).map(|_| OnceLock::new()).collect(),
        }
    }

    /// Bytes of the room for the pieces.
    pub fn bytes() -> usize {
        2 * PIECES * std::mem::size_of::<OnceLock<Option<Piece>>>()
    }

    /// A piece that holds every value in [`lo`, `hi`] and is tabulated (made now if it was not),
    /// or `None`: the values span two pieces of each family, leave [[`LOWEST`], [`HIGHEST`]), are
    /// not numbers, or the piece is left to the closed forms (the module doc).
    pub fn piece(&self, lo: f64, hi: f64) -> Option<&Piece> {
        (0..2).find_map(|family| {
            let index = key(lo, family);
            if index != key(hi, family) || index >= PIECES {
                return None;
            }
            self.get(family, index)
        })
    }

    /// How many pieces are tabulated so far.
    #[cfg(test)]
    pub(crate) fn made(&self) -> usize {
        self.pieces.iter().filter(|p| matches!(p.get(), Some(Some(_)))).count()
    }

    /// The closed forms at E = 0 and at E = 1, with or without the shortcut.
    fn kernels(&self) -> [Pointwise; 2] {
        [0.0, 1.0].map(|e| match self.film.pointwise(e) {
            k if self.shortcut => k,
            k => k.without_shortcut(),
        })
    }

    /// Piece `index` of `family` (made now if it was not), if tabulated.
    fn get(&self, family: usize, index: usize) -> Option<&Piece> {
        self.pieces[family * PIECES + index]
            .get_or_init(|| Piece::new(&self.kernels(), family, index))
            .as_ref()
    }
}

/// The piece of `family` holding `x`, counted from [`LOWEST`] (past [`PIECES`] for values
/// outside the range, negative or not numbers).
#[inline(always)]
fn key(x: f64, family: usize) -> usize {
    let bits = x.to_bits().wrapping_add(family as u64 * HALF);
    ((bits >> SHIFT) as usize).wrapping_sub((LOWEST.to_bits() >> SHIFT) as usize)
}

/// The ends of piece `index` of `family`: every x with `key(x, family) == index` is in
/// `[lo, hi)`.
fn ends(family: usize, index: usize) -> (f64, f64) {
    let first = (index + (LOWEST.to_bits() >> SHIFT) as usize) as u64;
    let at = |k: u64| f64::from_bits((k << SHIFT).wrapping_sub(family as u64 * HALF));
    (at(first), at(first + 1))
}

impl Piece {
    /// Piece `index` of `family` of the densities whose closed forms at E = 0 and E = 1 are
    /// `kernels`, if the closed forms take it and the polynomials hold to [`TOLERANCE`] (the
    /// module doc).
    fn new(kernels: &[Pointwise; 2], family: usize, index: usize) -> Option<Self> {
        let (lo, hi) = ends(family, index);
        let (centre, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let [off, on] = kernels;
        // D0 and D1 at t (the piece's ends exactly at t = -1 and 1)
        let at = |t: f64| {
            let x = if t == -1.0 {
                lo
            } else if t == 1.0 {
                hi
            } else {
                centre + half * t
            };
            let d0 = values(&off.closed_form(x)?);
            let d1 = values(&on.closed_form(x)?);
            Some([d0, std::array::from_fn(|v| d1[v] - d0[v])])
        };
        let cheb = chebyshev();
        // the values at the Chebyshev points, and their interpolants' Chebyshev series
        let mut nodes = [[[0.0; VALUES]; 2]; COEFFS];
        for (f, &t) in nodes.iter_mut().zip(&cheb.nodes) {
            *f = at(t)?;
        }
        let coeffs = std::array::from_fn(|part| {
            std::array::from_fn(|v| {
                let series = cheb
                    .transform
                    .map(|row| row.iter().zip(&nodes).map(|(w, f)| w * f[part][v]).sum());
                monomials(&series)
            })
        });
        let piece = Self {
            centre,
            scale: 1.0 / half,
            coeffs,
        };
        piece.holds(&at).then_some(piece)
    }

    /// Do both polynomials agree with `closed` (D0 and D1 at t) to [`TOLERANCE`] at the
    /// piece's ends and 6 points between ([`Chebyshev::checks`]), in units of [`jet_scales`]?
    fn holds(&self, closed: &impl Fn(f64) -> Option<[[f64; VALUES]; 2]>) -> bool {
        chebyshev().checks.iter().all(|&t| {
            let Some(want) = closed(t) else { return false };
            let x = self.centre + t / self.scale;
            (0..2).all(|part| {
                let got = self.coeffs[part].map(|c| horner(&c, t));
                let scales = jet_scales(&want[part], x);
                (0..VALUES).all(|v| (got[v] - want[part][v]).abs() <= TOLERANCE * scales[v])
            })
        })
    }

    /// The polynomials at field E, `e2` = E^2.
    #[inline(always)]
    pub fn at(&self, e2: f64) -> Polynomials {
        let [c0, c1] = &self.coeffs;
        // loops, not closures: the caller's target features (FMA) reach them when inlined
        let mut coeffs = [[0.0; COEFFS]; VALUES];
        for ((c, c0), c1) in coeffs.iter_mut().zip(c0).zip(c1) {
            for ((c, c0), c1) in c.iter_mut().zip(c0).zip(c1) {
                *c = c1.mul_add(e2, *c0);
            }
        }
        Polynomials {
            centre: self.centre,
            scale: self.scale,
            coeffs,
        }
    }
}

impl Polynomials {
    /// phi, a1, a2 with their lambda3-derivatives at `x` (inside the piece); with `EQUAL`, a2 is
    /// a1 (for a film with a2 = a1 identically, [`Pointwise::equal_coefficients`]).
    #[inline(always)]
    pub fn density<const EQUAL: bool>(&self, x: f64) -> Density {
        let t = (x - self.centre) * self.scale;
        let a1 = self.jet(3, t);
        Density {
            phi: self.jet(0, t),
            a1,
            a2: if EQUAL { a1 } else { self.jet(6, t) },
        }
    }

    /// Values `k`, `k + 1`, `k + 2` at `t` as a jet.
    #[inline(always)]
    fn jet(&self, k: usize, t: f64) -> Jet {
        let c = &self.coeffs;
        Jet {
            v: horner(&c[k], t),
            d: horner(&c[k + 1], t),
            dd: horner(&c[k + 2], t),
        }
    }
}

/// The scale of each of the nine `values` at lambda3 = `x`, as the closed forms' own tests
/// measure them against the jets: s = |f| + |f'| x + |f''| x^2 for each of phi, a1, a2, then s,
/// s / x and s / x^2 for f, f' and f''. A value crossing zero keeps the scale of its jet, to which
/// the closed forms' round-off (differences of terms of that size) is relative.
fn jet_scales(values: &[f64; VALUES], x: f64) -> [f64; VALUES] {
    std::array::from_fn(|v| {
        let jet = v - v % 3;
        let s = values[jet].abs() + values[jet + 1].abs() * x + values[jet + 2].abs() * x * x;
        s / x.powi((v % 3) as i32)
    })
}

/// The points and weights of a piece's interpolation, the same for every piece.
struct Chebyshev {
    /// t_j = cos(pi (j + 1/2) / (DEGREE + 1)), the Chebyshev points of [-1, 1]
    nodes: [f64; COEFFS],
    /// the series from the values at the nodes: c_k = sum_j transform[k][j] f(t_j)
    transform: [[f64; COEFFS]; COEFFS],
    /// cos(pi j / (DEGREE + 1)), j = 0..=DEGREE + 1: where the polynomials are checked (the
    /// ends among them)
    checks: [f64; COEFFS + 1],
}

/// [`Chebyshev`], computed once.
fn chebyshev() -> &'static Chebyshev {
    static CHEBYSHEV: OnceLock<Chebyshev> = OnceLock::new();
    CHEBYSHEV.get_or_init(|| {
        let n = COEFFS as f64;
        let angle = |k: usize, j: usize| std::f64::consts::PI * k as f64 * (j as f64 + 0.5) / n;
        Chebyshev {
            nodes: std::array::from_fn(|j| angle(1, j).cos()),
            transform: std::array::from_fn(|k| {
                std::array::from_fn(|j| angle(k, j).cos() * if k == 0 { 1.0 } else { 2.0 } / n)
            }),
            checks: std::array::from_fn(|j| (std::f64::consts::PI * j as f64 / n).cos()),
        }
    })
}

/// The nine values of a density, in [`Piece`]'s order.
fn values(d: &Density) -> [f64; VALUES] {
    let Density { phi, a1, a2 } = d;
    [phi.v, phi.d, phi.dd, a1.v, a1.d, a1.dd, a2.v, a2.d, a2.dd]
}

/// The polynomial sum_k series[k] T_k(t) by powers of t, highest first.
fn monomials(series: &[f64]) -> [f64; COEFFS] {
    let mut by_power = [0.0; COEFFS];
    let (mut before, mut now) = ([0.0; COEFFS], [0.0; COEFFS]);
    now[0] = 1.0;
    for (k, &s) in series.iter().enumerate() {
        for (p, t) in by_power.iter_mut().zip(&now) {
            *p += s * t;
        }
        if k + 1 < COEFFS {
            let mut next = [0.0; COEFFS];
            for i in 0..COEFFS {
                // T_1 = t, then T_{k+1} = 2t T_k - T_{k-1}
                let times = if k == 0 { 1.0 } else { 2.0 };
                let shifted = if i > 0 { times * now[i - 1] } else { 0.0 };
                next[i] = shifted - before[i];
            }
            (before, now) = (now, next);
        }
    }
    by_power.reverse();
    by_power
}

/// The polynomial with coefficients `c` (highest power first) at `t`, by Horner with fused
/// multiply-adds (a loop, not a closure, so that a caller's target features reach it).
#[inline(always)]
fn horner(c: &[f64; COEFFS], t: f64) -> f64 {
    let mut v = c[0];
    for a in &c[1..] {
        v = v.mul_add(t, *a);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Closure, Film, Material};

    /// A film of each geometry, with each material, equal and unequal stretches, a field, and
    /// whether every piece over lambda3 in [0.2, 3] is tabulated (all but the film whose lock is
    /// near lambda3 = 0.2).
    fn films() -> Vec<(Film, f64, bool)> {
        let gent = Material::gent(40.0).unwrap();
        let wlc = |b, jm| Material::wlc_gent(b, jm).unwrap();
        let fixed = Closure::FixedLambda1 {
            lambda1: 1.2,
            traction: 0.1,
        };
        let equibiaxial = |dead_load| Closure::Equibiaxial { dead_load };
        vec![
            (
                Film::constrained(Material::NeoHookean, 1.0, 1.0, 2.0).unwrap(),
                0.76,
                true,
            ),
            (
                Film::constrained(Material::NeoHookean, 1.5, 1.0, 2.0).unwrap(),
                0.5,
                true,
            ),
            (
                Film::constrained(Material::arruda_boyce(3.0).unwrap(), 1.3, 0.8, 10.0).unwrap(),
                0.6,
                true,
            ),
            (Film::constrained(gent, 1.4, 1.4, 2.0).unwrap(), 0.9, true),
            (Film::constrained(wlc(-5.0, 65.0), 1.1, 0.9, 2.0).unwrap(), 0.7, true),
            (Film::unconstrained(gent, equibiaxial(0.2)).unwrap(), 0.3, true),
            (Film::unconstrained(wlc(2.0, 30.0), fixed).unwrap(), 0.2, false),
            (
                Film::unconstrained(Material::NeoHookean, equibiaxial(0.0)).unwrap(),
                0.68,
                true,
            ),
        ]
    }

    #[test]
    fn the_series_becomes_powers_of_t() {
        // T_0 + 2 T_1 + 3 T_2 + 4 T_3 = 1 + 2t + 3(2t^2 - 1) + 4(4t^3 - 3t) = 16t^3 + 6t^2 - 10t - 2
        let mut series = [0.0; COEFFS];
        series[..4].copy_from_slice(&[1.0, 2.0, 3.0, 4.0]);
        let mut want = [0.0; COEFFS];
        want[COEFFS - 4..].copy_from_slice(&[16.0, 6.0, -10.0, -2.0]);
        assert_eq!(monomials(&series), want);
        // every T_k by powers is cos(k arccos t)
        for k in 0..COEFFS {
            let mut series = [0.0; COEFFS];
            series[k] = 1.0;
            let c = monomials(&series);
            for t in [-1.0, -0.7, -0.2, 0.0, 0.3, 0.9, 1.0] {
                let want = (k as f64 * f64::acos(t)).cos();
                assert!(
                    (horner(&c, t) - want).abs() < 1e-13,
                    "T_{k}({t}): {} vs {want}",
                    horner(&c, t)
                );
            }
        }
    }

    #[test]
    fn pieces_tile_the_range_and_the_families_interleave() {
        for family in 0..2 {
            let mut end = ends(family, 0).0;
            for index in 0..PIECES {
                let (lo, hi) = ends(family, index);
                assert_eq!(lo, end, "family {family} piece {index} starts where the last ended");
                assert!(hi > lo && (hi - lo) / lo <= 1.0 / 64.0 + 1e-15, "{lo} {hi}");
                for x in [lo, 0.5 * (lo + hi), f64::from_bits(hi.to_bits() - 1)] {
                    assert_eq!(key(x, family), index, "family {family}: {x} in [{lo}, {hi})");
                }
                end = hi;
            }
        }
        let (lo, hi) = ends(1, 40);
        let mid = ends(0, 40);
        assert!(
            mid.0 > lo && mid.0 < hi,
            "family 1 straddles family 0's ends: {mid:?} vs {lo} {hi}"
        );
        for x in [
            0.0,
            -0.0,
            -1.0,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            1e-310,
            1e-3,
            HIGHEST,
            1e300,
        ] {
            for family in 0..2 {
                assert!(key(x, family) >= PIECES, "{x} has no piece in family {family}");
            }
        }
        assert!(key(LOWEST * 0.99, 0) >= PIECES && key(HIGHEST * 0.999, 0) < PIECES);
    }

    /// Over lambda3 in [0.2, 3] (every thickness a run meets short of failure) and at three
    /// fields, every value of every tabulated piece agrees with the closed forms at that field to
    /// 1e-13 of the scale of its terms at 200 points a piece (the jet scale of D0 plus E^2 that
    /// of D1, [`jet_scales`]: the closed forms' own round-off is relative to it where their
    /// elastic and electric parts cancel); and pieces are made over all of it but next to a
    /// lock (nine tenths of them at least there).
    #[test]
    fn tabulated_values_agree_with_the_closed_forms() {
        for (film, e, every) in films() {
            let table = Table::new(film, true);
            let (off, on) = (film.pointwise(0.0), film.pointwise(1.0));
            let (mut made, mut asked, mut worst) = (0, 0, 0.0f64);
            let first = key(0.2, 0);
            for (family, index) in (0..2).flat_map(|f| (first..key(3.0, 0)).map(move |i| (f, i))) {
                asked += 1;
                let Some(piece) = table.get(family, index) else {
                    continue;
                };
                made += 1;
                let (lo, hi) = ends(family, index);
                for field in [0.0, e, 1.3 * e] {
                    let (kernel, polys) = (film.pointwise(field), piece.at(field * field));
                    for i in 0..200 {
                        let x = lo + (hi - lo) * (i as f64 + 0.5) / 200.0;
                        let want = values(&kernel.closed_form(x).unwrap());
                        let got = values(&polys.density::<false>(x));
                        let d0 = values(&off.closed_form(x).unwrap());
                        let d1 = values(&on.closed_form(x).unwrap());
                        let s0 = jet_scales(&d0, x);
                        let s1 = jet_scales(&std::array::from_fn(|v| d1[v] - d0[v]), x);
                        for v in 0..VALUES {
                            let scale = s0[v] + field * field * s1[v];
                            assert!(got[v] == want[v] || scale > 0.0, "a zero value is tabulated as zero");
                            worst = worst.max((got[v] - want[v]).abs() / scale.max(f64::MIN_POSITIVE));
                        }
                    }
                }
            }
            assert!(worst <= 1e-13, "{film:?} at E = {e}: worst {worst:e}");
            assert!(
                made == asked || (!every && made * 10 >= asked * 9),
                "{film:?}: {made} of {asked} pieces tabulated, worst {worst:e}"
            );
        }
    }
}
