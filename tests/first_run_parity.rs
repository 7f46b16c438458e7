//! The first-run parity check (issue 22, item 1): the first run of an arm configuration checks
//! the engine by closed-loop parity and caches the verdict; a configuration that misses parity
//! is a warning naming `armlab parity`; one that keeps it says nothing. The expected verdicts
//! come from the arms' parity studies (BENCHMARKS.md, issue 22): the paper arm at its six
//! iterations keeps parity to 0.01%, the Panda at one substep misses it by far more than 2%.

mod common;
use common::scratch::Scratch;
use armlab::parity::first_run::{check, configuration, FirstRun};
use armlab::parity::with_substeps;
use armlab::{Preset, Scenario};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scenario(urdf: &str) -> Scenario {
    Scenario { urdf: root().join(urdf), duration: 2.0, ..Scenario::default() }
}

/// A fresh folder of the test's own.
fn scratch(name: &str) -> Scratch {
    Scratch::new(&format!("first-run-{name}"))
}

fn verdict(found: &FirstRun) -> (&armlab::parity::first_run::Verdict, bool, Option<&Path>) {
    match found {
        FirstRun::Checked { verdict, cached, file } => (verdict, *cached, file.as_deref()),
        other => panic!("not checked: {other:?}"),
    }
}

#[test]
fn a_configuration_that_misses_parity_is_checked_once_cached_and_warned_about() {
    let dir = scratch("miss");
    let dir = dir.path();
    let panda = with_substeps(&scenario("urdf/arms/panda.urdf"), Preset::Urdf, 1);
    let first = check(&panda, Some(dir));
    let (v, cached, file) = verdict(&first);
    assert!(!cached && !v.kept, "{v:?}");
    assert_eq!(v.substeps, 1);
    assert_eq!(v.ratios.len(), 7);
    let worst = v.ratios.iter().map(|r| (r - 1.0).abs()).fold(0.0, f64::max);
    assert!(worst > 0.02, "{:?}", v.ratios);
    let file = file.expect("the verdict is cached").to_path_buf();
    assert!(file.starts_with(dir));
    let warning = first.warning(&panda).expect("a warning");
    assert!(warning.contains("armlab parity --urdf") && warning.contains("panda_joint") && warning.contains("1 substep"), "{warning}");
    // The second run of the configuration reads the verdict: the same, marked cached.
    let second = check(&panda, Some(dir));
    let (v2, cached2, _) = verdict(&second);
    assert!(cached2);
    assert_eq!(v2, v);
    // A cache file that is not a verdict is checked again and overwritten.
    std::fs::write(&file, "{ half a file").unwrap();
    match check(&panda, Some(dir)) {
        FirstRun::Checked { verdict: v3, cached: false, .. } => assert_eq!(&v3, v),
        other => panic!("not checked again: {other:?}"),
    }
    assert!(serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&file).unwrap()).is_ok());
}

#[test]
fn a_configuration_that_keeps_parity_warns_of_nothing_and_each_part_of_the_key_counts() {
    let dir = scratch("keep");
    let dir = dir.path();
    let paper = scenario("urdf/two_link.urdf");
    let found = check(&paper, Some(dir));
    let (v, _, _) = verdict(&found);
    assert!(v.kept && v.ratios.iter().all(|r| (r - 1.0).abs() < 0.02), "{v:?}");
    assert_eq!(found.warning(&paper), None);
    // The analytic plant has no engine to check.
    assert_eq!(check(&Scenario { plant: armlab::PlantKind::Analytic, ..paper.clone() }, Some(dir)), FirstRun::NoEngine);
    // Another dt, engine, tip or lock is another configuration: another key.
    let key = |s: &Scenario| configuration(&armlab::run::Setup::from_scenario(&armlab::parity::first_run::probe(s)).unwrap());
    let base = scenario("urdf/arms/three_link.urdf");
    let variants = [
        Scenario { dt: 5e-4, ..base.clone() },
        with_substeps(&base, Preset::Urdf, 5),
        Scenario { tip: Some("link2".into()), ..base.clone() },
        Scenario { tip: Some("link2".into()), locks: vec![("joint3".into(), 0.2)], ..base.clone() },
        Scenario { nominal: armlab::scenario::NominalSpec::Path(root().join("urdf/arms/three_link_payload.urdf")), ..base.clone() },
    ];
    let mut keys: Vec<String> = variants.iter().map(key).collect();
    keys.push(key(&base));
    let n = keys.len();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), n, "every variant is its own configuration");
    // What is not the arm configuration is not checked either: the check's scenario (and so its
    // verdict) is the same for another seed, length, reference or noise.
    let written = Scenario::from_toml_str("seed = 9\nduration = 7.0\n[reference]\namplitude = 0.05\n", "other").unwrap();
    let other = Scenario { urdf: base.urdf.clone(), ..written };
    assert!(other.reference.is_some() && other.seed == 9);
    assert_eq!(key(&other), key(&base));
    assert_eq!(armlab::parity::first_run::probe(&other), armlab::parity::first_run::probe(&base));
}

