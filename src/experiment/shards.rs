//! Sharded runs for sweeps larger than one machine: `experiment --shard I/N` writes the records of
//! its slice of the seeds into a slice folder (`slice.json` + `records.jsonl`, with `SHA256SUMS`);
//! `experiment merge` checks that the slices belong to one config and cover it exactly once, then
//! writes the tables, statistics, figures and report a single run would, byte for byte.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::episodes::{CrowdRecord, ExampleRecord, MainRecord, Records};
use super::plan::{SeedPlan, Shard};
use super::stage_files::{ExperimentError, ExperimentProgress};
use super::study::{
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
    verify_set(dir, &[META, RECORDS]).map_err(|e| {
        damaged(format!("not a whole slice ({e}); rerun its `experiment --shard I/N` into this folder"))
    })?;
    let text = std::fs::read_to_string(dir.join(META)).map_err(|e| damaged(e.to_string()))?;
    let meta: SliceMeta = serde_json::from_str(&text)
        .map_err(|e| damaged(format!("{META} is not a slice of this version ({e})")))?;
    if meta.format != FORMAT {
        return Err(damaged(format!("slice format {:?}; this build reads {FORMAT:?}", meta.format)));
    }
    let text = std::fs::read_to_string(dir.join(RECORDS)).map_err(|e| damaged(e.to_string()))?;
    let mut records = Records::default();
    for (i, line) in text.lines().enumerate() {
        match serde_json::from_str(line).map_err(|e| damaged(format!("{RECORDS} line {}: {e}", i + 1)))? {
            Line::Episode(r) => records.main.push(r),
            Line::Crowd(r) => records.crowd.push(r),
            Line::Example(r) => records.examples.push(r),
        }
    }
    Ok(Slice { dir: dir.to_path_buf(), meta, records })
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
    let slices: Vec<Slice> = dirs.iter().map(|d| read_slice(d)).collect::<Result<_, _>>()?;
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
    for s in &slices {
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
    // The slices agree on the config; the plan follows from it (placing scenes, no episodes).
    let info = first.meta.info.clone();
    let seeds = info.config.validate()?;
    let plan = SeedPlan::new(&info.config, seeds, &info.base)?;
    let mut records = Records::default();
    for (&index, s) in &by_index {
        let shard = Shard { index, count };
        if actual_keys(&s.records) != expected_keys(&info, &plan.slice(shard)) {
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
    if records.examples.len() != info.config.visible.len() {
        return Err(ExperimentError::Input(format!(
            "the slices hold {} example episodes, the config needs {} (one per setting): a slice is damaged",
            records.examples.len(),
            info.config.visible.len()
        )));
    }
    std::fs::create_dir_all(out.join("figures")).map_err(super::stage_files::io(out))?;
    let mut timings = vec![StageTiming {
        name: "read slices",
        seconds: start.elapsed().as_secs_f64(),
        skipped: false,
        parts: vec![],
    }];
    let start = Instant::now();
    write_main_tables(
        &info,
        Records { main: records.main, crowd: Vec::new(), examples: records.examples },
        out,
    )?;
    write_crowd_table(&info, &plan, Records { crowd: records.crowd, ..Default::default() }, out)?;
    timings.push(StageTiming {
        name: "tables",
        seconds: start.elapsed().as_secs_f64(),
        skipped: false,
        parts: vec![],
    });
    for name in &STAGES[2..] {
        let start = Instant::now();
        derived_stage(name, &info, out, progress)?;
        timings.push(StageTiming {
            name,
            seconds: start.elapsed().as_secs_f64(),
            skipped: false,
            parts: vec![],
        });
    }
    write_all_done(out, &info.fingerprint)?;
    Ok(timings)
}
