//! The subcommands: each parses nothing and decides nothing; it calls the library and prints
//! what came back.

use super::args::*;
use super::progress::Progress;
use anyhow::{bail, Context};
use armlab::run::{LogOptions, RunReport};
use armlab::scenario::{ControllerKind, Scenario};

pub fn cmd_layout(a: &LayoutArgs) -> anyhow::Result<bool> {
    let arm = armlab::arm::Arm::load_rooted(&a.urdf, a.root.as_deref(), a.tip.as_deref(), &[])?;
    armlab::log::check_output_path(&a.out, a.force)?;
    let text = if arm.is_paper_family() { armlab::log::LAYOUT_JSON.to_string() } else { serde_json::to_string_pretty(&armlab::log::layout::layout(arm.dof(), true, false, &armlab::log::layout::Framing::of(&arm.kinematics(), &vec![0.0; arm.dof()])))? + "\n" };
    std::fs::write(&a.out, text).with_context(|| format!("{}: writing the layout", a.out.display()))?;
    println!("{}: layout for {} ({} joints); import it in Foxglove with Layouts -> Import from file", a.out.display(), a.urdf.display(), arm.dof());
    Ok(true)
}

/// The first-run parity check of the run's arm configuration (`parity::first_run`): a line on
/// stderr when it ran now, and the warning (for the report) when parity is missed or was not
/// checked.
fn first_run_parity(s: &armlab::Scenario) -> Option<String> {
    use armlab::parity::first_run::{cache_dir, check, FirstRun};
    let found = check(s, cache_dir().as_deref());
    if let FirstRun::Checked { verdict, cached: false, file } = &found {
        let worst = verdict.worst().map(|(_, r)| (r - 1.0).abs());
        let found = worst.map_or("the engine's closed loop stopped early".to_string(), |w| format!("worst joint {:.2}% off the analytic plant", 100.0 * w));
        let at = file.as_ref().map_or("not cached: the cache folder could not be written".to_string(), |f| format!("cached in {}", f.display()));
        eprintln!("armlab: first run of this arm configuration: engine parity checked under SMC, {found} ({at})");
    }
    found.warning(s)
}

/// The header of a run of `s` (what it chose, before it runs), each line indented by two,
/// with its identity line unless `identity` is false (`run`, which may train its network
/// first, prints that once the weights file exists); returns `s` resolved.
fn print_header_with(s: &Scenario, identity: bool) -> anyhow::Result<armlab::run::Setup> {
    let setup = armlab::run::Setup::from_scenario(s)?;
    for line in armlab::header::header(&setup, s).lines() {
        println!("  {line}");
    }
    if identity {
        println!("  {}", armlab::header::identity_line(&setup));
    }
    Ok(setup)
}

fn print_header(s: &Scenario) -> anyhow::Result<()> {
    print_header_with(s, true).map(|_| ())
}

fn print_report(r: &RunReport) {
    let m = &r.metrics;
    let joints = m.ise.len();
    let header: String = (1..=joints).map(|j| format!(" {:>12}", format!("joint {j}"))).collect();
    println!("  {:<26}{header}", "measure");
    let row = |name: &str, v: &[f64]| println!("  {:<26}{}", name, v.iter().map(|x| format!(" {x:>12.6}")).collect::<String>());
    row("ISE (rad^2 s)", &m.ise);
    // A joint that never settled is `> T`, not a settling time of T.
    let settle: String = m
        .settle_s
        .iter()
        .zip(&m.settled)
        .map(|(t, ok)| format!(" {:>12}", if *ok { format!("{t:.6}") } else { armlab::metrics::never_settled_text(r.duration_s, 1, 1) }))
        .collect();
    println!("  {:<26}{settle}", "settling time (s)");
    row("RMS e, second half (rad)", &m.rms_late);
    row(&format!("max |e|, {} (rad)", armlab::metrics::tail_label(m.tail_s, r.duration_s)), &m.max_abs_e_tail);
    row("chattering TV (N m/s)", &m.tv_per_s);
    row("max |tau| (N m)", &m.max_abs_tau);
    row("saturated fraction", &m.saturated_fraction);
    println!("  status: {}{} after {} steps   wall: {:.3} s", r.status, r.failure.as_deref().map(|f| format!(" ({f})")).unwrap_or_default(), r.steps, r.wall_s);
}

