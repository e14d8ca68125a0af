//! sensitivity.csv, sensitivity.md and gait.md from the records under
//! `rows/`: each seed in each variant (CSV), each arm's success in each
//! variant and which comparisons survive (Markdown), and the gait in the
//! training world.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{read_rows, Row, SensitivityConfig};
use crate::env::EndReason;
use crate::experiment::error::{ExperimentError, Result};
use crate::experiment::evaluation::seed_succeeds;
use crate::gait::{GaitAnalysis, FEET};
use crate::results::stats::{self, fisher_exact, wilson};

/// Circular mean of phases (cycles), NaN if none is finite.
fn circular_mean(v: &[f64]) -> f64 {
    let (s, c) = v
        .iter()
        .filter(|x| x.is_finite())
        .fold((0.0, 0.0), |(s, c), p| {
            let a = 2.0 * std::f64::consts::PI * p;
            (s + a.sin(), c + a.cos())
        });
    if s == 0.0 && c == 0.0 {
        return f64::NAN;
    }
    (s.atan2(c) / (2.0 * std::f64::consts::PI)).rem_euclid(1.0)
}

fn cell(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "-".into()
    }
}

/// The records and the arms they hold.
struct Records {
    rows: Vec<Row>,
    arms: Vec<String>,
}

impl Records {
    fn find(&self, arm: &str, variant: &str) -> Vec<&Row> {
        self.rows
            .iter()
            .filter(|r| r.algorithm == arm && r.variant == variant)
            .collect()
    }
}

fn succeeded(rs: &[&Row]) -> usize {
    rs.iter().filter(|r| seed_succeeds(r.success_rate)).count()
}

fn trotted(rs: &[&Row]) -> usize {
    rs.iter()
        .filter(|r| seed_succeeds(r.trot_success_rate))
        .count()
}

/// sensitivity.md and sensitivity.csv (and gait.md from the first
/// variant, the world the policies were trained in) from the records under
/// `out/rows/`, into `out`.
pub fn write_tables(cfg: &SensitivityConfig, out: &Path) -> Result<Vec<PathBuf>> {
    write_tables_to(cfg, out, out)
}

/// The tables of the records under `from/rows/`, written into `out`.
pub fn write_tables_to(cfg: &SensitivityConfig, from: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    let rows = read_rows(from)?;
    let mut arms: Vec<String> = rows.iter().map(|r| r.algorithm.clone()).collect();
    arms.sort();
    arms.dedup();
    let records = Records { rows, arms };
    let sim_to_sim = super::sim_to_sim::tables(cfg, &records.rows, &records.arms);
    let mut md = success_md(cfg, &records);
    md.push_str(&survivors_md(cfg, &records));
    let (csv, gait) = (rows_csv(&records), gait_md(cfg, &records));
    let mut written = Vec::new();
    let mut files = vec![
        ("sensitivity.csv", csv),
        ("sensitivity.md", md),
        ("gait.md", gait),
    ];
    if let Some((md, csv)) = sim_to_sim {
        files.push(("sim_to_sim.md", md));
        files.push(("sim_to_sim.csv", csv));
    }
    for (name, text) in files {
        let path = out.join(name);
        crate::io::write_atomic(&path, text.as_bytes())
            .map_err(|e| ExperimentError::at(&path, e))?;
        written.push(path);
    }
    Ok(written)
}

/// One line per seed and variant.
fn rows_csv(records: &Records) -> String {
    let rows = &records.rows[..];
    let mut csv = String::from(
        "algorithm,seed,variant,episodes,success_rate,trot_success_rate,mean_speed,mean_length,gait_episodes,trot_share,hind_drag_share",
    );
    for f in FEET {
        let _ = write!(csv, ",duty_{f}");
    }
    for f in &FEET[1..] {
        let _ = write!(csv, ",phase_{f}");
    }
    for r in EndReason::ALL.map(EndReason::name) {
        let _ = write!(csv, ",ends_{r}");
    }
    csv.push('\n');
    for r in rows {
        let g = r.gaits.len().max(1) as f64;
        let _ = write!(
            csv,
            "{},{},{},{},{:.4},{:.4},{:.4},{:.1},{},{:.4},{:.4}",
            r.algorithm,
            r.seed,
            r.variant,
            r.episodes,
            r.success_rate,
            r.trot_success_rate,
            r.mean_speed,
            r.mean_length,
            r.gaits.len(),
            r.gaits.iter().filter(|m| m.is_trot()).count() as f64 / g,
            r.gaits.iter().filter(|m| m.hind_drag).count() as f64 / g,
        );
        for f in 0..4 {
            let _ = write!(
                csv,
                ",{}",
                cell(
                    stats::median(r.gaits.iter().map(|m| m.rhythm.duty[f]).collect()),
                    4
                )
            );
        }
        for f in 1..4 {
            let p: Vec<f64> = r.gaits.iter().map(|m| m.rhythm.phase[f]).collect();
            let _ = write!(csv, ",{}", cell(circular_mean(&p), 4));
        }
        for e in EndReason::ALL.map(EndReason::name) {
            let _ = write!(csv, ",{}", r.end_reasons.get(e).copied().unwrap_or(0));
        }
        csv.push('\n');
    }
    csv
}

