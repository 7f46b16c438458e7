//! Choosing the engine's configuration for an arm by closed-loop parity (issue 12,
//! BENCHMARKS.md): the same closed loop (SMC by default, CONTROL.md eq. 13 with the scenario's
//! nominal model, seed and disturbance) runs on the arm's analytic RK4 twin and on rapier at each
//! candidate substep count; a configuration keeps parity when each joint's ISE on the engine is
//! within `tolerance` of the analytic plant's. The fewest substeps that keep it are chosen: the
//! cheapest engine whose closed loop is the model's. Beside each candidate: the open-loop error
//! of the engine against RK4 under a fixed torque profile (`plant::engine_study`).
//!
//! When no candidate keeps parity and the gap does not shrink with the substeps, the
//! diagnosis names the causes the arm has (`causes.rs`), and only those.
//!
//! This is how the shipped arms' default (`scenario::chain_engine_default`) was chosen, as a
//! command for any arm: `armlab parity --urdf F [--write scenario.toml]`.

mod causes;
pub mod first_run;
pub use causes::{Causes, NEAR_LIMIT};

use crate::error::{Error, Result};
use crate::plant::engine::EngineConfig;
use crate::plant::engine_study::{self, OpenLoop};
use crate::plant::PlantKind;
use crate::run::{LogOptions, RunReport};
use crate::preset::Preset;
use crate::scenario::Scenario;

/// The candidate substep counts when none are given (those of BENCHMARKS.md).
pub const DEFAULT_SUBSTEPS: [usize; 5] = [1, 2, 3, 4, 6];
/// The parity tolerance of issue 12: each joint's ISE within 2% of the analytic plant's.
pub const DEFAULT_TOLERANCE: f64 = 0.02;
/// Length of the open-loop comparison beside each candidate (s).
pub const OPEN_LOOP_S: f64 = 2.0;

/// One engine configuration, tried.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Integration substeps per step (rapier's solver iterations).
    pub substeps: usize,
    /// The scenario it ran: the study's, with these substeps (at the study's first seed).
    pub scenario: Scenario,
    /// Per seed, each joint's ISE on the engine (rad^2 s); a seed's is empty if its run failed.
    pub ise: Vec<Vec<f64>>,
    /// Why a closed loop stopped early on the engine, if one did (the first such seed).
    pub failure: Option<String>,
    /// The open-loop error against RK4 (`None` on the paper's two-link family, whose own
    /// plant is not the chain loader the study drives; `tests/parity.rs` bounds it).
    pub open_loop: Option<OpenLoop>,
    /// Wall time of the closed loop per step on this machine, median over the seeds (µs;
    /// noisy, indicative).
    pub us_per_step: f64,
}

/// `|ratio - 1|`, infinite when the ratio is not a number.
fn deviation(r: f64) -> f64 {
    if r.is_nan() { f64::INFINITY } else { (r - 1.0).abs() }
}

impl Candidate {
    /// Per joint, the ratio ISE on the engine / ISE on the analytic plant farthest from 1 over
    /// the seeds (`analytic` per seed as [`Study::analytic_ise`]); empty if a run failed.
    pub fn ratios(&self, analytic: &[Vec<f64>]) -> Vec<f64> {
        if self.failure.is_some() || self.ise.len() != analytic.len() {
            return Vec::new();
        }
        let n = analytic.first().map_or(0, Vec::len);
        (0..n)
            .map(|j| {
                let per_seed = self.ise.iter().zip(analytic).map(|(e, a)| e.get(j).copied().unwrap_or(f64::NAN) / a[j]);
                per_seed.fold(1.0, |w, r| if deviation(r) > deviation(w) { r } else { w })
            })
            .collect()
    }

    /// The largest `|ratio - 1|` over the joints and seeds; infinite if a run failed.
    pub fn worst(&self, analytic: &[Vec<f64>]) -> f64 {
        let r = self.ratios(analytic);
        if r.is_empty() {
            return f64::INFINITY;
        }
        r.iter().map(|&x| deviation(x)).fold(0.0, f64::max)
    }
}

