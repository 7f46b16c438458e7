//! Every shell command in README.md and docs/*.md, run as written from a fresh copy of the
//! repository, so that none of them can rot.
//!
//! - **Which commands.** Every line of a fenced code block labelled `sh`, `bash`, `shell` or
//!   `console` (there only the `$ ` lines), and of an unlabelled block whose lines start with a
//!   command (`armlab`, `cargo`, `mkdir`, ...); a line ending in `\` continues on the next.
//!   Blocks labelled otherwise (`toml`, `rust`, `text`) are not commands. Inline `code` in the
//!   prose is a synopsis or a reference: what a reader is meant to type is in a block.
//! - **A fresh copy.** Each document gets its own copy of the repository's files (those git
//!   tracks, plus new ones it does not ignore: no `target/`, no `runs/`), and its commands run
//!   there in document order, each in its own `bash -e -o pipefail -c`, so a command can use the
//!   files an earlier one wrote.
//! - **Nothing recompiles.** `cargo run --release -- ARGS` and `armlab ARGS` run the binary this
//!   test was built with (`CARGO_BIN_EXE_armlab`, as `armlab` on `PATH`);
//!   `cargo run --release --example NAME -- ARGS` runs the example binary `cargo test` built
//!   beside it. Any other `cargo` command must be in [`SKIPPED`] with its reason.
//! - **Long commands** run with a shorter `--duration`: [`SHORTER`], each entry saying why.
//! - **Slurm commands** (sbatch, srun, squeue, and the build they need) are skipped here: the
//!   Slurm CI test, `ci/slurm-test.sh`, runs them as written on a real scheduler, and this test
//!   checks that each one skipped is a line of that script.
//!
//! A command that exits non-zero fails the test, naming the document, the line and the
//! command's stderr. An entry of [`SHORTER`] or [`SKIPPED`] that no longer matches a command
//! fails it too. The test prints what it ran and skipped, and why (`--nocapture` to see it).

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Commands run with a shorter duration: (document, the command as written, what runs instead,
/// why). Matched after joining continuation lines, dropping the trailing comment and collapsing
/// blanks.
const SHORTER: &[(&str, &str, Rewrite, &str)] = &[
    (
        "docs/paper.md",
        "cargo run --release",
        Rewrite::Replace("armlab compare --seeds 3 --out runs --force --duration 2"),
        "the comparison (bare `armlab` is `armlab compare --seeds 3 --out runs --force`, docs/cli.md) with 2 s runs: \
         this chapter only reads its logs and its report; README.md's copy runs it as written, at 20 s",
    ),
    (
        "docs/paper.md",
        "armlab compare --seeds 10 --no-logs --no-figures --out runs/seeds10",
        Rewrite::Append(" --duration 2"),
        "100 runs of 20 s and a training of 5 episodes of 20 s",
    ),
    (
        "docs/sweeps.md",
        "armlab sweep --urdfs urdf/two_link.urdf urdf/two_link_heavy2.urdf --seeds 20 --out runs/study",
        Rewrite::Append(" --duration 2"),
        "160 runs of 20 s and two trainings",
    ),
    (
        "docs/arms.md",
        "armlab compare --urdf urdf/arms/panda.urdf --seeds 3 --out runs/panda",
        Rewrite::Append(" --duration 2"),
        "30 runs of 20 s at 7 joints with their logs, and a training",
    ),
    (
        "docs/arms.md",
        "armlab sweep --urdf urdf/two_link.urdf urdf/arms/three_link.urdf --controllers smc annsmc --seeds 5 --out runs/sweep-two-three",
        Rewrite::Append(" --duration 2"),
        "20 runs of 20 s and two trainings",
    ),
    (
        "docs/arms.md",
        "armlab parity --urdf urdf/arms/ur5.urdf --write runs/ur5-engine.toml",
        Rewrite::Append(" --duration 2"),
        "18 closed loops of 20 s at 6 joints (6 engines and the analytic twin, 3 seeds)",
    ),
];

/// Commands not run here: (document, the command as written, why).
const SKIPPED: &[(&str, &str, Skip)] = &[
    (
        "docs/python.md",
        "python3 -m venv .venv",
        Skip::Other("the Python binding's install: .ci/run's Python step makes a fresh venv the same way"),
    ),
    (
        "docs/python.md",
        ".venv/bin/pip install \"./python[gym]\"",
        Skip::Other("compiles the crate again for the wheel (minutes): .ci/run's Python step runs `pip install ./python[test]` and the package's tests"),
    ),
    (
        "docs/plant.md",
        "python python/tools/against_mujoco.py urdf/arms/ur5.urdf urdf/arms/panda.urdf",
        Skip::Other(MUJOCO_SKIP),
    ),
    (
        "docs/plant.md",
        "python python/tools/against_mujoco.py --duration 5 --dt 1e-4 urdf/arms/ur5.urdf urdf/arms/panda.urdf",
        Skip::Other(MUJOCO_SKIP),
    ),
    (
        "docs/plant.md",
        "python python/tools/against_mujoco.py --duration 5 --integrator rk4 urdf/arms/ur5.urdf urdf/arms/panda.urdf",
        Skip::Other(MUJOCO_SKIP),
    ),
    (
        "docs/plant.md",
        "python python/tools/against_mujoco.py --friction both urdf/arms/three_link.urdf urdf/two_link_high_friction.urdf",
        Skip::Other(MUJOCO_SKIP),
    ),
    (
        "README.md",
        "cargo test --release",
        Skip::Other("the test suite itself: this test is one of its tests (it would run itself)"),
    ),
    (
        "docs/sweeps.md",
        "cargo build --release",
        Skip::Slurm("builds target/release/armlab for the Slurm jobs (in a fresh copy it would compile armlab from scratch)"),
    ),
    ("docs/sweeps.md", "jid=$(sbatch --parsable examples/slurm/study.sbatch)", Skip::Slurm("submits the job array")),
    ("docs/sweeps.md", "sbatch --dependency=afterany:$jid examples/slurm/merge.sbatch", Skip::Slurm("submits the merge job")),
];

#[derive(Clone, Copy)]
enum Rewrite {
    /// Run this instead.
    Replace(&'static str),
    /// Run the command with this appended.
    Append(&'static str),
}

#[derive(Clone, Copy)]
enum Skip {
    /// Needs the scheduler: ci/slurm-test.sh runs it, as written.
    Slurm(&'static str),
    /// Not run, for this reason.
    Other(&'static str),
}

/// Why a MuJoCo comparison is not run here.
const MUJOCO_SKIP: &str = "needs the Python package and MuJoCo: .ci/run's Python step installs them (`pip install ./python[test]`) and python/tests/test_against_mujoco.py runs the same comparison";

/// Why a Slurm command is skipped.
const SLURM_SKIP: &str = "needs the Slurm scheduler, run as written by ci/slurm-test.sh (step 6)";

/// The words a command in an unlabelled block starts with.
const COMMAND_WORDS: &[&str] = &["armlab", "cargo", "mkdir", "cd", "sbatch", "srun", "squeue", "bash", "sh", "sudo", "export", "rm", "cp", "ls", "cat"];

/// How long one command may take before the test gives up on it (a hang, not a slow machine).
const COMMAND_CAP: Duration = Duration::from_secs(600);

/// A command found in a document.
#[derive(Clone, Debug)]
struct DocCommand {
    /// The document, relative to the repository ("README.md", "docs/cli.md").
    doc: String,
    /// Line of the document where the command starts (1-based).
    line: usize,
    /// The command: continuation lines joined, trailing comment dropped, blanks collapsed.
    text: String,
}

/// Drops a trailing shell comment (a `#` outside quotes, at the start or after a blank).
fn strip_comment(line: &str) -> &str {
    let (mut single, mut double) = (false, false);
    let mut prev = ' ';
    for (i, c) in line.char_indices() {
        match c {
            '\'' if !double => single = !single,
            '"' if !single => double = !double,
            '#' if !single && !double && prev.is_whitespace() => return &line[..i],
            _ => {}
        }
        prev = c;
    }
    line
}

fn normalize(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The commands of one Markdown document, in order.
fn commands_in(doc: &str, text: &str) -> Vec<DocCommand> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let opener = lines[i].trim_start();
        if !opener.starts_with("```") {
            i += 1;
            continue;
        }
        let indent = lines[i].len() - opener.len();
        let lang = opener.trim_start_matches('`').split_whitespace().next().unwrap_or("").to_lowercase();
        let start = i + 1;
        let mut end = start;
        while end < lines.len() && !lines[end].trim_start().starts_with("```") {
            end += 1;
        }
        assert!(end < lines.len(), "{doc}:{}: a code block that never closes", i + 1);
        let body: Vec<(usize, &str)> = (start..end).map(|k| (k + 1, lines[k].get(indent..).unwrap_or(lines[k].trim_start()))).collect();
        i = end + 1;
        let console = lang == "console";
        let is_shell = match lang.as_str() {
            "sh" | "bash" | "shell" | "console" | "zsh" => true,
            "" => body.iter().any(|(_, l)| {
                let mut w = l.split_whitespace();
                matches!((w.next(), w.next()), (Some(first), second) if COMMAND_WORDS.contains(&first) && !second.is_some_and(|s| s.ends_with(':')))
            }),
            _ => false,
        };
        if !is_shell {
            continue;
        }
        let mut k = 0;
        while k < body.len() {
            let (line_no, raw) = body[k];
            k += 1;
            let mut l = raw.trim();
            if console {
                match l.strip_prefix("$ ") {
                    Some(rest) => l = rest,
                    None => continue, // output
                }
            }
            let mut joined = String::new();
            let mut cur = l.to_string();
            while cur.trim_end().ends_with('\\') && k < body.len() {
                let t = cur.trim_end();
                joined.push_str(&t[..t.len() - 1]);
                joined.push(' ');
                cur = body[k].1.trim().to_string();
                k += 1;
            }
            joined.push_str(&cur);
            let cmd = normalize(strip_comment(&joined));
            if !cmd.is_empty() {
                out.push(DocCommand { doc: doc.to_string(), line: line_no, text: cmd });
            }
        }
    }
    out
}

/// The repository's files as a fresh clone has them: tracked, plus new files git does not
/// ignore (so a chapter not yet committed is tested too); without git, every file except
/// `.git/`, `target/`, `runs/`.
fn repository_files(root: &Path) -> Vec<PathBuf> {
    let git = Command::new("git").arg("-C").arg(root).args(["ls-files", "-z", "--cached", "--others", "--exclude-standard"]).output();
    if let Ok(o) = git
        && o.status.success()
    {
        return o
            .stdout
            .split(|&b| b == 0)
            .filter(|p| !p.is_empty())
            .map(|p| PathBuf::from(String::from_utf8(p.to_vec()).expect("UTF-8 path")))
            .filter(|p| root.join(p).is_file())
            .collect();
    }
    fn walk(root: &Path, rel: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(root.join(rel)).unwrap() {
            let e = e.unwrap();
            let r = rel.join(e.file_name());
            if rel.as_os_str().is_empty() && matches!(e.file_name().to_str(), Some(".git" | "target" | "runs")) {
                continue;
            }
            if e.file_type().unwrap().is_dir() {
                walk(root, &r, out);
            } else {
                out.push(r);
            }
        }
    }
    let mut out = Vec::new();
    walk(root, Path::new(""), &mut out);
    out
}

fn copy_repository(root: &Path, files: &[PathBuf], to: &Path) {
    for f in files {
        let dst = to.join(f);
        std::fs::create_dir_all(dst.parent().unwrap()).unwrap();
        std::fs::copy(root.join(f), &dst).unwrap_or_else(|e| panic!("copying {}: {e}", f.display()));
    }
}

/// What the test does with one command.
enum Plan {
    Run { shell: String, note: Option<&'static str> },
    Skip(String),
}

fn plan(c: &DocCommand, examples: &Path, used_shorter: &mut [bool], used_skipped: &mut [bool]) -> Result<Plan, String> {
    if let Some(k) = SKIPPED.iter().position(|(d, t, _)| *d == c.doc && normalize(t) == c.text) {
        used_skipped[k] = true;
        return Ok(Plan::Skip(match SKIPPED[k].2 {
            Skip::Slurm(why) => format!("{SLURM_SKIP}: {why}"),
            Skip::Other(why) => why.to_string(),
        }));
    }
    let words: Vec<&str> = c.text.split(' ').collect();
    // A word as the shell would start it: `jid=$(sbatch` starts sbatch.
    let starts = |w: &&str| w.rsplit(|ch| "($=`;|&".contains(ch)).next().map(|w| matches!(w, "sbatch" | "srun" | "squeue" | "scancel" | "salloc")).unwrap_or(false);
    if words.iter().any(starts) {
        return Err("needs Slurm: add it to SKIPPED (Skip::Slurm) and run it in ci/slurm-test.sh".into());
    }
    let mut note = None;
    let mut text = c.text.clone();
    if let Some(k) = SHORTER.iter().position(|(d, t, _, _)| *d == c.doc && normalize(t) == c.text) {
        used_shorter[k] = true;
        let (_, _, rewrite, why) = SHORTER[k];
        text = match rewrite {
            Rewrite::Replace(r) => r.to_string(),
            Rewrite::Append(a) => format!("{text}{a}"),
        };
        note = Some(why);
    }
    // cargo -> the binaries already built.
    let shell = if let Some(rest) = text.strip_prefix("cargo run --release --example ") {
        let (name, args) = rest.split_once(' ').unwrap_or((rest, ""));
        let args = args.strip_prefix("-- ").or_else(|| (args == "--").then_some("")).unwrap_or(args);
        let bin = examples.join(name);
        let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples").join(format!("{name}.rs"));
        if !source.is_file() {
            // A documented example that is not in the repository fails, it is never skipped.
            return Err(format!("it names the example '{name}', and {} does not exist", source.display()));
        }
        if !bin.is_file() {
            return Ok(Plan::Skip(format!(
                "the example binary {} is not built (cargo builds the examples for a whole `cargo test --release`, not for `--test docs_commands` alone)",
                bin.display()
            )));
        }
        format!("{} {args}", bin.display()).trim_end().to_string()
    } else if text == "cargo run --release" || text == "cargo run --release --" {
        "armlab".to_string()
    } else if let Some(args) = text.strip_prefix("cargo run --release -- ") {
        format!("armlab {args}")
    } else {
        text
    };
    if shell.split(' ').any(|w| w == "cargo") {
        return Err("a cargo command that would compile in the fresh copy: map it to a built binary here, or add it to SKIPPED with the reason".into());
    }
    Ok(Plan::Run { shell, note })
}

struct Outcome {
    doc: String,
    lines: Vec<String>,
    failures: Vec<String>,
    ran: usize,
    shortened: usize,
    skipped: Vec<String>,
}

/// Runs one document's commands in document order in a fresh copy under `work`.
fn run_document(root: &Path, files: &[PathBuf], work: &Path, path_var: &str, cmds: &[(DocCommand, Plan)]) -> Outcome {
    let doc = cmds[0].0.doc.clone();
    let copy = work.join(doc.replace(['/', '.'], "_"));
    copy_repository(root, files, &copy);
    let mut o = Outcome { doc: doc.clone(), lines: Vec::new(), failures: Vec::new(), ran: 0, shortened: 0, skipped: Vec::new() };
    for (n, (c, p)) in cmds.iter().enumerate() {
        let (shell, note) = match p {
            Plan::Skip(why) => {
                o.lines.push(format!("  skip {}:{}  {}\n       because: {why}", c.doc, c.line, c.text));
                o.skipped.push(why.clone());
                continue;
            }
            Plan::Run { shell, note } => (shell, note),
        };
        let out_path = work.join(format!("{}-{n}.out", doc.replace(['/', '.'], "_")));
        let err_path = work.join(format!("{}-{n}.err", doc.replace(['/', '.'], "_")));
        let t = Instant::now();
        let mut child = Command::new("bash")
            .args(["-e", "-o", "pipefail", "-c", shell])
            .current_dir(&copy)
            .env("PATH", path_var)
            .stdin(Stdio::null())
            .stdout(std::fs::File::create(&out_path).unwrap())
            .stderr(std::fs::File::create(&err_path).unwrap())
            .spawn()
            .expect("bash");
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break Some(s);
            }
            if t.elapsed() > COMMAND_CAP {
                child.kill().ok();
                child.wait().ok();
                break None;
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let secs = t.elapsed().as_secs_f64();
        o.ran += 1;
        let shown = if shell == &c.text { String::new() } else { format!("\n       ran: {shell}") };
        let why = note.map(|w| {
            o.shortened += 1;
            format!("\n       shorter, because: {w}")
        });
        o.lines.push(format!("  ran  {}:{}  {}  ({secs:.1} s){shown}{}", c.doc, c.line, c.text, why.unwrap_or_default()));
        let ok = status.is_some_and(|s| s.success());
        if !ok {
            let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
            let tail: Vec<&str> = stderr.lines().rev().take(40).collect::<Vec<_>>().into_iter().rev().collect();
            let how = match status {
                None => format!("did not finish within {} s (killed)", COMMAND_CAP.as_secs()),
                Some(s) => format!("exited with {}", s.code().map_or("a signal".into(), |c| c.to_string())),
            };
            o.failures.push(format!("{}:{}: `{}` {how}{shown}\n--- its stderr:\n{}", c.doc, c.line, c.text, tail.join("\n")));
        }
    }
    o
}

#[test]
fn every_documented_command_runs_from_a_fresh_copy() {
    let t0 = Instant::now();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let armlab = Path::new(env!("CARGO_BIN_EXE_armlab"));
    let examples = armlab.parent().unwrap().join("examples");

    // The documents: README.md and every docs/*.md.
    let mut docs = vec!["README.md".to_string()];
    let mut chapters: Vec<String> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    chapters.sort();
    docs.extend(chapters);

    let mut used_shorter = vec![false; SHORTER.len()];
    let mut used_skipped = vec![false; SKIPPED.len()];
    let mut problems = Vec::new();
    let mut per_doc: Vec<Vec<(DocCommand, Plan)>> = Vec::new();
    let mut found = 0;
    for d in &docs {
        let text = std::fs::read_to_string(root.join(d)).unwrap();
        let mut planned = Vec::new();
        for c in commands_in(d, &text) {
            found += 1;
            match plan(&c, &examples, &mut used_shorter, &mut used_skipped) {
                Ok(p) => planned.push((c, p)),
                Err(e) => problems.push(format!("{}:{}: `{}`: {e}", c.doc, c.line, c.text)),
            }
        }
        if !planned.is_empty() {
            per_doc.push(planned);
        }
    }
    for (k, used) in used_shorter.iter().enumerate() {
        if !used {
            problems.push(format!("SHORTER names `{}` in {}, which no longer has that command", SHORTER[k].1, SHORTER[k].0));
        }
    }
    for (k, used) in used_skipped.iter().enumerate() {
        if !used {
            problems.push(format!("SKIPPED names `{}` in {}, which no longer has that command", SKIPPED[k].1, SKIPPED[k].0));
        }
    }
    // Each command skipped for Slurm is run, as written, by the Slurm CI test.
    let slurm_test = std::fs::read_to_string(root.join("ci/slurm-test.sh")).unwrap();
    let script_lines: Vec<String> = slurm_test.lines().map(|l| normalize(strip_comment(l))).collect();
    for (doc, cmd, why) in SKIPPED {
        if matches!(why, Skip::Slurm(_)) && !script_lines.iter().any(|l| *l == normalize(cmd)) {
            problems.push(format!("{doc}: `{cmd}` is skipped for Slurm, but ci/slurm-test.sh has no such line: run it there as written"));
        }
    }
    assert!(problems.is_empty(), "documented commands this test cannot run as they stand:\n{}", problems.join("\n"));

    // The fresh copies, and `armlab` on PATH as the binary this test was built with.
    // Removed at the end when every command passed; kept (the guard skips its removal on a
    // panic) for a look when one failed.
    let work = Scratch::new("docs-commands");
    let bin = work.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    std::os::unix::fs::symlink(armlab, bin.join("armlab")).unwrap();
    let path_var = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let files = repository_files(root);
    assert!(files.iter().any(|f| f == Path::new("Cargo.toml")), "the repository's file list has no Cargo.toml");
    assert!(!files.iter().any(|f| f.starts_with("target") || f.starts_with("runs")), "the fresh copy would hold target/ or runs/");

    // Two documents at a time (each in order, in its own copy), longest first.
    let weight = |cmds: &Vec<(DocCommand, Plan)>| cmds.iter().filter(|(_, p)| matches!(p, Plan::Run { .. })).count();
    let mut order: Vec<usize> = (0..per_doc.len()).collect();
    order.sort_by_key(|&k| std::cmp::Reverse((per_doc[k][0].0.doc == "docs/paper.md", per_doc[k][0].0.doc == "README.md", weight(&per_doc[k]))));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let outcomes = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some(&k) = order.get(i) else { break };
                    let o = run_document(root, &files, &work, &path_var, &per_doc[k]);
                    outcomes.lock().unwrap().push(o);
                }
            });
        }
    });
    let mut outcomes = outcomes.into_inner().unwrap();
    outcomes.sort_by_key(|o| docs.iter().position(|d| *d == o.doc));

    let ran: usize = outcomes.iter().map(|o| o.ran).sum();
    let shortened: usize = outcomes.iter().map(|o| o.shortened).sum();
    let skipped: Vec<&String> = outcomes.iter().flat_map(|o| &o.skipped).collect();
    let slurm = skipped.iter().filter(|w| w.starts_with(SLURM_SKIP)).count();
    for o in &outcomes {
        println!("{}:", o.doc);
        for l in &o.lines {
            println!("{l}");
        }
    }
    println!(
        "docs_commands: {found} commands in {} documents: ran {ran} ({shortened} with a shorter duration), skipped {} ({slurm} {SLURM_SKIP}; {}), in {:.1} s",
        docs.len(),
        skipped.len(),
        skipped.iter().filter(|w| !w.starts_with(SLURM_SKIP)).map(|w| format!("1 {w}")).collect::<Vec<_>>().join("; "),
        t0.elapsed().as_secs_f64()
    );
    let failures: Vec<&String> = outcomes.iter().flat_map(|o| &o.failures).collect();
    if failures.is_empty() {
        std::fs::remove_dir_all(&work).ok();
    }
    assert!(
        failures.is_empty(),
        "{} documented command(s) failed from a fresh copy of the repository (the copies are kept in {}):\n\n{}",
        failures.len(),
        work.display(),
        failures.iter().map(|f| f.as_str()).collect::<Vec<_>>().join("\n\n")
    );
}
