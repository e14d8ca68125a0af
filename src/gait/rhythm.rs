//! The rhythm of four contact sequences: one stepping frequency shared by
//! the feet, each foot's duty factor and phase behind FR, and how regular
//! the rhythm is.
//!
//! The frequency is the strongest first harmonic of the stepping feet's
//! contact signals (their powers summed) on a 0.01 Hz grid over
//! `FREQUENCY_RANGE`. The record is then cut into windows of at least 2 s
//! and 3 cycles; in each, the frequency is refined within +-15 % and each
//! foot's first harmonic gives its phase (of the middle of its stance) and
//! its share of the contact signal's variance. A perfectly periodic foot of
//! duty factor d carries 2 sin^2(pi d) / pi^2 of its variance in the first
//! harmonic; the regularity is the measured share over that, averaged over
//! feet and windows (1 for a clockwork gait, near 0 for random stepping).
//! The phases are the circular means over the windows, and their
//! consistency the mean resultant length (1: every window agrees). A
//! rhythm is periodic when its phases hold (consistency at least 0.7) over
//! a regularity floor of 0.2; contact chatter (a foot touching down for
//! one control step mid-swing) lowers the regularity of a steady gait
//! without moving its phases.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The stepping frequency is searched between these, Hz (and below the
/// sampling's Nyquist frequency).
pub const FREQUENCY_RANGE: (f64, f64) = (0.5, 12.0);
/// A foot down longer than this share of the time does not step.
pub const STEPPING_DUTY_MAX: f64 = 0.95;
/// A foot down for less than this share of the time does not step.
pub const STEPPING_DUTY_MIN: f64 = 0.02;
/// Fewest lift-offs of a stepping foot.
pub const STEPPING_SWINGS_MIN: usize = 2;
/// Least phase consistency over the windows of a periodic gait (the
/// phases between the feet hold from window to window).
pub const CONSISTENCY_MIN: f64 = 0.7;
/// Least regularity of a periodic gait analysed in two windows or more:
/// a floor under which no rhythm carries the contacts, however steady its
/// phases (contact chatter, a stray touch, lowers regularity without
/// moving the phases, so the phases decide).
pub const REGULARITY_FLOOR: f64 = 0.2;
/// Least regularity of a periodic gait analysed in one window (too short
/// for the phases to be compared between windows).
pub const REGULARITY_MIN: f64 = 0.5;
/// Grid step of the frequency search, Hz.
const GRID_HZ: f64 = 0.01;
/// A window is at least this long, s, and holds at least `WINDOW_CYCLES`.
const WINDOW_S: f64 = 2.0;
const WINDOW_CYCLES: f64 = 3.0;
/// How far a window's frequency may depart from the record's.
const WINDOW_REFINE: f64 = 0.15;
/// How far a stepping foot's own frequency may depart from the common one
/// for the feet to share a rhythm (a pulse train's first harmonic is its
/// strongest, so a foot's own peak is its stepping rate).
pub const FOOT_FREQUENCY_TOLERANCE: f64 = 0.15;

/// The rhythm of one record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rhythm {
    /// The stepping frequency, Hz (null when no foot steps).
    #[serde(with = "scalar_nan_as_null")]
    pub frequency: f64,
    /// Share of the samples each foot is in contact.
    pub duty: [f64; 4],
    /// Each foot's lag behind FR, cycles in [0, 1) (a trot: FL 0.5, RR 0.5,
    /// RL 0), of the middle of its stance; null for a foot that does not
    /// step, and for all when FR does not.
    #[serde(with = "super::nan_as_null")]
    pub phase: [f64; 4],
    /// Lift-offs of each foot.
    pub swings: [usize; 4],
    /// The first harmonic's share of the stepping feet's variance over a
    /// periodic foot's (null when no foot steps).
    #[serde(with = "scalar_nan_as_null")]
    pub regularity: f64,
    /// The phases' mean resultant length over the windows, the least of the
    /// stepping feet's (null when fewer than two feet step).
    #[serde(with = "scalar_nan_as_null")]
    pub phase_consistency: f64,
    /// Windows analysed (0 when no foot steps).
    pub windows: usize,
    /// Each stepping foot's own stepping frequency, Hz (null for a foot
    /// that does not step).
    #[serde(with = "super::nan_as_null")]
    pub foot_frequency: [f64; 4],
}