/// Each arm's seeds that succeed (and trot) in each variant, and the
/// variants.
fn success_md(cfg: &SensitivityConfig, records: &Records) -> String {
    let (arms, find) = (&records.arms[..], |a: &str, v: &str| records.find(a, v));
    let mut md = String::from(
        "# Sensitivity of the final policies (no retraining)\n\n\
         Each cell: seeds that succeed (at least half of their held-out starts reach the time limit at \
         >= 0.5 m/s) of seeds, the Wilson 95 % interval of that share, and the mean success rate over seeds; \
         then, after \"trot\", the same for trot success (a success whose gait is a trot, `gaitlab::gait`); \
         an arm of one seed is an observation, without an interval. The first variant is the world the policies were trained in.\n\n| variant |",
    );
    for a in arms {
        let _ = write!(md, " {a} |");
    }
    md.push_str("\n|---|");
    md.push_str(&"---|".repeat(arms.len()));
    md.push('\n');
    for v in &cfg.variants {
        let _ = write!(md, "| {} |", v.name);
        for a in arms {
            let rs = find(a, &v.name);
            if rs.is_empty() {
                md.push_str(" - |");
                continue;
            }
            let (k, n) = (succeeded(&rs), rs.len());
            let (lo, hi) = wilson(k, n, 1.96);
            let mean = rs.iter().map(|r| r.success_rate).sum::<f64>() / n as f64;
            let kt = trotted(&rs);
            let (tlo, thi) = wilson(kt, n, 1.96);
            let tmean = rs.iter().map(|r| r.trot_success_rate).sum::<f64>() / n as f64;
            if n == 1 {
                // One seed is an observation: no interval.
                let _ = write!(md, " {k}/1 {mean:.2}; trot {kt}/1 {tmean:.2} (n = 1) |");
            } else {
                let _ = write!(
                    md,
                    " {k}/{n} [{lo:.2}, {hi:.2}] {mean:.2}; trot {kt}/{n} [{tlo:.2}, {thi:.2}] {tmean:.2} |"
                );
            }
        }
        md.push('\n');
    }
    md.push_str("\nVariants:\n\n");
    for v in &cfg.variants {
        // In flow style, one line (JSON is YAML).
        let overlay = serde_json::to_string(&v.env).unwrap_or_default();
        let _ = writeln!(md, "- `{}`: {} (`env: {}`)", v.name, v.about, overlay);
    }
    md
}

/// The comparisons of the sensitivity file, variant by variant.
fn survivors_md(cfg: &SensitivityConfig, records: &Records) -> String {
    let find = |a: &str, v: &str| records.find(a, v);
    let mut md = String::new();
    if !cfg.comparisons.is_empty() {
        md.push_str(
            "\n## Which comparisons survive\n\nSeeds succeeded, A against B, and Fisher's exact test (two-sided). \
             A comparison survives a variant when its direction is the one in the training world and p < 0.05 \
             in both.\n\n| A | B | variant | A | B | p | survives |\n|---|---|---|---:|---:|---:|---|\n",
        );
        let reference = &cfg.variants[0].name;
        for [a, b] in &cfg.comparisons {
            let counts = |v: &str| {
                let (ra, rb) = (find(a, v), find(b, v));
                (succeeded(&ra), ra.len(), succeeded(&rb), rb.len())
            };
            let (ka0, na0, kb0, nb0) = counts(reference);
            if na0 == 0 || nb0 == 0 {
                continue;
            }
            let sign = |ka: usize, na: usize, kb: usize, nb: usize| {
                (ka as f64 / na as f64 - kb as f64 / nb as f64).signum()
            };
            let p0 = fisher_exact(ka0, na0, kb0, nb0);
            for v in &cfg.variants {
                let (ka, na, kb, nb) = counts(&v.name);
                if na == 0 || nb == 0 {
                    continue;
                }
                let p = fisher_exact(ka, na, kb, nb);
                let survives =
                    p0 < 0.05 && p < 0.05 && sign(ka, na, kb, nb) == sign(ka0, na0, kb0, nb0);
                let _ = writeln!(
                    md,
                    "| {a} | {b} | {} | {ka}/{na} | {kb}/{nb} | {p:.3} | {} |",
                    v.name,
                    if p0 >= 0.05 {
                        "not significant in the training world"
                    } else if survives {
                        "yes"
                    } else {
                        "no"
                    }
                );
            }
        }
    }
    md
}

