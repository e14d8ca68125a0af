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
