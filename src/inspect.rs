//! `armlab inspect` (issue 11, item 7): how a user checks that armlab read their robot as they
//! meant. It prints the controlled chain (joints in order with type, axis, limits, effort,
//! velocity, damping and friction; the body masses; the welded links; the locked joints; the
//! notices) and, at a given state, the nominal model's `M(q)`, bias `Vm(q, q') q' + G(q)` and
//! `G(q)` (eq. 1), as text or JSON (keys `joints`, `dof`, `tip`, `mass_matrix`, `bias`,
//! `gravity`, `welded`, and more).
//!
//! Which model the numbers are of is printed with them. Without `--nominal` they are the true
//! arm's: the URDF's rigid bodies, without friction. `--nominal` alone shows the model a run
//! gives its controller under `--preset` (default `auto`), taken from the same function as the
//! run's ([`crate::preset::nominal_for`]): on the paper's arm, the paper's closed form. With a
//! value it is the model a run with that `--nominal` gives: `urdf`, `paper` (the paper's closed
//! form, core/src/model.rs, its two-link family only) or a nominal URDF path, whose chain must match
//! the true one (names, count, types).

use crate::chain::{Chain, ChainJointKind};
use crate::dynamics::{bias, crba, gravity, Data, Model};
use crate::error::{Error, Result};
use crate::preset::{Preset, ResolvedNominal};
use crate::scenario::NominalSpec;
use nalgebra::{DMatrix, DVector, Vector2};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `armlab inspect`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct InspectArgs {
    /// The URDF to read.
    #[arg(long)]
    pub urdf: PathBuf,
    /// Tip link of the controlled chain (default: the leaf reached through the most movable
    /// joints; a gripper's short branches are welded, see the README).
    #[arg(long)]
    pub tip: Option<String>,
    /// The link the chain starts at (default: the URDF's root); the movable joints above it
    /// are welded at 0 or their --lock value.
    #[arg(long, value_name = "LINK")]
    pub root: Option<String>,
    /// Show the controller's nominal model instead of the true arm's: alone, the one a run
    /// gives it (under --preset); or `paper` (the paper's closed form, two-link family only),
    /// `urdf` (the URDF's rigid bodies, no friction) or a nominal URDF path, as `run --nominal`.
    #[arg(long, num_args = 0..=1, default_missing_value = "auto", value_name = "paper|urdf|PATH")]
    pub nominal: Option<String>,
    /// The preset whose nominal model `--nominal` alone shows (as `run --preset`).
    #[arg(long, value_enum, default_value_t = Preset::Auto)]
    pub preset: Preset,
    /// Joint positions, comma-separated, one per joint (rad or m; default all zero).
    #[arg(long, allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Joint velocities, comma-separated (rad/s or m/s; default all zero).
    #[arg(long, allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// Weld a movable joint off the chain at a value (rad or m); repeatable.
    #[arg(long = "lock", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub lock: Vec<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// What `inspect` found: the chain, the state and the nominal model's terms there.
#[derive(Debug, Clone)]
pub struct Inspection {
    pub chain: Chain,
    /// What the numbers come from: "true" (the true arm's rigid bodies), or the controller's
    /// nominal model as resolved: "urdf", "paper" or the nominal URDF's path.
    pub nominal: String,
    /// The preset a run would use (what `--nominal` alone resolves with).
    pub preset: Preset,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub mass_matrix: DMatrix<f64>,
    pub bias: DVector<f64>,
    pub gravity: DVector<f64>,
    /// Notices about the state (positions outside limits).
    pub state_notices: Vec<String>,
}

/// Parses `NAME=VALUE` locks.
pub fn parse_locks(items: &[String]) -> Result<Vec<(String, f64)>> {
    items
        .iter()
        .map(|s| {
            let (name, value) = s.rsplit_once('=').ok_or_else(|| Error::param("lock", s, "expected NAME=VALUE"))?;
            let v: f64 = value.trim().parse().map_err(|_| Error::param("lock", s, "the value is not a number"))?;
            Ok((name.trim().to_string(), v))
        })
        .collect()
}

/// Parses a comma-separated vector of `n` numbers for the joints `names`.
fn parse_state(field: &str, text: Option<&str>, names: &[&str]) -> Result<Vec<f64>> {
    let n = names.len();
    let Some(text) = text else { return Ok(vec![0.0; n]) };
    let values: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| Error::param(field, text, "expected comma-separated finite numbers"))?;
    if values.len() != n {
        return Err(Error::param(field, text, format!("expected {n} value(s), one per joint ({}), got {}", names.join(", "), values.len())));
    }
    Ok(values)
}