pub fn cmd_run(a: &RunArgs) -> anyhow::Result<bool> {
    let mut s = a.scenario.resolve()?;
    let outputs = armlab::outputs::RunOutputs::resolve(&s, a.out.as_deref(), a.no_log, a.metrics.as_deref(), a.force)?;
    println!("armlab run: {} on {} ({} plant), seed {}, {} s at dt = {} s, {} steps", s.controller.as_str(), s.urdf.display(), s.plant.as_str(), s.seed, s.duration, s.dt, s.steps());
    let mut setup = print_header_with(&s, false)?;
    // The header's last word: whether the engine keeps closed-loop parity on this arm.
    let parity = first_run_parity(&s);
    if let Some(w) = &parity {
        eprintln!("armlab: warning: {w}");
    }
    if s.controller.needs_weights() && s.weights.is_none() {
        eprintln!("{} needs network weights and none were given (--weights): training first", s.controller.as_str());
        let n = s.training.episodes;
        let p = Progress::new("run", "training episode", "training", n);
        p.start(&format!("{n} episodes of {} s on {}", s.training.episode_length(s.duration), s.urdf.display()));
        let path = outputs.ensure_weights(&setup, &mut s, &mut |e, loss| p.step(e + 1, n, &format!("loss {loss:.4}")));
        p.finish();
        if let Some(path) = path? {
            eprintln!("  weights: {}", path.display());
        }
        // The scenario now names its weights file: resolved again, once.
        setup = armlab::run::Setup::from_scenario(&s)?;
    }
    println!("  {}", armlab::header::identity_line(&setup));
    let live = super::live::start_live(a)?;
    let live_target = live.clone().map(|l| l as std::sync::Arc<dyn armlab::log::LiveTarget>);
    let mut report = armlab::execute::run_resolved(&setup, &LogOptions { mcap: outputs.mcap.clone(), force: outputs.force, live: live_target, record_tape: false })?.report;
    for n in &report.notices {
        eprintln!("armlab: notice: {n}");
    }
    for w in &report.warnings {
        eprintln!("armlab: warning: {w}");
    }
    report.warnings.extend(parity);
    print_report(&report);
    if let Some(p) = &outputs.mcap {
        println!("  log: {}", p.display());
    }
    if let Some(p) = &outputs.metrics {
        let json = serde_json::to_string_pretty(&report.to_json())?;
        std::fs::write(p, json + "\n").with_context(|| format!("{}: writing metrics", p.display()))?;
        println!("  metrics: {}", p.display());
    }
    if let Some(server) = live
        && !a.live_exit
        && !armlab::interrupt::requested()
    {
        eprintln!("run finished; the live view stays up until Ctrl-C");
        eprintln!("{}", super::live::hold(server));
    }
    Ok(report.ok())
}

