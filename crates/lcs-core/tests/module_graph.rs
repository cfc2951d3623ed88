//! lcs-core's modules import each other without a circle (docs/DECISIONS.md R6): every file of
//! `src/` is a node, every path it names (`crate::a::b`, `super::x`) an edge to the deepest
//! module of that path, and the graph must be acyclic. A folder's `mod.rs` re-exporting its own
//! submodules (`pub use population::Population`) is the folder's front, not an edge: its
//! children may use what `mod.rs` defines (`super::Environment`). A macro's paths count where the macro is written (the learner list names every
//! learner's types, and nothing imports the list module by path). Inline unit tests are left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Module path (`xcs::config`) of each file under `src/`, and its text.
fn modules() -> BTreeMap<String, String> {
    fn walk(dir: &Path, prefix: &str, out: &mut BTreeMap<String, String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_stem().unwrap().to_str().unwrap().to_string();
            if path.is_dir() {
                walk(&path, &format!("{prefix}{name}::"), out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let module = match name.as_str() {
                    "lib" => "crate".to_string(),
                    "mod" => prefix.trim_end_matches("::").to_string(),
                    _ => format!("{prefix}{name}"),
                };
                out.insert(module, std::fs::read_to_string(&path).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        "",
        &mut out,
    );
    out
}

/// The text without comments (a path in a doc comment is no import) and without its inline
/// unit tests (`#[cfg(test)] mod tests { .. }`, last in a file: a test may use any module).
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests {") {
        Some(at) => &text[..at],
        None => text,
    };
    text.lines()
        .map(|line| line.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

/// The `a::b::c` idents that follow each occurrence of `start` (`crate::`), grouped imports
/// (`crate::{a::X, b}`) giving one path per item.
fn paths_after(text: &str, start: &str) -> Vec<Vec<String>> {
    let ident = |s: &str| -> Vec<String> {
        let mut segs = Vec::new();
        for seg in s.split("::") {
            let id: String = seg
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if id.is_empty() {
                break;
            }
            let whole = id.len() == seg.len();
            segs.push(id);
            if !whole {
                break;
            }
        }
        segs
    };
    let mut out = Vec::new();
    for (i, _) in text.match_indices(start) {
        let before = text[..i].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let rest = &text[i + start.len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let inner = &group[..group.find('}').unwrap_or(group.len())];
            out.extend(inner.split(',').map(|item| ident(item.trim())));
        } else {
            out.push(ident(rest));
        }
    }
    out
}

fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let modules = modules();
    let known: BTreeSet<&String> = modules.keys().collect();
    // The deepest module `segs` names, from `base` (the crate or the parent).
    let resolve = |base: &[String], segs: &[String]| -> Option<String> {
        let mut best = None;
        for n in 1..=segs.len() {
            let mut full: Vec<String> = base.to_vec();
            full.extend_from_slice(&segs[..n]);
            let name = full.join("::");
            if known.contains(&name) {
                best = Some(name);
            }
        }
        best
    };
    let mut edges = BTreeMap::new();
    for (module, text) in &modules {
        let text = code(text);
        let own: Vec<String> = if module == "crate" {
            Vec::new()
        } else {
            module.split("::").map(str::to_string).collect()
        };
        let parent = &own[..own.len().saturating_sub(1)];
        let mut to = BTreeSet::new();
        for segs in paths_after(&text, "crate::") {
            to.extend(resolve(&[], &segs));
        }
        for segs in paths_after(&text, "super::") {
            to.extend(
                resolve(parent, &segs).or_else(|| (!parent.is_empty()).then(|| parent.join("::"))),
            );
        }
        to.remove(module);
        to.remove("crate");
        edges.insert(module.clone(), to);
    }
    edges
}

/// A circle of `edges`, if any (depth-first search).
fn find_circle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(node.to_string(), 1);
        stack.push(node.to_string());
        for next in edges.get(node).into_iter().flatten() {
            match state.get(next) {
                Some(1) => {
                    let at = stack.iter().position(|n| n == next).unwrap();
                    let mut circle = stack[at..].to_vec();
                    circle.push(next.clone());
                    return Some(circle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(next, edges, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(node.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in edges.keys() {
        if !state.contains_key(node) {
            let mut stack = Vec::new();
            if let Some(c) = visit(node, edges, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn lcs_cores_modules_import_each_other_without_a_circle() {
    let edges = graph();
    // The check sees what it must: the edges the circle of issue 21 was made of, where they
    // still exist, are found (a reader that found no edges would pass any graph).
    assert!(edges["xcs"].contains("config"), "{:?}", edges["xcs"]);
    assert!(edges["system"].contains("learner"), "{:?}", edges["system"]);
    assert!(
        edges["config"].contains("xcs::config"),
        "{:?}",
        edges["config"]
    );
    if let Some(circle) = find_circle(&edges) {
        panic!("import circle: {}", circle.join(" -> "));
    }
}

#[test]
fn the_circle_finder_finds_a_circle() {
    let mut edges = graph();
    edges
        .get_mut("learner")
        .unwrap()
        .insert("system".to_string());
    let circle = find_circle(&edges).expect("learner -> system -> learner is a circle");
    assert!(circle.contains(&"learner".to_string()) && circle.contains(&"system".to_string()));
}
