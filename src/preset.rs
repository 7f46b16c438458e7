//! Presets: named sets of a scenario's defaults, chosen by the scenario and never guessed
//! silently. Every arm runs on one path (its chain, the engine of `plant`, the recursive
//! dynamics); a preset only fills in what the scenario leaves out.
//!
//! - `paper`: the paper's setup (CONTROL.md): the controller's nominal model is the paper's
//!   closed form with its printed parameters (eq. 2-5), the reference is the paper's (eq. 14),
//!   the arm starts at rest at q = 0, the disturbance is the paper's "random noise with a value
//!   of unity" (1 N m on each joint), and the engine takes 6 solver iterations with every limit
//!   handed to rapier at every step (PLANT.md). Valid only on the paper's planar two-link family
//!   ([`paper_family`]): the closed form describes no other arm.
//! - `urdf`: any arm's own defaults: the nominal model is the URDF's rigid bodies, per-joint
//!   sines inside the limits, at rest at the reference's centres, a disturbance of
//!   `M_ii(c) x 1 rad/s^2`, and the engine chosen by closed-loop parity (BENCHMARKS.md).
//! - `auto` (the default): `paper` when the arm is of the paper's family, `urdf` otherwise. The
//!   choice and its reason are printed with the run and recorded (`preset` in the resolved
//!   scenario is never `auto`).
//!
//! Whether an arm is of the family is decided from the controlled chain and the URDF alone,
//! never from which flags were given: `--tip link2` on the paper's arm (its default tip) is the
//! same arm and the same experiment.

use crate::chain::{Chain, ChainJointKind};
use rapier3d_urdf::urdf_rs;

pub use crate::scenario::Preset;

/// Facts about an arm of the paper's family that the paper's setup uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperFamily {
    /// How far link 2 reaches along its +x axis (m): the tracked tip point, from its boxes and
    /// cylinders (twice the centre of mass's x when it has none).
    pub tip_reach: f64,
}

/// The preset a run uses: `auto` resolved to the one it chose, so that a resolved
/// experiment cannot hold `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Applied {
    /// The paper's setup (its two-link family only).
    Paper,
    /// The URDF's own defaults.
    Urdf,
}

impl Applied {
    /// As the scenario's field writes it (a resolved scenario records it).
    pub fn preset(self) -> Preset {
        match self {
            Applied::Paper => Preset::Paper,
            Applied::Urdf => Preset::Urdf,
        }
    }

    /// The engine configuration this preset gives when the scenario names none.
    pub fn engine(self) -> crate::plant::engine::EngineConfig {
        self.preset().engine()
    }
}

/// The preset a run uses, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    pub preset: Applied,
    /// Why (for the run's header): "chosen: ..." for `auto`, "as the scenario asks" otherwise.
    pub why: String,
}

/// Resolves `asked` for an arm whose family check gave `family`; `source` names the URDF.
/// `paper` on an arm outside the family is an error that says why.
pub fn choose(asked: Preset, family: &Result<PaperFamily, String>, source: &str) -> crate::error::Result<Choice> {
    match (asked, family) {
        (Preset::Auto, Ok(_)) => Ok(Choice {
            preset: Applied::Paper,
            why: format!("chosen because {source} is the paper's planar two-link arm (preset = \"urdf\" or --preset urdf gives the URDF's own defaults)"),
        }),
        (Preset::Auto, Err(why)) => Ok(Choice { preset: Applied::Urdf, why: format!("chosen because the arm is not of the paper's family: {why}") }),
        (Preset::Paper, Err(why)) => Err(crate::error::Error::param(
            "preset",
            "paper",
            format!("the paper's setup (its closed-form model) describes only its planar two-link family, and {source} is not one: {why}; use preset = \"urdf\""),
        )),
        (Preset::Paper, Ok(_)) => Ok(Choice { preset: Applied::Paper, why: "as the scenario asks".into() }),
        (Preset::Urdf, _) => Ok(Choice { preset: Applied::Urdf, why: "as the scenario asks".into() }),
    }
}

