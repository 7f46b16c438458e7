//! The start-of-run check of the engine (issue 22, item 1): every run compares the engine's
//! mass matrix with the chain's model (CRBA) at its initial state and refuses, with an error
//! naming the worst joint, a plant that is not the URDF's arm.
//!
//! - A plant whose body is scaled by the test hook (`Setup::engine_perturbation`) is refused,
//!   and the joint named is the one an independent computation expects: CRBA of the URDF with
//!   that link's mass and inertia scaled in the text, against CRBA of the URDF, with this
//!   file's own measure.
//! - Every shipped arm passes it as a run builds it (urdf/, urdf/arms/, urdf/held_out/).
//! - Its cost per run, printed.

use armlab::chain::Chain;
use armlab::dynamics::{crba, Data, Model};
use armlab::plant::engine::EngineConfig;
use armlab::plant::{mass_check, ChainRapierPlant};
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};
use armlab::Error;
use std::path::{Path, PathBuf};

mod common;
use common::scratch::Scratch;

/// Per joint, the largest `|a_ij - m_ij| / sqrt(m_ii m_jj)` (this file's own measure).
fn per_joint(a: &nalgebra::DMatrix<f64>, m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    (0..n).map(|r| (0..n).map(|c| (a[(r, c)] - m[(r, c)]).abs() / (m[(r, r)] * m[(c, c)]).sqrt()).fold(0.0, f64::max)).collect()
}

/// The URDF text with link `link`'s mass and inertia entries multiplied by `factor`.
fn scaled_link(text: &str, link: &str, factor: f64) -> String {
    let start = text.find(&format!("<link name=\"{link}\"")).unwrap();
    let end = start + text[start..].find("</link>").unwrap();
    let mut body = text[start..end].to_string();
    for attr in ["value", "ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
        let key = format!("{attr}=\"");
        if let Some(i) = body.find(&key) {
            let from = i + key.len();
            let to = from + body[from..].find('"').unwrap();
            let v: f64 = body[from..to].parse().unwrap();
            body.replace_range(from..to, &format!("{}", v * factor));
        }
    }
    format!("{}{}{}", &text[..start], body, &text[end..])
}

fn three_link() -> PathBuf {
    common::urdf_path("arms/three_link.urdf")
}

#[test]
fn the_check_refuses_a_perturbed_plant_and_names_the_joint() {
    let path = three_link();
    let text = std::fs::read_to_string(&path).unwrap();
    let s = Scenario { urdf: path.clone(), controller: ControllerKind::Smc, duration: 0.5, ..Scenario::default() };
    let base = Setup::from_scenario(&s).unwrap();
    let chain = &base.arm.chain;
    let q0 = base.initial.q.as_slice().to_vec();
    let m = crba(&Model::from_chain(chain), &mut Data::new(&Model::from_chain(chain)), &q0).clone();
    let mut named = Vec::new();
    for (joint, factor) in [(2, 1.5), (0, 3.0)] {
        // Expected: the joint whose row the scaled link changes most, by CRBA of the scaled text.
        let link = chain.joints[joint].body.link.clone();
        let scaled = Chain::from_urdf_str(&scaled_link(&text, &link, factor), "scaled", None, &[]).unwrap();
        let m2 = crba(&Model::from_chain(&scaled), &mut Data::new(&Model::from_chain(&scaled)), &q0).clone();
        let d = per_joint(&m2, &m);
        let expected = (0..d.len()).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
        assert!(d[expected] > 0.01, "the scaled link {link} changes M by {:.3e} only", d[expected]);
        let mut setup = base.clone();
        setup.engine_perturbation = Some((joint, factor));
        let err = match armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &LogOptions { record_tape: false, ..Default::default() }) {
            Err(e) => e,
            Ok(_) => panic!("a plant with link {link} scaled by {factor} ran"),
        };
        let msg = err.to_string();
        println!("{link} x{factor}: {msg}");
        assert!(matches!(err, Error::Engine { .. }), "{msg}");
        let name = &chain.joints[expected].name;
        assert!(msg.contains(&format!("joint '{name}'")), "expected joint '{name}' (measured {d:?}): {msg}");
        assert!(msg.contains("three_link.urdf"), "{msg}");
        named.push(name.clone());
    }
    // The two perturbations name different joints (the check names what it finds, not a fixed
    // joint).
    assert_ne!(named[0], named[1]);
    // Unperturbed, the same setup runs.
    assert!(armlab::execute::execute(&base, armlab::execute::Driver::BuiltIn, &LogOptions { record_tape: false, ..Default::default() }).unwrap().report.ok());
}

/// Every URDF under `dir` (recursively).
fn urdfs(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            urdfs(&p, out);
        } else if p.extension().is_some_and(|e| e == "urdf") {
            out.push(p);
        }
    }
}

