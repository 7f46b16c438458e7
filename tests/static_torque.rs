//! The default reference keeps gravity within half of each joint's effort (issue 32, item 2;
//! src/static_torque.rs). The arm here is a shoulder whose range centre holds its limb 1 rad
//! below horizontal, where gravity needs more than the shoulder's 2 N m: the humanoid arm's
//! case. Its gravity torques have a closed form (a two-link arm in a vertical plane), from
//! which the expected centre and shares are computed here, independently of the RNEA the rule
//! uses:
//!   q about +y, so a link along x at angle q has its centre of mass at height -l sin q;
//!   G_1 = -g [(m1 lc1 + m2 l1) cos q1 + m2 lc2 cos(q1 + q2)],  G_2 = -g m2 lc2 cos(q1 + q2),
//! with m1 = 1 kg, lc1 = 0.25 m, l1 = 0.5 m, m2 = 0.2 kg, lc2 = 0.1 m: A = 0.35, B = 0.02 kg m.
//! With amplitudes 0.2 rad (given; the centres are still the defaults) the swing is
//! q = c + 0.2 sin(0.5 t) on both joints.

mod common;

use armlab::joints::PerJoint;
use armlab::reference::{Reference, Sines};
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};

const G: f64 = 9.81;
const A: f64 = 0.35;
const B: f64 = 0.02;

/// The shoulder arm: joint 'shoulder' range [-1, 3] (centre 1.0), 'elbow' [-2.5, 2.5]
/// (centre 0), both `effort` N m.
fn shoulder(effort: f64) -> String {
    format!(
        r#"<robot name="shoulder">
  <link name="base_link"/>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="upper"/>
    <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="3" effort="{effort}" velocity="10"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0.25 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0208" iyz="0" izz="0.0208"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="{effort}" velocity="10"/>
  </joint>
  <link name="fore">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="7e-4" iyz="0" izz="7e-4"/></inertial>
  </link>
</robot>
"#
    )
}

/// The closed form's worst share `max |G_j| / effort` over the swing `c + 0.2 s`, s in [-1, 1]
/// (2001 points).
fn worst_share(c: [f64; 2], effort: f64) -> f64 {
    worst_share_at(c, effort, 1000)
}

/// The same at `2 k + 1` points of the swing.
fn worst_share_at(c: [f64; 2], effort: f64, k: usize) -> f64 {
    (0..=2 * k)
        .map(|i| {
            let s = 0.2 * (i as f64 / k as f64 - 1.0);
            let (q1, q2) = (c[0] + s, c[1] + s);
            let g1 = -G * (A * q1.cos() + B * (q1 + q2).cos());
            let g2 = -G * B * (q1 + q2).cos();
            g1.abs().max(g2.abs()) / effort
        })
        .fold(0.0, f64::max)
}

fn scenario(urdf: &std::path::Path, center: Option<Vec<f64>>, duration: f64) -> Scenario {
    let reference = Reference::Sines(Sines { amplitude: Some(PerJoint::all(0.2)), center: center.map(PerJoint::each), ..Sines::default() });
    Scenario { urdf: urdf.to_path_buf(), controller: ControllerKind::Smc, duration, reference: Some(reference), ..Scenario::default() }
}

