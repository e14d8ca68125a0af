//! Atomic file writes: a temporary file in the same directory, then rename,
//! so a reader (or a kill) never sees a half-written result; stale
//! temporaries of a killed writer are found by their names and removed.
//!
//! What the rename replaces is only ever a regular file: a symlink is
//! followed (the file it points to is replaced, the link stays), a device
//! node or FIFO (`--out /dev/stdout`) is written through, a directory is
//! refused.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Where the bytes for a user-named path go.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// A regular file (or none yet): written to a temporary file beside it,
    /// then renamed over it.
    Atomic(PathBuf),
    /// A device node, FIFO or socket: opened and written in place.
    Through(PathBuf),
}

/// Resolves `path`: symlinks are followed to the file they name (also when
/// it does not exist yet), so that the link is kept and its target written.
pub fn target(path: &Path) -> std::io::Result<Target> {
    let kind_of = |m: &std::fs::Metadata, p: &Path| -> std::io::Result<Option<Target>> {
        let kind = m.file_type();
        if kind.is_dir() {
            return Err(std::io::Error::other(format!(
                "{} is a directory, not a file to write",
                p.display()
            )));
        }
        Ok((!kind.is_file()).then(|| Target::Through(p.to_path_buf())))
    };
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Ok(Target::Atomic(path.to_path_buf()))
        }
        Err(e) => return Err(e),
    };
    if !meta.file_type().is_symlink() {
        return Ok(kind_of(&meta, path)?.unwrap_or_else(|| Target::Atomic(path.to_path_buf())));
    }
    match std::fs::metadata(path) {
        // A device or pipe behind the link (/dev/stdout): written through
        // the link, which the kernel resolves.
        Ok(m) => match kind_of(&m, path)? {
            Some(through) => Ok(through),
            None => Ok(Target::Atomic(std::fs::canonicalize(path)?)),
        },
        // A dangling link: the file it names is created.
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let mut p = path.to_path_buf();
            for _ in 0..40 {
                match std::fs::read_link(&p) {
                    Ok(link) => {
                        p = match p.parent() {
                            Some(parent) if link.is_relative() => parent.join(link),
                            _ => link,
                        }
                    }
                    Err(_) => return Ok(Target::Atomic(p)),
                }
            }
            Err(std::io::Error::other(format!(
                "{}: too many levels of symbolic links",
                path.display()
            )))
        }
        Err(e) => Err(e),
    }
}

/// What names one writer's temporaries: the process id and a number unique
/// within the process (`PID_N`), so that two threads writing the same file
/// (two jobs storing the archive's `experiment.yaml`) never share one.
pub fn writer_tag() -> String {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    format!("{}_{n}", std::process::id())
}

/// Whether `tag` is a [`writer_tag`] (or a bare process id, as written
/// before the per-process number).
pub fn is_writer_tag(tag: &str) -> bool {
    tag.starts_with(|c: char| c.is_ascii_digit())
        && tag.bytes().all(|b| b.is_ascii_digit() || b == b'_')
}

/// The temporary name a writer of `path` uses: hidden, in the same
/// directory (so the rename stays on one file system), with the writer's
/// [`writer_tag`].
pub fn temporary_for(path: &Path) -> std::io::Result<PathBuf> {
    let dir = parent_of(path);
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::other(format!("{} has no file name", path.display())))?;
    Ok(dir.join(format!(".{}.tmp{}", name.to_string_lossy(), writer_tag())))
}

/// A temporary for `path` that keeps its extension (`.fig.tmpPID_N.png`), for
/// writers that pick the format by it (plotters' bitmap encoder).
pub fn temporary_keeping_extension(path: &Path) -> std::io::Result<PathBuf> {
    let dir = parent_of(path);
    let stem = path
        .file_stem()
        .ok_or_else(|| std::io::Error::other(format!("{} has no file name", path.display())))?;
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    Ok(dir.join(format!(
        ".{}.tmp{}{ext}",
        stem.to_string_lossy(),
        writer_tag()
    )))
}

