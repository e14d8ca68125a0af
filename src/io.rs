//! Atomic file writes: a temporary file in the same directory, then rename,
//! so a reader (or a kill) never sees a half-written result; stale
//! temporaries of a killed writer are found by their names and removed.
//!
//! Two kinds of path are written:
//! - files gaitlab names itself inside its own output directories (a job's
//!   records, `tables/`, `figures/`, a checkpoint): [`write_atomic`] and
//!   [`commit_temporary`] replace whatever entry has that name, a symlink
//!   included, and never follow it. Results trees are committed and cloned,
//!   git stores symlinks, and a cloned `tables/table1.md -> ~/.bashrc` must
//!   not make `gaitlab tables` write there;
//! - paths the user names (`--out`): [`write_user_path`] and
//!   [`commit_user_path`] follow a symlink (the file it points to is
//!   replaced, the link stays), write a device node or FIFO
//!   (`--out /dev/stdout`) through, and refuse a directory.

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

/// The largest URDF gaitlab reads (the A1's is 18 kB).
pub const MAX_URDF_BYTES: u64 = 4 << 20;
/// The largest results file (CSV, JSON) `gaitlab tables` and the readers
/// of finished jobs read (a 1 M-step job's largest is about 1 MB).
pub const MAX_RECORD_BYTES: u64 = 256 << 20;

/// Reads `path` as UTF-8 text, at most `max_bytes` of it: a larger file (or
/// a device such as `/dev/zero`) is an error instead of a read that lasts
/// until memory runs out.
pub fn read_bounded(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(max_bytes + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(std::io::Error::other(format!(
            "more than {max_bytes} bytes; at most {max_bytes} are read"
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text ({e})"),
        )
    })
}

/// A results file of a finished job, bounded by [`MAX_RECORD_BYTES`].
pub fn read_record(path: &Path) -> std::io::Result<String> {
    read_bounded(path, MAX_RECORD_BYTES)
}

/// Reads `path` (at most `max_bytes`); a relative path that does not exist and names one of
/// `bundled` (path, text) reads that embedded copy instead (the assets
/// compiled into the binary, for gaitlab run from another directory).
pub fn read_or_bundled(
    path: &Path,
    bundled: &[(&str, &str)],
    max_bytes: u64,
) -> std::io::Result<String> {
    match read_bounded(path, max_bytes) {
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

/// Creates the output directory `dir` (and its parents); a file or other
/// entry already there is named as such, not as `File exists (os error 17)`.
pub fn create_dir(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| {
        let mut p = Some(dir);
        while let Some(q) = p {
            if std::fs::metadata(q).is_ok_and(|m| !m.is_dir()) {
                let what = if q == dir {
                    "it".to_string()
                } else {
                    q.display().to_string()
                };
                return std::io::Error::other(format!(
                    "{what} exists and is not a directory (a directory of outputs is written here)"
                ));
            }
            p = q.parent();
        }
        e
    })
}

/// The directory `path` is in (`.` for a bare file name).
pub fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Writes a file gaitlab names inside its own output directory: a
/// temporary beside it, then a rename over the entry itself, so that a
/// symlink (or any other entry) of that name is replaced, never followed.
/// A directory of that name is refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    refuse_directory(path)?;
    replace_via_temporary(path, bytes)
}

/// Writes `bytes` to a new temporary beside `path` and renames it over
/// `path`; a failed write (a full disk) leaves no temporary behind.
fn replace_via_temporary(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    std::fs::create_dir_all(parent_of(path))?;
    let tmp = temporary_for(path)?;
    let written = create_new(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    if let Err(e) = written.and_then(|_| std::fs::rename(&tmp, path)) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    Ok(())
}

/// Moves a finished temporary `tmp` (written beside `path` by a library
/// that only writes to paths) over the entry `path`, with the rules of
/// [`write_atomic`].
pub fn commit_temporary(tmp: &Path, path: &Path) -> std::io::Result<()> {
    refuse_directory(path)?;
    if parent_of(tmp) == parent_of(path) {
        return std::fs::rename(tmp, path);
    }
    let bytes = std::fs::read(tmp)?;
    write_atomic(path, &bytes)?;
    std::fs::remove_file(tmp)
}

fn refuse_directory(path: &Path) -> std::io::Result<()> {
    // A results tree from elsewhere with `tables -> ~/.ssh` would have the
    // files gaitlab names written there.
    let parent = parent_of(path);
    if std::fs::symlink_metadata(parent).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(std::io::Error::other(format!(
            "{} is a symbolic link; gaitlab writes the files it names only into real \
             directories (a results tree from elsewhere could point it anywhere): replace \
             the link by a directory",
            parent.display()
        )));
    }
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => Err(std::io::Error::other(format!(
            "{} is a directory, not a file to write",
            path.display()
        ))),
        _ => Ok(()),
    }
}

