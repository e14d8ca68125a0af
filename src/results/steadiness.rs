//! `tables/steadiness.{md,csv}` and `steadiness_trot.{md,csv}`: Table 1's
//! roll and pitch on the held-out starts, over the seeds that walk (or
//! trot) and only their episodes that do, with tests between arms.

use std::collections::BTreeMap;

use super::cells::{f, interval, paper, six, EXACT_SPLITS, PERMUTATION_DRAWS, SMALL_N};
use super::job_results::{has_held_out, success, trots, EpisodeRow, JobResults};
use super::stats;
use super::table::{Cell, Column, Table};

/// Which outcome a table counts: success (a walk at the speed), or trot
/// success (such a walk with a trot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    Walk,
    Trot,
}

impl Outcome {
    fn seed(self, j: &JobResults) -> bool {
        match self {
            Outcome::Walk => success(j),
            Outcome::Trot => trots(j),
        }
    }

    fn episode(self, e: &EpisodeRow) -> bool {
        match self {
            Outcome::Walk => e.success,
            Outcome::Trot => e.trot_success == Some(true),
        }
    }

    fn preamble(self) -> &'static str {
        match self {
            Outcome::Walk => {
                "# The trot's steadiness: roll and pitch on the held-out starts (rad)\n\n\
         Table 1 of the paper, on every walking seed instead of one nominal episode. For each seed \
         that succeeds (at least half of its held-out starts succeed, as heldout.md), the median \
         over its succeeded held-out episodes of each episode's roll and pitch standard deviation "
            }
            Outcome::Trot => {
                "# The trot's steadiness, trots only: roll and pitch on the held-out starts (rad)\n\n\
         Table 1 of the paper, on every trotting seed: as steadiness.md, but a seed counts when at \
         least half of its held-out starts are trot successes (a success with a trot, as \
         heldout.md), and of it only the trot successes. For each such seed, the median \
         over those episodes of each episode's roll and pitch standard deviation "
            }
        }
    }
}

const METHOD: &str =
    "and largest excursion either way (max |angle|); then the mean over those seeds with a 95 % \
     percentile-bootstrap interval (10 000 resamples); over 2 to 4 seeds it is marked (n < 5): \
     so few seeds have few distinct resamples, so read it as their range, not as 95 %. \
     Between arms: two-sided exact \
     permutation test on the difference of the per-seed means, for arms with at least two \
     such seeds each. The paper's values: Table 1 for EEPPO (its std and the larger of \
     its max and -min), sec. 2.3 for SAC (std and max).\n\n";

type Stat = fn(&EpisodeRow) -> f64;
const STATS: [(&str, &str, Stat); 4] = [
    ("roll std", "roll_std", |e| e.roll_std),
    ("roll max", "roll_max", |e| e.roll_max),
    ("pitch std", "pitch_std", |e| e.pitch_std),
    ("pitch max", "pitch_max", |e| e.pitch_max),
];

/// An arm's seeds that count, each with the medians of `STATS` over its
/// episodes that count.
struct Arm<'a> {
    algorithm: &'a str,
    seeds: usize,
    per_seed: Vec<[f64; 4]>,
}

