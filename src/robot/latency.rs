//! Observation latency as motion_imitation models it (MetaGym's
//! `minitaur.py`): after every simulation substep the robot records its
//! "true observation"; what a sensor reads is that record `latency` seconds
//! ago, linearly blended between the two substeps around it.

use super::MOTORS;
use std::collections::VecDeque;

/// One substep's record (motion_imitation's GetTrueObservation): joint
/// angles and velocities after the substep, the torque applied during it,
/// the base orientation (x, y, z, w) and the base angular velocity in the
/// base frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SubstepObservation {
    pub q: [f64; MOTORS],
    pub qd: [f64; MOTORS],
    pub tau: [f64; MOTORS],
    pub orientation: [f64; 4],
    pub body_rates: [f64; 3],
}

impl SubstepObservation {
    const LEN: usize = 43;

    fn to_array(self) -> [f64; Self::LEN] {
        let mut a = [0.0; Self::LEN];
        a[0..12].copy_from_slice(&self.q);
        a[12..24].copy_from_slice(&self.qd);
        a[24..36].copy_from_slice(&self.tau);
        a[36..40].copy_from_slice(&self.orientation);
        a[40..43].copy_from_slice(&self.body_rates);
        a
    }

    fn from_array(a: &[f64; Self::LEN]) -> Self {
        let mut s = Self::default();
        s.q.copy_from_slice(&a[0..12]);
        s.qd.copy_from_slice(&a[12..24]);
        s.tau.copy_from_slice(&a[24..36]);
        s.orientation.copy_from_slice(&a[36..40]);
        s.body_rates.copy_from_slice(&a[40..43]);
        s
    }
}

/// Bullet3Common's rotation arithmetic in single precision, as pybullet's
/// `invertTransform` and `multiplyTransforms` compute (they go through
/// b3Transform; pybullet's build defines BT_USE_DOUBLE_PRECISION but not
/// B3_USE_DOUBLE_PRECISION, and on Linux b3's scalar code path runs).
mod b3 {
    pub type Matrix = [[f32; 3]; 3];

    /// b3Matrix3x3::setRotation.
    pub fn set_rotation(q: [f32; 4]) -> Matrix {
        let [x, y, z, w] = q;
        let d = x * x + y * y + z * z + w * w;
        let s = 2.0f32 / d;
        let (xs, ys, zs) = (x * s, y * s, z * s);
        let (wx, wy, wz) = (w * xs, w * ys, w * zs);
        let (xx, xy, xz) = (x * xs, x * ys, x * zs);
        let (yy, yz, zz) = (y * ys, y * zs, z * zs);
        [
            [1.0 - (yy + zz), xy - wz, xz + wy],
            [xy + wz, 1.0 - (xx + zz), yz - wx],
            [xz - wy, yz + wx, 1.0 - (xx + yy)],
        ]
    }

    /// b3Matrix3x3::getRotation (scalar branch).
    pub fn get_rotation(m: &Matrix) -> [f32; 4] {
        let trace = m[0][0] + m[1][1] + m[2][2];
        let mut t = [0.0f32; 4];
        if trace > 0.0 {
            let s = (trace + 1.0).sqrt();
            t[3] = s * 0.5;
            let s = 0.5 / s;
            t[0] = (m[2][1] - m[1][2]) * s;
            t[1] = (m[0][2] - m[2][0]) * s;
            t[2] = (m[1][0] - m[0][1]) * s;
        } else {
            let i = if m[0][0] < m[1][1] {
                if m[1][1] < m[2][2] {
                    2
                } else {
                    1
                }
            } else if m[0][0] < m[2][2] {
                2
            } else {
                0
            };
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let s = (m[i][i] - m[j][j] - m[k][k] + 1.0).sqrt();
            t[i] = s * 0.5;
            let s = 0.5 / s;
            t[3] = (m[k][j] - m[j][k]) * s;
            t[j] = (m[j][i] + m[i][j]) * s;
            t[k] = (m[k][i] + m[i][k]) * s;
        }
        t
    }

    pub fn transpose(m: &Matrix) -> Matrix {
        std::array::from_fn(|r| std::array::from_fn(|c| m[c][r]))
    }

    /// b3Vector3::dot.
    pub fn dot(a: &[f32; 3], b: &[f32; 3]) -> f32 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
}

/// minitaur.py's ReceiveObservation orientation: multiplyTransforms of the
/// base orientation (x, y, z, w) with the inverse of the A1's initial
/// orientation, which is the identity, so a single-precision round trip
/// through a rotation matrix.
pub fn pybullet_base_orientation(orientation: [f64; 4]) -> [f64; 4] {
    let m = b3::set_rotation(orientation.map(|v| v as f32));
    b3::get_rotation(&m).map(f64::from)
}

