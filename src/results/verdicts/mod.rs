//! `gaitlab compare FILE`: arms of different experiments tested against
//! each other (issue 26: a claim's verdict often sets one experiment's arm
//! against another's), each pair on one protocol: both runs' held-out
//! starts and success rule must be the same, and both sides are read at the
//! same point (the final evaluation, or the first evaluation at or after a
//! learner-step count). The tables go to `OUT.md` and `OUT.csv`; running it
//! twice gives identical files.

mod protocol;
mod refit_pairs;
mod row;
mod scores;
mod sections;

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::table::Table;
use crate::experiment::error::{ExperimentError, Result};
use protocol::same_protocol;
use row::columns;
pub use row::row;
pub use scores::SeedScore;

/// A comparisons file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComparisonsFile {
    /// The tables' path without extension: `OUT.md` and `OUT.csv`.
    pub out: PathBuf,
    pub comparisons: Vec<Comparison>,
    /// ES arms whose PPO stretches after each ES phase are set against a
    /// fixed-FTG arm's over the same steps (`es_phases`), across runs.
    #[serde(default)]
    pub phases: Vec<PhasesComparison>,
    /// Runs whose ES moves the generator against their placebo, both
    /// refitting the critic after each phase: the staleness after a move
    /// against after none (`refit_pairs`), paired by seed.
    #[serde(default)]
    pub refits: Vec<RefitsComparison>,
    /// Figures of held-out success over training, a line per arm of a run.
    #[serde(default)]
    pub curves: Vec<Curves>,
}

/// A refitting arm whose ES moves the generator against the same arm with
/// the ES's placebo (`es_schedule.apply: false`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefitsComparison {
    pub question: String,
    pub moved: Side,
    pub unmoved: Side,
}

/// One figure: held-out success against learner steps, a line per side.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curves {
    /// The figure's file name (no directory, no extension), under the
    /// directory of `out`, in `figures/`.
    pub name: String,
    pub title: String,
    pub lines: Vec<CurveLine>,
}

/// One line of a `Curves` figure: an arm of a run, and its legend label.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveLine {
    pub label: String,
    pub run: PathBuf,
    pub arm: String,
}

/// An ES arm's stretches after its ES phases against a fixed-FTG arm's
/// over the same learner steps, paired by seed.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhasesComparison {
    pub question: String,
    pub es: Side,
    pub fixed: Side,
}

/// One arm against another.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    /// What it asks (the table's first column).
    pub question: String,
    pub a: Side,
    pub b: Side,
    /// Read both sides at the first held-out evaluation at or after this
    /// many learner steps (eval.csv); absent: at the final one (final.json).
    #[serde(default)]
    pub at_steps: Option<u64>,
}

/// An arm of a run directory (an experiment's results or its archive).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Side {
    pub run: PathBuf,
    pub arm: String,
}

/// Reads a comparisons file; errors name the file and the field.
pub fn read(path: &Path) -> Result<ComparisonsFile> {
    let text = crate::io::read_yaml(path, "comparisons file")?;
    let file: ComparisonsFile = serde_yaml_ng::from_str(&text)
        .map_err(|e| ExperimentError::file("comparisons file", path, e))?;
    for c in &file.curves {
        let simple = !c.name.is_empty()
            && c.name
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-');
        if !simple {
            return Err(ExperimentError::file(
                "comparisons file",
                path,
                format!(
                    "curves: name '{}': a file name of letters, digits, '_' and '-' only",
                    c.name
                ),
            ));
        }
        if c.lines.is_empty() {
            return Err(ExperimentError::file(
                "comparisons file",
                path,
                format!("curves: '{}' has no lines", c.name),
            ));
        }
    }
    if file.comparisons.is_empty() {
        return Err(ExperimentError::file(
            "comparisons file",
            path,
            "comparisons: empty; nothing to compare",
        ));
    }
    Ok(file)
}

