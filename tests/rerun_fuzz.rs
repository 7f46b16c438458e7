//! `armlab rerun` on damaged reports (issue 20, item 7): any run report or comparison report
//! given to `rerun`, however mutated, gives an error or a rerun, never a panic or an abort.
//!
//! Two real reports are made here (a 0.02 s ANNSMC run and a 0.02 s comparison of one seed) and damaged:
//! systematically, every node (to depth 3 in a comparison, and none of its second and later
//! runs) removed and replaced by values of other types and sizes (4 of 16 kinds a node for a
//! run report, 2 for a comparison, rotating over the nodes; a string also cut to half and to 3 characters); then at random, up to three such
//! changes anywhere, an array element repeated or dropped, the text truncated or a byte
//! changed. Each mutation goes through `armlab::rerun::rerun` in this process under
//! `catch_unwind`; an abort (say, an allocation of a size read from the file) ends the test
//! binary, which fails it too. A mutation that makes a run long (a duration of 1e5 s) is
//! stopped after 1 s by the interrupt flag, as Ctrl-C would stop it; that must not panic either.

use serde_json::Value;
use std::path::Path;
use std::process::Command;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

mod common;
use common::scratch::Scratch;
use common::CappedOutput;

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("rerun-fuzz-{name}"))
}

/// splitmix64: the test's own generator, independent of the crate's.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Every node of `v`, as JSON pointers; of an array, only its first `per_array` elements.
fn pointers(v: &Value, at: String, per_array: usize, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => m.iter().for_each(|(k, x)| pointers(x, format!("{at}/{}", k.replace('~', "~0").replace('/', "~1")), per_array, out)),
        Value::Array(a) => a.iter().take(per_array).enumerate().for_each(|(i, x)| pointers(x, format!("{at}/{i}"), per_array, out)),
        _ => {}
    }
}

/// How many kinds of [`odd_kind`] there are.
const ODD_KINDS: usize = 16;

/// Values of other types and sizes than the ones a report holds.
fn odd_value(rng: &mut Rng, old: &Value) -> Value {
    let (k, len) = (rng.below(ODD_KINDS), 1 + rng.below(40));
    odd_kind(k, old, len)
}

/// The `k`-th odd value ([`ODD_KINDS`] kinds); `len` sizes a string.
fn odd_kind(k: usize, old: &Value, len: usize) -> Value {
    let scaled = |f: f64| old.as_f64().map_or(Value::from(f), |x| serde_json::json!(x * f));
    match k {
        0 => Value::Null,
        1 => Value::Bool(true),
        2 => serde_json::json!(-1),
        3 => serde_json::json!(0),
        4 => serde_json::json!(1e308),
        5 => serde_json::json!(-1e308),
        6 => serde_json::json!(u64::MAX),
        7 => serde_json::json!(1e5),
        8 => Value::String(String::new()),
        9 => Value::String("x".repeat(len)),
        10 => serde_json::json!([]),
        11 => serde_json::json!({}),
        12 => scaled(-1.0),
        13 => scaled(1e3),
        14 => scaled(0.5),
        _ => serde_json::json!([1, 2, 3]),
    }
}

