//! Gait metrics from foot contacts: the duty factor of each foot and each
//! foot's phase relative to the front-right one. A trot moves the diagonal
//! pairs together (FR with RL, FL with RR) half a cycle apart; a foot that
//! never leaves the ground is dragged (the paper says a hind leg of SAC's
//! gait drags).

use serde::{Deserialize, Serialize};

use super::evaluation::EvalStep;

/// Foot order of the records: front right, front left, rear right, rear left.
pub const FEET: [&str; 4] = ["FR", "FL", "RR", "RL"];
/// Seconds skipped at the start (the first steps from the standing pose).
pub const SETTLE_S: f64 = 1.0;
/// Least analysed duration, s.
pub const MIN_DURATION_S: f64 = 2.0;
/// The contact rhythm is searched between these frequencies, Hz.
pub const FREQUENCY_RANGE: (f64, f64) = (0.5, 6.0);
/// A foot in contact at least this share of the time is dragged.
pub const DRAG_DUTY: f64 = 0.95;
/// Largest departure of a pair's phase from a trot's, cycles.
pub const TROT_TOLERANCE: f64 = 0.125;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaitMetrics {
    /// Share of the analysed steps each foot is in contact.
    pub duty: [f64; 4],
    /// Each foot's lag behind FR, cycles in [0, 1) (a trot: FL 0.5, RR 0.5,
    /// RL 0); NaN for a foot without a rhythm (always or never down),
    /// stored as null.
    #[serde(with = "nan_as_null")]
    pub phase: [f64; 4],
    /// FR's stepping frequency, Hz.
    pub frequency: f64,
    pub trot: bool,
    /// A hind foot (RR or RL) is dragged: down at least `DRAG_DUTY` of the
    /// time while another foot steps.
    pub hind_drag: bool,
}

/// JSON has no NaN: a missing phase is written as null and read back as NaN.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64; 4], s: S) -> Result<S::Ok, S::Error> {
        v.map(|x| x.is_finite().then_some(x)).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 4], D::Error> {
        Ok(<[Option<f64>; 4]>::deserialize(d)?.map(|x| x.unwrap_or(f64::NAN)))
    }
}

/// Circular distance of two phases, cycles in [0, 0.5].
pub fn phase_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

/// The complex first harmonic of a zero-mean signal at `f` Hz.
fn harmonic(signal: &[f64], dt: f64, f: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * f * dt;
    signal
        .iter()
        .enumerate()
        .fold((0.0, 0.0), |(re, im), (k, &x)| {
            let a = w * k as f64;
            (re + x * a.cos(), im - x * a.sin())
        })
}

