//! gaitlab's statistics against the reference implementations, scipy,
//! rliable and statsmodels from the package index
//! (`tests/stats/reference.py`), on fixed inputs. `bash .ci/setup` installs
//! them.

use std::process::Command;

use gaitlab::results::stats;
use serde_json::{json, Value};

#[test]
fn intervals_and_tests_agree_with_scipy_rliable_and_statsmodels() {
    let proportions = [(0, 4), (1, 4), (3, 5), (20, 20), (7, 20), (13, 27)];
    let samples: Vec<Vec<f64>> = vec![
        vec![0.1, 0.5, 0.9, 0.95],
        vec![0.0, 0.0, 0.05, 0.6, 1.0],
        vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0],
        vec![312.5, 1290.0, 845.25, 99.0, 1500.0, 620.0, 1100.5, 43.0],
    ];
    let pairs: Vec<(Vec<f64>, Vec<f64>)> = vec![
        (vec![0.9, 0.8, 1.0, 0.7], vec![0.1, 0.3, 0.2, 0.0]),
        (vec![0.5, 0.5, 0.6], vec![0.5, 0.4, 0.7, 0.5]),
        (vec![1.0, 2.0, 3.0, 4.0, 5.0], vec![2.5, 3.5, 1.5, 0.5, 6.0]),
    ];
    // The last three: Newcombe's (1998) examples (a) and (b), and a 10 of 10
    // against 0 of 10, the verdicts' extreme.
    let tables = [
        (4, 4, 0, 4),
        (2, 5, 0, 4),
        (1, 5, 1, 4),
        (12, 27, 5, 27),
        (56, 70, 48, 80),
        (9, 10, 3, 10),
        (10, 10, 0, 10),
    ];
    let reps = 20_000;
    let inputs = json!({
        "proportions": proportions,
        "samples": samples,
        "pairs": pairs,
        "tables": tables,
        "reps": reps,
    });
    let path = std::env::temp_dir().join(format!("gaitlab-stats-{}.json", std::process::id()));
    std::fs::write(&path, inputs.to_string()).unwrap();
    let out = Command::new("python3")
        .arg("tests/stats/reference.py")
        .arg(&path)
        .output()
        .expect("run python3");
    assert!(
        out.status.success(),
        "reference.py failed (bash .ci/setup installs scipy and rliable): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: Value = serde_json::from_slice(&out.stdout).unwrap();
    let pair = |v: &Value| (v[0].as_f64().unwrap(), v[1].as_f64().unwrap());
    for (i, &(k, n)) in proportions.iter().enumerate() {
        let (lo, hi) = stats::wilson(k, n, stats::Z95);
        let (rlo, rhi) = pair(&r["wilson"][i]);
        assert!(
            (lo - rlo).abs() < 1e-9 && (hi - rhi).abs() < 1e-9,
            "Wilson {k}/{n}: ({lo}, {hi}) vs ({rlo}, {rhi})"
        );
    }
    for (i, x) in samples.iter().enumerate() {
        let m = stats::iqm(x);
        assert!(
            (m - r["iqm"][i].as_f64().unwrap()).abs() < 1e-9,
            "IQM {x:?}"
        );
        // Different random streams: agreement to the Monte Carlo error of
        // the interval's ends (a small share of the sample's range).
        let (lo, hi) = stats::bootstrap_interval(x, stats::iqm, reps, 7);
        let (rlo, rhi) = pair(&r["iqm_interval"][i]);
        let range =
            x.iter().copied().fold(f64::MIN, f64::max) - x.iter().copied().fold(f64::MAX, f64::min);
        let tol = 0.03 * range;
        assert!(
            (lo - rlo).abs() <= tol && (hi - rhi).abs() <= tol,
            "IQM interval {x:?}: ({lo}, {hi}) vs rliable ({rlo}, {rhi})"
        );
    }
    for (i, (x, y)) in pairs.iter().enumerate() {
        let p = stats::probability_of_improvement(x, y);
        assert!(
            (p - r["poi"][i].as_f64().unwrap()).abs() < 1e-12,
            "P(improvement) {x:?} {y:?}"
        );
        let q = stats::permutation_test(x, y, 100_000, 0, 0);
        let rq = r["permutation"][i].as_f64().unwrap();
        assert!(
            (q - rq).abs() < 1e-9,
            "permutation p {x:?} {y:?}: {q} vs scipy {rq}"
        );
    }
    for (i, &(a, n_a, b, n_b)) in tables.iter().enumerate() {
        let p = stats::fisher_exact(a, n_a, b, n_b);
        let rp = r["fisher"][i].as_f64().unwrap();
        assert!(
            (p - rp).abs() < 1e-9,
            "Fisher {a}/{n_a} vs {b}/{n_b}: {p} vs scipy {rp}"
        );
        let (lo, hi) = stats::newcombe_difference(a, n_a, b, n_b, stats::Z95);
        let (rlo, rhi) = pair(&r["newcombe"][i]);
        assert!(
            (lo - rlo).abs() < 1e-9 && (hi - rhi).abs() < 1e-9,
            "Newcombe {a}/{n_a} - {b}/{n_b}: ({lo}, {hi}) vs statsmodels ({rlo}, {rhi})"
        );
    }
    let _ = std::fs::remove_file(path);
}
