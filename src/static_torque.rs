//! The default reference kept within the joints' effort (issue 32, item 2).
//!
//! The default centres are the joints' range centres (`reference::Sines::defaults_for`). On an
//! arm whose range centre holds a long or heavy limb out sideways, gravity alone can need more
//! torque there than the joint's effort limit: the command is then clipped on most steps and no
//! controller can follow. The rule measures each joint's *gravity share*, the static torque
//! `|G_j(q)|` (eq. 1's `G`, from the arm's own chain by RNEA) over its effort limit, at the
//! centre and along the reference (`q(t) = c + a sin(w t + phi)` sampled over the slowest
//! joint's period, [`WINDOW_PERIODS`] of them when the frequencies differ, at least
//! [`PER_PERIOD`] points per period of the fastest: so the centres do not depend on the run's
//! duration, but do on the reference's amplitudes, frequencies and phases), and keeps the worst share over the joints at most [`SHARE`], half the effort:
//! - applied to default centres only (centres the user gives are kept, with a warning when
//!   gravity alone needs more than a joint's effort somewhere along their swing), after the
//!   singular-centre rule (`crate::singular`): a joint that rule moved off an alignment may
//!   only move further from it, and no move puts two joints' axes on one line at the centres;
//! - a joint's centre may take its *centre range* `[lo + a + m, hi - a - m]`, `m` =
//!   [`LIMIT_MARGIN`] of its range or 0.05 rad (m) if more, so that its swing keeps that much of its range from each
//!   limit (a continuous joint: a full turn about its centre; a prismatic joint without limits
//!   is not moved);
//! - while the worst share is above [`SHARE`], each joint's centre is tried at [`GRID`] points
//!   of its centre range, the worst joint first and then outwards from it. Among the tries
//!   that bring the worst share to at most [`SHARE`], the smallest move (as a fraction of the
//!   joint's range) is taken, and brought back towards the old centre by bisection to
//!   the nearest point that still does. When no single move does, the try with the lowest worst
//!   share is taken (refined on [`REFINE`] finer grids about it) and the search repeats (3n
//!   rounds at most); when no single centre lowers it by a thousandth (at hanging, a joint's
//!   swing is as bad on either side), the worst joint and a neighbour are tried together on
//!   grids about their centres (a limb folded back: [`pair_move`]), and the search goes on from
//!   the best;
//! - the search stops after a budget of [`BUDGET`] evaluations (deterministic: evaluations,
//!   not seconds), so a long chain's ends in a bounded time; the final bisection is outside
//!   the budget, and a search the budget cut short says so;
//! - when the search ends above [`SHARE`], the best centres found are kept and the notice says
//!   the target was not reached; if gravity then still needs more than the effort limit
//!   somewhere along the reference, that is a warning.
//!
//! Each move is reported with the centres before and after and the worst share before and
//! after, as a notice. The paper's arm (its own reference), an arm without effort limits and an
//! arm whose range centres need at most half the effort keep their centres. The rule reads the
//! true arm (the effort it must hold is the plant's): an arm with a payload the controller does
//! not know can get other centres than the same arm without it.

use crate::chain::Chain;
use crate::singular::centres_text as fmt;
use crate::dynamics::{gravity, Data, JointType, Model};
use nalgebra::DVector;