/// The study of one arm.
#[derive(Debug, Clone)]
pub struct Study {
    /// The scenario every run shares (its plant and engine aside).
    pub scenario: Scenario,
    pub dof: usize,
    /// The preset the runs use (it gives the engine configuration the candidates start from
    /// when the scenario names none).
    pub preset: Preset,
    /// The seeds run (each a closed loop on both plants).
    pub seeds: Vec<u64>,
    /// Per seed, each joint's ISE on the analytic RK4 plant.
    pub analytic_ise: Vec<Vec<f64>>,
    /// Wall time per step of the closed loop on the analytic plant (µs, median over seeds).
    pub analytic_us_per_step: f64,
    pub candidates: Vec<Candidate>,
    pub tolerance: f64,
    /// What the arm has that makes the two plants' models differ (named by
    /// [`Study::why_no_parity`] when the gap does not shrink with the substeps).
    pub causes: Causes,
}

impl Study {
    /// The fewest substeps that keep parity on every joint, if any does.
    pub fn chosen(&self) -> Option<&Candidate> {
        self.candidates.iter().filter(|c| c.worst(&self.analytic_ise) <= self.tolerance).min_by_key(|c| c.substeps)
    }

    /// The candidate closest to parity (what to report when none keeps it).
    pub fn closest(&self) -> Option<&Candidate> {
        self.candidates.iter().min_by(|a, b| a.worst(&self.analytic_ise).total_cmp(&b.worst(&self.analytic_ise)))
    }

    /// Why no candidate keeps parity, and what to try: the closest candidate, and whether the
    /// gap shrinks with the substeps (the engine's integration, which more substeps reduce) or
    /// not (a difference of the two plants' models, which no substep count removes), or the
    /// engine's runs stopped early, or one candidate cannot tell.
    pub fn why_no_parity(&self) -> String {
        let mut why = format!("no candidate keeps parity within {}%", percent(self.tolerance));
        let worst: Vec<(usize, f64)> = self.candidates.iter().map(|c| (c.substeps, c.worst(&self.analytic_ise))).collect();
        if let Some(c) = self.closest() {
            why += &format!(" (the closest: {} substep(s) at {:.2}%)", c.substeps, 100.0 * c.worst(&self.analytic_ise));
        }
        let (first, last) = (worst.first().map_or(f64::NAN, |w| w.1), worst.last().map_or(f64::NAN, |w| w.1));
        let most = worst.last().map_or(1, |w| w.0);
        let more = |k: usize| (k.min(MAX_SUBSTEPS) > most).then(|| k.min(MAX_SUBSTEPS));
        let suggestion = match (more(2 * most), more(4 * most)) {
            (Some(x), Some(y)) if x != y => format!(" (e.g. --substeps {x},{y})"),
            (Some(x), _) | (_, Some(x)) => format!(" (e.g. --substeps {x})"),
            _ => String::new(),
        };
        why += &if !last.is_finite() {
            format!("; the engine's runs stopped early at {most} substep(s) (see the table): the closed loop does not hold on the engine at this dt; try more substeps{suggestion} or a smaller --dt")
        } else if worst.len() < 2 {
            let ks = distinct(&[most, (2 * most).min(MAX_SUBSTEPS), (4 * most).min(MAX_SUBSTEPS)]);
            let friction = if self.causes.friction.is_empty() {
                String::new()
            } else {
                let names: Vec<String> = self.causes.friction.iter().map(|(n, f)| format!("'{n}' ({f} N m or N)")).collect();
                format!(
                    "; the arm has dry friction on {}: both plants stick and slip, each at its own time step, and a stick-slip cycle magnifies the difference (over 20 s more substeps shrank it on every friction arm measured: BENCHMARKS.md)",
                    names.join(", ")
                )
            };
            format!("; one candidate says nothing of the trend: try several (e.g. --substeps {}){friction}", ks.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(","))
        } else if first.is_finite() && last < 0.75 * first {
            format!("; the gap shrinks with the substeps (the engine's integration): try more{suggestion}")
        } else if first.is_finite() {
            format!("; the gap does not shrink with the substeps, so it is not the engine's integration but a difference of the two plants' models: {}", self.causes.describe())
        } else {
            format!("; the engine's runs stopped early at {} substep(s) and the others miss the tolerance: try more substeps{suggestion}", worst[0].0)
        };
        why
    }

