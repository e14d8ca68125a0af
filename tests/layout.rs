//! The source tree's layering, read from the code: within a folder no
//! module imports one that imports it back (a module may use its parent's
//! facade and its own children).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Every module of src/ by its path (`experiment/trainer`, `rl/ppo`), with
/// its text minus comments and unit tests.
fn modules() -> BTreeMap<String, String> {
    fn walk(dir: &Path, root: &Path, out: &mut BTreeMap<String, String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, root, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(root).unwrap().with_extension("");
                let mut name = rel.to_string_lossy().replace('\\', "/");
                if let Some(parent) = name.strip_suffix("/mod") {
                    name = parent.to_string();
                }
                let text = std::fs::read_to_string(&p).unwrap();
                let text = match text.find("#[cfg(test)]\nmod tests") {
                    Some(i) => &text[..i],
                    None => &text,
                };
                let code: Vec<&str> = text
                    .lines()
                    .filter(|l| !l.trim_start().starts_with("//"))
                    .collect();
                out.insert(name, code.join("\n"));
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    walk(&root, &root, &mut out);
    out
}

/// The module a `crate::`/`super::`/`self::` path used in `from` names
/// (the longest prefix that is a module).
fn target(from: &str, path: &str, names: &BTreeSet<&str>) -> Option<String> {
    let mut parts: Vec<&str> = path.split("::").collect();
    let base: Vec<&str> = match parts[0] {
        "crate" => vec![],
        "self" => from.split('/').collect(),
        "super" => {
            let mut b: Vec<&str> = from.split('/').collect();
            b.pop();
            while parts.len() > 1 && parts[1] == "super" {
                b.pop();
                parts.remove(0);
            }
            b
        }
        _ => return None,
    };
    parts.remove(0);
    for k in (1..=parts.len()).rev() {
        let mut cand = base.clone();
        cand.extend(&parts[..k]);
        let cand = cand.join("/");
        if names.contains(cand.as_str()) {
            return Some(cand);
        }
    }
    None
}

fn parent(m: &str) -> &str {
    m.rsplit_once('/').map_or("", |(p, _)| p)
}

#[test]
fn no_module_imports_one_that_imports_it_back_within_a_folder() {
    let mods = modules();
    let names: BTreeSet<&str> = mods.keys().map(String::as_str).collect();
    // Edges between siblings: (from, to) -> the path that makes it.
    let mut edges: BTreeMap<&str, BTreeMap<String, String>> = BTreeMap::new();
    for (m, text) in &mods {
        for (i, _) in text
            .match_indices("crate::")
            .chain(text.match_indices("super::"))
            .chain(text.match_indices("self::"))
        {
            // Only at a path's start.
            if i > 0 {
                let c = text.as_bytes()[i - 1];
                if c.is_ascii_alphanumeric() || c == b'_' || c == b':' {
                    continue;
                }
            }
            let path: String = text[i..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            let path = path.trim_end_matches(':');
            if let Some(t) = target(m, path, &names) {
                if t != *m && parent(&t) == parent(m) {
                    edges
                        .entry(m)
                        .or_default()
                        .entry(t)
                        .or_insert(path.to_string());
                }
            }
        }
    }
    // A depth-first search for a way back to each module.
    let mut circles = Vec::new();
    for start in mods.keys() {
        let mut stack = vec![vec![start.clone()]];
        while let Some(way) = stack.pop() {
            let last = way.last().unwrap();
            for next in edges.get(last.as_str()).into_iter().flat_map(|e| e.keys()) {
                if next == start {
                    let steps: Vec<String> = way
                        .iter()
                        .zip(way.iter().skip(1).chain([start]))
                        .map(|(a, b)| format!("{a} ({})", edges[a.as_str()][b]))
                        .collect();
                    circles.push(steps.join(" -> "));
                } else if !way.contains(next) {
                    let mut longer = way.clone();
                    longer.push(next.clone());
                    stack.push(longer);
                }
            }
        }
    }
    assert!(
        circles.is_empty(),
        "import circles:\n{}",
        circles.join("\n")
    );
    // The scan sees imports at all (else it proves nothing): trainer uses
    // its siblings.
    assert!(edges["experiment/trainer"].contains_key("experiment/records"));
}

/// Each `fn` with a body in `code` (comments, strings and characters
/// skipped): its name, first line (from 1) and length in lines, header to
/// closing brace.
fn functions(code: &str) -> Vec<(String, usize, usize)> {
    // The code with every comment, string and character literal blanked
    // (newlines kept), so that braces and `fn` are code's own.
    let src: Vec<char> = code.chars().collect();
    let mut bare = String::with_capacity(code.len());
    let mut i = 0;
    while i < src.len() {
        let c = src[i];
        let next = src.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < src.len() && src[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            while i + 1 < src.len() && !(src[i] == '*' && src[i + 1] == '/') {
                bare.push(if src[i] == '\n' { '\n' } else { ' ' });
                i += 1;
            }
            i += 2;
        } else if c == 'r' && (next == Some('"') || next == Some('#')) && {
            let hashes = src[i + 1..].iter().take_while(|&&h| h == '#').count();
            src.get(i + 1 + hashes) == Some(&'"')
        } {
            let hashes = src[i + 1..].iter().take_while(|&&h| h == '#').count();
            i += 2 + hashes;
            let close: Vec<char> = std::iter::once('"')
                .chain(std::iter::repeat_n('#', hashes))
                .collect();
            while i < src.len() && src[i..].iter().take(close.len()).ne(close.iter()) {
                bare.push(if src[i] == '\n' { '\n' } else { ' ' });
                i += 1;
            }
            i += close.len();
        } else if c == '"' {
            i += 1;
            while i < src.len() && src[i] != '"' {
                if src[i] == '\\' {
                    i += 1;
                }
                if src.get(i) == Some(&'\n') {
                    bare.push('\n');
                }
                i += 1;
            }
            i += 1;
        } else if c == '\'' && (src.get(i + 2) == Some(&'\'') || next == Some('\\')) {
            // A character literal ('x', '\n', '\u{..}'); a lifetime stays.
            i += 1;
            while i < src.len() && src[i] != '\'' {
                if src[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
        } else {
            bare.push(c);
            i += 1;
        }
    }
    let lines: Vec<&str> = bare.lines().collect();
    let mut out = Vec::new();
    for (n, line) in lines.iter().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        let Some(at) = words.iter().position(|w| *w == "fn") else {
            continue;
        };
        let Some(name) = words.get(at + 1).map(|w| {
            w.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                .next()
                .unwrap_or("")
        }) else {
            continue;
        };
        if name.is_empty() {
            continue;
        }
        // The body: from the first `{` to its match, unless a `;` ends the
        // declaration first (a trait method without a body).
        let (mut depth, mut opened) = (0usize, false);
        'scan: for (k, l) in lines.iter().enumerate().skip(n) {
            let from = if k == n {
                line.find("fn").unwrap_or(0)
            } else {
                0
            };
            for ch in l[from..].chars() {
                match ch {
                    ';' if !opened => break 'scan,
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => {
                        depth = depth.saturating_sub(1);
                        if opened && depth == 0 {
                            out.push((name.to_string(), n + 1, k - n + 1));
                            break 'scan;
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    out
}

#[test]
fn the_function_scan_measures_bodies_and_skips_braces_in_text() {
    let code = "fn a() {\n    let s = \"}{ fn x() {\";\n    let c = '}';\n    // }\n}\n\
                trait T { fn b(&self); }\n\
                pub(crate) fn c<'a>(x: &'a str) -> &'a str {\n    let r = r#\"{\"#;\n    x\n}\n";
    let found = functions(code);
    assert_eq!(
        found,
        vec![("a".to_string(), 1, 5), ("c".to_string(), 7, 4)],
        "{found:?}"
    );
}

#[test]
fn no_library_function_runs_over_80_lines() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = vec![root.clone()];
    let mut long = Vec::new();
    let mut seen = 0;
    while let Some(p) = files.pop() {
        if p.is_dir() {
            files.extend(std::fs::read_dir(&p).unwrap().map(|e| e.unwrap().path()));
            continue;
        }
        if p.extension().is_none_or(|x| x != "rs") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        // Unit tests are not library code.
        let text = match text.find("#[cfg(test)]\nmod tests") {
            Some(i) => &text[..i],
            None => &text,
        };
        for (name, line, length) in functions(text) {
            seen += 1;
            if length > 80 {
                long.push(format!("{}:{line} {name}: {length} lines", p.display()));
            }
        }
    }
    // The scan reads the tree at all: gaitlab has hundreds of functions.
    assert!(seen > 500, "only {seen} functions found");
    assert!(
        long.is_empty(),
        "functions over 80 lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn library_errors_are_typed_not_strings() {
    // `Result<_, String>` stays only at the edge: clap's value parsers in
    // src/cli/ (their signature) and main.
    let mods = modules();
    let stringly: Vec<&String> = mods
        .iter()
        .filter(|(m, _)| !m.starts_with("cli") && *m != "main")
        .filter(|(_, text)| {
            text.split("Result<").skip(1).any(|rest| {
                // The parameters at the top level of `Result<...>`.
                let (mut depth, mut parts) = (1, vec![String::new()]);
                for c in rest.chars() {
                    depth += (c == '<') as i32 - (c == '>') as i32;
                    match c {
                        _ if depth == 0 => break,
                        ',' if depth == 1 => parts.push(String::new()),
                        _ => parts.last_mut().unwrap().push(c),
                    }
                }
                parts.len() == 2 && parts[1].trim() == "String"
            })
        })
        .map(|(m, _)| m)
        .collect();
    assert!(stringly.is_empty(), "Result<_, String> in {stringly:?}");
    // The check sees the edge's own (else it proves nothing).
    assert!(mods["cli"].contains("Result<usize, String>"));
}