/// The largest share of a joint's effort limit gravity may need along a default reference.
pub const SHARE: f64 = 0.5;
/// Reference times sampled over the slowest joint's period, at least (and the centre itself).
pub const SAMPLES: usize = 64;
/// At least this many samples per period of the fastest joint (so a fast joint's swing is
/// seen), up to [`MAX_SAMPLES`].
pub const PER_PERIOD: usize = 16;
/// The most samples of a reference.
pub const MAX_SAMPLES: usize = 2048;
/// The slowest joint's periods sampled when the frequencies differ (their combinations change
/// from one period to the next: 0.5 and 0.7 rad/s meet again after 5).
pub const WINDOW_PERIODS: f64 = 8.0;
/// The share of a joint's range its moved swing keeps from each limit.
pub const LIMIT_MARGIN: f64 = 0.02;
/// And at least this (rad or m): the parity check's near-limit distance (`parity::NEAR_LIMIT`,
/// equal by a test; not imported, as the parity check sits above the resolver), so that a
/// moved swing is never diagnosed as near a limit.
pub const MIN_LIMIT_MARGIN: f64 = 0.05;
/// Candidate centres tried per joint and round.
pub const GRID: usize = 41;
/// A round that lowers the worst share by less than this fraction has stalled.
pub const STALL: f64 = 1e-3;
/// The search's budget, in units of `n^2` per pass of the gravity over `n` joints (the pass
/// and the alignment check of a try together grow about so): 327 000 passes (5 000 tries of
/// 65 samples) at 7 joints, 10 000 at 40; a 7-joint arm's round of single moves takes about
/// 19 000 passes, a pair search about 117 000.
pub const BUDGET: usize = 16_000_000;
/// Candidate centres per joint of a pair moved together.
pub const PAIR_GRID: usize = 15;
/// The spans of a pair's grids, as fractions of each joint's centre range either side.
pub const PAIR_SPANS: [f64; 2] = [0.5, 0.05];
/// Finer grids (each a fifth of the last, 11 points) about a round's best when it does not
/// bring the share to [`SHARE`].
pub const REFINE: usize = 4;

/// The worst gravity share along a reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Share {
    /// `max_j max_t |G_j(q(t))| / effort_j` (0 without effort limits).
    pub value: f64,
    /// The joint where it is reached (0-based).
    pub joint: usize,
}

/// The offsets `a sin(w t + phi)` of a reference from its centres over the slowest joint's
/// period `2 pi / min |w|` ([`WINDOW_PERIODS`] of them when the frequencies differ; none when
/// no joint moves), at [`SAMPLES`] times or [`PER_PERIOD`] per period of the fastest joint if
/// more (at most [`MAX_SAMPLES`]), with the centre itself first.
pub fn offsets(amplitude: &[f64], omega: &[f64], phase: &[f64]) -> Vec<Vec<f64>> {
    let moving = || omega.iter().zip(amplitude).filter(|(w, a)| **w != 0.0 && **a != 0.0).map(|(w, _)| w.abs());
    let (slowest, fastest) = (moving().fold(f64::INFINITY, f64::min), moving().fold(0.0, f64::max));
    // Equal frequencies repeat each period; unequal ones meet in other combinations later on.
    let periods = if fastest > slowest { WINDOW_PERIODS } else { 1.0 };
    let period = if slowest.is_finite() { periods * 2.0 * std::f64::consts::PI / slowest } else { 0.0 };
    let samples = if slowest.is_finite() { ((periods * PER_PERIOD as f64 * fastest / slowest).ceil() as usize).clamp(SAMPLES, MAX_SAMPLES) } else { SAMPLES };
    let mut out = vec![vec![0.0; amplitude.len()]];
    for k in 0..samples {
        let t = period * k as f64 / samples as f64;
        out.push((0..amplitude.len()).map(|i| amplitude[i] * (omega[i] * t + phase[i]).sin()).collect());
    }
    out
}

/// The worst gravity share of `model`'s joints along the reference `centres + offsets`.
pub fn worst_share(model: &Model, centres: &[f64], offsets: &[Vec<f64>]) -> Share {
    Search::new(model, offsets).exact(centres)
}

/// The rule's evaluations of the share, within a budget of [`BUDGET`], so that a long chain's
/// search ends in a bounded time.
struct Search<'a> {
    model: &'a Model,
    offsets: &'a [Vec<f64>],
    data: Data,
    q: Vec<f64>,
    left: usize,
}

impl<'a> Search<'a> {
    fn new(model: &'a Model, offsets: &'a [Vec<f64>]) -> Self {
        Search { model, offsets, data: Data::new(model), q: vec![0.0; model.nv()], left: BUDGET }
    }

    /// Whether the budget is spent.
    fn spent(&self) -> bool {
        self.left == 0
    }

