//! Where the log's cost goes (issue 12, BENCHMARKS.md): the plant alone, stepped with the torques
//! the closed loop applied (the same states); then the same 20 s ANNSMC run (a random network,
//! the default engine) with no log; with the log's messages built and handed to a sink
//! that discards them (the loop thread's own share: JSON, protobuf, kinematics); with the MCAP
//! written on the loop's thread (encoding, zstd and I/O inline, as before issue 12); and with
//! the MCAP on its own thread (the default, `log::BackgroundSink`). The variants alternate,
//! `REPEATS` times; medians and minima of µs per step.
//!
//! `cargo run --release --example log_cost -- [URDF ...] [--repeats K] [--duration S] [--only K]`
//! (default: the paper's arm, three_link, ur5 and the Panda; 7 repeats of 20 s; `--only K` runs
//! the plant replay and variant K alone (0 = no log ... 3 = MCAP on its own thread), e.g. under
//! callgrind, whose counts do not depend on the machine's load).

use armlab::controller::Network;
use armlab::log::{LiveTarget, McapSink, Sink};
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// A sink that takes every record and keeps none.
struct Discard;

impl Sink for Discard {
    fn add_channel(&mut self, _: &str, _: &str, _: &str, _: &[u8], _: &str) -> armlab::Result<u16> {
        Ok(0)
    }
    fn write(&mut self, _: u16, _: u32, _: u64, data: &[u8]) -> armlab::Result<()> {
        std::hint::black_box(data);
        Ok(())
    }
    fn metadata(&mut self, _: &str, _: &BTreeMap<String, String>) -> armlab::Result<()> {
        Ok(())
    }
}

/// The run's sink, given as a "live" target: discarding, or an MCAP file written inline.
enum Target {
    Discard,
    Inline(PathBuf),
}

impl LiveTarget for Target {
    fn sink(&self, _: &str) -> armlab::Result<Box<dyn Sink>> {
        Ok(match self {
            Target::Discard => Box::new(Discard),
            Target::Inline(p) => Box::new(McapSink::create(p, true)?),
        })
    }
}

fn stats(mut v: Vec<f64>) -> String {
    v.sort_by(f64::total_cmp);
    format!("{:7.2} (min {:6.2})", v[v.len() / 2], v[0])
}

fn measure(s: &Scenario, repeats: usize, only: Option<usize>) -> armlab::Result<()> {
    let setup = Setup::from_scenario(s)?.with_controller(ControllerKind::Annsmc);
    let n = setup.dof();
    let net = Network::random(n, 1, 0.5, 0.5, s.training.hidden_for(n))?;
    let dir = std::env::temp_dir();
    let (inline, background) = (dir.join("armlab-log-cost-inline.mcap"), dir.join("armlab-log-cost-bg.mcap"));
    let variants: [(&str, LogOptions); 4] = [
        ("no log", LogOptions { record_tape: false, ..Default::default() }),
        ("messages built, discarded", LogOptions { record_tape: false, live: Some(Arc::new(Target::Discard)), ..Default::default() }),
        ("MCAP on the loop's thread", LogOptions { record_tape: false, live: Some(Arc::new(Target::Inline(inline.clone()))), ..Default::default() }),
        ("MCAP on its own thread", LogOptions { record_tape: false, mcap: Some(background.clone()), force: true, live: None }),
    ];
    let mut us: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut plant_us = Vec::new();
    let taped = armlab::execute::execute(&setup, armlab::execute::Driver::Network(&net), &LogOptions::default())?;
    let torques: Vec<_> = taped.tape.records().map(|r| &r.tau + &r.disturbance).collect();
    for _ in 0..repeats {
        let mut plant = setup.plant()?;
        plant.set_state(&setup.initial);
        let t = Instant::now();
        for tau in &torques {
            plant.step(tau);
        }
        plant_us.push(t.elapsed().as_secs_f64() * 1e6 / torques.len() as f64);
        for (k, (_, opts)) in variants.iter().enumerate() {
            if only.is_some_and(|o| o != k) {
                us[k].push(f64::NAN);
                continue;
            }
            let t = Instant::now();
            armlab::execute::execute(&setup, armlab::execute::Driver::Network(&net), opts)?;
            us[k].push(t.elapsed().as_secs_f64() * 1e6 / s.steps() as f64);
        }
    }
    let sizes = [&inline, &background].map(|p| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0));
    println!("{} ({n} joints), µs per step, median (min) of {repeats}; ratio of medians to the plant's:", s.urdf.display());
    let plant = stats(plant_us.clone());
    plant_us.sort_by(f64::total_cmp);
    let p = plant_us[plant_us.len() / 2];
    println!("  {:28} {plant}", "plant alone (torques replayed)");
    for ((name, _), mut v) in variants.iter().zip(us) {
        v.sort_by(f64::total_cmp);
        println!("  {name:28} {}  {:.3}", stats(v.clone()), v[v.len() / 2] / p);
    }
    println!("  MCAP bytes: inline {}, own thread {} (the same file: {})", sizes[0], sizes[1], std::fs::read(&inline).ok() == std::fs::read(&background).ok());
    std::fs::remove_file(&inline).ok();
    std::fs::remove_file(&background).ok();
    Ok(())
}

fn main() -> armlab::Result<()> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut flag = |name: &str| -> Option<String> {
        let i = args.iter().position(|a| a == name)?;
        let v = args.get(i + 1).cloned();
        args.drain(i..(i + 2).min(args.len()));
        v
    };
    let repeats = flag("--repeats").and_then(|v| v.parse().ok()).unwrap_or(7usize);
    let duration = flag("--duration").and_then(|v| v.parse().ok()).unwrap_or(20.0f64);
    let only = flag("--only").and_then(|v| v.parse().ok());
    let arms: Vec<PathBuf> = if args.is_empty() {
        ["urdf/two_link.urdf", "urdf/arms/three_link.urdf", "urdf/arms/ur5.urdf", "urdf/arms/panda.urdf"].iter().map(PathBuf::from).collect()
    } else {
        args.iter().map(PathBuf::from).collect()
    };
    for urdf in arms {
        let s = Scenario { urdf, controller: ControllerKind::Annsmc, weights: None, duration, ..Scenario::default() };
        measure(&s, repeats, only)?;
    }
    Ok(())
}