/// The metrics of one episode's steps (control period `dt`), `None` when
/// too little of it is left after the settling time.
pub fn gait_metrics(steps: &[EvalStep], dt: f64) -> Option<GaitMetrics> {
    let skip = (SETTLE_S / dt).ceil() as usize;
    if steps.len() < skip + (MIN_DURATION_S / dt).ceil() as usize {
        return None;
    }
    let steps = &steps[skip..];
    let n = steps.len() as f64;
    let signals: Vec<Vec<f64>> = (0..4)
        .map(|f| {
            let c: Vec<f64> = steps
                .iter()
                .map(|s| if s.contacts[f] { 1.0 } else { 0.0 })
                .collect();
            let mean = c.iter().sum::<f64>() / n;
            c.iter().map(|x| x - mean).collect()
        })
        .collect();
    let duty: [f64; 4] =
        std::array::from_fn(|f| steps.iter().filter(|s| s.contacts[f]).count() as f64 / n);
    // FR's frequency: the strongest harmonic on a 0.01 Hz grid.
    let (lo, hi) = FREQUENCY_RANGE;
    let mut best = (0.0, lo);
    let mut f = lo;
    while f <= hi + 1e-9 {
        let (re, im) = harmonic(&signals[0], dt, f);
        let power = re * re + im * im;
        if power > best.0 {
            best = (power, f);
        }
        f += 0.01;
    }
    let frequency = best.1;
    let angle = |sig: &[f64]| -> Option<f64> {
        let (re, im) = harmonic(sig, dt, frequency);
        // A rhythm: an amplitude of at least a tenth of a full on/off wave's.
        let amplitude = 2.0 * (re * re + im * im).sqrt() / n;
        (amplitude > 0.1 * 2.0 / std::f64::consts::PI)
            .then(|| im.atan2(re) / (2.0 * std::f64::consts::PI))
    };
    let reference = angle(&signals[0]);
    let phase: [f64; 4] = std::array::from_fn(|f| match (reference, angle(&signals[f])) {
        (Some(r), Some(a)) => (r - a).rem_euclid(1.0),
        _ => f64::NAN,
    });
    let near = |p: f64, target: f64| p.is_finite() && phase_distance(p, target) <= TROT_TOLERANCE;
    // Dragged while another foot steps (all four down is standing).
    let hind_drag =
        (duty[2] >= DRAG_DUTY || duty[3] >= DRAG_DUTY) && duty.iter().any(|&d| d < DRAG_DUTY);
    let trot = near(phase[1], 0.5)
        && near(phase[2], 0.5)
        && near(phase[3], 0.0)
        && duty.iter().all(|&d| d > 0.05 && d < DRAG_DUTY);
    Some(GaitMetrics {
        duty,
        phase,
        frequency,
        trot,
        hind_drag,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steps whose foot f is down while sin(2 pi (freq t - lag_f)) > cut.
    fn synthetic(freq: f64, lags: [f64; 4], cut: [f64; 4], dt: f64, n: usize) -> Vec<EvalStep> {
        (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                EvalStep {
                    t,
                    base: [0.0; 3],
                    rpy: [0.0; 3],
                    rates: [0.0; 3],
                    feet_body: [[0.0; 3]; 4],
                    feet_world: [[0.0; 3]; 4],
                    contacts: std::array::from_fn(|f| {
                        (2.0 * std::f64::consts::PI * (freq * t - lags[f])).sin() > cut[f]
                    }),
                }
            })
            .collect()
    }

    #[test]
    fn a_trot_is_a_trot_and_a_pace_is_not() {
        let dt = 0.026;
        let trot = synthetic(2.0, [0.0, 0.5, 0.5, 0.0], [0.0; 4], dt, 600);
        let m = gait_metrics(&trot, dt).unwrap();
        assert!((m.frequency - 2.0).abs() < 0.02, "{m:?}");
        assert!(m.trot && !m.hind_drag, "{m:?}");
        for (f, want) in [(1, 0.5), (2, 0.5), (3, 0.0)] {
            assert!(phase_distance(m.phase[f], want) < 0.03, "{} {m:?}", FEET[f]);
        }
        assert!(m.duty.iter().all(|d| (d - 0.5).abs() < 0.03), "{m:?}");
        // A pace (same-side pairs together) and a lag of a quarter cycle.
        let pace = synthetic(2.0, [0.0, 0.5, 0.0, 0.5], [0.0; 4], dt, 600);
        assert!(!gait_metrics(&pace, dt).unwrap().trot);
        let lagging = synthetic(1.5, [0.0, 0.25, 0.5, 0.75], [0.0; 4], dt, 600);
        let m = gait_metrics(&lagging, dt).unwrap();
        assert!(phase_distance(m.phase[1], 0.25) < 0.03, "{m:?}");
        assert!(!m.trot);
    }

    #[test]
    fn a_foot_always_down_is_dragged_and_has_no_phase() {
        let dt = 0.026;
        // RL always down (cut below -1), the others trotting.
        let steps = synthetic(2.0, [0.0, 0.5, 0.5, 0.0], [0.0, 0.0, 0.0, -2.0], dt, 600);
        let m = gait_metrics(&steps, dt).unwrap();
        assert!(m.hind_drag && !m.trot, "{m:?}");
        assert_eq!(m.duty[3], 1.0);
        assert!(m.phase[3].is_nan());
        // All four down is standing, not dragging.
        let standing = synthetic(2.0, [0.0; 4], [-2.0; 4], dt, 600);
        let m = gait_metrics(&standing, dt).unwrap();
        assert!(!m.hind_drag && !m.trot && m.duty == [1.0; 4], "{m:?}");
        let m = gait_metrics(&steps, dt).unwrap();
        // A missing phase survives a round trip through JSON.
        let back: GaitMetrics = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        assert!(back.phase[3].is_nan() && back.duty == m.duty);
        // Too short an episode has no metrics.
        assert!(gait_metrics(&steps[..100], dt).is_none());
    }
}
