//! Printing that never panics. std's `println!` panics when stdout is a closed pipe
//! (`armlab merge ... | head -1`: "failed printing to stdout: Broken pipe", exit 101). The
//! macros below shadow std's for this whole file: a write that fails turns that stream off for
//! the rest of the process and the work goes on, so every result file is still written. A
//! closed pipe is the reader's choice and stays quiet (the exit status is the work's); any
//! other failure (a full disk behind `> file`) is remembered, and the process then ends with
//! an error that says so ([`out::failure`]). (Resetting SIGPIPE to its default instead would
//! kill the process at its first print, before the files that follow it are written, and
//! exists only on Unix.)
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

static STDOUT_OFF: AtomicBool = AtomicBool::new(false);
static STDERR_OFF: AtomicBool = AtomicBool::new(false);
static FAILURE: Mutex<Option<String>> = Mutex::new(None);

fn write(off: &AtomicBool, name: &str, w: &mut dyn Write, args: std::fmt::Arguments, newline: bool) {
    if off.load(Ordering::Relaxed) {
        return;
    }
    let r = w.write_fmt(args).and_then(|_| if newline { w.write_all(b"\n") } else { Ok(()) }).and_then(|_| w.flush());
    if let Err(e) = r {
        off.store(true, Ordering::Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe
            && let Ok(mut f) = FAILURE.lock()
        {
            f.get_or_insert_with(|| format!("writing to {name} failed: {e}"));
        }
    }
}

/// A write to stdout or stderr that failed for another reason than a closed pipe.
pub fn failure() -> Option<String> {
    FAILURE.lock().ok().and_then(|f| f.clone())
}

pub fn stdout(args: std::fmt::Arguments, newline: bool) {
    write(&STDOUT_OFF, "stdout", &mut std::io::stdout().lock(), args, newline);
}

pub fn stderr(args: std::fmt::Arguments, newline: bool) {
    write(&STDERR_OFF, "stderr", &mut std::io::stderr().lock(), args, newline);
}
