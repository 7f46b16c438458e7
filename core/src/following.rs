//! Whether each joint followed its reference over a run (issue 22, item 4). A joint does not
//! follow when its position span over the run is under [`SPAN_FRACTION`] of its reference's
//! span, or when its command was clipped at the effort limit on more than
//! [`SATURATED_FRACTION`] of the steps. Such a joint is a warning in the run's report and a
//! `/log` event, and the warning names the causes it can see from the arm and the run: dry
//! friction larger than every torque the controller commanded, or dry friction of at least
//! [`HELD_MIN_SHARE`] of the largest command on a joint that stood still, away from its limits
//! and unclipped, on at least [`HELD_FRACTION`] of the steps (the command can exceed the
//! friction and still not overcome it, when most of it holds the arm against gravity), the
//! effort limit, a position limit. The stillness is exact Coulomb friction sticking, on the
//! engine and (since issue 32) on the analytic twin alike. No paper equation:
//! a check on the run, beside the measures (`metrics`), computed step by step so that a run
//! need not keep its tape.

use crate::stats::sig;

/// A joint moving over less than this fraction of its reference's span does not follow.
pub const SPAN_FRACTION: f64 = 0.1;
/// A joint at its effort limit on more than this fraction of the steps does not follow.
pub const SATURATED_FRACTION: f64 = 0.5;
/// A joint at a position limit on at least this fraction of the steps names the limit as a
/// cause.
pub const AT_LIMIT_FRACTION: f64 = 0.1;
/// A joint with dry friction that stood still on at least this fraction of the steps names
/// the friction as a cause. A joint that follows stands still only at its reference's turns
/// (about 0.3% of a sine's period at 0.25 rad/s); one held by stiction sticks and slips (on
/// three_link's joint 3 under SMC: still on 49.7% of the steps, 46.1% under 1e-4 rad/s).
pub const HELD_FRACTION: f64 = 0.25;
/// Friction below this share of the largest command is not named as holding a still joint.
/// On three_link's joint 3 the share is 4.4% (0.1 N m against 2.255 N m).
pub const HELD_MIN_SHARE: f64 = 0.01;
/// A joint slower than this (rad/s or m/s) stands still.
pub const STILL_SPEED: f64 = 1e-3;

/// What the check needs of a run, per joint, accumulated step by step: the ranges of the true
/// position and of the reference, the largest commanded torque, the steps it stood still,
/// and the steps at the effort and position limits. Sized once; [`Motion::push`] allocates
/// nothing.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Motion {
    q_min: Vec<f64>,
    q_max: Vec<f64>,
    ref_min: Vec<f64>,
    ref_max: Vec<f64>,
    max_command: Vec<f64>,
    still: Vec<usize>,
    saturated: Vec<usize>,
    at_limit: Vec<usize>,
    steps: usize,
}

impl Motion {
    /// For `n` joints, before any step.
    pub fn new(n: usize) -> Self {
        Motion {
            q_min: vec![f64::INFINITY; n],
            q_max: vec![f64::NEG_INFINITY; n],
            ref_min: vec![f64::INFINITY; n],
            ref_max: vec![f64::NEG_INFINITY; n],
            max_command: vec![0.0; n],
            still: vec![0; n],
            saturated: vec![0; n],
            at_limit: vec![0; n],
            steps: 0,
        }
    }

    /// Adds one step: true positions `q` and speeds `qd` (rad or m, per s), reference `q_ref`,
    /// the controller's command before saturation `tau_command` (N m or N), and per joint
    /// whether the command was clipped and whether the joint was at a position limit.
    pub fn push(&mut self, q: &[f64], qd: &[f64], q_ref: &[f64], tau_command: &[f64], saturated: &[bool], at_limit: &[bool]) {
        for j in 0..self.q_min.len() {
            self.still[j] += usize::from(qd[j].abs() < STILL_SPEED && !saturated[j] && !at_limit[j]);
            self.q_min[j] = self.q_min[j].min(q[j]);
            self.q_max[j] = self.q_max[j].max(q[j]);
            self.ref_min[j] = self.ref_min[j].min(q_ref[j]);
            self.ref_max[j] = self.ref_max[j].max(q_ref[j]);
            self.max_command[j] = self.max_command[j].max(tau_command[j].abs());
            self.saturated[j] += usize::from(saturated[j]);
            self.at_limit[j] += usize::from(at_limit[j]);
        }
        self.steps += 1;
    }

    /// Joint `j`'s position span over the run (rad or m): max q - min q.
    pub fn span(&self, j: usize) -> f64 {
        if self.steps == 0 { 0.0 } else { self.q_max[j] - self.q_min[j] }
    }

    /// Joint `j`'s reference span over the run (rad or m).
    pub fn reference_span(&self, j: usize) -> f64 {
        if self.steps == 0 { 0.0 } else { self.ref_max[j] - self.ref_min[j] }
    }

    /// The largest |commanded torque| of joint `j` (N m or N).
    pub fn max_command(&self, j: usize) -> f64 {
        self.max_command[j]
    }