/// Reads `path`; a relative path that does not exist and names one of
/// `bundled` (path, text) reads that embedded copy instead (the assets
/// compiled into the binary, for gaitlab run from another directory).
pub fn read_or_bundled(path: &Path, bundled: &[(&str, &str)]) -> std::io::Result<String> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(text),
        Err(e) => {
            let copy = bundled
                .iter()
                .find(|(name, _)| path.is_relative() && Path::new(name) == path);
            match (e.kind(), copy) {
                (std::io::ErrorKind::NotFound, Some((_, text))) => Ok(text.to_string()),
                _ => Err(e),
            }
        }
    }
}

/// The directory `path` is in (`.` for a bare file name).
pub fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    match target(path)? {
        Target::Through(device) => {
            let mut f = std::fs::OpenOptions::new().write(true).open(&device)?;
            f.write_all(bytes)?;
            f.flush()
        }
        Target::Atomic(path) => {
            std::fs::create_dir_all(parent_of(&path))?;
            let tmp = temporary_for(&path)?;
            {
                let mut f = std::fs::File::create(&tmp)?;
                f.write_all(bytes)?;
                f.sync_all()?;
            }
            std::fs::rename(&tmp, &path)
        }
    }
}

/// Moves a finished temporary file `tmp` (written beside `path`, e.g. by a
/// library that only writes to paths) to `path`, with the rules of
/// [`write_atomic`].
pub fn commit_temporary(tmp: &Path, path: &Path) -> std::io::Result<()> {
    match target(path)? {
        Target::Atomic(dest) if parent_of(&dest) == parent_of(tmp) => std::fs::rename(tmp, &dest),
        // Elsewhere (a symlink into another directory) or a device: copy the
        // bytes with the same rules, then drop the temporary.
        _ => {
            let bytes = std::fs::read(tmp)?;
            write_atomic(path, &bytes)?;
            std::fs::remove_file(tmp)
        }
    }
}

/// Whether `name` is a temporary of [`temporary_for`] or of a checkpoint's
/// two-step replace (`.NAME.tmpPID_N`, `.NAME.oldPID_N`).
pub fn is_temporary_name(name: &str) -> bool {
    is_bare_temporary_name(name)
        || name
            .rsplit_once('.')
            .is_some_and(|(head, ext)| !ext.is_empty() && is_bare_temporary_name(head))
}

fn is_bare_temporary_name(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('.') else {
        return false;
    };
    ["tmp", "old"].iter().any(|tag| {
        rest.rfind(&format!(".{tag}"))
            .is_some_and(|i| i > 0 && is_writer_tag(&rest[i + 1 + tag.len()..]))
    })
}

/// Removes the temporaries a killed writer left directly in `dir` (files
/// and directories); the caller must own `dir` (hold its lock), since a
/// live writer's temporary looks the same. Returns what was removed.
pub fn remove_stale_temporaries(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(removed),
        Err(e) => return Err(e),
    };
    for entry in entries {
        let entry = entry?;
        let name = entry.file_name();
        if !is_temporary_name(&name.to_string_lossy()) {
            continue;
        }
        let path = entry.path();
        if entry.file_type()?.is_dir() {
            std::fs::remove_dir_all(&path)?;
        } else {
            std::fs::remove_file(&path)?;
        }
        removed.push(path);
    }
    removed.sort();
    Ok(removed)
}

/// The largest YAML file gaitlab reads (its own are a few kB).
pub const MAX_YAML_BYTES: u64 = 1 << 20;
/// The deepest nesting of flow collections (`[`, `{`) or of block
/// indentation levels a YAML file may have (gaitlab's go 4 deep).
pub const MAX_YAML_DEPTH: usize = 64;

/// Reads a YAML file for `what` ("experiment file", ...), refusing one too
/// large or too deeply nested before the parser sees it (the parser's time
/// grows with the square of the nesting).
pub fn read_yaml(path: &Path, what: &str) -> Result<String, String> {
    let err = |e: String| format!("{what} {}: {e}", path.display());
    let meta = std::fs::metadata(path).map_err(|e| err(e.to_string()))?;
    if meta.is_file() && meta.len() > MAX_YAML_BYTES {
        return Err(err(format!(
            "{} bytes; at most {MAX_YAML_BYTES} are read",
            meta.len()
        )));
    }
    let mut text = String::new();
    {
        use std::io::Read;
        std::fs::File::open(path)
            .map_err(|e| err(e.to_string()))?
            .take(MAX_YAML_BYTES + 1)
            .read_to_string(&mut text)
            .map_err(|e| err(e.to_string()))?;
    }
    if text.len() as u64 > MAX_YAML_BYTES {
        return Err(err(format!("more than {MAX_YAML_BYTES} bytes")));
    }
    check_yaml_depth(&text).map_err(err)?;
    Ok(text)
}

