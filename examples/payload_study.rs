//! The payload study (README, "Where the paper's constants lose tracking"): ANNSMC on the tip
//! payload arm (`urdf/two_link_payload.urdf`, effort limit 100 N m) for eta2 in {0.1, 0.5, 1.5}
//! under both bound rules (`annsmc`: from the injected weights; `annsmc-printed-bounds`: 1.35
//! and 2), the literal reading with the paper's constants, and the same three readings with the
//! paper's constants on a held-out payload arm (`urdf/held_out/two_link_payload_1kg.urdf`,
//! 150 N m). The control: the payload arm with its effort limit lifted (100 000 N m, so that no
//! step clips) under the same network, and the decisive rows on seeds 2 and 3. Seed 1
//! otherwise; weights trained on each arm as shipped, as `armlab compare` trains them. Every run is logged to MCAP; every number below is then read
//! back from the logs (`/controller/state`, `/nn/state`), not from the loop:
//!
//! - tracking: RMS of e over the second half;
//! - torque saturation: fraction of samples with a clipped joint, in the first 2 s and after;
//! - hidden-layer saturation: `h = sigma(Wj^T x)` recomputed from the logged `Wj` and state,
//!   the fraction of hidden units with `h (1 - h) < 0.01` (|pre-activation| > 4.6, where the
//!   backpropagated term of dWj has fallen below 4% of its peak), averaged over t < 2 s and
//!   over t >= 5 s;
//! - the network: |Wj| injected and at the end against its bound MB2, the first time |Wj|
//!   reaches 99.9% of MB2, max |Wk| against MB;
//! - lost tracking: the fraction of samples after 5 s with |e| > 0.1 rad on a joint.
//!
//! `cargo run --release --example payload_study` writes `runs/payload-study/` (logs, `study.md`)
//! and the figures `docs/figures/payload/*.png`.

use armlab::stats::sig;
use armlab::controller::nn::sigmoid;
use armlab::plot::{write_figures, write_signal_figure, Trace};
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};
use armlab::train::train;
use std::path::{Path, PathBuf};

struct Case {
    urdf: &'static str,
    controller: ControllerKind,
    eta2: f64,
    /// The arm's effort limit replaced by this (N m), to test whether the limit is needed for
    /// the loss; the network is still the one trained on the arm as shipped.
    effort: Option<f64>,
    seed: u64,
}

#[derive(Default)]
struct Found {
    rms_late: [f64; 2],
    sat_early: f64,
    sat_late: f64,
    hidden_early: f64,
    hidden_late: f64,
    wj_start: f64,
    wj_end: f64,
    wj_at_bound_t: Option<f64>,
    wj_bound: f64,
    wk_max: f64,
    wk_bound: f64,
    lost: f64,
    /// Per sample: t, |Wj|, fraction of saturated hidden units, |Wk|.
    series: Vec<[f64; 4]>,
}