    fn fraction(&self, count: usize) -> f64 {
        if self.steps == 0 { 0.0 } else { count as f64 / self.steps as f64 }
    }
}

/// What the check knows of one joint of the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct JointFacts {
    pub name: String,
    /// Dry (Coulomb) friction of the true plant (N m or N).
    pub friction: f64,
    /// Effort limit (N m or N; infinite when none).
    pub effort: f64,
    /// Whether it is a translation (its torques are forces, in N).
    pub prismatic: bool,
}

impl JointFacts {
    /// The facts of every joint of `chain`, root to tip.
    pub fn of_chain(chain: &crate::chain::Chain) -> Vec<JointFacts> {
        chain
            .joints
            .iter()
            .map(|j| JointFacts { name: j.name.clone(), friction: j.friction, effort: j.effort_limit(), prismatic: j.kind.is_prismatic() })
            .collect()
    }
}

/// The words every warning of [`warnings`] carries (how a study finds them among a run's
/// other warnings).
pub const MARK: &str = "does not follow its reference";

/// Whether `warning` is one of [`warnings`].
pub fn is_not_following(warning: &str) -> bool {
    warning.contains(MARK)
}

/// One warning per joint of `joints` that did not follow in `motion`, naming what it saw and
/// the visible causes (or saying that none is visible).
pub fn warnings(motion: &Motion, joints: &[JointFacts]) -> Vec<String> {
    let mut out = Vec::new();
    for (j, facts) in joints.iter().enumerate().take(motion.q_min.len()) {
        let unit = if facts.prismatic { "N" } else { "N m" };
        let (span, reference) = (motion.span(j), motion.reference_span(j));
        let saturated = motion.fraction(motion.saturated[j]);
        let mut what = Vec::new();
        if reference > 0.0 && span < SPAN_FRACTION * reference {
            what.push(format!("its position span {} is under {}% of its reference's {}", sig(span), 100.0 * SPAN_FRACTION, sig(reference)));
        }
        if saturated > SATURATED_FRACTION {
            what.push(format!("it was at its effort limit on {:.0}% of the steps", 100.0 * saturated));
        }
        if what.is_empty() {
            continue;
        }
        let mut causes = Vec::new();
        let (command, still) = (motion.max_command(j), motion.fraction(motion.still[j]));
        if facts.friction > command {
            causes.push(format!("dry friction {} {unit} exceeds the largest commanded torque {} {unit}", facts.friction, sig(command)));
        } else if facts.friction > 0.0 && facts.friction >= HELD_MIN_SHARE * command && still >= HELD_FRACTION {
            causes.push(format!(
                "dry friction {} {unit} likely held it: it stood still (|q'| < {STILL_SPEED}), away from its limits and unclipped, on {:.0}% of the steps, though the command reached {} {unit} (a command can exceed the friction and not overcome it, when most of it balances gravity)",
                facts.friction,
                100.0 * still,
                sig(command)
            ));
        }
        if saturated > 0.0 {
            causes.push(format!("the effort limit {} {unit} clipped the command on {:.0}% of the steps", facts.effort, 100.0 * saturated));
        }
        let at_limit = motion.fraction(motion.at_limit[j]);
        if at_limit >= AT_LIMIT_FRACTION {
            causes.push(format!("the joint was at a position limit on {:.0}% of the steps", 100.0 * at_limit));
        }
        let why = if causes.is_empty() { "no cause visible (no dry friction above the commanded torque or holding the joint still, no limit reached)".to_string() } else { causes.join("; ") };
        out.push(format!("joint '{}' {MARK}: {}; cause: {why}", facts.name, what.join(", and ")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn facts(name: &str, friction: f64, effort: f64) -> JointFacts {
        JointFacts { name: name.into(), friction, effort, prismatic: false }
    }

    /// Two joints over 10 steps: joint 1 moves 0..0.9 with its reference 0..0.9 (it follows),
    /// joint 2 moves 0..0.009 against a reference of 0..0.9 (span 0.009 < 10% of 0.9 = 0.09)
    /// under commands of at most 0.011 N m, held by 1 N m of dry friction.
    fn held_joint() -> Motion {
        held_with(0.011, 0.01)
    }

    /// [`held_joint`] with joint 2's largest command `peak` (N m, at step 3; 0.002 elsewhere)
    /// and its speed `speed` (rad/s) on every step.
    fn held_with(peak: f64, speed: f64) -> Motion {
        let mut m = Motion::new(2);
        for k in 0..10 {
            let x = 0.1 * k as f64;
            m.push(&[x, 0.01 * x], &[1.0, speed], &[x, x], &[5.0, if k == 3 { -peak } else { 0.002 }], &[false, false], &[false, false]);
        }
        m
    }

    #[test]
    fn a_joint_held_by_dry_friction_is_named_with_its_cause() {
        let m = held_joint();
        assert!((m.span(1) - 0.009).abs() < 1e-15 && (m.reference_span(1) - 0.9).abs() < 1e-15);
        let w = warnings(&m, &[facts("shoulder", 0.0, 100.0), facts("wrist", 1.0, 100.0)]);
        assert_eq!(w.len(), 1, "only the wrist: {w:?}");
        assert!(w[0].starts_with("joint 'wrist' does not follow"), "{}", w[0]);
        assert!(w[0].contains("dry friction 1 N m exceeds the largest commanded torque 0.01100 N m"), "{}", w[0]);
        assert!(!w[0].contains("effort limit") && !w[0].contains("position limit"), "no cause the run did not show: {}", w[0]);
    }

    #[test]
    fn friction_below_the_commands_is_not_named() {
        // The same motion with 0.005 N m of friction (below the 0.011 N m commanded): the
        // joint still does not follow, and no cause is visible.
        let w = warnings(&held_joint(), &[facts("shoulder", 0.0, 100.0), facts("wrist", 0.005, 100.0)]);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("no cause visible") && !w[0].contains("exceeds"), "{}", w[0]);
    }

    #[test]
    fn friction_holding_a_still_joint_is_named_though_a_command_exceeds_it() {
        // A command of 2 N m (gravity's share, say) exceeds the 1 N m friction, but the joint
        // stood still (speed 1e-4 < 1e-3 rad/s) on every step: friction is named.
        let w = warnings(&held_with(2.0, 1e-4), &[facts("shoulder", 0.0, 100.0), facts("wrist", 1.0, 100.0)]);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("dry friction 1 N m likely held it: it stood still (|q'| < 0.001), away from its limits and unclipped, on 100% of the steps, though the command reached 2.000 N m"), "{}", w[0]);
        // Just above the still speed (2e-3 rad/s) it moves: not named.
        let w = warnings(&held_with(2.0, 2e-3), &[facts("shoulder", 0.0, 100.0), facts("wrist", 1.0, 100.0)]);
        assert!(w.len() == 1 && w[0].contains("no cause visible"), "{w:?}");
        // Friction under 1% of the largest command (0.015 N m against 2 N m) is not named.
        let w = warnings(&held_with(2.0, 1e-4), &[facts("shoulder", 0.0, 100.0), facts("wrist", 0.015, 100.0)]);
        assert!(w.len() == 1 && w[0].contains("no cause visible"), "{w:?}");
        // Moving (0.01 rad/s), it is not named; without friction, standing still names nothing.
        let w = warnings(&held_with(2.0, 0.01), &[facts("shoulder", 0.0, 100.0), facts("wrist", 1.0, 100.0)]);
        assert!(w.len() == 1 && w[0].contains("no cause visible"), "{w:?}");
        let w = warnings(&held_with(2.0, 1e-4), &[facts("shoulder", 0.0, 100.0), facts("wrist", 0.0, 100.0)]);
        assert!(w.len() == 1 && w[0].contains("no cause visible"), "{w:?}");
        // Still on 3 of 10 steps (30% >= 25%): named; on 2 (20%): not.
        let still_on = |n: usize, limit: bool| {
            let mut m = Motion::new(1);
            for k in 0..10 {
                m.push(&[0.0], &[if k < n { 0.0 } else { 0.01 }], &[0.1 * k as f64], &[2.0], &[false], &[limit]);
            }
            warnings(&m, &[facts("wrist", 1.0, 100.0)])
        };
        assert!(still_on(3, false)[0].contains("likely held it") && still_on(3, false)[0].contains("on 30% of the steps"), "{:?}", still_on(3, false));
        assert!(still_on(2, false)[0].contains("no cause visible"), "{:?}", still_on(2, false));
        // Standing still at a position limit is the limit's doing, not friction's.
        let w = still_on(10, true);
        assert!(!w[0].contains("friction") && w[0].contains("at a position limit on 100% of the steps"), "{w:?}");
    }

    #[test]
    fn a_joint_saturated_over_half_the_run_is_named_with_the_effort_limit() {
        // 6 of 10 steps clipped at 2 N m, with a full span: it does not follow by saturation.
        let mut m = Motion::new(1);
        for k in 0..10 {
            let x = 0.1 * k as f64;
            m.push(&[x], &[1.0], &[x], &[3.0], &[k < 6], &[k >= 8]);
        }
        let w = warnings(&m, &[facts("elbow", 0.0, 2.0)]);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("at its effort limit on 60% of the steps") && w[0].contains("the effort limit 2 N m clipped the command on 60%"), "{}", w[0]);
        assert!(w[0].contains("at a position limit on 20% of the steps") && !w[0].contains("position span"), "{}", w[0]);
        // 5 of 10 is not over half: no warning.
        let mut m = Motion::new(1);
        for k in 0..10 {
            m.push(&[0.1 * k as f64], &[1.0], &[0.1 * k as f64], &[3.0], &[k < 5], &[false]);
        }
        assert!(warnings(&m, &[facts("elbow", 0.0, 2.0)]).is_empty());
    }
}
