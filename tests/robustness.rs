//! Nothing breaks silently: a diverging run stops with an error that says when and where, its
//! log is finalized with every step up to it and a `/log` event, and its JSON records the
//! failure instead of numbers; runs reproduce byte for byte (MCAP included), independent of the
//! thread count; `armlab rerun` reproduces a report from the report alone.

mod common;
use common::scratch::Scratch;
#[allow(unused_imports)]
use common::CappedOutput;
use armlab::compare::{compare, CompareOptions};
use armlab::controller::{ControlOutput, Controller, Measurement};
use armlab::reference::RefPoint;
use armlab::run::{LogOptions, Setup};
use armlab::execute::run;
use armlab::scenario::{ControllerKind, Scenario};
use armlab::sweep::{run_sweep, Shard, SweepSpec};
use common::urdf_path;
use foxglove::Decode;
use std::process::Command;

fn read_all(path: &std::path::Path) -> Vec<mcap::Message<'static>> {
    armlab::log::read::read_validated(path).expect("CRC-checked read")
}

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("rob-{name}"))
}

#[test]
fn divergence_stops_with_when_and_where_and_keeps_the_log() {
    let dir = tmp("div");
    let path = dir.join("div.mcap");
    // A speed bound the first transient exceeds: the run must stop there.
    let s = Scenario { max_velocity: 0.5, log_every: 1, ..Scenario::default() };
    let r = &run(&s, &LogOptions { mcap: Some(path.clone()), force: true, ..Default::default() }).unwrap();
    assert_eq!(r.status, "diverged");
    let f = r.failure.as_deref().unwrap();
    assert!(f.contains("diverged at t = ") && f.contains("joint") && f.contains("max_velocity = 0.5"), "{f}");
    assert!(r.steps > 10 && r.steps < 20_000, "stopped at {}", r.steps);
    let json = r.to_json();
    assert!(json.get("ise").is_none() && json["partial"] == true && json["status"] == "diverged", "{json}");
    // The log holds every step up to the failure, finalized, with the event.
    let msgs = read_all(&path);
    let js = msgs.iter().filter(|m| m.channel.topic == "/joint_states").count();
    assert_eq!(js, r.steps);
    let events: Vec<String> = msgs
        .iter()
        .filter(|m| m.channel.topic == "/log")
        .map(|m| foxglove::messages::Log::decode(&m.data[..]).unwrap().message)
        .collect();
    assert!(events.last().unwrap().contains("run stopped: simulation diverged"), "{events:?}");
    std::fs::remove_dir_all(&dir).ok();
}

struct NanController;
impl Controller for NanController {
    fn name(&self) -> &str {
        "nan"
    }
    fn control(&mut self, m: &Measurement, _r: &RefPoint, out: &mut ControlOutput) {
        *out = ControlOutput::zeros(m.q.len());
        out.tau[0] = if m.t > 0.5 { f64::NAN } else { 1.0 };
    }
}

#[test]
fn non_finite_command_is_a_named_divergence() {
    let s = Scenario { duration: 2.0, ..Scenario::default() };
    let out = armlab::execute::execute(&Setup::from_scenario(&s).unwrap(), armlab::execute::Driver::Custom(&mut NanController), &LogOptions::default()).unwrap();
    assert_eq!(out.report.status, "diverged");
    let f = out.report.failure.unwrap();
    assert!(f.contains("non-finite torque") && f.contains("t = 0.501"), "{f}");
    assert_eq!(out.report.steps, 501);
}

#[test]
fn same_inputs_give_byte_identical_logs() {
    // One run is one thread (its log's writer aside, checked against the inline sink in
    // `mcap_log.rs`): run twice, the same bytes.
    let dir = tmp("bytes");
    let s = Scenario { duration: 2.0, seed: 3, ..Scenario::default() };
    for k in ["a", "b"] {
        run(&s, &LogOptions { mcap: Some(dir.join(format!("{k}.mcap"))), force: true, ..Default::default() }).unwrap();
    }
    let a = std::fs::read(dir.join("a.mcap")).unwrap();
    assert_eq!(a, std::fs::read(dir.join("b.mcap")).unwrap(), "same run, different bytes");
    std::fs::remove_dir_all(&dir).ok();
}

