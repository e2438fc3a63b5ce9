//! Models the browser page fetches only when a view needs them: the learned policies' weights (a
//! visit that never picks SARL or SAC does not download them, and the first frame does not wait
//! for them). A command that needs one waits for it: [`defer`] starts the download and keeps the
//! command, [`poll`] loads the model once its files are in and hands the command back to be
//! applied. Natively every model is loaded at start, so nothing is ever fetchable and nothing
//! waits.

use bevy::prelude::*;

use super::LiveCommand;
use super::models::LiveModels;
use crate::config::RobotPolicyKind;
use crate::store::page;

/// The policies being downloaded and the command waiting for them.
#[derive(Resource, Default)]
pub struct Downloads {
    pending: Vec<RobotPolicyKind>,
    /// The latest command that asked for a pending policy.
    waiting: Option<LiveCommand>,
}

impl Downloads {
    /// Whether a download is under way.
    pub fn busy(&self) -> bool {
        !self.pending.is_empty()
    }
}

/// The page's files of built-in learned policy `kind` (`models/NAME/FILE`), where the page
/// fetches every one of them on demand.
fn page_files(kind: RobotPolicyKind) -> Option<Vec<String>> {
    let policy = crate::policy::registry::find(kind)?;
    let files: Vec<String> = policy.files().iter().map(|f| page::model_path(policy.name(), f)).collect();
    files.iter().all(|f| page::on_demand(f)).then_some(files)
}

/// Whether `kind` is not loaded yet but the page can fetch its model: not every file is in, and
/// none failed. A model whose files are all in and still does not load (a damaged file) has a
/// problem that stands; waiting again would loop.
pub fn fetchable(models: &LiveModels, kind: RobotPolicyKind) -> bool {
    models.problem(kind).is_some()
        && page_files(kind).is_some_and(|files| {
            files.iter().all(|f| page::failure(f).is_none()) && !files.iter().all(|f| page::arrived(f))
        })
}

/// Why `kind` cannot be chosen, where that stands: not while the page can still fetch its model.
pub fn standing_problem(models: &LiveModels, kind: RobotPolicyKind) -> Option<String> {
    models.problem(kind).filter(|_| !fetchable(models, kind))
}

/// Starts downloading `kind`'s model where it is fetchable; whether it is now pending.
fn start(world: &mut World, kind: RobotPolicyKind) -> bool {
    if fetchable(world.resource::<LiveModels>(), kind) {
        for file in page_files(kind).unwrap_or_default() {
            page::request(&file);
        }
        let mut downloads = world.resource_mut::<Downloads>();
        if !downloads.pending.contains(&kind) {
            downloads.pending.push(kind);
        }
    }
    world.resource::<Downloads>().pending.contains(&kind)
}

/// Starts downloading the models of those of `kinds` that are fetchable; whether any is pending.
pub fn request(world: &mut World, kinds: &[RobotPolicyKind]) -> bool {
    for &kind in kinds {
        start(world, kind);
    }
    world.resource::<Downloads>().busy()
}

/// Starts downloading `kind`'s model and keeps `command` to apply once it is in; false where
/// `kind` is not fetchable (its problem stands).
pub fn defer(world: &mut World, kind: RobotPolicyKind, command: LiveCommand) -> bool {
    if !start(world, kind) {
        return false;
    }
    world.resource_mut::<Downloads>().waiting = Some(command);
    true
}

/// Loads each pending model whose files are in (or have failed: its problem then says why).
/// Returns the waiting command once nothing is pending any more.
pub fn poll(world: &mut World) -> Option<LiveCommand> {
    let pending = std::mem::take(&mut world.resource_mut::<Downloads>().pending);
    if pending.is_empty() {
        return None;
    }
    let mut still = Vec::new();
    for kind in pending {
        let files = page_files(kind).unwrap_or_default();
        if files.iter().all(|f| page::arrived(f) || page::failure(f).is_some()) {
            world.resource_mut::<LiveModels>().models.reload_embedded(kind);
        } else {
            still.push(kind);
        }
    }
    let mut downloads = world.resource_mut::<Downloads>();
    downloads.pending = still;
    if downloads.busy() { None } else { downloads.waiting.take() }
}
