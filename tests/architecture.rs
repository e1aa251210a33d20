//! The house keeps its shape: the module import graph of `src/` has no cycle, and no layer
//! imports one above it.
//!
//! The graph is read from the source text: every `use crate::…` item (one line or a braced,
//! multi-line group) and every `crate::module::` path in code, outside comments, string
//! literals and `#[cfg(test)]` modules. Nodes are the top-level modules (`src/X.rs` or
//! `src/X/`). Each module has a rank; an import must go to a strictly lower rank (or stay
//! inside the module). A module not in the table fails the test, so that a new one is placed
//! in the house on purpose.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, bottom first. A module may import only modules of a lower rank.
const RANKS: &[(&str, u32)] = &[
    ("units", 0),
    ("model", 1),
    ("wave", 2),
    ("mesh", 2),
    ("optics", 3),
    ("radiation", 3),
    ("validate", 3),
    ("geometry", 3),
    ("fab", 4),
    ("verdict", 5),
    ("solve", 5),
    ("psf", 5),
    ("lc", 5),
    ("explore", 6),
    ("camera", 6),
    ("io", 7),
    ("design", 8),
    ("evaluate", 9),
    ("build", 10),
    ("fuzzing", 10),
    ("report", 11),
    ("error", 12),
    ("serve", 13),
    ("cli", 14),
];

/// The pure layers: queries on the model, no file I/O, no knowledge of the file format.
const PURE: &[&str] = &[
    "units",
    "model",
    "optics",
    "solve",
    "fab",
    "psf",
    "wave",
    "lc",
    "camera",
    "geometry",
    "mesh",
    "validate",
    "verdict",
    "explore",
    "radiation",
];

/// What the pure layers must never import.
const FORBIDDEN_FOR_PURE: &[&str] = &[
    "design", "evaluate", "build", "report", "cli", "error", "io",
];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a file belongs to (`None` for lib.rs and main.rs).
fn module_of(file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src()).unwrap();
    let first = rel
        .components()
        .next()?
        .as_os_str()
        .to_string_lossy()
        .into_owned();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (name != "lib" && name != "main").then_some(name)
}

/// The source with comments, string and char literals blanked and `#[cfg(test)]` items cut.
fn code_only(text: &str) -> String {
    let cut = text.find("#[cfg(test)]").map_or(text, |i| &text[..i]);
    let b = cut.as_bytes();
    let mut out = String::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            i += 2;
            while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                i += 1;
            }
            i += 2;
        } else if b[i] == b'r' && (b.get(i + 1) == Some(&b'"') || b.get(i + 1) == Some(&b'#')) {
            // A raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&b'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) == Some(&b'"') {
                j += 1;
                loop {
                    if j >= b.len() {
                        break;
                    }
                    if b[j] == b'"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&b'#')) {
                        j += 1 + hashes;
                        break;
                    }
                    j += 1;
                }
                out.push_str("\"\"");
                i = j;
            } else {
                out.push('r');
                i += 1;
            }
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'\'' && b.get(i + 2) == Some(&b'\'') {
            out.push_str("' '");
            i += 3;
        } else if b[i] == b'\'' && b.get(i + 1) == Some(&b'\\') {
            while i < b.len() && !(b[i] == b'\'' && b[i - 1] != b'\\' && out.ends_with('\'')) {
                i += 1;
                if b.get(i) == Some(&b'\'') {
                    i += 1;
                    break;
                }
            }
            out.push_str("' '");
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

/// The top-level modules a piece of code names through `crate::`: in `use crate::…` items
/// (with braced groups such as `use crate::{a, b::c}`) and in `crate::x::` paths.
fn imports(code: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        // Not part of a longer identifier (e.g. `mycrate::`).
        let before = rest[..i].chars().next_back();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let t = rest.trim_start();
        if let Some(group) = t.strip_prefix('{') {
            // use crate::{a, b::{c, d}, e};
            let mut depth = 1;
            let mut end = 0;
            for (k, ch) in group.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            end = k;
                            break;
                        }
                    }
                    _ => {}
                }
            }
            let mut depth = 0;
            let mut item = String::new();
            for ch in group[..end].chars().chain(std::iter::once(',')) {
                match ch {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        let name: String = item
                            .trim()
                            .chars()
                            .take_while(|c| c.is_alphanumeric() || *c == '_')
                            .collect();
                        if !name.is_empty() && name != "self" {
                            found.insert(name);
                        }
                        item.clear();
                        continue;
                    }
                    _ => {}
                }
                if depth == 0 {
                    item.push(ch);
                }
            }
        } else {
            let name: String = t
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                found.insert(name);
            }
        }
    }
    found
}