#[test]
fn every_shipped_arm_passes_the_check() {
    let mut files = Vec::new();
    urdfs(&common::urdf_path(""), &mut files);
    assert!(files.len() >= 14, "{files:?}");
    for path in &files {
        // The Panda with its hand has two finger leaves: its tool frame is the tip (as its runs).
        let tip = path.ends_with("panda_hand.urdf").then(|| "panda_hand_tcp".to_string());
        let s = Scenario { urdf: path.clone(), tip, ..Scenario::default() };
        let setup = Setup::from_scenario(&s).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        // As a run builds it (the check inside), then the measure itself, for the record.
        setup.plant().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let chain = &setup.arm.chain;
        let mut engine = ChainRapierPlant::with_config(&setup.arm.text, chain, s.dt, &setup.resolved.engine).unwrap();
        let found = mass_check::check(&mut engine, chain, setup.initial.q.as_slice()).unwrap();
        // Which links the engine takes from armlab's decomposition (the loader misreads them).
        let mut robot = setup.arm.robot.clone();
        armlab::plant::engine::inertias_in_link_frames(&mut robot);
        let repaired: Vec<&str> = robot.links.iter().filter(|l| armlab::plant::inertia::repaired(&l.inertial).is_some()).map(|l| l.name.as_str()).collect();
        println!("{}: worst joint '{}' at {:.3e}; links repaired {repaired:?}", path.display(), chain.joints[found.worst_joint].name, found.difference);
        assert!(found.difference < 1e-4, "{}: {found:?}", path.display());
    }
}

#[test]
fn the_check_s_cost_per_run() {
    for file in ["two_link.urdf", "arms/panda.urdf"] {
        let path = common::urdf_path(file);
        let setup = Setup::from_scenario(&Scenario { urdf: path, ..Scenario::default() }).unwrap();
        let chain = &setup.arm.chain;
        let q0 = setup.initial.q.as_slice();
        let mut engine = ChainRapierPlant::with_config(&setup.arm.text, chain, 1e-3, &EngineConfig::default()).unwrap();
        let reps = 200;
        let t = std::time::Instant::now();
        for _ in 0..reps {
            mass_check::check(&mut engine, chain, q0).unwrap();
        }
        let us = t.elapsed().as_secs_f64() / reps as f64 * 1e6;
        let t = std::time::Instant::now();
        for _ in 0..20 {
            ChainRapierPlant::with_config(&setup.arm.text, chain, 1e-3, &EngineConfig::default()).unwrap();
        }
        let build_us = t.elapsed().as_secs_f64() / 20.0 * 1e6;
        println!("{file}: the check costs {us:.1} us per run (building the engine: {build_us:.0} us)");
        // Generous: it must stay a start-up cost, far below a run's steps (20 s = 20 000 steps).
        assert!(us < 5_000.0, "{file}: {us} us");
    }
}

/// A thin rod (`ixx = 0`, the others 1/12 kg m^2) is a rigid body, but rapier inverts the
/// principal inertia as a whole: before the fix the engine lost the link's whole rotational
/// inertia (M11 0.5833 for CRBA's 0.6667, found by the chain fuzz through this check). The
/// engine's M at random states now equals CRBA's to the engine's precision.
#[test]
fn a_zero_principal_moment_keeps_the_others() {
    let text = std::fs::read_to_string(common::urdf_path("two_link.urdf")).unwrap();
    let thin = text.replacen("ixx=\"0.0001\"", "ixx=\"0\"", 1);
    assert_ne!(thin, text);
    let dir = Scratch::new("mass-check");
    let path = dir.join("thin_rod.urdf");
    std::fs::write(&path, &thin).unwrap();
    let s = Scenario { urdf: path.clone(), ..Scenario::default() };
    let setup = Setup::from_scenario(&s).unwrap();
    let chain = &setup.arm.chain;
    let mut engine = ChainRapierPlant::with_config(&setup.arm.text, chain, s.dt, &setup.resolved.engine).unwrap();
    let model = Model::from_chain(chain);
    let mut data = Data::new(&model);
    for q in [[0.0, 0.0], [0.7, -1.2], [-2.0, 2.5]] {
        let found = mass_check::check(&mut engine, chain, &q).unwrap();
        let m11 = crba(&model, &mut data, &q)[(0, 0)];
        assert!(found.difference < 1e-5, "q {q:?}: {found:?}; CRBA M11 {m11}");
    }
    // CRBA's M11 at q2 = 0 by hand: 1/12 + 1 (0.5)^2 + 1/12 + 1 (1.5)^2 = 2.6667 (link 2 about
    // z: izz 1/12 + m d^2 with d = 1.5).
    let m11 = crba(&model, &mut data, &[0.0, 0.0])[(0, 0)];
    assert!((m11 - (1.0 / 12.0 + 0.25 + 1.0 / 12.0 + 2.25)).abs() < 1e-9, "{m11}");
    std::fs::remove_dir_all(&dir).ok();
}