/// Reads the arm and computes the inspection.
pub fn inspect(args: &InspectArgs) -> Result<Inspection> {
    let locks = parse_locks(&args.lock)?;
    let chain = Chain::from_file_rooted(&args.urdf, args.root.as_deref(), args.tip.as_deref(), &locks)?;
    let names = chain.joint_names();
    let q = parse_state("q", args.q.as_deref(), &names)?;
    let qd = parse_state("qd", args.qd.as_deref(), &names)?;
    let mut state_notices = Vec::new();
    for (j, &v) in chain.joints.iter().zip(&q) {
        if let Some((lo, hi)) = j.kind.limits()
            && !(lo..=hi).contains(&v)
        {
            state_notices.push(format!("q of joint '{}' = {v} is outside its limits [{lo}, {hi}]", j.name));
        }
    }
    let text = std::fs::read_to_string(&args.urdf).map_err(|e| Error::io(&args.urdf, "reading URDF", e))?;
    let robot = crate::chain::read_urdf(&text).map_err(|reason| Error::UrdfParse { file: args.urdf.display().to_string(), reason })?.0;
    let family = crate::preset::paper_family(&robot, &chain);
    let preset = crate::preset::choose(args.preset, &family, &chain.source)?.preset;
    let spec = args.nominal.as_ref().map(|word| crate::preset::nominal_for(&NominalSpec::parse(word), preset));
    let (mass_matrix, bias_v, gravity_v) = match &spec {
        None | Some(ResolvedNominal::Urdf) => terms(&Model::from_chain(&chain.without_friction()), &q, &qd),
        Some(ResolvedNominal::Params(p)) => {
            if let Err(why) = &family {
                return Err(Error::param("nominal", "paper", format!("the paper's closed form holds only for the paper's two-link family, and {} is not one: {why}", chain.source)));
            }
            let p = *p;
            let (q2, qd2) = (Vector2::new(q[0], q[1]), Vector2::new(qd[0], qd[1]));
            let m = p.mass_matrix(&q2);
            (
                DMatrix::from_fn(2, 2, |i, j| m[(i, j)]),
                DVector::from_column_slice(p.bias(&q2, &qd2).as_slice()),
                DVector::from_column_slice(p.gravity(&q2).as_slice()),
            )
        }
        Some(ResolvedNominal::Path(path)) => {
            let nominal = Chain::nominal_of(path, &chain, &locks)?;
            chain.check_nominal(&nominal)?;
            state_notices.extend(chain.nominal_cut_notice(&nominal));
            terms(&Model::from_chain(&nominal.without_friction()), &q, &qd)
        }
    };
    let nominal = match &spec {
        None => "true".to_string(),
        Some(ResolvedNominal::Params(_)) => "paper".to_string(),
        Some(ResolvedNominal::Urdf) => "urdf".to_string(),
        Some(ResolvedNominal::Path(p)) => p.display().to_string(),
    };
    Ok(Inspection { chain, nominal, preset: preset.preset(), q, qd, mass_matrix, bias: bias_v, gravity: gravity_v, state_notices })
}

fn terms(model: &Model, q: &[f64], qd: &[f64]) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
    let mut data = Data::new(model);
    let m = crba(model, &mut data, q).clone();
    let b = bias(model, &mut data, q, qd).clone();
    let g = gravity(model, &mut data, q).clone();
    (m, b, g)
}

/// Runs `armlab inspect`: the text or JSON to print.
pub fn run(args: &InspectArgs) -> Result<String> {
    let ins = inspect(args)?;
    Ok(if args.json { to_json(&ins) } else { to_text(&ins) })
}

fn units(kind: ChainJointKind) -> (&'static str, &'static str, &'static str, &'static str) {
    // position, effort, velocity, damping
    if kind.is_prismatic() { ("m", "N", "m/s", "N s/m") } else { ("rad", "N m", "rad/s", "N m s/rad") }
}

fn fmt_vec(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", "))
}

