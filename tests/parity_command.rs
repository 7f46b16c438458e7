//! `armlab parity` (issue 12: the engine's configuration chosen per arm by closed-loop parity):
//! the choice rule on hand-made numbers, the study's candidates being the runs it says they are
//! (the scenario it writes reruns the chosen one bit for bit), the paper family's knob, and the
//! command line's bad inputs.

mod common;
use common::scratch::Scratch;
#[allow(unused_imports)]
use common::CappedOutput;

use armlab::parity::{self, Candidate, Study};
use armlab::plant::PlantKind;
use armlab::run::LogOptions;
use armlab::scenario::{ControllerKind, Scenario};
use std::path::{Path, PathBuf};
use std::process::Command;

fn urdf(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf").join(name)
}

fn candidate(substeps: usize, ise: Vec<Vec<f64>>, failure: Option<&str>) -> Candidate {
    Candidate { substeps, scenario: Scenario::default(), ise, failure: failure.map(String::from), open_loop: None, us_per_step: 1.0 }
}

fn study(analytic: Vec<Vec<f64>>, candidates: Vec<Candidate>, tolerance: f64) -> Study {
    Study { scenario: Scenario::default(), dof: 2, preset: armlab::preset::Preset::Urdf, seeds: vec![1, 2], analytic_ise: analytic, analytic_us_per_step: 1.0, candidates, tolerance, causes: Default::default() }
}

#[test]
fn the_choice_is_the_fewest_substeps_within_the_tolerance_at_every_seed_and_joint() {
    // Two seeds, two joints; analytic ISE [1, 2] and [4, 8]. Deviations by hand:
    // 1 substep: seed 1 fine, seed 2 joint 2 at 8.4/8 = 1.05 -> 5%;
    // 2 substeps: worst 2.03/2 = 1.015 -> 1.5% (seed 1 joint 2), 0.99 -> 1% elsewhere;
    // 3 substeps: a run stopped early -> fails, whatever its other seed says;
    // 4 substeps: worst 1.001 -> 0.1%.
    let analytic = vec![vec![1.0, 2.0], vec![4.0, 8.0]];
    let candidates = vec![
        candidate(4, vec![vec![1.001, 2.0], vec![4.0, 8.0]], None),
        candidate(1, vec![vec![1.0, 2.0], vec![4.0, 8.4]], None),
        candidate(3, vec![vec![1.0, 2.0], vec![]], Some("seed 2: diverged")),
        candidate(2, vec![vec![0.99, 2.03], vec![4.0, 7.92]], None),
    ];
    let s = study(analytic.clone(), candidates.clone(), 0.02);
    let by_k = |k: usize| s.candidates.iter().find(|c| c.substeps == k).unwrap();
    assert!((by_k(1).worst(&analytic) - 0.05).abs() < 1e-12);
    assert!((by_k(2).worst(&analytic) - 0.015).abs() < 1e-12);
    assert_eq!(by_k(3).worst(&analytic), f64::INFINITY);
    assert!((by_k(4).worst(&analytic) - 0.001).abs() < 1e-12);
    // Per joint, the ratio farthest from 1 over the seeds: joint 1 0.99 (seed 1) over 1.0,
    // joint 2 1.015 (seed 1) over 0.99 (seed 2).
    let r = by_k(2).ratios(&analytic);
    assert!((r[0] - 0.99).abs() < 1e-12 && (r[1] - 1.015).abs() < 1e-12, "{r:?}");
    assert_eq!(s.chosen().map(|c| c.substeps), Some(2), "the fewest within 2%, not the first listed (4)");
    assert_eq!(study(analytic.clone(), candidates.clone(), 0.002).chosen().map(|c| c.substeps), Some(4));
    let none = study(analytic.clone(), candidates, 0.0005);
    assert!(none.chosen().is_none());
    assert_eq!(none.closest().map(|c| c.substeps), Some(4));
    // A NaN ratio (0/0: a joint with no error on either plant) and a seed missing from a
    // candidate are not parity, whatever the tolerance.
    let nan = candidate(1, vec![vec![f64::NAN, 2.0], vec![4.0, 8.0]], None);
    assert_eq!(nan.worst(&analytic), f64::INFINITY);
    let short = candidate(1, vec![vec![1.0, 2.0]], None);
    assert_eq!(short.worst(&analytic), f64::INFINITY);
    assert!(study(analytic, vec![nan, short], 1e9).chosen().is_none());
}

