//! Every flag honoured or refused (ARCHITECTURE.md, "A setting is honoured or refused"): the
//! flags a subcommand's parser accepts but that this command line would not use, each refused
//! by name with what to use instead. The scenario flags are shared by the subcommands that run
//! arms, so each subcommand says here which of them it does not read (compare runs every
//! controller, so `--controller` means nothing to it), and a controller says which gains it
//! does not read (`--pid-kp` under SMC). A flag counts as given when it is on the command line,
//! whatever its value (its default included): a flag's default never changes a run, and a flag
//! given to a command that ignores it is a mistake worth naming. Presentation: no experiment
//! logic here.

use super::args::{Command, ScenarioArgs};
use armlab::scenario::ControllerKind;
use clap::parser::ValueSource;
use clap::ArgMatches;

/// A refused flag: its id in the parser (a field name) and why, with what to use instead.
type Refusal = (&'static str, String);

/// The scenario flags that controller `c` does not read, with why.
pub fn unused_by(c: ControllerKind) -> Vec<Refusal> {
    use ControllerKind::*;
    let name = c.as_str();
    let mut out = Vec::new();
    let not = |flag: &str, who: &str| format!("{name} does not use it ({flag} is for {who})");
    if matches!(c, Ctc | Pid) {
        out.push(("beta", not("--beta", "the sliding-surface controllers: smc, stsmc and the neural ones")));
    }
    if matches!(c, Ctc | Pid | Stsmc) {
        out.push(("k", not("--k", "smc and the neural controllers")));
        out.push(("delta", not("--delta", "smc and the neural controllers")));
    }
    if !c.needs_weights() {
        out.push(("weights", not("--weights", "the neural controllers: nnsmc and the annsmc family")));
        out.push(("hidden", not("--hidden", "the neural controllers: nnsmc and the annsmc family")));
    }
    if !matches!(c, Annsmc | AnnsmcLiteral | AnnsmcUntrained | AnnsmcPrintedBounds) {
        let why = if c == AnnsmcWkOnly { format!("{name} fixes eta2 = 0: only the output layer adapts") } else { not("--eta2", "the annsmc family") };
        out.push(("eta2", why));
    }
    if c != Ctc {
        out.push(("ctc_omega", not("--ctc-omega", "ctc")));
    }
    if c != Pid {
        for f in ["pid_kp", "pid_ki", "pid_kd"] {
            out.push((f, not(&format!("--{}", f.replace('_', "-")), "pid")));
        }
    }
    if c != Stsmc {
        out.push(("stsmc_l", not("--stsmc-l", "stsmc")));
    }
    out
}

/// What a command that writes no log refuses: the flags only a log reads.
fn log_only(why: &str) -> Vec<Refusal> {
    vec![
        ("log_every", format!("{why}: --log-every spaces the log's samples (the measures use every step)")),
        ("package_paths", format!("{why}: --package-path finds meshes for the log's 3D view")),
    ]
}

/// The given `--hidden` next to `--weights`: the network's width is the file's.
fn hidden_with_weights(s: &ScenarioArgs) -> Vec<Refusal> {
    match &s.weights {
        Some(w) => vec![("hidden", format!("the network's width is that of the weights file {} (drop --hidden, or --weights to train anew)", w.display()))],
        None => Vec::new(),
    }
}

/// The scenario's controller as a command line would run it: `--controller`, else the
/// scenario file's, else the default (`parity` defaults to SMC).
fn controller_of(s: &ScenarioArgs) -> ControllerKind {
    s.controller.or_else(|| s.scenario.as_ref().and_then(|p| armlab::Scenario::from_toml_file(p).ok()).map(|x| x.controller)).unwrap_or_default()
}

/// The flags `command` refuses on this command line.
pub fn refused(command: &Command) -> Vec<Refusal> {
    let mut out = Vec::new();
    match command {
        Command::Run(a) => {
            out.extend(unused_by(controller_of(&a.scenario)));
            out.extend(hidden_with_weights(&a.scenario));
            if a.no_log && !a.live {
                out.extend(log_only("--no-log writes no log"));
                out.push(("out", "--no-log writes no log (drop one of --out and --no-log)".into()));
            }
            if !a.live {
                for f in ["port", "rate", "live_hz", "live_exit"] {
                    out.push((f, format!("--{} sets the live view, which runs only with --live", f.replace('_', "-"))));
                }
            }
        }
        Command::Compare(a) => {
            out.push(("controller", "compare runs every controller (use `armlab run --controller C` for one)".into()));
            out.push(("seed", "compare runs the evaluation seeds 1..=N of --seeds N (use `armlab run --seed K` for one seed)".into()));
            out.extend(hidden_with_weights(&a.scenario));
            if a.no_logs {
                out.extend(log_only("--no-logs writes no logs"));
            }
        }
        Command::Sweep(a) => {
            out.push(("controller", "a sweep runs the controllers of --controllers C1 C2 ... (default: the paper's four)".into()));
            out.push(("seed", "a sweep runs the evaluation seeds 1..=N of --seeds N".into()));
            if !a.logs {
                out.extend(log_only("a sweep writes no logs without --logs"));
            }
            // A gain that none of the sweep's controllers reads.
            let cs: Vec<ControllerKind> = if a.controllers.is_empty() { ControllerKind::PAPER.to_vec() } else { a.controllers.clone() };
            let unused: Vec<Vec<Refusal>> = cs.iter().map(|c| unused_by(*c)).collect();
            let names: Vec<&str> = cs.iter().map(|c| c.as_str()).collect();
            for (id, _) in unused.first().cloned().unwrap_or_default() {
                if id != "weights" && unused.iter().all(|u| u.iter().any(|(f, _)| *f == id)) {
                    out.push((id, format!("none of the sweep's controllers ({}) uses it", names.join(", "))));
                }
            }
        }
        Command::Train(_) => {
            out.push(("controller", "training always runs NNSMC, the offline stage of CONTROL.md section 6".into()));
            out.push(("weights", "train writes a weights file (--out), it reads none".into()));
            out.extend(unused_by(ControllerKind::Nnsmc).into_iter().filter(|(f, _)| *f != "weights" && *f != "hidden"));
            out.extend(log_only("train writes no log"));
        }
        Command::Bench(_) => {
            out.push(("controller", "bench measures ANNSMC's closed loop, whatever the scenario's controller".into()));
            out.push(("weights", "bench runs ANNSMC on a random network of the scenario's width (--hidden)".into()));
            out.extend(unused_by(ControllerKind::Annsmc).into_iter().filter(|(f, _)| *f != "weights" && *f != "hidden"));
        }
        Command::Parity(a) => {
            out.push(("plant", "parity runs both plants, the analytic twin and the engine".into()));
            let c = controller_of(&a.scenario);
            out.extend(unused_by(c).into_iter().filter(|(f, _)| *f != "weights" && *f != "hidden"));
            out.push(("weights", "parity compares plants under a model-based law (smc, ctc, stsmc or pid), with no network".into()));
            out.push(("hidden", "parity compares plants under a model-based law (smc, ctc, stsmc or pid), with no network".into()));
            out.extend(log_only("parity writes no log"));
        }
        Command::Inspect(a) => {
            if a.nominal.is_none() {
                out.push(("preset", "inspect shows a preset's nominal model only with --nominal (e.g. --nominal auto)".into()));
            }
        }
        Command::Merge(_) | Command::Plot(_) | Command::Rerun(_) | Command::Layout(_) => {}
    }
    out
}

/// The scenario file of `s` (`--scenario`) as a TOML table: `None` without one, or when it
/// does not parse (reading it later says why).
fn scenario_file_table(s: &ScenarioArgs) -> Option<toml::Table> {
    std::fs::read_to_string(s.scenario.as_ref()?).ok()?.parse::<toml::Table>().ok()
}

/// The top-level keys of the scenario file of `s`, empty without one.
pub fn scenario_file_keys(s: &ScenarioArgs) -> Vec<String> {
    scenario_file_table(s).map_or_else(Vec::new, |t| t.keys().cloned().collect())
}

/// The top-level keys of the scenario file of `s` whose values are not the defaults' (a file
/// written by armlab, `parity --write` or a report's resolved scenario, records every field;
/// `controller = "smc"` or `seed = 1` there asks for nothing).
fn scenario_file_changed_keys(s: &ScenarioArgs) -> Vec<String> {
    let Some(table) = scenario_file_table(s) else { return Vec::new() };
    let defaults = toml::Table::try_from(armlab::Scenario::default()).unwrap_or_default();
    table.into_iter().filter(|(k, v)| defaults.get(k) != Some(v)).map(|(k, _)| k).collect()
}

/// The scenario file's fields that `command` does not use, refused like its flags: a
/// comparison and a sweep run every controller (or `--controllers`) on the seeds 1..=N, so a
/// file's `controller` or `seed` would be ignored; so would `controller` in `train` and `bench`.
/// A subcommand's scenario-file refusals: its scenario arguments, its name, and each refused
/// field with why.
type FileRefusals<'a> = (&'a ScenarioArgs, &'static str, Vec<(&'static str, &'static str)>);

fn file_refusals(command: &Command) -> Option<FileRefusals<'_>> {
    let (s, name, fields) = match command {
        Command::Compare(a) => (&a.scenario, "compare", vec![("controller", "compare runs every controller"), ("seed", "compare runs the evaluation seeds 1..=N of --seeds N")]),
        Command::Sweep(a) => (&a.scenario, "sweep", vec![("controller", "a sweep runs the controllers of --controllers"), ("seed", "a sweep runs the evaluation seeds 1..=N of --seeds N")]),
        Command::Train(a) => (&a.scenario, "train", vec![("controller", "training always runs NNSMC")]),
        Command::Bench(a) => (&a.scenario, "bench", vec![("controller", "bench measures ANNSMC's closed loop")]),
        _ => return None,
    };
    Some((s, name, fields))
}

/// The first flag given on the command line (`matches`, the subcommand's) that `command`
/// refuses, as an error that names it; `name` is the subcommand's.
pub fn check(command: &Command, name: &str, matches: &ArgMatches) -> anyhow::Result<()> {
    for (id, why) in refused(command) {
        let given = matches.try_contains_id(id).unwrap_or(false) && matches.value_source(id) == Some(ValueSource::CommandLine);
        if given {
            anyhow::bail!("armlab {name}: {} is refused: {why}", flag_name(id));
        }
    }
    if let Some((s, command_name, fields)) = file_refusals(command) {
        let keys = scenario_file_changed_keys(s);
        if let (Some(path), Some((field, why))) = (&s.scenario, fields.iter().find(|(f, _)| keys.iter().any(|k| k == f))) {
            anyhow::bail!("armlab {command_name}: --scenario {}: its `{field}` is refused: {why} (remove it from the file)", path.display());
        }
    }
    Ok(())
}

/// The flag of a parser id, as the user typed it.
fn flag_name(id: &str) -> String {
    match id {
        "package_paths" => "--package-path".into(),
        "locks" => "--lock".into(),
        _ => format!("--{}", id.replace('_', "-")),
    }
}
