//! Sharded runs for sweeps larger than one machine: `experiment --shard I/N` writes the records of
//! its slice of the seeds into a slice folder (`slice.json` + `records.jsonl`, with `SHA256SUMS`);
//! `experiment merge` checks that the slices belong to one config and cover it exactly once, then
//! writes the tables, statistics, figures and report a single run would, byte for byte.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::super::error::ExperimentError;
use super::super::progress::ExperimentProgress;
use super::episodes::{CrowdRecord, ExampleRecord, MainRecord, Records};
use super::plan::{SeedPlan, Shard};
use super::{
    Inputs, RunInfo, STAGES, StageTiming, derived_stage, write_all_done, write_crowd_table, write_main_tables,
};
use crate::store::{verify_set, write_set};

/// The slice format this build writes and reads.
const FORMAT: &str = "empowernav-slice/1";
const META: &str = "slice.json";
const RECORDS: &str = "records.jsonl";

/// `slice.json`: what the slice is of.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct SliceMeta {
    format: String,
    shard: Shard,
    /// Seeds (work items) in this slice and in the whole run.
    items: usize,
    total_items: usize,
    info: RunInfo,
}

/// One line of `records.jsonl`.
#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum Line {
    Episode(MainRecord),
    Crowd(CrowdRecord),
    Example(ExampleRecord),
}

/// Runs `shard`'s slice and writes it into `out`.
pub(super) fn run_slice(
    inputs: &Inputs,
    shard: Shard,
    out: &Path,
    progress: &dyn ExperimentProgress,
) -> Result<Vec<StageTiming>, ExperimentError> {
    let total = inputs.plan.items();
    if shard.count > total {
        return Err(ExperimentError::Input(format!(
            "--shard {shard}: this config has {total} seeds to share out (episodes plus crowd_size_episodes \
             per crowd size), so at most {total} shards"
        )));
    }
    crate::store::check_folder_kind(out, "slice")?;
    let slice = inputs.plan.slice(shard);
    let start = Instant::now();
    let mut parts = Vec::new();
    let records = inputs.work().run_all(&slice, progress, &mut parts)?;
    let meta = SliceMeta {
        format: FORMAT.into(),
        shard,
        items: slice.items(),
        total_items: total,
        info: inputs.info.clone(),
    };
    let mut lines = String::new();
    let mut push = |line: &Line| {
        lines += &serde_json::to_string(line).expect("records serialize");
        lines.push('\n');
    };
    records.main.iter().for_each(|r| push(&Line::Episode(r.clone())));
    records.crowd.iter().for_each(|r| push(&Line::Crowd(r.clone())));
    records.examples.iter().for_each(|r| push(&Line::Example(r.clone())));
    let meta = serde_json::to_string_pretty(&meta).expect("the slice serializes") + "\n";
    write_set(out, &[(META, meta.as_bytes()), (RECORDS, lines.as_bytes())])?;
    Ok(vec![StageTiming { name: "slice", seconds: start.elapsed().as_secs_f64(), skipped: false, parts }])
}

/// One slice folder read back.
struct Slice {
    dir: PathBuf,
    meta: SliceMeta,
    records: Records,
}