#[test]
fn the_run_command_checks_the_first_run_only_and_records_a_miss_in_the_report() {
    let (cache, out) = (scratch("cli-cache"), scratch("cli-out"));
    let metrics = out.join("m.json");
    let panda = root().join("urdf/arms/panda.urdf");
    let toml = out.join("panda-1-substep.toml");
    std::fs::write(&toml, format!("urdf = {:?}\nduration = 1.0\n[engine]\nsolver_iterations = 1\n", panda.display().to_string())).unwrap();
    let run = || {
        let o = Command::new(env!("CARGO_BIN_EXE_armlab"))
            .current_dir(root())
            .env("ARMLAB_CACHE_DIR", cache.path())
            .args(["run", "--no-log", "--force", "--scenario"])
            .arg(&toml)
            .arg("--metrics")
            .arg(&metrics)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    let first = run();
    assert!(first.contains("first run of this arm configuration"), "{first}");
    assert!(first.contains("misses closed-loop parity"), "{first}");
    let second = run();
    assert!(!second.contains("first run of this arm configuration"), "{second}");
    assert!(second.contains("misses closed-loop parity"), "the cached miss is still a warning: {second}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&metrics).unwrap()).unwrap();
    let warnings = report["warnings"].as_array().unwrap();
    assert!(warnings.iter().any(|w| w.as_str().unwrap().contains("armlab parity")), "{warnings:?}");
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 1);
}

/// Friction arms are judged, not skipped, and a miss names the friction (issue 32, item 1).
/// Measured with the twin's former tanh friction: a light joint held by 1 N m (the arm of
/// `coulomb_twin.rs`) missed by 97.85% (the twin let it creep), three_link with 1 N m on every
/// joint by 32.01%. With exact Coulomb friction the held arm keeps parity (0.46%), and the
/// three_link variant misses only just, 2.20% at 3 substeps over the check's 2 s (`armlab
/// parity` keeps it at 3: 1.30% over 20 s, shrinking with the substeps).
#[test]
fn friction_arms_are_judged_and_a_miss_names_the_friction() {
    let cache = scratch("friction-cache");
    let dir = scratch("friction-arms");
    let three = std::fs::read_to_string(root().join("urdf/arms/three_link.urdf")).unwrap().replace("friction=\"0.1\"", "friction=\"1\"");
    let verdict = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let s = Scenario { urdf: path, ..Scenario::default() };
        match check(&s, Some(cache.path())) {
            FirstRun::Checked { verdict, .. } => (verdict.worst().map(|(_, r)| (r - 1.0).abs()).unwrap(), verdict.kept, FirstRun::Checked { verdict, cached: false, file: None }.warning(&s)),
            other => panic!("{name}: not checked: {other:?}"),
        }
    };
    let (worst, kept, warning) = verdict("held.urdf", common::HELD_BY_FRICTION);
    assert!(kept && worst < 0.006, "held: {worst} {warning:?}");
    let (worst, kept, warning) = verdict("three_link_1Nm.urdf", &three);
    assert!(!kept && (worst - 0.022).abs() < 5e-4, "three_link 1 N m: {worst}");
    let w = warning.expect("a miss is a warning");
    assert!(w.contains("dry friction on 'joint1' (1 N m or N), 'joint2' (1 N m or N), 'joint3' (1 N m or N)") && w.contains("armlab parity"), "{w}");
}