/// Nesting of flow brackets outside quotes and comments, and the number of
/// distinct indentation levels open at once.
pub fn check_yaml_depth(text: &str) -> Result<(), String> {
    let mut flow = 0usize;
    let mut indents: Vec<usize> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let body = line.trim_start_matches([' ', '-']);
        if flow == 0 && !body.is_empty() && !body.starts_with('#') {
            let indent = line.len() - line.trim_start().len();
            while indents.last().is_some_and(|&i| i > indent) {
                indents.pop();
            }
            if indents.last() != Some(&indent) {
                indents.push(indent);
            }
            if indents.len() > MAX_YAML_DEPTH {
                return Err(format!(
                    "line {}: nested more than {MAX_YAML_DEPTH} levels deep",
                    n + 1
                ));
            }
        }
        let mut quote: Option<char> = None;
        for c in line.chars() {
            match (quote, c) {
                (None, '#') => break,
                (None, '"' | '\'') => quote = Some(c),
                (Some(q), c) if c == q => quote = None,
                (None, '[' | '{') => {
                    flow += 1;
                    if flow > MAX_YAML_DEPTH {
                        return Err(format!(
                            "line {}: brackets nested more than {MAX_YAML_DEPTH} deep",
                            n + 1
                        ));
                    }
                }
                (None, ']' | '}') => flow = flow.saturating_sub(1),
                _ => {}
            }
        }
    }
    Ok(())
}