/// The gait in the training world.
fn gait_md(cfg: &SensitivityConfig, records: &Records) -> String {
    let (arms, find) = (&records.arms[..], |a: &str, v: &str| records.find(a, v));
    let reference = &cfg.variants[0].name;
    let mut gait = format!(
        "# Gait of the final policies ({reference}, held-out starts)\n\n\
         From the foot contacts of each held-out episode after its first {} s, when at least {} s \
         more remain (`gaitlab::gait`: the stepping frequency searched over {}-{} Hz, each foot's duty \
         factor and phase behind FR, a label from the phases within {} cycle of a template). A seed \
         trots when at least half of its classified episodes are trots. A hind foot drags when it \
         never leaves the ground while another foot steps, or its swings clear the ground by less \
         than {} m (median); swing clearance: the median over a seed's episodes of each episode's \
         median swing height above lift-off, m; stance slip: the same of the mean horizontal foot \
         speed while down, m/s. Duty factors and phases: medians over seeds of each seed's median \
         (duty) and circular mean (phase, cycles behind FR). Gaits: the classified episodes of all \
         seeds by label.\n\n\
         | arm | seeds | seeds that trot | seeds dragging a hind foot | gaits (episodes) | duty FR | duty FL | duty RR | duty RL | phase FL | phase RR | phase RL | clearance RR | clearance RL | slip RR | slip RL |\n\
         |---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        crate::gait::SETTLE_S,
        crate::gait::MIN_DURATION_S,
        crate::gait::FREQUENCY_RANGE.0,
        crate::gait::FREQUENCY_RANGE.1,
        crate::gait::TEMPLATE_TOLERANCE,
        crate::gait::DRAG_CLEARANCE,
    );
    for a in arms {
        gait_row(&mut gait, a, &find(a, reference));
        gait.push('\n');
    }
    gait
}

/// One arm's gait row (without its newline) from its seeds' records in the
/// reference variant.
fn gait_row(gait: &mut String, a: &str, all: &[&Row]) {
    let rs: Vec<&Row> = all
        .iter()
        .copied()
        .filter(|r| !r.gaits.is_empty())
        .collect();
    let n_all = all.len();
    let share = |r: &Row, f: &dyn Fn(&GaitAnalysis) -> bool| {
        r.gaits.iter().filter(|m| f(m)).count() as f64 / r.gaits.len() as f64
    };
    let trots = rs
        .iter()
        .filter(|r| share(r, &|m| m.is_trot()) >= 0.5)
        .count();
    let drags = rs
        .iter()
        .filter(|r| share(r, &|m| m.hind_drag) >= 0.5)
        .count();
    let labels: Vec<String> = crate::gait::Gait::ALL
        .iter()
        .filter_map(|g| {
            let k: usize = rs
                .iter()
                .map(|r| r.gaits.iter().filter(|m| m.gait == *g).count())
                .sum();
            (k > 0).then(|| format!("{} {k}", g.name()))
        })
        .collect();
    let _ = write!(
        gait,
        "| {a} | {} of {n_all} with gait data | {trots} | {drags} | {} |",
        rs.len(),
        labels.join(", ")
    );
    foot_cells(gait, &rs);
}

/// The duty factors, phases, swing clearances and stance slips of an arm's
/// seeds (medians and circular means over seeds), one cell each.
fn foot_cells(gait: &mut String, rs: &[&Row]) {
    let per_seed_median = |value: &dyn Fn(&GaitAnalysis) -> f64| -> f64 {
        stats::median(
            rs.iter()
                .map(|r| {
                    stats::median(
                        r.gaits
                            .iter()
                            .map(value)
                            .filter(|v| v.is_finite())
                            .collect(),
                    )
                })
                .filter(|v| v.is_finite())
                .collect(),
        )
    };
    for f in 0..4 {
        let _ = write!(
            gait,
            " {} |",
            cell(per_seed_median(&|m| m.rhythm.duty[f]), 2)
        );
    }
    for f in 1..4 {
        let per_seed: Vec<f64> = rs
            .iter()
            .map(|r| {
                circular_mean(
                    &r.gaits
                        .iter()
                        .map(|m| m.rhythm.phase[f])
                        .collect::<Vec<_>>(),
                )
            })
            .collect();
        let m = circular_mean(&per_seed);
        let _ = write!(gait, " {} |", cell(m, 2));
    }
    for f in [2, 3] {
        let _ = write!(
            gait,
            " {} |",
            cell(per_seed_median(&|m| m.feet.swing_clearance[f]), 3)
        );
    }
    for f in [2, 3] {
        let _ = write!(
            gait,
            " {} |",
            cell(per_seed_median(&|m| m.feet.stance_slip[f]), 3)
        );
    }
}