    /// The substeps a run of the study's scenario uses (its own engine, or its preset's).
    pub fn scenario_substeps(&self) -> usize {
        Scenario { preset: self.preset, ..self.scenario.clone() }.engine_config().solver_iterations
    }
}

/// The scenario `s` with its engine at `substeps`: the scenario's own engine, or the one of
/// `preset`, with only its substeps changed; `preset` is recorded, so the scenario runs as
/// the study's did.
pub fn with_substeps(s: &Scenario, preset: Preset, substeps: usize) -> Scenario {
    let mut c = s.clone();
    c.plant = PlantKind::Rapier;
    c.preset = preset;
    let base = Scenario { preset, ..s.clone() }.engine_config();
    c.engine = Some(EngineConfig { solver_iterations: substeps, ..base }.into());
    c
}

fn closed_loop(s: &Scenario) -> Result<RunReport> {
    crate::execute::run(s, &LogOptions { record_tape: false, ..Default::default() })
}

fn us_per_step(r: &RunReport) -> f64 {
    r.wall_s / r.steps.max(1) as f64 * 1e6
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The candidate substep counts in the order the study runs them: sorted, each once.
pub fn distinct(substeps: &[usize]) -> Vec<usize> {
    let mut ks = substeps.to_vec();
    ks.sort_unstable();
    ks.dedup();
    ks
}

/// The most substeps a candidate may have.
pub const MAX_SUBSTEPS: usize = 64;
/// The most seeds a study runs.
pub const MAX_SEEDS: usize = 1000;

/// A fraction as a percentage without float noise: 0.07 -> "7", 1e-7 -> "0.00001".
pub fn percent(fraction: f64) -> String {
    let t = format!("{:.6}", 100.0 * fraction);
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t.is_empty() || t == "-" { "0".to_string() } else { t.to_string() }
}

/// The seeds `first`, `first + 1`, ..., `count` of them; an error if there are none, more than
/// [`MAX_SEEDS`], or they pass the largest seed.
pub fn seeds(first: u64, count: u64) -> Result<Vec<u64>> {
    if count == 0 || count > MAX_SEEDS as u64 {
        return Err(Error::param("seeds", count, format!("must be 1 to {MAX_SEEDS}")));
    }
    if first.checked_add(count - 1).is_none() {
        return Err(Error::param("seeds", count, format!("seeds from {first} on pass the largest seed, {}", u64::MAX)));
    }
    Ok((0..count).map(|i| first + i).collect())
}

/// Checks the study's inputs: at least one seed; candidates given, each 1 to 64 substeps; a
/// finite tolerance above 0; a controller that does not learn (parity measures the engine, not
/// the learning).
pub fn validate(s: &Scenario, seeds: &[u64], substeps: &[usize], tolerance: f64) -> Result<()> {
    if seeds.is_empty() || seeds.len() > MAX_SEEDS {
        return Err(Error::param("seeds", seeds.len(), format!("must be 1 to {MAX_SEEDS}")));
    }
    if substeps.is_empty() {
        return Err(Error::param("substeps", "(none)", "give at least one substep count to try"));
    }
    if let Some(&k) = substeps.iter().find(|&&k| k == 0 || k > MAX_SUBSTEPS) {
        return Err(Error::param("substeps", k, format!("each candidate must be 1 to {MAX_SUBSTEPS} substeps")));
    }
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(Error::param("tolerance", tolerance, "must be a finite fraction above 0 (0.02 = 2%)"));
    }
    if s.controller.needs_weights() {
        return Err(Error::param(
            "controller",
            s.controller.as_str(),
            "parity compares two plants under the same model-based law; a neural controller would measure its learning too (use smc, ctc, stsmc or pid)",
        ));
    }
    Ok(())
}

