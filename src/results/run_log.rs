//! A long command's log: each line on stderr (above the progress bar when
//! one is drawn) and, time-stamped, appended to a file beside its outputs,
//! so that a run off a terminal (`nohup`, a Slurm task) shows the same
//! progress as one on it.

use crate::experiment::error::{ExperimentError, Result};
use std::path::{Path, PathBuf};

pub struct RunLog(PathBuf);

impl RunLog {
    /// The log appending to `path`; nothing is written until a line is.
    pub fn new(path: &Path) -> Self {
        Self(path.to_path_buf())
    }

    pub fn path(&self) -> &Path {
        &self.0
    }

    /// Writes `line` on stderr, through `bar` when there is one (indicatif
    /// hides a bar off a terminal and would drop its `println`), and with
    /// the UTC time in front in the file.
    pub fn line(&self, line: &str, bar: Option<&indicatif::ProgressBar>) -> Result<()> {
        use std::io::Write;
        match bar {
            Some(bar) => bar.suspend(|| eprintln!("{line}")),
            None => eprintln!("{line}"),
        }
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.0)
            .and_then(|mut f| writeln!(f, "{} {line}", utc_stamp()))
            .map_err(|e| ExperimentError::at(&self.0, e))
    }
}

/// Now as `YYYY-MM-DD HH:MM:SS` UTC.
pub fn utc_stamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    civil_time(secs)
}

/// Seconds since 1970 as `YYYY-MM-DD HH:MM:SS` (the civil date from days
/// since 1970, Howard Hinnant's algorithm).
fn civil_time(secs: i64) -> String {
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_time_matches_dates_computed_elsewhere() {
        // `date -u -d @SECS '+%F %T'` for each.
        assert_eq!(civil_time(0), "1970-01-01 00:00:00");
        assert_eq!(civil_time(951_782_400), "2000-02-29 00:00:00");
        assert_eq!(civil_time(1_798_165_845), "2026-12-25 02:30:45");
        assert_eq!(civil_time(-1), "1969-12-31 23:59:59");
    }

    #[test]
    fn each_line_is_appended_with_its_time() {
        let dir = std::env::temp_dir().join(format!("gaitlab-runlog-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let log = RunLog::new(&dir.join("run.log"));
        log.line("first", None).unwrap();
        log.line("second", None).unwrap();
        let text = std::fs::read_to_string(log.path()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2);
        assert!(lines[0].ends_with(" first") && lines[1].ends_with(" second"));
        assert_eq!(lines[0].len(), "YYYY-MM-DD HH:MM:SS first".len());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