/// Serde for an f64 that may be infinite or NaN (a `max_grad_norm: .inf`):
/// finite values stay JSON numbers, the others are the strings "inf",
/// "-inf" and "nan", which JSON can carry and YAML reads back too (besides
/// its own `.inf`). Plain serde_json writes them as `null` and cannot read
/// them back.
pub mod non_finite {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else if v.is_nan() {
            s.serialize_str("nan")
        } else if *v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum NumberOrWord {
        Number(f64),
        Word(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        match NumberOrWord::deserialize(d)? {
            NumberOrWord::Number(v) => Ok(v),
            NumberOrWord::Word(w) => match w.trim().to_ascii_lowercase().as_str() {
                "inf" | "+inf" | ".inf" | "infinity" => Ok(f64::INFINITY),
                "-inf" | "-.inf" | "-infinity" => Ok(f64::NEG_INFINITY),
                "nan" | ".nan" => Ok(f64::NAN),
                _ => Err(serde::de::Error::custom(format!(
                    "expected a number, inf, -inf or nan, got '{w}'"
                ))),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("gaitlab-io-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_symlink_is_kept_and_its_target_written() {
        let dir = scratch("symlink");
        let real = dir.join("real.csv");
        std::fs::write(&real, "old").unwrap();
        let link = dir.join("link.csv");
        std::os::unix::fs::symlink("real.csv", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        // A dangling link: the file it names is created.
        let dangling = dir.join("dangling.csv");
        std::os::unix::fs::symlink("later.csv", &dangling).unwrap();
        write_atomic(&dangling, b"x").unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("later.csv")).unwrap(), "x");
        assert!(std::fs::symlink_metadata(&dangling)
            .unwrap()
            .file_type()
            .is_symlink());
    }

    #[test]
    fn a_device_is_written_through_and_a_directory_refused() {
        write_atomic(Path::new("/dev/null"), b"bytes").unwrap();
        use std::os::unix::fs::FileTypeExt;
        let kind = std::fs::metadata("/dev/null").unwrap().file_type();
        assert!(kind.is_char_device(), "/dev/null is still a device");
        let dir = scratch("dir");
        let err = write_atomic(&dir, b"x").unwrap_err().to_string();
        assert!(err.contains("is a directory"), "{err}");
        assert_eq!(
            target(Path::new("/dev/null")).unwrap(),
            Target::Through("/dev/null".into())
        );
    }

    #[test]
    fn threads_writing_one_file_at_once_all_succeed() {
        let dir = scratch("threads");
        let path = dir.join("experiment.yaml");
        std::thread::scope(|s| {
            for t in 0..4u8 {
                let path = &path;
                s.spawn(move || {
                    for i in 0..200u8 {
                        write_atomic(path, &[t, i]).unwrap();
                    }
                });
            }
        });
        assert_eq!(std::fs::read(&path).unwrap().len(), 2);
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1, "no temporary left behind");
    }

    #[test]
    fn stale_temporaries_are_recognised_by_name_only() {
        for name in [
            ".eval.csv.tmp123",
            ".checkpoint.old9",
            ".checkpoint.tmp42",
            ".checkpoint.tmp42_7",
            ".fig3.tmp5.png",
            ".fig3.tmp5_0.png",
        ] {
            assert!(is_temporary_name(name), "{name}");
        }
        for name in [
            "eval.csv",
            ".tmp123",
            ".x.tmp",
            ".x.tmpabc",
            ".x.tmp_1",
            "x.tmp1",
            ".hidden",
        ] {
            assert!(!is_temporary_name(name), "{name}");
        }
        let dir = scratch("stale");
        std::fs::write(dir.join(".train.csv.tmp77"), "half").unwrap();
        std::fs::create_dir_all(dir.join(".checkpoint.tmp77")).unwrap();
        std::fs::write(dir.join("train.csv"), "kept").unwrap();
        let removed = remove_stale_temporaries(&dir).unwrap();
        assert_eq!(removed.len(), 2);
        assert!(dir.join("train.csv").exists());
        assert!(!dir.join(".train.csv.tmp77").exists());
    }

    #[test]
    fn yaml_too_large_or_too_deep_is_refused_before_parsing() {
        let dir = scratch("yaml");
        let deep = dir.join("deep.yaml");
        std::fs::write(
            &deep,
            format!("a: {}{}", "[".repeat(100_000), "]".repeat(100_000)),
        )
        .unwrap();
        let err = read_yaml(&deep, "experiment file").unwrap_err();
        assert!(err.contains("deep.yaml") && err.contains("nested"), "{err}");
        let indented = dir.join("indented.yaml");
        let text: String = (0..100)
            .map(|i| format!("{}k{i}:\n", " ".repeat(i)))
            .collect();
        std::fs::write(&indented, text).unwrap();
        let err = read_yaml(&indented, "experiment file").unwrap_err();
        assert!(err.contains("levels deep"), "{err}");
        let big = dir.join("big.yaml");
        std::fs::write(&big, "# padding\n".repeat(200_000)).unwrap();
        let err = read_yaml(&big, "experiment file").unwrap_err();
        assert!(err.contains("bytes"), "{err}");
        // Brackets in quotes and comments do not count; gaitlab's files pass.
        assert!(check_yaml_depth("a: '[[[['\n# {{{{\nb: [1, [2]]\n").is_ok());
        let mut dirs = vec![PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/experiments"
        ))];
        let mut checked = 0;
        while let Some(d) = dirs.pop() {
            for f in std::fs::read_dir(d).unwrap() {
                let f = f.unwrap().path();
                if f.is_dir() {
                    dirs.push(f);
                } else if f.extension().is_some_and(|e| e == "yaml") {
                    read_yaml(&f, "experiment file").unwrap();
                    checked += 1;
                }
            }
        }
        assert!(checked > 5, "{checked} files");
    }

    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Limit {
        #[serde(with = "non_finite")]
        v: f64,
    }

    #[test]
    fn non_finite_values_round_trip_through_json_and_yaml() {
        for v in [0.5, f64::INFINITY, f64::NEG_INFINITY] {
            let json = serde_json::to_string(&Limit { v }).unwrap();
            assert_eq!(serde_json::from_str::<Limit>(&json).unwrap(), Limit { v });
        }
        let nan: Limit =
            serde_json::from_str(&serde_json::to_string(&Limit { v: f64::NAN }).unwrap()).unwrap();
        assert!(nan.v.is_nan());
        assert_eq!(
            serde_json::to_string(&Limit { v: 0.5 }).unwrap(),
            r#"{"v":0.5}"#
        );
        let yaml: Limit = serde_yaml_ng::from_str("v: .inf").unwrap();
        assert_eq!(yaml.v, f64::INFINITY);
        let err = serde_json::from_str::<Limit>(r#"{"v":"lots"}"#).unwrap_err();
        assert!(err.to_string().contains("lots"), "{err}");
    }
}
