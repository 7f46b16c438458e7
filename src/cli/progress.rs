//! Progress of the command line's long jobs (training episodes, a comparison's or a sweep's
//! runs). On a terminal it is indicatif's bar; anywhere else (a pipe, a file, a batch
//! scheduler's log) the bar would draw nothing, so each step is one plain line on stderr
//! instead: `armlab train: episode 3 of 50 done, loss 0.1234`. Those lines are also what a
//! script (or a test) can wait on. Presentation only: nothing here changes a run.

/// The command line's one bar style: `prefix [=====>    ] pos/len message (elapsed)`.
pub fn bar(len: usize, prefix: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix:>9} [{bar:30}] {pos}/{len} {msg} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(prefix.to_string());
    bar
}

/// One progress display for `armlab <command>`, counting `what` ("episode", "run", ...).
pub struct Progress {
    bar: indicatif::ProgressBar,
    command: &'static str,
    what: &'static str,
}

impl Progress {
    /// A display of `len` steps (0 when not known yet) named `prefix` on the bar.
    pub fn new(command: &'static str, what: &'static str, prefix: &str, len: usize) -> Self {
        Progress { bar: bar(len, prefix), command, what }
    }

    /// Whether the steps are printed as lines (stderr is not a terminal).
    pub fn plain(&self) -> bool {
        self.bar.is_hidden()
    }

    /// A line that says what starts (printed in plain mode only; the bar shows it otherwise).
    pub fn start(&self, text: &str) {
        self.line(text);
    }

    /// A plain line on stderr (in plain mode only), `armlab <command>: <text>`.
    pub fn line(&self, text: &str) {
        if self.plain() {
            crate::cli::out::stderr(format_args!("armlab {}: {text}", self.command), true);
        }
    }

    /// Step `done` of `total` is finished; `note` (may be empty) follows it.
    pub fn step(&self, done: usize, total: usize, note: &str) {
        self.bar.set_length(total as u64);
        self.bar.set_position(done as u64);
        if !note.is_empty() {
            self.bar.set_message(note.to_string());
        }
        if self.plain() {
            let sep = if note.is_empty() { "" } else { ", " };
            crate::cli::out::stderr(format_args!("armlab {}: {} {done} of {total} done{sep}{note}", self.command, self.what), true);
        }
    }

    /// A note on the bar without a step (e.g. "drawing figures").
    pub fn note(&self, text: &str) {
        self.bar.set_message(text.to_string());
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
