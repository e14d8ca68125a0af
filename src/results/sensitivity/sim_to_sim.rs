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
use crate::results::stats::{mean, sign_flip_test, wilson};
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

/// "k of n [lo, hi]", an observation for one seed.
fn seeds(k: usize, n: usize) -> Cell {
    let md = if n == 1 {
        format!("{k} of 1 (n = 1, an observation)")
    } else {
        let (lo, hi) = wilson(k, n, 1.96);
        format!("{k} of {n} [{lo:.2}, {hi:.2}]")
    };
    Cell::split(vec![k.to_string()], md)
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

/// The table and the trained and other engines' names, or None when the
/// sensitivity file lacks `trained` or an other-engine variant.
pub fn table(
    cfg: &SensitivityConfig,
    rows: &[Row],
    arms: &[String],
) -> Option<(Table, &'static str, &'static str, &'static str)> {
    let has = |v: &str| cfg.variants.iter().any(|x| x.name == v);
    let (other, trained_engine, other_engine) = *OTHER_ENGINE
        .iter()
        .find(|(v, _, _)| has(TRAINED) && has(v))?;
    let (b, m) = (trained_engine, other_engine);
    let header = |what: &str, side: &str| format!("{what}, {side}");
    let mut t = Table::new(vec![
        Column::text("algorithm", "arm"),
        Column::number("seeds", "seeds"),
        Column::split(
            &["trained_seeds_walking"],
            &header("seeds walking", &format!("{b} [95 % CI]")),
            false,
        ),
        Column::split(
            &["other_seeds_walking"],
            &header("seeds walking", &format!("{m} [95 % CI]")),
            false,
        ),
        Column::number("trained_success", &header("success", b)),
        Column::number("other_success", &header("success", m)),
        Column::number("success_p", "paired p, success"),
        Column::split(
            &["trained_seeds_trotting"],
            &header("seeds trotting", &format!("{b} [95 % CI]")),
            false,
        ),
        Column::split(
            &["other_seeds_trotting"],
            &header("seeds trotting", &format!("{m} [95 % CI]")),
            false,
        ),
        Column::number("trained_trot_success", &header("trot success", b)),
        Column::number("other_trot_success", &header("trot success", m)),
        Column::number("trot_success_p", "paired p, trot success"),
        Column::number("trained_speed", &header("speed (m/s)", b)),
        Column::number("other_speed", &header("speed (m/s)", m)),
        Column::number("speed_p", "paired p, speed"),
        Column::number("trained_roll_std", &header("roll SD (rad)", b)),
        Column::number("other_roll_std", &header("roll SD (rad)", m)),
        Column::number("trained_pitch_std", &header("pitch SD (rad)", b)),
        Column::number("other_pitch_std", &header("pitch SD (rad)", m)),
        Column::text("trained_ends", &header("end reasons", b)),
        Column::text("other_ends", &header("end reasons", m)),
    ]);
    for arm in arms {
        let p = pairs(rows, arm, other);
        if p.is_empty() {
            continue;
        }
        let (b, m): (Vec<&Row>, Vec<&Row>) = p.iter().copied().unzip();
        let of = |side: &[&Row], f: &dyn Fn(&Row) -> f64| {
            side.iter().map(|r| f(r)).collect::<Vec<f64>>()
        };
        let walk = |side: &[&Row]| {
            side.iter()
                .filter(|r| seed_succeeds(r.success_rate))
                .count()
        };
        let trot = |side: &[&Row]| {
            side.iter()
                .filter(|r| seed_succeeds(r.trot_success_rate))
                .count()
        };
        let n = p.len();
        let (sb, sm) = (of(&b, &|r| r.success_rate), of(&m, &|r| r.success_rate));
        let (tb, tm) = (
            of(&b, &|r| r.trot_success_rate),
            of(&m, &|r| r.trot_success_rate),
        );
        let (vb, vm) = (of(&b, &|r| r.mean_speed), of(&m, &|r| r.mean_speed));
        let spread = |side: &[&Row], f: fn(&Row) -> Option<f64>| {
            Cell::number(
                mean(
                    &side
                        .iter()
                        .map(|r| f(r).unwrap_or(f64::NAN))
                        .collect::<Vec<_>>(),
                ),
                3,
            )
        };
        t.push(vec![
            Cell::text(arm.clone()),
            Cell::count(n),
            seeds(walk(&b), n),
            seeds(walk(&m), n),
            Cell::number(mean(&sb), 3),
            Cell::number(mean(&sm), 3),
            paired_p(&sb, &sm),
            seeds(trot(&b), n),
            seeds(trot(&m), n),
            Cell::number(mean(&tb), 3),
            Cell::number(mean(&tm), 3),
            paired_p(&tb, &tm),
            Cell::number(mean(&vb), 3),
            Cell::number(mean(&vm), 3),
            paired_p(&vb, &vm),
            spread(&b, |r| r.roll_std),
            spread(&m, |r| r.roll_std),
            spread(&b, |r| r.pitch_std),
            spread(&m, |r| r.pitch_std),
            Cell::text(ends(&b)),
            Cell::text(ends(&m)),
        ]);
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