/// Every file under `dir`, by name, with its bytes.
fn files(dir: &std::path::Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_file()).map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap())).collect()
}

/// A report as JSON with its wall-clock fields removed and its output directory written `DIR`.
fn comparable(v: &serde_json::Value, dir: &std::path::Path) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| !k.contains("wall_s"));
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let text = v.to_string().replace(&dir.display().to_string(), "DIR");
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    strip(&mut v);
    v
}

#[test]
fn the_comparison_and_the_sweep_give_the_same_bits_whatever_the_threads() {
    // The comparison runs its controllers on rayon's pool (while the network trains) and the
    // sweep on `--jobs` workers: in a pool of 1 thread the runs go one after the other in job
    // order, in a pool of 4 (on 2 cores) they interleave and finish in another order. The
    // reports (wall-clock times aside) and every run's MCAP are the same bits.
    let dir = tmp("threads");
    let base = Scenario { duration: 1.0, seed: 3, ..Scenario::default() };
    let mut reports = Vec::new();
    for threads in [1, 4] {
        let out = dir.join(format!("compare{threads}"));
        let opts = CompareOptions { force: true, figures: false, ..CompareOptions::new(vec![1, 2], out.clone()) };
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let r = pool.install(|| {
            assert_eq!(rayon::current_num_threads(), threads);
            compare(&base, &opts, &|_, _, _| {}).unwrap()
        });
        assert_eq!(r.runs.len(), 20);
        reports.push((comparable(&serde_json::to_value(&r).unwrap(), &out), files(&out)));
    }
    let ((r1, f1), (r4, f4)) = (&reports[0], &reports[1]);
    assert!(r1 == r4, "the comparison's report differs between 1 and 4 threads");
    assert!(f1.len() >= 20 && f1.keys().eq(f4.keys()), "files: {:?} vs {:?}", f1.keys(), f4.keys());
    for (name, bytes) in f1 {
        if name.ends_with(".mcap") || name == "weights.json" {
            assert!(bytes == &f4[name], "{name} differs between 1 and 4 threads");
        }
    }
    // A sweep with logs on 1 and 2 workers writes identical files.
    for jobs in [1, 2] {
        let spec = SweepSpec {
            base: base.clone(),
            arms: vec![armlab::sweep::ArmEntry::plain(urdf_path("two_link.urdf"))],
            controllers: vec![ControllerKind::Smc, ControllerKind::Annsmc],
            seeds: vec![1, 2],
            shard: Shard::ALL,
            jobs,
            out_dir: dir.join(format!("jobs{jobs}")),
            logs: true,
            force: true,
        };
        run_sweep(&spec, &|_| {}).unwrap();
    }
    for name in ["two_link-smc-seed1.mcap", "two_link-annsmc-seed2.mcap"] {
        let x = std::fs::read(dir.join("jobs1").join(name)).unwrap();
        let y = std::fs::read(dir.join("jobs2").join(name)).unwrap();
        assert!(x == y, "{name} differs between 1 and 2 workers");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn rerun_reproduces_a_run_report() {
    let dir = tmp("rerun");
    let exe = env!("CARGO_BIN_EXE_armlab");
    let m = dir.join("m.json");
    let o = Command::new(exe)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", "--duration", "2", "--seed", "5", "--no-log", "--metrics", m.to_str().unwrap()])
        .output_capped();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
    for key in ["armlab_version", "urdf_sha256", "seed", "scenario"] {
        assert!(!v[key].is_null(), "report lacks {key}");
    }
    let o = Command::new(exe)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["rerun", m.to_str().unwrap(), "--out", dir.join("re").to_str().unwrap()])
        .output_capped();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && out.contains("identical to the report"), "{out} {}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).ok();
}
