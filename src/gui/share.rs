//! Scene, link and export: "Edit scene" (the pointer drags bodies and goals, a click on empty
//! floor adds a human, Delete removes the selected one), the scene as a JSON file, the view as a
//! link (the browser's address follows it; "copy link"), and "Save GIF" / the plot as PNG and SVG
//! (files on the desktop, downloads in the browser). The panel asks; [`share_system`] does it with
//! the world in hand.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_egui::input::EguiWantsInput;

use super::{UiState, palette};
use crate::live::export::{GIF_WIDTH, episode_gif_of, plot_of};
use crate::live::link::Link;
use crate::live::{LiveCommand, LiveTimeline, Playback};

pub struct SharePlugin;

impl Plugin for SharePlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<LinkState>().add_systems(
            Update,
            (
                edit_keys_system.before(super::stepping::Stepping),
                share_system.after(super::stepping::Stepping),
            ),
        );
    }
}

/// What the panel asked for.
#[derive(Clone, Debug, PartialEq)]
pub enum ShareRequest {
    SaveGif,
    SavePlotPng,
    SavePlotSvg,
    SaveScene,
    /// Desktop: read the scene file at the path field.
    LoadSceneFile,
    /// The pasted JSON text.
    LoadSceneText,
    CopyLink,
}

/// The link the page's address shows, and the notices of the link it opened with.
#[derive(Resource, Default)]
pub struct LinkState {
    pub written: String,
    pub notices: Vec<String>,
    /// The last "copy link" (shown so it can be copied by hand too).
    pub copied: Option<String>,
}

/// The section of the controls.
pub fn controls(
    ui: &mut egui::Ui,
    ui_state: &mut UiState,
    links: &mut LinkState,
    playback: &mut Playback,
    edited: bool,
    seed: u32,
) {
    if !links.notices.is_empty() {
        ui.colored_label(
            palette::rgb8(crate::palette::NOTICE_RGB8),
            "The link asked for values that are not allowed; they were ignored:",
        );
        for n in &links.notices {
            ui.colored_label(palette::rgb8(crate::palette::NOTICE_RGB8), format!("- {n}"));
        }
        if ui.small_button("dismiss").clicked() {
            links.notices.clear();
        }
    }
    egui::CollapsingHeader::new(egui::RichText::new("Scene, link and export").strong())
        .default_open(ui_state.editing || edited)
        .show(ui, |ui| {
            let mut editing = ui_state.editing;
            if ui
                .checkbox(&mut editing, "edit scene")
                .on_hover_text("drag humans, their goals (grey dots), the robot and its goal (red star); click empty floor to add a human; Delete removes the selected one")
                .changed()
            {
                ui_state.editing = editing;
                if editing {
                    // Edits change the start: show it, paused.
                    playback.playing = false;
                    ui_state.pending.push(LiveCommand::Reset);
                }
            }
            if ui_state.editing {
                ui.label("Drag a body or a goal; click empty floor to add a human; Delete (or the button) removes the selected human. Each edit restarts the episode.");
                use crate::live::edit::WallShape;
                ui.horizontal(|ui| {
                    ui.label("a drag on the floor:");
                    for (shape, label) in [(None, "pans"), (Some(WallShape::Segment), "draws a wall"), (Some(WallShape::Rectangle), "draws a block")] {
                        if ui.selectable_label(ui_state.wall_shape == shape, label).clicked() {
                            ui_state.wall_shape = shape;
                        }
                    }
                });
                if let Some(w) = ui_state.selected_wall
                    && ui.button(format!("remove wall {w}")).on_hover_text("or Delete; click a wall to select it").clicked()
                {
                    ui_state.pending.push(LiveCommand::Edit(crate::live::edit::SceneEdit::RemoveWall(w)));
                    ui_state.selected_wall = None;
                }
                ui.horizontal(|ui| {
                    if let Some(h) = ui_state.selected_human
                        && ui.button(format!("remove human {h}")).clicked()
                    {
                        ui_state.pending.push(LiveCommand::Edit(crate::live::edit::SceneEdit::RemoveHuman(h)));
                        ui_state.selected_human = None;
                    }
                    if edited && ui.button(format!("back to seed {seed}")).clicked() {
                        ui_state.pending.push(LiveCommand::SetSeed(seed));
                    }
                });
            }
            ui.horizontal(|ui| {
                #[cfg(not(target_arch = "wasm32"))]
                {
                    ui.add(egui::TextEdit::singleline(&mut ui_state.share.scene_path).desired_width(120.0))
                        .on_hover_text("a scene file (JSON, see the README)");
                    if ui.button("load").clicked() {
                        ui_state.share.requests.push(ShareRequest::LoadSceneFile);
                    }
                }
                if ui.button("save scene").on_hover_text("the episode's start as a scene file").clicked() {
                    ui_state.share.requests.push(ShareRequest::SaveScene);
                }
            });
            ui.horizontal(|ui| {
                ui.add(
                    egui::TextEdit::singleline(&mut ui_state.share.scene_text)
                        .hint_text("or paste a scene's JSON")
                        .desired_width(150.0),
                );
                if ui.add_enabled(!ui_state.share.scene_text.trim().is_empty(), egui::Button::new("play it")).clicked() {
                    ui_state.share.requests.push(ShareRequest::LoadSceneText);
                }
            });
            ui.separator();
            ui.horizontal_wrapped(|ui| {
                if ui.button("Save GIF").on_hover_text("the episode from its start to the last step kept (key G)").clicked() {
                    ui_state.share.requests.push(ShareRequest::SaveGif);
                }
                if ui.button("plot PNG").on_hover_text("key P").clicked() {
                    ui_state.share.requests.push(ShareRequest::SavePlotPng);
                }
                if ui.button("plot SVG").clicked() {
                    ui_state.share.requests.push(ShareRequest::SavePlotSvg);
                }
            });
            #[cfg(not(target_arch = "wasm32"))]
            ui.horizontal(|ui| {
                ui.label("files named");
                ui.add(egui::TextEdit::singleline(&mut ui_state.share.export_name).desired_width(140.0))
                    .on_hover_text("NAME.gif, NAME-plot.png, NAME-plot.svg, NAME.json");
            });
            if ui.button("copy link").on_hover_text("a link that opens this view: policy, crowd, seed or edited scene, step, lesson, compare panes (key L)").clicked() {
                ui_state.share.requests.push(ShareRequest::CopyLink);
            }
            if let Some(link) = &links.copied {
                let mut text = link.clone();
                ui.add(egui::TextEdit::multiline(&mut text).desired_rows(2).desired_width(f32::INFINITY));
            }
        });
}