#[test]
fn a_range_centre_gravity_cannot_hold_moves_to_where_it_needs_half_the_effort() {
    let (_arm, path, _dir) = common::arm_from_text(&shoulder(2.0), "shoulder.urdf");
    // Before: at the range centres (1, 0) gravity needs 128% of the shoulder's effort.
    let before = worst_share([1.0, 0.0], 2.0);
    // g (A cos 0.8 + B cos 0.6) / 2 = 9.81 (0.243848 + 0.016507) / 2 = 1.27704 (at s = -0.2).
    assert!((before - 1.27704).abs() < 1e-4, "{before}");
    // The expected centre: the smallest move of the shoulder (towards hanging, q1 = pi/2; the
    // elbow cannot help: B g = 0.2 N m) that brings the worst share to 0.5, by bisection on the
    // closed form (the share falls monotonically from 1 to pi/2: the swing's lower end nears
    // hanging; at pi/2 it is g (A sin 0.2 + B sin 0.4) / 2 = 0.379).
    let (mut lo, mut hi) = (1.0, std::f64::consts::FRAC_PI_2);
    assert!(worst_share([hi, 0.0], 2.0) < 0.5);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if worst_share([mid, 0.0], 2.0) <= 0.5 { hi = mid } else { lo = mid }
    }
    let s = Setup::from_scenario(&scenario(&path, None, 1.0)).unwrap();
    let c = s.trajectory.center();
    eprintln!("centres (1, 0) -> ({:.6}, {:.6}); expected shoulder {hi:.6}; share {before:.4} -> {:.4}", c[0], c[1], worst_share([c[0], c[1]], 2.0));
    // The rule samples 64 points a period, among them the swing's ends (sin = -1 at the 48th),
    // so its boundary is the closed form's to the bisection's precision.
    assert!((c[0] - hi).abs() < 1e-6, "shoulder centre {} against {hi}", c[0]);
    assert_eq!(c[1], 0.0, "the elbow keeps its centre");
    let after = worst_share([c[0], c[1]], 2.0);
    assert!(after <= 0.5 + 1e-9 && after > 0.5 - 1e-6, "worst share after {after}");
    // A notice says what moved and by how much, and nothing is a warning.
    let n = s.reference_notices.join("; ");
    for word in [
        "src/static_torque.rs",
        "the centre of 'shoulder' moved 1.0000 -> 1.5021",
        "gravity needs 127.7% of the 2 N m effort of 'shoulder' -> 50.0% of the 2 N m effort of 'shoulder'",
        "centres [1.0000, 0.0000] -> [1.5021, 0.0000]; gravity now needs at most 50% of each joint's effort limit along the reference",
    ] {
        assert!(n.contains(word), "the notice lacks {word}: {n}");
    }
    assert!(s.reference_warnings.is_empty(), "{:?}", s.reference_warnings);
    // The recorded scenario holds the moved centre, so a rerun starts there too; the initial
    // state is the moved centre.
    let Some(Reference::Sines(r)) = &s.scenario().reference else { panic!("sines") };
    assert_eq!(r.center.as_ref().unwrap().values(), c.as_slice());
    assert_eq!(s.initial.q, c);
}

#[test]
fn the_moved_centre_ends_the_clipping_and_given_centres_are_kept_with_a_warning() {
    let (_arm, path, _dir) = common::arm_from_text(&shoulder(2.0), "shoulder.urdf");
    let run = |center: Option<Vec<f64>>| {
        // 14 s: the sine's whole period (4 pi s), so the swing reaches q1 = 0.8.
        let setup = Setup::from_scenario(&scenario(&path, center, 14.0)).unwrap();
        let out = armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &LogOptions { record_tape: false, ..Default::default() }).unwrap();
        (setup, out.report)
    };
    // Given the range centres (the default before the rule): kept, with a warning naming the
    // shoulder and its share; the command is clipped on most steps.
    let (given, before) = run(Some(vec![1.0, 0.0]));
    assert_eq!(given.trajectory.center().as_slice(), [1.0, 0.0]);
    assert!(given.reference_notices.is_empty(), "{:?}", given.reference_notices);
    let w = given.reference_warnings.join("; ");
    assert!(w.contains("gravity alone needs 127.7% of the 2 N m effort of 'shoulder' somewhere along the swing of the reference's given centres [1.0000, 0.0000]"), "{w}");
    assert!(before.warnings.iter().any(|x| x.contains("gravity alone needs 127.7%")), "{:?}", before.warnings);
    // The default: the command is not clipped at all.
    let (_, after) = run(None);
    let (sb, sa) = (before.metrics.saturated_fraction[0], after.metrics.saturated_fraction[0]);
    eprintln!("shoulder clipped on {:.1}% of steps at the range centres, {:.1}% at the moved centre; ISE {:?} -> {:?}", 100.0 * sb, 100.0 * sa, before.metrics.ise, after.metrics.ise);
    // Measured: 43.4% clipped (where the swing needs more than 2 N m, about s < -0.02, and the
    // fall after), ISE 0.139 and 12.4 -> 3e-6 and 3e-5.
    assert!(sb > 0.40 && sb < 0.47, "{sb}");
    assert_eq!(sa, 0.0);
    for j in 0..2 {
        assert!(after.metrics.ise[j] < 1e-3 * before.metrics.ise[j], "joint {}: {:?} -> {:?}", j + 1, before.metrics.ise, after.metrics.ise);
    }
}

