//! Interruption: Ctrl-C (SIGINT) or SIGTERM sets one process-wide flag; the closed loop checks
//! it every step and stops like a failed run (tape kept, log finalized, results marked
//! partial), so an interrupted run, comparison, sweep or training loses nothing already
//! computed. The CLI installs the handler; the library only reads the flag.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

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
            let _ = writeln!(std::io::stderr(), "\narmlab: interrupted: finishing the open logs and writing partial results (again to quit at once)");
        });
    });
}

/// Whether an interruption was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Requests an interruption (what the signal handler does; also for tests).
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}
