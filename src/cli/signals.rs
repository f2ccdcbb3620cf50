//! SIGINT (Ctrl-C), SIGTERM (kill, Slurm, systemd) and SIGHUP (a closed terminal) during a run:
//! the first one asks the run to stop before its next step ([`interrupted`]), and the run exits
//! with 128 + that signal's number ([`exit_code`]: 130, 143, 129) after finishing its files; a second
//! one exits at once with 128 + its number, leaving finished files in place and the unfinished
//! recording in its partial file.
//!
//! The handlers only store to atomics (signal-hook's `flag` actions, async-signal-safe), so any
//! thread can read the state, e.g. through `&interrupted` as a `&dyn Fn() -> bool`.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, LazyLock};

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::flag;

/// The signals that stop a run.
const STOPPING: [i32; 3] = [SIGINT, SIGTERM, SIGHUP];

/// Set by the first stopping signal.
static CAUGHT: LazyLock<Arc<AtomicBool>> = LazyLock::new(Arc::default);
/// The number of the first stopping signal (0: none yet).
static FIRST: LazyLock<Arc<AtomicUsize>> = LazyLock::new(Arc::default);

/// Install the handlers. For each signal the order matters: the exit runs first, and only once a
/// signal was caught; then the signal's number is noted, before the flag that says one arrived.
pub(crate) fn install() -> std::io::Result<()> {
    for sig in STOPPING {
        flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&CAUGHT))?;
        flag::register_usize(sig, Arc::clone(&FIRST), sig as usize)?;
        flag::register(sig, Arc::clone(&CAUGHT))?;
    }
    Ok(())
}

/// Whether a stopping signal has arrived.
pub(crate) fn interrupted() -> bool {
    CAUGHT.load(Ordering::SeqCst)
}

/// The exit code after a stopping signal: 128 + the number of the first that arrived (of two at
/// the same instant on two threads, either), if any arrived.
pub(crate) fn exit_code() -> Option<u8> {
    match FIRST.load(Ordering::SeqCst) {
        0 => None,
        sig => u8::try_from(128 + sig).ok(),
    }
}