/// The module graph: module → (imported module → first file that imports it).
fn graph() -> BTreeMap<String, BTreeMap<String, String>> {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let mut g: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for f in files {
        let Some(m) = module_of(&f) else { continue };
        let code = code_only(&std::fs::read_to_string(&f).unwrap());
        let edges = g.entry(m.clone()).or_default();
        for to in imports(&code) {
            // `crate::Error` is the top-level error re-exported from lib.rs: error.rs.
            let to = if to == "Error" {
                "error".to_string()
            } else {
                to
            };
            if to != m {
                let shown = f.strip_prefix(src()).unwrap().display().to_string();
                edges.entry(to).or_insert(shown);
            }
        }
    }
    g
}

fn rank(m: &str) -> Option<u32> {
    RANKS.iter().find(|(n, _)| *n == m).map(|&(_, r)| r)
}

/// A cycle in the graph, as the modules along it, if there is one.
fn find_cycle(g: &BTreeMap<String, BTreeMap<String, String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeMap<String, String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        path.push(n.to_string());
        for to in g.get(n).into_iter().flat_map(|e| e.keys()) {
            match state.get(to.as_str()).copied().unwrap_or(0) {
                1 => {
                    let start = path.iter().position(|p| p == to).unwrap_or(0);
                    let mut c = path[start..].to_vec();
                    c.push(to.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(to, g, state, path) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        path.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in g.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            let mut path = Vec::new();
            if let Some(c) = visit(n, g, &mut state, &mut path) {
                return Some(c);
            }
        }
    }
    None
}

/// Every violation of the layering in `g`: unknown modules, upward imports and pure layers
/// importing the file format, the orchestrator, the report, the CLI or the writers.
fn violations(g: &BTreeMap<String, BTreeMap<String, String>>) -> Vec<String> {
    let mut v = Vec::new();
    for (from, edges) in g {
        let Some(rf) = rank(from) else {
            v.push(format!(
                "module `{from}` has no rank in tests/architecture.rs"
            ));
            continue;
        };
        for (to, file) in edges {
            let Some(rt) = rank(to) else {
                v.push(format!("{file}: imports `{to}`, which has no rank"));
                continue;
            };
            if rt >= rf {
                v.push(format!(
                    "{file}: `{from}` (rank {rf}) imports `{to}` (rank {rt}), which is not below it"
                ));
            }
            if PURE.contains(&from.as_str()) && FORBIDDEN_FOR_PURE.contains(&to.as_str()) {
                v.push(format!("{file}: the pure layer `{from}` imports `{to}`"));
            }
        }
    }
    v
}

#[test]
fn the_module_graph_has_no_cycle_and_runs_one_way() {
    let g = graph();
    assert!(
        g.len() >= 15,
        "read only {} modules: {:?}",
        g.len(),
        g.keys()
    );
    if let Some(c) = find_cycle(&g) {
        panic!("import cycle: {}", c.join(" → "));
    }
    let v = violations(&g);
    assert!(v.is_empty(), "layering violations:\n{}", v.join("\n"));
}

#[test]
fn the_graph_reader_sees_every_form_of_import() {
    let code = code_only(
        "use crate::units::{self, parse};\nuse crate::{model::Lattice, optics as o,\n  geometry::{Plate, PlateSpec}};\n// use crate::cli;\n/* crate::report */\nlet s = \"crate::build\";\nfn f() -> crate::fab::FabReport { todo() }\nlet x = mycrate::design::X;\n#[cfg(test)]\nmod tests { use crate::design; }",
    );
    let found: Vec<String> = imports(&code).into_iter().collect();
    assert_eq!(found, ["fab", "geometry", "model", "optics", "units"]);
}

#[test]
fn a_cycle_and_an_upward_import_are_caught() {
    let edge = |pairs: &[(&str, &str)]| {
        let mut g: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
        for (a, b) in pairs {
            g.entry(a.to_string())
                .or_default()
                .insert(b.to_string(), format!("{a}.rs"));
            g.entry(b.to_string()).or_default();
        }
        g
    };
    // The shape issue 9 found: lc ↔ build.
    let bad = edge(&[("lc", "build"), ("build", "lc")]);
    assert!(find_cycle(&bad).is_some());
    assert!(
        violations(&bad)
            .iter()
            .any(|m| m.contains("pure layer `lc` imports `build`"))
    );
    // optics importing design is upward even without a cycle.
    let up = edge(&[("optics", "design"), ("design", "model")]);
    assert!(find_cycle(&up).is_none());
    assert!(!violations(&up).is_empty());
    // The intended direction passes.
    let ok = edge(&[
        ("build", "design"),
        ("design", "optics"),
        ("optics", "model"),
    ]);
    assert!(find_cycle(&ok).is_none());
    assert!(violations(&ok).is_empty(), "{:?}", violations(&ok));
    // A module without a rank is refused.
    assert!(!violations(&edge(&[("newthing", "model")])).is_empty());
}