/// The systematic pass: every node to `depth` is removed, and replaced by `per_node` of
/// [`odd_kind`]'s values, rotating so that consecutive nodes take different kinds (each kind
/// reaches every `ODD_KINDS / per_node`-th node).
fn each_node(v: &Value, depth: usize, per_node: usize) -> Vec<(String, Value)> {
    let mut ps = Vec::new();
    // The runs of a comparison are alike: the first of each array stands for the rest.
    pointers(v, String::new(), 1, &mut ps);
    let ps: Vec<&String> = ps[1..].iter().filter(|p| p.matches('/').count() <= depth).collect();
    let mut out = Vec::new();
    for (i, p) in ps.iter().enumerate() {
        let (parent, last) = p.rsplit_once('/').unwrap();
        let mut w = v.clone();
        match w.pointer_mut(parent).unwrap() {
            Value::Object(m) => {
                m.remove(&last.replace("~1", "/").replace("~0", "~"));
            }
            Value::Array(a) => {
                a.remove(last.parse().unwrap());
            }
            _ => unreachable!(),
        }
        out.push((format!("{p} removed"), w));
        for r in 0..per_node {
            let k = (i + r * ODD_KINDS / per_node) % ODD_KINDS;
            let mut w = v.clone();
            let t = w.pointer_mut(p).unwrap();
            *t = odd_kind(k, t, 7);
            out.push((format!("{p} kind {k}"), w));
        }
        // A string cut short (a hash, a path, a name): the other kinds change its type.
        if let Some(text) = v.pointer(p).and_then(Value::as_str) {
            for keep in [text.len() / 2, 3.min(text.len())] {
                let mut w = v.clone();
                *w.pointer_mut(p).unwrap() = Value::String(text.chars().take(keep).collect());
                out.push((format!("{p} cut to {keep} characters"), w));
            }
        }
    }
    out
}

/// One structural mutation of `v`.
fn mutate(rng: &mut Rng, v: &Value) -> Value {
    let mut v = v.clone();
    let mut ps = Vec::new();
    pointers(&v, String::new(), usize::MAX, &mut ps);
    let p = ps[1 + rng.below(ps.len() - 1)].clone();
    let (parent, last) = p.rsplit_once('/').unwrap();
    let kind = rng.below(4);
    let Some(node) = v.pointer_mut(parent) else { return v };
    match (node, kind) {
        (Value::Object(m), 0) => {
            m.remove(&last.replace("~1", "/").replace("~0", "~"));
        }
        (Value::Array(a), 0) => {
            let i: usize = last.parse().unwrap();
            if rng.below(2) == 0 {
                a.remove(i);
            } else {
                let x = a[i].clone();
                a.insert(i, x);
            }
        }
        (node, _) => {
            let target = node.pointer_mut(&format!("/{last}")).unwrap();
            *target = odd_value(rng, target);
        }
    }
    v
}

/// What the rerun of one damaged report did.
#[derive(Default, Debug)]
struct Tally {
    reran: usize,
    refused: usize,
    interrupted: usize,
    panics: Vec<String>,
}

/// Reruns `text` (written to a file) in this process, the watchdog's clock started (nanoseconds
/// since `start`); records the outcome.
fn rerun_one(dir: &Path, text: &[u8], tally: &mut Tally, what: &str, clock: &AtomicU64, start: Instant) {
    let f = dir.join("report.json");
    std::fs::write(&f, text).unwrap();
    let out = dir.join("out");
    armlab::interrupt::clear();
    clock.store(start.elapsed().as_nanos() as u64 + 1, Ordering::SeqCst);
    let t0 = Instant::now();
    let r = std::panic::catch_unwind(|| armlab::rerun::rerun(&f, &out, &|_, _| {}));
    if t0.elapsed() > Duration::from_millis(300) {
        eprintln!("slow {what}: {:?} {}", t0.elapsed(), String::from_utf8_lossy(text).len());
    }
    clock.store(0, Ordering::SeqCst);
    let stopped = armlab::interrupt::requested();
    armlab::interrupt::clear();
    match r {
        Ok(Ok(_)) if stopped => tally.interrupted += 1,
        Ok(Ok(_)) => tally.reran += 1,
        Ok(Err(e)) => {
            let msg = e.to_string();
            assert!(!msg.trim().is_empty(), "{what}: an empty error message");
            if stopped { tally.interrupted += 1 } else { tally.refused += 1 }
        }
        Err(p) => {
            let msg = p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default();
            tally.panics.push(format!("{what}: {msg}"));
        }
    }
}

