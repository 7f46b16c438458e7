//! Issue 22, item 7: the default log `runs/smc-seed1.mcap` ignored the arm, so a second arm's
//! run was refused over the first one's log; and training episodes were as long as the run.
//! Now a default name carries the URDF's file stem off the paper's arm, and `[training]
//! episode_s` sets the episodes' length (absent: the run's), recorded in the weights file.

mod common;
use armlab::outputs::default_log;
use armlab::scenario::{ControllerKind, Scenario, TrainingConfig};
use common::urdf_path;
use std::path::Path;

#[test]
fn default_log_names_carry_the_arm_off_the_papers() {
    let s = |urdf: &str| Scenario { urdf: urdf.into(), controller: ControllerKind::Annsmc, seed: 3, ..Scenario::default() };
    assert_eq!(default_log(&s("urdf/two_link.urdf")), Path::new("runs/annsmc-seed3.mcap"));
    assert_eq!(default_log(&s("/elsewhere/two_link.urdf")), Path::new("runs/annsmc-seed3.mcap"));
    assert_eq!(default_log(&s("urdf/arms/ur5.urdf")), Path::new("runs/ur5-annsmc-seed3.mcap"));
    assert_eq!(default_log(&s("urdf/two_link_heavy2.urdf")), Path::new("runs/two_link_heavy2-annsmc-seed3.mcap"));
}

#[test]
fn training_episodes_have_their_own_length() {
    // A 1 s run whose training episodes last 0.25 s: 250 steps each at dt = 1 ms.
    let mut s = Scenario { urdf: urdf_path("two_link.urdf"), duration: 1.0, controller: ControllerKind::Nnsmc, ..Scenario::default() };
    s.training = TrainingConfig { episodes: 2, episode_s: Some(0.25), ..TrainingConfig::default() };
    s.validate().unwrap();
    let w = armlab::train::train(&s, &mut |_, _| {}).unwrap();
    assert_eq!(w.provenance.duration, 0.25);
    assert_eq!(w.provenance.training.episode_s, Some(0.25));
    assert_eq!(w.provenance.loss_per_episode.len(), 2);
    // The same training as a 0.25 s scenario without the field: the same network, bit for bit
    // (the episodes are the same 250 steps on the same seeds).
    let short = Scenario { duration: 0.25, training: TrainingConfig { episode_s: None, ..s.training }, ..s.clone() };
    let direct = armlab::train::train(&short, &mut |_, _| {}).unwrap();
    assert_eq!(w.provenance.loss_per_episode, direct.provenance.loss_per_episode);
    assert_eq!((&w.wj, &w.wk), (&direct.wj, &direct.wk));
    // Absent, the episodes are the run's length (what training did before the field).
    let default = Scenario { training: TrainingConfig { episodes: 1, ..TrainingConfig::default() }, ..s.clone() };
    assert_eq!(armlab::train::train(&default, &mut |_, _| {}).unwrap().provenance.duration, 1.0);
    // A length that is not a whole number of steps is refused by name.
    let bad = Scenario { training: TrainingConfig { episode_s: Some(0.0005), ..s.training }, ..s.clone() };
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("training.episode_s") && e.contains("whole number of steps"), "{e}");
}
