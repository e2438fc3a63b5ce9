//! How a long run reports its stages (the CLI draws a bar per stage; tests count ticks).

/// Progress reports: a stage starts with `total` units, then one `tick` per unit (from any thread).
pub trait ExperimentProgress: Sync {
    fn stage(&self, name: &str, total: u64);
    fn tick(&self);
}
