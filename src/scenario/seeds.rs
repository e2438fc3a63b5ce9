//! Seeds: case i of a seed set is scene seed `offset + i`, as CrowdNav's `reset` draws it (test
//! 1000 + i, validation i, training 2000 + i). Every seed in the project comes from here.

use super::{ScenarioSpec, generate};

/// A seed set that cannot serve the request.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SeedError {
    #[error("seeds {0}: expected crowdnav-test, crowdnav-val, train or an integer in 0..=4294967295")]
    Unknown(String),
    #[error(
        "{episodes} episodes do not fit seeds {seeds}: allowed 1..={capacity} (seeds {base}.. must stay below 2^32)"
    )]
    TooMany { episodes: usize, seeds: String, capacity: u64, base: u64 },
}

/// Which seeds the episodes use: case i gets seed `offset + i`, as CrowdNav's `reset` does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum SeedSpec {
    /// CrowdNav's test cases: seed 1000 + i (capacity 1000).
    CrowdNavTest,
    /// CrowdNav's validation cases: seed i (capacity 1000).
    CrowdNavVal,
    /// CrowdNav's training cases: seed 2000 + i.
    CrowdNavTrain,
    /// Seed `base + i`.
    Base(u64),
}

impl SeedSpec {
    /// Parses `crowdnav-test`, `crowdnav-val`, `train`, `test`, `val` or an integer.
    pub fn parse(s: &str) -> Result<Self, SeedError> {
        match s {
            "crowdnav-test" | "test" => Ok(Self::CrowdNavTest),
            "crowdnav-val" | "val" => Ok(Self::CrowdNavVal),
            "crowdnav-train" | "train" => Ok(Self::CrowdNavTrain),
            other => match other.parse::<u64>() {
                Ok(base) if base <= u64::from(u32::MAX) => Ok(Self::Base(base)),
                _ => Err(SeedError::Unknown(other.into())),
            },
        }
    }

    fn range(self) -> (u64, u64) {
        match self {
            Self::CrowdNavVal => (0, 1000),
            Self::CrowdNavTest => (1000, 1000),
            Self::CrowdNavTrain => (2000, u64::from(u32::MAX) + 1 - 2000),
            Self::Base(base) => (base, (u64::from(u32::MAX) + 1).saturating_sub(base)),
        }
    }

    /// Checks that `episodes` cases fit (numpy seeds are 32-bit; CrowdNav's sets have capacities).
    pub fn check(self, episodes: usize) -> Result<(), SeedError> {
        let (base, capacity) = self.range();
        if (episodes as u64) <= capacity {
            Ok(())
        } else {
            Err(SeedError::TooMany { episodes, seeds: self.label(), capacity, base })
        }
    }

    /// How many cases the set holds.
    pub fn capacity(self) -> u64 {
        self.range().1
    }

    /// The numpy seed of case `i`.
    pub fn seed(self, case: usize) -> u32 {
        (self.range().0 + case as u64) as u32
    }

    /// The first `n` seeds of this set whose scene `spec` can place, in order (training and
    /// validation skip the seeds a crowd does not fit).
    pub fn placeable(self, spec: &ScenarioSpec, n: usize) -> Vec<u32> {
        let (base, capacity) = self.range();
        (0..capacity)
            .map(|i| (base + i) as u32)
            .filter(|&seed| generate(spec, seed).is_ok())
            .take(n)
            .collect()
    }

    pub fn label(self) -> String {
        match self {
            Self::CrowdNavTest => "crowdnav-test".into(),
            Self::CrowdNavVal => "crowdnav-val".into(),
            Self::CrowdNavTrain => "train".into(),
            Self::Base(b) => b.to_string(),
        }
    }
}