#[test]
fn where_no_move_brings_gravity_within_the_effort_it_is_a_warning() {
    // At 0.5 N m even hanging (q1 = pi/2 +- 0.2) needs g (A sin 0.2 + B sin 0.4) / 0.5 =
    // 9.81 (0.069534 + 0.007788) / 0.5 = 1.5171 of the effort; folding the forearm back up
    // offsets some of it. The rule lowers the share as far as it can and warns.
    let (_arm, path, _dir) = common::arm_from_text(&shoulder(0.5), "weak_shoulder.urdf");
    let s = Setup::from_scenario(&scenario(&path, None, 1.0)).unwrap();
    let c = s.trajectory.center();
    let best = worst_share([c[0], c[1]], 0.5);
    // The least worst share over every pair of centres (the closed form on a 0.01 rad grid of
    // the centre ranges, [-1 + 0.2 + 0.08, 3 - 0.28] x [-2.5 + 0.2 + 0.1, 2.2]: the swing
    // keeps 2% of each range from the limits; 101 points of each swing).
    let mut least = f64::INFINITY;
    for i in 0..=344 {
        for k in 0..=440 {
            least = least.min(worst_share_at([-0.72 + 0.01 * i as f64, -2.2 + 0.01 * k as f64], 0.5, 50));
        }
    }
    eprintln!("centres {:?}: share {best:.4}; the least over all centres {least:.4}", c.as_slice());
    // Measured: 1.3007 at (1.6199, -2.0379), the forearm folded back up; the grid's least
    // 1.3013. One centre at a time stops at hanging, 1.5171 (without the pair search this fails).
    assert!(best > 1.0 && best < 1.001 * least && best > 0.998 * least, "{best} against the least {least}");
    let w = s.reference_warnings.join("; ");
    assert!(w.contains(&format!("gravity alone needs {:.1}% of the 0.5 N m effort of 'shoulder' somewhere along the reference's swing, more than the limit", 100.0 * best)) && w.contains("choose other centres with --ref-center"), "{w}");
    assert!(!w.contains("budget"), "{w}");
    let n = s.reference_notices.iter().find(|n| n.contains("src/static_torque.rs")).expect("a notice");
    assert!(n.contains(&format!("the 50% target was not reached: gravity still needs {:.1}% of the 0.5 N m effort of 'shoulder'", 100.0 * best)), "{n}");
}

/// `G = dV/dq` by central differences of the potential energy `V = -sum m g . c` (the bodies'
/// centres of mass placed by forward kinematics, not by the RNEA recursion the rule uses).
fn gravity_by_energy(model: &armlab::dynamics::Model, q: &[f64]) -> Vec<f64> {
    let mut data = armlab::dynamics::Data::new(model);
    let h = 1e-6;
    (0..q.len())
        .map(|i| {
            let (mut p, mut m) = (q.to_vec(), q.to_vec());
            p[i] += h;
            m[i] -= h;
            (armlab::dynamics::potential_energy(model, &mut data, &p) - armlab::dynamics::potential_energy(model, &mut data, &m)) / (2.0 * h)
        })
        .collect()
}

