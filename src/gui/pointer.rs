//! Pointing at the scene, by mouse or by touch (`crate::live::view` holds the math): a tap or
//! click on a human selects it for the teaching view, a drag pans, the wheel or a two-finger pinch
//! zooms about the pointer. In edit mode a drag that starts on a body or goal moves it, a drag on
//! empty floor draws a wall (when a wall shape is chosen), a tap on a wall selects it and a tap
//! on empty floor adds a human (`crate::live::edit`). Presses that start on a panel are egui's.

use bevy::input::mouse::{AccumulatedMouseScroll, MouseScrollUnit};
use bevy::input::touch::Touches;
use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_egui::input::EguiWantsInput;

use super::UiState;
use super::scene_view::{SceneCamera, world_at};
use crate::live::LiveCommand;
use crate::live::edit::{Handle, SceneEdit, handle_at, wall_at};
use crate::live::view::{PointerGesture, SceneView};
use crate::sim::{Human, Position, Radius};

/// A tap selects the nearest human whose body is within this of the tapped point (metres).
const SELECT_REACH: f32 = 0.3;

pub struct PointerPlugin;

impl Plugin for PointerPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<SceneView>().init_resource::<Pointers>().add_systems(
            Update,
            (mouse_system, touch_system)
                .after(super::stepping::Stepping)
                // Compare mode's panes take their own clicks; a driven human takes the pointer.
                .run_if(|mode: Res<crate::live::compare::CompareMode>| mode.0.is_none())
                .run_if(|c: Res<crate::live::Control>| c.human.is_none()),
        );
    }
}

/// What a drag in edit mode does.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Dragging {
    /// Moves a body or a goal.
    Body(Handle),
    /// Draws a wall from this point (metres) to where it is released.
    Wall([f64; 2]),
}

/// The gestures in progress: the mouse's, the first finger's, and whether two fingers are down;
/// in edit mode, what each is dragging.
#[derive(Resource, Default)]
struct Pointers {
    mouse: PointerGesture,
    mouse_drags: Option<Dragging>,
    finger: Option<(u64, PointerGesture)>,
    finger_drags: Option<Dragging>,
    pinching: bool,
}

/// What the pointer systems read and change.
#[derive(bevy::ecs::system::SystemParam)]
struct Scene<'w, 's> {
    camera: Query<'w, 's, (&'static Camera, &'static GlobalTransform), With<SceneCamera>>,
    humans: Query<'w, 's, (&'static Human, &'static Position, &'static Radius)>,
    view: ResMut<'w, SceneView>,
    ui_state: ResMut<'w, UiState>,
    timeline: Res<'w, crate::live::LiveTimeline>,
}

impl Scene<'_, '_> {
    /// Logged when a drag or pinch ends (the browser test checks that gestures reach the view).
    fn report(&self) {
        let v = *self.view;
        info!("empowernav view centre ({:.2}, {:.2}) zoom {:.2}", v.centre.x, v.centre.y, v.zoom);
    }

    fn world(&self, at: Vec2) -> Option<Vec2> {
        let (camera, transform) = self.camera.single().ok()?;
        world_at(camera, transform, at)
    }

    fn pan(&mut self, from: Vec2, to: Vec2) {
        if let (Some(a), Some(b)) = (self.world(from), self.world(to)) {
            self.view.pan(b - a);
        }
    }

    fn zoom(&mut self, factor: f32, at: Vec2) {
        if let Some(anchor) = self.world(at) {
            self.view.zoom_about(factor, anchor);
        }
    }

