//! `tables/comparison.{md,csv}`: the final policy from the nominal start,
//! each arm against the paper's figures (a secondary metric; the held-out
//! evaluation is `heldout.rs`'s).

use std::collections::BTreeMap;

use super::cells::{f, paper, six};
use super::job_results::{steps_to_convergence, success, JobResults};
use super::stats;
use super::table::{Cell, Column, Table};

const PREAMBLE: &str = "# Algorithms compared: the final policy from the nominal start (a secondary metric; the held-out \
     evaluation is in heldout.md), mean +- sample SD over seeds (an arm of one seed: its value)\n\n\
     Steps to convergence: learner steps of the first evaluation reaching 90 % of the run's best \
     nominal evaluation return. Roll and pitch: std, max and min over the episode, as the paper's \
     Table 1 gives them (its SAC figures are std and max). Seeds succeeded: as heldout.md (at least \
     half of the held-out starts succeed).\n\n";

const NOTE: &str = "\nThe paper's return (~3300) is of the order of ETG-RL's reward x5 (`env.reward.kind: etg`, `scale: 5`), but above what that reward can give: at its 0.6 m/s cap a control step earns at most 1.02 (velocity 0.6, feet 0.12, posture 0.3; energy only subtracts), so a 600-step episode at most 3060. The paper's reward differs from ETG-RL's in a term or a scale it does not print; compare shapes and orders of magnitude, not the levels.\n";

/// The Markdown page and the CSV file.
pub fn tables(by_alg: &BTreeMap<usize, Vec<&JobResults>>) -> (String, String) {
    let mut t = Table::new(columns());
    for group in by_alg.values() {
        t.push(row(group));
    }
    (format!("{PREAMBLE}{}{NOTE}", t.markdown()), t.csv())
}

fn columns() -> Vec<Column> {
    let n = |csv: &str, header: &str| Column::number(csv, header);
    let paper = || Column::markdown_only("paper", true);
    vec![
        Column::text("algorithm", "algorithm"),
        n("seeds", "seeds"),
        Column::split(&["return_mean", "return_sd"], "final return", true),
        paper(),
        n("convergence_steps_mean", "steps to convergence"),
        paper(),
        Column::split(&["speed_mean", "speed_sd"], "forward speed (m/s)", true),
        paper(),
        n("roll_std", "roll std"),
        n("roll_max", "roll max"),
        n("roll_min", "roll min"),
        n("pitch_std", "pitch std"),
        n("pitch_max", "pitch max"),
        n("pitch_min", "pitch min"),
        Column::markdown_only("paper roll std / max / min", true),
        Column::markdown_only("paper pitch std / max / min", true),
        n("seed_success_rate", "seeds succeeded"),
        n("es_steps_mean", "ES steps"),
    ]
}

/// The paper's return, convergence, speed, roll and pitch for an arm it
/// reports ("-" for the others).
fn paper_cells(algorithm: &str) -> [String; 5] {
    let three =
        |v: [f64; 4], i: [usize; 3]| format!("{} / {} / {}", f(v[i[0]]), f(v[i[1]]), f(v[i[2]]));
    match algorithm {
        "eeppo" => [
            format!("{}", paper::EEPPO_RETURN),
            format!("{:.0}", paper::EEPPO_CONVERGENCE),
            format!("{}", paper::EEPPO_SPEED),
            three(paper::TABLE1_ROLL, [0, 2, 3]),
            three(paper::TABLE1_PITCH, [0, 2, 3]),
        ],
        "sac" => [
            format!("{}", paper::SAC_RETURN),
            format!("{:.0}", paper::SAC_CONVERGENCE),
            "-".into(),
            format!("{} / {} / -", f(paper::SAC_ROLL[0]), f(paper::SAC_ROLL[1])),
            format!(
                "{} / {} / -",
                f(paper::SAC_PITCH[0]),
                f(paper::SAC_PITCH[1])
            ),
        ],
        _ => std::array::from_fn(|_| "-".to_string()),
    }
}

fn row(group: &[&JobResults]) -> Vec<Cell> {
    let alg = group[0].algorithm.as_str();
    let of = |g: &dyn Fn(&JobResults) -> f64| group.iter().map(|j| g(j)).collect::<Vec<_>>();
    let mean = |g: &dyn Fn(&JobResults) -> f64| stats::mean(&of(g));
    let (ret, speed) = (
        of(&|j| j.record.evaluation.episode_return),
        of(&|j| j.record.evaluation.speed),
    );
    let (ret, speed) = (
        (stats::mean(&ret), stats::sample_sd(&ret)),
        (stats::mean(&speed), stats::sample_sd(&speed)),
    );
    let conv: Vec<f64> = group
        .iter()
        .filter_map(|j| steps_to_convergence(j))
        .collect();
    let conv = if conv.is_empty() {
        f64::NAN
    } else {
        stats::mean(&conv)
    };
    let succeeded = group.iter().filter(|j| success(j)).count();
    let es = mean(&|j| j.record.es_steps as f64);
    // One seed is an observation: no spread to print.
    let spread = |m: String, sd: String| {
        if group.len() == 1 {
            m
        } else {
            format!("{m} +- {sd}")
        }
    };
    let [p_ret, p_conv, p_speed, p_roll, p_pitch] = paper_cells(alg);
    let posture = |g: &dyn Fn(&JobResults) -> f64| {
        let v = mean(g);
        Cell::split(six(&[v]), f(v))
    };
    vec![
        Cell::text(alg),
        Cell::count(group.len()),
        Cell::split(
            six(&[ret.0, ret.1]),
            spread(format!("{:.1}", ret.0), format!("{:.1}", ret.1)),
        ),
        Cell::markdown_only(p_ret),
        Cell::both(
            format!("{conv:.1}"),
            if conv.is_finite() {
                format!("{conv:.0}")
            } else {
                "n/a".into()
            },
        ),
        Cell::markdown_only(p_conv),
        Cell::split(six(&[speed.0, speed.1]), spread(f(speed.0), f(speed.1))),
        Cell::markdown_only(p_speed),
        posture(&|j| j.record.evaluation.roll_std),
        posture(&|j| j.record.evaluation.roll_max),
        posture(&|j| j.record.evaluation.roll_min),
        posture(&|j| j.record.evaluation.pitch_std),
        posture(&|j| j.record.evaluation.pitch_max),
        posture(&|j| j.record.evaluation.pitch_min),
        Cell::markdown_only(p_roll),
        Cell::markdown_only(p_pitch),
        Cell::both(
            format!("{:.4}", succeeded as f64 / group.len() as f64),
            format!("{succeeded} of {}", group.len()),
        ),
        Cell::both(format!("{es:.1}"), format!("{es:.0}")),
    ]
}