/// minitaur.py's TransformAngularVelocityToLocalFrame: the base angular
/// velocity (world frame) in the base frame of `orientation`, through
/// pybullet's invertTransform and multiplyTransforms (single precision).
pub fn pybullet_body_rates(orientation: [f64; 4], angular_velocity: [f64; 3]) -> [f64; 3] {
    let inverse = b3::get_rotation(&b3::transpose(&b3::set_rotation(
        orientation.map(|v| v as f32),
    )));
    let m = b3::set_rotation(inverse);
    let v = angular_velocity.map(|x| x as f32);
    std::array::from_fn(|r| f64::from(b3::dot(&v, &m[r]) + 0.0))
}

/// The newest records first; motion_imitation keeps 100.
#[derive(Debug, Clone)]
pub struct ObservationHistory {
    records: VecDeque<SubstepObservation>,
    capacity: usize,
    /// Substep, s.
    time_step: f64,
}

impl ObservationHistory {
    pub const CAPACITY: usize = 100;

    pub fn new(time_step: f64) -> Self {
        Self {
            records: VecDeque::with_capacity(Self::CAPACITY),
            capacity: Self::CAPACITY,
            time_step,
        }
    }

    pub fn clear(&mut self) {
        self.records.clear();
    }

    pub fn push(&mut self, record: SubstepObservation) {
        if self.records.len() == self.capacity {
            self.records.pop_back();
        }
        self.records.push_front(record);
    }

    pub fn len(&self) -> usize {
        self.records.len()
    }

    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }

    /// The record `latency` s ago (motion_imitation's
    /// _GetDelayedObservation): the newest for latency <= 0 or a single
    /// record; the oldest when the history is too short; otherwise the
    /// blend (1 - a) h[n] + a h[n + 1], n = floor(latency / dt).
    pub fn delayed(&self, latency: f64) -> Option<SubstepObservation> {
        let newest = *self.records.front()?;
        if latency <= 0.0 || self.records.len() == 1 {
            return Some(newest);
        }
        let n = (latency / self.time_step) as usize;
        if n + 1 >= self.records.len() {
            return self.records.back().copied();
        }
        let alpha = (latency - n as f64 * self.time_step) / self.time_step;
        let (a, b) = (self.records[n].to_array(), self.records[n + 1].to_array());
        let blended: [f64; SubstepObservation::LEN] =
            std::array::from_fn(|i| (1.0 - alpha) * a[i] + alpha * b[i]);
        Some(SubstepObservation::from_array(&blended))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(v: f64) -> SubstepObservation {
        SubstepObservation {
            q: [v; 12],
            ..Default::default()
        }
    }

    #[test]
    fn delay_picks_and_blends_substeps_as_motion_imitation() {
        let mut h = ObservationHistory::new(0.002);
        assert!(h.delayed(0.002).is_none());
        h.push(record(0.0));
        // One record: the newest, whatever the latency.
        assert_eq!(h.delayed(0.01).unwrap().q[0], 0.0);
        for k in 1..=13 {
            h.push(record(k as f64));
        }
        assert_eq!(h.delayed(0.0).unwrap().q[0], 13.0);
        // 0.002 s = one substep ago.
        assert_eq!(h.delayed(0.002).unwrap().q[0], 12.0);
        // 0.003 s: half-way between one and two substeps ago.
        assert!((h.delayed(0.003).unwrap().q[0] - 11.5).abs() < 1e-12);
        // Longer than the history: the oldest record.
        assert_eq!(h.delayed(0.0366).unwrap().q[0], 0.0);
    }

    #[test]
    fn single_precision_rotations_agree_with_double_to_float_accuracy() {
        let (x, y, z) = (0.1f64, -0.2, 0.3);
        let n = (1.0 + x * x + y * y + z * z).sqrt();
        let q = [x / n, y / n, z / n, 1.0 / n];
        let r = pybullet_base_orientation(q);
        for i in 0..4 {
            assert!((r[i] - q[i]).abs() < 1e-6, "{r:?} against {q:?}");
            assert_ne!(r[i], q[i], "rounded to single precision");
        }
        // A rotation about z by 90 degrees takes world x to body -y.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let w = pybullet_body_rates([0.0, 0.0, h, h], [1.0, 0.0, 0.0]);
        assert!(
            w[0].abs() < 1e-6 && (w[1] + 1.0).abs() < 1e-6 && w[2].abs() < 1e-6,
            "{w:?}"
        );
    }

    #[test]
    fn history_keeps_the_newest_hundred() {
        let mut h = ObservationHistory::new(0.002);
        for k in 0..150 {
            h.push(record(k as f64));
        }
        assert_eq!(h.len(), 100);
        assert_eq!(h.delayed(1.0).unwrap().q[0], 50.0);
    }
}