    /// The worst share at `centres`, or, once it reaches `stop`, a share at least `stop` (the
    /// rest of the swing is not evaluated: the caller only needs to know it is not below);
    /// infinite once the budget is spent (no try is then taken).
    fn bounded(&mut self, centres: &[f64], stop: f64) -> Share {
        if self.spent() {
            return Share { value: f64::INFINITY, joint: 0 };
        }
        self.measure(centres, stop)
    }

    /// The worst share at `centres`, whatever the budget.
    fn exact(&mut self, centres: &[f64]) -> Share {
        self.measure(centres, f64::INFINITY)
    }

    fn measure(&mut self, centres: &[f64], stop: f64) -> Share {
        let mut worst = Share { value: 0.0, joint: 0 };
        for d in self.offsets {
            for i in 0..self.q.len() {
                self.q[i] = centres[i] + d[i];
            }
            self.left = self.left.saturating_sub(self.q.len().pow(2));
            let g = gravity(self.model, &mut self.data, &self.q);
            for (j, (&gj, &e)) in g.iter().zip(&self.model.effort).enumerate() {
                let share = if e.is_finite() && e > 0.0 { gj.abs() / e } else { 0.0 };
                if share > worst.value {
                    worst = Share { value: share, joint: j };
                }
            }
            if worst.value >= stop {
                break;
            }
        }
        worst
    }

}

/// One centre moved to lower the gravity share.
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    pub joint: usize,
    pub from: f64,
    pub to: f64,
    /// The worst share before and after the move.
    pub before: Share,
    pub after: Share,
}

/// What the rule did to the centres.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub centres: Vec<f64>,
    pub moves: Vec<Move>,
    /// The worst share at the centres first given and at the ones kept.
    pub before: Share,
    pub after: Share,
    /// Whether the search's budget ran out (a smaller move, or a lower share, may exist).
    pub cut_short: bool,
}

/// The interval a joint's centre may take: its swing `c +- a` inside its limits by
/// [`LIMIT_MARGIN`] of its range (at least [`MIN_LIMIT_MARGIN`]), and inside `fence` (a joint the singular rule moved may
/// only go further from the alignment); a continuous joint's a full turn about `c`. `None`
/// when that leaves no room, or for a prismatic joint without limits.
fn centre_range(model: &Model, j: usize, c: f64, a: f64, fence: (f64, f64)) -> Option<(f64, f64)> {
    let (lo, hi) = match model.limits[j] {
        None if model.joint_type[j] == JointType::Prismatic => return None,
        None => (c - std::f64::consts::PI, c + std::f64::consts::PI),
        Some((lo, hi)) => {
            let m = (LIMIT_MARGIN * (hi - lo)).max(MIN_LIMIT_MARGIN);
            (lo + a + m, hi - a - m)
        }
    };
    let (lo, hi) = (lo.max(fence.0), hi.min(fence.1));
    (hi > lo).then_some((lo, hi))
}

/// A joint's range (a full turn for a continuous joint): what a move is measured against.
fn span(model: &Model, j: usize) -> f64 {
    model.limits[j].map_or(2.0 * std::f64::consts::PI, |(lo, hi)| hi - lo)
}

/// The fences of the joints the singular rule moved: each may only move further from the
/// alignment it was moved off (beyond its moved centre, on the side it moved to).
pub fn fences(n: usize, singular: &[crate::singular::Move]) -> Vec<(f64, f64)> {
    let mut out = vec![(f64::NEG_INFINITY, f64::INFINITY); n];
    for m in singular {
        out[m.joint] = if m.to >= m.from { (m.to, f64::INFINITY) } else { (f64::NEG_INFINITY, m.to) };
    }
    out
}

