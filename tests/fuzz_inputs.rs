//! Property tests over the two text loaders a user feeds (the URDF and the scenario): over a
//! few thousand mutated inputs each, the loaders return a value or a named error and never
//! panic. The URDF goes through the one loader every run uses (the chain); every description
//! it accepts builds the engine as the paper's preset does (`EngineConfig::default()`), or is
//! refused by it with a named error, and steps with a finite state. (`fuzz/` has a cargo-fuzz
//! target for longer campaigns.)

mod common;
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
    Number(usize, &'static str),
    DeleteLine(usize),
    DuplicateLine(usize),
    Truncate(usize),
    Byte(usize, u8),
}

const NUMBERS: [&str; 12] = ["NaN", "inf", "-inf", "-1", "0", "1e308", "-1e-300", "abc", "", "1 2", "0.5 0.5", "1e-12"];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), prop::sample::select(NUMBERS.to_vec())).prop_map(|(i, v)| Mutation::Number(i, v)),
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), 32u8..127).prop_map(|(i, b)| Mutation::Byte(i, b)),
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

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(20261214), ..ProptestConfig::default() })]

    #[test]
    fn urdf_loader_never_panics(which in 0usize..4, muts in prop::collection::vec(mutation(), 1..4)) {
        let mut text = shipped()[which].clone();
        for m in &muts {
            text = apply(&text, m);
        }
        match Chain::from_urdf_str(&text, "fuzz.urdf", None, &[]) {
            Ok(chain) => {
                // Accepted: the engine builds (or says why not) and steps to a finite state.
                match ChainRapierPlant::with_config(&text, &chain, 1e-3, &EngineConfig::default()) {
                    Ok(mut p) => {
                        let n = chain.dof();
                        let tau: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
                        for _ in 0..5 {
                            p.step(&tau);
                        }
                        let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
                        p.state(&mut q, &mut qd);
                        prop_assert!(q.iter().chain(&qd).all(|x| x.is_finite()), "engine state not finite after 5 steps: q {q:?} qd {qd:?} for {text}");
                    }
                    Err(e) => {
                        prop_assert!(matches!(e, Error::Engine { .. }), "unexpected kind {e:?}");
                        prop_assert!(e.to_string().starts_with("fuzz.urdf"), "error does not name the file: {e}");
                    }
                }
            }
            Err(e) => {
                let named = matches!(e, ChainError::Parse { .. } | ChainError::Invalid { .. } | ChainError::Roots { .. } | ChainError::Loop { .. } | ChainError::MultipleParents { .. } | ChainError::AmbiguousTip { .. } | ChainError::NoActuatedJoints { .. } | ChainError::MovingLinkWithoutInertia { .. });
                prop_assert!(named, "unexpected kind {e:?}");
                prop_assert!(e.to_string().starts_with("fuzz.urdf: "), "error does not name the file: {e}");
            }
        }
    }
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