    /// Selects the human under `at`, if any (a tap elsewhere keeps the selection).
    /// The human under window position `at`, if any.
    fn human_at(&self, at: Vec2) -> Option<usize> {
        let point = self.world(at)?;
        self.humans
            .iter()
            .map(|(h, p, r)| (h.index, p.0.as_vec2().distance(point) - r.0 as f32))
            .filter(|&(_, d)| d < SELECT_REACH)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// The scene point (metres) under window position `at`.
    fn point(&self, at: Vec2) -> Option<[f64; 2]> {
        self.world(at).map(|p| [f64::from(p.x), f64::from(p.y)])
    }

    /// In edit mode: the body or goal under `at`.
    fn handle_at(&self, at: Vec2) -> Option<Handle> {
        if !self.ui_state.editing {
            return None;
        }
        handle_at(self.timeline.scene.as_ref()?, self.point(at)?)
    }

    /// In edit mode, what a press at `at` would drag: a body or goal under it, else a new wall
    /// when a wall shape is chosen (else nothing: the drag pans).
    fn press(&self, at: Vec2) -> Option<Dragging> {
        if let Some(handle) = self.handle_at(at) {
            return Some(Dragging::Body(handle));
        }
        let drawing = self.ui_state.editing && self.ui_state.wall_shape.is_some();
        self.point(at).filter(|_| drawing).map(Dragging::Wall)
    }

    /// A drag moved to `at`: a body or goal follows it (the episode restarts from the edited
    /// scene); a wall is drawn when the drag ends.
    fn drag(&mut self, dragging: Dragging, at: Vec2) {
        if let (Dragging::Body(handle), Some(to)) = (dragging, self.point(at)) {
            self.ui_state.pending.push(LiveCommand::Edit(SceneEdit::Move { handle, to }));
        }
    }

    /// A drag ended at `at`: a wall being drawn is added.
    fn drop(&mut self, dragging: Option<Dragging>, at: Vec2) {
        if let (Some(Dragging::Wall(from)), Some(to), Some(shape)) =
            (dragging, self.point(at), self.ui_state.wall_shape)
        {
            self.ui_state.pending.push(LiveCommand::Edit(SceneEdit::AddWall { shape, from, to }));
        }
    }

    /// A tap: selects the human under `at`; in edit mode, on a wall, selects the wall, and on
    /// empty floor adds a human there.
    fn tap(&mut self, at: Vec2) {
        if self.ui_state.editing
            && self.handle_at(at).is_none()
            && let Some(point) = self.point(at)
        {
            let wall = self.timeline.scene.as_ref().and_then(|s| wall_at(s, point));
            match wall {
                Some(i) => {
                    self.ui_state.selected_wall = Some(i);
                    info!("empowernav selected wall {i}");
                }
                None => self.ui_state.pending.push(LiveCommand::Edit(SceneEdit::AddHuman(point))),
            }
            return;
        }
        self.select(at);
    }

    fn select(&mut self, at: Vec2) {
        let nearest = self.human_at(at).map(|i| (i, ()));
        if let Some((index, _)) = nearest {
            self.ui_state.selected_human = Some(index);
            self.ui_state.drawers.side = crate::live::view::Side::Teaching;
            info!("empowernav selected human {index}");
        }
    }
}

fn mouse_system(
    buttons: Res<ButtonInput<MouseButton>>,
    scroll: Res<AccumulatedMouseScroll>,
    wants: Res<EguiWantsInput>,
    window: Single<&Window, With<PrimaryWindow>>,
    mut pointers: ResMut<Pointers>,
    mut scene: Scene,
) {
    let Some(cursor) = window.cursor_position() else {
        scene.ui_state.hovered_in_scene = None;
        return;
    };
    // Pointing at a human highlights its line in the plot.
    let hovered = if wants.is_pointer_over_area() { None } else { scene.human_at(cursor) };
    if scene.ui_state.hovered_in_scene != hovered {
        scene.ui_state.hovered_in_scene = hovered;
    }
    let Pointers { mouse: gesture, mouse_drags: drags, .. } = &mut *pointers;
    if buttons.just_pressed(MouseButton::Left) && !wants.is_pointer_over_area() {
        gesture.press(cursor);
        *drags = scene.press(cursor);
    }
    if gesture.is_pressed()
        && let Some((from, to)) = gesture.moved(cursor)
    {
        match *drags {
            Some(dragging) => scene.drag(dragging, to),
            None => scene.pan(from, to),
        }
    }
    if buttons.just_released(MouseButton::Left) && gesture.is_pressed() {
        if gesture.release() {
            scene.tap(cursor);
        } else {
            scene.drop(*drags, cursor);
            scene.report();
        }
        *drags = None;
    }
    if scroll.delta.y != 0.0 && !wants.is_pointer_over_area() {
        // A wheel notch (line) zooms by 10 %; touchpads report pixels.
        let notches = match scroll.unit {
            MouseScrollUnit::Line => scroll.delta.y,
            MouseScrollUnit::Pixel => scroll.delta.y / 40.0,
        };
        scene.zoom(1.1f32.powf(notches.clamp(-10.0, 10.0)), cursor);
    }
}

fn touch_system(
    touches: Res<Touches>,
    wants: Res<EguiWantsInput>,
    mut pointers: ResMut<Pointers>,
    mut scene: Scene,
) {
    let down: Vec<_> = touches.iter().collect();
    if pointers.pinching && down.len() < 2 {
        pointers.pinching = false;
        scene.report();
    }
    for touch in touches.iter_just_pressed() {
        if pointers.finger.is_none() && !wants.is_pointer_over_area() {
            let mut gesture = PointerGesture::default();
            gesture.press(touch.position());
            pointers.finger = Some((touch.id(), gesture));
            pointers.finger_drags = scene.press(touch.position());
        }
    }
    if down.len() >= 2 && pointers.finger.is_some() {
        pointers.pinching = true;
    }
    let drags = pointers.finger_drags;
    let Some((id, gesture)) = &mut pointers.finger else { return };
    if down.len() >= 2 {
        // A pinch, from the first two fingers' last positions to their current ones.
        gesture.cancel();
        let (a, b) = (down[0], down[1]);
        let before = (scene.world(a.previous_position()), scene.world(b.previous_position()));
        let after = (scene.world(a.position()), scene.world(b.position()));
        if let ((Some(a0), Some(b0)), (Some(a1), Some(b1))) = (before, after) {
            scene.view.pinch((a0, b0), (a1, b1));
        }
    } else if let Some(touch) = touches.get_pressed(*id)
        && let Some((from, to)) = gesture.moved(touch.position())
    {
        match drags {
            Some(dragging) => scene.drag(dragging, to),
            None => scene.pan(from, to),
        }
    }
    let id = *id;
    if touches.iter_just_canceled().any(|t| t.id() == id) {
        pointers.finger = None;
        pointers.finger_drags = None;
    } else if let Some(touch) = touches.iter_just_released().find(|t| t.id() == id) {
        let was_pinch = pointers.pinching;
        let dragging = pointers.finger_drags.take();
        match pointers.finger.take().map(|(_, mut g)| (g.is_pressed(), g.release())) {
            Some((_, true)) => scene.tap(touch.position()),
            Some((true, false)) if !was_pinch => {
                scene.drop(dragging, touch.position());
                scene.report();
            }
            _ => {}
        }
    }
}
