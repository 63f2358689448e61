//! The architecture, where Cargo cannot check it: the crates' dependencies
//! give the layer order (a crate names only the layers before it), and here
//! the trees they pull in keep out what their layer has no use for (no GPU,
//! window or network crate under the planner), no two modules of one crate
//! depend on each other in a cycle, clap lives only in the command line, and
//! `main.rs` stays thin.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, in order: a layer may import only those before it (and itself).
const LAYERS: [&str; 8] = [
    "inputs", "planning", "plant", "link", "log", "draw", "render", "apps",
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// A file's text without comments and string literals (so that paths named in
/// docs or messages do not count as imports).
fn code_of(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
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
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'\'' && b.get(i + 2) == Some(&b'\'') {
            i += 3; // a char literal such as '"'
        } else if b[i] == b'\'' && b.get(i + 1) == Some(&b'\\') {
            i += 2;
            while i < b.len() && b[i] != b'\'' {
                i += 1;
            }
            i += 1;
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// (file as `layer/path` — a crate's `lib.rs` as `layer/mod.rs` —, its
/// layer, its code with every path spelled `crate::layer::…`). The library
/// crates are `crates/<layer>`, imported as `acroboter_<layer>`; the app is
/// `src/` (its `apps/` folder the last layer).
fn library_files() -> Vec<(String, Option<usize>, String)> {
    let mut out = Vec::new();
    for (i, layer) in LAYERS.iter().enumerate() {
        let (dir, prefix) = if *layer == "apps" {
            (root().join("src/apps"), "apps".to_string())
        } else {
            (
                root().join("crates").join(layer).join("src"),
                layer.to_string(),
            )
        };
        let mut files = Vec::new();
        rust_files(&dir, &mut files);
        for p in files {
            let rel = p
                .strip_prefix(&dir)
                .expect("under its crate")
                .to_string_lossy()
                .replace('\\', "/");
            let rel = if rel == "lib.rs" {
                "mod.rs".to_string()
            } else {
                rel
            };
            let mut code = code_of(&std::fs::read_to_string(&p).expect("read source"));
            if *layer != "apps" {
                code = code.replace("crate::", &format!("crate::{layer}::"));
            }
            for other in LAYERS {
                code = code.replace(
                    &format!("acroboter_{other}::"),
                    &format!("crate::{other}::"),
                );
            }
            out.push((format!("{prefix}/{rel}"), Some(i), code));
        }
    }
    for name in ["lib.rs", "main.rs"] {
        let text = std::fs::read_to_string(root().join("src").join(name)).expect("read source");
        out.push((name.to_string(), None, code_of(&text)));
    }
    out
}

/// Every `crate::a::b…` path in `code`, as its segments (braces expanded one level).
fn crate_paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut rest = code;
    while let Some(k) = rest.find("crate::") {
        let before = rest[..k].chars().next_back();
        rest = &rest[k + "crate::".len()..];
        if before.is_some_and(|c| ident(c) || c == '$') {
            continue;
        }
        let mut segs = Vec::new();
        let mut s = rest;
        loop {
            let n = s.find(|c: char| !ident(c)).unwrap_or(s.len());
            if n == 0 {
                break;
            }
            segs.push(s[..n].to_string());
            s = &s[n..];
            if let Some(t) = s.strip_prefix("::") {
                s = t;
                if let Some(t) = s.strip_prefix('{') {
                    let end = t.find('}').unwrap_or(t.len());
                    for item in t[..end].split(',') {
                        let name: String = item.trim().chars().take_while(|c| ident(*c)).collect();
                        if !name.is_empty() {
                            let mut p = segs.clone();
                            p.push(name);
                            out.push(p);
                        }
                    }
                    segs.clear();
                    break;
                }
            } else {
                break;
            }
        }
        if !segs.is_empty() {
            out.push(segs);
        }
    }
    out
}

#[test]
fn only_the_command_line_knows_clap() {
    let mut broken = Vec::new();
    for (file, _, code) in library_files() {
        let cli = file == "main.rs" || file.starts_with("apps/cli");
        if !cli && code.contains("clap") {
            broken.push(file);
        }
    }
    assert!(
        broken.is_empty(),
        "clap outside the command line: {broken:?}"
    );
}

#[test]
fn main_stays_thin() {
    let n = std::fs::read_to_string(root().join("src/main.rs"))
        .expect("read")
        .lines()
        .count();
    assert!(
        n <= 300,
        "src/main.rs: {n} lines (at most 300: it parses and dispatches)"
    );
}

/// The packages `package` depends on, directly or not, with the features
/// the workspace builds it with (`cargo tree`, normal dependencies, the
/// locked versions).
fn dependency_tree(package: &str) -> BTreeSet<String> {
    let out = std::process::Command::new(env!("CARGO"))
        .args([
            "tree",
            "--locked",
            "--offline",
            "-e",
            "normal",
            "--prefix",
            "none",
            "-p",
            package,
        ])
        .current_dir(root())
        .output()
        .expect("run cargo tree");
    assert!(
        out.status.success(),
        "cargo tree -p {package}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split(' ').next())
        .map(String::from)
        .collect()
}

#[test]
fn each_library_crate_pulls_in_only_what_its_layer_needs() {
    const GPU_AND_WINDOW: [&str; 5] = ["wgpu", "winit", "egui", "eframe", "naga"];
    const NETWORK: [&str; 5] = ["zenoh", "tokio", "quinn", "rustls", "socket2"];
    let rules: [(&str, Vec<&str>); 5] = [
        (
            "acroboter-inputs",
            [
                &GPU_AND_WINDOW[..],
                &NETWORK,
                &["rapier3d", "mcap", "nalgebra"],
            ]
            .concat(),
        ),
        (
            "acroboter-planning",
            [&GPU_AND_WINDOW[..], &NETWORK, &["rapier3d", "mcap"]].concat(),
        ),
        (
            "acroboter-plant",
            [&GPU_AND_WINDOW[..], &NETWORK, &["mcap"]].concat(),
        ),
        (
            "acroboter-draw",
            [&GPU_AND_WINDOW[..], &NETWORK, &["mcap"]].concat(),
        ),
        (
            "acroboter-render",
            [&NETWORK[..], &["mcap", "winit", "egui", "eframe"]].concat(),
        ),
    ];
    let mut broken = Vec::new();
    for (package, banned) in rules {
        let tree = dependency_tree(package);
        assert!(
            tree.contains("acroboter-inputs") || package == "acroboter-inputs",
            "{package}: {tree:?}"
        );
        for b in banned {
            if tree.contains(b) {
                broken.push(format!("{package} depends on {b}"));
            }
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}

/// Which file of a layer defines each public name (`pub struct Name`, …).
fn definitions(files: &[(String, Option<usize>, String)]) -> BTreeMap<(usize, String), String> {
    let mut defs = BTreeMap::new();
    for (file, layer, code) in files {
        let Some(layer) = layer else { continue };
        for line in code.lines() {
            let l = line.trim_start();
            let Some(rest) = l
                .strip_prefix("pub ")
                .or_else(|| l.strip_prefix("pub(crate) "))
                .or_else(|| l.strip_prefix("pub(super) "))
            else {
                continue;
            };
            let rest = rest
                .trim_start_matches("unsafe ")
                .trim_start_matches("const fn ");
            for kw in [
                "struct ", "enum ", "fn ", "trait ", "const ", "type ", "static ", "mod ",
            ] {
                if let Some(name) = rest.strip_prefix(kw) {
                    let name: String = name
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    if line.starts_with("pub") || line.starts_with("    pub const") || kw != "fn " {
                        defs.entry((*layer, name)).or_insert_with(|| file.clone());
                    }
                }
            }
        }
    }
    defs
}

/// The top module of a layer a file belongs to: `plant/rapier/ropes.rs` → `plant/rapier`.
fn unit_of(file: &str) -> String {
    let parts: Vec<&str> = file.trim_end_matches(".rs").split('/').collect();
    match parts.as_slice() {
        [layer, "mod"] => (*layer).to_string(),
        [layer] => (*layer).to_string(),
        [layer, module, ..] => format!("{layer}/{module}"),
        [] => String::new(),
    }
}

/// The first segment of every `super::…` path in `code` (braces expanded).
fn super_names(code: &str) -> Vec<String> {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(k) = rest.find("super::") {
        let before = rest[..k].chars().next_back();
        rest = &rest[k + "super::".len()..];
        if before.is_some_and(|c| ident(c) || c == ':') {
            continue;
        }
        if let Some(t) = rest.strip_prefix('{') {
            let end = t.find('}').unwrap_or(t.len());
            for item in t[..end].split(',') {
                let name: String = item.trim().chars().take_while(|c| ident(*c)).collect();
                if !name.is_empty() {
                    out.push(name);
                }
            }
        } else {
            let name: String = rest.chars().take_while(|c| ident(*c)).collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

#[test]
fn no_cycle_between_the_modules_of_a_layer() {
    let files = library_files();
    let defs = definitions(&files);
    // unit → units it uses, within its layer
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (file, layer, code) in &files {
        let Some(own) = layer else { continue };
        let from = unit_of(file);
        for path in crate_paths(code) {
            if path.len() < 2 || path[0] != LAYERS[*own] {
                continue;
            }
            // crate::plant::rapier::… names a module; crate::plant::Name an item
            let to = defs
                .get(&(*own, path[1].clone()))
                .map(|f| unit_of(f))
                .unwrap_or_else(|| format!("{}/{}", path[0], path[1]));
            if to != from && to != LAYERS[*own] {
                graph.entry(from.clone()).or_default().insert(to);
            }
        }
        // `super::name` from a file directly in the layer's folder names a sibling.
        if file.matches('/').count() == 1 && !file.ends_with("/mod.rs") {
            for name in super_names(code) {
                let to = defs
                    .get(&(*own, name.clone()))
                    .map(|f| unit_of(f))
                    .unwrap_or_else(|| format!("{}/{name}", LAYERS[*own]));
                if to != from && to != LAYERS[*own] {
                    graph.entry(from.clone()).or_default().insert(to);
                }
            }
        }
    }
    // Depth-first search for a back edge.
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        match state.get(n) {
            Some(2) => return None,
            Some(1) => {
                let k = stack.iter().position(|s| s == n).unwrap_or(0);
                let mut cycle = stack[k..].to_vec();
                cycle.push(n.to_string());
                return Some(cycle);
            }
            _ => {}
        }
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, graph, state, stack) {
                return Some(c);
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        let mut stack = Vec::new();
        if let Some(cycle) = visit(n, &graph, &mut state, &mut stack) {
            panic!("a module cycle: {}", cycle.join(" → "));
        }
    }
}

#[test]
fn the_checker_sees_paths_in_braces_and_skips_comments() {
    let code = code_of(
        "use crate::plant::{Session, SessionConfig};\n// crate::apps::x\nlet s = \"crate::apps\"; crate::draw::palette::SU;",
    );
    let paths = crate_paths(&code);
    assert_eq!(
        paths,
        vec![
            vec!["plant".to_string(), "Session".to_string()],
            vec!["plant".to_string(), "SessionConfig".to_string()],
            vec!["draw".to_string(), "palette".to_string(), "SU".to_string()],
        ]
    );
}
