//! The flow's pointwise pass ([`super::flow`]): at every grid point the closed forms of
//! [`Pointwise`], then r = phi' + a1' g1^2 + a2' g2^2, the fluxes a_i g_i over the gradients,
//! and what `Reduce` asks for: the [`Bounds`] (without them the second derivatives, which only
//! the bounds take, are left out of the closed forms) and, at output times, the sum of psi.
//!
//! The densities come from the closed forms or, in the block loops with FMA on blocks whose
//! values lie inside one piece, from the film's piecewise polynomials ([`Table`],
//! [`crate::model::table`]): the same values to 1e-13 of their scale, not bit for bit. From the
//! closed forms ([`super::flow::Skips::tabulated_closure`] off, or the baseline loop), two loops
//! compute it with the same result bit for bit:
//! - [`Lanes::Scalar`], the reference: point by point through [`Pointwise::density`], which
//!   leaves the points the closed forms do not take to the jets (and their typed errors);
//! - [`Lanes::Baseline`], [`Lanes::Avx2`] and [`Lanes::Avx512`]: blocks of [`BLOCK`] points, the
//!   roots of the whole block first (1/x and an inverse cube or square root, the longest chain
//!   of dependent operations: in a loop of their own the iterations overlap), then its closed
//!   forms, without a branch (the kernel of [`Pointwise::visit`]: the compiler vectorises both
//!   loops, two f64 lanes with the baseline SSE2, four with AVX2, eight lanes and 32 registers
//!   with AVX-512, the widest the CPU has chosen at run time by [`Lanes::detect`]), then the
//!   fluxes and the bounds. A block with a point the closed forms do not take is done again by
//!   the reference loop before anything but r is written.
//!
//! Bit for bit, because each point sees the same operations in the same order (Rust never fuses
//! a*b + c into one rounding, with or without FMA enabled), max and min are exact in any order,
//! and within a parallel chunk the energy is summed point by point in the reference's order (the
//! chunks' sums are added in rayon's split tree, which depends on the threads: the energy alone
//! may differ in its last bits between thread counts).

use rayon::prelude::*;

use super::bounds::Bounds;
use crate::model::table::{Polynomials, Table};
use crate::model::{Density, ModelError, Pointwise, Roots, Visit};

/// Points per block of the block loops: small enough that the block's eight work rows stay in L1
/// (4 KB), large enough to amortise the block's reductions.
pub const BLOCK: usize = 64;

/// The work rows of a block loop, one [`BLOCK`] each: the fluxes, the terms of the bounds, psi
/// and the two roots. Made once per parallel chunk; each row is written before it is read.
type Rows = [[f64; BLOCK]; 8];

/// What the pass reduces over its points besides writing r and the fluxes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reduce {
    /// nothing: the bounds come back `Bounds::EMPTY` and psi's sum 0
    Nothing,
    /// the bounds
    Bounds,
    /// the bounds and the sum of psi
    BoundsAndEnergy,
}

impl Reduce {
    /// The bounds, and psi's sum if `energy`.
    pub(super) fn with_bounds(energy: bool) -> Self {
        if energy {
            Reduce::BoundsAndEnergy
        } else {
            Reduce::Bounds
        }
    }

    fn has_bounds(self) -> bool {
        self != Reduce::Nothing
    }

    fn has_energy(self) -> bool {
        self == Reduce::BoundsAndEnergy
    }
}

/// Which loop runs the pointwise pass (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lanes {
    /// point by point, the reference
    Scalar,
    /// blocks, compiled for the target's baseline instructions
    Baseline,
    /// blocks, compiled for AVX2 and FMA (x86-64 CPUs that have them)
    Avx2,
    /// blocks, compiled for AVX-512 (F, VL, DQ) (x86-64 CPUs that have them)
    Avx512,
}

impl Lanes {
    /// The widest block loop this CPU runs.
    pub fn detect() -> Self {
        [Lanes::Avx512, Lanes::Avx2]
            .into_iter()
            .find(|l| l.runs_here())
            .unwrap_or(Lanes::Baseline)
    }

