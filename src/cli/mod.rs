//! The command line's own pieces (presentation, not experiments): the binary's modules.

pub mod progress;
