//! Regression (issue 31): results were served for an experiment that was not run. A sweep of a
//! payload arm against a nominal URDF, swept again after the nominal file was edited in place
//! (a link's mass 1.5 -> 3.0), said "already complete ... nothing to run" and kept the old
//! numbers; with `--force` it reran, but took the network trained for the old nominal from the
//! cache. The study id, the network cache key and the first-run parity key named the nominal
//! file by its path. Now each keys on `armlab::identity::of`, which covers the files' bytes;
//! these tests edit a file in place and check that every cache misses, and copy a file to
//! another path and check that every cache still hits (identity is content, not path).

mod common;
use common::scratch::Scratch;
use armlab::parity::first_run::{check, FirstRun};
use armlab::scenario::{ControllerKind, NominalSpec, Scenario};
use armlab::sweep::{run_shard, training_key, Action, ArmEntry, Shard, SweepSpec};
use std::path::Path;

/// A scratch folder of this test, removed by the caller.
fn scratch(name: &str) -> Scratch {
    Scratch::new(&format!("identity-{name}"))
}

/// The three-link arm's URDF text with link 2's mass `m` (1.5 kg as shipped).
fn three_link_with_link2_mass(m: &str) -> String {
    let text = std::fs::read_to_string(common::urdf_path("arms/three_link.urdf")).unwrap();
    assert_eq!(text.matches(r#"<mass value="1.5"/>"#).count(), 1, "the shipped three-link arm has one link of 1.5 kg");
    text.replace(r#"<mass value="1.5"/>"#, &format!(r#"<mass value="{m}"/>"#))
}

fn spec(nominal: &Path, out: &Path, force: bool) -> SweepSpec {
    let base = Scenario {
        duration: 1.0,
        nominal: NominalSpec::Path(nominal.to_path_buf()),
        training: armlab::train::TrainingConfig { episodes: 1, ..Default::default() },
        ..Scenario::default()
    };
    SweepSpec {
        base,
        arms: vec![ArmEntry::plain(common::urdf_path("arms/three_link_payload.urdf"))],
        controllers: vec![ControllerKind::Smc, ControllerKind::Nnsmc],
        seeds: vec![1],
        shard: Shard::ALL,
        jobs: 1,
        out_dir: out.to_path_buf(),
        logs: false,
        force,
    }
}

/// Joint 1's ISE of `controller` in a shard's rows.
fn ise(rows: &[armlab::sweep::Row], controller: &str) -> f64 {
    let r = rows.iter().find(|r| r.controller == controller).unwrap();
    assert_eq!(r.status, "ok", "{r:?}");
    r.values[0][0]
}

#[test]
fn a_nominal_file_edited_in_place_is_another_study_and_another_network() {
    let d = scratch("sweep");
    let nominal = d.join("nominal.urdf");
    std::fs::write(&nominal, three_link_with_link2_mass("1.5")).unwrap();
    let out = d.join("out");
    let first = run_shard(&spec(&nominal, &out, false), &|_| {}).unwrap();
    assert_eq!((first.action, first.trained, first.cached), (Action::Ran, 1, 0));
    // The same files again: complete, nothing to run.
    let again = run_shard(&spec(&nominal, &out, false), &|_| {}).unwrap();
    assert_eq!(again.action, Action::Skipped);

    // The nominal edited in place: another study, refused in the old study's folder...
    std::fs::write(&nominal, three_link_with_link2_mass("3.0")).unwrap();
    let e = run_shard(&spec(&nominal, &out, false), &|_| {}).unwrap_err().to_string();
    assert!(e.contains("another content"), "the refusal says a file's content changed: {e}");
    assert_ne!(again.study.id(), armlab::sweep::Study::new(&spec(&nominal, &out, false).base, &spec(&nominal, &out, false).arms, &[ControllerKind::Smc, ControllerKind::Nnsmc], &[1]).unwrap().0.id());
    // ... and forced, it reruns and trains a new network instead of taking the cached one.
    let forced = run_shard(&spec(&nominal, &out, true), &|_| {}).unwrap();
    assert_eq!((forced.trained, forced.cached), (1, 0), "a network trained for the old nominal was taken from the cache");
    // Its numbers are those of a fresh folder, bit for bit, and not the old ones.
    let fresh = run_shard(&spec(&nominal, &d.join("fresh"), false), &|_| {}).unwrap();
    for c in ["smc", "nnsmc"] {
        assert_eq!(ise(&forced.rows, c).to_bits(), ise(&fresh.rows, c).to_bits(), "{c}");
        assert_ne!(ise(&forced.rows, c), ise(&first.rows, c), "{c}: the old nominal's number");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn the_network_key_is_the_content_of_the_files_not_their_paths() {
    let d = scratch("key");
    let arm = common::arm("arms/three_link_payload.urdf");
    let (a, b) = (d.join("a.urdf"), d.join("b.urdf"));
    std::fs::write(&a, three_link_with_link2_mass("1.5")).unwrap();
    std::fs::write(&b, three_link_with_link2_mass("1.5")).unwrap();
    let s = |p: &Path| Scenario { nominal: NominalSpec::Path(p.to_path_buf()), urdf: common::urdf_path("arms/three_link_payload.urdf"), ..Scenario::default() };
    let key_a = training_key(&arm, &s(&a)).unwrap();
    assert_eq!(key_a, training_key(&arm, &s(&b)).unwrap(), "the same bytes at another path");
    std::fs::write(&b, three_link_with_link2_mass("3.0")).unwrap();
    assert_ne!(key_a, training_key(&arm, &s(&b)).unwrap(), "another nominal content");
    // The run's own controller and seed do not decide its network; its training plan does.
    assert_eq!(key_a, training_key(&arm, &Scenario { controller: ControllerKind::Annsmc, seed: 9, ..s(&a) }).unwrap());
    let more = armlab::train::TrainingConfig { episodes: 6, ..Default::default() };
    assert_ne!(key_a, training_key(&arm, &Scenario { training: more, ..s(&a) }).unwrap());
    // A missing nominal file is an error that names it, not a key.
    let e = training_key(&arm, &s(&d.join("gone.urdf"))).unwrap_err().to_string();
    assert!(e.contains("gone.urdf"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn the_first_run_verdict_is_keyed_on_the_urdf_bytes() {
    let d = scratch("parity");
    let cache = d.join("cache");
    let urdf = d.join("arm.urdf");
    std::fs::write(&urdf, three_link_with_link2_mass("1.5")).unwrap();
    let s = Scenario { urdf: urdf.clone(), ..Scenario::default() };
    let verdict = |s: &Scenario| match check(s, Some(&cache)) {
        FirstRun::Checked { verdict, cached, .. } => (verdict.key, cached),
        other => panic!("not checked: {other:?}"),
    };
    let (key, cached) = verdict(&s);
    assert!(!cached);
    assert_eq!(verdict(&s), (key.clone(), true), "the same file: read from the cache");
    // The same bytes under another name: the same configuration.
    let copy = d.join("copy.urdf");
    std::fs::copy(&urdf, &copy).unwrap();
    assert_eq!(verdict(&Scenario { urdf: copy, ..s.clone() }), (key.clone(), true));
    // Edited in place (the robot's name unchanged): checked again.
    std::fs::write(&urdf, three_link_with_link2_mass("3.0")).unwrap();
    let (edited, cached) = verdict(&s);
    assert!(!cached, "a verdict of the old URDF was served");
    assert_ne!(edited, key);
    std::fs::remove_dir_all(&d).ok();
}

/// A weights file is part of the identity by its content: the same JSON reformatted (another
/// key order, white space) is the same experiment; another network is another.
#[test]
fn a_weights_file_counts_by_its_content_not_its_formatting() {
    let dir = Scratch::new("identity-weights");
    let (a, b, c) = (dir.join("a.json"), dir.join("b.json"), dir.join("c.json"));
    std::fs::write(&a, r#"{"wk":[1.0,2.0],"wj":[3.0]}"#).unwrap();
    std::fs::write(&b, "{\n  \"wj\": [3.0],\n  \"wk\": [1.0, 2.0]\n}\n").unwrap();
    std::fs::write(&c, r#"{"wk":[1.0,2.5],"wj":[3.0]}"#).unwrap();
    let urdf = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/two_link.urdf");
    let id = |w: &std::path::Path| armlab::identity::of(&armlab::Scenario { urdf: urdf.clone(), weights: Some(w.to_path_buf()), ..Default::default() }).unwrap().hash;
    assert_eq!(id(&a), id(&b), "reformatted");
    assert_ne!(id(&a), id(&c), "another network");
}
