//! URDF mesh URIs to files. `package://NAME/rest` is the ROS convention: the folder of the
//! package named NAME, found (in this order) under the `--package-path` folders, under the
//! folders of `ROS_PACKAGE_PATH`, and upward from the URDF's folder; a package is a folder that
//! holds a `package.xml`, named by that file's `<name>` (or, without one, by the folder). When
//! no package has the name, a folder of that name holding a `package.xml` is taken (a
//! description whose folder and `<name>` differ, as repositories often ship them).
//! `file://PATH` is PATH. Anything else without a scheme is a path relative to the URDF's folder
//! (the URDF specification); other schemes (`http://`, ...) are refused, since armlab fetches
//! nothing at run time.

use super::problem::MeshProblem;
use std::path::{Path, PathBuf};

/// How deep below a search folder a package may sit (ROS searches the tree; a bound keeps a
/// mistaken `/` from walking the disk).
const MAX_DEPTH: usize = 4;

/// Where `package://` URIs are looked for.
#[derive(Debug, Clone, Default)]
pub struct PackageSearch {
    /// The URDF's folder (relative URIs, and the upward search).
    pub urdf_dir: PathBuf,
    /// `--package-path` folders, in order.
    pub package_paths: Vec<PathBuf>,
    /// `ROS_PACKAGE_PATH`'s folders, in order (the caller reads the variable).
    pub ros_package_path: Vec<PathBuf>,
}

impl PackageSearch {
    /// A search from a URDF file, with `--package-path` folders and the value of
    /// `ROS_PACKAGE_PATH` (colon-separated; `None` when unset).
    pub fn new(urdf: &Path, package_paths: &[PathBuf], ros_package_path: Option<&str>) -> Self {
        PackageSearch {
            // A bare file name's folder is the working one (`.`), not "" (which canonicalizes
            // to nothing, and the upward search would see no folder).
            urdf_dir: urdf.parent().filter(|p| !p.as_os_str().is_empty()).map_or_else(|| PathBuf::from("."), Path::to_path_buf),
            package_paths: package_paths.to_vec(),
            ros_package_path: ros_package_path
                .map(|v| v.split(':').filter(|s| !s.is_empty()).map(PathBuf::from).collect())
                .unwrap_or_default(),
        }
    }
}

/// The file a mesh URI names; an error says which URI and why.
pub fn resolve(uri: &str, search: &PackageSearch) -> Result<PathBuf, MeshProblem> {
    let path = if let Some(rest) = uri.strip_prefix("package://") {
        let (name, inner) = rest.split_once('/').ok_or_else(|| MeshProblem::new(uri, "a package URI needs package://NAME/PATH"))?;
        if name.is_empty() {
            return Err(MeshProblem::new(uri, "empty package name"));
        }
        let root = find_package(name, search).ok_or_else(|| MeshProblem::new(uri, format!("package `{name}` not found (searched {}); pass --package-path DIR", searched(search))))?;
        root.join(inner)
    } else if let Some(rest) = uri.strip_prefix("file://") {
        PathBuf::from(rest)
    } else if let Some((scheme, _)) = uri.split_once("://") {
        return Err(MeshProblem::new(uri, format!("URI scheme `{scheme}://` is not supported (armlab reads local files only)")));
    } else {
        let p = Path::new(uri);
        if p.is_absolute() { p.to_path_buf() } else { search.urdf_dir.join(p) }
    };
    if path.is_file() {
        Ok(path)
    } else {
        Err(MeshProblem::new(uri, format!("{} does not exist", path.display())))
    }
}

/// The package's name: `package.xml`'s `<name>`, else the folder's.
fn package_name(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("package.xml")).ok()?;
    let named = text
        .split_once("<name>")
        .and_then(|(_, r)| r.split_once("</name>"))
        .map(|(n, _)| n.trim().to_string())
        .filter(|n| !n.is_empty());
    named.or_else(|| dir.file_name().map(|n| n.to_string_lossy().into_owned()))
}

/// The folders a `package://` search looks in, for the message when it finds nothing.
fn searched(search: &PackageSearch) -> String {
    let list = |v: &[PathBuf]| if v.is_empty() { "none".to_string() } else { v.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ") };
    let start = std::fs::canonicalize(&search.urdf_dir).unwrap_or_else(|_| search.urdf_dir.clone());
    format!(
        "below --package-path: {}; below ROS_PACKAGE_PATH: {} ({MAX_DEPTH} levels deep); {} and the {} folders above it",
        list(&search.package_paths),
        list(&search.ros_package_path),
        start.display(),
        start.ancestors().count().saturating_sub(1)
    )
}

/// How a folder holding a `package.xml` may match `package://NAME`.
#[derive(Clone, Copy)]
enum Match {
    /// Its `package.xml` names it NAME.
    Named,
    /// The folder is called NAME.
    Folder,
}

fn matches(dir: &Path, name: &str, how: Match) -> bool {
    dir.join("package.xml").is_file()
        && match how {
            Match::Named => package_name(dir).as_deref() == Some(name),
            Match::Folder => dir.file_name().is_some_and(|f| f == name),
        }
}

/// A package folder matching `name` at or below `dir` (depth-first, sorted, bounded).
fn find_below(name: &str, dir: &Path, depth: usize, how: Match) -> Option<PathBuf> {
    if matches(dir, name, how) {
        return Some(dir.to_path_buf());
    }
    if depth == 0 {
        return None;
    }
    let mut subdirs: Vec<PathBuf> = std::fs::read_dir(dir).ok()?.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.is_dir()).collect();
    subdirs.sort();
    subdirs.iter().find_map(|d| find_below(name, d, depth - 1, how))
}

fn find_package(name: &str, search: &PackageSearch) -> Option<PathBuf> {
    let roots = search.package_paths.iter().chain(&search.ros_package_path);
    for how in [Match::Named, Match::Folder] {
        if let Some(p) = roots.clone().find_map(|r| find_below(name, r, MAX_DEPTH, how)) {
            return Some(p);
        }
    }
    // Upward from the URDF: the URDF usually sits inside its own package (pkg/urdf/arm.urdf),
    // or beside it in a workspace.
    let start = std::fs::canonicalize(&search.urdf_dir).unwrap_or_else(|_| search.urdf_dir.clone());
    for dir in start.ancestors() {
        if dir.join("package.xml").is_file() && package_name(dir).as_deref() == Some(name) {
            return Some(dir.to_path_buf());
        }
        let child = dir.join(name);
        if child.join("package.xml").is_file() {
            return Some(child);
        }
    }
    None
}