/// Runs the study: per seed, the analytic plant, then the engine at each of `substeps`
/// (sorted, without repeats). The analytic runs must complete (they are the reference); an
/// engine run that stops early makes its candidate fail parity.
pub fn study(s: &Scenario, seeds: &[u64], substeps: &[usize], tolerance: f64) -> Result<Study> {
    validate(s, seeds, substeps, tolerance)?;
    s.validate()?;
    let arm = crate::run::load_arm(s)?;
    let dof = arm.dof();
    let setup = crate::run::Setup::new(s, arm.clone())?;
    let causes = Causes::of(&setup);
    let preset = setup.resolved.preset.preset();
    let mut analytic_ise = Vec::new();
    let mut analytic_us = Vec::new();
    for &seed in seeds {
        let r = closed_loop(&Scenario { plant: PlantKind::Analytic, seed, ..s.clone() })?;
        if let Some(f) = &r.failure {
            return Err(Error::param(
                "dt",
                s.dt,
                format!("the reference closed loop on the analytic RK4 plant of {} (seed {seed}) stopped early ({f}): parity needs a loop that holds on the model (a smaller --dt, or other gains)", s.urdf.display()),
            ));
        }
        analytic_ise.push(r.metrics.ise.clone());
        analytic_us.push(us_per_step(&r));
    }
    let ks = distinct(substeps);
    let study_chain = engine_study::study_chain(&arm.chain);
    let mut candidates = Vec::new();
    for k in ks {
        let scenario = with_substeps(&Scenario { seed: seeds[0], ..s.clone() }, preset, k);
        let (mut ise, mut failure, mut us) = (Vec::new(), None, Vec::new());
        for &seed in seeds {
            let r = closed_loop(&Scenario { seed, ..scenario.clone() })?;
            us.push(us_per_step(&r));
            match &r.failure {
                None => ise.push(r.metrics.ise.clone()),
                Some(f) => {
                    ise.push(Vec::new());
                    failure.get_or_insert_with(|| format!("seed {seed}: {f}"));
                }
            }
        }
        let open_loop = match &scenario.engine {
            Some(_) => Some(engine_study::open_loop(&arm.text, &study_chain, s.dt, &scenario.engine_config(), OPEN_LOOP_S)?),
            None => None,
        };
        candidates.push(Candidate { substeps: k, ise, failure, open_loop, us_per_step: median(us), scenario });
    }
    Ok(Study {
        scenario: Scenario { seed: seeds[0], ..s.clone() },
        dof,
        preset,
        seeds: seeds.to_vec(),
        analytic_ise,
        analytic_us_per_step: median(analytic_us),
        candidates,
        tolerance,
        causes,
    })
}

/// The scenario file for a candidate: a comment naming the study, then the scenario as TOML
/// (`armlab run --scenario F` runs it).
pub fn scenario_toml(study: &Study, c: &Candidate) -> Result<String> {
    let body = toml::to_string(&c.scenario).map_err(|e| Error::param("scenario", study.scenario.urdf.display(), format!("cannot be written as TOML: {e}")))?;
    Ok(format!(
        "# armlab parity: {} ({} joints), {}, seeds {:?}, {} s at dt = {} s: {} substep(s), each joint's ISE within {}% of the analytic plant's (worst {:.2}%)\n{body}",
        study.scenario.urdf.display(),
        study.dof,
        study.scenario.controller.as_str().to_uppercase(),
        study.seeds,
        study.scenario.duration,
        study.scenario.dt,
        c.substeps,
        percent(study.tolerance),
        100.0 * c.worst(&study.analytic_ise),
    ))
}