fn analyse(path: &Path) -> anyhow::Result<Found> {
    let msgs = armlab::log::read::read_validated(path)?;
    let mut cs = std::collections::BTreeMap::new();
    let mut nn = std::collections::BTreeMap::new();
    for m in &msgs {
        let v: serde_json::Value = match m.channel.topic.as_str() {
            "/controller/state" | "/nn/state" => serde_json::from_slice(&m.data)?,
            _ => continue,
        };
        if m.channel.topic == "/nn/state" { nn.insert(m.log_time, v) } else { cs.insert(m.log_time, v) };
    }
    let t0 = *cs.keys().next().ok_or_else(|| anyhow::anyhow!("{}: no samples", path.display()))?;
    let t_end = (*cs.keys().last().unwrap_or(&t0) - t0) as f64 * 1e-9;
    let mut f = Found::default();
    let (mut late_sq, mut late_n) = ([0.0; 2], 0usize);
    let (mut sat_e, mut n_e, mut sat_l, mut n_l) = (0usize, 0usize, 0usize, 0usize);
    let (mut hid_e, mut hn_e, mut hid_l, mut hn_l, mut lost, mut n5) = (0.0, 0usize, 0.0, 0usize, 0usize, 0usize);
    for (time, c) in &cs {
        let t = (*time - t0) as f64 * 1e-9;
        let j = |k: usize, field: &str| c[["joint1", "joint2"][k]][field].as_f64().unwrap_or(f64::NAN);
        let e = [j(0, "e"), j(1, "e")];
        if t >= t_end / 2.0 {
            for k in 0..2 {
                late_sq[k] += e[k] * e[k];
            }
            late_n += 1;
        }
        if t >= 5.0 {
            n5 += 1;
            lost += e.iter().any(|v| v.abs() > 0.1) as usize;
        }
        let sat = c["joint1"]["saturated"].as_bool().unwrap_or(false) || c["joint2"]["saturated"].as_bool().unwrap_or(false);
        if t < 2.0 {
            n_e += 1;
            sat_e += sat as usize;
        } else {
            n_l += 1;
            sat_l += sat as usize;
        }
        let Some(w) = nn.get(time) else { continue };
        let wj: Vec<f64> = w["wj"].as_array().map(|a| a.iter().filter_map(|x| x.as_f64()).collect()).unwrap_or_default();
        if wj.len() != 25 {
            anyhow::bail!("{}: /nn/state wj has {} values", path.display(), wj.len());
        }
        // The state x = (q1, q1', q2, q2', 1) (no measurement noise: measured = true).
        let x = [j(0, "q"), j(0, "qd"), j(1, "q"), j(1, "qd"), 1.0];
        let saturated_units = (0..5)
            .filter(|&u| {
                let a: f64 = (0..5).map(|r| wj[r * 5 + u] * x[r]).sum();
                let h = sigmoid(a);
                h * (1.0 - h) < 0.01
            })
            .count() as f64
            / 5.0;
        let (wjn, wkn) = (w["wj_norm"].as_f64().unwrap_or(f64::NAN), w["wk_norm"].as_f64().unwrap_or(f64::NAN));
        f.wj_bound = w["wj_bound"].as_f64().unwrap_or(f64::NAN);
        f.wk_bound = w["wk_bound"].as_f64().unwrap_or(f64::NAN);
        if f.series.is_empty() {
            f.wj_start = wjn;
        }
        if f.wj_at_bound_t.is_none() && wjn >= 0.999 * f.wj_bound {
            f.wj_at_bound_t = Some(t);
        }
        f.wk_max = f.wk_max.max(wkn);
        f.wj_end = wjn;
        if t < 2.0 {
            hid_e += saturated_units;
            hn_e += 1;
        } else if t >= 5.0 {
            hid_l += saturated_units;
            hn_l += 1;
        }
        f.series.push([t, wjn, saturated_units, wkn]);
    }
    f.rms_late = [0, 1].map(|k| (late_sq[k] / late_n.max(1) as f64).sqrt());
    f.sat_early = sat_e as f64 / n_e.max(1) as f64;
    f.sat_late = sat_l as f64 / n_l.max(1) as f64;
    f.hidden_early = hid_e / hn_e.max(1) as f64;
    f.hidden_late = hid_l / hn_l.max(1) as f64;
    f.lost = lost as f64 / n5.max(1) as f64;
    Ok(f)
}