#[test]
fn each_substep_count_runs_once_in_order() {
    let s = Scenario { controller: ControllerKind::Smc, duration: 0.2, ..Scenario::default() };
    let st = parity::study(&s, &[1], &[4, 2, 4, 2], 0.02).unwrap();
    assert_eq!(st.candidates.iter().map(|c| c.substeps).collect::<Vec<_>>(), vec![2, 4]);
}

#[test]
fn the_written_scenario_reruns_the_chosen_candidate_bit_for_bit() {
    let s = Scenario { urdf: urdf("arms/three_link.urdf"), controller: ControllerKind::Smc, duration: 2.0, ..Scenario::default() };
    let st = parity::study(&s, &[1, 2], &[2, 1], 0.02).unwrap();
    assert_eq!(st.candidates.iter().map(|c| c.substeps).collect::<Vec<_>>(), vec![1, 2], "sorted");
    assert_eq!(st.analytic_ise.len(), 2);
    for c in &st.candidates {
        assert_eq!(c.ise.len(), 2, "one ISE vector per seed");
        assert_eq!(c.scenario.engine.as_ref().and_then(|e| e.solver_iterations), Some(c.substeps));
        assert!(c.open_loop.is_some_and(|o| o.max_error > 0.0 && o.compared > 0.0));
        let text = parity::scenario_toml(&st, c).unwrap();
        assert!(text.starts_with("# armlab parity: "), "{text}");
        let back = Scenario::from_toml_str(&text, "written").unwrap();
        assert_eq!(back, c.scenario, "the file is the candidate's scenario");
        // A plain run of the file at each seed gives the candidate's ISE, bit for bit, and the
        // same run on the analytic plant gives the study's reference.
        for (i, seed) in [1u64, 2].into_iter().enumerate() {
            let r = armlab::execute::run(&Scenario { seed, ..back.clone() }, &LogOptions::default()).unwrap();
            assert_eq!(r.metrics.ise, c.ise[i], "{} substeps, seed {seed}", c.substeps);
            let a = armlab::execute::run(&Scenario { seed, plant: PlantKind::Analytic, ..back.clone() }, &LogOptions::default()).unwrap();
            assert_eq!(a.metrics.ise, st.analytic_ise[i], "seed {seed}");
        }
    }
    // The two configurations are different engines (the study did not run one twice).
    assert_ne!(st.candidates[0].ise, st.candidates[1].ise);
}

#[test]
fn the_papers_preset_varies_its_engines_solver_iterations() {
    let s = Scenario { controller: ControllerKind::Smc, duration: 1.0, ..Scenario::default() };
    let st = parity::study(&s, &[1], &[6, 2], 0.02).unwrap();
    assert_eq!(st.preset, armlab::preset::Preset::Paper);
    assert_eq!(st.scenario_substeps(), 6);
    for c in &st.candidates {
        // One engine field for every arm: the paper's preset's engine (limits always), its
        // substeps varied, recorded with the preset.
        let e = c.scenario.engine_config();
        assert_eq!((e.solver_iterations, e.limits), (c.substeps, armlab::plant::engine::LimitMode::Always));
        assert_eq!(c.scenario.preset, armlab::preset::Preset::Paper);
        assert!(c.open_loop.is_some());
    }
    // At 6 substeps it is the default run of the paper's arm, bit for bit.
    let plain = armlab::execute::run(&s, &LogOptions::default()).unwrap();
    assert_eq!(st.candidates.iter().find(|c| c.substeps == 6).unwrap().ise[0], plain.metrics.ise);
}

fn armlab(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_armlab")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output_capped();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(!text.contains("panicked"), "{args:?}: {text}");
    (out.status.success(), text)
}

#[test]
fn the_command_refuses_bad_inputs_by_name() {
    let dir = Scratch::new("parity-cli");
    let existing = dir.join("exists.toml");
    std::fs::write(&existing, "keep").unwrap();
    let existing = existing.to_str().unwrap();
    for (args, named) in [
        (vec!["--tolerance", "0"], "tolerance"),
        (vec!["--tolerance", "NaN"], "tolerance"),
        (vec!["--substeps", "0"], "substeps"),
        (vec!["--substeps", "1,65"], "substeps"),
        (vec!["--seeds", "0"], "seeds"),
        (vec!["--controller", "annsmc"], "annsmc"),
        (vec!["--write", existing], existing),
        (vec!["--urdf", "no/such.urdf"], "no/such.urdf"),
    ] {
        let mut all = vec!["parity", "--duration", "0.5"];
        all.extend(args.iter().copied());
        let (ok, text) = armlab(&all);
        assert!(!ok, "{all:?} succeeded: {text}");
        assert!(text.contains(named), "{all:?}: the message does not name {named}: {text}");
    }
    assert_eq!(std::fs::read_to_string(existing).unwrap(), "keep", "an existing file is not overwritten without --force");
}

