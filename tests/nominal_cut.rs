//! A nominal file longer than the true arm (issue 31, item 4): `Chain::nominal_of` ends the
//! nominal chain at the true tip, and says so. The true arm is three_link without its third link
//! and joint (written here); the nominal is the whole three_link, whose `joint3` lies beyond the
//! true tip `link2`. The cut is named in the setup, the header and the run's warnings; a nominal
//! that ends where the true arm does (three_link's own file) gives no notice.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, NominalSpec, Scenario};
use armlab::controller::nominal::Nominal;
use nalgebra::DVector;
use std::path::PathBuf;

fn three_link() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/arms/three_link.urdf")
}

/// three_link's text without `link3` and `joint3` (its lines from `<link name="link3">` to the
/// end of `joint3`).
fn two_of_three() -> String {
    let text = std::fs::read_to_string(three_link()).unwrap();
    let start = text.find("<link name=\"link3\">").unwrap();
    let end = text[start..].find("</joint>").unwrap() + start + "</joint>".len();
    assert!(text[start..end].contains("<joint name=\"joint3\""));
    format!("{}{}", &text[..start], &text[end..])
}

#[test]
fn a_longer_nominal_is_cut_at_the_true_tip_with_a_notice() {
    let dir = Scratch::new("nominal-cut");
    let urdf = dir.join("two_of_three.urdf");
    std::fs::write(&urdf, two_of_three()).unwrap();
    let s = Scenario { urdf: urdf.clone(), controller: ControllerKind::Smc, duration: 0.05, nominal: NominalSpec::Path(three_link()), ..Scenario::default() };
    let setup = Setup::from_scenario(&s).unwrap();
    let notice = setup.nominal_notice.clone().expect("the cut is noticed");
    // joint3's range [-3.1, 3.1] holds 0, so it is welded at 0.
    for part in ["three_link.urdf", "longer than the true arm", "cut at the true tip 'link2'", "1 movable joint(s)", "joint3 = 0"] {
        assert!(notice.contains(part), "{part:?} not in {notice}");
    }
    let header = armlab::header::header(&setup, &s);
    assert!(header.contains(&notice), "{header}");
    let out = armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &LogOptions::default()).unwrap();
    assert!(out.report.notices.contains(&notice) && !out.report.warnings.contains(&notice), "{:?} {:?}", out.report.notices, out.report.warnings);

    // The nominal's welded third link is in its model: its mass matrix is three_link's at
    // q3 = 0 (the upper-left 2x2 of the 3-joint model, read by CRBA from the whole file).
    let whole = armlab::chain::Chain::from_file(three_link(), None, &[]).unwrap();
    let mut full = Nominal::chain(armlab::dynamics::Model::from_chain(&whole.without_friction()));
    let m3 = full.mass_matrix(&DVector::from_vec(vec![0.3, -0.4, 0.0])).clone();
    let mut cut = setup.nominal.clone();
    let m2 = cut.mass_matrix(&DVector::from_vec(vec![0.3, -0.4])).clone();
    for i in 0..2 {
        for j in 0..2 {
            assert!((m2[(i, j)] - m3[(i, j)]).abs() < 1e-12, "M[{i}][{j}]: {} vs {}", m2[(i, j)], m3[(i, j)]);
        }
    }

    // A nominal file that ends where the true arm does: no notice.
    let same = Scenario { urdf: three_link(), nominal: NominalSpec::Path(three_link()), ..s };
    assert_eq!(Setup::from_scenario(&same).unwrap().nominal_notice, None);
    std::fs::remove_dir_all(&dir).ok();
}