/// Creates a temporary that did not exist (an entry planted under its name,
/// a symlink too, is an error instead of a file written through).
fn create_new(path: &Path) -> std::io::Result<std::fs::File> {
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
}

/// Writes a path the user named (`--out`): see the module's documentation.
pub fn write_user_path(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    match target(path)? {
        Target::Through(device) => {
            let mut f = std::fs::OpenOptions::new().write(true).open(&device)?;
            f.write_all(bytes)?;
            f.flush()
        }
        Target::Atomic(path) => replace_via_temporary(&path, bytes),
    }
}

/// Moves a finished temporary file `tmp` (written beside `path`, e.g. by a
/// library that only writes to paths) to the path the user named, with the
/// rules of [`write_user_path`].
pub fn commit_user_path(tmp: &Path, path: &Path) -> std::io::Result<()> {
    match target(path)? {
        Target::Atomic(dest) if parent_of(&dest) == parent_of(tmp) => std::fs::rename(tmp, &dest),
        // Elsewhere (a symlink into another directory) or a device: copy the
        // bytes with the same rules, then drop the temporary.
        _ => {
            let bytes = std::fs::read(tmp)?;
            write_user_path(path, &bytes)?;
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
    remove_temporaries_where(dir, |_| Ok(true))
}

/// How old a temporary in a directory without a lock (an experiment's own
/// files, `tables/`, `figures/`) must be to count as a dead writer's: its
/// writes take seconds, and a writer on another machine of a shared file
/// system may be alive whatever this machine's process table says.
pub const STALE_TEMPORARY_AGE: std::time::Duration = std::time::Duration::from_secs(600);

/// Removes the temporaries directly in `dir` (files only) last modified at
/// least [`STALE_TEMPORARY_AGE`] ago: those of a writer killed, or stopped
/// by a full disk, on an earlier run. Returns what was removed.
pub fn remove_old_temporaries(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let now = std::time::SystemTime::now();
    remove_temporaries_where(dir, |entry| {
        let meta = entry.metadata()?;
        let age = meta
            .modified()
            .ok()
            .and_then(|m| now.duration_since(m).ok())
            .unwrap_or_default();
        Ok(meta.is_file() && age >= STALE_TEMPORARY_AGE)
    })
}

/// Removes each temporary directly in `dir` (by [`is_temporary_name`])
/// that `remove` accepts, files and directories; sorted, what was removed.
fn remove_temporaries_where(
    dir: &Path,
    remove: impl Fn(&std::fs::DirEntry) -> std::io::Result<bool>,
) -> std::io::Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(removed),
        Err(e) => return Err(e),
    };
    for entry in entries {
        let entry = entry?;
        if !is_temporary_name(&entry.file_name().to_string_lossy()) || !remove(&entry)? {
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

/// A YAML file refused before it is parsed: unreadable, too large, too
/// deeply nested.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what} {}: {detail}", path.display())]
pub struct YamlFileError {
    pub what: String,
    pub path: std::path::PathBuf,
    pub detail: String,
}

/// YAML text nested deeper than `MAX_YAML_DEPTH` (where, how deep).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct YamlDepthError(pub String);

/// Reads a YAML file for `what` ("experiment file", ...), refusing one too
/// large or too deeply nested before the parser sees it (the parser's time
/// grows with the square of the nesting).
pub fn read_yaml(path: &Path, what: &str) -> Result<String, YamlFileError> {
    let err = |detail: String| YamlFileError {
        what: what.to_string(),
        path: path.to_path_buf(),
        detail,
    };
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
    check_yaml_depth(&text).map_err(|e| err(e.0))?;
    Ok(text)
}

/// Nesting of flow brackets outside quoted scalars, comments and block
/// scalars, and the number of distinct indentation levels open at once, as
/// YAML reads them: `#` starts a comment only at a line's start or after
/// white space; a quote starts a quoted scalar only where a scalar can
/// start (after white space, `[`, `{`, `,`, `:`, `-`, `?` or at a line's
/// start), and quoted scalars may span lines (`\"` escapes in double
/// quotes, `''` in single); a `|` or `>` value opens a block scalar whose
/// lines are text. Where this reading is unsure it counts a bracket rather
/// than skipping it, so a file it passes is never deeper than it says.
pub fn check_yaml_depth(text: &str) -> Result<(), YamlDepthError> {
    let mut scan = DepthScan::default();
    for (n, line) in text.lines().enumerate() {
        scan.line(n + 1, line)?;
    }
    Ok(())
}

/// What `check_yaml_depth` carries from one line to the next.
#[derive(Default)]
struct DepthScan {
    /// Open flow brackets.
    flow: usize,
    /// The indentation levels open.
    indents: Vec<usize>,
    /// The quote of the quoted scalar open, if one is.
    quote: Option<char>,
    /// A block scalar: the indentation of the line that opened it, and that
    /// of its content once its first non-empty line is seen.
    block: Option<(usize, Option<usize>)>,
}

impl DepthScan {
    /// Reads line `n` (from 1).
    fn line(&mut self, n: usize, line: &str) -> Result<(), YamlDepthError> {
        let indent = line.len() - line.trim_start_matches(' ').len();
        if self.inside_block(line, indent) {
            return Ok(());
        }
        self.indentation(n, line, indent)?;
        let chars: Vec<char> = line.chars().collect();
        let last_token_start = self.characters(n, &chars)?;
        // A block scalar opens when a whole value (or line) is `|` or `>`
        // with its indicators, outside flow collections and quotes.
        if self.flow == 0 && self.quote.is_none() {
            let value: String = chars[last_token_start.unwrap_or(0)..].iter().collect();
            let value = value.split(" #").next().unwrap_or("").trim();
            if value.starts_with(['|', '>'])
                && value[1..]
                    .chars()
                    .all(|c| c.is_ascii_digit() || c == '+' || c == '-')
            {
                self.block = Some((indent, None));
            }
        }
        Ok(())
    }

    /// Whether the line is text of the open block scalar (closing it when
    /// it is not).
    fn inside_block(&mut self, line: &str, indent: usize) -> bool {
        let Some((opener, content)) = self.block else {
            return false;
        };
        if line.trim().is_empty() {
            return true;
        }
        match content {
            None if indent > opener => {
                self.block = Some((opener, Some(indent)));
                true
            }
            Some(c) if indent >= c => true,
            _ => {
                self.block = None;
                false
            }
        }
    }

    /// The indentation levels open at this line, and the block sequences
    /// its dashes open (`- - - x` nests them on one line).
    fn indentation(&mut self, n: usize, line: &str, indent: usize) -> Result<(), YamlDepthError> {
        let too_deep = || {
            YamlDepthError(format!(
                "line {n}: nested more than {MAX_YAML_DEPTH} levels deep"
            ))
        };
        let body = line.trim_start_matches([' ', '-']);
        if self.flow == 0 && self.quote.is_none() && !body.is_empty() && !body.starts_with('#') {
            while self.indents.last().is_some_and(|&i| i > indent) {
                self.indents.pop();
            }
            if self.indents.last() != Some(&indent) {
                self.indents.push(indent);
            }
            if self.indents.len() > MAX_YAML_DEPTH {
                return Err(too_deep());
            }
        }
        let dashes = line
            .trim_start()
            .as_bytes()
            .chunks(2)
            .take_while(|c| c.len() == 2 && c[0] == b'-' && c[1] == b' ')
            .count();
        if self.indents.len() + dashes > MAX_YAML_DEPTH {
            return Err(too_deep());
        }
        Ok(())
    }

    /// Quotes, comments and flow brackets along the line; returns where the
    /// value after its last `: ` or `- ` starts.
    fn characters(&mut self, n: usize, chars: &[char]) -> Result<Option<usize>, YamlDepthError> {
        let mut prev = ' '; // the character before, outside quotes
        let mut i = 0;
        let mut last_token_start = None;
        while i < chars.len() {
            let c = chars[i];
            match self.quote {
                Some('"') => {
                    if c == '\\' {
                        i += 1;
                    } else if c == '"' {
                        self.quote = None;
                        prev = c;
                    }
                }
                Some(_) => {
                    if c == '\'' {
                        if chars.get(i + 1) == Some(&'\'') {
                            i += 1;
                        } else {
                            self.quote = None;
                            prev = c;
                        }
                    }
                }
                None => {
                    let at_scalar_start = prev.is_whitespace() || "[{,:-?".contains(prev);
                    match c {
                        '#' if prev.is_whitespace() => break,
                        '"' | '\'' if at_scalar_start => self.quote = Some(c),
                        '[' | '{' => {
                            self.flow += 1;
                            if self.flow > MAX_YAML_DEPTH {
                                return Err(YamlDepthError(format!(
                                    "line {n}: brackets nested more than {MAX_YAML_DEPTH} deep"
                                )));
                            }
                        }
                        ']' | '}' => self.flow = self.flow.saturating_sub(1),
                        _ => {}
                    }
                    if (c == ':' || c == '-') && chars.get(i + 1).is_none_or(|x| x.is_whitespace())
                    {
                        last_token_start = Some(i + 1);
                    }
                    if self.quote.is_none() {
                        prev = c;
                    }
                }
            }
            i += 1;
        }
        Ok(last_token_start)
    }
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

/// For `#[serde(skip_serializing_if = "crate::io::is_default")]`: a
/// record's field left out while it holds its default, so that records
/// written before the field existed and those written since without it are
/// the same bytes.
pub fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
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
    fn a_file_gaitlab_names_replaces_a_symlink_of_that_name_instead_of_following_it() {
        let dir = scratch("owned");
        let outside = dir.join("outside.txt");
        std::fs::write(&outside, "precious").unwrap();
        std::fs::create_dir_all(dir.join("tables")).unwrap();
        let link = dir.join("tables/table1.md");
        std::os::unix::fs::symlink(&outside, &link).unwrap();
        write_atomic(&link, b"| table |").unwrap();
        assert_eq!(std::fs::read_to_string(&outside).unwrap(), "precious");
        let meta = std::fs::symlink_metadata(&link).unwrap();
        assert!(meta.file_type().is_file(), "the link became a file");
        assert_eq!(std::fs::read_to_string(&link).unwrap(), "| table |");
        // The same through a library's temporary, and a link to a device.
        std::os::unix::fs::symlink("/dev/null", dir.join("tables/fig.png")).unwrap();
        let tmp = dir.join("tables/.fig.tmp1_0.png");
        std::fs::write(&tmp, "png").unwrap();
        commit_temporary(&tmp, &dir.join("tables/fig.png")).unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join("tables/fig.png")).unwrap(),
            "png"
        );
        assert!(write_atomic(&dir.join("tables"), b"x")
            .unwrap_err()
            .to_string()
            .contains("is a directory"));
        // A linked directory is not written into.
        std::fs::create_dir_all(dir.join("elsewhere")).unwrap();
        std::os::unix::fs::symlink(dir.join("elsewhere"), dir.join("figures")).unwrap();
        let err = write_atomic(&dir.join("figures/a.svg"), b"x").unwrap_err();
        assert!(err.to_string().contains("is a symbolic link"), "{err}");
        assert!(!dir.join("elsewhere/a.svg").exists());
    }

    #[test]
    fn a_symlink_the_user_names_is_kept_and_its_target_written() {
        let dir = scratch("symlink");
        let real = dir.join("real.csv");
        std::fs::write(&real, "old").unwrap();
        let link = dir.join("link.csv");
        std::os::unix::fs::symlink("real.csv", &link).unwrap();
        write_user_path(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        // A dangling link: the file it names is created.
        let dangling = dir.join("dangling.csv");
        std::os::unix::fs::symlink("later.csv", &dangling).unwrap();
        write_user_path(&dangling, b"x").unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("later.csv")).unwrap(), "x");
        assert!(std::fs::symlink_metadata(&dangling)
            .unwrap()
            .file_type()
            .is_symlink());
    }

    #[test]
    fn a_device_the_user_names_is_written_through_and_a_directory_refused() {
        write_user_path(Path::new("/dev/null"), b"bytes").unwrap();
        use std::os::unix::fs::FileTypeExt;
        let kind = std::fs::metadata("/dev/null").unwrap().file_type();
        assert!(kind.is_char_device(), "/dev/null is still a device");
        let dir = scratch("dir");
        let err = write_user_path(&dir, b"x").unwrap_err().to_string();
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
        let err = read_yaml(&deep, "experiment file").unwrap_err().to_string();
        assert!(err.contains("deep.yaml") && err.contains("nested"), "{err}");
        let indented = dir.join("indented.yaml");
        let text: String = (0..100)
            .map(|i| format!("{}k{i}:\n", " ".repeat(i)))
            .collect();
        std::fs::write(&indented, text).unwrap();
        let err = read_yaml(&indented, "experiment file")
            .unwrap_err()
            .to_string();
        assert!(err.contains("levels deep"), "{err}");
        let big = dir.join("big.yaml");
        std::fs::write(&big, "# padding\n".repeat(200_000)).unwrap();
        let err = read_yaml(&big, "experiment file").unwrap_err().to_string();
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
