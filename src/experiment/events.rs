//! A job's live metrics in TensorBoard's event format, appended as they
//! happen (`tensorboard --logdir results/NAME` shows every job's curves).
//!
//! The format is TensorBoard's own: a file of TFRecords (each a length,
//! its masked CRC-32C, the bytes, their masked CRC-32C), each record an
//! `Event` protocol buffer: `wall_time` (field 1, double), `step` (2,
//! int64), and either `file_version` (3, "brain.Event:2", the first
//! record) or a `Summary` (5) of `Value`s, each a `tag` (1) and a
//! `simple_value` (2, float). Only that subset is written; `decode` reads
//! it back (the tests compare it with TensorBoard's own reader).
//!
//! The file stays consistent with exact resume: each checkpoint records
//! the file's length, and a resumed job first cuts the file back to it, so
//! what a killed run appended after its last checkpoint is written again,
//! with the same values, by the resumed one.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::error::{ExperimentError, Result};

/// The event file of a job (TensorBoard finds files whose name holds
/// "tfevents").
pub const EVENTS: &str = "events.out.tfevents.gaitlab";

/// CRC-32C (Castagnoli), as TFRecord uses it.
fn crc32c(bytes: &[u8]) -> u32 {
    static TABLE: std::sync::LazyLock<[u32; 256]> = std::sync::LazyLock::new(|| {
        let mut t = [0u32; 256];
        for (i, e) in t.iter_mut().enumerate() {
            let mut c = i as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0x82F6_3B78 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
            *e = c;
        }
        t
    });
    let mut c = !0u32;
    for &b in bytes {
        c = TABLE[((c ^ b as u32) & 0xff) as usize] ^ (c >> 8);
    }
    !c
}

/// TFRecord's masked CRC.
fn masked_crc(bytes: &[u8]) -> u32 {
    let c = crc32c(bytes);
    (c.rotate_right(15)).wrapping_add(0xa282_ead8)
}

fn varint(mut v: u64, out: &mut Vec<u8>) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn length_delimited(field: u32, bytes: &[u8], out: &mut Vec<u8>) {
    varint(((field << 3) | 2) as u64, out);
    varint(bytes.len() as u64, out);
    out.extend_from_slice(bytes);
}

/// One `Event`: its wall time, step, and the scalars (tag, value).
fn event(wall_time: f64, step: i64, scalars: &[(&str, f64)], version: Option<&str>) -> Vec<u8> {
    let mut e = Vec::new();
    e.push(0x09); // field 1, 64-bit
    e.extend_from_slice(&wall_time.to_le_bytes());
    e.push(0x10); // field 2, varint
    varint(step as u64, &mut e);
    if let Some(v) = version {
        length_delimited(3, v.as_bytes(), &mut e);
    }
    if !scalars.is_empty() {
        let mut summary = Vec::new();
        for (tag, value) in scalars {
            let mut v = Vec::new();
            length_delimited(1, tag.as_bytes(), &mut v);
            v.push(0x15); // field 2, 32-bit
            v.extend_from_slice(&(*value as f32).to_le_bytes());
            length_delimited(1, &v, &mut summary);
        }
        length_delimited(5, &summary, &mut e);
    }
    e
}

fn record(data: &[u8]) -> Vec<u8> {
    let len = (data.len() as u64).to_le_bytes();
    let mut r = Vec::with_capacity(data.len() + 16);
    r.extend_from_slice(&len);
    r.extend_from_slice(&masked_crc(&len).to_le_bytes());
    r.extend_from_slice(data);
    r.extend_from_slice(&masked_crc(data).to_le_bytes());
    r
}

/// The event file of one job, open for appending.
pub struct EventWriter {
    path: PathBuf,
    file: std::fs::File,
    len: u64,
}

impl EventWriter {
    /// Opens `dir`'s event file cut back to `keep` bytes (what the last
    /// checkpoint saw; 0 for a fresh job), starting it with the version
    /// record when it is empty.
    pub fn open(dir: &Path, keep: u64) -> Result<Self> {
        let path = dir.join(EVENTS);
        let err = |e: std::io::Error| ExperimentError::at(&path, e);
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(&path)
            .map_err(err)?;
        let on_disk = file.metadata().map_err(err)?.len();
        // A file shorter than the checkpoint says (deleted or cut by hand)
        // starts again from nothing rather than from a hole.
        let keep = if on_disk >= keep { keep } else { 0 };
        file.set_len(keep).map_err(err)?;
        let mut w = Self {
            path,
            file,
            len: keep,
        };
        use std::io::Seek as _;
        w.file
            .seek(std::io::SeekFrom::Start(keep))
            .map_err(|e| ExperimentError::at(&w.path, e))?;
        if keep == 0 {
            let first = event(now(), 0, &[], Some("brain.Event:2"));
            w.append(&record(&first))?;
        }
        Ok(w)
    }

    /// Appends the scalars of learner step `step` (and flushes them).
    pub fn scalars(&mut self, step: u64, scalars: &[(&str, f64)]) -> Result<()> {
        let data = event(now(), step as i64, scalars, None);
        self.append(&record(&data))
    }

    fn append(&mut self, bytes: &[u8]) -> Result<()> {
        self.file
            .write_all(bytes)
            .and_then(|_| self.file.flush())
            .map_err(|e| ExperimentError::at(&self.path, e))?;
        self.len += bytes.len() as u64;
        Ok(())
    }