/// The human-readable report.
pub fn to_text(ins: &Inspection) -> String {
    let c = &ins.chain;
    let mut s = String::new();
    let root = if c.chain_root == c.root { format!("'{}'", c.root) } else { format!("'{}' (the URDF's root: '{}')", c.chain_root, c.root) };
    let _ = writeln!(s, "armlab inspect: {} (robot '{}'): root {root}, tip '{}', {} actuated joint(s)", c.source, c.robot_name, c.tip, c.dof());
    for w in &c.warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    for n in &c.notices {
        let _ = writeln!(s, "notice: {n}");
    }
    let _ = writeln!(s, "joints, root to tip:");
    for (i, j) in c.joints.iter().enumerate() {
        let (pu, eu, vu, du) = units(j.kind);
        let limits = match j.kind.limits() {
            Some((lo, hi)) => format!("[{lo}, {hi}] {pu}"),
            None => "unlimited".into(),
        };
        let a = j.axis;
        // 0 or absent is no limit (chain::limits): "none", never a 0 that reads as a bound.
        let bound = |v: f64, unit: &str| if v.is_finite() { format!("{v} {unit}") } else { "none".into() };
        let _ = writeln!(
            s,
            "  {:>2} {:<24} {:<10} axis [{:.4} {:.4} {:.4}]  limits {limits}  effort {}  velocity {}  damping {} {du}  friction {} {eu}",
            i + 1,
            j.name,
            j.kind.as_str(),
            a.x,
            a.y,
            a.z,
            bound(j.effort_limit(), eu),
            bound(j.velocity_limit(), vu),
            j.damping,
            j.friction
        );
        let com = j.body.com;
        let _ = writeln!(s, "     moves body '{}': mass {:.6} kg, centre of mass [{:.6} {:.6} {:.6}] m", j.body.link, j.body.mass, com.x, com.y, com.z);
    }
    let _ = writeln!(s, "base '{}': mass {:.6} kg (fixed)", c.base.link, c.base.mass);
    if c.welded.is_empty() {
        let _ = writeln!(s, "welded links: none");
    } else {
        let into = |b: Option<usize>| b.map_or(format!("base '{}'", c.root), |k| format!("'{}'", c.joints[k].body.link));
        let list: Vec<String> = c.welded.iter().map(|w| format!("{} -> {}", w.link, into(w.body))).collect();
        let _ = writeln!(s, "welded links ({}): {}", list.len(), list.join(", "));
    }
    for l in &c.locked {
        let _ = writeln!(s, "locked joint '{}' at {} ({})", l.joint, l.value, l.reason);
    }
    let _ = writeln!(s, "state: q = {}, qd = {}", fmt_vec(&ins.q), fmt_vec(&ins.qd));
    for n in &ins.state_notices {
        let _ = writeln!(s, "notice: {n}");
    }
    let what = match ins.nominal.as_str() {
        "true" => "the true arm's: the URDF's rigid bodies, without friction (what the controller is given: --nominal)".to_string(),
        "urdf" => format!("the controller's nominal model (preset {}): the URDF's rigid bodies, without friction", ins.preset.as_str()),
        "paper" => format!("the controller's nominal model (preset {}): the paper's closed form with its printed parameters (core/src/model.rs)", ins.preset.as_str()),
        p => format!("the controller's nominal model (preset {}): the nominal URDF {p}, without friction", ins.preset.as_str()),
    };
    let _ = writeln!(s, "model: {what}");
    let _ = writeln!(s, "M(q) =");
    for r in 0..ins.mass_matrix.nrows() {
        let row: Vec<f64> = ins.mass_matrix.row(r).iter().copied().collect();
        let _ = writeln!(s, "  {}", fmt_vec(&row));
    }
    let _ = writeln!(s, "bias Vm(q, qd) qd + G(q) = {}", fmt_vec(ins.bias.as_slice()));
    let _ = writeln!(s, "G(q) = {}", fmt_vec(ins.gravity.as_slice()));
    s
}

/// The JSON report.
pub fn to_json(ins: &Inspection) -> String {
    use serde_json::json;
    let c = &ins.chain;
    let chain: Vec<_> = c
        .joints
        .iter()
        .map(|j| {
            let (lo, hi) = j.kind.limits().map_or((None, None), |(a, b)| (Some(a), Some(b)));
            json!({
                "name": j.name,
                "type": j.kind.as_str(),
                "axis": [j.axis.x, j.axis.y, j.axis.z],
                "lower": lo,
                "upper": hi,
                // null: no limit (0 or absent in the URDF), as for lower and upper.
                "effort": Some(j.effort_limit()).filter(|v| v.is_finite()),
                "velocity": Some(j.velocity_limit()).filter(|v| v.is_finite()),
                "damping": j.damping,
                "friction": j.friction,
                "link": j.body.link,
                "mass": j.body.mass,
                "com": [j.body.com.x, j.body.com.y, j.body.com.z],
            })
        })
        .collect();
    let rows: Vec<Vec<f64>> = (0..ins.mass_matrix.nrows()).map(|r| ins.mass_matrix.row(r).iter().copied().collect()).collect();
    let v = json!({
        "urdf": c.source,
        "robot": c.robot_name,
        "root": c.root,
        "chain_root": c.chain_root,
        "tip": c.tip,
        "dof": c.dof(),
        "joints": c.joint_names(),
        "chain": chain,
        "welded": c.welded_names(),
        "locked": c.locked.iter().map(|l| json!({"joint": l.joint, "value": l.value, "reason": l.reason.as_str()})).collect::<Vec<_>>(),
        "notices": c.notices.iter().chain(&ins.state_notices).collect::<Vec<_>>(),
        "warnings": c.warnings,
        "nominal": ins.nominal,
        "preset": ins.preset.as_str(),
        "q": ins.q,
        "qd": ins.qd,
        "mass_matrix": rows,
        "bias": ins.bias.as_slice(),
        "gravity": ins.gravity.as_slice(),
    });
    let mut out = serde_json::to_string_pretty(&v).unwrap_or_default();
    out.push('\n');
    out
}
