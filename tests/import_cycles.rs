//! No module of the library imports a module that imports it: the module import graph of each
//! crate (`core/src/`, armlab-core; `src/`, armlab) has no cycle. The same check as
//! `ci/import_cycles.py`, here so that `cargo test` runs it.
//!
//! - **Which modules.** Every `.rs` file under `core/src/` and `src/` but the binary's (`main.rs`,
//!   `src/cli/`), each crate's own graph:
//!   `lib.rs` is the crate root, `a/mod.rs` and `a.rs` are `a`, `a/b.rs` is `a::b`.
//! - **Which text.** A file without its `//` comments (doc comments included) and without its
//!   `#[cfg(test)]` tail: tests may import what they like.
//! - **Which edges.** `A -> B` when A writes a `crate::`, `super::` or `self::` path that
//!   reaches B: the deepest module the path names, its last segment included (`use
//!   crate::stats;` names `stats`; `crate::error::Result` names `error`; `crate::Result` names
//!   the crate root), and for a group `x::{a, b}` each item's (`self` in it names `x`). A bare
//!   `crate`, `super` or `self`, and `pub(crate)` / `pub(super)`, name nothing. And `A -> C` when
//!   A names its child module C by a relative path (`pub use c::X`, `c::f()`).
//! - **Which cycles.** The strongly connected components of more than one module (Tarjan): a
//!   parent whose child imports it (`super::X` while the parent re-exports the child) is one, and
//!   so is a module that imports the crate root's re-exports (`crate::Result`) when the root
//!   re-exports from it. The test fails listing each, with the edges inside it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The module graph: modules by name (the crate root is `""`), and the import edges.
struct Graph {
    modules: BTreeSet<String>,
    edges: BTreeSet<(String, String)>,
}

/// The module a file under `src/` defines, from its path relative to `src/` (`/`-separated);
/// `None` for the binary's files.
fn module_of(rel: &str) -> Option<String> {
    let stem = rel.strip_suffix(".rs")?;
    if stem == "main" || stem == "cli" || stem.starts_with("cli/") {
        return None;
    }
    let mut parts: Vec<&str> = stem.split('/').collect();
    if parts.last() == Some(&"mod") {
        parts.pop();
    }
    if parts == ["lib"] {
        parts.clear();
    }
    Some(parts.join("::"))
}

/// The text the edges are read from: without `//` comments, and cut at the first `#[cfg(test)]`.
fn code_of(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for (i, line) in text.split('\n').enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(line.find("//").map_or(line, |c| &line[..c]));
    }
    if let Some(cut) = out.find("#[cfg(test)]") {
        out.truncate(cut);
    }
    out
}