/// Moves the default `centres` (after the singular rule) by the module's rule; `offsets` from
/// [`offsets`], `amplitudes` the reference's, `fences` from [`fences`].
pub fn lower_gravity_share(model: &Model, centres: &[f64], amplitudes: &[f64], offsets: &[Vec<f64>], fences: &[(f64, f64)]) -> Outcome {
    let n = centres.len();
    let mut search = Search::new(model, offsets);
    let mut c = centres.to_vec();
    let before = search.exact(&c);
    let mut now = before;
    let mut moves = Vec::new();
    let aligned = |c: &[f64]| crate::singular::aligned_pair(model, c).is_some();
    let range = |j: usize, c: &[f64]| centre_range(model, j, c[j], amplitudes[j].abs(), fences[j]);
    for _round in 0..3 * n {
        if now.value <= SHARE || search.spent() {
            break;
        }
        // The best try: (feasible, move as a fraction of the joint's range, share, joint, centre).
        let mut best: Option<(bool, f64, Share, usize, f64)> = None;
        // The worst joint first, then outwards from it (what a cut-short search tries).
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&j| (j.abs_diff(now.joint), j));
        for j in order {
            let Some((lo, hi)) = range(j, &c) else { continue };
            for k in 0..GRID {
                let v = lo + (hi - lo) * k as f64 / (GRID - 1) as f64;
                let mut tried = c.clone();
                tried[j] = v;
                let share = search.bounded(&tried, now.value);
                if share.value >= now.value || aligned(&tried) {
                    continue;
                }
                let feasible = share.value <= SHARE;
                let step = (v - c[j]).abs() / span(model, j);
                let better = match best {
                    None => true,
                    Some((bf, bs, bsh, ..)) => match (feasible, bf) {
                        (true, false) => true,
                        (false, true) => false,
                        (true, true) => step < bs,
                        (false, false) => share.value < bsh.value,
                    },
                };
                if better {
                    best = Some((feasible, step, share, j, v));
                }
            }
        }
        // When no single centre brings it to SHARE and none lowers it by a thousandth (at
        // hanging, a joint's swing is as bad on either side), the worst joint and a neighbour
        // moved together, as folding a limb does.
        let stalled = best.is_none_or(|(feasible, _, share, ..)| !feasible && share.value > now.value * (1.0 - STALL));
        if stalled && let Some((j, cj, ck, share)) = pair_move(&mut search, &c, &range, now.joint, best.map_or(now, |b| b.2)) {
            for (joint, to) in [(j, cj), (j + 1, ck)] {
                if to != c[joint] {
                    moves.push(Move { joint, from: c[joint], to, before: now, after: share });
                }
            }
            (c[j], c[j + 1], now) = (cj, ck, share);
            continue;
        }
        let Some((feasible, _, mut share, j, mut v)) = best else { break };
        if !feasible {
            // The grid's best, refined: the lowest share on finer grids about it.
            let Some((lo, hi)) = range(j, &c) else { break };
            let mut h = (hi - lo) / (GRID - 1) as f64;
            for _ in 0..REFINE {
                for k in 0..=10 {
                    let x = (v - h + 0.2 * h * k as f64).clamp(lo, hi);
                    let mut tried = c.clone();
                    tried[j] = x;
                    let s = search.bounded(&tried, share.value);
                    if s.value < share.value && !aligned(&tried) {
                        (share, v) = (s, x);
                    }
                }
                h *= 0.2;
            }
        }
        let mut after = share;
        if share.value <= SHARE {
            // The nearest centre on the way back that still keeps the share at SHARE (outside
            // the budget: 40 halvings).
            let (mut near, mut far) = (c[j], v);
            for _ in 0..40 {
                let mid = 0.5 * (near + far);
                let mut tried = c.clone();
                tried[j] = mid;
                if search.measure(&tried, SHARE.next_up()).value <= SHARE && !aligned(&tried) {
                    far = mid;
                } else {
                    near = mid;
                }
            }
            v = far;
            let mut kept = c.clone();
            kept[j] = v;
            after = search.exact(&kept);
        }
        moves.push(Move { joint: j, from: c[j], to: v, before: now, after });
        c[j] = v;
        now = after;
    }
    let cut_short = search.spent();
    Outcome { centres: c, moves, before, after: now, cut_short }
}

/// A joint's centre range at the centres `c` (see [`centre_range`]).
type CentreRange<'a> = dyn Fn(usize, &[f64]) -> Option<(f64, f64)> + 'a;

