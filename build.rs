//! Build identity: a hash of the source that this armlab is built from (src/, Cargo.toml,
//! Cargo.lock, and the core crate's core/src/ and core/Cargo.toml), as `ARMLAB_BUILD`. A sweep's
//! study fingerprint records it, so that shards of two different builds (after a `git pull` and a
//! rebuild, say) are never merged as one study, even though the crate version did not change.
//! FNV-1a (64 bit) over the sorted relative paths and the bytes of each file: stable across
//! machines and toolchains, needs no dependency, and needs no git (a source tarball builds the
//! same identity).

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else { return };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into()));
    let mut list = vec![root.join("Cargo.toml"), root.join("Cargo.lock"), root.join("core/Cargo.toml")];
    files(&root.join("src"), &mut list);
    files(&root.join("core/src"), &mut list);
    let mut rel: Vec<(String, PathBuf)> =
        list.into_iter().map(|p| (p.strip_prefix(&root).unwrap_or(&p).to_string_lossy().replace('\\', "/"), p)).collect();
    rel.sort();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for (name, path) in &rel {
        eat(name.as_bytes());
        eat(&[0]);
        eat(&std::fs::read(path).unwrap_or_default());
        eat(&[0]);
    }
    println!("cargo:rustc-env=ARMLAB_BUILD={h:016x}");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=Cargo.lock");
    println!("cargo:rerun-if-changed=core/src");
    println!("cargo:rerun-if-changed=core/Cargo.toml");
}
