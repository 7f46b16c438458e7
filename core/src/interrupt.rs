//! Interruption: Ctrl-C (SIGINT) or SIGTERM sets one process-wide flag; the closed loop checks
//! it every step and stops like a failed run (tape kept, log finalized, results marked
//! partial), so an interrupted run, comparison, sweep or training loses nothing already
//! computed. The CLI installs the handler; the library only reads the flag.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);
/// Whether the process only waits for Ctrl-C to end (a finished run's live view): then the
/// signal is the normal way out, and nothing is partial.
static WAITING: AtomicBool = AtomicBool::new(false);

/// Installs the SIGINT/SIGTERM handler (once; later calls are no-ops).
pub fn install_handler() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // If a handler cannot be installed the process keeps the default behaviour.
        let _ = ctrlc::set_handler(|| {
            if REQUESTED.swap(true, Ordering::SeqCst) {
                // A second signal: the user insists; leave now.
                std::process::exit(130);
            }
            // Not eprintln!, which panics when stderr is a closed pipe.
            let msg = if WAITING.load(Ordering::SeqCst) {
                "\narmlab: stopping the live view"
            } else {
                "\narmlab: interrupted: finishing the open logs; what has completed is written, marked partial (again to quit at once)"
            };
            let _ = writeln!(std::io::stderr(), "{msg}");
        });
    });
}

/// Whether an interruption was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Marks the process as only waiting for Ctrl-C to end (see [`clear`]).
pub fn set_waiting(on: bool) {
    WAITING.store(on, Ordering::SeqCst);
}

/// Forgets a request that has been handled (e.g. the Ctrl-C that ends a finished run's live
/// view), so that the process exits as it would have without it.
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Requests an interruption (what the signal handler does; also for tests).
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}
