//! "Be the human": the controlled human ([`crate::live::Control`]) follows the keyboard (WASD or
//! the arrow keys, at its preferred speed) or a held pointer (toward it); Esc hands it back to its
//! policy. Presses on the panels and typing in a text field are egui's.

use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_egui::input::EguiWantsInput;

use super::UiState;
use super::scene_view::{SceneCamera, world_at};
use crate::live::{Control, LiveCommand};
use crate::sim::{Human, Position, SimConfig};

pub struct DrivePlugin;

impl Plugin for DrivePlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
            Update,
            drive_system.before(super::stepping::Stepping).run_if(|c: Res<Control>| c.human.is_some()),
        );
    }
}

/// The direction the keys ask for (unit length or zero).
fn keys_direction(keys: &ButtonInput<KeyCode>) -> Vec2 {
    let mut d = Vec2::ZERO;
    for (codes, v) in [
        ([KeyCode::KeyW, KeyCode::ArrowUp], Vec2::Y),
        ([KeyCode::KeyS, KeyCode::ArrowDown], -Vec2::Y),
        ([KeyCode::KeyA, KeyCode::ArrowLeft], -Vec2::X),
        ([KeyCode::KeyD, KeyCode::ArrowRight], Vec2::X),
    ] {
        if codes.iter().any(|c| keys.pressed(*c)) {
            d += v;
        }
    }
    d.normalize_or_zero()
}

#[allow(clippy::too_many_arguments)]
fn drive_system(
    keys: Res<ButtonInput<KeyCode>>,
    buttons: Res<ButtonInput<MouseButton>>,
    touches: Res<bevy::input::touch::Touches>,
    wants: Res<EguiWantsInput>,
    window: Single<&Window, With<PrimaryWindow>>,
    camera: Query<(&Camera, &GlobalTransform), With<SceneCamera>>,
    humans: Query<(&Human, &Position)>,
    sim: Res<SimConfig>,
    control: Res<Control>,
    mut ui_state: ResMut<UiState>,
) {
    let Some(human) = control.human else { return };
    if keys.just_pressed(KeyCode::Escape) && !wants.wants_any_keyboard_input() {
        ui_state.pending.push(LiveCommand::Control(None));
        return;
    }
    let v_pref = sim.config.humans.v_pref as f32;
    let mut wanted =
        if wants.wants_any_keyboard_input() { Vec2::ZERO } else { keys_direction(&keys) * v_pref };
    // A held pointer (mouse or a finger) on the scene: toward it, slowing down the last metre.
    let pointer = touches.iter().next().map(|t| t.position()).or_else(|| {
        (buttons.pressed(MouseButton::Left) && !wants.is_pointer_over_area())
            .then(|| window.cursor_position())
            .flatten()
    });
    if let (Some(at), Ok((camera, transform))) = (pointer, camera.single())
        && let Some(target) = world_at(camera, transform, at)
        && let Some((_, position)) = humans.iter().find(|(h, _)| h.index == human)
    {
        let to = target - position.0.as_vec2();
        wanted = to.normalize_or_zero() * v_pref * to.length().min(1.0);
    }
    let wanted = [f64::from(wanted.x), f64::from(wanted.y)];
    if wanted != control.command {
        ui_state.pending.push(LiveCommand::Steer(wanted));
    }
}
