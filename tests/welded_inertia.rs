//! The welded-link defect of issue 22 (item 1): a 5-joint hobby arm, written here, with a 12 g
//! jaw welded to its wrist that carries off-diagonal products of inertia (and a variant whose
//! jaw has a rotated inertial frame, and one whose jaw is a revolute joint the chain locks).
//! The engine's joint-space mass matrix must equal CRBA's (the chain's recursive algorithms,
//! an independent implementation in f64) at random states to the engine's f32 precision, and
//! SMC's closed loop on the engine must be within 2% ISE of the analytic plant's on every
//! joint.
//!
//! The cause (docs/plant.md): parry3d 0.31's `MassProperties::with_inertia_matrix`, which
//! rapier3d-urdf calls on every `<inertial>`, diagonalizes the tensor with glamx 0.3's f32
//! eigensolver, whose first eigenvector falls back to the x axis when the squared cross
//! products of `I - lambda I`'s columns are below an absolute 1e-20 (kg m^2)^4, i.e. for any
//! tensor with entries under about 1e-5 kg m^2: a 12 g jaw, a small wrist. The principal frame
//! is then wrong and the engine's link inertia another tensor.

use armlab::chain::{Chain, ChainJointKind};
use armlab::dynamics::{crba, Data, Model};
use armlab::plant::engine::{EngineConfig, EngineSpec};
use armlab::plant::{ChainRapierPlant, PlantKind};
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};

mod common;
use common::scratch::Scratch;
use common::TestRng;

/// How the jaw hangs off the wrist.
#[derive(Clone, Copy, Debug)]
enum Jaw {
    /// A fixed joint; the jaw's tensor has products of inertia.
    Fixed,
    /// A fixed joint; the jaw's inertial frame is rotated (rpy), its tensor diagonal in it.
    RotatedFrame,
    /// A revolute joint, locked by the chain (the tip is the gripper link, so the chain welds
    /// it at 0: `weld_locked` makes it a fixed joint for the engine).
    Locked,
}

/// The 5-joint arm: shoulder pan (z), shoulder lift, elbow, wrist flex (y), wrist roll (z),
/// then the gripper body and its 12 g jaw. Masses and inertias of a hobby arm (tens of grams,
/// 1e-6 to 1e-4 kg m^2), no friction and no damping (as the issue's arm).
fn arm5(jaw: Jaw) -> String {
    let link = |name: &str, m: f64, com: [f64; 3], i: [f64; 6]| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="{} {} {}" rpy="0 0 0"/><mass value="{m}"/><inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial></link>"#,
            com[0], com[1], com[2], i[0], i[1], i[2], i[3], i[4], i[5]
        )
    };
    let joint = |name: &str, kind: &str, parent: &str, child: &str, xyz: [f64; 3], axis: [f64; 3], lim: f64| {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="{} {} {}" rpy="0 0 0"/><axis xyz="{} {} {}"/><limit lower="{}" upper="{}" effort="3" velocity="5"/><dynamics damping="0" friction="0"/></joint>"#,
            xyz[0], xyz[1], xyz[2], axis[0], axis[1], axis[2], -lim, lim
        )
    };
    let mut s = String::from(r#"<?xml version="1.0"?><robot name="hobby5">"#);
    s += &link("base", 0.5, [0.0, 0.0, 0.02], [5e-4, 0.0, 0.0, 5e-4, 0.0, 5e-4]);
    s += &link("shoulder", 0.12, [0.0, 0.005, 0.025], [8e-5, 0.0, 0.0, 7e-5, 0.0, 5e-5]);
    s += &link("upper_arm", 0.10, [0.0, 0.0, 0.06], [1.4e-4, 0.0, 0.0, 1.3e-4, 0.0, 2e-5]);
    s += &link("forearm", 0.08, [0.0, 0.0, 0.05], [8e-5, 0.0, 0.0, 7.5e-5, 0.0, 1.5e-5]);
    s += &link("wrist", 0.05, [0.0, 0.0, 0.02], [1.5e-5, 0.0, 0.0, 1.4e-5, 0.0, 1e-5]);
    s += &link("gripper", 0.04, [0.0, 0.004, 0.02], [1.2e-5, 0.0, 0.0, 1e-5, 0.0, 6e-6]);
    s += &joint("shoulder_pan", "revolute", "base", "shoulder", [0.0, 0.0, 0.05], [0.0, 0.0, 1.0], 2.0);
    s += &joint("shoulder_lift", "revolute", "shoulder", "upper_arm", [0.0, 0.0, 0.05], [0.0, 1.0, 0.0], 1.8);
    s += &joint("elbow", "revolute", "upper_arm", "forearm", [0.0, 0.0, 0.12], [0.0, 1.0, 0.0], 1.8);
    s += &joint("wrist_flex", "revolute", "forearm", "wrist", [0.0, 0.0, 0.11], [0.0, 1.0, 0.0], 1.8);
    s += &joint("wrist_roll", "revolute", "wrist", "gripper", [0.0, 0.0, 0.04], [0.0, 0.0, 1.0], 2.8);
    // The jaw: 12 g, off the roll axis.
    let jaw_i = match jaw {
        Jaw::RotatedFrame => [3.0e-6, 0.0, 0.0, 2.4e-6, 0.0, 1.0e-6],
        _ => [3.0e-6, 4.0e-7, 6.0e-7, 2.6e-6, -5.0e-7, 1.1e-6],
    };
    let mut jaw_link = link("jaw", 0.012, [0.005, 0.003, 0.02], jaw_i);
    if let Jaw::RotatedFrame = jaw {
        jaw_link = jaw_link.replace(r#"rpy="0 0 0""#, r#"rpy="0.4 -0.3 0.7""#);
    }
    s += &jaw_link;
    s += &match jaw {
        Jaw::Locked => joint("jaw_joint", "revolute", "gripper", "jaw", [0.015, 0.0, 0.03], [1.0, 0.0, 0.0], 0.5),
        _ => r#"<joint name="jaw_joint" type="fixed"><parent link="gripper"/><child link="jaw"/><origin xyz="0.015 0 0.03" rpy="0 0 0"/></joint>"#.to_string(),
    };
    s += "</robot>";
    s
}

fn tip(jaw: Jaw) -> Option<&'static str> {
    matches!(jaw, Jaw::Locked).then_some("gripper")
}

