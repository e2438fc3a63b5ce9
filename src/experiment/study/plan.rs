//! Which seeds the experiment runs, and how `--shard I/N` splits them.
//!
//! The unit of work is a seed (of the policy comparison, or of one crowd size) with everything run
//! on it: its no-robot baseline, once, and every policy under every visibility setting. A seed is
//! a block of the paired tests, so a shard owns whole blocks and scores each baseline once.

use serde::{Deserialize, Serialize};

use super::super::error::ExperimentError;
use super::config::ExperimentConfig;
use crate::config::{Config, ConfigError};
use crate::scenario::{SeedSpec, generate};

/// The I-th of N slices (1-based), as `--shard I/N` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// Most shards a run can be split into.
pub const MAX_SHARDS: usize = 100_000;

impl Shard {
    /// `I/N` with 1 <= I <= N <= [`MAX_SHARDS`].
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "--shard {s}: expected I/N with 1 <= I <= N <= {MAX_SHARDS} (e.g. 2/3: the second of three)"
            )
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) =
            (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if index == 0 || index > count || count > MAX_SHARDS {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// Whether work item `j` (in [`SeedPlan`]'s order) is this shard's: round robin, so every
    /// shard gets a like share of small and large crowds.
    pub fn owns(self, j: usize) -> bool {
        j % self.count == self.index - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// One crowd size's seeds: the first placeable ones from the base seed.
#[derive(Clone, Debug, PartialEq)]
pub struct CrowdSeeds {
    pub humans: i64,
    /// (case, seed) pairs.
    pub cases: Vec<(usize, u32)>,
    /// Seeds passed over because their crowd cannot be placed on the circle.
    pub skipped: usize,
}

/// Every seed of the experiment: the policy comparison's, then each crowd size's.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedPlan {
    pub main: Vec<(usize, u32)>,
    pub crowd: Vec<CrowdSeeds>,
}

impl SeedPlan {
    /// The plan of `config` (placing every crowd-size scene to find its seeds; fast).
    pub fn new(config: &ExperimentConfig, seeds: SeedSpec, base: &Config) -> Result<Self, ExperimentError> {
        let main = (0..config.episodes).map(|i| (i, seeds.seed(i))).collect();
        let mut crowd = Vec::new();
        for &humans in &config.crowd_sizes {
            let mut sized = base.clone();
            sized.scenario.humans = humans;
            let spec = sized.scenario_spec();
            let (mut cases, mut skipped, mut i) = (Vec::new(), 0usize, 0usize);
            while cases.len() < config.crowd_size_episodes {
                // The circle's capacity was checked up front; a crowd that still jams this often is
                // refused rather than searched for minutes.
                if (i as u64) >= u64::from(u32::MAX) - u64::from(seeds.seed(0))
                    || skipped > 100 + 10 * config.crowd_size_episodes
                {
                    return Err(ConfigError::out_of_range(
                        "crowd_sizes",
                        humans,
                        "a crowd size whose scenes can be placed (too few placeable seeds)",
                    )
                    .into());
                }
                let seed = seeds.seed(0).wrapping_add(i as u32);
                if generate(&spec, seed).is_ok() {
                    cases.push((cases.len(), seed));
                } else {
                    skipped += 1;
                }
                i += 1;
            }
            crowd.push(CrowdSeeds { humans, cases, skipped });
        }
        Ok(Self { main, crowd })
    }

    /// Work items: one per seed, main seeds first.
    pub fn items(&self) -> usize {
        self.main.len() + self.crowd.iter().map(|c| c.cases.len()).sum::<usize>()
    }

    /// The seeds `shard` owns (skipped counts kept: they describe the sweep, not the slice).
    pub fn slice(&self, shard: Shard) -> Self {
        let mut j = 0;
        let mut keep = |cases: &[(usize, u32)]| -> Vec<(usize, u32)> {
            cases
                .iter()
                .filter(|_| {
                    j += 1;
                    shard.owns(j - 1)
                })
                .copied()
                .collect()
        };
        let main = keep(&self.main);
        let crowd = self
            .crowd
            .iter()
            .map(|c| CrowdSeeds { humans: c.humans, cases: keep(&c.cases), skipped: c.skipped })
            .collect();
        Self { main, crowd }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_refuse_nonsense() {
        assert_eq!(Shard::parse("2/3"), Ok(Shard { index: 2, count: 3 }));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "-1/3", "1/100001", ""] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.contains("--shard") && e.contains("1 <= I <= N"), "{bad}: {e}");
        }
    }

    #[test]
    fn the_slices_partition_the_plan() {
        let plan = SeedPlan {
            main: (0..7).map(|i| (i, 1000 + i as u32)).collect(),
            crowd: vec![CrowdSeeds {
                humans: 10,
                cases: (0..5).map(|i| (i, 1000 + i as u32)).collect(),
                skipped: 2,
            }],
        };
        let slices: Vec<SeedPlan> = (1..=3).map(|i| plan.slice(Shard { index: i, count: 3 })).collect();
        assert_eq!(slices.iter().map(SeedPlan::items).sum::<usize>(), plan.items());
        let mut main: Vec<_> = slices.iter().flat_map(|s| s.main.clone()).collect();
        main.sort();
        assert_eq!(main, plan.main);
        let mut crowd: Vec<_> = slices.iter().flat_map(|s| s.crowd[0].cases.clone()).collect();
        crowd.sort();
        assert_eq!(crowd, plan.crowd[0].cases);
        assert!(slices.iter().all(|s| s.crowd[0].skipped == 2));
        // Round robin: no shard holds two more items than another.
        let sizes: Vec<usize> = slices.iter().map(SeedPlan::items).collect();
        assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1, "{sizes:?}");
    }
}
