//! A scratch folder for one test: `Scratch::new("label")` makes a fresh, empty
//! `temp_dir()/armlab-<label>-<pid>` (a stale one of that name is removed first), and dropping
//! the guard removes the folder and everything in it, so a passing test leaves nothing in the
//! temp directory. A test that panics keeps its folder (the drop skips the removal while the
//! thread is panicking and says on stderr where the files are), so a failure's files can be
//! looked at. Hold the guard for as long as the test, or a child process it started, uses the
//! folder. Included by `#[path = "support/scratch.rs"] mod scratch;` from each test crate that
//! makes scratch files (and by `tests/common/mod.rs` for `arm_from_text`).
#![allow(dead_code)]

use std::ops::Deref;
use std::path::{Path, PathBuf};

/// A scratch folder, removed (with its contents) when dropped, unless the thread is panicking.
#[derive(Debug)]
pub struct Scratch(PathBuf);

impl Scratch {
    /// A fresh, empty `temp_dir()/armlab-<label>-<pid>`. Tests of one binary share the pid and
    /// run in parallel: each needs a label of its own.
    pub fn new(label: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("armlab-{label}-{}", std::process::id()));
        std::fs::remove_dir_all(&dir).ok();
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("create {}: {e}", dir.display()));
        Scratch(dir)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("scratch folder kept for inspection: {}", self.0.display());
        } else {
            std::fs::remove_dir_all(&self.0).ok();
        }
    }
}