    /// Is the loop compiled with fused multiply-adds (the Horner steps of a [`Table`])?
    pub fn fuses(self) -> bool {
        matches!(self, Lanes::Avx2 | Lanes::Avx512)
    }

    /// Does this CPU have every feature the loop is compiled with?
    pub fn runs_here(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            let avx2 = has!("avx2") && has!("fma");
            match self {
                Lanes::Scalar | Lanes::Baseline => true,
                Lanes::Avx2 => avx2,
                Lanes::Avx512 => avx2 && has!("avx512f") && has!("avx512vl") && has!("avx512dq"),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        matches!(self, Lanes::Scalar | Lanes::Baseline)
    }
}

/// The pass over one state: the kernel, the loop and the fields (`[ny, nx]` in standard layout).
pub(super) struct Pass<'a> {
    pub kernel: Pointwise,
    /// the kernel's densities as piecewise polynomials, for the blocks inside one of their pieces
    /// (block loops with FMA only: [`Lanes::fuses`])
    pub table: Option<&'a Table>,
    /// must run here ([`Lanes::runs_here`])
    pub lanes: Lanes,
    /// the a2 terms take g2 (else g2 = 0: a one-dimensional grid with its skip on)
    pub two_d: bool,
    /// what the pass reduces
    pub reduce: Reduce,
    /// points per parallel task
    pub chunk: usize,
    pub u: &'a [f64],
    pub r: &'a mut [f64],
    pub g1: &'a mut [f64],
    pub g2: &'a mut [f64],
}

impl Pass<'_> {
    /// r and the fluxes into their fields; the bounds and the sum of psi as `reduce` asks
    /// ([`Reduce`]). A point outside the film's domain is the jets' typed error.
    pub fn run(self) -> Result<(Bounds, f64), ModelError> {
        // the block loops' target features must be there (the unsafe calls in `dispatch`)
        assert!(self.lanes.runs_here(), "{:?} does not run on this CPU", self.lanes);
        let kernel = self.kernel;
        kernel.visit(self)
    }
}

impl Visit for Pass<'_> {
    type Output = Result<(Bounds, f64), ModelError>;

    fn visit(
        self,
        roots: impl Fn(f64) -> Roots + Copy + Send + Sync,
        closed: impl Fn(f64, Roots) -> (Density, bool) + Copy + Send + Sync,
    ) -> Self::Output {
        let Pass {
            kernel,
            table,
            lanes,
            two_d,
            reduce,
            chunk,
            u,
            r,
            g1,
            g2,
        } = self;
        let (e, equal) = (kernel.field(), kernel.equal_coefficients());
        let table = table.filter(|_| lanes.fuses()).map(|table| Tabulated {
            table,
            e2: e * e,
            equal,
        });
        r.par_chunks_mut(chunk)
            .zip(u.par_chunks(chunk))
            .zip(g1.par_chunks_mut(chunk))
            .zip(g2.par_chunks_mut(chunk))
            .map(|(((r, u), g1), g2)| {
                let mut acc = Sums::EMPTY;
                let mut points = Points { u, r, g1, g2 };
                if lanes == Lanes::Scalar {
                    reference(&kernel, two_d, reduce, points, &mut acc)?;
                    return Ok((acc.bounds, acc.psi));
                }
                let mut rows: Rows = [[0.0; BLOCK]; 8];
                for start in (0..u.len()).step_by(BLOCK) {
                    let mut block = points.range(start, (start + BLOCK).min(u.len()));
                    let p = block.reborrow();
                    if !dispatch(lanes, (roots, closed, table), two_d, reduce, p, &mut rows, &mut acc) {
                        reference(&kernel, two_d, reduce, block, &mut acc)?;
                    }
                }
                Ok((acc.bounds, acc.psi))
            })
            .try_reduce(
                || (Bounds::EMPTY, 0.0),
                |(b1, s1), (b2, s2)| Ok((b1.merge(b2), s1 + s2)),
            )
    }
}