fn is_word(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The length of the identifier (`[A-Za-z_][A-Za-z0-9_]*`) at the start of `s`, 0 if none.
fn ident_len(s: &str) -> usize {
    let b = s.as_bytes();
    if b.is_empty() || !(b[0].is_ascii_alphabetic() || b[0] == b'_') {
        return 0;
    }
    b.iter().take_while(|c| c.is_ascii_alphanumeric() || **c == b'_').count()
}

/// Every `crate::` / `super::` / `self::` path in `code`, as the list of paths it names: the
/// path itself, or for a group `x::{a, b as c, self}` the paths `x::a`, `x::b`, `x`.
fn paths_in(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < code.len() {
        let rest = &code[i..];
        let Some(kw) = ["crate", "super", "self"].into_iter().find(|k| rest.starts_with(k)) else {
            i += rest.chars().next().map_or(1, char::len_utf8);
            continue;
        };
        let boundary = code[..i].chars().next_back().is_none_or(|c| !is_word(c));
        if !boundary || code[..i].ends_with("pub(") {
            i += kw.len();
            continue;
        }
        // The path: the keyword and its `::ident` segments.
        let mut end = i + kw.len();
        while code[end..].starts_with("::") {
            let n = ident_len(&code[end + 2..]);
            if n == 0 {
                break;
            }
            end += 2 + n;
        }
        let path = &code[i..end];
        // A group `::{...}` (up to its first `}`, with no `;` before it), or a trailing `::`
        // (`super::*`).
        let after = &code[end..];
        let group = after.strip_prefix("::{").and_then(|g| {
            let close = g.find('}')?;
            (!g[..close].contains(';')).then_some(&g[..close])
        });
        let names = match group {
            Some(items) => {
                end += 3 + items.len() + 1;
                items
                    .split(',')
                    .filter_map(|item| {
                        let item = item.trim();
                        let item = item.split(" as ").next().unwrap_or("").trim();
                        match item {
                            "" => None,
                            "self" => Some(path.to_string()),
                            _ => Some(format!("{path}::{}", item.split("::{").next().unwrap_or(item))),
                        }
                    })
                    .collect()
            }
            None if after.starts_with("::") => {
                end += 2;
                vec![path.to_string()]
            }
            None if path.contains("::") => vec![path.to_string()],
            None => Vec::new(), // a bare `crate`, `super` or `self`
        };
        if !names.is_empty() {
            out.push(names);
        }
        i = end;
    }
    out
}

/// The module a path written in module `cur` reaches: its longest prefix that is a module.
fn resolve(path: &str, cur: &str, modules: &BTreeSet<String>) -> Option<String> {
    let mut segs: Vec<&str> = path.split("::").collect();
    let here: Vec<&str> = if cur.is_empty() { Vec::new() } else { cur.split("::").collect() };
    let mut base: Vec<&str> = match segs[0] {
        "crate" | "armlab" => Vec::new(),
        "super" => here[..here.len().saturating_sub(1)].to_vec(),
        "self" => here.clone(),
        _ => return None,
    };
    let up = segs.remove(0) == "super";
    while up && segs.first() == Some(&"super") {
        base.pop();
        segs.remove(0);
    }
    (0..=segs.len()).rev().map(|k| [&base[..], &segs[..k]].concat().join("::")).find(|c| modules.contains(c))
}

/// The graph of `files`: (path relative to `src/`, text) pairs.
fn graph(files: &[(String, String)]) -> Graph {
    let code: BTreeMap<String, String> = files.iter().filter_map(|(rel, text)| Some((module_of(rel)?, code_of(text)))).collect();
    let modules: BTreeSet<String> = code.keys().cloned().collect();
    let mut edges = BTreeSet::new();
    for (m, text) in &code {
        for names in paths_in(text) {
            for name in names {
                if let Some(r) = resolve(&name, m, &modules).filter(|r| r != m) {
                    edges.insert((m.clone(), r));
                }
            }
        }
        // Relative paths to a child module: `c::` not preceded by `:` or a word character.
        let depth = if m.is_empty() { 0 } else { m.matches("::").count() + 1 };
        for c in &modules {
            let is_child = c != m && c.matches("::").count() == depth && (m.is_empty() || c.starts_with(&format!("{m}::")));
            if !is_child {
                continue;
            }
            let name = format!("{}::", c.rsplit("::").next().unwrap_or(c));
            let named = text.match_indices(&name).any(|(at, _)| text[..at].chars().next_back().is_none_or(|p| p != ':' && !is_word(p)));
            if named {
                edges.insert((m.clone(), c.clone()));
            }
        }
    }
    Graph { modules, edges }
}

/// The strongly connected components of more than one module, each sorted, in order.
fn cycles(g: &Graph) -> Vec<Vec<String>> {
    let names: Vec<&String> = g.modules.iter().collect();
    let index_of: BTreeMap<&String, usize> = names.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let mut next: Vec<Vec<usize>> = vec![Vec::new(); names.len()];
    for (a, b) in &g.edges {
        if let (Some(&a), Some(&b)) = (index_of.get(a), index_of.get(b)) {
            next[a].push(b);
        }
    }
    // Tarjan's algorithm, iterative: (node, position in its successor list) frames.
    let n = names.len();
    let (mut index, mut low, mut on_stack) = (vec![usize::MAX; n], vec![0; n], vec![false; n]);
    let (mut stack, mut counter, mut out) = (Vec::new(), 0, Vec::new());
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut frames = vec![(root, 0)];
        index[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&(v, pos)) = frames.last() {
            if let Some(&w) = next[v].get(pos) {
                frames.last_mut().expect("a frame").1 += 1;
                if index[w] == usize::MAX {
                    index[w] = counter;
                    low[w] = counter;
                    counter += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    frames.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            frames.pop();
            if let Some(&(u, _)) = frames.last() {
                low[u] = low[u].min(low[v]);
            }
            if low[v] == index[v] {
                let mut comp = Vec::new();
                while let Some(w) = stack.pop() {
                    on_stack[w] = false;
                    comp.push(names[w].clone());
                    if w == v {
                        break;
                    }
                }
                if comp.len() > 1 {
                    comp.sort();
                    out.push(comp);
                }
            }
        }
    }
    out.sort();
    out
}

/// Every `.rs` file under `dir`, relative to `root`, `/`-separated, with its text.
fn read_rs(root: &Path, dir: &Path, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())).map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            read_rs(root, &p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let rel = p.strip_prefix(root).unwrap().components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect::<Vec<_>>().join("/");
            let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            out.push((rel, text));
        }
    }
}

/// Each cycle with the edges inside it, one line each.
fn describe(g: &Graph, cycles: &[Vec<String>]) -> String {
    let show = |m: &str| if m.is_empty() { "(crate root)".to_string() } else { m.to_string() };
    let mut s = String::new();
    for c in cycles {
        let members: BTreeSet<&String> = c.iter().collect();
        s += &format!("cycle: {}\n", c.iter().map(|m| show(m)).collect::<Vec<_>>().join(", "));
        for (a, b) in g.edges.iter().filter(|(a, b)| members.contains(a) && members.contains(b)) {
            s += &format!("    {} -> {}\n", show(a), show(b));
        }
    }
    s
}

