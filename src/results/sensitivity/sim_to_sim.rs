//! sim_to_sim.{md,csv}: each arm's final policies in the world they were
//! trained in (Bullet, `trained`) beside the same world in MuJoCo
//! (`engine_mujoco`), on the same held-out starts: seeds walking and
//! trotting with Wilson intervals, mean success, trot success, speed, roll
//! and pitch spread and end reasons on each side, and the exact sign-flip
//! test of the per-seed differences (paired: the same policy, the same
//! starts).

use std::collections::BTreeMap;

use super::{Row, SensitivityConfig, OTHER_ENGINE, TRAINED};
use crate::experiment::evaluation::seed_succeeds;
use crate::results::stats::{mean, seeds_of, sign_flip_test};
use crate::results::table::{Cell, Column, Table};

/// The arm's seeds present in both variants, paired by seed.
fn pairs<'a>(rows: &'a [Row], arm: &str, other: &str) -> Vec<(&'a Row, &'a Row)> {
    let (bullet, mujoco) = (TRAINED, other);
    let of = |v: &str| -> BTreeMap<u64, &'a Row> {
        rows.iter()
            .filter(|r| r.algorithm == arm && r.variant == v)
            .map(|r| (r.seed, r))
            .collect()
    };
    let (b, m) = (of(bullet), of(mujoco));
    b.iter()
        .filter_map(|(seed, rb)| m.get(seed).map(|rm| (*rb, *rm)))
        .collect()
}

/// Seeds walking (trotting): the count in the CSV, `seeds_of` in Markdown.
fn seeds(k: usize, n: usize) -> Cell {
    Cell::split(vec![k.to_string()], seeds_of(k, n))
}