    /// The bytes written so far (what a checkpoint records).
    pub fn len(&self) -> u64 {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

fn now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// One decoded event: step and scalars (the wall time left out).
#[derive(Debug, Clone, PartialEq)]
pub struct Scalars {
    pub step: i64,
    pub values: Vec<(String, f32)>,
}

/// An event file that does not decode (where, why).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct DecodeError(pub String);

impl DecodeError {
    /// Whether the message mentions `text`.
    pub fn contains(&self, text: &str) -> bool {
        self.0.contains(text)
    }
}

/// Reads back what [`EventWriter`] writes, checking every CRC; the
/// version record is skipped.
pub fn decode(bytes: &[u8]) -> std::result::Result<Vec<Scalars>, DecodeError> {
    let mut out = Vec::new();
    let mut at = 0usize;
    let take = |at: &mut usize, n: usize| -> std::result::Result<&[u8], DecodeError> {
        let s = bytes
            .get(*at..*at + n)
            .ok_or_else(|| DecodeError(format!("truncated record at byte {at}")))?;
        *at += n;
        Ok(s)
    };
    while at < bytes.len() {
        let len_bytes = take(&mut at, 8)?;
        let crc = u32::from_le_bytes(take(&mut at, 4)?.try_into().unwrap_or_default());
        if crc != masked_crc(len_bytes) {
            return Err(DecodeError(format!("bad length CRC before byte {at}")));
        }
        let len = u64::from_le_bytes(len_bytes.try_into().unwrap_or_default()) as usize;
        let data = take(&mut at, len)?;
        let crc = u32::from_le_bytes(take(&mut at, 4)?.try_into().unwrap_or_default());
        if crc != masked_crc(data) {
            return Err(DecodeError(format!("bad data CRC before byte {at}")));
        }
        if let Some(s) = decode_event(data)? {
            out.push(s);
        }
    }
    Ok(out)
}

fn read_varint(b: &[u8], at: &mut usize) -> std::result::Result<u64, DecodeError> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let byte = *b
            .get(*at)
            .ok_or_else(|| DecodeError("truncated varint".into()))?;
        *at += 1;
        v |= ((byte & 0x7f) as u64) << shift;
        if byte < 0x80 {
            return Ok(v);
        }
    }
    Err(DecodeError("varint too long".into()))
}

/// (field, wire type, payload) of each field of a message.
fn fields(b: &[u8]) -> std::result::Result<Vec<(u64, &[u8])>, DecodeError> {
    let mut out = Vec::new();
    let mut at = 0;
    while at < b.len() {
        let key = read_varint(b, &mut at)?;
        let (field, wire) = (key >> 3, key & 7);
        let payload = match wire {
            0 => {
                let start = at;
                read_varint(b, &mut at)?;
                &b[start..at]
            }
            1 => {
                at += 8;
                b.get(at - 8..at)
                    .ok_or_else(|| DecodeError("truncated double".into()))?
            }
            2 => {
                let n = read_varint(b, &mut at)? as usize;
                at += n;
                b.get(at - n..at)
                    .ok_or_else(|| DecodeError("truncated bytes".into()))?
            }
            5 => {
                at += 4;
                b.get(at - 4..at)
                    .ok_or_else(|| DecodeError("truncated float".into()))?
            }
            w => return Err(DecodeError(format!("wire type {w} not written by gaitlab"))),
        };
        out.push((field, payload));
    }
    Ok(out)
}

fn decode_event(b: &[u8]) -> std::result::Result<Option<Scalars>, DecodeError> {
    let mut step = 0i64;
    let mut values = Vec::new();
    let mut summary = false;
    for (field, payload) in fields(b)? {
        match field {
            2 => step = read_varint(payload, &mut 0)? as i64,
            5 => {
                summary = true;
                for (f, value) in fields(payload)? {
                    if f != 1 {
                        continue;
                    }
                    let (mut tag, mut v) = (String::new(), f32::NAN);
                    for (g, p) in fields(value)? {
                        match g {
                            1 => tag = String::from_utf8_lossy(p).into_owned(),
                            2 => {
                                v = f32::from_le_bytes(
                                    p.try_into().map_err(|_| DecodeError("bad float".into()))?,
                                )
                            }
                            _ => {}
                        }
                    }
                    values.push((tag, v));
                }
            }
            _ => {}
        }
    }
    Ok(summary.then_some(Scalars { step, values }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32c_matches_the_standard_check_value() {
        // The CRC-32C of "123456789" is 0xE3069283 (RFC 3720, B.4).
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
    }

    #[test]
    fn what_is_written_decodes_and_a_reopened_file_is_cut_back() {
        let dir = std::env::temp_dir().join(format!("gaitlab-events-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut w = EventWriter::open(&dir, 0).unwrap();
        w.scalars(10, &[("a", 1.5), ("b", -2.0)]).unwrap();
        let kept = w.len();
        w.scalars(20, &[("a", 3.0)]).unwrap();
        drop(w);
        let read = |dir: &Path| decode(&std::fs::read(dir.join(EVENTS)).unwrap()).unwrap();
        assert_eq!(read(&dir).len(), 2);
        assert_eq!(
            read(&dir)[0].values,
            vec![("a".into(), 1.5), ("b".into(), -2.0)]
        );
        // As a resume from a checkpoint taken after step 10.
        let mut w = EventWriter::open(&dir, kept).unwrap();
        w.scalars(20, &[("a", 4.0)]).unwrap();
        let events = read(&dir);
        assert_eq!(events.len(), 2);
        assert_eq!(
            events[1],
            Scalars {
                step: 20,
                values: vec![("a".into(), 4.0)]
            }
        );
        let mut bytes = std::fs::read(dir.join(EVENTS)).unwrap();
        let last = bytes.len() - 1;
        bytes[last] ^= 1;
        assert!(decode(&bytes).unwrap_err().contains("CRC"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
