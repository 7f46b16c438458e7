//! Property tests over the two text loaders a user feeds (the URDF and the scenario): over a
//! few thousand mutated inputs each, the loaders return a value or a named error and never
//! panic. The URDF goes through the one loader every run uses (the chain); every description
//! it accepts builds the engine as the paper's preset does (`EngineConfig::default()`), or is
//! refused by it with a named error, and steps with a finite state; drives every joint (no
//! effort of 0 reaches the run); and runs five steps of SMC through a run's setup to a report,
//! or a named error. (`fuzz/` has a cargo-fuzz target for longer campaigns.)

mod common;
use common::scratch::Scratch;
use armlab::chain::{Chain, ChainError};
use armlab::plant::engine::EngineConfig;
use armlab::plant::ChainRapierPlant;
use armlab::scenario::Scenario;
use armlab::Error;
use proptest::prelude::*;

/// The paper's arm, two variants, and a three-joint arm with limits (outside the family: the
/// chain takes any serial arm).
fn shipped() -> Vec<String> {
    ["two_link.urdf", "two_link_payload.urdf", "two_link_long2.urdf", "arms/three_link.urdf"]
        .iter()
        .map(|f| std::fs::read_to_string(common::urdf_path(f)).unwrap())
        .collect()
}

#[derive(Debug, Clone)]
enum Mutation {
    /// The i-th quoted attribute value that starts like a number, replaced whole.
    Number(usize, &'static str),
    /// The i-th number inside a quoted attribute value (one entry of an `xyz` or `rpy` too).
    Token(usize, &'static str),
    DeleteLine(usize),
    DuplicateLine(usize),
    Truncate(usize),
    Byte(usize, u8),
}

/// Values written over a number: invalid ones (refused by name) and valid but unusual ones
/// (accepted: they reach the engine and the run).
const NUMBERS: [&str; 18] = ["NaN", "inf", "-inf", "-1", "0", "1e308", "-1e-300", "abc", "", "1 2", "0.5 0.5", "1e-12", "2", "0.01", "1e3", "-0.5", "3.14", "1e-6"];

fn mutation() -> impl Strategy<Value = Mutation> {
    // Weighted toward the mutations that keep the XML well formed (a number), so that most
    // cases get past the parser to the chain's checks, the engine and the run; a line deleted
    // or duplicated, a truncation or a stray byte is mostly a parse error.
    prop_oneof![
        10 => (any::<usize>(), prop::sample::select(NUMBERS.to_vec())).prop_map(|(i, v)| Mutation::Token(i, v)),
        2 => (any::<usize>(), prop::sample::select(NUMBERS.to_vec())).prop_map(|(i, v)| Mutation::Number(i, v)),
        1 => any::<usize>().prop_map(Mutation::DeleteLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        1 => any::<usize>().prop_map(Mutation::Truncate),
        1 => (any::<usize>(), 32u8..127).prop_map(|(i, b)| Mutation::Byte(i, b)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    if text.is_empty() {
        return String::new();
    }
    match m {
        Mutation::Number(i, v) => {
            // Replace the i-th quoted attribute value that starts with a digit or '-'.
            let spans: Vec<(usize, usize)> = text
                .match_indices('"')
                .collect::<Vec<_>>()
                .chunks(2)
                .filter(|c| c.len() == 2)
                .map(|c| (c[0].0 + 1, c[1].0))
                .filter(|(a, b)| b > a && text[*a..*b].starts_with(|ch: char| ch.is_ascii_digit() || ch == '-'))
                .collect();
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[i % spans.len()];
            format!("{}{v}{}", &text[..a], &text[b..])
        }
        Mutation::Token(i, v) => {
            // Every whitespace-separated token inside a quoted value that starts like a number.
            let mut spans = Vec::new();
            for c in text.match_indices('"').collect::<Vec<_>>().chunks(2).filter(|c| c.len() == 2) {
                let (a, b) = (c[0].0 + 1, c[1].0);
                let mut start = None;
                for (k, ch) in text[a..b].char_indices().chain(std::iter::once((b - a, ' '))) {
                    match (ch.is_whitespace(), start) {
                        (false, None) => start = Some(k),
                        (true, Some(s0)) => {
                            if text[a + s0..a + k].starts_with(|ch: char| ch.is_ascii_digit() || ch == '-') {
                                spans.push((a + s0, a + k));
                            }
                            start = None;
                        }
                        _ => {}
                    }
                }
            }
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[i % spans.len()];
            format!("{}{v}{}", &text[..a], &text[b..])
        }
        Mutation::DeleteLine(i) | Mutation::DuplicateLine(i) => {
            let mut lines: Vec<&str> = text.lines().collect();
            if lines.is_empty() {
                return text.to_string();
            }
            let k = i % lines.len();
            if matches!(m, Mutation::DeleteLine(_)) {
                lines.remove(k);
            } else {
                lines.insert(k, lines[k]);
            }
            lines.join("\n")
        }
        Mutation::Truncate(i) => {
            let k = i % text.len();
            text.char_indices().map(|(p, _)| p).take_while(|p| *p <= k).last().map_or(String::new(), |p| text[..p].to_string())
        }
        Mutation::Byte(i, b) => {
            let mut bytes = text.as_bytes().to_vec();
            let k = i % bytes.len();
            bytes[k] = *b;
            String::from_utf8(bytes).unwrap_or_else(|_| text.to_string())
        }
    }
}

/// What one mutated URDF came to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Outcome {
    /// The chain refused it with a named error.
    Refused,
    /// The chain accepted it and the engine refused it with a named error.
    EngineRefused,
    /// Accepted and stepped by the engine; the run's setup refused it with a named error.
    SetupRefused,
    /// Accepted, stepped by the engine, and run (SMC, 5 steps) to a report.
    Ran,
    /// Accepted, and refused by the run's start-of-run check (`plant::mass_check`): the
    /// engine's mass matrix is not the model's, named with the worst joint (issue 22). Rare,
    /// on degenerate mutations (a joint axis along a thin rod); bounded below.
    MassCheckRefused,
}

/// One mutated URDF through everything a run does with it: the chain loader; for a chain it
/// accepts, the engine as the paper's preset builds it (5 steps under +-1 N m, a finite state,
/// or a named engine error), every joint driven (an effort of 0 or none is no limit, never a
/// zero torque, and the run warns of it), and the run itself (the arm loaded from a file as a run
/// loads it, its setup, 5 steps of SMC on the scenario's engine) to a report or a named error.
/// `Err` is a failure of the property, with the text.
fn urdf_case(i: usize, text: &str, dir: &std::path::Path) -> Result<Outcome, String> {
    let fail = |what: String| Err(format!("case {i}: {what}\n--- URDF ---\n{text}"));
    let chain = match Chain::from_urdf_str(text, "fuzz.urdf", None, &[]) {
        Ok(chain) => chain,
        Err(e) => {
            let named = matches!(e, ChainError::Parse { .. } | ChainError::Invalid { .. } | ChainError::Roots { .. } | ChainError::Loop { .. } | ChainError::MultipleParents { .. } | ChainError::AmbiguousTip { .. } | ChainError::NoActuatedJoints { .. } | ChainError::MovingLinkWithoutInertia { .. });
            if !named || !e.to_string().starts_with("fuzz.urdf: ") {
                return fail(format!("the chain's error is not named or does not name the file: {e:?}"));
            }
            return Ok(Outcome::Refused);
        }
    };
    let n = chain.dof();
    match ChainRapierPlant::with_config(text, &chain, 1e-3, &EngineConfig::default()) {
        Ok(mut p) => {
            let tau: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
            for _ in 0..5 {
                p.step(&tau);
            }
            let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
            p.state(&mut q, &mut qd);
            if !q.iter().chain(&qd).all(|x| x.is_finite()) {
                return fail(format!("engine state not finite after 5 steps: q {q:?} qd {qd:?}"));
            }
        }
        Err(e) => {
            if !matches!(e, Error::Engine { .. }) || !e.to_string().starts_with("fuzz.urdf") {
                return fail(format!("the engine's error is not named or does not name the file: {e:?}"));
            }
            return Ok(Outcome::EngineRefused);
        }
    }
    // As a run reads it: from a file, with the URDF parser's robot beside the chain.
    let path = dir.join(format!("case{i}.urdf"));
    std::fs::write(&path, text).unwrap();
    let arm = match armlab::arm::Arm::load(&path, None, &[]) {
        Ok(arm) => arm,
        Err(e) => return fail(format!("the chain accepted it, loading it for a run did not: {e}")),
    };
    let effort = arm.effort();
    for (j, joint) in arm.chain.joints.iter().enumerate() {
        if effort[j].is_nan() || effort[j] <= 0.0 {
            return fail(format!("joint '{}' is never driven: the run clips its torque at {} (chain effort {})", joint.name, effort[j], joint.effort));
        }
        if joint.effort == 0.0 && !arm.run_notices().iter().any(|w| w.contains(&format!("'{}'", joint.name))) {
            return fail(format!("joint '{}' has no effort limit and the run does not say so: {:?}", joint.name, arm.run_notices()));
        }
    }
    let s = Scenario { urdf: path.clone(), duration: 0.005, ..Scenario::default() };
    let outcome = match armlab::run::Setup::new(&s, arm) {
        Err(e) if e.to_string().is_empty() => return fail(format!("an empty error: {e:?}")),
        Err(_) => Outcome::SetupRefused,
        Ok(setup) => {
            match armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &armlab::run::LogOptions { record_tape: false, ..Default::default() }) {
                Ok(out) if out.report.ok() && out.report.steps == 5 => Outcome::Ran,
                Ok(out) if out.report.failure.as_deref().is_some_and(|f| !f.is_empty()) => Outcome::Ran,
                Ok(out) => return fail(format!("a report neither complete nor failed by name: status {}, {} steps", out.report.status, out.report.steps)),
                Err(e) if e.to_string().contains("the engine is not the URDF's arm") && e.to_string().contains("on joint '") => Outcome::MassCheckRefused,
                Err(e) => return fail(format!("the run's error on an arm its setup accepted: {e}")),
            }
        }
    };
    std::fs::remove_file(&path).ok();
    Ok(outcome)
}

#[test]
fn urdf_loader_engine_and_run_never_panic() {
    // 3000 mutated URDFs (fixed seed), each through `urdf_case`, panics caught and reported with
    // the text; on both cores. The mutations must reach every stage: hundreds are refused by
    // the chain, and about a third reach the engine and the run (measured 914 of 3000 run).
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    use rayon::prelude::*;
    let texts = shipped();
    let strategy = (0usize..texts.len(), prop::collection::vec(mutation(), 1..3));
    let mut runner = TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &[20; 32]));
    let cases: Vec<String> = (0..3000)
        .map(|_| {
            let (which, muts) = strategy.new_tree(&mut runner).unwrap().current();
            muts.iter().fold(texts[which].clone(), |t, m| apply(&t, m))
        })
        .collect();
    let dir = Scratch::new("fuzz");
    let outcomes: Vec<Result<Outcome, String>> = cases
        .par_iter()
        .enumerate()
        .map(|(i, text)| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| urdf_case(i, text, &dir))).unwrap_or_else(|p| {
                let why = p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default();
                Err(format!("case {i}: panicked: {why}\n--- URDF ---\n{text}"))
            })
        })
        .collect();
    std::fs::remove_dir_all(&dir).ok();
    let failures: Vec<&String> = outcomes.iter().filter_map(|o| o.as_ref().err()).collect();
    assert!(failures.is_empty(), "{} of 3000 cases failed; the first:\n{}", failures.len(), failures[0]);
    let mut counts = std::collections::BTreeMap::new();
    for o in outcomes.iter().flatten() {
        *counts.entry(*o).or_insert(0usize) += 1;
    }
    println!("3000 mutated URDFs: {counts:?}");
    let count = |o: Outcome| counts.get(&o).copied().unwrap_or(0);
    assert!(count(Outcome::Refused) >= 300, "{counts:?}");
    assert!(count(Outcome::Ran) >= 750, "too few mutated URDFs reach the run: {counts:?}");
    // The start-of-run check refuses only degenerate mutations: at most 1 in 300 of the runs.
    assert!(count(Outcome::MassCheckRefused) * 300 <= count(Outcome::Ran), "the mass check refuses too many: {counts:?}");
}