/// Writes the tables of every comparison in `file`; returns the files.
pub fn write(file: &ComparisonsFile) -> Result<Vec<PathBuf>> {
    let mut table = Table::new(columns());
    for c in &file.comparisons {
        same_protocol(&c.a.run, &c.b.run)?;
        let a = scores::scores(&c.a, c.at_steps)?;
        let b = scores::scores(&c.b, c.at_steps)?;
        table.push(row(c, &a, &b));
    }
    let mut md = format!("{}{}", preamble(), table.markdown());
    let mut outputs = vec![(file.out.with_extension("csv"), table.csv())];
    // A section's CSV beside OUT.csv: OUT_SECTION.csv.
    let sibling = |section: &str| {
        let stem = file.out.file_name().unwrap_or_default().to_string_lossy();
        file.out.with_file_name(format!("{stem}_{section}.csv"))
    };
    if !file.phases.is_empty() {
        let (phases_md, phases_csv) = sections::phases(&file.phases)?;
        md.push_str(&phases_md);
        outputs.push((sibling("phases"), phases_csv));
    }
    if !file.refits.is_empty() {
        let (refits_md, refits_csv) = refit_pairs::section(&file.refits)?;
        md.push_str(&refits_md);
        outputs.push((sibling("refits"), refits_csv));
    }
    let mut written = Vec::new();
    if !file.curves.is_empty() {
        md.push_str(&sections::curves(&file.curves, &file.out, &mut written)?);
    }
    outputs.insert(0, (file.out.with_extension("md"), md));
    for (path, text) in outputs {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            crate::io::create_dir(dir).map_err(|e| ExperimentError::at(dir, e))?;
        }
        crate::io::write_atomic(&path, text.as_bytes())
            .map_err(|e| ExperimentError::at(&path, e))?;
        written.push(path);
    }
    Ok(written)
}

fn preamble() -> String {
    "# Arms of different experiments, each pair on one protocol\n\n\
     Written by `gaitlab compare` from the committed run directories named in each row. Both \
     runs of a row evaluate the same held-out starts under the same success rule (their \
     `evaluation` sections are equal, or the row is refused), and both sides are read at the \
     same point: the final held-out evaluation (final.json), or the first evaluation at or after \
     the learner steps in the \"at\" column (eval.csv; the steps each side read are shown). A \
     seed walks (trots) when at least half of its held-out starts are successes (trot \
     successes). Intervals: Wilson's 95 % for the share of seeds, and Newcombe's (1998, method 10, from the two Wilson intervals) for the difference of the shares, A - B. Tests, all two-sided: Fisher's \
     exact test on seeds walking and on seeds trotting; the permutation test on the difference \
     of mean success probability over seeds and of mean held-out return, exact (every split \
     enumerated) up to 10^6 splits, else marked (MC); when both sides ran the same seeds, the \
     exact sign-flip test on the per-seed differences of success probability (paired: the same \
     seed's first 100 k steps are often identical across arms). P(A > B): the probability of \
     improvement on the per-seed success probability. An arm of one seed is an observation: no \
     interval, no test.\n\n"
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_comparisons_file_with_a_misspelt_field_is_refused_naming_file_and_field() {
        let dir =
            std::env::temp_dir().join(format!("gaitlab-verdicts-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("verdicts.yaml");
        std::fs::write(
            &path,
            "out: x\ncomparisons:\n  - question: q\n    a: {run: r, arm: eeppo}\n    \
             b: {run: r, arm: ppo}\n    at_step: 950000\n",
        )
        .unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains(&path.display().to_string()), "{err}");
        assert!(err.contains("at_step"), "{err}");
        std::fs::write(&path, "out: x\ncomparisons: []\n").unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("comparisons: empty"), "{err}");
        std::fs::write(
            &path,
            "out: x\ncomparisons:\n  - {question: q, a: {run: r, arm: a}, b: {run: r, arm: b}}\n\
             curves:\n  - {name: ../up, title: t, lines: [{label: l, run: r, arm: a}]}\n",
        )
        .unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("curves: name '../up'"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
