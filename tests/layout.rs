//! The source tree's module graph, read from `src/`: within each module, its children (a
//! file, or a folder with everything under it) must not depend on each other in a cycle,
//! so the tree reads as a flow from input to output. A child depends on a sibling when any
//! of its files names it — in a `use`, or as `crate::…` / `super::…` in the code — with
//! re-exports (`pub use child::Item` in a `mod.rs`) followed to the file that defines the
//! item.
//!
//! The cycles the tree had when this test was written are listed in [`KNOWN_CYCLES`]: a
//! new one fails, and so does a listed one that is gone (take it off the list).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Cycles among siblings at the time of writing, each as its parent module and the
/// sorted set of children in one strongly connected component. Each is a dependency
/// to cut so the tree reads as input → model → build → engine ← stepper ← studies →
/// output: the run's scenario reaching back into the model and the output, the state holding the contact
/// history whose laws read the state, a pair's points and its blocks in two files that
/// call each other, the vehicle spec asking the builder, the studies calling each other.
const KNOWN_CYCLES: &[(&str, &[&str])] = &[
    ("crate", &["model", "output", "road", "scenario"]),
    (
        "engine",
        &[
            "contact",
            "dynamics",
            "force",
            "jacobian",
            "mechanism",
            "state",
        ],
    ),
    ("engine::contact", &["dispatch", "pair_blocks"]),
    ("model", &["build", "vehicle"]),
    ("scenario", &["settle", "study", "target"]),
    ("track", &["path", "wrap"]),
];