/// Equal JSON values, numbers compared as f64 (TOML `3` and `3.0` are the same duration).
fn same(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    match (a, b) {
        (serde_json::Value::Number(x), serde_json::Value::Number(y)) => x.as_f64() == y.as_f64(),
        (serde_json::Value::Array(x), serde_json::Value::Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same(p, q)),
        _ => a == b,
    }
}

const KEYS: [&str; 16] = [
    "dt", "duration", "seed", "disturbance", "settle_band", "max_velocity", "engine.solver_iterations", "log_every", "controller", "plant",
    "gains.beta", "gains.delta", "gains.k", "initial.q", "training.episodes", "bogus",
];
const VALUES: [&str; 14] = ["-1.0", "0.0", "0.001", "1e9", "20.0", "\"smc\"", "\"pid\"", "[1.0]", "[1.0, 2.0]", "true", "nan", "inf", "3", "-7"];

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(20261214), ..ProptestConfig::default() })]

    #[test]
    fn scenario_loader_never_panics(pairs in prop::collection::vec((prop::sample::select(KEYS.to_vec()), prop::sample::select(VALUES.to_vec())), 0..5)) {
        let mut top = String::new();
        let mut tables: std::collections::BTreeMap<&str, String> = Default::default();
        for (k, v) in &pairs {
            match k.split_once('.') {
                Some((t, f)) => tables.entry(t).or_default().push_str(&format!("{f} = {v}\n")),
                None => top.push_str(&format!("{k} = {v}\n")),
            }
        }
        for (t, body) in &tables {
            top.push_str(&format!("[{t}]\n{body}"));
        }
        match Scenario::from_toml_str(&top, "fuzz.toml") {
            Ok(s) => {
                // What the loader could get wrong: a value it accepted must be the one written,
                // and every key not written must keep its default.
                let got = serde_json::to_value(&s).unwrap();
                let default = serde_json::to_value(Scenario::default()).unwrap();
                for key in KEYS.iter().filter(|k| **k != "bogus") {
                    let at = |v: &serde_json::Value| key.split('.').fold(v.clone(), |v, p| v[p].clone());
                    let want = match pairs.iter().find(|(k, _)| k == key) {
                        Some((_, v)) => {
                            let t: toml::Table = toml::from_str(&format!("x = {v}")).unwrap();
                            serde_json::to_value(&t["x"]).unwrap()
                        }
                        None => at(&default),
                    };
                    prop_assert!(same(&at(&got), &want), "{key}: loaded {} from {top:?}, expected {want}", at(&got));
                }
                prop_assert!(!pairs.iter().any(|(k, _)| *k == "bogus"), "an unknown key was accepted: {top:?}");
                prop_assert!((s.steps() as f64 * s.dt - s.duration).abs() <= 1e-6 * s.duration);
            }
            Err(e) => prop_assert!(matches!(e, Error::ScenarioParse { .. } | Error::InvalidParameter { .. }), "unexpected kind {e:?}"),
        }
    }
}
