//! The classifier on labelled synthetic episodes: each gait drawn from its
//! definition (every foot down while sin(2 pi (f t - lag)) > cos(pi duty))
//! at the control period of the paper's env (0.026 s, 600 steps), across
//! the whole frequency range, clean and with a drifting frequency and
//! flickering contacts; random stepping; standing.

use super::*;
use rand::{Rng, SeedableRng};

const DT: f64 = 0.026;
const STEPS: usize = 600;
const SWING_HEIGHT: f64 = 0.06;
const FOOT_RADIUS: f64 = 0.02;

/// An episode of gait `lags` at `freq` Hz with duty factors `duty`; the
/// frequency drifts by `drift` (a share, slowly, over the episode) and each
/// contact sample is flipped with probability `flip`.
fn episode(freq: f64, lags: [f64; 4], duty: [f64; 4], drift: f64, flip: f64) -> Vec<FootSample> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut cycle = 0.0;
    (0..STEPS)
        .map(|k| {
            let t = k as f64 * DT;
            let f = freq * (1.0 + drift * (2.0 * PI * t / (STEPS as f64 * DT)).sin());
            cycle += f * DT;
            let contacts: [bool; 4] = std::array::from_fn(|i| {
                let down = (2.0 * PI * (cycle - lags[i])).sin() > (PI * duty[i]).cos();
                down != (rng.gen::<f64>() < flip)
            });
            let position = std::array::from_fn(|i| {
                let z = if contacts[i] {
                    FOOT_RADIUS
                } else {
                    FOOT_RADIUS + SWING_HEIGHT
                };
                [0.0, 0.0, z]
            });
            FootSample { contacts, position }
        })
        .collect()
}

use std::f64::consts::PI;

const FREQUENCIES: [f64; 11] = [0.5, 0.8, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 12.0];

fn periodic_gaits() -> [(Gait, [f64; 4]); 6] {
    [
        (Gait::Trot, [0.5; 4]),
        (Gait::Pace, [0.5; 4]),
        (Gait::Bound, [0.4; 4]),
        (Gait::Pronk, [0.3; 4]),
        (Gait::WalkLateral, [0.75; 4]),
        (Gait::WalkDiagonal, [0.75; 4]),
    ]
}

#[test]
fn every_periodic_gait_is_named_across_the_frequency_range() {
    for (gait, duty) in periodic_gaits() {
        let lags = gait.template().unwrap();
        for f in FREQUENCIES {
            let a = analyse(&episode(f, lags, duty, 0.0, 0.0), DT).unwrap();
            assert_eq!(a.gait, gait, "{} at {f} Hz: {a:?}", gait.name());
            assert!(
                (a.rhythm.frequency - f).abs() <= 0.02 * f + 0.02,
                "{} at {f} Hz: {a:?}",
                gait.name()
            );
            for i in 0..4 {
                assert!((a.rhythm.duty[i] - duty[i]).abs() < 0.06, "{a:?}");
                assert!(phase_distance(a.rhythm.phase[i], lags[i]) < 0.05, "{a:?}");
            }
            assert!(
                a.rhythm.regularity > 0.8,
                "{} at {f} Hz: {a:?}",
                gait.name()
            );
            assert!(!a.hind_drag, "{a:?}");
        }
    }
}

#[test]
fn a_drifting_frequency_and_flickering_contacts_keep_the_label() {
    // 5 % frequency drift and 1 % of the contact samples flipped, up to
    // 6 Hz (above it a cycle is under seven samples, and one flipped
    // sample is a step of its own).
    for (gait, duty) in periodic_gaits() {
        let lags = gait.template().unwrap();
        for f in FREQUENCIES.into_iter().filter(|&f| f <= 6.0) {
            let a = analyse(&episode(f, lags, duty, 0.05, 0.01), DT).unwrap();
            assert_eq!(a.gait, gait, "{} at {f} Hz: {a:?}", gait.name());
        }
    }
}