#[test]
fn the_command_writes_the_chosen_candidate_at_every_seed() {
    // ur5 over 2 s at three seeds: 1 substep misses 2% and 6 keeps it, so the chosen count is
    // one of the middle candidates (not the first, not the last, not the default 2): a command
    // that wrote the first or the last candidate, or ran fewer seeds, would write another file.
    let dir = Scratch::new("parity-ur5");
    let out = dir.join("ur5.toml");
    let (ok, text) = armlab(&["parity", "--urdf", "urdf/arms/ur5.urdf", "--duration", "2", "--seeds", "3", "--substeps", "6,1,3", "--write", out.to_str().unwrap(), "--force"]);
    assert!(ok, "{text}");
    assert!(text.contains("seeds [1, 2, 3]"), "{text}");
    let written = Scenario::from_toml_file(&out).unwrap();
    let k = written.engine_config().solver_iterations;
    assert!(text.contains(&format!("chosen: {k} substep(s)")), "{text}");
    assert_eq!(k, 3, "precondition: the choice is the middle candidate ({text})");
    // The library's study at the same seeds writes the same engine.
    let s = Scenario { urdf: urdf("arms/ur5.urdf"), controller: ControllerKind::Smc, duration: 2.0, ..Scenario::default() };
    let st = parity::study(&s, &[1, 2, 3], &[1, 3, 6], 0.02).unwrap();
    assert_eq!(written.engine, st.chosen().unwrap().scenario.engine);
}

#[test]
fn the_command_writes_the_chosen_scenario_or_nothing() {
    let dir = Scratch::new("parity-write");
    let out = dir.join("chosen.toml");
    let _ = std::fs::remove_file(&out);
    let base = ["parity", "--urdf", "urdf/arms/three_link.urdf", "--duration", "1", "--seeds", "1", "--substeps", "2,1"];
    let (ok, text) = armlab(&[&base[..], &["--write", out.to_str().unwrap()]].concat());
    assert!(ok, "{text}");
    let chosen = text.lines().find(|l| l.contains("chosen:")).unwrap_or_else(|| panic!("{text}"));
    let s = Scenario::from_toml_file(&out).unwrap();
    let k = s.engine_config().solver_iterations;
    assert!(chosen.contains(&format!("chosen: {k} substep(s)")), "{chosen} / file has {k}");
    // No candidate within a tolerance nothing meets: exit 1, and nothing written.
    let none = dir.join("none.toml");
    let (ok, text) = armlab(&[&base[..], &["--tolerance", "1e-12", "--write", none.to_str().unwrap()]].concat());
    assert!(!ok && text.contains("no candidate keeps parity"), "{text}");
    assert!(!none.exists());
    // Over 20 s three_link's gap shrinks with the substeps since the analytic plant's friction
    // is exact Coulomb (issue 32: 0.57% at 1, 0.30% at 2 at seed 1, measured; with the tanh
    // friction it stayed at 1.72% and 1.86%, "does not shrink"): at 1% one substep keeps it.
    let (ok, text) = armlab(&["parity", "--urdf", "urdf/arms/three_link.urdf", "--seeds", "1", "--substeps", "1,2", "--tolerance", "0.01"]);
    assert!(ok && text.contains("chosen: 1 substep(s), worst 0.57%") && !text.contains("does not shrink"), "{text}");
    // At dt = 10 ms the Panda's gap is the engine's integration: 108% at 1 substep, 42% at 2
    // (measured), so the message asks for more substeps.
    let (ok, text) = armlab(&["parity", "--urdf", "urdf/arms/panda.urdf", "--dt", "0.01", "--duration", "5", "--seeds", "1", "--substeps", "1,2"]);
    assert!(!ok && text.contains("the gap shrinks with the substeps") && text.contains("--substeps 4,8"), "{text}");
}