pub fn cmd_bench(a: &BenchArgs) -> anyhow::Result<bool> {
    let s = a.scenario.resolve()?;
    println!("armlab bench: {} s runs on {} at dt = {} s ({} steps), {} repeats, {} cores", s.duration, s.urdf.display(), s.dt, s.steps(), a.repeats, rayon::current_num_threads());
    print_header(&s)?;
    // The logged loop's log embeds the arm's meshes (found through --package-path and the
    // folders above the URDF): what it carries is part of what is measured.
    let (meshes, problems) = armlab::run::Setup::from_scenario(&s)?.meshes();
    println!("  meshes in the logged loop's log: {} loaded, {} not found", meshes.len(), problems.len());
    for p in &problems {
        eprintln!("armlab: warning: {p}");
    }
    let b = bar(1, "bench");
    b.set_message("measuring (about a minute)");
    let r = armlab::bench::headline(&s, a.repeats, &std::env::temp_dir())?;
    b.finish_and_clear();
    println!("  {:<52} {:>10} {:>10} {:>10}", "figure", "median", "min", "max");
    for f in &r.figures {
        println!("  {:<52} {:>10.3} {:>10.3} {:>10.3}  {}", f.name, f.median, f.min, f.max, f.unit);
    }
    // What was timed, in numbers: the bench's loop on the scenario as given.
    let all = |v: &[f64]| v.iter().map(|x| format!("{x:.9e}")).collect::<Vec<_>>().join(" / ");
    println!(
        "  the timed loop (annsmc, untrained network): ISE {} rad^2 s, max |e| {} {} rad; its MCAP log {} bytes",
        all(&r.timed.ise),
        armlab::metrics::tail_label(r.timed.tail_s, s.duration),
        all(&r.timed.max_abs_e_tail),
        r.log_bytes
    );
    println!("  targets:");
    for t in &r.targets {
        println!("  {:<52} {:>10.3}  {:<8} {}", t.what, t.value, t.limit, if t.met { "met" } else { "NOT MET" });
    }
    Ok(true)
}

pub fn cmd_parity(a: &ParityArgs) -> anyhow::Result<bool> {
    let mut s = a.scenario.resolve()?;
    // SMC unless the command line or the scenario file names the law.
    if a.scenario.controller.is_none() && !super::refuse::scenario_file_keys(&a.scenario).iter().any(|k| k == "controller") {
        s.controller = ControllerKind::Smc;
    }
    let seeds = armlab::parity::seeds(s.seed, a.seeds)?;
    armlab::parity::validate(&s, &seeds, &a.substeps, a.tolerance)?;
    if let Some(p) = &a.write {
        armlab::log::check_output_path(p, a.force)?;
    }
    print_header(&s)?;
    let b = bar(1, "parity");
    b.set_message(format!("{} closed loops of {} s", (armlab::parity::distinct(&a.substeps).len() + 1) * seeds.len(), s.duration));
    let study = armlab::parity::study(&s, &seeds, &a.substeps, a.tolerance)?;
    b.finish_and_clear();
    let fmt = |v: &[f64], f: &dyn Fn(f64) -> String| v.iter().map(|&x| f(x)).collect::<Vec<_>>().join(" ");
    println!(
        "armlab parity: {} ({} joints), {}, seeds {:?}, {} s at dt = {} s; parity = each joint's ISE within {}% of the analytic plant's at every seed",
        s.urdf.display(),
        study.dof,
        s.controller.as_str().to_uppercase(),
        study.seeds,
        s.duration,
        s.dt,
        armlab::parity::percent(a.tolerance)
    );
    for (seed, ise) in study.seeds.iter().zip(&study.analytic_ise) {
        println!("  analytic RK4 plant, seed {seed}: ISE per joint {} (rad^2 s)", fmt(ise, &|x| format!("{x:.4e}")));
    }
    println!("  analytic RK4 plant: {:.2} us/step", study.analytic_us_per_step);
    println!("  {:>8}  {:>12}  {:<48}  {:<30}  {:>8}", "substeps", "worst |r-1|", "ISE ratio engine/analytic per joint (worst seed)", "open loop vs RK4", "us/step");
    for c in &study.candidates {
        let worst = c.worst(&study.analytic_ise);
        let ratios = match &c.failure {
            Some(f) => format!("stopped early: {f}"),
            None => fmt(&c.ratios(&study.analytic_ise), &|x| format!("{x:.4}")),
        };
        let open = c.open_loop.map_or("(paper family: tests/parity.rs)".to_string(), |o| format!("{:.2e} rad (joint {}, over {:.2} s)", o.max_error, o.joint + 1, o.compared));
        let mark = if worst <= a.tolerance { " " } else { "x" };
        println!("  {:>8}  {:>11.2}%{mark}  {:<48}  {:<30}  {:>8.2}", c.substeps, 100.0 * worst, ratios, open, c.us_per_step);
    }
    println!("  (x: outside the tolerance; us/step are this machine's, noisy: read them as relative costs)");
    match study.chosen() {
        Some(c) => {
            println!(
                "  chosen: {} substep(s), worst {:.2}% (this scenario runs {}); {}",
                c.substeps,
                100.0 * c.worst(&study.analytic_ise),
                study.scenario_substeps(),
                format!("scenario [engine] solver_iterations = {}", c.substeps)
            );
            if let Some(p) = &a.write {
                let text = armlab::parity::scenario_toml(&study, c)?;
                std::fs::write(p, text).with_context(|| format!("{}: writing the scenario", p.display()))?;
                println!("  wrote {}: `armlab run --scenario {}` runs on this engine", p.display(), p.display());
            }
            Ok(true)
        }
        None => {
            if let Some(p) = &a.write {
                println!("  nothing written to {}", p.display());
            }
            bail!(study.why_no_parity())
        }
    }
}