/// A nominal model resolved for a run: `auto` cannot be represented.
#[derive(Debug, Clone, PartialEq)]
pub enum ResolvedNominal {
    /// The paper's closed form with these parameters.
    Params(crate::model::ArmParams),
    /// The true URDF's rigid bodies, without friction.
    Urdf,
    /// Another URDF's (the arm as its maker describes it, without a payload, ...).
    Path(std::path::PathBuf),
}

impl ResolvedNominal {
    /// As the resolved scenario records it.
    pub fn spec(&self) -> crate::scenario::NominalSpec {
        use crate::scenario::NominalSpec;
        match self {
            ResolvedNominal::Params(p) => NominalSpec::Params(*p),
            ResolvedNominal::Urdf => NominalSpec::Urdf,
            ResolvedNominal::Path(p) => NominalSpec::Path(p.clone()),
        }
    }
}

/// The nominal model a run gives its controller under `preset`: the scenario's `spec`, or for
/// `auto` the paper's closed form under `paper` and the URDF's rigid bodies under `urdf`.
/// `run` and `inspect --nominal` both take it from here.
pub fn nominal_for(spec: &crate::scenario::NominalSpec, preset: Applied) -> ResolvedNominal {
    use crate::scenario::NominalSpec;
    match spec {
        NominalSpec::Auto if preset == Applied::Paper => ResolvedNominal::Params(crate::model::ArmParams::paper()),
        NominalSpec::Auto | NominalSpec::Urdf => ResolvedNominal::Urdf,
        NominalSpec::Params(p) => ResolvedNominal::Params(*p),
        NominalSpec::Path(p) => ResolvedNominal::Path(p.clone()),
    }
}

const TOL: f64 = 1e-9;

/// Whether the URDF `robot`, read into `chain`, is of the paper's family: exactly two
/// revolute (or continuous) joints in series and three links, joint frames unrotated, both axes
/// `0 -1 0` (z up, positive q lifts the arm), joint 2 on link 1's +x axis, centres of mass on
/// the links' x axes, and the chain through both joints. `Err` says what differs.
pub fn paper_family(robot: &urdf_rs::Robot, chain: &Chain) -> Result<PaperFamily, String> {
    if robot.joints.len() != 2 || robot.links.len() != 3 {
        let movable = robot.joints.iter().filter(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed)).count();
        return Err(format!(
            "it has {movable} movable joint(s) ({} joint(s) and {} link(s) in all, fixed joints counted; the family has 2 revolute joints and 3 links)",
            robot.joints.len(),
            robot.links.len()
        ));
    }
    if chain.joints.len() != 2 {
        return Err(format!("its chain to tip '{}' has {} joint(s), not 2", chain.tip, chain.joints.len()));
    }
    if let Some(j) = chain.joints.iter().find(|j| !matches!(j.kind, ChainJointKind::Revolute { .. } | ChainJointKind::Continuous)) {
        return Err(format!("joint '{}' is not revolute", j.name));
    }
    let by_name = |name: &str| robot.joints.iter().find(|j| j.name == name);
    let (Some(j1), Some(j2)) = (by_name(&chain.joints[0].name), by_name(&chain.joints[1].name)) else {
        return Err("its chain's joints are not the URDF's two joints".into());
    };
    if j2.parent.link != j1.child.link {
        return Err(format!("joint '{}' does not follow joint '{}'", j2.name, j1.name));
    }
    for j in [j1, j2] {
        if j.origin.rpy.0.iter().any(|a| a.abs() > TOL) {
            return Err(format!("joint '{}' has a rotated frame (rpy {:?})", j.name, j.origin.rpy.0));
        }
        let a = nalgebra::Vector3::from(j.axis.xyz.0);
        if a.norm() < TOL || (a / a.norm() - nalgebra::Vector3::new(0.0, -1.0, 0.0)).norm() > 1e-6 {
            return Err(format!("joint '{}' has axis {:?}, not 0 -1 0", j.name, j.axis.xyz.0));
        }
    }
    let [x, _, z] = j2.origin.xyz.0;
    if x <= TOL || z.abs() > TOL {
        return Err(format!("joint '{}' is not on link 1's +x axis (origin x = {x}, z = {z})", j2.name));
    }
    let link = |name: &str| robot.links.iter().find(|l| l.name == name);
    for name in [&j1.child.link, &j2.child.link] {
        let Some(l) = link(name) else { return Err(format!("link '{name}' is missing")) };
        if l.inertial.origin.xyz.0[2].abs() > TOL {
            return Err(format!("link '{name}' has its centre of mass off its x axis"));
        }
    }
    if chain.tip != j2.child.link {
        return Err(format!("its tip is '{}', not link 2 '{}'", chain.tip, j2.child.link));
    }
    let l2 = link(&j2.child.link).ok_or("link 2 is missing")?;
    Ok(PaperFamily { tip_reach: reach(l2).unwrap_or(2.0 * l2.inertial.origin.xyz.0[0]) })
}

