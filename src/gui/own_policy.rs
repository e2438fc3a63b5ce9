//! "Load ONNX policy...": the user's own robot, an ONNX graph (README, "Evaluate your own
//! policy"). Desktop: a path field, or a file dropped on the window; browser: a file picker, or a
//! file dropped on the page. The file's bytes go to [`LiveCommand::LoadOnnx`], which checks them
//! against the contract, adds the policy to the menu and the compare panes, and chooses it.

use bevy::prelude::*;
use bevy_egui::egui;

use super::UiState;
use crate::live::LiveCommand;

pub struct OwnPolicyPlugin;

impl Plugin for OwnPolicyPlugin {
    fn build(&self, app: &mut App) {
        #[cfg(target_arch = "wasm32")]
        app.add_systems(Startup, listen_system);
        app.add_systems(
            Update,
            (dropped_files_system, load_system).chain().before(super::stepping::Stepping),
        );
    }
}

/// The contract, in a line (the README has it whole).
const CONTRACT: &str = "one float32 input [batch, 5 + 7 m] (SAC's observation of the m nearest humans), \
     one float32 output [batch, 2] (vx, vy in units of v_pref); MLP operators (Gemm, MatMul, Add, Relu, \
     Tanh, ...)";

/// The section of the controls.
pub fn controls(ui: &mut egui::Ui, ui_state: &mut UiState) {
    ui.label(egui::RichText::new("Your policy (ONNX)").strong()).on_hover_text(CONTRACT);
    ui.horizontal_wrapped(|ui| {
        #[cfg(not(target_arch = "wasm32"))]
        {
            ui.add(egui::TextEdit::singleline(&mut ui_state.own_policy.path).desired_width(150.0))
                .on_hover_text("an ONNX file's path (or drop the file on the window)");
            if ui.button("Load ONNX policy...").on_hover_text(CONTRACT).clicked() {
                ui_state.own_policy.load = true;
            }
        }
        #[cfg(target_arch = "wasm32")]
        if ui.button("Load ONNX policy...").on_hover_text(CONTRACT).clicked()
            && let Err(e) = super::web_page::pick_file()
        {
            ui_state.message = Some(e);
        }
    });
    #[cfg(target_arch = "wasm32")]
    ui.label("or drop an .onnx file on the page");
}

/// A file dropped on the desktop window: an ONNX policy to load.
fn dropped_files_system(
    mut drops: MessageReader<bevy::window::FileDragAndDrop>,
    mut ui_state: ResMut<UiState>,
) {
    for drop in drops.read() {
        if let bevy::window::FileDragAndDrop::DroppedFile { path_buf, .. } = drop {
            ui_state.own_policy.path = path_buf.display().to_string();
            ui_state.own_policy.load = true;
        }
    }
}

/// Reads what was asked for (the path field, or the page's picked and dropped files) and loads it.
fn load_system(world: &mut World) {
    let mut files: Vec<Result<(String, Vec<u8>), String>> = Vec::new();
    if std::mem::take(&mut world.resource_mut::<UiState>().own_policy.load) {
        files.push(read_path(&world.resource::<UiState>().own_policy.path));
    }
    #[cfg(target_arch = "wasm32")]
    files.extend(super::web_page::take_picked_files());
    for file in files {
        let outcome = file.and_then(|(file_name, bytes)| {
            crate::live::apply(world, LiveCommand::LoadOnnx { file_name, bytes }).map_err(|e| e.to_string())
        });
        let policy = world.resource::<crate::live::LiveSettings>().policy;
        let outcome = outcome
            .map(|()| format!("loaded {} and chose it; it is in the compare panes too", policy.name()));
        world.resource_mut::<UiState>().report("loading an ONNX policy", outcome);
    }
}

/// A desktop file's name and bytes (its size checked before it is read).
fn read_path(path: &str) -> Result<(String, Vec<u8>), String> {
    let path = std::path::Path::new(path.trim());
    let bytes = crate::policy::onnx_policy::read_file(path)?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    Ok((name, bytes))
}

/// The page's file input and drop target, once.
#[cfg(target_arch = "wasm32")]
fn listen_system() {
    if let Err(e) = super::web_page::listen_for_files() {
        warn!("empowernav {e}");
    }
}
