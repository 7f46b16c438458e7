//! The paper's figures are drawn from what a log holds: the trace read back from an MCAP equals
//! the one taken from the run's tape, and `armlab plot` writes decodable PNG and SVG figures.

mod common;
use common::scratch::Scratch;
#[allow(unused_imports)]
use common::CappedOutput;
use armlab::plot::{write_figures, Trace};
use armlab::run::{load_arm, LogOptions};
use armlab::execute::run_full;
use armlab::scenario::Scenario;
use std::process::Command;

#[test]
fn trace_from_log_equals_trace_from_tape_and_figures_render() {
    let dir = Scratch::new("plot");
    let log = dir.join("smc.mcap");
    let s = Scenario { duration: 4.0, log_every: 1, ..Scenario::default() };
    let out = run_full(&s, &LogOptions { mcap: Some(log.clone()), force: true, ..Default::default() }).unwrap();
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
    let o = Command::new(exe).args(["plot", log.to_str().unwrap(), "--out", dir.join("cli").to_str().unwrap()]).output_capped();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("cli/positions.png").is_file() && dir.join("cli/errors.svg").is_file());
    std::fs::write(dir.join("junk.mcap"), b"not an mcap").unwrap();
    let o = Command::new(exe).args(["plot", dir.join("junk.mcap").to_str().unwrap(), "--out", dir.join("x").to_str().unwrap()]).output_capped();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("junk.mcap") && !err.contains("panicked"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Width and height of a PNG, from its IHDR chunk.
fn png_size(path: &std::path::Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[1..4], b"PNG", "{}", path.display());
    (u32::from_be_bytes(b[16..20].try_into().unwrap()), u32::from_be_bytes(b[20..24].try_into().unwrap()))
}

/// `armlab plot` of an n-joint log: a panel per joint, stacked up to three joints and in a
/// two-column grid beyond (450 pixels per row), and the tip's error as its own figure; the trace
/// read from the log has the arm's joint count and the tape's tip error.
fn n_joint_figures(n: usize, arm: &str, size: (u32, u32)) {
    let dir = Scratch::new(&format!("plots-{arm}"));
    let log = dir.join("run.mcap");
    let s = Scenario { urdf: std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/arms").join(format!("{arm}.urdf")), duration: 1.0, log_every: 1, ..Scenario::default() };
    let out = run_full(&s, &LogOptions { mcap: Some(log.clone()), force: true, ..Default::default() }).unwrap();
    let from_log = Trace::from_mcap(&log).unwrap();
    assert_eq!(from_log.joints(), n);
    let kin = load_arm(&s).unwrap().kinematics();
    let from_tape = Trace::from_tape("smc", &out.tape, &kin);
    assert_eq!(from_log.tip_error.len(), from_tape.tip_error.len());
    for (a, b) in from_log.tip_error.iter().zip(&from_tape.tip_error) {
        assert!((a - b).abs() < 1e-12, "tip error {a} in the log, {b} from the tape");
    }
    let files = write_figures(&[from_log], &dir.join("figures")).unwrap();
    let names: Vec<String> = files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert!(names.contains(&"tip_error.png".to_string()), "{names:?}");
    assert_eq!(png_size(&dir.join("figures/positions.png")), size);
    assert_eq!(png_size(&dir.join("figures/tip_error.png")), (1400, 450));
}

#[test]
fn three_joints_stack_and_seven_go_in_two_columns() {
    n_joint_figures(3, "three_link", (1400, 1350));
    n_joint_figures(7, "panda", (2000, 1800));
}