fn bar(len: usize, what: &str) -> indicatif::ProgressBar {
    super::progress::bar(len, what)
}

fn train_with_bar(command: &'static str, s: &Scenario) -> anyhow::Result<armlab::train::WeightsFile> {
    let n = s.training.episodes;
    let p = Progress::new(command, "training episode", "training", n);
    p.start(&format!("{n} episodes of {} s on {}", s.training.episode_length(s.duration), s.urdf.display()));
    let w = armlab::train::train(s, &mut |e, loss| p.step(e + 1, n, &format!("loss {loss:.4}")));
    p.finish();
    Ok(w?)
}

pub fn cmd_train(a: &TrainArgs) -> anyhow::Result<bool> {
    let mut s = a.scenario.resolve()?;
    // --seed S (or the scenario file's `seed`) picks the training seeds (see
    // `TrainingConfig::seeded`).
    if a.scenario.seed.is_some() || super::refuse::scenario_file_keys(&a.scenario).iter().any(|k| k == "seed") {
        s.training = s.training.seeded(s.seed);
    }
    if let Some(v) = a.episodes {
        s.training.episodes = v;
    }
    if let Some(v) = a.learning_rate {
        s.training.learning_rate = v;
    }
    s.validate()?;
    armlab::log::check_output_path(&a.out, a.force)?;
    println!("armlab train: {} episodes of {} s on {}", s.training.episodes, s.training.episode_length(s.duration), s.urdf.display());
    print_header(&s)?;
    // Interrupted before an episode completed, nothing is written, and the error says so.
    let w = train_with_bar("train", &s).with_context(|| format!("{}: no weights written", a.out.display()))?;
    w.save(&a.out, a.force)?;
    if w.provenance.partial {
        println!("armlab train: INTERRUPTED after {} of {} episodes; the weights file is marked partial", w.provenance.loss_per_episode.len(), s.training.episodes);
    }
    println!("armlab train: {} episodes on {} (seeds {:?}), learning rate {}", s.training.episodes, s.urdf.display(), w.provenance.episode_seeds, s.training.learning_rate);
    for (i, l) in w.provenance.loss_per_episode.iter().enumerate() {
        println!("  episode {:>3}: mean |zeta_hat - zeta|^2 = {l:.4}", i + 1);
    }
    println!("  weights: {}", a.out.display());
    Ok(!w.provenance.partial)
}

