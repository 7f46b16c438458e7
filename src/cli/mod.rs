//! The command line's own pieces (presentation, not experiments): the binary's modules.

macro_rules! println {
    () => { $crate::cli::out::stdout(format_args!(""), true) };
    ($($t:tt)*) => { $crate::cli::out::stdout(format_args!($($t)*), true) };
}
#[allow(unused_macros)] // for print! calls to come
macro_rules! print {
    ($($t:tt)*) => { $crate::cli::out::stdout(format_args!($($t)*), false) };
}
macro_rules! eprintln {
    () => { $crate::cli::out::stderr(format_args!(""), true) };
    ($($t:tt)*) => { $crate::cli::out::stderr(format_args!($($t)*), true) };
}
#[allow(unused_macros)]
macro_rules! eprint {
    ($($t:tt)*) => { $crate::cli::out::stderr(format_args!($($t)*), false) };
}

pub mod args;
pub mod commands;
pub mod live;
pub mod out;
pub mod progress;
pub mod refuse;