#[test]
// -1.5708 is the Panda's joint 4 range centre, (-3.0718 - 0.0698) / 2, not pi / 2.
#[allow(clippy::approx_constant)]
fn shipped_arms_beyond_half_their_effort_move_and_the_others_keep_their_centres() {
    // The worst share along the default swing (amplitudes 0.5 rad, or a quarter of a smaller
    // range; all joints in phase), by energy differences at 2001 points of the swing.
    let share = |s: &Setup| {
        let model = armlab::dynamics::Model::from_chain(&s.arm.chain);
        let Some(Reference::Sines(r)) = &s.scenario().reference else { panic!("sines") };
        let (c, a) = (r.center.as_ref().unwrap().values().to_vec(), r.amplitude.as_ref().unwrap().values().to_vec());
        let mut worst: f64 = 0.0;
        for k in 0..=2000 {
            let sn = (std::f64::consts::PI * (k as f64 / 1000.0 - 1.0)).sin();
            let q: Vec<f64> = c.iter().zip(&a).map(|(c, a)| c + a * sn).collect();
            for (g, e) in gravity_by_energy(&model, &q).iter().zip(&model.effort) {
                worst = worst.max(g.abs() / e);
            }
        }
        worst
    };
    let default = |name: &str| {
        let s = Scenario { urdf: common::urdf_path(name), controller: ControllerKind::Smc, duration: 1.0, ..Scenario::default() };
        Setup::from_scenario(&s).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    // (arm, the joint that moves, its centre before and after, the worst share before the rule
    // as the notice prints it: measured on this revision, a regression guard).
    for (name, moved, from, to, before) in [
        ("arms/panda.urdf", 1, 1.0, 1.1539, "52.5% of the 87 N m effort of 'panda_joint2'"),
        ("arms/panda_hand.urdf", 3, -1.5708, -1.9452, "58.0% of the 87 N m effort of 'panda_joint2'"),
        ("arms/panda_payload.urdf", 3, -1.5708, -1.9932, "59.8% of the 87 N m effort of 'panda_joint2'"),
        ("arms/three_link_payload.urdf", 0, 0.0, -0.7302, "52.3% of the 60 N m effort of 'joint1'"),
    ] {
        let s = default(name);
        let after = share(&s);
        let n = s.reference_notices.iter().find(|n| n.contains("src/static_torque.rs")).unwrap_or_else(|| panic!("{name}: {:?}", s.reference_notices));
        eprintln!("{name}: worst share {after:.4}; {n}");
        // By energy differences at 2001 points of the swing; the rule's 65 can miss a peak
        // between two (the Panda: 0.500023).
        assert!(after <= 0.5 * (1.0 + 1e-4) && after > 0.5 - 1e-4, "{name}: {after}");
        let c = s.trajectory.center();
        assert!((c[moved] - to).abs() < 1e-4, "{name}: joint {} centre {} (measured {to})", moved + 1, c[moved]);
        let joint = &s.arm.chain.joints[moved].name;
        assert!(n.contains(&format!("the centre of '{joint}' moved {from:.4} -> {to:.4} (gravity needs {before} -> 50.0%")), "{name}: {n}");
    }
    for name in ["arms/three_link.urdf", "arms/ur5.urdf", "arms/ur5_payload.urdf"] {
        let s = default(name);
        let after = share(&s);
        assert!(after < 0.5, "{name}: {after}");
        assert!(!s.reference_notices.iter().any(|n| n.contains("src/static_torque.rs")), "{name}: {:?}", s.reference_notices);
        let ranges: Vec<f64> = s.arm.limits().iter().map(|l| l.map_or(0.0, |(lo, hi)| 0.5 * (lo + hi))).collect();
        assert_eq!(s.trajectory.center().as_slice(), ranges.as_slice(), "{name}");
    }
}

#[test]
fn a_long_chains_search_ends_within_its_budget_and_says_so() {
    // 40 joints of 1 kg on 0.2 m links with 50 N m each: gravity needs many times the proximal
    // joints' effort wherever the centres are. The search stops on its budget (counted in
    // evaluations, so the same centres every time), and the notice and warning say it did.
    let (_arm, path, _dir) = common::arm_from_text(&common::serial_arm(40, ""), "forty.urdf");
    let setup = || {
        let s = Scenario { urdf: path.clone(), controller: ControllerKind::Smc, duration: 0.01, ..Scenario::default() };
        Setup::from_scenario(&s).unwrap()
    };
    let (a, b) = (setup(), setup());
    assert_eq!(a.trajectory.center(), b.trajectory.center(), "the same centres");
    let n = a.reference_notices.iter().find(|n| n.contains("src/static_torque.rs")).expect("a notice");
    assert!(n.contains("the 50% target was not reached (the search's budget ran out)"), "{n}");
    let w = a.reference_warnings.join("; ");
    assert!(w.contains("could not lower it to 50%: its search's budget ran out"), "{w}");
}

#[test]
fn the_moved_swings_margin_is_the_parity_checks_near_limit_distance() {
    // A moved swing keeps at least this from a limit, so the parity diagnosis never calls it
    // near one.
    assert_eq!(armlab::static_torque::MIN_LIMIT_MARGIN, armlab::parity::NEAR_LIMIT);
}

#[test]
fn where_no_centre_can_move_the_centres_are_kept_with_a_notice() {
    // Amplitudes (1.95, 2.4) rad leave no centre room: the shoulder's range [-1, 3] less the
    // swing and the 0.08 margin on each side is [1.03, 0.97], the elbow's [0, 0]. The swing
    // (q1, q2) = (1 + 1.95 s, 2.4 s) passes the shoulder through horizontal: by the closed form
    // gravity needs 70.4% of 5 N m at worst. Between half and the whole effort: a notice, no
    // warning.
    let (_arm, path, _dir) = common::arm_from_text(&shoulder(5.0), "wide_swing.urdf");
    let reference = Reference::Sines(Sines { amplitude: Some(PerJoint::each([1.95, 2.4])), ..Sines::default() });
    let s = Scenario { urdf: path.clone(), controller: ControllerKind::Smc, duration: 1.0, reference: Some(reference), ..Scenario::default() };
    let s = Setup::from_scenario(&s).unwrap();
    assert_eq!(s.trajectory.center().as_slice(), [1.0, 0.0]);
    let expected = (0..=20000)
        .map(|k| {
            let sn = k as f64 / 10000.0 - 1.0;
            let (q1, q2) = (1.0 + 1.95 * sn, 2.4 * sn);
            (G * (A * q1.cos() + B * (q1 + q2).cos())).abs() / 5.0
        })
        .fold(0.0, f64::max);
    let n = s.reference_notices.iter().find(|n| n.contains("src/static_torque.rs")).unwrap_or_else(|| panic!("no notice: {:?}", s.reference_notices));
    let printed = format!("reference centres kept: gravity needs {:.1}% of the 5 N m effort of 'shoulder' along the reference, more than the 50%", 100.0 * expected);
    assert!(n.contains(&printed) && n.contains("no move of the centres lowers it"), "{n} (expected {printed})");
    assert!(s.reference_warnings.is_empty(), "{:?}", s.reference_warnings);
}