pub fn cmd_compare(a: &CompareArgs) -> anyhow::Result<bool> {
    let s = a.scenario.resolve()?;
    let Some(file) = &a.arms else { return compare_one(a, s, &a.out) };
    if !a.scenario.urdf.is_empty() {
        bail!("--arms {} and --urdf: give the arms in one place (the study file lists each arm with its options)", file.display());
    }
    // One comparison per arm of the study file, each in its own folder under --out.
    let arms = armlab::sweep::ArmEntry::read_file(file)?;
    let folders: Vec<String> = arms.iter().map(|e| e.folder_name()).collect();
    if let Some(d) = folders.iter().enumerate().find_map(|(i, f)| folders[..i].contains(f).then_some(f)) {
        bail!("{}: two arms would write into {}/{d}: give each a distinct `name`", file.display(), a.out.display());
    }
    // Every folder's reports are checked (or, with --force, cleared) before the first comparison
    // runs, so that a later arm's old reports never stop the study halfway.
    for folder in &folders {
        let d = a.out.join(folder);
        if d.is_dir() {
            armlab::compare::ReportFiles::prepare(&d, a.force)?;
        }
    }
    let mut ok = true;
    for (e, folder) in arms.iter().zip(&folders) {
        println!("== arm {} ({}), into {}", e.label(), e.urdf.display(), a.out.join(folder).display());
        ok &= compare_one(a, e.scenario(&s), &a.out.join(folder))?;
    }
    Ok(ok)
}

/// One comparison: every controller on the arm of `s`, into `out`.
fn compare_one(a: &CompareArgs, s: armlab::Scenario, out: &std::path::Path) -> anyhow::Result<bool> {
    if a.seeds == 0 {
        return Err(armlab::Error::param("seeds", 0, "need at least one evaluation seed").into());
    }
    if a.train_seeds == 0 {
        return Err(armlab::Error::param("train-seeds", 0, "need at least one training seed").into());
    }
    let opts = armlab::compare::CompareOptions {
        logs: !a.no_logs,
        force: a.force,
        figures: !a.no_figures,
        train_seeds: a.train_seeds,
        ..armlab::compare::CompareOptions::new((1..=a.seeds).collect(), out.to_path_buf())
    };
    if !out.is_dir() {
        std::fs::create_dir_all(out).with_context(|| format!("{}: creating output directory", out.display()))?;
    }
    let files = armlab::compare::ReportFiles::prepare(out, a.force)?;
    println!("armlab compare: {} seed(s) of {} s on {} ({} plant)", a.seeds, s.duration, s.urdf.display(), s.plant.as_str());
    print_header(&s)?;
    if let Some(w) = first_run_parity(&s) {
        eprintln!("armlab: warning: {w}");
    }
    let neural = ControllerKind::ALL.iter().filter(|c| c.needs_weights()).count();
    let per_seed = ControllerKind::ALL.len() - neural + neural * a.train_seeds;
    let total = per_seed * a.seeds as usize;
    let training = Progress::new("compare", "training episode", "training", s.training.episodes * a.train_seeds);
    let runs = Progress::new("compare", "run", "runs", total);
    let trains = if a.train_seeds > 1 { format!(", the {neural} with a network x {} training seeds", a.train_seeds) } else { String::new() };
    runs.start(&format!("{total} runs ({} controllers x {} seeds{trains}) of {} s on {}", ControllerKind::ALL.len(), a.seeds, s.duration, s.urdf.display()));
    let progress = |phase: &str, done: usize, total: usize| match phase {
        "training" => training.step(done, total, ""),
        "runs" => runs.step(done, total, ""),
        _ => runs.note(if done == 0 { "drawing figures" } else { "" }),
    };
    // Interrupted before any run completed, no report is written, and the error says so.
    let r = armlab::compare::compare(&s, &opts, &progress);
    training.finish();
    runs.finish();
    let r = r.with_context(|| format!("{}: no report written", out.display()))?;
    let command: Vec<String> = std::env::args().collect();
    let command = if command.len() <= 1 { "cargo run --release".to_string() } else { format!("armlab {}", command[1..].join(" ")) };
    let md = armlab::compare::write_reports(&r, &files, &command)?;
    println!("{md}");
    println!("report: {} and {}; logs: {}", files.md.display(), files.json.display(), if opts.logs { out.join("<controller>-seed<k>.mcap").display().to_string() } else { "none".into() });
    Ok(!r.partial)
}