fn main() -> anyhow::Result<()> {
    let out = PathBuf::from("runs/payload-study");
    let figs = PathBuf::from("docs/figures/payload");
    std::fs::create_dir_all(&out)?;
    let payload = "urdf/two_link_payload.urdf";
    let held_out = "urdf/held_out/two_link_payload_1kg.urdf";
    let mut cases = Vec::new();
    let case = |urdf, controller, eta2, effort, seed| Case { urdf, controller, eta2, effort, seed };
    for controller in [ControllerKind::Annsmc, ControllerKind::AnnsmcPrintedBounds] {
        for eta2 in [0.1, 0.5, 1.5] {
            cases.push(case(payload, controller, eta2, None, 1));
        }
    }
    cases.push(case(payload, ControllerKind::AnnsmcLiteral, 1.5, None, 1));
    // The control: the same arm and network with the effort limit lifted (no step clips), and
    // the decisive rows on two more seeds.
    for controller in [ControllerKind::Annsmc, ControllerKind::AnnsmcPrintedBounds, ControllerKind::AnnsmcLiteral] {
        cases.push(case(payload, controller, 1.5, Some(100_000.0), 1));
    }
    for seed in [2, 3] {
        for effort in [None, Some(100_000.0)] {
            cases.push(case(payload, ControllerKind::Annsmc, 1.5, effort, seed));
        }
    }
    for controller in [ControllerKind::Annsmc, ControllerKind::AnnsmcPrintedBounds, ControllerKind::AnnsmcLiteral] {
        cases.push(case(held_out, controller, 1.5, None, 1));
    }
    let mut md = String::from("| arm (effort) | controller | eta2 | seed | RMS e late (rad) | clipped samples, t < 2 s / t >= 2 s | saturated hidden units, t < 2 s / t >= 5 s | abs Wj injected / end / MB2 | abs Wj reaches MB2 at | max abs Wk / MB | samples after 5 s with abs e > 0.1 rad |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    let mut traces: Vec<Trace> = Vec::new();
    let mut net_traces: Vec<Trace> = Vec::new();
    let mut weights = std::collections::BTreeMap::new();
    for case in &cases {
        let base = Scenario { urdf: case.urdf.into(), log_every: 10, seed: 1, ..Scenario::default() };
        if !weights.contains_key(case.urdf) {
            eprintln!("training on {}", case.urdf);
            weights.insert(case.urdf, train(&base, &mut |_, _| {})?);
        }
        let mut s = Scenario { controller: case.controller, seed: case.seed, ..base };
        s.adaptive.eta2 = case.eta2;
        let mut stem = Path::new(case.urdf).file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if let Some(e) = case.effort {
            // The lifted arm is written beside the logs and run from there.
            let text = std::fs::read_to_string(case.urdf)?;
            let lifted = text.replace("effort=\"100\"", &format!("effort=\"{e}\""));
            anyhow::ensure!(lifted != text, "{}: no effort=\"100\" to lift", case.urdf);
            stem += "-effort-lifted";
            s.urdf = out.join(format!("{stem}.urdf"));
            std::fs::write(&s.urdf, lifted)?;
        }
        let setup = Setup::from_scenario(&s)?;
        let arm = &setup.arm;
        let path = out.join(format!("{stem}-{}-eta2-{}-seed{}.mcap", case.controller.as_str(), case.eta2, case.seed));
        let driver = match weights.get(case.urdf) {
            Some(file) if case.controller.needs_weights() => armlab::execute::Driver::Weights(file, case.urdf),
            _ => armlab::execute::Driver::BuiltIn,
        };
        let report = armlab::execute::execute(&setup, driver, &LogOptions { mcap: Some(path.clone()), force: true, record_tape: false, ..Default::default() })?.report;
        let f = analyse(&path)?;
        eprintln!("{}: {} (RMS late from the run {:?})", path.display(), report.status, report.metrics.rms_late);
        md += &format!(
            "| {} ({} N m) | {} | {} | {} | {} / {} | {:.3} / {:.3} | {:.2} / {:.2} | {} / {} / {} | {} | {} / {} | {:.2} |\n",
            stem, arm.effort()[0], case.controller.as_str(), case.eta2, case.seed, sig(f.rms_late[0]), sig(f.rms_late[1]), f.sat_early, f.sat_late,
            f.hidden_early, f.hidden_late, sig(f.wj_start), sig(f.wj_end), sig(f.wj_bound),
            f.wj_at_bound_t.map_or("never".into(), |t| format!("{t:.2} s")), sig(f.wk_max), sig(f.wk_bound), f.lost,
        );
        if case.urdf == payload && case.controller == ControllerKind::Annsmc && case.effort.is_none() && case.seed == 1 {
            let mut tr = Trace::from_mcap(&path)?;
            tr.controller = format!("annsmc, eta2 = {}", case.eta2);
            traces.push(tr);
            let mut nt = Trace::new(&format!("annsmc, eta2 = {}", case.eta2), 2);
            for p in &f.series {
                nt.t.push(p[0]);
                nt.q[0].push(p[1]);
                nt.q[1].push(p[2]);
            }
            net_traces.push(nt);
        }
    }
    std::fs::write(out.join("study.md"), &md)?;
    println!("{md}");
    // Figures: the errors of the three eta2 (default bounds), and the network.
    let tmp = out.join("figures");
    write_figures(&traces, &tmp)?;
    std::fs::create_dir_all(&figs)?;
    {
        let name = "errors";
        std::fs::copy(tmp.join(format!("{name}.png")), figs.join(format!("{name}.png")))?;
    }
    write_signal_figure(
        &net_traces,
        &tmp,
        "network",
        ["Payload arm, annsmc: |Wj| (read from /nn/state)", "Fraction of hidden units with h(1-h) < 0.01 (from logged Wj and state)"],
        "|Wj| / fraction",
        (1000, 640),
    )?;
    std::fs::copy(tmp.join("network.png"), figs.join("network.png"))?;
    println!("figures: {}", figs.display());
    Ok(())
}
