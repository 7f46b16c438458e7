//! Why a mesh visual cannot be shown: a [`MeshProblem`] names the URI as the URDF wrote it and
//! what is wrong. A warning for the caller to print, never an error that stops a run.

/// A mesh that could not be used, by its URI as the URDF wrote it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MeshProblem {
    pub uri: String,
    pub reason: String,
}

impl std::fmt::Display for MeshProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "mesh {}: {}", self.uri, self.reason)
    }
}

impl MeshProblem {
    pub(crate) fn new(uri: &str, reason: impl Into<String>) -> Self {
        MeshProblem { uri: uri.to_string(), reason: reason.into() }
    }
}