/// The top-level modules of armlab-core (`pub mod X;` in core/src/lib.rs), which the armlab
/// crate re-exports under its own root.
fn core_modules(lib: &str) -> Vec<String> {
    lib.lines().filter_map(|l| l.trim().strip_prefix("pub mod ")?.strip_suffix(';').map(str::to_string)).collect()
}

/// The graph of one crate's `src/`, with `external` (modules of another crate re-exported at
/// this crate's root) as modules without code: leaves.
fn crate_graph(src: &Path, external: &[String]) -> Graph {
    let mut files: Vec<(String, String)> = external.iter().map(|m| (format!("{m}.rs"), String::new())).collect();
    read_rs(src, src, &mut files);
    graph(&files)
}

#[test]
fn no_module_imports_a_module_that_imports_it() {
    // Each crate by itself: armlab-core (core/src/), then armlab (src/), where `crate::chain`
    // and the other re-exported core modules are another crate's, which cannot import armlab
    // (cargo refuses a cycle of crates).
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let core_src = root.join("core/src");
    let external = core_modules(&std::fs::read_to_string(core_src.join("lib.rs")).unwrap());
    assert!(external.len() > 10 && external.iter().any(|m| m == "chain") && external.iter().any(|m| m == "controller"), "core/src/lib.rs: {external:?}");
    let core = crate_graph(&core_src, &[]);
    let armlab = crate_graph(&root.join("src"), &external);
    for (name, g, has) in [("core/src", &core, "controller::law"), ("src", &armlab, "sweep::merge")] {
        let found = cycles(g);
        println!("{name}: {} modules, {} import edges, {} cycles (strongly connected groups)", g.modules.len(), g.edges.len(), found.len());
        assert!(g.modules.len() > 40 && g.modules.contains("") && g.modules.contains(has), "{name} not read: {:?}", g.modules);
        assert!(found.is_empty(), "the module import graph of {name} has {} cycle(s):\n{}", found.len(), describe(g, &found));
    }
    // The armlab crate reaches the core's modules as leaves (here `run` imports `sim`).
    assert!(armlab.edges.contains(&("run".to_string(), "sim".to_string())), "{:?}", armlab.edges);
}

/// The graph code itself, on hand-written modules: it finds the cycle of a parent whose child
/// imports it, and not the edges that are not there.
#[test]
fn the_check_finds_a_parent_child_cycle() {
    let files = |parent: &str, child: &str| vec![("lib.rs".to_string(), "pub mod a;\n".to_string()), ("a/mod.rs".to_string(), parent.to_string()), ("a/b.rs".to_string(), child.to_string())];
    let parent = "mod b;\nmod law;\npub use b::B;\npub struct Shared;\n";

    // The child imports the parent, which re-exports the child: a cycle.
    let g = graph(&files(parent, "use super::Shared;\npub struct B(Shared);\n"));
    assert!(g.edges.contains(&("a".into(), "a::b".into())) && g.edges.contains(&("a::b".into(), "a".into())), "{:?}", g.edges);
    let found = cycles(&g);
    assert_eq!(found, vec![vec!["a".to_string(), "a::b".to_string()]]);
    assert!(describe(&g, &found).contains("a::b -> a"));

    // Through a `crate::` path and a group, too.
    assert_eq!(cycles(&graph(&files(parent, "use crate::a::{Shared, law};\n"))).len(), 1);

    // Not a cycle: the child takes a sibling, mentions the parent only in comments, in
    // `pub(super)` or in its tests.
    let mut fs = files(parent, "//! Uses [`super::Shared`].\nuse super::law::Shared; // super::Shared\npub(super) struct B;\n#[cfg(test)]\nmod tests { use super::super::Shared; }\n");
    fs.push(("a/law.rs".into(), "pub struct Shared;\n".into()));
    let g = graph(&fs);
    assert!(cycles(&g).is_empty(), "{:?}", g.edges);
    assert!(g.edges.contains(&("a::b".into(), "a::law".into())) && !g.edges.contains(&("a::b".into(), "a".into())), "{:?}", g.edges);

    // A path names the deepest module it reaches; the binary's modules are not read.
    let g = graph(&[
        ("lib.rs".into(), "pub mod stats;\npub mod error;\npub use error::Result;\n".into()),
        ("stats.rs".into(), "use crate::error;\nfn f() -> crate::Result<()> { Ok(()) }\n".into()),
        ("error.rs".into(), "pub type Result<T> = std::result::Result<T, ()>;\nuse self::x;\n".into()),
        ("main.rs".into(), "use crate::cli;\n".into()),
        ("cli/mod.rs".into(), "use crate::stats;\n".into()),
    ]);
    let want: BTreeSet<(String, String)> = [("", "error"), ("stats", "error"), ("stats", "")].iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    assert_eq!(g.edges, want);
    assert_eq!(g.modules.len(), 3);
}