/// Keys: G saves the GIF, P the plot (PNG), L copies the link; in edit mode Delete or Backspace
/// removes the selected human. Typing in a text field is egui's.
fn edit_keys_system(
    keys: Res<ButtonInput<KeyCode>>,
    wants: Res<EguiWantsInput>,
    mut ui_state: ResMut<UiState>,
) {
    if wants.wants_any_keyboard_input() {
        return;
    }
    for (key, request) in [
        (KeyCode::KeyG, ShareRequest::SaveGif),
        (KeyCode::KeyP, ShareRequest::SavePlotPng),
        (KeyCode::KeyL, ShareRequest::CopyLink),
    ] {
        if keys.just_pressed(key) {
            info!("empowernav key {key:?}: {request:?}");
            ui_state.share.requests.push(request);
        }
    }
    if !ui_state.editing {
        return;
    }
    if keys.any_just_pressed([KeyCode::Delete, KeyCode::Backspace]) {
        // A selected wall goes first: it was the last thing clicked in edit mode.
        if let Some(w) = ui_state.selected_wall.take() {
            ui_state.pending.push(LiveCommand::Edit(crate::live::edit::SceneEdit::RemoveWall(w)));
        } else if let Some(h) = ui_state.selected_human.take() {
            ui_state.pending.push(LiveCommand::Edit(crate::live::edit::SceneEdit::RemoveHuman(h)));
        }
    }
}

/// A file made for the user: its name, type and bytes.
struct Made {
    name: String,
    mime: &'static str,
    bytes: Vec<u8>,
    what: String,
}