/// Module path (`crate::engine::contact`) of a source file.
fn module_of(src: &Path, file: &Path) -> Option<Vec<String>> {
    let rel = file.strip_prefix(src).ok()?;
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop()?;
    let stem = last.strip_suffix(".rs")?;
    if parts.is_empty() && stem == "main" {
        return None;
    }
    if !(parts.is_empty() && stem == "lib") && stem != "mod" {
        parts.push(stem.to_string());
    }
    Some(parts)
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The text without comments and string literals, so that paths in docs do not count
/// (a file's test module counts as the file).
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            while i + 1 < b.len() && !b[i..].starts_with(b"*/") {
                i += 1;
            }
            i += 2;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push(' ');
        } else if b[i] == b'\'' && i + 2 < b.len() && (b[i + 2] == b'\'' || b[i + 1] == b'\\') {
            // A char literal ('x', '\n'); lifetimes ('a) have no closing quote there.
            i += 1;
            while i < b.len() && b[i] != b'\'' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push(' ');
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

/// Every path a `use` tree names, its braces expanded: `a::{b, c::{d}}` → `a::b`, `a::c::d`.
fn expand(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        let path = tree.split(" as ").next().unwrap().trim();
        return if path.is_empty() {
            vec![]
        } else {
            vec![path.to_string()]
        };
    };
    let prefix = tree[..open].trim().trim_end_matches("::");
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let (mut depth, mut start, mut items) = (0, 0, Vec::new());
    for (k, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&inner[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    items.push(&inner[start..]);
    items
        .into_iter()
        .flat_map(expand)
        .map(|p| match (prefix.is_empty(), p.as_str()) {
            (true, _) => p,
            (false, "self") => prefix.to_string(),
            _ => format!("{prefix}::{p}"),
        })
        .collect()
}

/// The paths a file names: its `use` trees and the `crate::`/`super::` paths in its code.
fn named_paths(code: &str) -> Vec<String> {
    let mut paths = Vec::new();
    let mut rest = code;
    while let Some(k) = rest.find("use ") {
        let before = rest[..k].chars().next_back();
        let after = &rest[k + 4..];
        rest = after;
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(end) = after.find(';') {
            paths.extend(expand(&after[..end]));
        }
    }
    for root in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(k) = code[from..].find(root) {
            let start = from + k;
            let before = code[..start].chars().next_back();
            from = start + root.len();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                continue;
            }
            let end = code[start..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .map_or(code.len(), |e| start + e);
            paths.push(code[start..end].trim_end_matches(':').to_string());
        }
    }
    paths
}

/// `path` (as written in the module `at`) as an absolute path, `None` unless it starts
/// at `crate`, `self` or `super`.
fn absolute(at: &[String], path: &str) -> Option<Vec<String>> {
    let mut parts = path.split("::").map(str::trim).filter(|p| !p.is_empty());
    let first = parts.next()?;
    let mut out: Vec<String> = match first {
        "crate" => Vec::new(),
        "self" => at.to_vec(),
        "super" => {
            let mut base = at.to_vec();
            base.pop();
            base
        }
        _ => return None,
    };
    for p in parts {
        if p == "super" {
            out.pop();
        } else if p != "self" {
            out.push(p.to_string());
        }
    }
    Some(out)
}

/// A module's children and the dependencies among them.
type Siblings = (BTreeSet<String>, BTreeSet<(String, String)>);

struct Tree {
    modules: BTreeSet<Vec<String>>,
    /// `(module, item)` → the module a `pub use` there re-exports the item from.
    reexports: BTreeMap<(Vec<String>, String), Vec<String>>,
}

impl Tree {
    /// The module that defines what `path` names: its longest module prefix, re-exports
    /// followed.
    fn resolve(&self, path: &[String]) -> Option<Vec<String>> {
        let mut depth = (0..=path.len())
            .rev()
            .find(|&d| self.modules.contains(&path[..d]))?;
        let mut module = path[..depth].to_vec();
        for _ in 0..8 {
            let Some(item) = path.get(depth) else {
                break;
            };
            match self.reexports.get(&(module.clone(), item.clone())) {
                Some(target) if target != &module => {
                    module = target.clone();
                    depth = path.len(); // the item itself: nothing further to follow
                }
                _ => break,
            }
        }
        Some(module)
    }
}

/// The strongly connected components of more than one node (Tarjan's algorithm; the
/// graphs have a few dozen nodes, so recursion is fine).
fn cycles(nodes: &BTreeSet<String>, edges: &BTreeSet<(String, String)>) -> Vec<Vec<String>> {
    let index: BTreeMap<&String, usize> = nodes.iter().enumerate().map(|(i, n)| (n, i)).collect();
    let names: Vec<&String> = nodes.iter().collect();
    let mut adj = vec![Vec::new(); nodes.len()];
    for (a, b) in edges {
        adj[index[a]].push(index[b]);
    }
    let n = nodes.len();
    let (mut order, mut low, mut on, mut stack) =
        (vec![None; n], vec![0; n], vec![false; n], Vec::new());
    let mut counter = 0;
    let mut out = Vec::new();
    #[allow(clippy::too_many_arguments)]
    fn visit(
        v: usize,
        adj: &[Vec<usize>],
        order: &mut [Option<usize>],
        low: &mut [usize],
        on: &mut [bool],
        stack: &mut Vec<usize>,
        counter: &mut usize,
        out: &mut Vec<Vec<usize>>,
    ) {
        order[v] = Some(*counter);
        low[v] = *counter;
        *counter += 1;
        stack.push(v);
        on[v] = true;
        for &w in &adj[v] {
            match order[w] {
                None => {
                    visit(w, adj, order, low, on, stack, counter, out);
                    low[v] = low[v].min(low[w]);
                }
                Some(o) if on[w] => low[v] = low[v].min(o),
                _ => {}
            }
        }
        if Some(low[v]) == order[v] {
            let mut component = Vec::new();
            while let Some(w) = stack.pop() {
                on[w] = false;
                component.push(w);
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                out.push(component);
            }
        }
    }
    let mut components = Vec::new();
    for v in 0..n {
        if order[v].is_none() {
            visit(
                v,
                &adj,
                &mut order,
                &mut low,
                &mut on,
                &mut stack,
                &mut counter,
                &mut components,
            );
        }
    }
    for c in components {
        let mut c: Vec<String> = c.into_iter().map(|i| names[i].clone()).collect();
        c.sort();
        out.push(c);
    }
    out.sort();
    out
}

#[test]
fn no_module_depends_on_a_sibling_in_a_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let parsed: Vec<(Vec<String>, String)> = files
        .iter()
        .filter_map(|f| {
            let module = module_of(&src, f)?;
            Some((module, code_only(&std::fs::read_to_string(f).unwrap())))
        })
        .collect();
    let mut tree = Tree {
        modules: parsed.iter().map(|(m, _)| m.clone()).collect(),
        reexports: BTreeMap::new(),
    };
    for (module, code) in &parsed {
        let mut rest = code.as_str();
        while let Some(k) = rest.find("pub use ") {
            rest = &rest[k + 8..];
            let Some(end) = rest.find(';') else { break };
            for path in expand(&rest[..end]) {
                let Some(abs) =
                    absolute(module, &path).or_else(|| absolute(module, &format!("self::{path}")))
                else {
                    continue;
                };
                let item = abs.last().cloned().unwrap_or_default();
                let from = &abs[..abs.len().saturating_sub(1)];
                if tree.modules.contains(from) && from != module.as_slice() {
                    tree.reexports.insert((module.clone(), item), from.to_vec());
                }
            }
        }
    }
    // Per parent module, the edges between its children.
    let mut graphs: BTreeMap<Vec<String>, Siblings> = BTreeMap::new();
    for m in &tree.modules {
        if let Some((child, parent)) = m.split_last() {
            graphs
                .entry(parent.to_vec())
                .or_default()
                .0
                .insert(child.clone());
        }
    }
    for (module, code) in &parsed {
        for path in named_paths(code) {
            let Some(target) = absolute(module, &path)
                .or_else(|| absolute(module, &format!("self::{path}")))
                .and_then(|p| tree.resolve(&p))
            else {
                continue;
            };
            // The deepest common ancestor; the edge runs between its two children.
            let common = module
                .iter()
                .zip(&target)
                .take_while(|(a, b)| a == b)
                .count();
            if common >= module.len() || common >= target.len() {
                continue; // within one child, or to an ancestor or descendant
            }
            let parent = module[..common].to_vec();
            graphs
                .entry(parent)
                .or_default()
                .1
                .insert((module[common].clone(), target[common].clone()));
        }
    }
    let mut found: Vec<(String, Vec<String>)> = Vec::new();
    for (parent, (nodes, edges)) in &graphs {
        for c in cycles(nodes, edges) {
            let name = if parent.is_empty() {
                "crate".to_string()
            } else {
                parent.join("::")
            };
            found.push((name, c));
        }
    }
    let known: Vec<(String, Vec<String>)> = KNOWN_CYCLES
        .iter()
        .map(|(p, c)| (p.to_string(), c.iter().map(|s| s.to_string()).collect()))
        .collect();
    let new: Vec<String> = found
        .iter()
        .filter(|f| !known.contains(f))
        .map(|(p, c)| {
            format!(
                "  (\"{p}\", &[{}]),",
                c.iter()
                    .map(|s| format!("\"{s}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    let gone: Vec<String> = known
        .iter()
        .filter(|k| !found.contains(k))
        .map(|(p, c)| format!("  {p}: {}", c.join(" ↔ ")))
        .collect();
    assert!(
        new.is_empty() && gone.is_empty(),
        "new cycles among siblings:\n{}\nlisted cycles that are gone (take them off KNOWN_CYCLES):\n{}",
        new.join("\n"),
        gone.join("\n")
    );
}