fn read_slice(dir: &Path) -> Result<Slice, ExperimentError> {
    let name = dir.display();
    let damaged = |what: String| ExperimentError::Input(format!("{name}: {what}"));
    if !dir.is_dir() {
        return Err(damaged("no such folder (name the folders `experiment --shard` wrote)".into()));
    }
    verify_set(dir, &[META, RECORDS]).map_err(|e| match e {
        // A slice writes its SHA256SUMS last: without one it was never finished.
        crate::store::StoreError::NoChecksum { .. } => damaged(
            "not a whole slice (no SHA256SUMS: its run did not finish); rerun its `experiment --shard I/N` \
             into this folder"
                .into(),
        ),
        e => damaged(format!("not a whole slice ({e}); rerun its `experiment --shard I/N` into this folder")),
    })?;
    let text = std::fs::read_to_string(dir.join(META)).map_err(|e| damaged(e.to_string()))?;
    let meta: SliceMeta = serde_json::from_str(&text)
        .map_err(|e| damaged(format!("{META} is not a slice of this version ({e})")))?;
    if meta.format != FORMAT {
        return Err(damaged(format!("slice format {:?}; this build reads {FORMAT:?}", meta.format)));
    }
    // Every number read is checked before it sizes anything (a count of 0 divides by zero, one of
    // 10^12 exhausts memory); against the config it claims, once that is known (merge_slices).
    let Shard { index, count } = meta.shard;
    if count == 0 || count > meta.total_items || index == 0 || index > count || meta.items > meta.total_items
    {
        return Err(damaged(format!(
            "{META}: shard {index}/{count} of {} seeds ({} in the slice) is impossible: shard.count must be \
             1..=the seeds of the run, shard.index 1..=shard.count; rerun its `experiment --shard I/N`",
            meta.total_items, meta.items
        )));
    }
    let text = std::fs::read_to_string(dir.join(RECORDS)).map_err(|e| damaged(e.to_string()))?;
    let mut records = Records::default();
    let limits = Limits::of(&meta.info);
    for (i, line) in text.lines().enumerate() {
        let at = |e: String| damaged(format!("{RECORDS} line {}: {e}; rerun that shard", i + 1));
        match serde_json::from_str(line).map_err(|e| at(e.to_string()))? {
            Line::Episode(r) => {
                limits.main(&r).map_err(at)?;
                records.main.push(r)
            }
            Line::Crowd(r) => {
                limits.summary(&r.summary).and_then(|()| limits.baseline(&r.baseline)).map_err(at)?;
                records.crowd.push(r)
            }
            Line::Example(r) => records.examples.push(r),
        }
    }
    Ok(Slice { dir: dir.to_path_buf(), meta, records })
}

/// What a record's numbers may be under its config: a slice's checksums can be recomputed, so its
/// records are inputs like any other (NaN bits or 1e308 must not reach the tables).
struct Limits {
    time_limit: f64,
    steps: usize,
}

/// Largest magnitude of an empowerment value (nats) a record may hold: an out-of-domain estimate
/// reaches tens of nats, never thousands.
const MAX_NATS: f64 = 1e4;

/// Deepest overlap of two bodies (m): the sum of two radii, each at most 2 m.
const MAX_OVERLAP: f64 = 4.0;

impl Limits {
    fn of(info: &RunInfo) -> Self {
        let env = &info.base.env;
        Self { time_limit: env.time_limit, steps: (env.time_limit / env.time_step).ceil() as usize + 1 }
    }

    fn summary(&self, s: &crate::metrics::EpisodeSummary) -> Result<(), String> {
        let share = |name: &str, v: f64| check(name, v, 0.0, 1.0);
        check("time", s.time, 0.0, self.time_limit + 1.0)?;
        if s.steps > self.steps || s.danger_steps > s.steps {
            return Err(format!(
                "steps {} / danger_steps {} exceed the episode's {}",
                s.steps, s.danger_steps, self.steps
            ));
        }
        check("total_reward", s.total_reward, -1e6, 1e6)?;
        share("danger_frequency", s.danger_frequency)?;
        share("discomfort_rate", s.discomfort_rate)?;
        share("intimate_share", s.intimate_share)?;
        share("personal_share", s.personal_share)?;
        check("path_length", s.path_length, 0.0, 1e6)?;
        check("mean_jerk", s.mean_jerk, 0.0, 1e9)?;
        // Gaps are negative where bodies overlap (a collision), by at most the two radii.
        check("danger_dmin_sum", s.danger_dmin_sum, -1e9, 1e9)?;
        // No human in sight all episode leaves the smallest gap infinite.
        if s.min_gap.is_nan() || s.min_gap < -MAX_OVERLAP {
            return Err(format!("min_gap = {} is out of range: allowed {} or more", s.min_gap, -MAX_OVERLAP));
        }
        if let Some(v) = s.min_separation_in_danger {
            check("min_separation_in_danger", v, -MAX_OVERLAP, 1e6)?;
        }
        for (name, v) in [
            ("mean_empowerment", s.mean_empowerment),
            ("mean_reach", s.mean_reach),
            ("mean_map_exact", s.mean_map_exact),
        ] {
            if let Some(v) = v {
                check(name, v, -MAX_NATS, MAX_NATS)?;
            }
        }
        Ok(())
    }

