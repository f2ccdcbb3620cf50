//! The memory a command may use ([`Limit`]): `THINNING_MEMORY_LIMIT` where it is set (bytes, or a
//! number with a unit: `512MiB`, `4GB`), else MemAvailable of /proc/meminfo, else
//! [`Limit::FALLBACK`] (4 GiB). Runs, stress sweeps and renderings are refused before they
//! allocate when their estimate exceeds it.

use thinning::engine::memory::Limit;

use super::CliError;

/// The environment variable that sets the limit.
pub(crate) const VARIABLE: &str = "THINNING_MEMORY_LIMIT";

/// Units of [`VARIABLE`], with their size in bytes.
const UNITS: [(&str, u64); 9] = [
    ("B", 1),
    ("kB", 1_000),
    ("MB", 1_000_000),
    ("GB", 1_000_000_000),
    ("TB", 1_000_000_000_000),
    ("KiB", 1 << 10),
    ("MiB", 1 << 20),
    ("GiB", 1 << 30),
    ("TiB", 1 << 40),
];

/// The limit of this machine (see the module doc); a malformed [`VARIABLE`] is an error naming it.
pub(crate) fn limit() -> Result<Limit, CliError> {
    if let Some(value) = std::env::var_os(VARIABLE) {
        let text = value.to_string_lossy();
        let bytes = parse_bytes(&text).ok_or_else(|| {
            CliError::Usage(format!(
                "{VARIABLE}='{text}': expected a number of bytes, with or without a unit ({}; e.g. 512MiB, 8GB)",
                UNITS.map(|(name, _)| name).join(", ")
            ))
        })?;
        return Ok(Limit {
            bytes,
            source: VARIABLE,
        });
    }
    let available = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| mem_available(&m));
    Ok(available.map_or(Limit::FALLBACK, |bytes| Limit {
        bytes,
        source: "MemAvailable in /proc/meminfo",
    }))
}

/// MemAvailable of a /proc/meminfo text, bytes (the file gives KiB as `kB`).
fn mem_available(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find_map(|l| l.strip_prefix("MemAvailable:"))?;
    let kib: u64 = line.trim().strip_suffix("kB")?.trim().parse().ok()?;
    kib.checked_mul(1024)
}

/// `1000000`, `512MiB`, `1.5 GB`: bytes, rounded down.
fn parse_bytes(text: &str) -> Option<u64> {
    let t = text.trim();
    // the longest unit the text ends with (MiB before B); none: bytes, as in 1e9
    let (number, scale) = UNITS
        .iter()
        .filter(|(name, _)| t.ends_with(name))
        .max_by_key(|(name, _)| name.len())
        .map_or((t, 1), |(name, scale)| (&t[..t.len() - name.len()], *scale));
    let value: f64 = number.trim().parse().ok()?;
    let bytes = value * scale as f64;
    (bytes.is_finite() && bytes >= 0.0 && bytes < u64::MAX as f64).then_some(bytes as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_mem_available_in_kib() {
        let meminfo = "MemTotal:       24683536 kB\nMemFree:  1 kB\nMemAvailable:   23742900 kB\n";
        assert_eq!(mem_available(meminfo), Some(23742900 * 1024));
        assert_eq!(mem_available("MemTotal: 1 kB\n"), None);
    }

    #[test]
    fn parses_bytes_with_units() {
        assert_eq!(parse_bytes("1000000"), Some(1_000_000));
        assert_eq!(parse_bytes("512MiB"), Some(512 << 20));
        assert_eq!(parse_bytes("1.5 GB"), Some(1_500_000_000));
        assert_eq!(parse_bytes("4GiB"), Some(4 << 30));
        assert_eq!(parse_bytes("4 gigs"), None);
        assert_eq!(parse_bytes("1e9"), Some(1_000_000_000));
        assert_eq!(parse_bytes("2 KiB"), Some(2048));
        assert_eq!(parse_bytes("-1MB"), None);
        assert_eq!(parse_bytes("MB"), None);
    }
}
