//! Every flag honoured or refused (issue 31, item 3): for each subcommand and each flag its
//! parser accepts (read off `armlab <command> --help`, so a new flag without a row here fails
//! the test), either changing the flag's value changes what the command produces, or the
//! command refuses the flag with an error that names it. A flag set to its default changes
//! nothing. Found before this test: `compare --seed 7 --controller pid` ran seed 1 and every
//! controller, `sweep --controller smc` ran the paper's four, `parity --plant` was ignored.
//!
//! What a command produces (its fingerprint): the exit status, stdout, and every file it wrote
//! (name and bytes), each case in a fresh folder holding a copy of `urdf/`. Wall-clock times
//! are taken out (JSON keys with "wall", stdout's "wall: ... s" and "in ... s"), and so are the
//! timings of `bench` and `parity`, which are measurements of this machine: for `bench` the
//! output compared is its header (what it measures, with the experiment's identity), for
//! `parity` everything but the us/step column. Each case runs the real binary.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What a case expects of one flag.
enum Case {
    /// `base + a` and `base + b` produce different outputs.
    Honoured { base: &'static [&'static str], a: &'static [&'static str], b: &'static [&'static str] },
    /// `args` exits non-zero with an error naming the flag.
    Refused { args: &'static [&'static str] },
    /// A flag that by design changes no computed number (how many workers run the same runs):
    /// `base + a` and `base + b` both succeed and compute the same output.
    Invariant { base: &'static [&'static str], a: &'static [&'static str], b: &'static [&'static str] },
}

/// Files written into a case's folder before it runs: (name, text).
const FILES: [(&str, &str); 10] = [
    ("s.toml", "seed = 2\nsettle_band = 0.05\n[gains]\ndelta = 0.2\n"),
    ("m.toml", "settle_band = 0.05\n[gains]\ndelta = 0.2\n"),
    // A file that records the defaults of `controller` and `seed` (as armlab's own files do):
    // asks for nothing a comparison ignores, so it is accepted.
    ("d.toml", "controller = \"smc\"\nseed = 1\nsettle_band = 0.05\n"),
    // Two files that differ in their controller only: parity's law is the file's.
    ("smc.toml", "controller = \"smc\"\n"),
    ("pid.toml", "controller = \"pid\"\n"),
    // Outputs already there, of no study: refused without --force.
    ("busy/runs.csv", "not a results file\n"),
    ("busy/report.md", "an old report\n"),
    ("arms.toml", "[[arm]]\nurdf = \"urdf/two_link_heavy2.urdf\"\nname = \"heavy\"\n"),
    ("a.urdf", ""), // replaced by the three-link arm's copy (see `prepare`)
    ("w.json", ""), // replaced by trained weights when a case names it (see `prepare`)
];

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_armlab")
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh folder for one case: `urdf/` copied, the small files of [`FILES`].
fn prepare(name: &str) -> Scratch {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let d = Scratch::new(&format!("flags-{name}-{k}"));
    copy_dir(&repo().join("urdf"), &d.join("urdf"));
    for (f, text) in FILES {
        if !text.is_empty() {
            std::fs::create_dir_all(d.join(f).parent().unwrap()).unwrap();
            std::fs::write(d.join(f), text).unwrap();
        }
    }
    std::fs::copy(repo().join("urdf/arms/three_link.urdf"), d.join("a.urdf")).unwrap();
    // The mesh arm's URDF outside its package: its meshes are found only with --package-path.
    std::fs::copy(repo().join("urdf/arms/mesh_arm/urdf/mesh_arm.urdf"), d.join("mesh_arm.urdf")).unwrap();
    d
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

/// Every file under `dir` (relative path -> bytes), but the inputs [`prepare`] put there.
fn files(dir: &Path, root: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        let rel = p.strip_prefix(root).unwrap().to_string_lossy().to_string();
        if rel == "urdf" || rel == "mesh_arm.urdf" || rel == "a.urdf" || rel == "w.json" || FILES.iter().any(|(f, text)| *f == rel && std::fs::read(&p).is_ok_and(|b| b == text.as_bytes())) {
            continue;
        }
        if p.is_dir() {
            files(&p, root, out);
        } else {
            out.insert(rel, std::fs::read(&p).unwrap());
        }
    }
}

/// A JSON value without its wall-clock keys.
fn without_wall(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, _| !k.contains("wall"));
            m.values_mut().for_each(without_wall);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(without_wall),
        _ => {}
    }
}

/// The words of a line that are not this machine's timings.
fn untimed(command: &str, stdout: &str) -> String {
    let mut out = String::new();
    let mut timings = false;
    for line in stdout.lines() {
        if command == "bench" && line.trim_start().starts_with("figure") {
            timings = true; // the header ends here; the rest are timings, but the timed loop's measures
        }
        if timings && !line.trim_start().starts_with("the timed loop") {
            continue;
        }
        let mut l = line.to_string();
        for key in ["wall: ", " in "] {
            if let Some(i) = l.find(key) {
                let rest = &l[i + key.len()..];
                let end = rest.find(" s").map_or(rest.len(), |j| j + 2);
                if rest[..end.saturating_sub(2)].trim().parse::<f64>().is_ok() {
                    l = format!("{}{key}<time>{}", &l[..i], &rest[end..]);
                }
            }
        }
        if command == "parity" {
            if let Some(i) = l.find(" us/step") {
                // "analytic RK4 plant: 2.31 us/step": the number before the unit is a timing
                // (the table's header names the unit with no number before it).
                let j = l[..i].rfind(' ').map_or(0, |j| j + 1);
                if l[j..i].parse::<f64>().is_ok() {
                    l = format!("{}<time>{}", &l[..j], &l[i..]);
                }
            } else if l.trim_start().chars().next().is_some_and(|c| c.is_ascii_digit()) {
                // A candidate's row ends in its us/step.
                if let Some(i) = l.trim_end().rfind(' ') {
                    l.truncate(i);
                }
            }
        }
        out += &l;
        out.push('\n');
    }
    out
}

/// The keys of a JSON output that echo the input (the resolved scenario, the identity, the
/// command line, content hashes of files that record the scenario), left out of [`numbers`].
const ECHO_KEYS: &[&str] = &[
    "scenario", "identity", "command", "study", "configuration", "key", "scenario_json", "preset_why",
    // A run report's copies of its scenario's values (src/run.rs, RunReport).
    "seed", "duration_s", "dt_s", "steps", "plant", "urdf", "controller", "chain", "armlab_version",
];

/// A JSON value without the keys that echo the input ([`ECHO_KEYS`], and every `*sha256*`).
fn without_echo(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, _| !ECHO_KEYS.contains(&k.as_str()) && !k.contains("sha256"));
            m.values_mut().for_each(without_echo);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(without_echo),
        _ => {}
    }
}

/// Text without the lines that echo the input: the command's own first line (`armlab
/// COMMAND: ...`), the header's block (from its `chain:` line through `experiment identity`),
/// a report's `Command:` line and lines naming a file's SHA-256.
fn text_numbers(text: &str) -> String {
    let mut out = String::new();
    let mut in_header = false;
    for l in text.lines() {
        let t = l.trim_start();
        if t.starts_with("chain: root") {
            in_header = true;
        }
        let echo = in_header || t.starts_with("armlab ") && t.contains(": ") || t.starts_with("Command:") || t.contains("sha256");
        if t.starts_with("experiment identity") {
            in_header = false;
        }
        if !echo {
            out += l;
            out.push('\n');
        }
    }
    out
}