    fn baseline(&self, b: &super::super::eval::BaselineMeans) -> Result<(), String> {
        for (name, v) in [
            ("baseline.empowerment", b.empowerment),
            ("baseline.reach", b.reach),
            ("baseline.map_exact", b.map_exact),
        ] {
            if let Some(v) = v {
                check(name, v, -MAX_NATS, MAX_NATS)?;
            }
        }
        Ok(())
    }

    fn main(&self, r: &MainRecord) -> Result<(), String> {
        self.summary(&r.summary)?;
        self.baseline(&r.baseline)?;
        if r.humans > crate::config::MAX_HUMANS as usize {
            return Err(format!(
                "humans = {} is out of range: allowed 0..={}",
                r.humans,
                crate::config::MAX_HUMANS
            ));
        }
        if let Some(v) = r.empowerment.iter().find(|v| !(-MAX_NATS..=MAX_NATS).contains(&f64::from(**v))) {
            return Err(format!("an empowerment value is {v}: allowed finite, within ±{MAX_NATS}"));
        }
        if let Some(t) = r.human_times.iter().flatten().find(|t| !(0.0..=self.time_limit + 1.0).contains(*t))
        {
            return Err(format!("a human's goal time is {t}: allowed 0..={}", self.time_limit));
        }
        Ok(())
    }
}

/// `name = v` within `lo..=hi` (finite).
fn check(name: &str, v: f64, lo: f64, hi: f64) -> Result<(), String> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(format!("{name} = {v} is out of range: allowed {lo}..={hi}"))
    }
}

/// The (setting, policy, case) keys a slice must hold, main and crowd.
type Keys = (Vec<(bool, String, usize)>, Vec<(bool, String, i64, usize)>);

fn expected_keys(info: &RunInfo, plan: &SeedPlan) -> Keys {
    let c = &info.config;
    let mut main = Vec::new();
    let mut crowd = Vec::new();
    for &v in &c.visible {
        for p in c.policy_kinds() {
            main.extend(plan.main.iter().map(|&(case, _)| (v, p.name().to_string(), case)));
            for size in &plan.crowd {
                crowd
                    .extend(size.cases.iter().map(|&(case, _)| (v, p.name().to_string(), size.humans, case)));
            }
        }
    }
    main.sort();
    crowd.sort();
    (main, crowd)
}

fn actual_keys(records: &Records) -> Keys {
    let mut main: Vec<_> =
        records.main.iter().map(|r| (r.visible, r.policy.name().to_string(), r.case)).collect();
    let mut crowd: Vec<_> =
        records.crowd.iter().map(|r| (r.visible, r.policy.name().to_string(), r.humans, r.case)).collect();
    main.sort();
    crowd.sort();
    (main, crowd)
}

/// `experiment merge DIRS --out OUT`.
pub fn merge_slices(
    dirs: &[PathBuf],
    out: &Path,
    progress: &dyn ExperimentProgress,
) -> Result<Vec<StageTiming>, ExperimentError> {
    let start = Instant::now();
    if dirs.is_empty() {
        return Err(ExperimentError::Input(
            "merge: name the slice folders (`experiment --shard I/N` wrote them)".into(),
        ));
    }
    if super::scenarios::is_over_scenarios(&dirs[0]) {
        return super::scenarios::merge_scenarios(dirs, out, progress);
    }
    let slices: Vec<Slice> = dirs.iter().map(|d| read_slice(d)).collect::<Result<_, _>>()?;
    let by_index = index_slices(&slices)?;
    let first = &slices[0];
    let info = first.meta.info.clone();
    let plan = check_claims(first, &info)?;
    let records = gather(&by_index, first.meta.shard.count, &info, &plan)?;
    let _lock = super::open_output(out)?;
    let timing = |name, start: Instant| StageTiming {
        name,
        seconds: start.elapsed().as_secs_f64(),
        skipped: false,
        parts: vec![],
    };
    let mut timings = vec![timing("read slices", start)];
    let start = Instant::now();
    write_main_tables(
        &info,
        Records { main: records.main, crowd: Vec::new(), examples: records.examples },
        out,
    )?;
    write_crowd_table(&info, &plan, Records { crowd: records.crowd, ..Default::default() }, out)?;
    timings.push(timing("tables", start));
    for name in &STAGES[2..] {
        let start = Instant::now();
        derived_stage(name, &info, out, progress)?;
        timings.push(timing(name, start));
    }
    write_all_done(out, &info)?;
    Ok(timings)
}