pub fn cmd_sweep(a: &SweepArgs) -> anyhow::Result<bool> {
    use armlab::sweep::{Action, Shard};
    let base = a.scenario.resolve_base()?;
    if let Some(w) = &base.weights {
        // A sweep trains each plant's network itself (cached by hash, once across shards);
        // ignoring a given file silently would mislead.
        bail!("--weights is refused ({}): a sweep does not take a weights file: it trains each plant's network once and caches it in <out>/cache/ (use `armlab compare --weights` for a fixed network)", w.display());
    }
    let shard = match (&a.shard, &a.shard_index, &a.shard_count) {
        (Some(t), _, _) => Shard::parse(t)?,
        (None, Some(i), Some(n)) => Shard::from_index(i, n, ("--shard-index", "--shard-count"))?,
        _ => Shard::ALL,
    };
    let arms = match &a.arms {
        Some(f) if !a.scenario.urdf.is_empty() => bail!("--arms {} and --urdf: give the arms in one place (the study file lists each arm with its options)", f.display()),
        Some(f) => armlab::sweep::ArmEntry::read_file(f)?,
        None if a.scenario.urdf.is_empty() => vec![armlab::sweep::ArmEntry::plain(&base.urdf)],
        None => a.scenario.urdf.iter().map(armlab::sweep::ArmEntry::plain).collect(),
    };
    let spec = armlab::sweep::SweepSpec {
        arms,
        controllers: if a.controllers.is_empty() { ControllerKind::PAPER.to_vec() } else { a.controllers.clone() },
        seeds: (1..=a.seeds).collect(),
        shard,
        jobs: a.jobs,
        out_dir: a.out.clone(),
        logs: a.logs,
        force: a.force,
        base,
    };
    let b = Progress::new("sweep", "run", "sweep", 0);
    b.start(&format!("shard {}/{} of {} plant(s) x {} controller(s) x {} seed(s) of {} s, into {}", shard.k, shard.n, spec.arms.len(), spec.controllers.len(), a.seeds, spec.base.duration, a.out.display()));
    let start = std::time::Instant::now();
    // Training episodes (of every plant being trained, in parallel) count on the bar first,
    // then the runs; without a terminal, each is a line.
    let trained = std::sync::Mutex::new(std::collections::BTreeMap::<String, (usize, usize)>::new());
    let on_event = |e: armlab::sweep::Event| match e {
        armlab::sweep::Event::Training { arm, episode, episodes, loss } => {
            if b.plain() {
                b.line(&format!("training {arm}: episode {episode} of {episodes} done, loss {loss:.4}"));
            } else if let Ok(mut t) = trained.lock() {
                t.insert(arm.to_string(), (episode, episodes));
                let (done, total) = t.values().fold((0, 0), |(d, n), (e, of)| (d + e, n + of));
                b.step(done, total, &format!("training {arm}: episode {episode}, loss {loss:.4}"));
            }
        }
        armlab::sweep::Event::Ran { done, total } => {
            b.note("");
            b.step(done, total, "")
        }
    };
    // Interrupted before any run completed, no results file is written, and the error says so.
    let r = armlab::sweep::run_shard(&spec, &on_event);
    b.finish();
    let r = r.with_context(|| format!("{}: no results written", a.out.display()))?;
    let failed = r.rows.iter().filter(|r| r.status != "ok").count();
    let s = &r.study;
    if r.action == Action::Skipped {
        println!("armlab sweep: shard {}/{} of study {} is already complete in {}: nothing to run (--force reruns it)", shard.k, shard.n, s.id(), r.csv.display());
    } else {
        println!("armlab sweep: study {}, {} plants x {} controllers x {} seeds, shard {}/{}: {} runs ({failed} failed) in {:.2} s with {} workers; networks: {} trained, {} from the cache{}",
            s.id(), s.plants.len(), s.controllers.len(), s.seeds.len(), shard.k, shard.n, r.rows.len(), start.elapsed().as_secs_f64(),
            if a.jobs == 0 { rayon::current_num_threads() } else { a.jobs }, r.trained, r.cached,
            if r.action == Action::Replaced { "; replaced the earlier file of this shard" } else { "" });
    }
    println!("  rows: {}", r.csv.display());
    match &r.summary_md {
        Some(md) => println!("{md}"),
        None => println!("  (a shard: combine all shards with `armlab merge` for the summary)"),
    }
    Ok(failed == 0)
}

