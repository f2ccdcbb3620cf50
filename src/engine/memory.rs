//! Peak memory of a run, estimated from the grid and the scheme before anything is allocated,
//! and the limit a command holds it to.
//!
//! For nx x ny points (p = nx ny) and m = (nx/2 + 1) ny modes of the half spectrum, in bytes (a
//! real field is 8p, a spectrum 16m, a factor array 8m):
//!
//! | what                                                                       | bytes            |
//! |----------------------------------------------------------------------------|------------------|
//! | the evaluator ([`super::flow`]): u, g1, g2, r                              | 4 x 8p           |
//! | its two spectra and the transforms' work spectrum ([`super::fft`])         | 3 x 16m          |
//! | the stepper: the current state and the candidate, u^ and G^ each           | 4 x 16m          |
//! | the operator Lambda_s ([`super::operator`])                                  | 8m               |
//! | the scheme ([`Buffers`]): factor arrays, stage spectra, the previous state | 8m f + 16m (s + 2) |
//! | thermal noise ([`super::noise`]): xi^ (and the step before's, with a previous state), the scheme's noise weights | 16m (32m) + 8m n |
//! | wavenumbers: the problem's grid, the evaluator's copy, the operator's k^2  | 5 x 8 (nx/2 + 1 + ny) |
//! | the transforms' plans (twiddle factors), forward and inverse               | 2 x 16 (nx/2 + ny) |
//! | the room for the pointwise pass's tables ([`crate::model::table`])         | [`Table::bytes`], 1 MiB |
//! | a recording: three f32 copies of the field queued for its writer and one encoded output | 16p |
//! | the binary, its libraries, thread stacks and the allocator's slack         | [`OVERHEAD`]     |
//!
//! At 1024^2 that is 12 field-sized arrays for euler, 14.5 for sbdf2, 15 for etdrk4, 2 more with a
//! recording, 1 more with thermal noise (2 for sbdf2, 1.5 for etdrk2 and etdrk4), plus the overhead; `tests/memory.rs`
//! holds the binary's peak resident set to it.

use thiserror::Error;

use super::scheme::Buffers;
use crate::model::table::Table;

/// The binary, its libraries and thread stacks (about 6 MB at 16^2) with room for the
/// allocator's slack and the transforms' per-thread scratch, bytes.
pub const OVERHEAD: u64 = 24 << 20;

/// Estimated peak bytes of a run on `n` points with a scheme holding `buffers`, with or without a
/// recording and thermal noise (see the module doc); `None` if the count overflows 64 bits.
/// Nothing is allocated.
pub fn estimate(n: [usize; 2], buffers: &Buffers, recording: bool, noise: bool) -> Option<u64> {
    let [nx, ny] = [u64::try_from(n[0]).ok()?, u64::try_from(n[1]).ok()?];
    let nc = nx / 2 + 1;
    let p = nx.checked_mul(ny)?;
    let m = nc.checked_mul(ny)?;
    let field = p.checked_mul(8)?;
    let spectrum = m.checked_mul(16)?;
    let factor = m.checked_mul(8)?;
    let previous = if buffers.previous { 2 } else { 0 };
    // the noise's unit spectrum (and the step before's) and the scheme's noise weights
    let (noise_spectra, noise_factors) = if noise {
        (1 + u64::from(buffers.previous), buffers.noise_factors as u64)
    } else {
        (0, 0)
    };
    let spectra = 3 + 4 + buffers.stages as u64 + previous + noise_spectra;
    let factors = 1 + buffers.factors as u64 + noise_factors;
    let wavenumbers = nc.checked_add(ny)?.checked_mul(5 * 8)?;
    let plans = (nx / 2).checked_add(ny)?.checked_mul(2 * 16)?;
    let recorded = if recording { p.checked_mul(16)? } else { 0 };
    [
        field.checked_mul(4)?,
        spectrum.checked_mul(spectra)?,
        factor.checked_mul(factors)?,
        wavenumbers,
        plans,
        Table::bytes() as u64,
        recorded,
        OVERHEAD,
    ]
    .into_iter()
    .try_fold(0u64, u64::checked_add)
}

/// Bytes a command may use, and where that figure comes from (named when it refuses).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limit {
    /// bytes
    pub bytes: u64,
    /// where the figure comes from, e.g. "MemAvailable in /proc/meminfo"
    pub source: &'static str,
}

