//! `armlab sweep --urdf A B` (issue 11, item 10): several URDFs after one `--urdf`, `--urdfs`
//! kept as its alias, and arms of different joint counts in one study: the CSV has a column per
//! joint of the largest arm, a smaller arm's rows leave the rest empty, and the file reads back.

mod common;
#[allow(unused_imports)]
use common::CappedOutput;

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn sweep(flag: &str, out: &Path) -> String {
    let two = root().join("urdf/two_link.urdf");
    let three = root().join("urdf/arms/three_link.urdf");
    let o = Command::new(env!("CARGO_BIN_EXE_armlab"))
        .args(["sweep", flag])
        .arg(&two)
        .arg(&three)
        .args(["--controllers", "smc", "pid", "--seeds", "2", "--duration", "0.5", "--jobs", "1", "--force", "--out"])
        .arg(out)
        .output_capped();
    assert!(o.status.success(), "{flag}: {}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out.join("runs.csv")).unwrap()
}

#[test]
fn one_urdf_flag_takes_several_arms_of_different_joint_counts() {
    let base: PathBuf = std::env::temp_dir().join(format!("armlab-chain-sweep-{}", std::process::id()));
    let csv = sweep("--urdf", &base.join("a"));
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("# armlab-study "));
    let header: Vec<&str> = lines[1].split(',').collect();
    assert!(header.contains(&"ise_3") && !header.contains(&"ise_4"), "{}", lines[1]);
    let rows = &lines[2..];
    assert_eq!(rows.len(), 2 * 2 * 2, "2 arms x 2 controllers x 2 seeds");
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (urdf, ise3, status) = (col("urdf"), col("ise_3"), col("status"));
    for r in rows {
        let f: Vec<&str> = r.split(',').collect();
        assert_eq!(f.len(), header.len(), "{r}");
        assert_eq!(f[status], "ok", "{r}");
        // The two-link arm has no third joint; three_link has one.
        assert_eq!(f[ise3].is_empty(), f[urdf].ends_with("two_link.urdf"), "{r}");
    }
    let parsed = armlab::sweep::read_csv(&base.join("a/runs.csv")).unwrap();
    let joints: Vec<usize> = parsed.rows.iter().map(|r| r.joints()).collect();
    assert!(joints.contains(&2) && joints.contains(&3), "{joints:?}");
    // `--urdfs` is the same flag: the same study, the same rows.
    assert_eq!(sweep("--urdfs", &base.join("b")), csv);
    assert!(base.join("a/summary.md").is_file());
}