fn ends(rows: &[&Row]) -> String {
    let mut total: BTreeMap<&str, usize> = BTreeMap::new();
    for r in rows {
        for (k, v) in &r.end_reasons {
            *total.entry(k.as_str()).or_default() += v;
        }
    }
    total
        .iter()
        .filter(|(_, v)| **v > 0)
        .map(|(k, v)| format!("{k} {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn paired_p(a: &[f64], b: &[f64]) -> Cell {
    if a.len() < 2 {
        return Cell::text("n = 1");
    }
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
    let p = sign_flip_test(&d);
    if p.is_nan() {
        return Cell::text("");
    }
    Cell::both(format!("{p}"), format!("{p:.3}"))
}

/// What a column pair shows, each side's seeds reduced one way.
#[derive(Clone, Copy)]
enum Measure {
    /// Seeds at which the per-seed share is at least 1/2, with Wilson's
    /// interval.
    Seeds(fn(&Row) -> f64),
    /// The mean over seeds; with the paired test when `true`.
    Mean(fn(&Row) -> f64, bool),
    /// End reasons over all episodes.
    Ends,
}

/// The table's quantities, each declared once: CSV stem, header, measure.
/// Each gives a column per side (`trained_STEM`, `other_STEM`) and, for a
/// paired mean, `STEM_p`.
const MEASURES: [(&str, &str, Measure); 8] = [
    (
        "seeds_walking",
        "seeds walking",
        Measure::Seeds(|r| r.success_rate),
    ),
    (
        "success",
        "success",
        Measure::Mean(|r| r.success_rate, true),
    ),
    (
        "seeds_trotting",
        "seeds trotting",
        Measure::Seeds(|r| r.trot_success_rate),
    ),
    (
        "trot_success",
        "trot success",
        Measure::Mean(|r| r.trot_success_rate, true),
    ),
    (
        "speed",
        "speed (m/s)",
        Measure::Mean(|r| r.mean_speed, true),
    ),
    (
        "roll_std",
        "roll SD (rad)",
        Measure::Mean(|r| r.roll_std.unwrap_or(f64::NAN), false),
    ),
    (
        "pitch_std",
        "pitch SD (rad)",
        Measure::Mean(|r| r.pitch_std.unwrap_or(f64::NAN), false),
    ),
    ("ends", "end reasons", Measure::Ends),
];

fn columns(trained: &str, other: &str) -> Vec<Column> {
    let mut cols = vec![
        Column::text("algorithm", "arm"),
        Column::number("seeds", "seeds"),
    ];
    for (stem, what, measure) in MEASURES {
        for (side, engine) in [("trained", trained), ("other", other)] {
            let csv = format!("{side}_{stem}");
            cols.push(match measure {
                Measure::Seeds(_) => {
                    Column::split(&[&csv], &format!("{what}, {engine} [95 % CI]"), false)
                }
                Measure::Mean(..) => Column::number(&csv, &format!("{what}, {engine}")),
                Measure::Ends => Column::text(&csv, &format!("{what}, {engine}")),
            });
        }
        if let Measure::Mean(_, true) = measure {
            // A p-value has no unit: "speed (m/s)" is tested as "speed".
            let name = what.split(" (").next().unwrap_or(what);
            cols.push(Column::number(
                &format!("{stem}_p"),
                &format!("paired p, {name}"),
            ));
        }
    }
    cols
}

/// One arm's row from its seeds paired across the two variants.
fn arm_row(arm: &str, pairs: &[(&Row, &Row)]) -> Vec<Cell> {
    let n = pairs.len();
    let (b, m): (Vec<&Row>, Vec<&Row>) = pairs.iter().copied().unzip();
    let mut cells = vec![Cell::text(arm), Cell::count(n)];
    for (_, _, measure) in MEASURES {
        let values =
            |side: &[&Row], f: fn(&Row) -> f64| side.iter().map(|r| f(r)).collect::<Vec<f64>>();
        match measure {
            Measure::Seeds(f) => {
                for side in [&b, &m] {
                    cells.push(seeds(
                        side.iter().filter(|r| seed_succeeds(f(r))).count(),
                        n,
                    ));
                }
            }
            Measure::Mean(f, paired) => {
                let (vb, vm) = (values(&b, f), values(&m, f));
                cells.push(Cell::number(mean(&vb), 3));
                cells.push(Cell::number(mean(&vm), 3));
                if paired {
                    cells.push(paired_p(&vb, &vm));
                }
            }
            Measure::Ends => {
                cells.push(Cell::text(ends(&b)));
                cells.push(Cell::text(ends(&m)));
            }
        }
    }
    cells
}

/// The table and the trained and other engines' names, or None when the
/// sensitivity file lacks `trained` or an other-engine variant.
pub fn table(
    cfg: &SensitivityConfig,
    rows: &[Row],
    arms: &[String],
) -> Option<(Table, &'static str, &'static str, &'static str)> {
    let has = |v: &str| cfg.variants.iter().any(|x| x.name == v);
    let (other, b, m) = *OTHER_ENGINE
        .iter()
        .find(|(v, _, _)| has(TRAINED) && has(v))?;
    let mut t = Table::new(columns(b, m));
    for arm in arms {
        let p = pairs(rows, arm, other);
        if !p.is_empty() {
            t.push(arm_row(arm, &p));
        }
    }
    Some((t, other, b, m))
}

/// sim_to_sim.md and sim_to_sim.csv, or None (see `table`).
pub fn tables(cfg: &SensitivityConfig, rows: &[Row], arms: &[String]) -> Option<(String, String)> {
    let (t, other, b, m) = table(cfg, rows, arms)?;
    let md = format!(
        "# Sim-to-sim: the final policies in {b} and in {m}\n\n\
         Each arm's final policies, without retraining, on the same {} held-out starts (each job's own \
         evaluation stream) in the world they were trained in (`{TRAINED}`: gaitlab's {b} world) and in \
         that world with {m}'s engine (`{other}`; MuJoCo: `experiments/sim/mujoco.yaml`'s settings; the \
         same robot, PD, sensors, reward and termination). \
         A seed walks when at least half of its starts succeed (the time limit without a termination at \
         >= 0.5 m/s), trots when at least half are trot successes (`gaitlab::gait`); Wilson 95 % \
         intervals over seeds. Success, trot success and speed: means over seeds of each seed's mean over \
         its starts; roll and pitch SD: the mean over episodes of each episode's standard deviation. \
         Paired p: the two-sided exact sign-flip test of the per-seed differences ({m} minus {b}; \
         the same policy on the same starts); an arm of one seed is an observation and is tested against \
         nothing. End reasons: all episodes.\n\n{}",
        cfg.starts,
        t.markdown()
    );
    Some((md, t.csv()))
}