/// What an MCAP log computed: every topic's message count, and the bytes of the topics that
/// carry the run's numbers (the joint states, the controller's state, the network, the
/// running measures) and of the meshes; not the description, the scene or the events, which
/// echo the input.
fn mcap_numbers(path: &Path, bytes: &[u8]) -> String {
    let Ok(messages) = armlab::log::read::read_validated(path) else { return format!("{} bytes, fnv {:016x}", bytes.len(), fnv(bytes)) };
    let mut topics: BTreeMap<String, (usize, u64)> = BTreeMap::new();
    for m in &messages {
        let e = topics.entry(m.channel.topic.clone()).or_insert((0, 0xcbf2_9ce4_8422_2325));
        e.0 += 1;
        if ["/joint_states", "/controller/state", "/nn/state", "/metrics", "/robot_meshes"].contains(&m.channel.topic.as_str()) {
            e.1 = m.data.iter().fold(e.1 ^ e.0 as u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3));
        }
    }
    topics.iter().map(|(t, (n, h))| format!("{t} x{n} {h:016x}")).collect::<Vec<_>>().join(", ")
}

/// What `args` produced in a fresh folder: status, stdout (untimed), files (JSON unwalled).
struct Outcome {
    /// What was computed: the status, stdout and the files, without what echoes the input
    /// (`text_numbers`, `without_echo`, `mcap_numbers`). A flag is honoured when it changes this,
    /// not when it only changes a header or a recorded scenario.
    numbers: String,
    fingerprint: String,
    /// The exit status and the files but Markdown (which records the command line).
    files: String,
    ok: bool,
    stderr: String,
}

fn go(command: &str, args: &[&str], cache: &Path) -> Outcome {
    let dir = prepare(command);
    if args.contains(&"w.json") {
        // A trained network for the cases that load one.
        let st = Command::new(exe()).args(["train", "--duration", "0.2", "--episodes", "1", "--out", "w.json", "--force"]).current_dir(&dir).env("ARMLAB_CACHE_DIR", cache).output().unwrap();
        assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    }
    for pre in prep(command) {
        let st = Command::new(exe()).args(&pre).current_dir(&dir).env("ARMLAB_CACHE_DIR", cache).stdin(Stdio::null()).output().unwrap();
        assert!(st.status.success(), "{pre:?}: {}", String::from_utf8_lossy(&st.stderr));
    }
    let mut child = Command::new(exe())
        .args(args)
        .current_dir(&dir)
        .env("ARMLAB_CACHE_DIR", cache)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A live run without --live-exit serves until Ctrl-C: it is ended here after its run.
    let limit = if args.contains(&"--live") && !args.contains(&"--live-exit") { Duration::from_secs(8) } else { Duration::from_secs(300) };
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed() > limit {
            child.kill().ok();
            child.wait().ok();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = child.wait_with_output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout).to_string(), String::from_utf8_lossy(&out.stderr).to_string());
    let mut written = BTreeMap::new();
    files(&dir, &dir, &mut written);
    let mut fingerprint = format!("status {:?}\n{}", status.map(|s| s.code()), untimed(command, &stdout));
    let mut numbers = format!("status {:?}\n{}", status.map(|s| s.code()), text_numbers(&untimed(command, &stdout)));
    let mut files_only = format!("status {:?}\n", status.map(|s| s.code()));
    for (name, bytes) in &written {
        let computed = match serde_json::from_slice::<serde_json::Value>(bytes) {
            Ok(mut v) => {
                without_wall(&mut v);
                without_echo(&mut v);
                v.to_string()
            }
            Err(_) if name.ends_with(".mcap") => mcap_numbers(&dir.join(name), bytes),
            Err(_) => match std::str::from_utf8(bytes) {
                Ok(text) => text_numbers(text),
                Err(_) => format!("{} bytes, fnv {:016x}", bytes.len(), fnv(bytes)),
            },
        };
        numbers += &format!("file {name}: {computed}\n");
        let text = match serde_json::from_slice::<serde_json::Value>(bytes) {
            Ok(mut v) => {
                without_wall(&mut v);
                v.to_string()
            }
            Err(_) => format!("{} bytes, fnv {:016x}", bytes.len(), fnv(bytes)),
        };
        fingerprint += &format!("file {name}: {text}\n");
        if !name.ends_with(".md") {
            files_only += &format!("file {name}: {text}\n");
        }
    }
    // The live view's address and pace are on stderr: the only output of those flags.
    for l in stderr.lines().filter(|l| l.starts_with("live view:") || l.starts_with("run finished")) {
        fingerprint += &format!("stderr {l}\n");
        numbers += &format!("stderr {l}\n");
    }
    std::fs::remove_dir_all(&dir).ok();
    Outcome { numbers, fingerprint, files: files_only, ok: status.is_some_and(|s| s.success()), stderr }
}

/// What a command reads, made first in the case's folder: a log for `plot`, a comparison's
/// report for `rerun`, a study's two shards (`sh/`), one shard of two (`half/`) and another
/// study's results (`foreign/`) for `merge`.
fn prep(command: &str) -> Vec<Vec<&'static str>> {
    match command {
        "plot" => vec![vec!["run", "--duration", "0.2", "--out", "r0.mcap"]],
        "rerun" => vec![vec!["compare", "--duration", "0.1", "--seeds", "1", "--no-logs", "--no-figures", "--out", "c0"]],
        "merge" => vec![
            vec!["sweep", "--duration", "0.1", "--seeds", "2", "--controllers", "smc", "--shard", "1/2", "--out", "sh"],
            vec!["sweep", "--duration", "0.1", "--seeds", "2", "--controllers", "smc", "--shard", "2/2", "--out", "sh"],
            vec!["sweep", "--duration", "0.1", "--seeds", "2", "--controllers", "smc", "--shard", "1/2", "--out", "half"],
            vec!["sweep", "--duration", "0.1", "--seeds", "1", "--controllers", "pid", "--out", "foreign"],
        ],
        _ => Vec::new(),
    }
}

fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