/// Far end of a link along +x from its boxes and cylinders (spheres mark payloads, not length).
fn reach(l: &urdf_rs::Link) -> Option<f64> {
    l.visual
        .iter()
        .filter_map(|v| {
            let x = v.origin.xyz.0[0];
            let pitch = v.origin.rpy.0[1];
            match &v.geometry {
                urdf_rs::Geometry::Box { size } => Some(x + size.0[0] / 2.0),
                urdf_rs::Geometry::Cylinder { length, .. } | urdf_rs::Geometry::Capsule { length, .. }
                    if (pitch.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-3 =>
                {
                    Some(x + length / 2.0)
                }
                _ => None,
            }
        })
        .reduce(f64::max)
}

/// The run's header lines for its preset: which one, why, and every value of the resolved
/// scenario `s` that a preset sets (nominal model, reference, initial state, disturbance,
/// engine), whether the preset or the scenario set it.
pub fn describe(s: &crate::scenario::Scenario, why: &str) -> String {
    use crate::reference::Reference;
    use crate::scenario::NominalSpec;
    let list = |v: &[f64]| format!("[{}]", v.iter().map(|x| format!("{}", round(*x))).collect::<Vec<_>>().join(", "));
    let per = |v: &Option<crate::joints::PerJoint>| v.as_ref().map_or("-".to_string(), |p| list(p.values()));
    let nominal = match &s.nominal {
        NominalSpec::Params(p) if *p == crate::model::ArmParams::paper() => "the paper's closed form with its printed parameters (eq. 2-5)".to_string(),
        NominalSpec::Params(p) => format!(
            "the paper's closed form with m1 = {}, m2 = {} kg, l1 = {}, l2 = {}, lc1 = {}, lc2 = {} m, i1 = {}, i2 = {} kg m^2, g = {} m/s^2",
            p.m1, p.m2, p.l1, p.l2, p.lc1, p.lc2, p.i1, p.i2, p.g
        ),
        NominalSpec::Urdf | NominalSpec::Auto => "the URDF's rigid bodies, without friction".to_string(),
        NominalSpec::Path(p) => format!("the rigid bodies of {}, without friction", p.display()),
    };
    let reference = match &s.reference {
        Some(Reference::Paper(r)) => format!(
            "the paper's (eq. 14): q_d1 = c1 - a cos(w t), q_d2 = a sin(w t) with centres [{}, 0] rad, amplitudes [{a}, {a}] rad, w {} rad/s",
            round(r.offset1),
            round(r.omega),
            a = round(r.amplitude),
        ),
        Some(Reference::Sines(r)) => format!(
            "c + a sin(w t + phi) with c {}, a {}, w {} rad/s, phi {}",
            per(&r.center),
            per(&r.amplitude),
            per(&r.omega),
            per(&r.phase)
        ),
        None => "-".to_string(),
    };
    let engine = s.engine_config();
    [
        format!("preset {} ({why})", s.preset.as_str()),
        format!("  nominal model: {nominal}"),
        format!("  reference: {reference}"),
        format!("  initial state: q {}, q' {}", per(&s.initial.q), list(s.initial.qd.values())),
        format!("  disturbance: uniform in +-{} per joint per step (N m or N)", per(&s.disturbance)),
        format!("  engine: {}", engine.label()),
    ]
    .join("\n")
}

/// A value printed without float noise (6 significant digits).
fn round(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let digits = 6 - x.abs().log10().ceil() as i32;
    let f = 10f64.powi(digits);
    (x * f).round() / f
}
