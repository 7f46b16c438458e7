//! The paper's figures are drawn from what a log holds: the trace read back from an MCAP equals
//! the one taken from the run's tape, and `armlab plot` writes decodable PNG and SVG figures.

mod common;
use armlab::plot::{write_figures, Trace};
use armlab::run::{load_arm, run_n, LogOptions};
use armlab::scenario::Scenario;
use std::process::Command;

#[test]
fn trace_from_log_equals_trace_from_tape_and_figures_render() {
    let dir = std::env::temp_dir().join(format!("armlab-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("smc.mcap");
    let s = Scenario { duration: 4.0, log_every: 1, ..Scenario::default() };
    let out = run_n::<2>(&s, &LogOptions { mcap: Some(log.clone()), force: true, ..Default::default() }).unwrap();
    let from_log = Trace::from_mcap(&log).unwrap();
    let from_tape = Trace::from_tape("smc", &out.tape, &load_arm(&s).unwrap().kinematics());
    assert_eq!(from_log.controller, "smc");
    assert_eq!(from_log.t.len(), from_tape.t.len());
    for (a, b) in from_log.t.iter().zip(&from_tape.t) {
        assert!((a - b).abs() < 1e-9);
    }
    assert_eq!(from_log.q, from_tape.q);
    assert_eq!(from_log.e, from_tape.e);
    assert_eq!(from_log.tau, from_tape.tau);
    assert_eq!(from_log.zeta_measured, from_tape.zeta_measured);
    assert_eq!(from_log.tip_error, from_tape.tip_error);
    assert!(from_tape.tip_error.iter().all(|v| v.is_finite()) && from_tape.tip_error.iter().any(|v| *v > 0.0));

    let files = write_figures(&[from_log], &dir.join("fig")).unwrap();
    // SMC has no network: positions, torques, errors (one panel per joint) and the tip's
    // Cartesian error (one panel), PNG + SVG each; no zeta figure.
    assert_eq!(files.len(), 8, "{files:?}");
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        let single = f.file_stem().unwrap() == "tip_error";
        if f.extension().unwrap() == "png" {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
            // IHDR: width and height (450 px a panel row).
            assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 1400);
            assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), if single { 450 } else { 900 });
            assert!(bytes.len() > 20_000, "{} is suspiciously small", f.display());
        } else {
            let text = String::from_utf8(bytes).unwrap();
            assert!(text.contains("<svg") && text.contains("smc"));
            assert!(single || text.contains("joint 2"), "{}", f.display());
        }
    }

    // The CLI on the same log, and a clear error on a file that is not a run log.
    let exe = env!("CARGO_BIN_EXE_armlab");
    let o = Command::new(exe).args(["plot", log.to_str().unwrap(), "--out", dir.join("cli").to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("cli/positions.png").is_file() && dir.join("cli/errors.svg").is_file());
    std::fs::write(dir.join("junk.mcap"), b"not an mcap").unwrap();
    let o = Command::new(exe).args(["plot", dir.join("junk.mcap").to_str().unwrap(), "--out", dir.join("x").to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("junk.mcap") && !err.contains("panicked"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
