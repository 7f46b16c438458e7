//! The comparison from the library: train the network on the paper's arm, run all ten
//! controllers (the paper's, the baselines, the ablations) on three evaluation seeds, print the report.
//!
//! `cargo run --release --example paper_comparison [URDF]` (writes into `runs/example/`).

use armlab::compare::{compare, markdown, CompareOptions};
use armlab::scenario::Scenario;

fn main() -> anyhow::Result<()> {
    let mut s = Scenario::default();
    if let Some(urdf) = std::env::args().nth(1) {
        s.urdf = urdf.into();
    }
    let opts = CompareOptions { logs: false, force: true, ..CompareOptions::new(vec![1, 2, 3], "runs/example".into()) };
    let report = compare(&s, &opts, &|phase, done, total| eprint!("\r{phase} {done}/{total}   "))?;
    eprintln!();
    println!("{}", markdown(&report, "cargo run --release --example paper_comparison"));
    Ok(())
}