impl Rhythm {
    /// Whether foot `f` steps: it lifts off at least twice and is neither
    /// always down nor always up.
    pub fn steps(&self, f: usize) -> bool {
        self.swings[f] >= STEPPING_SWINGS_MIN
            && self.duty[f] >= STEPPING_DUTY_MIN
            && self.duty[f] <= STEPPING_DUTY_MAX
    }

    /// Whether every stepping foot steps at the common frequency (within
    /// `FOOT_FREQUENCY_TOLERANCE`).
    pub fn feet_share_frequency(&self) -> bool {
        (0..4).filter(|&f| self.steps(f)).all(|f| {
            (self.foot_frequency[f] - self.frequency).abs()
                <= FOOT_FREQUENCY_TOLERANCE * self.frequency
        })
    }

    /// A periodic rhythm: with phases that hold from window to window and
    /// a regularity above the floor; from one window, regular.
    pub fn is_periodic(&self) -> bool {
        if self.windows >= 2 {
            self.regularity >= REGULARITY_FLOOR
                && (self.phase_consistency.is_nan() || self.phase_consistency >= CONSISTENCY_MIN)
        } else {
            self.regularity >= REGULARITY_MIN
        }
    }
}

/// The complex first harmonic at `f` Hz of each signal (all of one length).
fn harmonics(signals: &[Vec<f64>], dt: f64, f: f64) -> Vec<(f64, f64)> {
    let w = 2.0 * PI * f * dt;
    let (c, s) = (w.cos(), -w.sin());
    let (mut zr, mut zi) = (1.0, 0.0);
    let mut out = vec![(0.0, 0.0); signals.len()];
    for k in 0..signals.first().map_or(0, Vec::len) {
        for (acc, sig) in out.iter_mut().zip(signals) {
            acc.0 += sig[k] * zr;
            acc.1 += sig[k] * zi;
        }
        (zr, zi) = (zr * c - zi * s, zr * s + zi * c);
    }
    out
}

/// The grid frequency in [lo, hi] where the signals' summed power peaks.
fn peak(signals: &[Vec<f64>], dt: f64, lo: f64, hi: f64) -> f64 {
    let steps = ((hi - lo) / GRID_HZ).floor().max(0.0) as usize;
    (0..=steps)
        .map(|i| lo + i as f64 * GRID_HZ)
        .map(|f| {
            let p: f64 = harmonics(signals, dt, f)
                .iter()
                .map(|(re, im)| re * re + im * im)
                .sum();
            (p, f)
        })
        .fold(
            (f64::NEG_INFINITY, lo),
            |best, x| if x.0 > best.0 { x } else { best },
        )
        .1
}

fn zero_mean(c: &[bool]) -> (Vec<f64>, f64) {
    let duty = c.iter().filter(|&&x| x).count() as f64 / c.len().max(1) as f64;
    (
        c.iter().map(|&x| f64::from(u8::from(x)) - duty).collect(),
        duty,
    )
}