/// The film's table as a pass uses it: at the pass's field, a2 from a1's polynomials if `equal`.
#[derive(Clone, Copy)]
struct Tabulated<'a> {
    table: &'a Table,
    /// E^2
    e2: f64,
    /// a2 = a1 ([`Pointwise::equal_coefficients`] of the pass's kernel)
    equal: bool,
}

/// The fields at a run of points.
struct Points<'a> {
    u: &'a [f64],
    r: &'a mut [f64],
    g1: &'a mut [f64],
    g2: &'a mut [f64],
}

impl Points<'_> {
    /// The points `start..end`.
    fn range(&mut self, start: usize, end: usize) -> Points<'_> {
        Points {
            u: &self.u[start..end],
            r: &mut self.r[start..end],
            g1: &mut self.g1[start..end],
            g2: &mut self.g2[start..end],
        }
    }

    fn reborrow(&mut self) -> Points<'_> {
        self.range(0, self.u.len())
    }
}

/// The bounds and the sum of psi so far.
struct Sums {
    bounds: Bounds,
    psi: f64,
}

impl Sums {
    const EMPTY: Sums = Sums {
        bounds: Bounds::EMPTY,
        psi: 0.0,
    };
}

/// What one point gives: r, the fluxes, its terms of the bounds and its psi.
struct Point {
    r: f64,
    flux1: f64,
    flux2: f64,
    s_need: f64,
    a1_need: f64,
    a2_need: f64,
    psi: f64,
}

/// [`Point`] from the density `d` and the gradients `x1`, `x2` at one point.
#[inline(always)]
fn point(d: &Density, x1: f64, x2: f64) -> Point {
    Point {
        r: d.phi.d + d.a1.d * x1 * x1 + d.a2.d * x2 * x2,
        flux1: d.a1.v * x1,
        flux2: d.a2.v * x2,
        s_need: d.phi.dd.abs()
            + d.a1.dd.abs() * x1 * x1
            + d.a2.dd.abs() * x2 * x2
            + 2.0 * (d.a1.d * x1).abs()
            + 2.0 * (d.a2.d * x2).abs(),
        a1_need: d.a1.v.abs() + (d.a1.d * x1).abs(),
        a2_need: d.a2.v.abs() + (d.a2.d * x2).abs(),
        psi: d.phi.v + d.a1.v * x1 * x1 + d.a2.v * x2 * x2,
    }
}

/// The reference loop over `p`, point by point.
fn reference(kernel: &Pointwise, two_d: bool, reduce: Reduce, p: Points<'_>, acc: &mut Sums) -> Result<(), ModelError> {
    let b = &mut acc.bounds;
    for k in 0..p.u.len() {
        let (x1, x2) = (p.g1[k], if two_d { p.g2[k] } else { 0.0 });
        let q = point(&kernel.density(p.u[k])?, x1, x2);
        p.r[k] = q.r;
        // the fluxes overwrite the gradients
        p.g1[k] = q.flux1;
        p.g2[k] = q.flux2;
        if reduce.has_bounds() {
            b.s_need = b.s_need.max(q.s_need);
            b.a1_need = b.a1_need.max(q.a1_need);
            b.a2_need = b.a2_need.max(q.a2_need);
            b.min_u = b.min_u.min(p.u[k]);
            b.max_u = b.max_u.max(p.u[k]);
        }
        if reduce.has_energy() {
            acc.psi += q.psi;
        }
    }
    Ok(())
}

