//! `tables/table1.{md,csv}`: the paper's Table 1, roll and pitch of the
//! final EEPPO policy, per seed, their mean and the paper's figures.

use super::cells::{f, mean_std, paper};
use super::job_results::JobResults;
use super::table::{Cell, Column, Table};

/// std, mean, max and min of an angle over the evaluation.
type Stats = [f64; 4];

/// (a) Table 1: roll and pitch of the final EEPPO policy (markdown, CSV).
pub fn tables(jobs: &[JobResults]) -> (String, String) {
    let eeppo: Vec<&JobResults> = jobs.iter().filter(|j| j.algorithm == "eeppo").collect();
    let steps = jobs.first().map_or(600, |j| j.episode_steps);
    let mut table = Table::new(vec![
        Column::split(&["row"], "", false),
        Column::number("seed", "seed"),
        Column::number("std", "std"),
        Column::number("mean", "mean"),
        Column::number("max", "max"),
        Column::number("min", "min"),
    ]);
    // Measured: 6 decimals in the CSV, 4 in the Markdown; the paper's as
    // printed.
    let measured = |name: &str, seed: Cell, v: Stats| {
        let mut row = vec![Cell::text(name), seed];
        row.extend(v.iter().map(|x| Cell::both(format!("{x:.6}"), f(*x))));
        row
    };
    for (name, paper) in [("roll", paper::TABLE1_ROLL), ("pitch", paper::TABLE1_PITCH)] {
        let per_seed: Vec<Stats> = eeppo.iter().map(|j| angle(j, name)).collect();
        for (j, v) in eeppo.iter().zip(&per_seed) {
            table.push(measured(name, Cell::count(j.seed as usize), *v));
        }
        if !per_seed.is_empty() {
            let m: Vec<f64> = (0..4)
                .map(|k| mean_std(&per_seed.iter().map(|v| v[k]).collect::<Vec<_>>()).0)
                .collect();
            table.push(measured(
                name,
                Cell::both("mean", "mean of seeds"),
                [m[0], m[1], m[2], m[3]],
            ));
        }
        let mut row = vec![Cell::text(name), Cell::text("paper")];
        row.extend(paper.iter().map(|x| Cell::both(x.to_string(), f(*x))));
        table.push(row);
    }
    let mut md = format!(
        "# Table 1: roll and pitch over a {steps}-step evaluation of the final EEPPO policy (rad)\n\n{}",
        table.markdown()
    );
    if eeppo.is_empty() {
        md.push_str("\nNo finished EEPPO job yet.\n");
    }
    (md, table.csv())
}

/// A job's roll or pitch statistics over its final evaluation.
fn angle(j: &JobResults, name: &str) -> Stats {
    let e = &j.record.evaluation;
    if name == "roll" {
        [e.roll_std, e.roll_mean, e.roll_max, e.roll_min]
    } else {
        [e.pitch_std, e.pitch_mean, e.pitch_max, e.pitch_min]
    }
}
