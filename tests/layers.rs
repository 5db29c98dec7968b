//! The crate's layers (docs/ARCHITECTURE.md), kept by reading the source:
//! every path a module names (`use crate::…`, `super::…`, a child module,
//! an inline `crate::…`) is an edge from its file to the file that defines
//! the module it names. No edge may run up a layer or between the two
//! peers that must not see each other (the services and the simulator, so
//! a service cannot name the truth), and no edges may close a circle:
//! neither between files nor between the folders inside any folder.
//! `#[cfg(test)]` items are not the product and are not read.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The layers, lowest first, each with the folders (under `src/`) it holds
/// and the layers it may use besides itself.
const LAYERS: &[(&str, &[&str], &[&str])] = &[
    ("base", &["base"], &[]),
    ("messages", &["msg", "rosmsg"], &["base"]),
    ("model", &["robot", "world"], &["base", "messages"]),
    ("sim", &["sim"], &["base", "messages", "model"]),
    ("services", &["services"], &["base", "messages", "model"]),
    (
        "eval",
        &["eval"],
        &["base", "messages", "model", "sim", "services"],
    ),
    (
        "run",
        &["run"],
        &["base", "messages", "model", "sim", "services", "eval"],
    ),
    (
        "edges",
        &["edges"],
        &[
            "base", "messages", "model", "sim", "services", "eval", "run",
        ],
    ),
];

/// One source file: its module path and its code without comments.
struct Source {
    module: Vec<String>,
    code: String,
    children: BTreeSet<String>,
}

/// A use of one module by another.
#[derive(Debug, Clone)]
struct Edge {
    from: String,
    to: String,
    line: usize,
}

/// `text` with comments blanked out (newlines kept, so lines still count);
/// string and character literals are kept, since attribute strings such as
/// `serialize_with = "crate::…"` name modules too.
fn without_comments(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
            continue;
        }
        if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if b[i] == '\n' {
                        out.push('\n');
                    }
                    i += 1;
                }
            }
            continue;
        }
        if c == 'r' && (next == Some('#') || next == Some('"')) && !ident_before(&b, i) {
            let mut hashes = 0;
            let mut j = i + 1;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) == Some(&'"') {
                let end: String = std::iter::once('"')
                    .chain(std::iter::repeat_n('#', hashes))
                    .collect();
                let rest: String = b[j + 1..].iter().collect();
                let len = rest.find(&end).map_or(rest.len(), |k| k + end.len());
                out.extend(&b[i..j + 1 + len]);
                i = j + 1 + len;
                continue;
            }
        }
        if c == '"' {
            out.push(c);
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(b[i]);
                    i += 1;
                }
                if i < b.len() {
                    out.push(b[i]);
                    i += 1;
                }
            }
            if i < b.len() {
                out.push('"');
                i += 1;
            }
            continue;
        }
        if c == '\'' {
            // A character literal ('x', '\n'), not a lifetime ('a).
            let len = if next == Some('\\') {
                b[i + 2..].iter().position(|&x| x == '\'').map(|k| k + 3)
            } else if b.get(i + 2) == Some(&'\'') {
                Some(3)
            } else {
                None
            };
            if let Some(len) = len {
                out.extend(&b[i..(i + len).min(b.len())]);
                i += len;
                continue;
            }
        }
        out.push(c);
        i += 1;
    }
    out
}