fn make(world: &World, request: &ShareRequest, name: &str, pane: usize) -> Result<Made, String> {
    let stem = std::path::Path::new(name).file_name().and_then(|n| n.to_str()).unwrap_or("");
    if stem.trim().is_empty() || stem.starts_with('.') {
        return Err(format!("files named {name:?}: give the files a name (e.g. empowernav-episode)"));
    }
    let made = |suffix: &str, mime, bytes, what| Made { name: format!("{name}{suffix}"), mime, bytes, what };
    Ok(match request {
        ShareRequest::SaveGif => {
            let (gif, frames) = episode_gif_of(world, pane, GIF_WIDTH).map_err(|e| e.to_string())?;
            made(".gif", "image/gif", gif, format!("{frames} frames"))
        }
        ShareRequest::SavePlotPng => made(
            "-plot.png",
            "image/png",
            plot_of(world, pane).png().map_err(|e| e.to_string())?,
            "the plot".into(),
        ),
        ShareRequest::SavePlotSvg => made(
            "-plot.svg",
            "image/svg+xml",
            plot_of(world, pane).svg().map_err(|e| e.to_string())?.into_bytes(),
            "the plot".into(),
        ),
        ShareRequest::SaveScene => {
            let scene = world.resource::<LiveTimeline>().scene.as_ref().ok_or("no scene is loaded")?;
            made(
                ".json",
                "application/json",
                crate::config::scene::scene_json(scene).into_bytes(),
                "the scene".into(),
            )
        }
        _ => unreachable!("only saving requests make files"),
    })
}

/// Hands a made file to the user: a file beside the working directory, or a download.
fn deliver(made: &Made) -> Result<String, String> {
    #[cfg(target_arch = "wasm32")]
    {
        super::web_page::download(&made.name, made.mime, &made.bytes)?;
        Ok(format!("downloaded {} ({}, {} kB)", made.name, made.what, made.bytes.len().div_ceil(1024)))
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = made.mime;
        let path = std::path::Path::new(&made.name);
        crate::store::write_atomic(path, &made.bytes).map_err(|e| e.to_string())?;
        Ok(format!("saved {} ({}, {} kB)", made.name, made.what, made.bytes.len().div_ceil(1024)))
    }
}

/// Does what the panel asked, and keeps the page's address on the view's link.
fn share_system(world: &mut World) {
    let requests = std::mem::take(&mut world.resource_mut::<UiState>().share.requests);
    for request in requests {
        let (name, pane) = {
            let ui = world.resource::<UiState>();
            (ui.share.export_name.clone(), ui.compare_pane)
        };
        let outcome: Result<String, String> = match &request {
            ShareRequest::CopyLink => {
                let query = Link::of_world(world).query();
                #[cfg(target_arch = "wasm32")]
                let link = super::web_page::address_with(&query).unwrap_or(query);
                #[cfg(not(target_arch = "wasm32"))]
                let link = format!("{query}  (open with: empowernav gui --link '{query}')");
                #[cfg(target_arch = "wasm32")]
                let copied = super::web_page::copy(&link);
                #[cfg(not(target_arch = "wasm32"))]
                let copied: Result<(), String> = Err(String::new());
                info!("empowernav link {link}");
                world.resource_mut::<LinkState>().copied = Some(link);
                // The desktop build has no clipboard access: the link is shown to select and copy.
                Ok(match copied {
                    Ok(()) => "link copied (and shown below)".into(),
                    Err(_) => "the link is below: select it and copy".into(),
                })
            }
            ShareRequest::LoadSceneFile | ShareRequest::LoadSceneText => {
                let ui = world.resource::<UiState>();
                let read = match request {
                    ShareRequest::LoadSceneFile => load_file(&ui.share.scene_path),
                    _ => crate::config::scene::parse_scene(&ui.share.scene_text).map_err(|e| e.to_string()),
                };
                read.and_then(|scene| {
                    crate::live::apply(world, LiveCommand::LoadScene(scene)).map_err(|e| e.to_string())
                })
                .map(|()| "scene loaded".into())
            }
            other => make(world, other, &name, pane).and_then(|m| deliver(&m)),
        };
        world.resource_mut::<UiState>().report(&format!("{request:?}"), outcome);
    }
    // Leaving the start (playing) ends edit mode: edits change the start.
    if world.resource::<Playback>().playing && world.resource::<UiState>().editing {
        world.resource_mut::<UiState>().editing = false;
    }
    // The page's address follows the view (only when it changes: browsers limit replaceState).
    let query = Link::of_world(world).query();
    if world.resource::<LinkState>().written != query {
        #[cfg(target_arch = "wasm32")]
        if let Err(e) = super::web_page::replace_query(&query) {
            warn!("{e}");
        }
        world.resource_mut::<LinkState>().written = query;
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn load_file(path: &str) -> Result<crate::scenario::Scene, String> {
    crate::config::scene::load_scene(std::path::Path::new(path)).map_err(|e| e.to_string())
}

#[cfg(target_arch = "wasm32")]
fn load_file(_: &str) -> Result<crate::scenario::Scene, String> {
    Err("the browser has no files here: paste the scene's JSON".into())
}