pub fn cmd_merge(a: &MergeArgs) -> anyhow::Result<bool> {
    use armlab::sweep::{FileHeader, Summary};
    let m = armlab::sweep::merge(&a.inputs, a.allow_partial)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("{}: creating output directory", a.out.display()))?;
    let csv = a.out.join("runs.csv");
    // An earlier merge of this study is replaced; another study's files are refused unless --force.
    let ours = a.force || armlab::sweep::own_file(&csv, &m.study, None)?.is_some();
    let summary_force = ours || Summary::study_of(&a.out.join("summary.json")).as_ref() == Some(&m.study);
    for name in ["summary.json", "summary.md"] {
        armlab::log::check_output_path(&a.out.join(name), summary_force)?;
    }
    let header = FileHeader { study: m.study.clone(), shard: None, missing_shards: m.missing_shards.clone() };
    armlab::sweep::write_csv(&csv, &header, &m.rows, ours)?;
    println!("armlab merge: study {}: {} of {} runs from {} file(s) of {} shard(s) -> {}", m.study.id(), m.rows.len(), m.study.len(), m.files.len(), m.shard_count, csv.display());
    if !m.complete() {
        let list: Vec<String> = m.missing_shards.iter().map(|s| format!("{}/{}", s.k, s.n)).collect();
        eprintln!("armlab merge: PARTIAL (--allow-partial): {} of {} runs; missing shards: {}", m.rows.len(), m.study.len(), if list.is_empty() { "none".into() } else { list.join(", ") });
    }
    let md = Summary::new(&m.study, &m.rows, &m.missing_shards).write(&a.out, armlab::sweep::SUMMARY_TITLE, summary_force)?;
    println!("{md}");
    // The exit status says what the merge is, not how the runs went: 0 = the whole study
    // (runs that diverged or failed are results, counted in the rows and the summary), 3 = a
    // labelled partial merge (--allow-partial with shards to rerun), 2 = refused (missing,
    // foreign or conflicting shards: the error names them).
    let failed = m.rows.iter().filter(|r| r.status != "ok").count();
    if failed > 0 {
        eprintln!("armlab merge: {failed} of the {} runs present did not complete (their status is in runs.csv)", m.rows.len());
    }
    if !m.complete() || !m.missing_shards.is_empty() {
        std::process::exit(3);
    }
    Ok(true)
}

pub fn cmd_rerun(a: &RerunArgs) -> anyhow::Result<bool> {
    let b = Progress::new("rerun", "run", "rerun", 0);
    let r = armlab::rerun::rerun(&a.report, &a.out, &|done, total| b.step(done, total, ""));
    b.finish();
    let r = r?;
    if let Some(v) = &r.other_version {
        eprintln!("armlab: warning: the report was made by armlab {v}, this is {}", env!("CARGO_PKG_VERSION"));
    }
    println!("armlab rerun: {}", r.summary);
    Ok(r.reproduced())
}

pub fn cmd_plot(a: &PlotArgs) -> anyhow::Result<bool> {
    let b = bar(a.logs.len() + 1, "plot");
    let mut traces = Vec::new();
    for p in &a.logs {
        b.set_message(p.display().to_string());
        traces.push(armlab::plot::Trace::from_mcap(p)?);
        b.inc(1);
    }
    b.set_message("drawing");
    let files = armlab::plot::write_figures(&traces, &a.out)?;
    b.finish_and_clear();
    println!("armlab plot: {} run(s) ({}) -> {} files", traces.len(), traces.iter().map(|t| t.controller.as_str()).collect::<Vec<_>>().join(", "), files.len());
    for f in files {
        println!("  {}", f.display());
    }
    Ok(true)
}