/// [`block`] compiled for `lanes` (not [`Lanes::Scalar`]), reducing what `reduce` asks, with the
/// densities of `kernel` (as [`block`] takes them).
#[inline(always)]
fn dispatch(
    lanes: Lanes,
    kernel: (
        impl Fn(f64) -> Roots + Copy,
        impl Fn(f64, Roots) -> (Density, bool) + Copy,
        Option<Tabulated<'_>>,
    ),
    two_d: bool,
    reduce: Reduce,
    p: Points<'_>,
    rows: &mut Rows,
    acc: &mut Sums,
) -> bool {
    use Reduce::{Bounds as B, BoundsAndEnergy as BE, Nothing as N};
    match (lanes, reduce) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the pass runs a loop only where the CPU has its features (Pass::lanes)
        (Lanes::Avx2, N) => unsafe { block_avx2::<false, false>(kernel, two_d, p, rows, acc) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above
        (Lanes::Avx2, B) => unsafe { block_avx2::<true, false>(kernel, two_d, p, rows, acc) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above
        (Lanes::Avx2, BE) => unsafe { block_avx2::<true, true>(kernel, two_d, p, rows, acc) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above
        (Lanes::Avx512, N) => unsafe { block_avx512::<false, false>(kernel, two_d, p, rows, acc) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above
        (Lanes::Avx512, B) => unsafe { block_avx512::<true, false>(kernel, two_d, p, rows, acc) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above
        (Lanes::Avx512, BE) => unsafe { block_avx512::<true, true>(kernel, two_d, p, rows, acc) },
        (_, N) => block::<false, false>(kernel, two_d, p, rows, acc),
        (_, B) => block::<true, false>(kernel, two_d, p, rows, acc),
        (_, BE) => block::<true, true>(kernel, two_d, p, rows, acc),
    }
}

/// [`block`] with AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn block_avx2<const BOUNDS: bool, const ENERGY: bool>(
    kernel: (
        impl Fn(f64) -> Roots + Copy,
        impl Fn(f64, Roots) -> (Density, bool) + Copy,
        Option<Tabulated<'_>>,
    ),
    two_d: bool,
    p: Points<'_>,
    rows: &mut Rows,
    acc: &mut Sums,
) -> bool {
    block::<BOUNDS, ENERGY>(kernel, two_d, p, rows, acc)
}

/// [`block`] with AVX-512.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma")]
fn block_avx512<const BOUNDS: bool, const ENERGY: bool>(
    kernel: (
        impl Fn(f64) -> Roots + Copy,
        impl Fn(f64, Roots) -> (Density, bool) + Copy,
        Option<Tabulated<'_>>,
    ),
    two_d: bool,
    p: Points<'_>,
    rows: &mut Rows,
    acc: &mut Sums,
) -> bool {
    block::<BOUNDS, ENERGY>(kernel, two_d, p, rows, acc)
}

/// The block loop over `p` (at most [`BLOCK`] points), with the bounds if `BOUNDS` and psi if
/// `ENERGY`, in the work rows `rows` (each written before it is read). `kernel` is the closed
/// forms' roots and kernel ([`Visit`]) and the film's table with the pass's E^2, if the loop
/// uses one: the densities come from the table's piece holding the block's values if there is
/// one, else from the closed forms. False, with only r written, if the closed forms do not take
/// every point. Without `BOUNDS` the second derivatives feed nothing and the compiler leaves
/// them out.
#[inline(always)]
fn block<const BOUNDS: bool, const ENERGY: bool>(
    kernel: (
        impl Fn(f64) -> Roots + Copy,
        impl Fn(f64, Roots) -> (Density, bool) + Copy,
        Option<Tabulated<'_>>,
    ),
    two_d: bool,
    p: Points<'_>,
    rows: &mut Rows,
    acc: &mut Sums,
) -> bool {
    let n = p.u.len();
    let u = p.u;
    let (roots, closed, table) = kernel;
    let [flux1, flux2, s_need, a1_need, a2_need, psi, root0, root1] = rows;
    let work = [flux1, flux2, s_need, a1_need, a2_need, psi];
    if let Some(Tabulated { table, e2, equal }) = table {
        // min and max pass over NaN: a block with one is left to the closed forms (and the
        // reference's typed error)
        let (lo, hi) = (fold(f64::INFINITY, u, f64::min), fold(f64::NEG_INFINITY, u, f64::max));
        if let Some(piece) = table.piece(lo, hi).filter(|_| !any_nan(u)) {
            let polynomials = piece.at(e2);
            return if equal {
                tabulated::<BOUNDS, ENERGY, true>(&polynomials, (lo, hi), two_d, p, work, acc)
            } else {
                tabulated::<BOUNDS, ENERGY, false>(&polynomials, (lo, hi), two_d, p, work, acc)
            };
        }
    }
    let (root0, root1) = (&mut root0[..n], &mut root1[..n]);
    for k in 0..n {
        [root0[k], root1[k]] = roots(u[k]);
    }
    let (root0, root1) = (&*root0, &*root1);
    finish::<BOUNDS, ENERGY>(
        two_d,
        p,
        work,
        acc,
        None,
        #[inline(always)]
        |k| closed(u[k], [root0[k], root1[k]]),
    )
}

/// [`finish`] with the densities from `polynomials` (a2 = a1 if `EQUAL`).
#[inline(always)]
fn tabulated<const BOUNDS: bool, const ENERGY: bool, const EQUAL: bool>(
    polynomials: &Polynomials,
    range: (f64, f64),
    two_d: bool,
    p: Points<'_>,
    rows: [&mut [f64; BLOCK]; 6],
    acc: &mut Sums,
) -> bool {
    let u = p.u;
    // the closure inlines into the caller, compiled with its target features (FMA)
    finish::<BOUNDS, ENERGY>(
        two_d,
        p,
        rows,
        acc,
        Some(range),
        #[inline(always)]
        |k| (polynomials.density::<EQUAL>(u[k]), true),
    )
}

/// Is any of `v` NaN? (x != x only for NaN; or-ed in four lanes, in a form the compiler
/// vectorises.)
#[inline(always)]
fn any_nan(v: &[f64]) -> bool {
    let mut lanes = [false; 4];
    let quads = v.chunks_exact(4);
    let rest = quads.remainder();
    for quad in quads {
        for (lane, x) in lanes.iter_mut().zip(quad) {
            *lane |= x.is_nan();
        }
    }
    lanes.iter().any(|l| *l) || rest.iter().any(|x| x.is_nan())
}

/// The rest of [`block`] with the density of point k from `density(k)` (and whether the closed
/// forms take it) and the block's least and greatest value if known (`range`): r, the fluxes
/// and the reductions, in the work rows `rows`.
#[inline(always)]
fn finish<const BOUNDS: bool, const ENERGY: bool>(
    two_d: bool,
    p: Points<'_>,
    rows: [&mut [f64; BLOCK]; 6],
    acc: &mut Sums,
    range: Option<(f64, f64)>,
    density: impl Fn(usize) -> (Density, bool),
) -> bool {
    let n = p.u.len();
    let (u, r, g1, g2) = (p.u, &mut p.r[..n], &mut p.g1[..n], &mut p.g2[..n]);
    let [flux1, flux2, s_need, a1_need, a2_need, psi] = rows;
    let (flux1, flux2, s_need) = (&mut flux1[..n], &mut flux2[..n], &mut s_need[..n]);
    let (a1_need, a2_need, psi) = (&mut a1_need[..n], &mut a2_need[..n], &mut psi[..n]);
    let mut taken = true;
    for k in 0..n {
        let (d, takes) = density(k);
        taken &= takes;
        let q = point(&d, g1[k], if two_d { g2[k] } else { 0.0 });
        r[k] = q.r;
        flux1[k] = q.flux1;
        flux2[k] = q.flux2;
        if BOUNDS {
            s_need[k] = q.s_need;
            a1_need[k] = q.a1_need;
            a2_need[k] = q.a2_need;
        }
        if ENERGY {
            psi[k] = q.psi;
        }
    }
    if !taken {
        return false;
    }
    g1.copy_from_slice(flux1);
    g2.copy_from_slice(flux2);
    if BOUNDS {
        let b = &mut acc.bounds;
        b.s_need = fold(b.s_need, s_need, f64::max);
        b.a1_need = fold(b.a1_need, a1_need, f64::max);
        b.a2_need = fold(b.a2_need, a2_need, f64::max);
        let (lo, hi) =
            range.unwrap_or_else(|| (fold(f64::INFINITY, u, f64::min), fold(f64::NEG_INFINITY, u, f64::max)));
        b.min_u = b.min_u.min(lo);
        b.max_u = b.max_u.max(hi);
    }
    if ENERGY {
        for q in psi.iter() {
            acc.psi += q;
        }
    }
    true
}

/// `f` (max or min) folded over `m` and `v` in four lanes: both are exact and commutative, so
/// this is the sequential fold, in a form the compiler vectorises.
#[inline(always)]
fn fold(m: f64, v: &[f64], f: impl Fn(f64, f64) -> f64 + Copy) -> f64 {
    let mut lanes = [m; 4];
    let quads = v.chunks_exact(4);
    let rest = quads.remainder();
    for quad in quads {
        for (lane, x) in lanes.iter_mut().zip(quad) {
            *lane = f(*lane, *x);
        }
    }
    let m = f(f(lanes[0], lanes[1]), f(lanes[2], lanes[3]));
    rest.iter().fold(m, |m, x| f(m, *x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Closure, Film, Material};

    /// A film of each geometry, with each material and both ways of the a2 = a1 shortcut.
    fn films() -> Vec<Film> {
        let gent = Material::gent(40.0).unwrap();
        let equibiaxial = Closure::Equibiaxial { dead_load: 0.2 };
        let fixed = Closure::FixedLambda1 {
            lambda1: 1.2,
            traction: 0.1,
        };
        vec![
            Film::constrained(Material::NeoHookean, 1.0, 1.0, 2.0).unwrap(),
            Film::constrained(Material::arruda_boyce(3.0).unwrap(), 1.3, 0.8, 10.0).unwrap(),
            Film::constrained(gent, 1.4, 1.4, 2.0).unwrap(),
            Film::constrained(Material::wlc_gent(-5.0, 65.0).unwrap(), 1.1, 0.9, 2.0).unwrap(),
            Film::unconstrained(gent, equibiaxial).unwrap(),
            Film::unconstrained(Material::wlc_gent(2.0, 30.0).unwrap(), fixed).unwrap(),
        ]
    }

    /// The fields of one pass: u, r, g1, g2.
    type Fields = [Vec<f64>; 4];

    /// The block loops this CPU runs.
    fn block_loops() -> Vec<Lanes> {
        [Lanes::Baseline, Lanes::Avx2, Lanes::Avx512]
            .into_iter()
            .filter(|l| l.runs_here())
            .collect()
    }

    /// The bits of a pass's result: its fields, bounds and energy.
    fn bits(f: &Fields, (b, psi): (Bounds, f64)) -> (Vec<u64>, [u64; 6]) {
        let fields = f.iter().flatten().map(|v| v.to_bits()).collect();
        let sums = [b.s_need, b.a1_need, b.a2_need, b.min_u, b.max_u, psi].map(f64::to_bits);
        (fields, sums)
    }

    /// `n` points of lambda3 about 0.8 and gradients (fixed seed), with the points of `odd` set
    /// to the given values.
    fn fields(n: usize, odd: &[(usize, f64)]) -> Fields {
        let mut state = 1u64;
        let mut noise = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut u: Vec<f64> = (0..n).map(|_| 0.8 + 0.3 * noise()).collect();
        for &(k, v) in odd {
            u[k] = v;
        }
        let g1 = (0..n).map(|_| noise()).collect();
        let g2 = (0..n).map(|_| noise()).collect();
        [u, vec![0.0; n], g1, g2]
    }

    /// The pass of `film` at E = 0.6 in loop `lanes` over `f`, in parallel tasks of `chunk` points.
    fn run(
        film: &Film,
        lanes: Lanes,
        two_d: bool,
        reduce: Reduce,
        chunk: usize,
        f: &mut Fields,
    ) -> Result<(Bounds, f64), ModelError> {
        run_with(film, None, lanes, two_d, reduce, chunk, f)
    }

    /// [`run`] with the densities from `table` where it has a piece.
    fn run_with(
        film: &Film,
        table: Option<&Table>,
        lanes: Lanes,
        two_d: bool,
        reduce: Reduce,
        chunk: usize,
        f: &mut Fields,
    ) -> Result<(Bounds, f64), ModelError> {
        let [u, r, g1, g2] = f;
        Pass {
            kernel: film.pointwise(0.6),
            table,
            lanes,
            two_d,
            reduce,
            chunk,
            u,
            r,
            g1,
            g2,
        }
        .run()
    }

    /// Every block loop this CPU runs gives the reference's fields, bounds and energy bit for
    /// bit, on every film, in 1D and 2D, with whole and partial blocks and with blocks the
    /// closed forms do not take (for the materials that do not lock, points outside
    /// [`crate::model::pointwise::NORMAL`], where the jets still give values); without the
    /// reductions, the same fields bit for bit, no bounds and no energy.
    #[test]
    fn every_loop_gives_the_reference_bit_for_bit() {
        use Reduce::{Bounds as B, BoundsAndEnergy as BE, Nothing as N};
        let lanes = block_loops();
        assert!(!lanes.is_empty());
        for film in films() {
            let locks = film.material().lock_excess().is_some();
            let odd: &[(usize, f64)] = if locks {
                &[]
            } else {
                &[(5, 2e30), (70, 1e-31), (300, 3e30)]
            };
            for two_d in [true, false] {
                let mut reference = fields(400, odd);
                let all = run(&film, Lanes::Scalar, two_d, BE, 160, &mut reference).unwrap();
                assert!(all.0.s_need.is_finite() && all.1 != 0.0, "{film:?}: {all:?}");
                assert_eq!(all.0.max_u == 3e30, !locks, "{film:?}: {all:?}");
                for (reduce, want) in [(BE, all), (B, (all.0, 0.0)), (N, (Bounds::EMPTY, 0.0))] {
                    for l in std::iter::once(Lanes::Scalar).chain(lanes.iter().copied()) {
                        let mut got = fields(400, odd);
                        let have = run(&film, l, two_d, reduce, 160, &mut got).unwrap();
                        assert_eq!(
                            bits(&got, have),
                            bits(&reference, want),
                            "{film:?} {l:?} two_d {two_d} {reduce:?}"
                        );
                    }
                }
            }
        }
    }

    /// 400 points of lambda3 within 0.002 of `centre` (and gradients), so that blocks lie inside
    /// a piece of one family or the other, with the points of `odd` set to the given values.
    fn narrow(centre: f64, odd: &[(usize, f64)]) -> Fields {
        let mut f = fields(400, &[]);
        for (k, u) in f[0].iter_mut().enumerate() {
            *u = centre + 0.004 * ((k * 37 % 101) as f64 / 101.0 - 0.5);
        }
        for &(k, v) in odd {
            f[0][k] = v;
        }
        f
    }

    /// The block loops with FMA, which use a table: on an x86-64 CPU with AVX2 and FMA, one at
    /// least.
    fn fusing_loops() -> Vec<Lanes> {
        let loops: Vec<Lanes> = block_loops().into_iter().filter(|l| l.fuses()).collect();
        assert_eq!(loops.is_empty(), !Lanes::detect().fuses());
        loops
    }

    /// With a table, every block loop with FMA gives the reference's r, fluxes, bounds and
    /// energy to 1e-12 of each one's largest magnitude, on every film, in 1D and 2D, over fields
    /// whose blocks each lie inside a piece: inside a piece of the first family (lambda3 = 0.8),
    /// across the first family's ends (51/64, in the second family's pieces) and across an
    /// octave (1); with one block whose values span pieces of both families (the closed forms
    /// do it); and it does use the table.
    #[test]
    fn tabulated_blocks_agree_with_the_reference() {
        let close = |got: &[f64], want: &[f64], what: &str| {
            let scale = want.iter().fold(0.0f64, |m, w| m.max(w.abs()));
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() <= 1e-12 * scale, "{what}: {g} vs {w} (scale {scale})");
            }
        };
        for film in films() {
            for (two_d, centre) in [true, false]
                .into_iter()
                .flat_map(|d| [0.8, 51.0 / 64.0, 1.0].map(|c| (d, c)))
            {
                let field = || narrow(centre, &[(130, 1.1 * centre)]);
                let mut want = field();
                let reference = run(&film, Lanes::Scalar, two_d, Reduce::BoundsAndEnergy, 160, &mut want).unwrap();
                for l in fusing_loops() {
                    let table = Table::new(film, true);
                    let mut got = field();
                    let (b, psi) =
                        run_with(&film, Some(&table), l, two_d, Reduce::BoundsAndEnergy, 160, &mut got).unwrap();
                    assert!(table.made() >= 1, "{film:?} {l:?}: no piece made");
                    let what = format!("{film:?} {l:?} two_d {two_d} about {centre}");
                    for (g, w) in got.iter().zip(&want) {
                        close(g, w, &what);
                    }
                    let (rb, rpsi) = reference;
                    close(
                        &[b.s_need, b.a1_need, b.a2_need, b.min_u, b.max_u, psi],
                        &[rb.s_need, rb.a1_need, rb.a2_need, rb.min_u, rb.max_u, rpsi],
                        &what,
                    );
                }
            }
        }
    }

    /// A point outside the film's domain, or NaN, is the reference's typed error in every loop,
    /// with and without a table (a NaN among values inside a piece too).
    #[test]
    fn every_loop_gives_the_reference_error() {
        let film = Film::constrained(Material::NeoHookean, 1.0, 1.0, 2.0).unwrap();
        let table = Table::new(film, true);
        for (odd, shown) in [(-0.5, "-0.5"), (f64::NAN, "NaN")] {
            let bad = || narrow(0.8, &[(200, odd)]);
            let want = run(&film, Lanes::Scalar, true, Reduce::Bounds, 160, &mut bad()).unwrap_err();
            assert!(want.to_string().contains(shown), "{want}");
            for l in std::iter::once(Lanes::Scalar).chain(block_loops()) {
                for reduce in [Reduce::Nothing, Reduce::Bounds, Reduce::BoundsAndEnergy] {
                    for t in [None, Some(&table)] {
                        let got = run_with(&film, t, l, true, reduce, 160, &mut bad()).unwrap_err();
                        assert_eq!(
                            got.to_string(),
                            want.to_string(),
                            "{l:?} {reduce:?} table {}",
                            t.is_some()
                        );
                    }
                }
            }
        }
        assert!(table.made() >= 1 || !Lanes::detect().fuses(), "the table was used");
    }

    /// The blocks of [`block`] a loop takes, over fields in the closed forms' domain.
    struct Taken<'a>(Lanes, Reduce, &'a mut Fields);

    impl Visit for Taken<'_> {
        type Output = Vec<bool>;

        fn visit(
            self,
            roots: impl Fn(f64) -> Roots + Copy + Send + Sync,
            closed: impl Fn(f64, Roots) -> (Density, bool) + Copy + Send + Sync,
        ) -> Vec<bool> {
            let [u, r, g1, g2] = self.2;
            let mut points = Points { u, r, g1, g2 };
            let mut acc = Sums::EMPTY;
            let mut rows: Rows = [[0.0; BLOCK]; 8];
            (0..u.len() / BLOCK)
                .map(|k| {
                    dispatch(
                        self.0,
                        (roots, closed, None),
                        true,
                        self.1,
                        points.range(k * BLOCK, (k + 1) * BLOCK),
                        &mut rows,
                        &mut acc,
                    )
                })
                .collect()
        }
    }

    /// Every block loop, with every reduction, takes every block of a state inside the closed
    /// forms' domain (it would give the same result through the reference, only slower).
    #[test]
    fn the_block_loops_take_every_block_in_the_domain() {
        for film in films() {
            for l in block_loops() {
                for reduce in [Reduce::Nothing, Reduce::Bounds, Reduce::BoundsAndEnergy] {
                    let f = &mut fields(4 * BLOCK, &[]);
                    let taken = film.pointwise(0.6).visit(Taken(l, reduce, f));
                    assert_eq!(taken, vec![true; 4], "{film:?} {l:?} {reduce:?}");
                }
            }
        }
    }
}
