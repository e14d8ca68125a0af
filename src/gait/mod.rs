//! Gait from foot contacts, as locomotion papers read it (Hildebrand's duty
//! factors and relative phases): per episode, the stepping frequency, each
//! foot's duty factor and phase, how regular the rhythm is, a gait label,
//! and what "a hind leg drags" needs (swing clearance, stance slip).
//!
//! - `rhythm`: the common stepping frequency, the duty factors, the phases
//!   and the regularity, from the four contact sequences;
//! - `label`: the gait those make (trot, pace, bound, pronk, the two walks,
//!   other, irregular, standing);
//! - `feet`: each foot's swing clearance and stance slip from its world
//!   positions.
//!
//! The analysis reads only contacts and foot positions, so it applies to
//! any recorded episode of any robot with four feet in FR, FL, RR, RL order.

mod feet;
mod label;
mod rhythm;

pub use feet::{foot_motion, FootMotion, DRAG_CLEARANCE};
pub use label::{Gait, TEMPLATE_TOLERANCE};
pub use rhythm::{
    rhythm, Rhythm, CONSISTENCY_MIN, FREQUENCY_RANGE, REGULARITY_FLOOR, REGULARITY_MIN,
    STEPPING_DUTY_MAX,
};

use serde::{Deserialize, Serialize};

/// Foot order of every per-foot array: front right, front left, rear right,
/// rear left.
pub const FEET: [&str; 4] = ["FR", "FL", "RR", "RL"];
/// Seconds skipped at the start of an episode (the first steps from the
/// standing pose).
pub const SETTLE_S: f64 = 1.0;
/// Least analysed duration, s.
pub const MIN_DURATION_S: f64 = 2.0;

/// One sample of an episode: the feet's contacts after a control step and
/// their world positions, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootSample {
    pub contacts: [bool; 4],
    pub position: [[f64; 3]; 4],
}

/// The gait of one episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaitAnalysis {
    pub gait: Gait,
    #[serde(flatten)]
    pub rhythm: Rhythm,
    #[serde(flatten)]
    pub feet: FootMotion,
    /// A hind foot (RR or RL) drags: it never leaves the ground while
    /// another foot steps, or its swings clear the ground by less than
    /// `DRAG_CLEARANCE` (median).
    pub hind_drag: bool,
}

impl GaitAnalysis {
    pub fn is_trot(&self) -> bool {
        self.gait == Gait::Trot
    }
}

/// Where the analysed part of an episode of `len` samples `dt` seconds
/// apart begins (after `SETTLE_S`); None when less than `MIN_DURATION_S`
/// is left after it.
fn settled(len: usize, dt: f64) -> Option<usize> {
    let skip = (SETTLE_S / dt).ceil() as usize;
    (len >= skip + (MIN_DURATION_S / dt).ceil() as usize).then_some(skip)
}

/// The rhythm of an episode's contacts alone, as `analyse` reads them
/// (from `SETTLE_S` on); None when it is too short.
pub fn episode_rhythm(contacts: &[[bool; 4]], dt: f64) -> Option<Rhythm> {
    Some(rhythm(&contacts[settled(contacts.len(), dt)?..], dt))
}

/// The gait of an episode sampled every `dt` seconds, from `SETTLE_S` on;
/// `None` when less than `MIN_DURATION_S` is left after it.
pub fn analyse(samples: &[FootSample], dt: f64) -> Option<GaitAnalysis> {
    let samples = &samples[settled(samples.len(), dt)?..];
    let contacts: Vec<[bool; 4]> = samples.iter().map(|s| s.contacts).collect();
    let rhythm = rhythm(&contacts, dt);
    let feet = foot_motion(samples, dt);
    let gait = Gait::of(&rhythm);
    let hind_drag = [2, 3].iter().any(|&f| {
        let others_step = (0..4).any(|g| g != f && rhythm.steps(g));
        let never_up = rhythm.duty[f] > STEPPING_DUTY_MAX && others_step;
        let scuffs = rhythm.steps(f) && feet.swing_clearance[f] < DRAG_CLEARANCE;
        never_up || scuffs
    });
    Some(GaitAnalysis {
        gait,
        rhythm,
        feet,
        hind_drag,
    })
}

/// JSON has no NaN: a missing value is written as null and read back as NaN.
pub(crate) mod nan_as_null {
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

#[cfg(test)]
mod synthetic;
