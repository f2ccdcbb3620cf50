//! The worker threads: `RAYON_NUM_THREADS` asks for a number (default: all cores), at most
//! [`MAX_PER_CORE`] times the cores this process may run on. A count far above the cores only
//! slows every step down (thousands of threads share each one's work) and takes long to start, so
//! it is capped, with a warning, before any pool exists.

/// Threads per core at most.
pub(crate) const MAX_PER_CORE: usize = 4;

/// The thread count `RAYON_NUM_THREADS` = `asked` comes to on `cores` cores, if it is capped.
fn capped(asked: &str, cores: usize) -> Option<(usize, usize)> {
    let n = asked.trim().parse::<usize>().ok()?;
    let cap = MAX_PER_CORE * cores;
    (n > cap).then_some((n, cap))
}

/// Cap `RAYON_NUM_THREADS` at [`MAX_PER_CORE`] x the cores, saying so on stderr. Called first in
/// `main`, while no other thread exists, so that every pool built after it (rayon's global pool, a
/// run's, a sweep's shares of the cores) sees the capped value.
pub(crate) fn cap() {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let Some((asked, cap)) = std::env::var("RAYON_NUM_THREADS").ok().and_then(|v| capped(&v, cores)) else {
        return;
    };
    eprintln!(
        "warning: RAYON_NUM_THREADS={asked} is more than {MAX_PER_CORE} x the {cores} cores: using {cap} threads"
    );
    std::env::set_var("RAYON_NUM_THREADS", cap.to_string());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_far_above_the_cores_are_capped() {
        assert_eq!(capped("10000", 2), Some((10000, 8)));
        assert_eq!(capped(" 9 ", 2), Some((9, 8)));
        assert_eq!(capped("8", 2), None);
        assert_eq!(capped("0", 2), None);
        assert_eq!(capped("many", 2), None);
    }
}