const JAWS: [Jaw; 3] = [Jaw::Fixed, Jaw::RotatedFrame, Jaw::Locked];

/// The largest `|dM_ij| / sqrt(M_ii M_jj)` over the entries (each entry against the joints'
/// own scale, so a light wrist's row counts as much as the shoulder's).
fn scaled_difference(a: &nalgebra::DMatrix<f64>, m: &nalgebra::DMatrix<f64>) -> f64 {
    let n = m.nrows();
    let mut worst: f64 = 0.0;
    for r in 0..n {
        for c in 0..n {
            worst = worst.max((a[(r, c)] - m[(r, c)]).abs() / (m[(r, r)] * m[(c, c)]).sqrt());
        }
    }
    worst
}

fn random_q(chain: &Chain, rng: &mut TestRng) -> Vec<f64> {
    chain
        .joints
        .iter()
        .map(|j| match j.kind {
            ChainJointKind::Revolute { lower, upper } | ChainJointKind::Prismatic { lower, upper } => rng.range(lower, upper),
            ChainJointKind::Continuous => rng.range(-3.0, 3.0),
        })
        .collect()
}

#[test]
fn the_engine_mass_matrix_equals_crba_with_a_welded_jaw() {
    let mut rng = TestRng(22);
    for jaw in JAWS {
        let text = arm5(jaw);
        let chain = Chain::from_urdf_str(&text, "hobby5", tip(jaw), &[]).unwrap();
        assert_eq!(chain.dof(), 5, "{jaw:?}");
        assert_eq!(chain.joints[4].name, "wrist_roll");
        let model = Model::from_chain(&chain);
        let mut data = Data::new(&model);
        let mut engine = ChainRapierPlant::with_config(&text, &chain, 1e-3, &EngineConfig::default()).unwrap();
        let mut worst: f64 = 0.0;
        for _ in 0..50 {
            let q = random_q(&chain, &mut rng);
            engine.set_state(&q, &[0.0; 5]);
            let m_engine = engine.mass_matrix().unwrap();
            let m = crba(&model, &mut data, &q).clone();
            worst = worst.max(scaled_difference(&m_engine, &m));
        }
        println!("{jaw:?}: engine M vs CRBA, worst |dM_ij| / sqrt(M_ii M_jj) over 50 states {worst:.3e}");
        assert!(worst < 1e-5, "{jaw:?}: {worst:.3e}");
    }
}

/// SMC's ISE on the engine against the analytic plant's, joint by joint (seed 1, the default
/// scenario of an arm of the `urdf` preset).
fn ise_ratios(jaw: Jaw) -> Vec<f64> {
    let dir = Scratch::new(&format!("welded-{jaw:?}"));
    let path = dir.join("hobby5.urdf");
    std::fs::write(&path, arm5(jaw)).unwrap();
    // 8 substeps: the gap left is the engine's first-order integration, which halves with the
    // substeps (measured worst over seeds 1-3 with the fix: 7.9%, 4.1%, 2.1% and 1.0% at 1, 2,
    // 4 and 8; `armlab parity` chooses 8), while the defect's does not shrink.
    let engine = Some(EngineSpec { solver_iterations: Some(8), ..EngineSpec::default() });
    let s = Scenario { urdf: path, tip: tip(jaw).map(String::from), controller: ControllerKind::Smc, duration: 5.0, engine, ..Scenario::default() };
    let run = |s: &Scenario| {
        let setup = Setup::from_scenario(s).unwrap();
        let out = armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &LogOptions { record_tape: false, ..Default::default() }).unwrap();
        assert!(out.report.ok(), "{jaw:?}: {:?}", out.report.failure);
        out.report.metrics
    };
    let engine = run(&s);
    let analytic = run(&Scenario { plant: PlantKind::Analytic, ..s });
    std::fs::remove_dir_all(&dir).ok();
    engine.ise.iter().zip(&analytic.ise).map(|(e, a)| e / a).collect()
}