/// The flags `command --help` lists (but --help).
fn help_flags(command: &str) -> Vec<String> {
    let out = Command::new(exe()).args([command, "--help"]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let mut flags: Vec<String> = text
        .lines()
        .filter_map(|l| {
            let t = l.trim_start();
            let t = if t.starts_with('-') && !t.starts_with("--") { t.split_once(", ").map_or(t, |x| x.1) } else { t };
            t.strip_prefix("--").map(|r| format!("--{}", r.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-')).next().unwrap_or("")))
        })
        .filter(|f| f != "--help")
        .collect();
    flags.sort();
    flags.dedup();
    flags
}

/// Runs every case of `command`, checks that the table covers its parser's flags, and prints
/// the flag table (`--nocapture` shows it).
fn check(command: &str, cases: &[(&str, Case)], defaults: &[(&'static [&'static str], &'static [&'static str])]) {
    let cache = Scratch::new(&format!("flags-cache-{command}"));
    let listed = help_flags(command);
    let mut covered: Vec<String> = cases.iter().map(|(f, _)| f.to_string()).collect();
    covered.sort();
    covered.dedup();
    assert_eq!(covered, listed, "armlab {command}: the flags with a case here (left) and the flags its parser accepts (right)");
    let mut failures = Vec::new();
    let mut table: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (flag, case) in cases {
        match case {
            Case::Honoured { base, a, b } => {
                let with = |x: &[&'static str]| base.iter().chain(x).copied().collect::<Vec<&str>>();
                let (oa, ob) = (go(command, &with(a), &cache), go(command, &with(b), &cache));
                if oa.numbers == ob.numbers {
                    let only = if oa.fingerprint != ob.fingerprint { " (only what echoes the input differs: the header, a recorded scenario, a hash)" } else { "" };
                    failures.push(format!("{command} {flag}: {:?} and {:?} compute the same output{only} (exit ok: {}; stderr: {})", with(a), with(b), oa.ok, oa.stderr.lines().last().unwrap_or("")));
                }
                table.entry(flag).or_default().push("honoured");
            }
            Case::Invariant { base, a, b } => {
                let with = |x: &[&'static str]| base.iter().chain(x).copied().collect::<Vec<&str>>();
                let (oa, ob) = (go(command, &with(a), &cache), go(command, &with(b), &cache));
                if !(oa.ok && ob.ok && oa.numbers == ob.numbers) {
                    failures.push(format!("{command} {flag}: {:?} and {:?} should compute the same output and succeed (exit ok: {} {})", with(a), with(b), oa.ok, ob.ok));
                }
                table.entry(flag).or_default().push("honoured (changes no number, by design)");
            }
            Case::Refused { args } => {
                let o = go(command, args, &cache);
                // "--flag is refused: why", or a scenario file's field: "--scenario F: its `seed` is refused: why".
                let named = o.stderr.contains(&format!("{flag} is refused")) || o.stderr.contains(&format!("{flag} ")) && o.stderr.contains("` is refused: ");
                if o.ok || !named {
                    failures.push(format!("{command} {flag}: {args:?} was not refused by name (exit ok: {}; stderr: {})", o.ok, o.stderr.trim()));
                }
                table.entry(flag).or_default().push("refused");
            }
        }
    }
    for (base, args) in defaults {
        let with: Vec<&str> = base.iter().chain(args.iter()).copied().collect();
        let (o0, o1) = (go(command, base, &cache), go(command, &with, &cache));
        // What was computed and written (the header may say a value was given, and a report's
        // Markdown records the command line).
        if o0.files != o1.files {
            failures.push(format!("{command}: {args:?}, the default, changed the files of {base:?}:\n{}\nvs\n{}", o0.files, o1.files));
        }
        if !o0.ok {
            failures.push(format!("{command}: {base:?} failed: {}", o0.stderr.trim()));
        }
    }
    for (flag, kinds) in &table {
        let mut k: Vec<&str> = Vec::new();
        for x in kinds {
            if !k.contains(x) {
                k.push(x);
            }
        }
        eprintln!("armlab {command} {flag}: {}", k.join(" or "));
    }
    std::fs::remove_dir_all(&cache).ok();
    assert!(failures.is_empty(), "{} of the flag cases failed:\n{}", failures.len(), failures.join("\n"));
}

use Case::{Honoured as H, Invariant as I, Refused as R};

/// The scenario flags, honoured by every command that runs the scenario's controller (`run`).
const RUN: &[&str] = &["run", "--duration", "0.3", "--no-log", "--metrics", "m.json"];
const RUN_LOG: &[&str] = &["run", "--duration", "0.3", "--out", "r.mcap"];

#[test]
fn run_flags() {
    let cases = vec![
        ("--scenario", H { base: RUN, a: &[], b: &["--scenario", "s.toml"] }),
        ("--urdf", H { base: RUN, a: &["--urdf", "urdf/two_link.urdf"], b: &["--urdf", "urdf/two_link_heavy2.urdf"] }),
        ("--preset", H { base: RUN, a: &["--preset", "paper"], b: &["--preset", "urdf"] }),
        ("--controller", H { base: RUN, a: &["--controller", "smc"], b: &["--controller", "pid"] }),
        ("--plant", H { base: RUN, a: &["--plant", "rapier"], b: &["--plant", "analytic"] }),
        ("--duration", H { base: &["run", "--no-log", "--metrics", "m.json"], a: &["--duration", "0.2"], b: &["--duration", "0.25"] }),
        ("--dt", H { base: RUN, a: &["--dt", "0.001"], b: &["--dt", "0.002"] }),
        ("--seed", H { base: RUN, a: &["--seed", "1"], b: &["--seed", "2"] }),
        ("--noise", H { base: RUN, a: &["--noise", "1"], b: &["--noise", "0.5"] }),
        ("--meas-noise-q", H { base: RUN, a: &["--meas-noise-q", "0"], b: &["--meas-noise-q", "0.01"] }),
        ("--meas-noise-qd", H { base: RUN, a: &["--meas-noise-qd", "0"], b: &["--meas-noise-qd", "0.01"] }),
        ("--nominal", H { base: RUN, a: &["--nominal", "paper"], b: &["--nominal", "urdf"] }),
        ("--package-path", H { base: &["run", "--urdf", "mesh_arm.urdf", "--duration", "0.05", "--out", "r.mcap"], a: &[], b: &["--package-path", "urdf/arms"] }),
        ("--package-path", R { args: &["run", "--duration", "0.05", "--no-log", "--package-path", "urdf/arms"] }),
        ("--tip", H { base: &["run", "--urdf", "a.urdf", "--duration", "0.2", "--no-log", "--metrics", "m.json"], a: &["--tip", "link2"], b: &["--tip", "link3"] }),
        ("--root", H { base: &["run", "--urdf", "a.urdf", "--duration", "0.2", "--no-log", "--metrics", "m.json"], a: &["--root", "base_link"], b: &["--root", "link1"] }),
        ("--lock", H { base: &["run", "--urdf", "a.urdf", "--root", "link1", "--duration", "0.2", "--no-log", "--metrics", "m.json"], a: &["--lock", "joint1=0"], b: &["--lock", "joint1=0.5"] }),
        ("--ref-center", H { base: RUN, a: &["--ref-center", "1.5708,0"], b: &["--ref-center", "1,0"] }),
        ("--ref-amplitude", H { base: RUN, a: &["--ref-amplitude", "0.5"], b: &["--ref-amplitude", "0.4"] }),
        ("--ref-omega", H { base: RUN, a: &["--ref-omega", "0.5"], b: &["--ref-omega", "1"] }),
        ("--ref-phase", H { base: RUN, a: &["--ref-phase", "0"], b: &["--ref-phase", "0.3"] }),
        ("--hidden", H { base: &["run", "--duration", "0.2", "--no-log", "--metrics", "m.json", "--controller", "nnsmc"], a: &["--hidden", "5"], b: &["--hidden", "7"] }),
        ("--hidden", R { args: &["run", "--duration", "0.2", "--no-log", "--hidden", "7"] }),
        ("--hidden", R { args: &["run", "--duration", "0.2", "--no-log", "--controller", "nnsmc", "--weights", "w.json", "--hidden", "7"] }),
        ("--beta", H { base: RUN, a: &["--beta", "5"], b: &["--beta", "3"] }),
        ("--beta", R { args: &["run", "--duration", "0.2", "--no-log", "--controller", "pid", "--beta", "3"] }),
        // Outside the boundary layer sat(S/delta) is the sign whatever delta: a layer of 5 rad/s holds S.
        ("--delta", H { base: RUN, a: &["--delta", "0.1"], b: &["--delta", "5"] }),
        ("--delta", R { args: &["run", "--duration", "0.2", "--no-log", "--controller", "stsmc", "--delta", "0.5"] }),
        ("--k", H { base: RUN, a: &["--k", "5"], b: &["--k", "2"] }),
        ("--k", R { args: &["run", "--duration", "0.2", "--no-log", "--controller", "ctc", "--k", "2"] }),
        ("--weights", H { base: &["run", "--duration", "0.2", "--no-log", "--metrics", "m.json", "--controller", "annsmc"], a: &[], b: &["--weights", "w.json"] }),
        ("--weights", R { args: &["run", "--duration", "0.2", "--no-log", "--weights", "w.json"] }),
        ("--log-every", H { base: RUN_LOG, a: &["--log-every", "20"], b: &["--log-every", "5"] }),
        ("--log-every", R { args: &["run", "--duration", "0.2", "--no-log", "--log-every", "5"] }),
        ("--q0", H { base: RUN, a: &["--q0", "0"], b: &["--q0", "0.1"] }),
        ("--eta2", H { base: &["run", "--duration", "0.2", "--no-log", "--metrics", "m.json", "--controller", "annsmc"], a: &["--eta2", "1.5"], b: &["--eta2", "0.5"] }),
        ("--eta2", R { args: &["run", "--duration", "0.2", "--no-log", "--controller", "annsmc-wk-only", "--eta2", "0.5"] }),
        ("--ctc-omega", H { base: &["run", "--duration", "0.2", "--no-log", "--metrics", "m.json", "--controller", "ctc"], a: &["--ctc-omega", "10"], b: &["--ctc-omega", "20"] }),
        ("--ctc-omega", R { args: &["run", "--duration", "0.2", "--no-log", "--ctc-omega", "20"] }),
        ("--pid-kp", H { base: &["run", "--duration", "0.2", "--no-log", "--metrics", "m.json", "--controller", "pid"], a: &[], b: &["--pid-kp", "100"] }),
        ("--pid-kp", R { args: &["run", "--duration", "0.2", "--no-log", "--pid-kp", "100"] }),
        ("--pid-ki", H { base: &["run", "--duration", "0.2", "--no-log", "--metrics", "m.json", "--controller", "pid"], a: &[], b: &["--pid-ki", "100"] }),
        ("--pid-ki", R { args: &["run", "--duration", "0.2", "--no-log", "--controller", "smc", "--pid-ki", "100"] }),
        ("--pid-kd", H { base: &["run", "--duration", "0.2", "--no-log", "--metrics", "m.json", "--controller", "pid"], a: &[], b: &["--pid-kd", "100"] }),
        ("--pid-kd", R { args: &["run", "--duration", "0.2", "--no-log", "--controller", "nnsmc", "--pid-kd", "100"] }),
        ("--stsmc-l", H { base: &["run", "--duration", "0.2", "--no-log", "--metrics", "m.json", "--controller", "stsmc"], a: &[], b: &["--stsmc-l", "50"] }),
        ("--stsmc-l", R { args: &["run", "--duration", "0.2", "--no-log", "--stsmc-l", "50"] }),
        ("--out", H { base: &["run", "--duration", "0.2"], a: &["--out", "a.mcap"], b: &["--out", "b.mcap"] }),
        ("--out", R { args: &["run", "--duration", "0.2", "--no-log", "--out", "a.mcap"] }),
        ("--metrics", H { base: RUN_LOG, a: &[], b: &["--metrics", "m2.json"] }),
        ("--no-log", H { base: &["run", "--duration", "0.2"], a: &[], b: &["--no-log"] }),
        // An existing output: refused without --force, replaced with it.
        ("--force", H { base: &["run", "--duration", "0.2", "--no-log", "--metrics", "s.toml"], a: &[], b: &["--force"] }),
        ("--live", H { base: &["run", "--duration", "0.2", "--no-log", "--rate", "0", "--live-exit", "--port", "18471"], a: &[], b: &["--live"] }),
        ("--port", H { base: &["run", "--duration", "0.2", "--no-log", "--live", "--rate", "0", "--live-exit"], a: &["--port", "18472"], b: &["--port", "18473"] }),
        ("--port", R { args: &["run", "--duration", "0.2", "--no-log", "--port", "18474"] }),
        ("--rate", H { base: &["run", "--duration", "0.2", "--no-log", "--live", "--live-exit", "--port", "18475"], a: &["--rate", "0"], b: &["--rate", "50"] }),
        ("--rate", R { args: &["run", "--duration", "0.2", "--no-log", "--rate", "0"] }),
        ("--live-hz", H { base: &["run", "--duration", "0.2", "--no-log", "--live", "--live-exit", "--rate", "0", "--port", "18476"], a: &["--live-hz", "20"], b: &["--live-hz", "10"] }),
        ("--live-hz", R { args: &["run", "--duration", "0.2", "--no-log", "--live-hz", "10"] }),
        ("--live-exit", H { base: &["run", "--duration", "0.2", "--no-log", "--live", "--rate", "0", "--port", "18477"], a: &[], b: &["--live-exit"] }),
        ("--live-exit", R { args: &["run", "--duration", "0.2", "--no-log", "--live-exit"] }),
    ];
    // Defaults given explicitly change nothing.
    let defaults: &[(&[&str], &[&str])] = &[
        (RUN, &["--seed", "1", "--dt", "0.001", "--plant", "rapier", "--preset", "auto", "--nominal", "auto", "--noise", "1", "--controller", "smc"]),
        (RUN_LOG, &["--log-every", "20"]),
        (&["run", "--urdf", "a.urdf", "--duration", "0.2", "--no-log", "--metrics", "m.json"], &["--tip", "link3", "--root", "base_link"]),
    ];
    check("run", &cases, defaults);
}

const CMP: &[&str] = &["compare", "--duration", "0.1", "--seeds", "2", "--no-logs", "--no-figures", "--out", "c"];

#[test]
fn compare_flags() {
    let cases = vec![
        ("--scenario", H { base: CMP, a: &[], b: &["--scenario", "m.toml"] }),
        ("--scenario", R { args: &["compare", "--duration", "0.1", "--seeds", "1", "--no-logs", "--scenario", "s.toml"] }),
        ("--scenario", H { base: CMP, a: &[], b: &["--scenario", "d.toml"] }),
        ("--urdf", H { base: CMP, a: &[], b: &["--urdf", "urdf/two_link_heavy2.urdf"] }),
        ("--preset", H { base: CMP, a: &["--preset", "paper"], b: &["--preset", "urdf"] }),
        ("--controller", R { args: &["compare", "--duration", "0.1", "--seeds", "1", "--no-logs", "--controller", "pid"] }),
        ("--plant", H { base: CMP, a: &[], b: &["--plant", "analytic"] }),
        ("--duration", H { base: CMP, a: &[], b: &["--duration", "0.12"] }),
        ("--dt", H { base: CMP, a: &[], b: &["--dt", "0.002"] }),
        ("--seed", R { args: &["compare", "--duration", "0.1", "--seeds", "1", "--no-logs", "--seed", "7"] }),
        ("--noise", H { base: CMP, a: &[], b: &["--noise", "0.5"] }),
        ("--meas-noise-q", H { base: CMP, a: &[], b: &["--meas-noise-q", "0.01"] }),
        ("--meas-noise-qd", H { base: CMP, a: &[], b: &["--meas-noise-qd", "0.01"] }),
        ("--nominal", H { base: CMP, a: &[], b: &["--nominal", "urdf"] }),
        ("--package-path", H { base: &["compare", "--urdf", "mesh_arm.urdf", "--duration", "0.02", "--seeds", "2", "--no-figures", "--out", "c"], a: &[], b: &["--package-path", "urdf/arms"] }),
        ("--package-path", R { args: &["compare", "--duration", "0.1", "--seeds", "1", "--no-logs", "--package-path", "urdf/arms"] }),
        ("--tip", H { base: &["compare", "--urdf", "a.urdf", "--duration", "0.1", "--seeds", "2", "--no-logs", "--no-figures", "--out", "c"], a: &[], b: &["--tip", "link2"] }),
        ("--root", H { base: &["compare", "--urdf", "a.urdf", "--duration", "0.1", "--seeds", "2", "--no-logs", "--no-figures", "--out", "c"], a: &[], b: &["--root", "link1"] }),
        ("--lock", H { base: &["compare", "--urdf", "a.urdf", "--root", "link1", "--duration", "0.1", "--seeds", "2", "--no-logs", "--no-figures", "--out", "c"], a: &[], b: &["--lock", "joint1=0.5"] }),
        ("--ref-center", H { base: CMP, a: &[], b: &["--ref-center", "1,0"] }),
        ("--ref-amplitude", H { base: CMP, a: &[], b: &["--ref-amplitude", "0.4"] }),
        ("--ref-omega", H { base: CMP, a: &[], b: &["--ref-omega", "1"] }),
        ("--ref-phase", H { base: CMP, a: &[], b: &["--ref-phase", "0.3"] }),
        ("--hidden", H { base: CMP, a: &[], b: &["--hidden", "7"] }),
        ("--hidden", R { args: &["compare", "--duration", "0.1", "--seeds", "1", "--no-logs", "--weights", "w.json", "--hidden", "7"] }),
        ("--beta", H { base: CMP, a: &[], b: &["--beta", "3"] }),
        ("--delta", H { base: CMP, a: &[], b: &["--delta", "0.5"] }),
        ("--k", H { base: CMP, a: &[], b: &["--k", "2"] }),
        ("--weights", H { base: CMP, a: &[], b: &["--weights", "w.json"] }),
        ("--log-every", H { base: &["compare", "--duration", "0.1", "--seeds", "2", "--no-figures", "--out", "c"], a: &[], b: &["--log-every", "5"] }),
        ("--log-every", R { args: &["compare", "--duration", "0.1", "--seeds", "1", "--no-logs", "--log-every", "5"] }),
        ("--q0", H { base: CMP, a: &[], b: &["--q0", "0.1"] }),
        ("--eta2", H { base: CMP, a: &[], b: &["--eta2", "0.5"] }),
        ("--ctc-omega", H { base: CMP, a: &[], b: &["--ctc-omega", "20"] }),
        ("--pid-kp", H { base: CMP, a: &[], b: &["--pid-kp", "100"] }),
        ("--pid-ki", H { base: CMP, a: &[], b: &["--pid-ki", "100"] }),
        ("--pid-kd", H { base: CMP, a: &[], b: &["--pid-kd", "100"] }),
        ("--stsmc-l", H { base: CMP, a: &[], b: &["--stsmc-l", "50"] }),
        ("--seeds", H { base: CMP, a: &[], b: &["--seeds", "3"] }),
        ("--train-seeds", H { base: CMP, a: &[], b: &["--train-seeds", "2"] }),
        ("--out", H { base: &["compare", "--duration", "0.1", "--seeds", "2", "--no-logs", "--no-figures"], a: &["--out", "c"], b: &["--out", "d"] }),
        ("--arms", H { base: CMP, a: &[], b: &["--arms", "arms.toml"] }),
        ("--no-logs", H { base: &["compare", "--duration", "0.1", "--seeds", "2", "--no-figures", "--out", "c"], a: &[], b: &["--no-logs"] }),
        ("--no-figures", H { base: &["compare", "--duration", "0.1", "--seeds", "2", "--no-logs", "--out", "c"], a: &[], b: &["--no-figures"] }),
        ("--force", H { base: &["compare", "--duration", "0.1", "--seeds", "2", "--no-logs", "--no-figures", "--out", "busy"], a: &[], b: &["--force"] }),
    ];
    check("compare", &cases, &[(&["compare", "--duration", "0.1", "--no-logs", "--no-figures", "--out", "c"], &["--seeds", "3", "--train-seeds", "1", "--noise", "1"])]);
}

const SWP: &[&str] = &["sweep", "--duration", "0.1", "--seeds", "2", "--out", "o"];

#[test]
fn sweep_flags() {
    let cases = vec![
        ("--scenario", H { base: SWP, a: &[], b: &["--scenario", "m.toml"] }),
        ("--scenario", R { args: &["sweep", "--duration", "0.1", "--seeds", "1", "--scenario", "s.toml"] }),
        ("--urdf", H { base: SWP, a: &[], b: &["--urdf", "urdf/two_link_heavy2.urdf"] }),
        ("--preset", H { base: SWP, a: &[], b: &["--preset", "urdf"] }),
        ("--controller", R { args: &["sweep", "--duration", "0.1", "--seeds", "1", "--controller", "smc"] }),
        ("--plant", H { base: SWP, a: &[], b: &["--plant", "analytic"] }),
        ("--duration", H { base: SWP, a: &[], b: &["--duration", "0.12"] }),
        ("--dt", H { base: SWP, a: &[], b: &["--dt", "0.002"] }),
        ("--seed", R { args: &["sweep", "--duration", "0.1", "--seeds", "1", "--controllers", "smc", "--seed", "7"] }),
        ("--noise", H { base: SWP, a: &[], b: &["--noise", "0.5"] }),
        ("--meas-noise-q", H { base: SWP, a: &[], b: &["--meas-noise-q", "0.01"] }),
        ("--meas-noise-qd", H { base: SWP, a: &[], b: &["--meas-noise-qd", "0.01"] }),
        ("--nominal", H { base: SWP, a: &[], b: &["--nominal", "urdf"] }),
        ("--package-path", H { base: &["sweep", "--urdf", "mesh_arm.urdf", "--controllers", "smc", "--duration", "0.02", "--seeds", "1", "--out", "o", "--logs"], a: &[], b: &["--package-path", "urdf/arms"] }),
        ("--package-path", R { args: &["sweep", "--duration", "0.1", "--seeds", "1", "--package-path", "urdf/arms"] }),
        ("--tip", H { base: &["sweep", "--urdf", "a.urdf", "--duration", "0.1", "--seeds", "2", "--out", "o"], a: &[], b: &["--tip", "link2"] }),
        ("--root", H { base: &["sweep", "--urdf", "a.urdf", "--duration", "0.1", "--seeds", "2", "--out", "o"], a: &[], b: &["--root", "link1"] }),
        ("--lock", H { base: &["sweep", "--urdf", "a.urdf", "--root", "link1", "--duration", "0.1", "--seeds", "2", "--out", "o"], a: &[], b: &["--lock", "joint1=0.5"] }),
        ("--ref-center", H { base: SWP, a: &[], b: &["--ref-center", "1,0"] }),
        ("--ref-amplitude", H { base: SWP, a: &[], b: &["--ref-amplitude", "0.4"] }),
        ("--ref-omega", H { base: SWP, a: &[], b: &["--ref-omega", "1"] }),
        ("--ref-phase", H { base: SWP, a: &[], b: &["--ref-phase", "0.3"] }),
        ("--hidden", H { base: SWP, a: &[], b: &["--hidden", "7"] }),
        ("--beta", H { base: SWP, a: &[], b: &["--beta", "3"] }),
        ("--delta", H { base: SWP, a: &[], b: &["--delta", "0.5"] }),
        ("--k", H { base: SWP, a: &[], b: &["--k", "2"] }),
        ("--weights", R { args: &["sweep", "--duration", "0.1", "--seeds", "1", "--weights", "w.json"] }),
        ("--log-every", H { base: &["sweep", "--controllers", "smc", "--duration", "0.1", "--seeds", "1", "--out", "o", "--logs"], a: &[], b: &["--log-every", "5"] }),
        ("--log-every", R { args: &["sweep", "--duration", "0.1", "--seeds", "1", "--log-every", "5"] }),
        ("--q0", H { base: SWP, a: &[], b: &["--q0", "0.1"] }),
        ("--eta2", H { base: SWP, a: &[], b: &["--eta2", "0.5"] }),
        ("--ctc-omega", H { base: &["sweep", "--controllers", "ctc", "--duration", "0.1", "--seeds", "1", "--out", "o"], a: &[], b: &["--ctc-omega", "20"] }),
        ("--pid-kp", H { base: &["sweep", "--controllers", "pid", "--duration", "0.1", "--seeds", "1", "--out", "o"], a: &[], b: &["--pid-kp", "100"] }),
        ("--pid-ki", H { base: &["sweep", "--controllers", "pid", "--duration", "0.1", "--seeds", "1", "--out", "o"], a: &[], b: &["--pid-ki", "100"] }),
        ("--pid-kd", H { base: &["sweep", "--controllers", "pid", "--duration", "0.1", "--seeds", "1", "--out", "o"], a: &[], b: &["--pid-kd", "100"] }),
        ("--stsmc-l", H { base: &["sweep", "--controllers", "stsmc", "--duration", "0.1", "--seeds", "1", "--out", "o"], a: &[], b: &["--stsmc-l", "50"] }),
        // A gain none of the sweep's controllers reads.
        ("--pid-kp", R { args: &["sweep", "--controllers", "smc", "annsmc", "--duration", "0.1", "--seeds", "1", "--out", "o", "--pid-kp", "100"] }),
        ("--stsmc-l", R { args: &["sweep", "--duration", "0.1", "--seeds", "1", "--out", "o", "--stsmc-l", "50"] }),
        ("--hidden", R { args: &["sweep", "--controllers", "smc", "pid", "--duration", "0.1", "--seeds", "1", "--out", "o", "--hidden", "7"] }),
        ("--arms", H { base: SWP, a: &[], b: &["--arms", "arms.toml"] }),
        ("--controllers", H { base: SWP, a: &[], b: &["--controllers", "smc", "pid"] }),
        ("--seeds", H { base: SWP, a: &[], b: &["--seeds", "3"] }),
        ("--out", H { base: &["sweep", "--duration", "0.1", "--seeds", "2"], a: &["--out", "o"], b: &["--out", "p"] }),
        ("--jobs", I { base: SWP, a: &["--jobs", "1"], b: &["--jobs", "2"] }),
        ("--shard", H { base: SWP, a: &[], b: &["--shard", "1/2"] }),
        ("--shard-index", H { base: &["sweep", "--duration", "0.1", "--seeds", "2", "--out", "o", "--shard-count", "2"], a: &["--shard-index", "0"], b: &["--shard-index", "1"] }),
        ("--shard-count", H { base: &["sweep", "--duration", "0.1", "--seeds", "2", "--out", "o", "--shard-index", "0"], a: &["--shard-count", "2"], b: &["--shard-count", "3"] }),
        ("--logs", H { base: SWP, a: &[], b: &["--logs"] }),
        ("--force", H { base: &["sweep", "--duration", "0.1", "--seeds", "1", "--out", "busy"], a: &[], b: &["--force"] }),
    ];
    check("sweep", &cases, &[(&["sweep", "--duration", "0.1", "--out", "o"], &["--controllers", "smc", "nnsmc", "annsmc", "annsmc-literal", "--jobs", "0", "--seeds", "10"])]);
}

const TRN: &[&str] = &["train", "--duration", "0.2", "--episodes", "2", "--out", "w2.json"];

#[test]
fn train_flags() {
    let cases = vec![
        ("--scenario", H { base: TRN, a: &[], b: &["--scenario", "s.toml"] }),
        ("--urdf", H { base: TRN, a: &[], b: &["--urdf", "urdf/two_link_heavy2.urdf"] }),
        ("--preset", H { base: TRN, a: &[], b: &["--preset", "urdf"] }),
        ("--controller", R { args: &["train", "--duration", "0.2", "--controller", "annsmc"] }),
        ("--plant", H { base: TRN, a: &[], b: &["--plant", "analytic"] }),
        ("--duration", H { base: TRN, a: &[], b: &["--duration", "0.25"] }),
        ("--dt", H { base: TRN, a: &[], b: &["--dt", "0.002"] }),
        ("--seed", H { base: TRN, a: &[], b: &["--seed", "3"] }),
        ("--noise", H { base: TRN, a: &[], b: &["--noise", "0.5"] }),
        ("--meas-noise-q", H { base: TRN, a: &[], b: &["--meas-noise-q", "0.01"] }),
        ("--meas-noise-qd", H { base: TRN, a: &[], b: &["--meas-noise-qd", "0.01"] }),
        ("--nominal", H { base: TRN, a: &[], b: &["--nominal", "urdf"] }),
        ("--package-path", R { args: &["train", "--duration", "0.2", "--package-path", "urdf/arms"] }),
        ("--tip", H { base: &["train", "--urdf", "a.urdf", "--duration", "0.2", "--episodes", "1", "--out", "w2.json"], a: &[], b: &["--tip", "link2"] }),
        ("--root", H { base: &["train", "--urdf", "a.urdf", "--duration", "0.2", "--episodes", "1", "--out", "w2.json"], a: &[], b: &["--root", "link1"] }),
        ("--lock", H { base: &["train", "--urdf", "a.urdf", "--root", "link1", "--duration", "0.2", "--episodes", "1", "--out", "w2.json"], a: &[], b: &["--lock", "joint1=0.5"] }),
        ("--ref-center", H { base: TRN, a: &[], b: &["--ref-center", "1,0"] }),
        ("--ref-amplitude", H { base: TRN, a: &[], b: &["--ref-amplitude", "0.4"] }),
        ("--ref-omega", H { base: TRN, a: &[], b: &["--ref-omega", "1"] }),
        ("--ref-phase", H { base: TRN, a: &[], b: &["--ref-phase", "0.3"] }),
        ("--hidden", H { base: TRN, a: &[], b: &["--hidden", "7"] }),
        ("--beta", H { base: TRN, a: &[], b: &["--beta", "3"] }),
        ("--delta", H { base: TRN, a: &[], b: &["--delta", "0.5"] }),
        ("--k", H { base: TRN, a: &[], b: &["--k", "2"] }),
        ("--weights", R { args: &["train", "--duration", "0.2", "--weights", "w.json"] }),
        ("--log-every", R { args: &["train", "--duration", "0.2", "--log-every", "5"] }),
        ("--q0", H { base: TRN, a: &[], b: &["--q0", "0.1"] }),
        ("--eta2", R { args: &["train", "--duration", "0.2", "--eta2", "0.5"] }),
        ("--ctc-omega", R { args: &["train", "--duration", "0.2", "--ctc-omega", "20"] }),
        ("--pid-kp", R { args: &["train", "--duration", "0.2", "--pid-kp", "100"] }),
        ("--pid-ki", R { args: &["train", "--duration", "0.2", "--pid-ki", "100"] }),
        ("--pid-kd", R { args: &["train", "--duration", "0.2", "--pid-kd", "100"] }),
        ("--stsmc-l", R { args: &["train", "--duration", "0.2", "--stsmc-l", "50"] }),
        ("--episodes", H { base: TRN, a: &[], b: &["--episodes", "3"] }),
        ("--learning-rate", H { base: TRN, a: &[], b: &["--learning-rate", "0.01"] }),
        ("--out", H { base: &["train", "--duration", "0.2", "--episodes", "1"], a: &["--out", "x.json"], b: &["--out", "y.json"] }),
        ("--force", H { base: &["train", "--duration", "0.2", "--episodes", "1", "--out", "s.toml"], a: &[], b: &["--force"] }),
    ];
    check("train", &cases, &[(&["train", "--duration", "0.2", "--out", "w2.json"], &["--learning-rate", "0.002", "--hidden", "5", "--episodes", "5"])]);
}

const PAR: &[&str] = &["parity", "--duration", "0.3", "--seeds", "1", "--substeps", "2,6"];

#[test]
fn parity_flags() {
    let cases = vec![
        ("--scenario", H { base: PAR, a: &[], b: &["--scenario", "s.toml"] }),
        ("--scenario", H { base: PAR, a: &["--scenario", "smc.toml"], b: &["--scenario", "pid.toml"] }),
        ("--urdf", H { base: PAR, a: &[], b: &["--urdf", "urdf/two_link_heavy2.urdf"] }),
        ("--preset", H { base: PAR, a: &[], b: &["--preset", "urdf"] }),
        ("--controller", H { base: PAR, a: &[], b: &["--controller", "pid"] }),
        ("--plant", R { args: &["parity", "--duration", "0.3", "--plant", "analytic"] }),
        ("--duration", H { base: PAR, a: &[], b: &["--duration", "0.35"] }),
        ("--dt", H { base: PAR, a: &[], b: &["--dt", "0.002"] }),
        ("--seed", H { base: PAR, a: &[], b: &["--seed", "2"] }),
        ("--noise", H { base: PAR, a: &[], b: &["--noise", "0.5"] }),
        ("--meas-noise-q", H { base: PAR, a: &[], b: &["--meas-noise-q", "0.01"] }),
        ("--meas-noise-qd", H { base: PAR, a: &[], b: &["--meas-noise-qd", "0.01"] }),
        // The paper's arm is its own URDF's model: another arm tells the two nominals apart.
        ("--nominal", H { base: &["parity", "--urdf", "urdf/two_link_heavy2.urdf", "--duration", "0.3", "--seeds", "1", "--substeps", "2,6"], a: &[], b: &["--nominal", "urdf"] }),
        ("--package-path", R { args: &["parity", "--duration", "0.3", "--package-path", "urdf/arms"] }),
        ("--tip", H { base: &["parity", "--urdf", "a.urdf", "--duration", "0.3", "--seeds", "1", "--substeps", "2"], a: &[], b: &["--tip", "link2"] }),
        ("--root", H { base: &["parity", "--urdf", "a.urdf", "--duration", "0.3", "--seeds", "1", "--substeps", "2"], a: &[], b: &["--root", "link1"] }),
        ("--lock", H { base: &["parity", "--urdf", "a.urdf", "--root", "link1", "--duration", "0.3", "--seeds", "1", "--substeps", "2"], a: &[], b: &["--lock", "joint1=0.5"] }),
        ("--ref-center", H { base: PAR, a: &[], b: &["--ref-center", "1,0"] }),
        ("--ref-amplitude", H { base: PAR, a: &[], b: &["--ref-amplitude", "0.4"] }),
        ("--ref-omega", H { base: PAR, a: &[], b: &["--ref-omega", "1"] }),
        ("--ref-phase", H { base: PAR, a: &[], b: &["--ref-phase", "0.3"] }),
        ("--hidden", R { args: &["parity", "--duration", "0.3", "--hidden", "7"] }),
        ("--beta", H { base: PAR, a: &[], b: &["--beta", "3"] }),
        // Outside the boundary layer sat(S/delta) is the sign whatever delta (0.3 s of the
        // paper's start stays outside 0.5 rad/s): a layer of 5 rad/s holds S.
        ("--delta", H { base: PAR, a: &[], b: &["--delta", "5"] }),
        ("--k", H { base: PAR, a: &[], b: &["--k", "2"] }),
        ("--weights", R { args: &["parity", "--duration", "0.3", "--weights", "w.json"] }),
        ("--log-every", R { args: &["parity", "--duration", "0.3", "--log-every", "5"] }),
        ("--q0", H { base: PAR, a: &[], b: &["--q0", "0.1"] }),
        ("--eta2", R { args: &["parity", "--duration", "0.3", "--eta2", "0.5"] }),
        ("--ctc-omega", H { base: &["parity", "--duration", "0.3", "--seeds", "1", "--substeps", "2", "--controller", "ctc"], a: &[], b: &["--ctc-omega", "20"] }),
        ("--ctc-omega", R { args: &["parity", "--duration", "0.3", "--ctc-omega", "20"] }),
        ("--pid-kp", H { base: &["parity", "--duration", "0.3", "--seeds", "1", "--substeps", "2", "--controller", "pid"], a: &[], b: &["--pid-kp", "100"] }),
        ("--pid-kp", R { args: &["parity", "--duration", "0.3", "--pid-kp", "100"] }),
        ("--pid-ki", H { base: &["parity", "--duration", "0.3", "--seeds", "1", "--substeps", "2", "--controller", "pid"], a: &[], b: &["--pid-ki", "100"] }),
        ("--pid-kd", H { base: &["parity", "--duration", "0.3", "--seeds", "1", "--substeps", "2", "--controller", "pid"], a: &[], b: &["--pid-kd", "100"] }),
        ("--stsmc-l", H { base: &["parity", "--duration", "0.3", "--seeds", "1", "--substeps", "2", "--controller", "stsmc"], a: &[], b: &["--stsmc-l", "50"] }),
        ("--stsmc-l", R { args: &["parity", "--duration", "0.3", "--stsmc-l", "50"] }),
        ("--seeds", H { base: PAR, a: &[], b: &["--seeds", "2"] }),
        ("--substeps", H { base: PAR, a: &[], b: &["--substeps", "1,6"] }),
        // 2 substeps miss by 0.03% and 6 by 0.11% at this scenario (the analytic plant's exact
        // Coulomb friction, issue 32; 0.21% and 0.10% with its tanh): at 0.05% only 2 keeps it.
        ("--tolerance", H { base: PAR, a: &[], b: &["--tolerance", "0.0005"] }),
        ("--write", H { base: PAR, a: &[], b: &["--write", "p.toml"] }),
        ("--force", H { base: &["parity", "--duration", "0.3", "--seeds", "1", "--substeps", "6", "--write", "s.toml"], a: &[], b: &["--force"] }),
    ];
    check("parity", &cases, &[(&["parity", "--duration", "0.3", "--seeds", "1", "--write", "p.toml"], &["--tolerance", "0.02", "--controller", "smc", "--substeps", "1,2,3,4,6"])]);
}

const BEN: &[&str] = &["bench", "--urdf", "a.urdf", "--duration", "0.05", "--repeats", "1"];

#[test]
fn bench_flags() {
    let cases = vec![
        ("--scenario", H { base: BEN, a: &[], b: &["--scenario", "s.toml"] }),
        ("--urdf", H { base: &["bench", "--duration", "0.05", "--repeats", "1"], a: &["--urdf", "a.urdf"], b: &["--urdf", "urdf/arms/ur5.urdf"] }),
        ("--preset", H { base: &["bench", "--duration", "0.05", "--repeats", "1", "--urdf", "urdf/two_link_heavy2.urdf"], a: &[], b: &["--preset", "urdf"] }),
        ("--controller", R { args: &["bench", "--controller", "smc"] }),
        ("--plant", H { base: BEN, a: &[], b: &["--plant", "analytic"] }),
        ("--duration", H { base: BEN, a: &[], b: &["--duration", "0.06"] }),
        ("--dt", H { base: BEN, a: &[], b: &["--dt", "0.002"] }),
        ("--seed", H { base: BEN, a: &[], b: &["--seed", "2"] }),
        ("--noise", H { base: BEN, a: &[], b: &["--noise", "0.5"] }),
        ("--meas-noise-q", H { base: BEN, a: &[], b: &["--meas-noise-q", "0.01"] }),
        ("--meas-noise-qd", H { base: BEN, a: &[], b: &["--meas-noise-qd", "0.01"] }),
        ("--nominal", H { base: &["bench", "--duration", "0.05", "--repeats", "1"], a: &[], b: &["--nominal", "urdf"] }),
        ("--package-path", H { base: &["bench", "--urdf", "mesh_arm.urdf", "--duration", "0.05", "--repeats", "1"], a: &[], b: &["--package-path", "urdf/arms"] }),
        ("--tip", H { base: BEN, a: &[], b: &["--tip", "link2"] }),
        ("--root", H { base: BEN, a: &[], b: &["--root", "link1"] }),
        ("--lock", H { base: &["bench", "--urdf", "a.urdf", "--root", "link1", "--duration", "0.05", "--repeats", "1"], a: &[], b: &["--lock", "joint1=0.5"] }),
        ("--ref-center", H { base: BEN, a: &[], b: &["--ref-center", "0.1"] }),
        ("--ref-amplitude", H { base: BEN, a: &[], b: &["--ref-amplitude", "0.2"] }),
        ("--ref-omega", H { base: BEN, a: &[], b: &["--ref-omega", "1"] }),
        ("--ref-phase", H { base: BEN, a: &[], b: &["--ref-phase", "0.3"] }),
        ("--hidden", H { base: BEN, a: &[], b: &["--hidden", "9"] }),
        ("--beta", H { base: BEN, a: &[], b: &["--beta", "3"] }),
        ("--delta", H { base: BEN, a: &[], b: &["--delta", "0.5"] }),
        ("--k", H { base: BEN, a: &[], b: &["--k", "2"] }),
        ("--weights", R { args: &["bench", "--weights", "w.json"] }),
        ("--log-every", H { base: BEN, a: &[], b: &["--log-every", "5"] }),
        ("--q0", H { base: BEN, a: &[], b: &["--q0", "0.1"] }),
        ("--eta2", H { base: BEN, a: &[], b: &["--eta2", "0.5"] }),
        ("--ctc-omega", R { args: &["bench", "--ctc-omega", "20"] }),
        ("--pid-kp", R { args: &["bench", "--pid-kp", "100"] }),
        ("--pid-ki", R { args: &["bench", "--pid-ki", "100"] }),
        ("--pid-kd", R { args: &["bench", "--pid-kd", "100"] }),
        ("--stsmc-l", R { args: &["bench", "--stsmc-l", "50"] }),
        ("--repeats", H { base: BEN, a: &[], b: &["--repeats", "2"] }),
    ];
    check("bench", &cases, &[(&["bench", "--urdf", "a.urdf", "--duration", "0.05"], &["--seed", "1", "--log-every", "20", "--repeats", "11"])]);
}

/// The subcommands with flags of their own only (no scenario flags).
#[test]
fn merge_plot_rerun_inspect_layout_flags() {
    check("merge", &[
        ("--out", H { base: &["merge", "sh"], a: &["--out", "m1"], b: &["--out", "m2"] }),
        ("--allow-partial", H { base: &["merge", "half", "--out", "m"], a: &[], b: &["--allow-partial"] }),
        ("--force", H { base: &["merge", "sh", "--out", "foreign"], a: &[], b: &["--force"] }),
    ], &[(&["merge", "sh"], &["--out", "runs/merged"])]);
    check("plot", &[("--out", H { base: &["plot", "r0.mcap"], a: &["--out", "p1"], b: &["--out", "p2"] })], &[(&["plot", "r0.mcap"], &["--out", "plots"])]);
    check("rerun", &[("--out", H { base: &["rerun", "c0/report.json"], a: &["--out", "x"], b: &["--out", "y"] })], &[(&["rerun", "c0/report.json"], &["--out", "runs/rerun"])]);
    check("inspect", &[
        ("--urdf", H { base: &["inspect"], a: &["--urdf", "urdf/two_link.urdf"], b: &["--urdf", "a.urdf"] }),
        ("--tip", H { base: &["inspect", "--urdf", "a.urdf"], a: &[], b: &["--tip", "link2"] }),
        ("--root", H { base: &["inspect", "--urdf", "a.urdf"], a: &[], b: &["--root", "link1"] }),
        ("--nominal", H { base: &["inspect", "--urdf", "urdf/two_link_payload.urdf"], a: &[], b: &["--nominal", "urdf/two_link.urdf"] }),
        ("--preset", H { base: &["inspect", "--urdf", "urdf/two_link_payload.urdf", "--nominal", "auto"], a: &["--preset", "paper"], b: &["--preset", "urdf"] }),
        ("--preset", R { args: &["inspect", "--urdf", "urdf/two_link_payload.urdf", "--preset", "urdf"] }),
        ("--q", H { base: &["inspect", "--urdf", "a.urdf"], a: &[], b: &["--q", "0.1,0.2,0.3"] }),
        ("--qd", H { base: &["inspect", "--urdf", "a.urdf"], a: &[], b: &["--qd", "0.1,0.2,0.3"] }),
        ("--lock", H { base: &["inspect", "--urdf", "a.urdf", "--root", "link1"], a: &[], b: &["--lock", "joint1=0.5"] }),
        ("--json", H { base: &["inspect", "--urdf", "a.urdf"], a: &[], b: &["--json"] }),
    ], &[(&["inspect", "--urdf", "a.urdf"], &["--q", "0,0,0"])]);
    check("layout", &[
        ("--urdf", H { base: &["layout"], a: &["--urdf", "urdf/two_link.urdf"], b: &["--urdf", "a.urdf"] }),
        ("--tip", H { base: &["layout", "--urdf", "a.urdf"], a: &[], b: &["--tip", "link2"] }),
        ("--root", H { base: &["layout", "--urdf", "a.urdf"], a: &[], b: &["--root", "link1"] }),
        ("--out", H { base: &["layout", "--urdf", "a.urdf"], a: &[], b: &["--out", "l.json"] }),
        ("--force", H { base: &["layout", "--urdf", "a.urdf", "--out", "s.toml"], a: &[], b: &["--force"] }),
    ], &[(&["layout", "--urdf", "a.urdf"], &["--out", "armlab-layout.json"])]);
}

/// The comparison leaves out parity's timings, and only them: a flag honoured by timing noise
/// alone would pass the table above (the analytic plant's line kept its number once).
#[test]
fn parity_timings_are_left_out_and_its_numbers_kept() {
    let a = "  analytic RK4 plant: 2.31 us/step\n  substeps   worst |r-1|  us/step\n         2         0.21%   0.9998 0.9979    7.09\n";
    let b = "  analytic RK4 plant: 1.42 us/step\n  substeps   worst |r-1|  us/step\n         2         0.21%   0.9998 0.9979    5.30\n";
    assert_eq!(untimed("parity", a), untimed("parity", b));
    assert!(untimed("parity", a).contains("analytic RK4 plant: <time> us/step"), "{}", untimed("parity", a));
    let c = b.replace("0.9979", "0.9978");
    assert_ne!(untimed("parity", a), untimed("parity", &c));
}