#[test]
fn a_trot_whose_hind_feet_chatter_is_still_a_trot() {
    // RR and RL touch down for one control step in 15 % of their swing
    // samples (as Bullet's stiff contacts do): the phases hold, so the gait
    // stays a trot, up to 8 Hz.
    let lags = Gait::Trot.template().unwrap();
    for f in [1.0, 2.0, 4.0, 5.0, 8.0] {
        let mut samples = episode(f, lags, [0.5; 4], 0.02, 0.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for k in 1..samples.len() - 1 {
            for foot in [2, 3] {
                let swing = !samples[k - 1].contacts[foot] && !samples[k + 1].contacts[foot];
                if swing && rng.gen::<f64>() < 0.15 {
                    samples[k].contacts[foot] = true;
                }
            }
        }
        let a = analyse(&samples, DT).unwrap();
        assert_eq!(a.gait, Gait::Trot, "{f} Hz: {a:?}");
    }
}

#[test]
fn feet_stepping_at_different_rates_are_not_a_trot() {
    // The fore feet at 2 Hz, the hind feet at 6 Hz, each pair in a trot's
    // phases at its own rate: the 6 Hz harmonic of the fore feet must not
    // make it one gait.
    let fore = episode(2.0, [0.0, 0.5, 0.5, 0.0], [0.6; 4], 0.0, 0.0);
    let hind = episode(6.0, [0.0, 0.5, 0.5, 0.0], [0.5; 4], 0.0, 0.0);
    let samples: Vec<FootSample> = fore
        .iter()
        .zip(&hind)
        .map(|(a, b)| {
            let mut s = *a;
            s.contacts[2] = b.contacts[2];
            s.contacts[3] = b.contacts[3];
            s.position[2] = b.position[2];
            s.position[3] = b.position[3];
            s
        })
        .collect();
    let a = analyse(&samples, DT).unwrap();
    assert_eq!(a.gait, Gait::Other, "{a:?}");
    assert!((a.rhythm.foot_frequency[0] - 2.0).abs() < 0.05, "{a:?}");
    assert!((a.rhythm.foot_frequency[2] - 6.0).abs() < 0.1, "{a:?}");
}

#[test]
fn a_trot_with_the_pairs_a_quarter_cycle_off_is_not_a_trot() {
    // FL and RR 0.3 cycle behind FR instead of 0.5: no template fits.
    let a = analyse(&episode(3.0, [0.0, 0.3, 0.3, 0.0], [0.5; 4], 0.0, 0.0), DT).unwrap();
    assert_eq!(a.gait, Gait::Other, "{a:?}");
}

#[test]
fn random_stepping_is_irregular() {
    for seed in 0..10 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        // Each foot alternates stance and swing of random lengths, 0.08-0.5 s.
        let mut state = [true; 4];
        let mut left: [usize; 4] = std::array::from_fn(|_| rng.gen_range(3..20));
        let samples: Vec<FootSample> = (0..STEPS)
            .map(|k| {
                for f in 0..4 {
                    if left[f] == 0 {
                        state[f] = !state[f];
                        left[f] = rng.gen_range(3..20);
                    }
                    left[f] -= 1;
                }
                let position = std::array::from_fn(|f| {
                    [0.01 * k as f64, 0.0, if state[f] { 0.02 } else { 0.08 }]
                });
                FootSample {
                    contacts: state,
                    position,
                }
            })
            .collect();
        let a = analyse(&samples, DT).unwrap();
        assert_eq!(a.gait, Gait::Irregular, "seed {seed}: {a:?}");
    }
}

#[test]
fn standing_is_standing_even_with_a_twitch() {
    let mut samples = episode(2.0, [0.0; 4], [1.0; 4], 0.0, 0.0);
    let a = analyse(&samples, DT).unwrap();
    assert_eq!(a.gait, Gait::Standing, "{a:?}");
    assert!(a.rhythm.frequency.is_nan() && !a.hind_drag);
    // FL lifted for one sample three times: still standing.
    for k in [100, 300, 500] {
        samples[k].contacts[1] = false;
    }
    assert_eq!(analyse(&samples, DT).unwrap().gait, Gait::Standing);
}

#[test]
fn a_hind_foot_that_never_lifts_or_scuffs_drags() {
    // RL always down while the others trot: a three-legged gait, dragging.
    let lags = Gait::Trot.template().unwrap();
    let a = analyse(&episode(2.0, lags, [0.5, 0.5, 0.5, 1.0], 0.0, 0.0), DT).unwrap();
    assert!(a.hind_drag && a.gait == Gait::Other, "{a:?}");
    assert!(a.rhythm.phase[3].is_nan());
    // RR steps but lifts 4 mm and slides 0.5 m/s while down: it drags too,
    // though the contacts are a trot's.
    let mut samples = episode(2.0, lags, [0.5; 4], 0.0, 0.0);
    for (k, s) in samples.iter_mut().enumerate() {
        s.position[2] = [
            0.5 * k as f64 * DT,
            0.0,
            FOOT_RADIUS + if s.contacts[2] { 0.0 } else { 0.004 },
        ];
    }
    let a = analyse(&samples, DT).unwrap();
    assert!(a.is_trot() && a.hind_drag, "{a:?}");
    assert!((a.feet.swing_clearance[2] - 0.004).abs() < 1e-12, "{a:?}");
    assert!((a.feet.stance_slip[2] - 0.5).abs() < 1e-9, "{a:?}");
    assert!(
        (a.feet.swing_clearance[0] - SWING_HEIGHT).abs() < 1e-12,
        "{a:?}"
    );
    // A missing value survives a round trip through JSON.
    let json = serde_json::to_string(&a).unwrap();
    let back: GaitAnalysis = serde_json::from_str(&json).unwrap();
    assert_eq!(back.gait, a.gait);
    assert_eq!(back.rhythm.duty, a.rhythm.duty);
}

#[test]
fn too_short_an_episode_has_no_gait() {
    let samples = episode(2.0, [0.0; 4], [0.5; 4], 0.0, 0.0);
    assert!(analyse(&samples[..100], DT).is_none());
    for g in Gait::ALL {
        assert_eq!(Gait::named(g.name()), Some(g));
    }
}
