//! The library's one error type: every failure a user can cause (a bad URDF, impossible
//! parameters, an unwritable output, a diverging run) is a named variant whose message says
//! which file, element, field or value is wrong and why. Nothing here panics.

use std::path::PathBuf;

/// Result alias for the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in armlab, by kind.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written. (The I/O error is part of the message, not a
    /// chained source, so that it is printed once.)
    #[error("{path}: {action} failed: {error}")]
    Io {
        path: PathBuf,
        action: &'static str,
        error: std::io::Error,
    },

    /// The URDF is not well-formed XML or not a `<robot>`.
    #[error("{file}: not a valid URDF: {reason}")]
    UrdfParse { file: String, reason: String },

    /// The URDF parses but describes something armlab does not simulate.
    #[error("{file}: {element}: {reason}")]
    UrdfInvalid {
        file: String,
        element: String,
        reason: String,
    },

    /// A scenario field or command-line value is out of its domain.
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        field: String,
        value: String,
        reason: String,
    },

    /// A scenario file could not be parsed.
    #[error("{file}: not a valid scenario: {reason}")]
    ScenarioParse { file: String, reason: String },

    /// The closed loop left the physically meaningful region (non-finite or absurd state).
    #[error("simulation diverged at t = {t:.4} s (step {step}): {what}")]
    Diverged { t: f64, step: usize, what: String },

    /// The controller said it cannot go on (`Controller::failure`: a user's callback that
    /// raised); the run stopped before this step's command was applied.
    #[error("controller {controller} failed at t = {t:.4} s (step {step}): {reason}")]
    ControllerFailed { controller: String, t: f64, step: usize, reason: String },

    /// The run was interrupted (SIGINT/SIGTERM) at this step; what ran is kept.
    #[error("interrupted at t = {t:.4} s (step {step})")]
    Interrupted { t: f64, step: usize },

    /// Interrupted (SIGINT/SIGTERM) before any result of the work was complete (no training
    /// episode, no run): no result file is written. The logs of the interrupted runs are
    /// still finalized with what they hold.
    #[error("interrupted before {what}")]
    InterruptedEarly { what: String },

    /// The MCAP writer failed.
    #[error("{path}: MCAP log: {reason}")]
    Log { path: PathBuf, reason: String },

    /// A weights file is missing, corrupt, of the wrong shape, or holds non-finite numbers.
    #[error("{file}: weights file: {reason}")]
    Weights { file: String, reason: String },

    /// A URDF could not be read into a controlled chain (any serial arm, `crate::chain`).
    #[error(transparent)]
    Chain(#[from] crate::chain::ChainError),

    /// The physics engine could not be built from a valid description.
    #[error("{file}: physics engine: {reason}")]
    Engine { file: String, reason: String },
}

impl Error {
    /// Shorthand for an [`Error::InvalidParameter`].
    pub fn param(field: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Error::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Shorthand for an [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, action: &'static str, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            action,
            error: source,
        }
    }
}