/// The best move of the worst joint `w` and a neighbour (`(w - 1, w)` or `(w, w + 1)`)
/// together, on [`PAIR_GRID`]-point grids about their centres spanning each of [`PAIR_SPANS`]
/// of its centre range either side (a valley can be narrow in one joint and wide in the
/// other), if one lowers the worst share below `now`: (the pair's first joint, their new
/// centres, the share).
fn pair_move(search: &mut Search, c: &[f64], range: &CentreRange, w: usize, now: Share) -> Option<(usize, f64, f64, Share)> {
    let mut best: Option<(usize, f64, f64, Share)> = None;
    let at = |k: usize| 2.0 * k as f64 / (PAIR_GRID - 1) as f64 - 1.0;
    for j in [w.checked_sub(1), Some(w)].into_iter().flatten().filter(|&j| j + 1 < c.len()) {
        let (Some((lo1, hi1)), Some((lo2, hi2))) = (range(j, c), range(j + 1, c)) else { continue };
        for (&sa, &sb) in PAIR_SPANS.iter().flat_map(|a| PAIR_SPANS.iter().map(move |b| (a, b))) {
            for (a, b) in (0..PAIR_GRID).flat_map(|a| (0..PAIR_GRID).map(move |b| (a, b))) {
                let mut tried = c.to_vec();
                tried[j] = (c[j] + sa * (hi1 - lo1) * at(a)).clamp(lo1, hi1);
                tried[j + 1] = (c[j + 1] + sb * (hi2 - lo2) * at(b)).clamp(lo2, hi2);
                let bar = best.map_or(now.value, |b| b.3.value);
                let share = search.bounded(&tried, bar);
                if share.value < bar && crate::singular::aligned_pair(search.model, &tried).is_none() {
                    best = Some((j, tried[j], tried[j + 1], share));
                }
            }
        }
    }
    best
}

/// What the rule did, a notice, and a reference gravity cannot be held along, a warning.
pub use crate::singular::Findings;


fn effort_unit(model: &Model, j: usize) -> &'static str {
    if model.joint_type[j] == JointType::Prismatic { "N" } else { "N m" }
}

/// "51.2% of the 87 N m effort of 'panda_joint2'".
fn share_text(chain: &Chain, model: &Model, s: Share) -> String {
    format!("{:.1}% of the {} {} effort of '{}'", 100.0 * s.value, model.effort[s.joint], effort_unit(model, s.joint), chain.joints[s.joint].name)
}

/// The report lines of the rule's outcome on `chain`.
pub fn describe(chain: &Chain, model: &Model, before: &[f64], out: &Outcome) -> Findings {
    let name = |i: usize| chain.joints[i].name.as_str();
    let share = |s: Share| share_text(chain, model, s);
    let mut findings = Findings::default();
    if !out.moves.is_empty() {
        let what: Vec<String> =
            out.moves.iter().map(|m| format!("the centre of '{}' moved {:.4} -> {:.4} (gravity needs {} -> {})", name(m.joint), m.from, m.to, share(m.before), share(m.after))).collect();
        let outcome = if out.after.value <= SHARE {
            format!(
                "gravity now needs at most {:.0}% of each joint's effort limit along the reference{}",
                100.0 * SHARE,
                if out.cut_short { " (the search's budget ran out: a smaller move may exist)" } else { "" }
            )
        } else {
            format!(
                "the {:.0}% target was not reached{}: gravity still needs {}",
                100.0 * SHARE,
                if out.cut_short { " (the search's budget ran out)" } else { "" },
                share(out.after)
            )
        };
        findings.notice = Some(format!(
            "reference centres moved to lower gravity's share of the joints' effort limits (the rule of src/static_torque.rs): {}; centres {} -> {}; {outcome}",
            what.join("; "),
            fmt(before),
            fmt(&out.centres)
        ));
    }
    if out.moves.is_empty() && out.after.value > SHARE {
        findings.notice = Some(format!(
            "reference centres kept: gravity needs {} along the reference, more than the {:.0}% the rule of src/static_torque.rs aims at, and no move of the centres lowers it{}",
            share(out.after),
            100.0 * SHARE,
            if out.cut_short { " within the search's budget" } else { "" }
        ));
    }
    if out.after.value > 1.0 {
        findings.warning = Some(format!(
            "gravity alone needs {} somewhere along the reference's swing, more than the limit, at the centres {} (the rule of src/static_torque.rs could not lower it to {:.0}%{}): the command will be clipped there; choose other centres with --ref-center",
            share(out.after),
            fmt(&out.centres),
            100.0 * SHARE,
            if out.cut_short { ": its search's budget ran out" } else { "" }
        ));
    }
    findings
}

