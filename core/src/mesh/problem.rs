//! Why a mesh visual cannot be shown: a [`MeshProblem`] names the URI as the URDF wrote it and
//! what is wrong. A warning for the caller to print, never an error that stops a run.

/// A mesh that could not be used, by its URI as the URDF wrote it; `more` are the other URIs
/// with the same reason (a missing package is one problem, however many meshes it holds).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MeshProblem {
    pub uri: String,
    pub reason: String,
    pub more: Vec<String>,
}

/// How many URIs a message lists before it counts the rest.
const LISTED: usize = 3;

impl std::fmt::Display for MeshProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.more.is_empty() {
            return write!(f, "mesh {}: {}", self.uri, self.reason);
        }
        let all: Vec<&str> = std::iter::once(self.uri.as_str()).chain(self.more.iter().map(String::as_str)).collect();
        let rest = if all.len() > LISTED { format!(" and {} more", all.len() - LISTED) } else { String::new() };
        write!(f, "{} meshes ({}{rest}): {}", all.len(), all[..all.len().min(LISTED)].join(", "), self.reason)
    }
}

impl MeshProblem {
    pub(crate) fn new(uri: &str, reason: impl Into<String>) -> Self {
        MeshProblem { uri: uri.to_string(), reason: reason.into(), more: Vec::new() }
    }

    /// `problems` with one entry per reason, in first-seen order, each URI once.
    pub fn grouped(problems: Vec<MeshProblem>) -> Vec<MeshProblem> {
        let mut out: Vec<MeshProblem> = Vec::new();
        for p in problems {
            match out.iter_mut().find(|o| o.reason == p.reason) {
                Some(o) => {
                    for u in std::iter::once(p.uri).chain(p.more) {
                        if o.uri != u && !o.more.contains(&u) {
                            o.more.push(u);
                        }
                    }
                }
                None => out.push(p),
            }
        }
        out
    }
}
