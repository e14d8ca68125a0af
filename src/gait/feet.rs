//! How the feet move: each foot's swing clearance (how high it lifts) and
//! stance slip (how fast it slides while down), what "a hind leg drags"
//! is read from.

use serde::{Deserialize, Serialize};

use super::FootSample;

/// A stepping foot whose swings clear the ground by less than this
/// (median), m, drags (about half the A1's foot radius, 0.02 m).
pub const DRAG_CLEARANCE: f64 = 0.01;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FootMotion {
    /// Median over each foot's complete swings of its highest point above
    /// its height at lift-off, m (null without a complete swing).
    #[serde(with = "super::nan_as_null")]
    pub swing_clearance: [f64; 4],
    /// Mean horizontal speed of each foot between consecutive samples in
    /// contact, m/s (null when never down twice in a row).
    #[serde(with = "super::nan_as_null")]
    pub stance_slip: [f64; 4],
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// The feet's motion over samples taken every `dt` seconds.
pub fn foot_motion(samples: &[FootSample], dt: f64) -> FootMotion {
    let mut swing_clearance = [f64::NAN; 4];
    let mut stance_slip = [f64::NAN; 4];
    for f in 0..4 {
        let mut clearances = Vec::new();
        // (height at lift-off, highest so far) of the swing under way.
        let mut swing: Option<(f64, f64)> = None;
        let (mut slid, mut down_pairs) = (0.0, 0usize);
        for pair in samples.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            let (pa, pb) = (a.position[f], b.position[f]);
            match (a.contacts[f], b.contacts[f]) {
                (true, false) => swing = Some((pa[2], pb[2])),
                (false, false) => {
                    if let Some((_, top)) = swing.as_mut() {
                        *top = top.max(pb[2]);
                    }
                }
                (false, true) => {
                    if let Some((lift, top)) = swing.take() {
                        clearances.push(top - lift);
                    }
                }
                (true, true) => {
                    slid += (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
                    down_pairs += 1;
                }
            }
        }
        swing_clearance[f] = median(clearances);
        if down_pairs > 0 {
            stance_slip[f] = slid / (down_pairs as f64 * dt);
        }
    }
    FootMotion {
        swing_clearance,
        stance_slip,
    }
}