fn ident_before(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

/// `code` without the items under `#[cfg(test)]` (blanked, lines kept).
fn without_test_items(code: &str) -> String {
    let mut out = code.to_string();
    let mut from = 0;
    while let Some(at) = out[from..].find("#[cfg(test)]").map(|k| k + from) {
        let bytes = out.as_bytes();
        let mut i = at + "#[cfg(test)]".len();
        let mut depth = 0usize;
        while i < bytes.len() {
            match bytes[i] {
                b'{' => depth += 1,
                b'}' => {
                    depth -= 1;
                    if depth == 0 {
                        i += 1;
                        break;
                    }
                }
                b';' if depth == 0 => {
                    i += 1;
                    break;
                }
                _ => {}
            }
            i += 1;
        }
        let blank: String = out[at..i.min(out.len())]
            .chars()
            .map(|c| if c == '\n' { '\n' } else { ' ' })
            .collect();
        out.replace_range(at..i.min(out.len()), &blank);
        from = at + 1;
    }
    out
}

/// Every `.rs` file under `src/` (but the binary's), by its module path.
fn sources() -> BTreeMap<String, Source> {
    let src = common::root().join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    let mut out = BTreeMap::new();
    for path in files {
        let rel = path
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if rel == "main.rs" || rel.starts_with("cli/") {
            continue;
        }
        let mut module: Vec<String> = rel
            .trim_end_matches(".rs")
            .split('/')
            .map(str::to_string)
            .collect();
        if matches!(module.last().map(String::as_str), Some("mod" | "lib")) {
            module.pop();
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let code = without_test_items(&without_comments(&text));
        let children = code
            .lines()
            .filter_map(|l| {
                let l = l.trim();
                let l = l.strip_prefix("pub ").unwrap_or(l);
                l.strip_prefix("mod ")?
                    .strip_suffix(';')
                    .map(str::to_string)
            })
            .collect();
        out.insert(
            rel,
            Source {
                module,
                code,
                children,
            },
        );
    }
    out
}

fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            walk(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// A `use` tree without its renames (`a as b` → `a`) and whitespace.
fn without_renames(tree: &str) -> String {
    let mut out = String::new();
    let words = tree.split_inclusive(|c: char| c.is_whitespace() || matches!(c, '{' | '}' | ','));
    let mut skip_next = false;
    for w in words {
        let word = w.trim_end_matches(|c: char| c.is_whitespace());
        if skip_next {
            skip_next = false;
            // The new name; keep what follows it ('}' or ',').
            out.extend(word.chars().filter(|c| matches!(c, '{' | '}' | ',')));
            continue;
        }
        if word == "as" {
            skip_next = true;
            continue;
        }
        out.push_str(word);
    }
    out.chars().filter(|c| !c.is_whitespace()).collect()
}

/// The paths a `use` tree names: `a::{b, c::{d, e}}` → a::b, a::c::d, a::c::e.
fn expand_use(tree: &str) -> Vec<String> {
    let tree = without_renames(tree);
    let Some(open) = tree.find('{') else {
        return vec![tree];
    };
    let prefix = &tree[..open];
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.is_empty())
        .flat_map(|p| {
            let p = if p == "self" { "" } else { p };
            expand_use(p)
                .into_iter()
                .map(|s| format!("{prefix}{s}"))
                .collect::<Vec<_>>()
        })
        .map(|s| s.trim_end_matches("::").to_string())
        .collect()
}

/// The paths a file names, with their lines: its `use` declarations and
/// the `crate::`, `super::` and child-module paths in its code.
fn named_paths(source: &Source) -> Vec<(String, usize)> {
    let code = &source.code;
    let line_of = |at: usize| code[..at].matches('\n').count() + 1;
    let mut out = Vec::new();
    let mut uses = Vec::new();
    let mut i = 0;
    while let Some(k) = code[i..].find("use ").map(|k| k + i) {
        let before = code[..k].chars().last();
        let is_use = before.is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
        let end = code[k..].find(';').map_or(code.len(), |e| e + k);
        if is_use && !code[k..end].contains('(') && !code[k..end].contains('=') {
            for p in expand_use(&code[k + 4..end]) {
                out.push((p, line_of(k)));
            }
            uses.push(k..end);
        }
        i = k + 4;
    }
    let starts: Vec<String> = ["crate", "$crate", "super", "self"]
        .iter()
        .map(|s| s.to_string())
        .chain(source.children.iter().cloned())
        .collect();
    for (at, _) in code.match_indices("::") {
        // A `use` declaration's paths were read whole above.
        if uses.iter().any(|r| r.contains(&at)) {
            continue;
        }
        let head_start = code[..at]
            .rfind(|c: char| !(c.is_alphanumeric() || c == '_' || c == '$' || c == ':'))
            .map_or(0, |s| s + 1);
        let head = &code[head_start..at];
        if head.contains("::") {
            continue;
        }
        if !starts.iter().any(|s| s == head) {
            continue;
        }
        let tail_end = code[at..]
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .map_or(code.len(), |e| e + at);
        out.push((code[head_start..tail_end].to_string(), line_of(at)));
    }
    out
}

/// The file a path names, from `module`: the longest prefix that is a module.
fn resolve(path: &str, source: &Source, modules: &BTreeMap<Vec<String>, String>) -> Option<String> {
    let segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
    let mut base: Vec<String> = Vec::new();
    let mut rest = &segs[..];
    match rest.first().copied() {
        Some("crate" | "$crate") => rest = &rest[1..],
        Some("self") => {
            base = source.module.clone();
            rest = &rest[1..];
        }
        Some("super") => {
            base = source.module.clone();
            while rest.first() == Some(&"super") {
                base.pop();
                rest = &rest[1..];
            }
        }
        Some(first) if source.children.contains(first) => base = source.module.clone(),
        _ => return None,
    }
    let mut full = base;
    full.extend(rest.iter().map(|s| s.to_string()));
    (1..=full.len())
        .rev()
        .find_map(|n| modules.get(&full[..n]))
        .cloned()
}

fn edges() -> Vec<Edge> {
    let sources = sources();
    let modules: BTreeMap<Vec<String>, String> = sources
        .iter()
        .map(|(rel, s)| (s.module.clone(), rel.clone()))
        .collect();
    let mut out = Vec::new();
    for (rel, s) in &sources {
        for (path, line) in named_paths(s) {
            if let Some(to) = resolve(&path, s, &modules)
                && &to != rel
                && to != "lib.rs"
            {
                out.push(Edge {
                    from: rel.clone(),
                    to,
                    line,
                });
            }
        }
    }
    out
}

fn layer_of(rel: &str) -> Option<&'static str> {
    let top = rel.split('/').next()?;
    LAYERS
        .iter()
        .find(|(_, folders, _)| folders.contains(&top))
        .map(|(name, _, _)| *name)
}

#[test]
fn every_folder_of_src_is_in_a_layer() {
    for rel in sources().keys() {
        if rel == "lib.rs" {
            continue;
        }
        assert!(
            layer_of(rel).is_some(),
            "src/{rel} is in no layer of tests/layers.rs"
        );
    }
}

#[test]
fn no_use_runs_up_a_layer_or_across_to_the_truth() {
    let mut wrong = Vec::new();
    for e in edges() {
        let (Some(from), Some(to)) = (layer_of(&e.from), layer_of(&e.to)) else {
            continue;
        };
        let allowed = LAYERS
            .iter()
            .find(|(name, _, _)| *name == from)
            .is_some_and(|(_, _, may)| from == to || may.contains(&to));
        if !allowed {
            wrong.push(format!(
                "src/{}:{}: the {from} layer uses src/{} (the {to} layer)",
                e.from, e.line, e.to
            ));
        }
    }
    wrong.sort();
    wrong.dedup();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The circles among `nodes` (strongly connected components of more than one).
fn circles(
    nodes: &BTreeSet<String>,
    edges: &BTreeMap<String, BTreeSet<String>>,
) -> Vec<Vec<String>> {
    // Tarjan's algorithm, iteratively small enough to recurse here.
    struct T<'a> {
        edges: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<String, usize>,
        low: BTreeMap<String, usize>,
        stack: Vec<String>,
        on: BTreeSet<String>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    fn visit(t: &mut T, v: &str) {
        t.index.insert(v.to_string(), t.next);
        t.low.insert(v.to_string(), t.next);
        t.next += 1;
        t.stack.push(v.to_string());
        t.on.insert(v.to_string());
        let targets: Vec<String> = t.edges.get(v).into_iter().flatten().cloned().collect();
        for w in targets {
            if !t.index.contains_key(&w) {
                visit(t, &w);
                let lw = t.low[&w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(&w) {
                let iw = t.index[&w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(&w);
                let done = w == v;
                comp.push(w);
                if done {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in nodes {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

/// The child of `folder` that `rel` lies in (a file, or a subfolder).
fn child_of<'a>(folder: &str, rel: &'a str) -> Option<&'a str> {
    let rest = if folder.is_empty() {
        rel
    } else {
        rel.strip_prefix(folder)?.strip_prefix('/')?
    };
    Some(rest.split('/').next().unwrap_or(rest))
}

#[test]
fn no_circles_between_files_or_folders() {
    let all = edges();
    let files: BTreeSet<String> = sources().keys().cloned().collect();
    let mut folders: BTreeSet<String> = BTreeSet::from([String::new()]);
    for f in &files {
        let mut parts: Vec<&str> = f.split('/').collect();
        parts.pop();
        for n in 1..=parts.len() {
            folders.insert(parts[..n].join("/"));
        }
    }
    let mut found = Vec::new();
    let by_file: BTreeMap<String, BTreeSet<String>> =
        all.iter().fold(BTreeMap::new(), |mut m, e| {
            m.entry(e.from.clone()).or_default().insert(e.to.clone());
            m
        });
    for c in circles(&files, &by_file) {
        let lines: Vec<String> = all
            .iter()
            .filter(|e| c.contains(&e.from) && c.contains(&e.to))
            .map(|e| format!("  src/{}:{} uses src/{}", e.from, e.line, e.to))
            .collect();
        found.push(format!("files {}:\n{}", c.join(" → "), lines.join("\n")));
    }
    for folder in &folders {
        let mut nodes = BTreeSet::new();
        let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        let mut witness: BTreeMap<(String, String), &Edge> = BTreeMap::new();
        for e in &all {
            let (Some(a), Some(b)) = (child_of(folder, &e.from), child_of(folder, &e.to)) else {
                continue;
            };
            nodes.insert(a.to_string());
            nodes.insert(b.to_string());
            if a != b {
                graph
                    .entry(a.to_string())
                    .or_default()
                    .insert(b.to_string());
                witness.entry((a.to_string(), b.to_string())).or_insert(e);
            }
        }
        for c in circles(&nodes, &graph) {
            let lines: Vec<String> = witness
                .iter()
                .filter(|((a, b), _)| c.contains(a) && c.contains(b))
                .map(|((a, b), e)| {
                    format!("  {a} → {b}: src/{}:{} uses src/{}", e.from, e.line, e.to)
                })
                .collect();
            found.push(format!(
                "in src/{folder}: {}\n{}",
                c.join(" ↔ "),
                lines.join("\n")
            ));
        }
    }
    found.sort();
    found.dedup();
    assert!(
        found.is_empty(),
        "{} circles:\n{}",
        found.len(),
        found.join("\n")
    );
}

#[test]
fn the_reader_sees_what_the_compiler_sees() {
    let code = without_test_items(&without_comments(
        "use crate::a::{b, c::{d, e as f}};\n// crate::x::y\nlet s = \"crate::g::h\";\n#[cfg(test)]\nmod tests { use crate::z; }\n",
    ));
    let source = Source {
        module: vec!["m".into()],
        code,
        children: BTreeSet::new(),
    };
    let paths: Vec<String> = named_paths(&source).into_iter().map(|(p, _)| p).collect();
    assert!(paths.contains(&"crate::a::b".to_string()), "{paths:?}");
    assert!(paths.contains(&"crate::a::c::d".to_string()), "{paths:?}");
    assert!(paths.contains(&"crate::a::c::e".to_string()), "{paths:?}");
    assert!(paths.contains(&"crate::g::h".to_string()), "{paths:?}");
    assert!(
        !paths.iter().any(|p| p.contains("::x") || p.contains("::z")),
        "{paths:?}"
    );
    // A group names its members, not the module it is read from.
    assert!(
        !paths.iter().any(|p| p == "crate::a" || p == "crate::a::"),
        "{paths:?}"
    );
}
