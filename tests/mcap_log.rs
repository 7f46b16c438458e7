//! A run's MCAP reads back with CRC validation on (chunks, data section, summary), every
//! message decodes with its schema, log times are monotonic and equal to the timestamps inside
//! the messages, and the logged values are the tape's. Logging observes only.

mod common;
use common::scratch::Scratch;
use armlab::run::{LogOptions, Setup};
use armlab::execute::{run, run_full};
use armlab::scenario::Scenario;
use foxglove::Decode;
use std::collections::BTreeMap;

fn read_all(path: &std::path::Path) -> Vec<mcap::Message<'static>> {
    armlab::log::read::read_validated(path).expect("CRC-checked read")
}

fn stamp_ns(v: &serde_json::Value) -> u64 {
    v["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000 + v["timestamp"]["nsec"].as_u64().unwrap()
}

#[test]
fn log_reads_back_and_decodes() {
    let dir = Scratch::new("mcap");
    let path = dir.join("run.mcap");
    let s = Scenario { duration: 2.0, log_every: 1, ..Scenario::default() };
    let out = run_full(&s, &LogOptions { mcap: Some(path.clone()), force: true, ..Default::default() }).unwrap();
    let records: Vec<_> = out.tape.records().collect();
    let steps = records.len();
    assert_eq!(steps, 2000);

    let msgs = read_all(&path);
    let mut by_topic: BTreeMap<String, Vec<&mcap::Message>> = BTreeMap::new();
    for m in &msgs {
        by_topic.entry(m.channel.topic.clone()).or_default().push(m);
    }
    assert_eq!(
        by_topic.keys().cloned().collect::<Vec<_>>(),
        ["/controller/state", "/joint_states", "/log", "/metrics", "/reference", "/reference_path", "/robot_description", "/tf", "/tf_static"]
    );
    for (topic, list) in &by_topic {
        let schema = list[0].channel.schema.as_ref().expect("every channel has a schema");
        let expected = match topic.as_str() {
            "/joint_states" => ("foxglove.JointStates", "protobuf"),
            "/controller/state" => ("armlab.ControllerState", "jsonschema"),
            "/tf" | "/tf_static" => ("foxglove.FrameTransforms", "protobuf"),
            "/reference" | "/reference_path" => ("foxglove.SceneUpdate", "protobuf"),
            "/log" => ("foxglove.Log", "protobuf"),
            "/robot_description" => ("std_msgs/msg/String", "ros2msg"),
            _ => ("armlab.Metrics", "jsonschema"),
        };
        assert_eq!((schema.name.as_str(), schema.encoding.as_str()), expected, "{topic}");
        assert!(list.windows(2).all(|w| w[0].log_time <= w[1].log_time), "{topic}: log times not monotonic");
        assert!(list.iter().all(|m| m.log_time == m.publish_time));
    }
    assert_eq!(by_topic["/joint_states"].len(), steps);
    assert_eq!(by_topic["/controller/state"].len(), steps);

    let t0 = armlab::log::DEFAULT_T0_NS;
    for (k, m) in by_topic["/joint_states"].iter().enumerate() {
        let js = foxglove::messages::JointStates::decode(&m.data[..]).expect("JointStates decodes");
        let ts = js.timestamp.expect("timestamp set");
        assert_eq!(ts.total_nanos(), m.log_time, "one clock");
        assert_eq!(m.log_time, t0 + (k as f64 * 1e-3 * 1e9).round() as u64);
        let rec = &records[k];
        assert_eq!(js.joints.len(), 2);
        assert_eq!(js.joints[0].name, "joint1");
        assert_eq!(js.joints[1].position, Some(rec.truth.q[1]));
        assert_eq!(js.joints[0].effort, Some(rec.tau[0]));
    }
    for (k, m) in by_topic["/controller/state"].iter().enumerate() {
        let v: serde_json::Value = serde_json::from_slice(&m.data).expect("JSON decodes");
        assert_eq!(stamp_ns(&v), m.log_time);
        assert_eq!(v["controller"], "smc");
        let rec = &records[k];
        assert_eq!(v["joint1"]["e"].as_f64().unwrap(), rec.error()[0]);
        assert_eq!(v["joint2"]["s"].as_f64().unwrap(), rec.out.s[1]);
        for j in ["joint1", "joint2"] {
            for f in armlab::log::schema::CONTROLLER_JOINT_FIELDS {
                assert!(v[j][f].is_f64(), "{j}.{f} missing or not a number");
            }
            assert!(v[j]["saturated"].is_boolean() && v[j]["at_limit"].is_boolean(), "{j}: flags");
        }
        assert!(v.get("joint3").is_none(), "two joints only");
        // The tip's Cartesian error, by hand for two unit links in their plane: the distance
        // between (cos q1 + cos(q1 + q2), sin q1 + sin(q1 + q2)) at q and at q_ref.
        let tip = |q: &nalgebra::DVector<f64>| nalgebra::Vector2::new(q[0].cos() + (q[0] + q[1]).cos(), q[0].sin() + (q[0] + q[1]).sin());
        let want = (tip(&rec.truth.q) - tip(&rec.reference.q)).norm();
        let got = v["tip_error"].as_f64().expect("tip_error is a number");
        assert!((got - want).abs() < 1e-9, "step {k}: tip_error {got} vs {want} by hand");
    }
    let last: serde_json::Value = serde_json::from_slice(&by_topic["/metrics"].last().unwrap().data).unwrap();
    assert_eq!(last["final"], true);
    assert_eq!(last["status"], "ok");
    let ise = out.report.metrics.ise;
    assert!((last["ise"][0].as_f64().unwrap() - ise[0]).abs() < 1e-12 * ise[0].max(1.0));
    assert_eq!(last["summary"]["ise"][1].as_f64().unwrap(), ise[1]);

    // Metadata and attachment: the summary indexes them.
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("file has a summary (finish() ran)");
    assert_eq!(summary.attachment_indexes.len(), 2, "the URDF and the layout");
    assert_eq!(summary.metadata_indexes.len(), 1);
    let meta = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
    assert_eq!(meta.name, "run_config");
    assert_eq!(meta.metadata["urdf_sha256"], out.report.urdf_sha256);
    let scenario: Scenario = serde_json::from_str(&meta.metadata["scenario"]).unwrap();
    assert_eq!(scenario, out.report.scenario, "the metadata holds the scenario of the report");
    assert_eq!(scenario, Setup::from_scenario(&s).unwrap().scenario(), "the metadata holds the resolved scenario");
    assert_eq!((scenario.duration, scenario.log_every, scenario.seed), (s.duration, s.log_every, s.seed));
    let att = mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).unwrap();
    assert!(std::str::from_utf8(&att.data).unwrap().contains("<robot"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn logging_observes_only() {
    // With a stateful controller (ANNSMC adapts every step, and the logger reads its network
    // each step): the same tape and measures with and without the log, and the same final
    // weights.
    let dir = Scratch::new("observe");
    let s = Scenario { duration: 2.0, seed: 9, controller: armlab::scenario::ControllerKind::Annsmc, log_every: 1, ..Scenario::default() };
    let net = armlab::controller::Network::random(2, 4, 0.5, 0.1, 5).unwrap();
    let nominal = armlab::controller::Nominal::paper(armlab::model::ArmParams::paper(), 2).unwrap();
    let mut a = armlab::controller::Annsmc::new(nominal, s.gains.resolve(2).unwrap(), s.adaptive, net.clone(), s.dt);
    let mut b = a.clone();
    let setup = armlab::run::Setup::from_scenario(&s).unwrap();
    let with = armlab::execute::execute(&setup, armlab::execute::Driver::Custom(&mut a), &LogOptions { mcap: Some(dir.join("a.mcap")), force: true, ..Default::default() }).unwrap();
    let without = armlab::execute::execute(&setup, armlab::execute::Driver::Custom(&mut b), &LogOptions::default()).unwrap();
    assert_eq!(with.tape, without.tape);
    assert_eq!(with.report.metrics, without.report.metrics);
    assert_eq!(a.network(), b.network());
    assert!(a.network() != &net, "the network adapted during the run");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn existing_log_is_not_overwritten_without_force() {
    let dir = Scratch::new("force");
    let path = dir.join("x.mcap");
    std::fs::write(&path, b"keep me").unwrap();
    let s = Scenario { duration: 0.1, ..Scenario::default() };
    let e = run(&s, &LogOptions { mcap: Some(path.clone()), force: false, ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("x.mcap") && e.to_string().contains("--force"), "{e}");
    assert_eq!(std::fs::read(&path).unwrap(), b"keep me");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn neural_controller_logs_nn_state() {
    let dir = Scratch::new("nn");
    let path = dir.join("ann.mcap");
    let s = Scenario { duration: 1.0, controller: armlab::scenario::ControllerKind::Annsmc, ..Scenario::default() };
    let net = armlab::controller::Network::random(2, 4, 0.5, 0.1, 5).unwrap();
    let out = armlab::execute::execute(&armlab::run::Setup::from_scenario(&s).unwrap(), armlab::execute::Driver::Network(&net), &LogOptions { mcap: Some(path.clone()), force: true, ..Default::default() }).unwrap();
    let msgs = read_all(&path);
    let nn: Vec<_> = msgs.iter().filter(|m| m.channel.topic == "/nn/state").collect();
    assert_eq!(nn.len(), 50, "one per logged sample (log_every = 20): 50 Hz over 1 s");
    assert_eq!(nn[0].channel.schema.as_ref().unwrap().name, "armlab.NnState");
    for m in &nn {
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        assert_eq!(stamp_ns(&v), m.log_time);
        assert_eq!(v["wj"].as_array().unwrap().len(), 25);
        assert_eq!(v["wk"].as_array().unwrap().len(), 10);
        let wk: Vec<f64> = v["wk"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        let norm = wk.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm - v["wk_norm"].as_f64().unwrap()).abs() < 1e-9);
        assert!(v["wk_norm"].as_f64().unwrap() <= v["wk_bound"].as_f64().unwrap() + 1e-9);
        assert!(v["wk_projecting"].is_boolean());
    }
    // The first message is the injected network, before any adaptation.
    let first: serde_json::Value = serde_json::from_slice(&nn[0].data).unwrap();
    assert_eq!(first["wk"][1].as_f64().unwrap(), net.wk[(0, 1)], "row-major Wk");
    // zeta_hat on /controller/state is the network's output.
    let cs: Vec<_> = msgs.iter().filter(|m| m.channel.topic == "/controller/state").collect();
    let v: serde_json::Value = serde_json::from_slice(&cs[0].data).unwrap();
    let first_rec = out.tape.get(0);
    assert_eq!(v["joint1"]["zeta_hat"].as_f64().unwrap(), first_rec.out.zeta_hat[0]);
    assert!(first_rec.out.zeta_hat[0] != 0.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn log_every_decimates_samples_not_measures() {
    let dir = Scratch::new("every");
    let s = Scenario { duration: 1.0, log_every: 25, ..Scenario::default() };
    let out = run_full(&s, &LogOptions { mcap: Some(dir.join("d.mcap")), force: true, ..Default::default() }).unwrap();
    let msgs = read_all(&dir.join("d.mcap"));
    let js: Vec<_> = msgs.iter().filter(|m| m.channel.topic == "/joint_states").collect();
    assert_eq!(js.len(), 40, "1000 steps / 25");
    assert!(js.iter().enumerate().all(|(k, m)| m.log_time == armlab::log::DEFAULT_T0_NS + k as u64 * 25_000_000));
    // The final ISE on /metrics is over every step, as in the report.
    let last: serde_json::Value = serde_json::from_slice(&msgs.iter().rfind(|m| m.channel.topic == "/metrics").unwrap().data).unwrap();
    assert_eq!(last["summary"]["ise"][0].as_f64().unwrap(), out.report.metrics.ise[0]);
    assert_eq!(out.tape.len(), 1000);
    std::fs::remove_dir_all(&dir).ok();
}

/// The MCAP sink called directly, as a run's only sink (through the live-target hook).
struct Inline(std::path::PathBuf);

impl armlab::log::LiveTarget for Inline {
    fn sink(&self, _: &str) -> armlab::Result<Box<dyn armlab::log::Sink>> {
        Ok(Box::new(armlab::log::McapSink::create(&self.0, true)?))
    }
}

/// The log's thread (`log::BackgroundSink`, the default) writes the file byte for byte as the
/// MCAP sink called on the loop's thread does: the same run (ANNSMC, every step logged, so that
/// many batches cross the threads; and the Panda, with its larger messages) both ways.
#[test]
fn the_log_thread_writes_the_same_bytes_as_the_inline_sink() {
    let dir = Scratch::new("mcap-bytes");
    let arms = [("two_link", Scenario { duration: 1.0, log_every: 1, controller: armlab::scenario::ControllerKind::Annsmc, ..Scenario::default() }), (
        "panda",
        Scenario { urdf: std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/arms/panda.urdf"), duration: 1.0, log_every: 1, controller: armlab::scenario::ControllerKind::Annsmc, ..Scenario::default() },
    )];
    for (name, s) in arms {
        let (threaded, inline) = (dir.join(format!("{name}-thread.mcap")), dir.join(format!("{name}-inline.mcap")));
        for opts in [
            LogOptions { mcap: Some(threaded.clone()), force: true, record_tape: false, live: None },
            LogOptions { mcap: None, force: true, record_tape: false, live: Some(std::sync::Arc::new(Inline(inline.clone()))) },
        ] {
            let report = {
                let setup = Setup::from_scenario(&s).unwrap();
                let net = setup.untrained_network().unwrap();
                armlab::execute::execute(&setup, armlab::execute::Driver::Network(&net), &opts).map(|o| o.report)
            }
            .unwrap();
            assert!(report.ok(), "{name}");
        }
        let (a, b) = (std::fs::read(&threaded).unwrap(), std::fs::read(&inline).unwrap());
        assert!(a.len() > 1 << 18, "{name}: {} bytes: precondition, several batches of 64 kB", a.len());
        assert!(a == b, "{name}: {} bytes on the thread, {} inline", a.len(), b.len());
    }
}

/// A sink that fails from its `at`-th message on, as a full disk does.
struct FullAt(usize, std::sync::Arc<std::sync::atomic::AtomicUsize>);

impl armlab::log::Sink for FullAt {
    fn add_channel(&mut self, _: &str, _: &str, _: &str, _: &[u8], _: &str) -> armlab::Result<u16> {
        Ok(0)
    }
    fn write(&mut self, _: u16, _: u32, _: u64, _: &[u8]) -> armlab::Result<()> {
        let n = self.1.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        if n >= self.0 {
            return Err(armlab::Error::Log { path: "full.mcap".into(), reason: format!("no space left at message {n}") });
        }
        Ok(())
    }
}

struct FullTarget(usize);

impl armlab::log::LiveTarget for FullTarget {
    fn sink(&self, _: &str) -> armlab::Result<Box<dyn armlab::log::Sink>> {
        Ok(Box::new(FullAt(self.0, Default::default())))
    }
}

/// A log that fails during the run: the run stops there and its error is the first one (the
/// cause), not the error of writing the end events to the same full log afterwards.
#[test]
fn a_log_failing_mid_run_reports_its_first_error() {
    let s = Scenario { duration: 2.0, ..Scenario::default() };
    let opts = LogOptions { mcap: None, force: true, record_tape: false, live: Some(std::sync::Arc::new(FullTarget(300))) };
    let e = run(&s, &opts).unwrap_err().to_string();
    assert!(e.contains("full.mcap") && e.contains("no space left at message 300"), "{e}");
}
