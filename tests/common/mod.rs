//! What the integration tests share: scratch directories, damaged copies
//! of a file, and a directory copy.

#![allow(dead_code)]

pub mod experiment;

use std::path::{Path, PathBuf};
use std::process::Command;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A fresh scratch directory for one test (`kind`: the test file's, `tag`:
/// the test's).
pub fn scratch(kind: &str, tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitlab-{kind}-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `n` damaged copies of `original`, of five kinds in turn.
pub fn mutations(original: &[u8], n: usize, seed: u64) -> Vec<Vec<u8>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|k| {
            let mut b = original.to_vec();
            let len = b.len().max(1);
            match k % 5 {
                0 => b.truncate(rng.gen_range(0..len)),
                1 => {
                    for _ in 0..rng.gen_range(1..8) {
                        let i = rng.gen_range(0..len).min(b.len().saturating_sub(1));
                        if !b.is_empty() {
                            b[i] ^= 1 << rng.gen_range(0..8);
                        }
                    }
                }
                2 => {
                    // A span replaced by printable garbage.
                    let i = rng.gen_range(0..len).min(b.len());
                    let j = (i + rng.gen_range(1..64)).min(b.len());
                    let junk: Vec<u8> = (i..j).map(|_| rng.gen_range(b' '..=b'~')).collect();
                    b.splice(i..j, junk);
                }
                3 => {
                    // A span repeated elsewhere (duplicated keys, elements).
                    let i = rng.gen_range(0..len).min(b.len());
                    let j = (i + rng.gen_range(1..200)).min(b.len());
                    let span = b[i..j].to_vec();
                    let at = rng.gen_range(0..=b.len());
                    b.splice(at..at, span);
                }
                _ => {
                    // Arbitrary bytes, not UTF-8.
                    let at = rng.gen_range(0..=b.len());
                    let junk: Vec<u8> = (0..rng.gen_range(1..32)).map(|_| rng.gen()).collect();
                    b.splice(at..at, junk);
                }
            }
            b
        })
        .collect()
}

/// `n` edited copies of a text file, line by line, of five kinds in turn:
/// edits a person makes, most of which leave well-formed YAML (a deleted,
/// commented, swapped or re-indented line, a digit changed), where
/// `mutations`' byte damage almost never does.
pub fn line_edits(original: &str, n: usize, seed: u64) -> Vec<String> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let lines: Vec<&str> = original.lines().collect();
    (0..n)
        .map(|k| {
            let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            let i = rng.gen_range(0..l.len());
            match k % 5 {
                0 => {
                    l.remove(i);
                }
                1 => l.insert(i, format!("# a comment {k}")),
                2 => {
                    let j = rng.gen_range(0..l.len());
                    l.swap(i, j);
                }
                3 => {
                    let digits: Vec<usize> = l[i]
                        .char_indices()
                        .filter(|(_, c)| c.is_ascii_digit())
                        .map(|(p, _)| p)
                        .collect();
                    if let Some(&p) = digits.get(rng.gen_range(0..digits.len().max(1))) {
                        let d = char::from(b'0' + rng.gen_range(0..10u8));
                        l[i].replace_range(p..p + 1, &d.to_string());
                    }
                }
                _ => l[i] = format!("{}  ", l[i]),
            }
            l.join("\n") + "\n"
        })
        .collect()
}

pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// Runs `cmd` and returns its standard output, panicking with the command,
/// its output and its errors when it cannot start or does not succeed
/// (the tools the tests run, python3's packages, ffmpeg, maturin, are
/// `.ci/setup`'s).
pub fn stdout_of(cmd: &mut Command) -> String {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{cmd:?}: {e} (.ci/setup installs what the tests run)"));
    assert!(
        out.status.success(),
        "{cmd:?}:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}