#[test]
fn closed_loop_parity_with_a_welded_jaw() {
    let mut misses = Vec::new();
    for jaw in JAWS {
        let r = ise_ratios(jaw);
        println!("{jaw:?}: ISE engine / analytic per joint {:?}", r.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>());
        for (j, x) in r.iter().enumerate() {
            if x.is_nan() || (x - 1.0).abs() > 0.02 {
                misses.push(format!("{jaw:?} joint {}: ISE ratio {x:.4}", j + 1));
            }
        }
    }
    assert!(misses.is_empty(), "outside 2%: {misses:?}");
}

/// The cause, link by link: the loader's inertia of the jaw (parry's f32 decomposition) is
/// another tensor, armlab's is the URDF's. Expected values by hand: the gripper's tensor is
/// diagonal as written; a yaw of pi/2 swaps a diagonal tensor's x and y moments.
#[test]
fn the_loader_misreads_small_tensors_and_the_engine_gets_the_urdf_s() {
    use armlab::plant::inertia::{engine_tensor, loader_mass_properties, mass_properties, relative_error, repaired};
    use nalgebra::Matrix3;
    let robot = rapier3d_urdf::urdf_rs::read_from_string(&arm5(Jaw::Fixed)).unwrap();
    let link = |name: &str| robot.links.iter().find(|l| l.name == name).unwrap().inertial.clone();
    let jaw = link("jaw");
    let i = &jaw.inertia;
    let want = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
    let loader = relative_error(&engine_tensor(&loader_mass_properties(&jaw)), &want);
    println!("jaw: the loader's tensor is off by {loader:.3e} of its largest moment");
    assert!(loader > 0.1, "the loader reads the jaw right ({loader:.3e}): the repair may no longer be needed");
    assert!(repaired(&jaw).is_some());
    assert!(relative_error(&engine_tensor(&mass_properties(&jaw)), &want) < 1e-6);
    // The gripper: diagonal, smallest moment on z.
    let gripper = link("gripper");
    let diag = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.2e-5, 1e-5, 6e-6));
    assert!(relative_error(&engine_tensor(&mass_properties(&gripper)), &diag) < 1e-6);
    // The loader puts its smallest moment on x: diag(6e-6, 1e-5, 1.2e-5) (upstream/).
    let misread = Matrix3::from_diagonal(&nalgebra::Vector3::new(6e-6, 1e-5, 1.2e-5));
    assert!(relative_error(&engine_tensor(&loader_mass_properties(&gripper)), &misread) < 1e-5);
    // A yaw of pi/2 on the inertial frame: diag(a, b, c) becomes diag(b, a, c) in the link frame.
    let mut turned = gripper.clone();
    turned.origin.rpy = rapier3d_urdf::urdf_rs::Vec3([0.0, 0.0, std::f64::consts::FRAC_PI_2]);
    let swapped = Matrix3::from_diagonal(&nalgebra::Vector3::new(1e-5, 1.2e-5, 6e-6));
    assert!(relative_error(&engine_tensor(&mass_properties(&turned)), &swapped) < 1e-6);
    // A large tensor the loader reads right is left to it (the paper's links: bit for bit).
    // The Panda's link 3 (shipped, 0.04 kg m^2, products of inertia): the loader's f32
    // decomposition is off by 2.2e-5 (its precision, not the threshold), above the tolerance,
    // so armlab's is used there too (1.9e-7); printed, not asserted.
    let panda = rapier3d_urdf::urdf_rs::read_file(common::urdf_path("arms/panda.urdf")).unwrap();
    let l3 = panda.links.iter().find(|l| l.name == "panda_link3").unwrap().inertial.clone();
    let t = l3.inertia.clone();
    let want3 = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    println!("panda_link3: the loader's tensor is off by {:.3e}, armlab's by {:.3e}", relative_error(&engine_tensor(&loader_mass_properties(&l3)), &want3), relative_error(&engine_tensor(&mass_properties(&l3)), &want3));
    let paper = rapier3d_urdf::urdf_rs::read_file(common::urdf_path("two_link.urdf")).unwrap();
    assert!(paper.links.iter().all(|l| repaired(&l.inertial).is_none()));
}