fn make_reports(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    let urdf = common::urdf_path("two_link.urdf");
    let run = dir.join("m.json");
    let o = Command::new(env!("CARGO_BIN_EXE_armlab"))
        .args(["run", "--controller", "annsmc", "--duration", "0.02", "--no-log", "--urdf"])
        .arg(&urdf)
        .arg("--metrics")
        .arg(&run)
        .output_capped();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cmp = dir.join("cmp");
    let o = Command::new(env!("CARGO_BIN_EXE_armlab"))
        .args(["compare", "--duration", "0.02", "--seeds", "1", "--no-logs", "--no-figures", "--urdf"])
        .arg(&urdf)
        .arg("--weights")
        .arg(dir.join("m.weights.json"))
        .arg("--out")
        .arg(&cmp)
        .output_capped();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (std::fs::read(&run).unwrap(), std::fs::read(cmp.join("report.json")).unwrap())
}

#[test]
fn damaged_reports_give_an_error_or_a_rerun_never_a_panic() {
    let dir = tmp("all");
    let (run, cmp) = make_reports(&dir);
    // The watchdog: a rerun running longer than 1 s is interrupted, as Ctrl-C would.
    let start = Instant::now();
    let clock = Arc::new(AtomicU64::new(0));
    let done = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let watchdog = {
        let (clock, done) = (clock.clone(), done.clone());
        std::thread::spawn(move || {
            while !done.load(Ordering::SeqCst) {
                let began = clock.load(Ordering::SeqCst);
                if began != 0 && start.elapsed().as_nanos() as u64 > began + 1_000_000_000 {
                    armlab::interrupt::request();
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        })
    };
    // The panic hook would print every caught panic; the tally names them instead.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut rng = Rng(20);
    let mut tallies = Vec::new();
    for (name, text, depth, per_node, cases) in [("run report", &run, 9, 4, 150), ("comparison report", &cmp, 3, 2, 80)] {
        let base: Value = serde_json::from_slice(text).unwrap();
        let mut tally = Tally::default();
        // The report itself reruns.
        rerun_one(&dir, text, &mut tally, name, &clock, start);
        assert_eq!(tally.reran, 1, "{name}: the undamaged report reruns");
        let t_pass = Instant::now();
        let systematic = each_node(&base, depth, per_node);
        for (what, v) in &systematic {
            rerun_one(&dir, &serde_json::to_vec_pretty(v).unwrap(), &mut tally, &format!("{name}: {what}"), &clock, start);
        }
        eprintln!("{name}: {} systematic cases (to depth {depth}, {per_node} odd values a node): {} reran, {} refused, in {:?}", systematic.len(), tally.reran, tally.refused, t_pass.elapsed());
        for case in 0..cases {
            let bytes = match rng.below(10) {
                0 => text[..rng.below(text.len())].to_vec(),
                1 => {
                    let mut b = text.clone();
                    let i = rng.below(b.len());
                    b[i] = rng.next() as u8;
                    b
                }
                _ => {
                    let mut v = mutate(&mut rng, &base);
                    for _ in 0..rng.below(3) {
                        v = mutate(&mut rng, &v);
                    }
                    serde_json::to_vec_pretty(&v).unwrap()
                }
            };
            rerun_one(&dir, &bytes, &mut tally, &format!("{name} case {case}"), &clock, start);
        }
        eprintln!("{name}: and {cases} random ones, in all: {} reran, {} refused, {} interrupted, {} panicked", tally.reran, tally.refused, tally.interrupted, tally.panics.len());
        tallies.push((name, tally));
    }
    std::panic::set_hook(hook);
    done.store(true, Ordering::SeqCst);
    watchdog.join().unwrap();
    for (name, t) in &tallies {
        assert!(t.panics.is_empty(), "{name}: {} panics, first: {:?}", t.panics.len(), &t.panics[..t.panics.len().min(5)]);
        // The fuzz reaches both outcomes: it is not all refused at the parser.
        assert!(t.reran > 10 && t.refused > 10, "{name}: {t:?}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
