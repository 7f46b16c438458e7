//! `armlab sweep --urdf A B` (issue 11, item 10): several URDFs after one `--urdf`, `--urdfs`
//! kept as its alias, and arms of different joint counts in one study: the CSV has a column per
//! joint of the largest arm, a smaller arm's rows leave the rest empty, and the file reads back.

mod common;
use common::scratch::Scratch;
#[allow(unused_imports)]
use common::CappedOutput;

use std::path::Path;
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
    let base = Scratch::new("chain-sweep");
    let csv = sweep("--urdf", &base.join("a"));
    let lines: Vec<&str> = csv.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    assert!(header.contains(&"ise_3") && !header.contains(&"ise_4"), "{}", lines[0]);
    let rows = &lines[1..];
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
    plain_csv(&base.join("a/runs.csv"), &csv);
}

/// RFC 4180, strictly: fields separated by commas, a quoted field doubles its quotes and
/// nothing follows its closing quote, every record has the header's field count. `None` on
/// any departure.
fn strict_csv(text: &str) -> Option<Vec<Vec<String>>> {
    let mut records = Vec::new();
    for line in text.lines() {
        let mut fields = Vec::new();
        let mut chars = line.chars().peekable();
        loop {
            let mut f = String::new();
            if chars.peek() == Some(&'"') {
                chars.next();
                loop {
                    match chars.next()? {
                        '"' if chars.peek() == Some(&'"') => {
                            chars.next();
                            f.push('"');
                        }
                        '"' => break,
                        c => f.push(c),
                    }
                }
                if !matches!(chars.peek(), None | Some(',')) {
                    return None;
                }
            } else {
                while let Some(&c) = chars.peek() {
                    if c == ',' {
                        break;
                    }
                    if c == '"' {
                        return None;
                    }
                    f.push(c);
                    chars.next();
                }
            }
            fields.push(f);
            if chars.next().is_none() {
                break;
            }
        }
        records.push(fields);
    }
    let width = records.first()?.len();
    records.iter().all(|r| r.len() == width).then_some(records)
}

/// `runs.csv` is plain data (issue 20, item 6): its first line is the header, read with no
/// options by a strict RFC 4180 reader and, where Python is on the machine, by Python's `csv`
/// module (`pandas.read_csv` takes the same first line as its header).
fn plain_csv(path: &Path, text: &str) {
    let records = strict_csv(text).unwrap_or_else(|| panic!("{}: not strict CSV:\n{text}", path.display()));
    assert_eq!(records[0][..3], ["index", "urdf", "urdf_sha256"], "the first line is the header");
    assert_eq!(records.len(), 1 + 8, "a header and 8 rows");
    let ise1 = records[0].iter().position(|h| h == "ise_1").unwrap();
    for r in &records[1..] {
        assert!(r[ise1].parse::<f64>().is_ok_and(f64::is_finite), "{r:?}");
    }
    let py = "import csv, sys\nrows = list(csv.DictReader(open(sys.argv[1], newline='')))\nassert len(rows) == 8, len(rows)\nassert all(float(r['ise_1']) >= 0 and r['seed'] in ('1', '2') for r in rows)\nprint(len(rows), sorted(rows[0])[:2])";
    match Command::new("python3").arg("-c").arg(py).arg(path).output() {
        Ok(o) => assert!(o.status.success(), "Python's csv on {}: {}", path.display(), String::from_utf8_lossy(&o.stderr)),
        Err(e) => eprintln!("python3 is not on this machine ({e}): runs.csv checked with the strict reader only"),
    }
}