/// The rhythm of contact samples taken every `dt` seconds.
pub fn rhythm(contacts: &[[bool; 4]], dt: f64) -> Rhythm {
    let n = contacts.len();
    let foot = |f: usize| -> Vec<bool> { contacts.iter().map(|c| c[f]).collect() };
    let duty: [f64; 4] = std::array::from_fn(|f| zero_mean(&foot(f)).1);
    let swings: [usize; 4] =
        std::array::from_fn(|f| contacts.windows(2).filter(|w| w[0][f] && !w[1][f]).count());
    let mut out = Rhythm {
        frequency: f64::NAN,
        duty,
        phase: [f64::NAN; 4],
        swings,
        regularity: f64::NAN,
        phase_consistency: f64::NAN,
        windows: 0,
        foot_frequency: [f64::NAN; 4],
    };
    let stepping: Vec<usize> = (0..4).filter(|&f| out.steps(f)).collect();
    if stepping.is_empty() || n < 4 {
        return out;
    }
    let nyquist = 0.5 / dt;
    let (lo, hi) = (FREQUENCY_RANGE.0, FREQUENCY_RANGE.1.min(0.98 * nyquist));
    let signals: Vec<Vec<f64>> = stepping.iter().map(|&f| zero_mean(&foot(f)).0).collect();
    let frequency = peak(&signals, dt, lo, hi);
    out.frequency = frequency;
    for (&f, signal) in stepping.iter().zip(&signals) {
        out.foot_frequency[f] = peak(std::slice::from_ref(signal), dt, lo, hi);
    }

    let window =
        ((WINDOW_S / dt).ceil() as usize).max((WINDOW_CYCLES / (frequency * dt)).ceil() as usize);
    let count = (n / window).max(1);
    out.windows = count;
    let mut regularity = 0.0;
    // Per stepping foot: the sum of its unit phase vectors behind the
    // reference (FR when it steps, else the first stepping foot).
    let mut vectors = vec![(0.0, 0.0); stepping.len()];
    for w in 0..count {
        let range = w * n / count..(w + 1) * n / count;
        let (share, h) = window_fit(&contacts[range], &stepping, dt, frequency, (lo, hi));
        regularity += share / stepping.len() as f64;
        let angle = |(re, im): (f64, f64)| im.atan2(re);
        let reference = angle(h[0]);
        for (v, &hf) in vectors.iter_mut().zip(&h) {
            let lag = reference - angle(hf);
            v.0 += lag.cos();
            v.1 += lag.sin();
        }
    }
    out.regularity = regularity / count as f64;
    if stepping.len() >= 2 {
        out.phase_consistency = vectors[1..]
            .iter()
            .map(|(x, y)| (x * x + y * y).sqrt() / count as f64)
            .fold(f64::INFINITY, f64::min);
    }
    if stepping[0] == 0 {
        for (&f, (x, y)) in stepping.iter().zip(&vectors) {
            out.phase[f] = (y.atan2(*x) / (2.0 * PI)).rem_euclid(1.0);
        }
        // FR's own lag is 0 by definition (not a rounding residue).
        out.phase[0] = 0.0;
    }
    out
}

/// One window of the contacts: the stepping feet's fundamental at the
/// window's own frequency (refined around `frequency` within `band`), as
/// (re, im) per foot, and the summed share of each foot's power it carries.
fn window_fit(
    contacts: &[[bool; 4]],
    stepping: &[usize],
    dt: f64,
    frequency: f64,
    (lo, hi): (f64, f64),
) -> (f64, Vec<(f64, f64)>) {
    let parts: Vec<(Vec<f64>, f64)> = stepping
        .iter()
        .map(|&f| zero_mean(&contacts.iter().map(|c| c[f]).collect::<Vec<bool>>()))
        .collect();
    let signals: Vec<Vec<f64>> = parts.iter().map(|p| p.0.clone()).collect();
    let f_w = peak(
        &signals,
        dt,
        (frequency * (1.0 - WINDOW_REFINE)).max(lo),
        (frequency * (1.0 + WINDOW_REFINE)).min(hi),
    );
    let m = contacts.len() as f64;
    let h = harmonics(&signals, dt, f_w);
    let mut share = 0.0;
    for ((re, im), (_, d)) in h.iter().zip(&parts) {
        let amplitude = 2.0 * (re * re + im * im).sqrt() / m;
        let periodic = 2.0 * (PI * d).sin().powi(2) / (PI * PI);
        if periodic > 1e-12 {
            share += (amplitude * amplitude / 2.0 / periodic).min(1.0);
        }
    }
    (share, h)
}

/// A scalar NaN written as null and read back as NaN.
mod scalar_nan_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        v.is_finite().then_some(*v).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}