/// A warning when gravity alone needs more than a joint's effort somewhere along the swing of
/// the user's reference (the rule moves only default centres).
pub fn warn_given(chain: &Chain, model: &Model, centres: &DVector<f64>, offsets: &[Vec<f64>]) -> Option<String> {
    let s = worst_share(model, centres.as_slice(), offsets);
    (s.value > 1.0).then(|| {
        format!(
            "gravity alone needs {} somewhere along the swing of the reference's given centres {}, more than the limit: the command will be clipped there (a run shorter than the swing's period may not reach it); the default centres are chosen within {:.0}% of each joint's effort, given ones are kept",
            share_text(chain, model, s),
            fmt(centres.as_slice()),
            100.0 * SHARE
        )
    })
}

/// The rule applied to a reference resolved for `chain`: default centres (`defaulted`) are
/// moved (a joint in `singular`, the singular rule's moves, only further from its alignment),
/// given ones only warned about. The lines for the report.
pub fn apply(sines: &mut crate::reference::Sines, defaulted: bool, chain: &Chain, singular: &[crate::singular::Move]) -> Findings {
    let n = chain.dof();
    let model = Model::from_chain(chain);
    let vector = |v: &Option<crate::joints::PerJoint>, f: &str| v.as_ref().and_then(|x| x.vector(n, f).ok());
    let (Some(centres), Some(amplitude)) = (vector(&sines.center, "reference.center"), vector(&sines.amplitude, "reference.amplitude")) else {
        return Findings::default();
    };
    let omega = vector(&sines.omega, "reference.omega").unwrap_or_else(|| DVector::from_element(n, crate::reference::DEFAULT_OMEGA));
    let phase = vector(&sines.phase, "reference.phase").unwrap_or_else(|| DVector::zeros(n));
    let offsets = offsets(amplitude.as_slice(), omega.as_slice(), phase.as_slice());
    if !defaulted {
        return Findings { notice: None, warning: warn_given(chain, &model, &centres, &offsets) };
    }
    let out = lower_gravity_share(&model, centres.as_slice(), amplitude.as_slice(), &offsets, &fences(n, singular));
    if !out.moves.is_empty() {
        sines.center = Some(crate::joints::PerJoint::each(out.centres.clone()));
    }
    describe(chain, &model, centres.as_slice(), &out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fast_joints_swing_is_sampled_whatever_the_slowest() {
        // w = (0.5, 16): over the slow joint's period 4 pi s the fast one turns 32 times; at 64
        // samples its phase would be a multiple of pi at each (sin = 0: its swing unseen). At
        // 16 per fast period (over 8 slow periods: 4096, capped at 2048, every pi/64 s) its
        // peaks are sampled: sin(16 t) = 1 at t = pi/32.
        let off = offsets(&[0.3, 0.2], &[0.5, 16.0], &[0.0, 0.0]);
        assert_eq!(off.len(), 1 + 2048);
        let peak = |j: usize| off.iter().map(|d| d[j].abs()).fold(0.0, f64::max);
        assert!((peak(0) - 0.3).abs() < 1e-12 && (peak(1) - 0.2).abs() < 1e-12, "{} {}", peak(0), peak(1));
        // w = (0.5, 0.7): the combination sin(0.5 t) = -1, sin(0.7 t) = 1 (t = 15 pi: 0.5 t =
        // 7.5 pi, 0.7 t = 10.5 pi) comes in the 4th slow period, not the first (where
        // sin(0.7 t) - sin(0.5 t) peaks near 1.72); the 8 periods sampled (179 points) come
        // within 1% of it (1.984).
        let off = offsets(&[1.0, 1.0], &[0.5, 0.7], &[0.0, 0.0]);
        let spread = off.iter().map(|d| d[1] - d[0]).fold(f64::MIN, f64::max);
        assert!(spread > 1.98, "{spread}");
        let first: f64 = (0..=64).map(|k| { let t = 4.0 * std::f64::consts::PI * k as f64 / 64.0; (0.7 * t).sin() - (0.5 * t).sin() }).fold(f64::MIN, f64::max);
        assert!(first < 1.8, "the first period alone: {first}");
        // Equal frequencies: 64 samples; a phase shifts the swing (sin(pi/2) = 1 at t = 0).
        let off = offsets(&[0.3], &[0.5], &[std::f64::consts::FRAC_PI_2]);
        assert_eq!(off.len(), 65);
        assert_eq!(off[0], [0.0]);
        assert!((off[1][0] - 0.3).abs() < 1e-15, "{:?}", off[1]);
        // A joint with no amplitude does not set the window, whatever its frequency: the
        // other's one period, 64 samples (a 0.05 rad/s joint would make it 8 of 40 pi s).
        assert_eq!(offsets(&[0.3, 0.0], &[0.5, 0.05], &[0.0, 0.0]).len(), 65);
        // No joint moves: the centre alone (and the samples, all zero).
        assert!(offsets(&[0.0, 0.0], &[0.5, 0.5], &[0.0, 0.0]).iter().all(|d| d.iter().all(|x| *x == 0.0)));
    }

    fn two_joint_model(lower: &str, upper: &str, kind: &str) -> Model {
        let text = format!(
            r#"<robot name="r"><link name="a"/><link name="b"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
            <joint name="j" type="{kind}"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit lower="{lower}" upper="{upper}" effort="10" velocity="1"/></joint></robot>"#
        );
        Model::from_chain(&Chain::from_urdf_str(&text, "r.urdf", None, &[]).unwrap())
    }

    #[test]
    fn a_centre_range_keeps_the_swing_off_the_limits_and_behind_the_singular_rules_fence() {
        // Limits [-2, 2], amplitude 0.5: the margin is 2% of 4 = 0.08, so [-1.42, 1.42].
        let m = two_joint_model("-2", "2", "revolute");
        let open = (f64::NEG_INFINITY, f64::INFINITY);
        let (lo, hi) = centre_range(&m, 0, 0.0, 0.5, open).unwrap();
        assert!((lo + 1.42).abs() < 1e-12 && (hi - 1.42).abs() < 1e-12, "[{lo}, {hi}]");
        // The singular rule moved the joint 0 -> 1.0: it may only go further, to [1.0, 1.42].
        let fence = fences(1, &[crate::singular::Move { pair: (0, 0), joint: 0, from: 0.0, to: 1.0 }]);
        assert_eq!(fence, [(1.0, f64::INFINITY)]);
        assert_eq!(centre_range(&m, 0, 1.0, 0.5, fence[0]), Some((1.0, hi)));
        let down = fences(1, &[crate::singular::Move { pair: (0, 0), joint: 0, from: 0.0, to: -1.0 }]);
        assert_eq!(centre_range(&m, 0, -1.0, 0.5, down[0]), Some((lo, -1.0)));
        // A swing that fills the range leaves no room; a prismatic joint without limits
        // (lower == upper) is not moved; a continuous joint turns a full turn about its centre.
        assert_eq!(centre_range(&m, 0, 0.0, 1.95, open), None);
        assert_eq!(centre_range(&two_joint_model("0", "0", "prismatic"), 0, 0.0, 0.02, open), None);
        let (lo, hi) = centre_range(&two_joint_model("0", "0", "continuous"), 0, 0.3, 0.5, open).unwrap();
        assert!((lo - (0.3 - std::f64::consts::PI)).abs() < 1e-15 && (hi - (0.3 + std::f64::consts::PI)).abs() < 1e-15);
    }
}