impl Limit {
    /// The limit where the memory available cannot be read: 4 GiB.
    pub const FALLBACK: Limit = Limit {
        bytes: 4 << 30,
        source: "the fallback where /proc/meminfo cannot be read",
    };

    /// `estimate` (`None`: it overflows) if it is within the limit, else why not.
    pub fn check(&self, estimate: Option<u64>) -> Result<u64, TooLarge> {
        match estimate {
            Some(bytes) if bytes <= self.bytes => Ok(bytes),
            needed => Err(TooLarge { needed, limit: *self }),
        }
    }
}

/// An estimate over the limit.
#[derive(Clone, Copy, Debug, Error, PartialEq, Eq)]
#[error("{}, more than the {} available ({})", needs(*needed), bytes(limit.bytes), limit.source)]
pub struct TooLarge {
    /// the estimate, `None` where it overflows 64 bits
    pub needed: Option<u64>,
    /// the limit
    pub limit: Limit,
}

fn needs(needed: Option<u64>) -> String {
    match needed {
        Some(b) => format!("needs about {} (estimate)", bytes(b)),
        None => "needs more bytes than 64 bits can count".to_string(),
    }
}

/// `b` bytes in binary units, three significant digits: `512 B`, `1.50 KiB`, `80.1 GiB`.
pub fn bytes(b: u64) -> String {
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b as f64;
    let mut unit = 0;
    while v >= 1024.0 && unit + 1 < UNITS.len() {
        v /= 1024.0;
        unit += 1;
    }
    match unit {
        0 => format!("{b} B"),
        _ if v < 10.0 => format!("{v:.2} {}", UNITS[unit]),
        _ if v < 100.0 => format!("{v:.1} {}", UNITS[unit]),
        _ => format!("{v:.0} {}", UNITS[unit]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::lookup;

    /// The module doc's count at 1024^2: euler 12 field-sized arrays, sbdf2 14.5, etdrk4 15 (a
    /// spectrum is 513/512 of a field), a recording 2 more, thermal noise 1 more (2 for sbdf2,
    /// 1.5 for etdrk4),
    /// plus the overhead, the wavenumbers, the plans and the tables.
    #[test]
    fn counts_the_documented_arrays() {
        let field = 8.0 * 1024.0 * 1024.0;
        let with = |scheme: &str, recording: bool, noise: bool| {
            let b = estimate([1024, 1024], &lookup(scheme).unwrap().buffers, recording, noise).unwrap();
            (b - OVERHEAD - Table::bytes() as u64) as f64 / field
        };
        let arrays = |scheme: &str, recording: bool| with(scheme, recording, false);
        assert!((with("euler", false, true) - arrays("euler", false) - 1.0).abs() < 0.01);
        assert!((with("sbdf2", false, true) - arrays("sbdf2", false) - 2.0).abs() < 0.01);
        assert!((with("etdrk4", false, true) - arrays("etdrk4", false) - 1.5).abs() < 0.01);
        assert!(
            (arrays("euler", false) - 12.0).abs() < 0.03,
            "{}",
            arrays("euler", false)
        );
        assert!((arrays("etdrk4", false) - 15.0).abs() < 0.04);
        assert!((arrays("etdrk4", true) - arrays("etdrk4", false) - 2.0).abs() < 1e-12);
        assert!((arrays("sbdf2", false) - 14.5).abs() < 0.04);
    }

    #[test]
    fn overflow_is_none_and_over_the_limit_is_refused() {
        let euler = &lookup("euler").unwrap().buffers;
        assert_eq!(estimate([usize::MAX, 1], euler, false, true), None);
        assert_eq!(estimate([1 << 32, 1 << 32], euler, false, true), None);
        let limit = Limit {
            bytes: 1 << 30,
            source: "test",
        };
        assert!(limit.check(estimate([64, 64], euler, true, false)).is_ok());
        let e = limit
            .check(estimate([100_000, 100_000], euler, true, false))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "needs about 1.02 TiB (estimate), more than the 1.00 GiB available (test)"
        );
        let e = limit.check(None).unwrap_err().to_string();
        assert!(e.starts_with("needs more bytes than 64 bits can count"), "{e}");
    }

    #[test]
    fn bytes_in_binary_units() {
        assert_eq!(bytes(512), "512 B");
        assert_eq!(bytes(1536), "1.50 KiB");
        assert_eq!(bytes(80 << 30), "80.0 GiB");
        assert_eq!(bytes(300 << 20), "300 MiB");
        assert_eq!(bytes(u64::MAX), "16.0 EiB");
    }
}
