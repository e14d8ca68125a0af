//! `tables/table1.{md,csv}`: the paper's Table 1, roll and pitch of the
//! final EEPPO policy, per seed, their mean and the paper's figures.

use std::fmt::Write as _;

use super::cells::{f, mean_std, paper};
use super::job_results::JobResults;

/// (a) Table 1: roll and pitch of the final EEPPO policy (markdown, CSV).
pub fn tables(jobs: &[JobResults]) -> (String, String) {
    let eeppo: Vec<&JobResults> = jobs.iter().filter(|j| j.algorithm == "eeppo").collect();
    let steps = jobs.first().map_or(600, |j| j.episode_steps);
    let mut md = format!(
        "# Table 1: roll and pitch over a {steps}-step evaluation of the final EEPPO policy (rad)\n\n",
    );
    let mut csv = String::from("row,seed,std,mean,max,min\n");
    md.push_str("| | seed | std | mean | max | min |\n|---|---:|---:|---:|---:|---:|\n");
    for (name, key, paper) in [
        ("roll", "roll", paper::TABLE1_ROLL),
        ("pitch", "pitch", paper::TABLE1_PITCH),
    ] {
        let mut per_seed = Vec::new();
        for j in &eeppo {
            let e = &j.record.evaluation;
            let v = if key == "roll" {
                [e.roll_std, e.roll_mean, e.roll_max, e.roll_min]
            } else {
                [e.pitch_std, e.pitch_mean, e.pitch_max, e.pitch_min]
            };
            let _ = writeln!(
                md,
                "| {name} | {} | {} | {} | {} | {} |",
                j.seed,
                f(v[0]),
                f(v[1]),
                f(v[2]),
                f(v[3])
            );
            let _ = writeln!(
                csv,
                "{name},{},{:.6},{:.6},{:.6},{:.6}",
                j.seed, v[0], v[1], v[2], v[3]
            );
            per_seed.push(v);
        }
        if !per_seed.is_empty() {
            let m: Vec<f64> = (0..4)
                .map(|k| mean_std(&per_seed.iter().map(|v| v[k]).collect::<Vec<_>>()).0)
                .collect();
            let _ = writeln!(
                md,
                "| {name} | mean of seeds | {} | {} | {} | {} |",
                f(m[0]),
                f(m[1]),
                f(m[2]),
                f(m[3])
            );
            let _ = writeln!(
                csv,
                "{name},mean,{:.6},{:.6},{:.6},{:.6}",
                m[0], m[1], m[2], m[3]
            );
        }
        let _ = writeln!(
            md,
            "| {name} | paper | {} | {} | {} | {} |",
            f(paper[0]),
            f(paper[1]),
            f(paper[2]),
            f(paper[3])
        );
        let _ = writeln!(
            csv,
            "{name},paper,{},{},{},{}",
            paper[0], paper[1], paper[2], paper[3]
        );
    }
    if eeppo.is_empty() {
        md.push_str("\nNo finished EEPPO job yet.\n");
    }
    (md, csv)
}
