//! One protocol per comparison: two runs are compared only when their
//! held-out starts and success rule (`evaluation`) are the same.

use std::path::Path;

use crate::experiment::error::{ExperimentError, Result};
use crate::experiment::evaluation::EvaluationConfig;
use crate::experiment::job_dir::EXPERIMENT_FILE;

/// An error naming both files and the first field that differs, unless
/// the two runs' held-out protocols are the same.
pub(super) fn same_protocol(a: &Path, b: &Path) -> Result<()> {
    let (pa, pb) = (a.join(EXPERIMENT_FILE), b.join(EXPERIMENT_FILE));
    let (ea, eb) = (evaluation_of(&pa)?, evaluation_of(&pb)?);
    if let Some(field) = first_difference(&ea, &eb) {
        return Err(ExperimentError::Invalid(format!(
            "{} and {}: evaluation.{field} differs, so the two runs were not evaluated on one \
             protocol and cannot be compared",
            pa.display(),
            pb.display()
        )));
    }
    Ok(())
}

/// A run's `evaluation` section (the default where the file has none).
fn evaluation_of(path: &Path) -> Result<EvaluationConfig> {
    let text = crate::io::read_yaml(path, "experiment file")?;
    let value: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text)
        .map_err(|e| ExperimentError::file("experiment file", path, e))?;
    match value.get("evaluation") {
        None => Ok(EvaluationConfig::default()),
        Some(v) => serde_yaml_ng::from_value(v.clone()).map_err(|e| {
            ExperimentError::file("experiment file", path, format!("evaluation: {e}"))
        }),
    }
}

/// The first field (dotted) where two protocols differ.
fn first_difference(a: &EvaluationConfig, b: &EvaluationConfig) -> Option<String> {
    let (va, vb) = (
        serde_yaml_ng::to_value(a).ok()?,
        serde_yaml_ng::to_value(b).ok()?,
    );
    fn walk(a: &serde_yaml_ng::Value, b: &serde_yaml_ng::Value, at: &str) -> Option<String> {
        match (a.as_mapping(), b.as_mapping()) {
            (Some(ma), Some(mb)) => ma.iter().find_map(|(k, x)| {
                let key = format!("{at}{}", k.as_str().unwrap_or("?"));
                match mb.get(k) {
                    Some(y) => walk(x, y, &format!("{key}.")),
                    None => Some(key),
                }
            }),
            _ => (a != b).then(|| at.trim_end_matches('.').to_string()),
        }
    }
    walk(&va, &vb, "")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_runs_on_different_held_out_starts_are_refused_naming_the_field() {
        let dir = std::env::temp_dir().join(format!("gaitlab-verdicts-{}", std::process::id()));
        let (a, b) = (dir.join("a"), dir.join("b"));
        for (d, seed) in [(&a, 0), (&b, 7)] {
            std::fs::create_dir_all(d).unwrap();
            std::fs::write(
                d.join(EXPERIMENT_FILE),
                format!("name: x\nevaluation:\n  episodes: 20\n  seed: {seed}\n"),
            )
            .unwrap();
        }
        assert!(same_protocol(&a, &a).is_ok());
        let err = same_protocol(&a, &b).unwrap_err().to_string();
        assert!(err.contains("evaluation.seed differs"), "{err}");
        assert!(
            err.contains(&a.join(EXPERIMENT_FILE).display().to_string()),
            "{err}"
        );
        std::fs::write(
            b.join(EXPERIMENT_FILE),
            "name: x\nevaluation:\n  start:\n    yaw: 0.3\n",
        )
        .unwrap();
        let err = same_protocol(&a, &b).unwrap_err().to_string();
        assert!(err.contains("evaluation.start.yaw differs"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
