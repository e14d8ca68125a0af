//! The arms an experiment can run: each registered learner, alone, on the
//! fixed generator, or with the ES (`experiment::Algorithm`).

use serde::{Deserialize, Serialize};

/// How an arm uses the foot-trajectory generator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FtgUse {
    /// The learner alone.
    None,
    /// The default FTG, never optimised.
    Fixed,
    /// The FTG optimised by ES phases (EEPPO; ETG-RL's SAC-ETG).
    Es,
    /// ES phases whose candidates run on the current stochastic policy and
    /// whose winning episode joins the learner's next update (on-policy
    /// learners only).
    EsReuse,
}

/// An arm of an experiment, as named in experiment files: a registered
/// learner (`rl::learner::LEARNERS`) and how it uses the FTG. Every learner
/// of kind K has the arms `K`, `K_fixed_ftg`, `K_etg` and, when on-policy,
/// `K_etg_reuse`; PPO's carry the paper's names: `ppo`, `ppo_fixed_ftg`,
/// `eeppo` (the paper's EEPPO: FTG + ES phases + residual PPO) and
/// `eeppo_reuse`. The paper's baseline is `sac`; ETG-RL's method `sac_etg`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Algorithm {
    /// Position in [`Algorithm::all`] (the order of a sorted list).
    index: usize,
    name: &'static str,
    learner: &'static str,
    ftg: FtgUse,
}

static ALGORITHMS: std::sync::LazyLock<Vec<Algorithm>> = std::sync::LazyLock::new(|| {
    let mut arms = Vec::new();
    for r in crate::rl::learner::LEARNERS {
        let k = r.kind;
        let named: Vec<(String, FtgUse)> = if k == "ppo" {
            vec![
                ("eeppo".into(), FtgUse::Es),
                ("eeppo_reuse".into(), FtgUse::EsReuse),
                ("ppo".into(), FtgUse::None),
                ("ppo_fixed_ftg".into(), FtgUse::Fixed),
            ]
        } else {
            let mut v = vec![
                (k.to_string(), FtgUse::None),
                (format!("{k}_fixed_ftg"), FtgUse::Fixed),
                (format!("{k}_etg"), FtgUse::Es),
            ];
            if r.on_policy {
                v.push((format!("{k}_etg_reuse"), FtgUse::EsReuse));
            }
            v
        };
        for (name, ftg) in named {
            arms.push(Algorithm {
                index: arms.len(),
                // Built once per process, for the registry's lifetime.
                name: Box::leak(name.into_boxed_str()),
                learner: k,
                ftg,
            });
        }
    }
    arms
});

impl Algorithm {
    /// Every arm of every registered learner.
    pub fn all() -> &'static [Algorithm] {
        &ALGORITHMS
    }

    /// The arm of that name, if gaitlab has it.
    pub fn named(name: &str) -> Option<Algorithm> {
        Self::all().iter().copied().find(|a| a.name == name)
    }

    pub fn name(&self) -> &'static str {
        self.name
    }

    /// The learner this arm trains.
    pub fn learner(&self) -> &'static crate::rl::learner::Registration {
        crate::rl::learner::registration(self.learner).expect("arms are built from the registry")
    }

    pub fn ftg(&self) -> FtgUse {
        self.ftg
    }

    pub fn uses_ftg(&self) -> bool {
        self.ftg != FtgUse::None
    }

    pub fn uses_es(&self) -> bool {
        matches!(self.ftg, FtgUse::Es | FtgUse::EsReuse)
    }

    /// The ES's episodes feed the learner (eeppo_reuse).
    pub fn reuses_es_experience(&self) -> bool {
        self.ftg == FtgUse::EsReuse
    }
}

impl Serialize for Algorithm {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name)
    }
}

impl<'de> Deserialize<'de> for Algorithm {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Algorithm::named(&name).ok_or_else(|| {
            let names: Vec<&str> = Algorithm::all().iter().map(|a| a.name).collect();
            serde::de::Error::custom(format!(
                "unknown algorithm '{name}' (gaitlab has: {})",
                names.join(", ")
            ))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_registered_learner_has_its_arms() {
        for r in crate::rl::learner::LEARNERS {
            let arms: Vec<&Algorithm> = Algorithm::all()
                .iter()
                .filter(|a| a.learner().kind == r.kind)
                .collect();
            let uses: Vec<FtgUse> = arms.iter().map(|a| a.ftg()).collect();
            for needed in [FtgUse::None, FtgUse::Fixed, FtgUse::Es] {
                assert!(uses.contains(&needed), "{}: no {needed:?} arm", r.kind);
            }
            // Only an on-policy learner can learn from the ES's episodes.
            assert_eq!(uses.contains(&FtgUse::EsReuse), r.on_policy, "{}", r.kind);
        }
        let names: Vec<&str> = Algorithm::all().iter().map(|a| a.name()).collect();
        for paper in [
            "ppo",
            "ppo_fixed_ftg",
            "eeppo",
            "eeppo_reuse",
            "sac",
            "sac_etg",
        ] {
            assert!(names.contains(&paper), "{paper}");
        }
        let eeppo = Algorithm::named("eeppo").unwrap();
        assert_eq!((eeppo.learner().kind, eeppo.ftg()), ("ppo", FtgUse::Es));
        let sac_fixed = Algorithm::named("sac_fixed_ftg").unwrap();
        assert_eq!(
            (sac_fixed.learner().kind, sac_fixed.ftg()),
            ("sac", FtgUse::Fixed)
        );
    }
}
