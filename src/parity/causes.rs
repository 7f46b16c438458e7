//! What `armlab parity` can see on an arm that makes its two plants differ beyond the
//! engine's integration (issue 22, item 1): dry friction (both plants' is exact Coulomb since
//! issue 32, but a stick-slip cycle is sensitive to when each resolves its events: rapier per
//! substep, the RK4 plant to a tenth of its step), a joint whose reference comes near a position limit (rapier enforces
//! limits, the RK4 plant does not), links with mass welded to a moving body (the engine
//! carries each as a locked body, the model as a composite inertia). The diagnosis of a gap
//! that does not shrink with the substeps names only those the arm has
//! ([`Causes::describe`]), never one it does not.

use crate::error::Result;
use crate::run::Setup;
use crate::scenario::Scenario;

/// How near a position limit (rad or m) a joint's reference must come to count.
pub const NEAR_LIMIT: f64 = 0.05;
/// Samples of the reference over the run when looking for limits.
const SAMPLES: usize = 2000;

/// The causes an arm has, each naming its joints or links.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Causes {
    /// Joints with dry friction: (name, N m or N).
    pub friction: Vec<(String, f64)>,
    /// Joints whose reference comes within [`NEAR_LIMIT`] of a limit: (name, closest gap).
    pub near_limit: Vec<(String, f64)>,
    /// Links with mass welded to a moving body: (link, the chain joint whose body holds it).
    pub welded: Vec<(String, String)>,
}

impl Causes {
    /// The causes of the arm and reference of a resolved run.
    pub fn of(setup: &Setup) -> Causes {
        let chain = &setup.arm.chain;
        let friction = chain.joints.iter().filter(|j| j.friction > 0.0).map(|j| (j.name.clone(), j.friction)).collect();
        let duration = setup.resolved.duration;
        let mut gap = vec![f64::INFINITY; chain.dof()];
        for k in 0..=SAMPLES {
            let r = setup.trajectory.at(duration * k as f64 / SAMPLES as f64);
            for (i, lim) in setup.limits.iter().enumerate() {
                if let Some((lo, hi)) = lim {
                    gap[i] = gap[i].min((r.q[i] - lo).min(hi - r.q[i]));
                }
            }
        }
        let near_limit = chain.joints.iter().zip(&gap).filter(|(_, g)| **g <= NEAR_LIMIT).map(|(j, g)| (j.name.clone(), *g)).collect();
        let mass = |link: &str| setup.arm.robot.links.iter().find(|l| l.name == link).map_or(0.0, |l| l.inertial.mass.value);
        let welded = chain
            .welded
            .iter()
            .filter_map(|w| w.body.map(|b| (w, b)))
            .filter(|(w, _)| mass(&w.link) > 0.0)
            .map(|(w, b)| (w.link.clone(), chain.joints[b].name.clone()))
            .collect();
        Causes { friction, near_limit, welded }
    }

    /// [`Causes::of`] the scenario's run.
    pub fn of_scenario(s: &Scenario) -> Result<Causes> {
        Ok(Causes::of(&Setup::from_scenario(s)?))
    }

    /// The causes as a clause, each with what it does; when the arm has none, says so and
    /// what is left to look at.
    pub fn describe(&self) -> String {
        let names = |v: &[(String, f64)], unit: &str| v.iter().map(|(n, x)| format!("'{n}' ({x:.3} {unit})")).collect::<Vec<_>>().join(", ");
        let mut parts = Vec::new();
        if !self.friction.is_empty() {
            parts.push(format!("dry friction on {} (both plants stick and slip, each resolving the events at its own time step: a stick-slip cycle magnifies the difference)", names(&self.friction, "N m or N")));
        }
        if !self.near_limit.is_empty() {
            parts.push(format!(
                "the reference of {} comes within {NEAR_LIMIT} rad or m of a position limit (rapier enforces limits, the RK4 plant does not)",
                names(&self.near_limit, "rad or m from it")
            ));
        }
        if !self.welded.is_empty() {
            let w = self.welded.iter().map(|(l, j)| format!("'{l}' (on joint '{j}')")).collect::<Vec<_>>().join(", ");
            parts.push(format!("links welded to moving bodies, {w} (the engine carries each as a locked body, the model as a composite inertia)"));
        }
        if parts.is_empty() {
            "the arm has no dry friction, no joint whose reference comes near a limit and no welded link with mass, so none of the differences armlab knows applies: the engine may not be the URDF's arm (every run compares its mass matrix with the model's at the initial state; see docs/plant.md)".to_string()
        } else {
            format!("the arm has {}", parts.join("; "))
        }
    }
}