impl<'a> Arm<'a> {
    fn of(group: &[&'a JobResults], outcome: Outcome) -> Self {
        let per_seed = group
            .iter()
            .filter(|j| has_held_out(j) && outcome.seed(j))
            .map(|j| {
                STATS.map(|(_, _, stat)| {
                    let v = j.episodes.iter().filter(|e| outcome.episode(e)).map(stat);
                    stats::median(v.collect())
                })
            })
            .filter(|v| v.iter().all(|x| x.is_finite()))
            .collect();
        Self {
            algorithm: group[0].algorithm.as_str(),
            seeds: group.len(),
            per_seed,
        }
    }

    fn stat(&self, k: usize) -> Vec<f64> {
        self.per_seed.iter().map(|s| s[k]).collect()
    }
}

/// The Markdown page and the CSV file.
pub fn tables(by_alg: &BTreeMap<usize, Vec<&JobResults>>, outcome: Outcome) -> (String, String) {
    let arms: Vec<Arm> = by_alg.values().map(|g| Arm::of(g, outcome)).collect();
    let t = per_arm(&arms, outcome);
    let mut md = format!("{}{METHOD}{}", outcome.preamble(), t.markdown());
    let tested: Vec<&Arm> = arms.iter().filter(|a| a.per_seed.len() >= 2).collect();
    if tested.len() >= 2 {
        md.push_str("\n## Between arms (permutation p, two-sided)\n\n");
        md.push_str(&between(&tested).markdown());
    } else {
        md.push_str("\nFewer than two arms with two walking seeds: no test.\n");
    }
    (md, t.csv())
}

fn per_arm(arms: &[Arm], outcome: Outcome) -> Table {
    let seeds = match outcome {
        Outcome::Walk => "walking_seeds",
        Outcome::Trot => "trotting_seeds",
    };
    let mut columns = vec![
        Column::text("algorithm", "algorithm"),
        Column::number(seeds, "seeds"),
    ];
    for (header, key, _) in STATS {
        let names = ["mean", "low", "high"].map(|s| format!("{key}_{s}"));
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        columns.push(Column::split(&names, &format!("{header} [95 % CI]"), false));
    }
    columns.push(Column::markdown_only("paper roll std / max", false));
    columns.push(Column::markdown_only("paper pitch std / max", false));
    let mut t = Table::new(columns);
    for a in arms {
        let mut row = vec![
            Cell::text(a.algorithm),
            Cell::both(
                a.per_seed.len().to_string(),
                format!("{} of {}", a.per_seed.len(), a.seeds),
            ),
        ];
        row.extend((0..STATS.len()).map(|k| stat_cell(&a.stat(k))));
        row.extend(paper_cells(a.algorithm).map(Cell::markdown_only));
        t.push(row);
    }
    t
}

/// A statistic's mean over seeds with its bootstrap interval; one seed is
/// an observation (no interval), none a dash.
fn stat_cell(v: &[f64]) -> Cell {
    if v.is_empty() {
        return Cell::split(vec![String::new(); 3], "-");
    }
    let m = stats::mean(v);
    if v.len() == 1 {
        return Cell::split(
            [six(&[m]), vec![String::new(); 2]].concat(),
            format!("{} (n = 1: no interval)", f(m)),
        );
    }
    let (lo, hi) = interval(v, stats::mean);
    let few = if v.len() < SMALL_N {
        format!(" (n < {SMALL_N})")
    } else {
        String::new()
    };
    Cell::split(
        six(&[m, lo, hi]),
        format!("{} [{}, {}]{few}", f(m), f(lo), f(hi)),
    )
}

/// The paper's roll and pitch (std / max) for an arm it reports.
fn paper_cells(algorithm: &str) -> [String; 2] {
    let pair = |a: f64, b: f64| format!("{} / {}", f(a), f(b));
    let (r, p) = (paper::TABLE1_ROLL, paper::TABLE1_PITCH);
    match algorithm {
        "eeppo" => [pair(r[0], r[2].max(-r[3])), pair(p[0], p[2].max(-p[3]))],
        "sac" => [
            pair(paper::SAC_ROLL[0], paper::SAC_ROLL[1]),
            pair(paper::SAC_PITCH[0], paper::SAC_PITCH[1]),
        ],
        _ => ["-".into(), "-".into()],
    }
}

fn between(tested: &[&Arm]) -> Table {
    let mut columns = vec![
        Column::markdown_only("A", false),
        Column::markdown_only("B", false),
    ];
    columns.extend(STATS.map(|(header, _, _)| Column::markdown_only(header, true)));
    let mut t = Table::new(columns);
    for (i, a) in tested.iter().enumerate() {
        for b in tested.iter().skip(i + 1) {
            let mut row = vec![a.algorithm.to_string(), b.algorithm.to_string()];
            for k in 0..STATS.len() {
                let p = stats::permutation_test(
                    &a.stat(k),
                    &b.stat(k),
                    EXACT_SPLITS,
                    PERMUTATION_DRAWS,
                    0,
                );
                row.push(format!("{p:.3}"));
            }
            t.push(row.into_iter().map(Cell::markdown_only).collect());
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::job_results::by_arm;
    use crate::results::job_results::fixture::job;

    #[test]
    fn steadiness_counts_walking_seeds_and_their_walking_episodes_only() {
        let jobs = [
            // Medians over succeeded episodes: 0.02, 0.04; the fall (1.0)
            // is left out.
            job("eeppo", 1, &[(true, 0.01), (true, 0.03), (false, 1.0)]),
            job("eeppo", 2, &[(true, 0.04), (true, 0.04), (false, 1.0)]),
            // Succeeds on 1 of 3 starts: not a walking seed.
            job("eeppo", 3, &[(true, 0.5), (false, 1.0), (false, 1.0)]),
            job("sac", 1, &[(true, 0.10), (true, 0.10), (true, 0.10)]),
            job("sac", 2, &[(true, 0.12), (true, 0.12), (false, 1.0)]),
        ];
        let by_alg = by_arm(&jobs);
        let (md, csv) = tables(&by_alg, Outcome::Walk);
        assert!(md.contains("| eeppo | 2 of 3 | 0.0300 ["), "{md}");
        assert!(md.contains("| sac | 2 of 2 | 0.1100 ["), "{md}");
        // Two walking seeds give a range, not a 95 % interval.
        let eeppo_md = md
            .lines()
            .find(|l| l.starts_with("| eeppo | 2 of 3"))
            .unwrap();
        assert_eq!(eeppo_md.matches("] (n < 5)").count(), 4, "{eeppo_md}");
        // roll max is 3x, pitch std 0.5x, pitch max 2x the roll std.
        let eeppo_row = csv.lines().find(|l| l.starts_with("eeppo,")).unwrap();
        let mean_of = |k: usize| {
            eeppo_row
                .split(',')
                .nth(2 + 3 * k)
                .unwrap()
                .parse::<f64>()
                .unwrap()
        };
        for (k, factor) in [(0, 1.0), (1, 3.0), (2, 0.5), (3, 2.0)] {
            assert!((mean_of(k) - 0.03 * factor).abs() < 1e-9, "{eeppo_row}");
        }
        // Two seeds against two: every split of the four is one of 6, the
        // observed one the most extreme pair of them (p = 2/6).
        assert!(md.contains("| eeppo | sac | 0.333 |"), "{md}");
    }
}