/// The slices by shard index, once they agree on one run and one split and cover it exactly.
fn index_slices(slices: &[Slice]) -> Result<BTreeMap<usize, &Slice>, ExperimentError> {
    let first = &slices[0];
    let count = first.meta.shard.count;
    for s in &slices[1..] {
        if s.meta.info.fingerprint != first.meta.info.fingerprint {
            return Err(ExperimentError::Input(format!(
                "{}: a foreign slice, of another experiment than {} (its config, models or version \
                 differ: fingerprint {} vs {}); merge the slices of one config",
                s.dir.display(),
                first.dir.display(),
                s.meta.info.fingerprint,
                first.meta.info.fingerprint
            )));
        }
        if s.meta.shard.count != count {
            return Err(ExperimentError::Input(format!(
                "{} is shard {} but {} is shard {}: the slices of one merge come from one --shard I/N split",
                s.dir.display(),
                s.meta.shard,
                first.dir.display(),
                first.meta.shard
            )));
        }
    }
    let mut by_index: BTreeMap<usize, &Slice> = BTreeMap::new();
    for s in slices {
        if let Some(other) = by_index.insert(s.meta.shard.index, s) {
            return Err(ExperimentError::Input(format!(
                "{} and {} are both shard {}: name each slice once",
                other.dir.display(),
                s.dir.display(),
                s.meta.shard
            )));
        }
    }
    let missing: Vec<String> =
        (1..=count).filter(|i| !by_index.contains_key(i)).map(|i| format!("{i}/{count}")).collect();
    if !missing.is_empty() {
        return Err(ExperimentError::Input(format!(
            "shard{} {} missing: run `experiment --config C --out D --shard I/{count}` for {} and name its folder",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            if missing.len() > 1 { "each" } else { "it" }
        )));
    }
    Ok(by_index)
}

/// The plan of the run the slices claim, once that claim holds: its fingerprint re-derived from the
/// config and the model files here, its simulation config the one the config gives, its seed count
/// the config's.
fn check_claims(first: &Slice, info: &RunInfo) -> Result<SeedPlan, ExperimentError> {
    let edited = |what: String| ExperimentError::Input(format!("{}: {what}", first.dir.display()));
    let seeds = info.config.validate()?;
    if info.config.base_config()? != info.base {
        return Err(edited(format!(
            "{META}'s simulation config is not the one its experiment config gives (edited); rerun the shards"
        )));
    }
    let derived = super::fingerprint_of(&info.config, &info.base, &info.model_files)?;
    if derived != info.fingerprint {
        return Err(edited(format!(
            "{META} records fingerprint {} but its config and model files give {derived} (the slice was \
             edited, or the model files here differ from the run's); rerun the shards with these files",
            info.fingerprint
        )));
    }
    let plan = SeedPlan::new(&info.config, seeds, &info.base)?;
    if first.meta.total_items != plan.items() {
        return Err(edited(format!(
            "{META} says {} seeds in the run; its config has {}: the slice was edited",
            first.meta.total_items,
            plan.items()
        )));
    }
    Ok(plan)
}

/// Every slice's records, each slice holding exactly its shard's keys, one example per setting.
fn gather(
    by_index: &BTreeMap<usize, &Slice>,
    count: usize,
    info: &RunInfo,
    plan: &SeedPlan,
) -> Result<Records, ExperimentError> {
    let mut records = Records::default();
    for (&index, s) in by_index {
        let shard = Shard { index, count };
        if actual_keys(&s.records) != expected_keys(info, &plan.slice(shard)) {
            return Err(ExperimentError::Input(format!(
                "{}: its records are not those of shard {shard} of this config (damaged or edited); rerun that shard",
                s.dir.display()
            )));
        }
        let slice = s.records.clone();
        records.main.extend(slice.main);
        records.crowd.extend(slice.crowd);
        records.examples.extend(slice.examples);
    }
    let mut settings: Vec<bool> = records.examples.iter().map(|e| e.visible).collect();
    settings.sort();
    let mut wanted = info.config.visible.clone();
    wanted.sort();
    if settings != wanted {
        return Err(ExperimentError::Input(format!(
            "the slices hold example episodes of the settings {settings:?}; the config needs one of each of \
             {wanted:?}: a slice is damaged",
        )));
    }
    Ok(records)
}
