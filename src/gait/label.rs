//! The gait a rhythm makes. A periodic rhythm in which all four feet step
//! is named by the template its phases lie closest to (each foot within
//! `TEMPLATE_TOLERANCE` of the template's lag behind FR); a periodic one
//! that matches none, in which a foot does not step, or whose feet step at
//! different rates, is `other`.

use serde::{Deserialize, Serialize};

use super::phase_distance;
use super::rhythm::{Rhythm, STEPPING_DUTY_MAX};

/// Largest departure of a foot's phase from its template's, cycles (half
/// the least distance between two templates).
pub const TEMPLATE_TOLERANCE: f64 = 0.125;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Gait {
    /// Diagonal pairs together (FR with RL, FL with RR), half a cycle apart.
    Trot,
    /// Lateral pairs together (FR with RR, FL with RL).
    Pace,
    /// The front pair together, the hind pair half a cycle later.
    Bound,
    /// All four feet together.
    Pronk,
    /// Four beats, each hind foot followed by the fore foot of its side
    /// (LH, LF, RH, RF; Hildebrand's lateral sequence).
    WalkLateral,
    /// Four beats, each hind foot followed by the other side's fore foot
    /// (LH, RF, RH, LF).
    WalkDiagonal,
    /// Periodic, but no template (a gallop, a three-legged gait, feet
    /// stepping at different rates).
    Other,
    /// Stepping without a steady rhythm.
    Irregular,
    /// No foot steps: all stay down.
    Standing,
}

impl Gait {
    /// Every gait, in table order.
    pub const ALL: [Gait; 9] = [
        Gait::Trot,
        Gait::Pace,
        Gait::Bound,
        Gait::Pronk,
        Gait::WalkLateral,
        Gait::WalkDiagonal,
        Gait::Other,
        Gait::Irregular,
        Gait::Standing,
    ];

    /// The name written in tables and CSV files.
    pub fn name(self) -> &'static str {
        match self {
            Gait::Trot => "trot",
            Gait::Pace => "pace",
            Gait::Bound => "bound",
            Gait::Pronk => "pronk",
            Gait::WalkLateral => "walk_lateral",
            Gait::WalkDiagonal => "walk_diagonal",
            Gait::Other => "other",
            Gait::Irregular => "irregular",
            Gait::Standing => "standing",
        }
    }

    /// The gait named `name` (`name`'s inverse).
    pub fn named(name: &str) -> Option<Gait> {
        Gait::ALL.into_iter().find(|g| g.name() == name)
    }

    /// Each foot's lag behind FR (FR, FL, RR, RL), cycles.
    pub fn template(self) -> Option<[f64; 4]> {
        Some(match self {
            Gait::Trot => [0.0, 0.5, 0.5, 0.0],
            Gait::Pace => [0.0, 0.5, 0.0, 0.5],
            Gait::Bound => [0.0, 0.0, 0.5, 0.5],
            Gait::Pronk => [0.0, 0.0, 0.0, 0.0],
            Gait::WalkLateral => [0.0, 0.5, 0.75, 0.25],
            Gait::WalkDiagonal => [0.0, 0.5, 0.25, 0.75],
            _ => return None,
        })
    }

    /// The gait of a rhythm.
    pub fn of(r: &Rhythm) -> Gait {
        let stepping = (0..4).filter(|&f| r.steps(f)).count();
        if stepping == 0 {
            return if r.duty.iter().all(|&d| d > STEPPING_DUTY_MAX) {
                Gait::Standing
            } else {
                Gait::Other
            };
        }
        if !r.is_periodic() {
            return Gait::Irregular;
        }
        if stepping < 4 || !r.feet_share_frequency() {
            return Gait::Other;
        }
        Gait::ALL
            .into_iter()
            .filter_map(|g| {
                let t = g.template()?;
                let worst = (0..4)
                    .map(|f| phase_distance(r.phase[f], t[f]))
                    .fold(0.0, f64::max);
                (worst <= TEMPLATE_TOLERANCE).then_some((worst, g))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map_or(Gait::Other, |(_, g)| g)
    }
}
