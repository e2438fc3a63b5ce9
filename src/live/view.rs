//! The scene's pan and zoom, and how a pointer's press, moves and release become a tap or a drag:
//! UI state (not simulation state), plain math, so the visualiser's gestures are tested headless.
//! Mouse and touch share it: a tap selects a human, a drag pans, a wheel or a pinch zooms about
//! the point under the pointer.

use bevy::math::Vec2;
use bevy::prelude::Resource;

/// How far in or out the scene can be zoomed (1 = the whole scene fits the viewport).
pub const ZOOM_RANGE: (f32, f32) = (0.5, 8.0);

/// A press that moves less than this (logical pixels) before its release is a tap, not a drag.
pub const TAP_SLOP: f32 = 8.0;

/// The scene camera's pan (the world point at the viewport's centre, metres) and zoom.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct SceneView {
    pub centre: Vec2,
    pub zoom: f32,
}

impl Default for SceneView {
    fn default() -> Self {
        Self { centre: Vec2::ZERO, zoom: 1.0 }
    }
}

impl SceneView {
    /// Moves the view so that what was under the pointer stays under it after the pointer moved by
    /// `world_delta` (the world point now under the pointer minus the one before).
    pub fn pan(&mut self, world_delta: Vec2) {
        if world_delta.is_finite() {
            self.centre -= world_delta;
        }
    }

    /// Zooms by `factor` (clamped to [`ZOOM_RANGE`]) keeping the world point `anchor` where it is
    /// on screen.
    pub fn zoom_about(&mut self, factor: f32, anchor: Vec2) {
        if !(factor.is_finite() && factor > 0.0 && anchor.is_finite()) {
            return;
        }
        let zoom = (self.zoom * factor).clamp(ZOOM_RANGE.0, ZOOM_RANGE.1);
        let applied = zoom / self.zoom;
        self.centre = anchor + (self.centre - anchor) / applied;
        self.zoom = zoom;
    }

    /// A two-finger pinch: the fingers' midpoint pans the view and their spread zooms it. The
    /// arguments are world points under the fingers before (`a0`, `b0`) and after (`a1`, `b1`) the
    /// move, all measured with the view as it was.
    pub fn pinch(&mut self, (a0, b0): (Vec2, Vec2), (a1, b1): (Vec2, Vec2)) {
        let (before, after) = (a0.distance(b0), a1.distance(b1));
        let (mid0, mid1) = ((a0 + b0) / 2.0, (a1 + b1) / 2.0);
        self.pan(mid1 - mid0);
        if before > 1e-6 {
            // After the pan, the old midpoint is under the fingers' new midpoint.
            self.zoom_about(after / before, mid0);
        }
    }

    /// The orthographic projection's scale that shows this zoom.
    pub fn projection_scale(&self) -> f32 {
        1.0 / self.zoom
    }
}

/// One pointer's press-to-release: a tap (released near where it was pressed) or a drag.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointerGesture {
    pressed_at: Option<Vec2>,
    last: Vec2,
    dragging: bool,
}

impl PointerGesture {
    /// The pointer went down at `at` (logical pixels).
    pub fn press(&mut self, at: Vec2) {
        *self = Self { pressed_at: Some(at), last: at, dragging: false };
    }

    /// The pointer moved to `at`: the (from, to) stretch to pan by, once it has moved past
    /// [`TAP_SLOP`] from the press (a tap that shakes a little is still a tap).
    pub fn moved(&mut self, at: Vec2) -> Option<(Vec2, Vec2)> {
        let pressed = self.pressed_at?;
        if !self.dragging && at.distance(pressed) > TAP_SLOP {
            self.dragging = true;
        }
        let from = std::mem::replace(&mut self.last, at);
        self.dragging.then_some((from, at))
    }

    /// The pointer went up: true when the whole press was a tap.
    pub fn release(&mut self) -> bool {
        let tap = self.pressed_at.is_some() && !self.dragging;
        *self = Self::default();
        tap
    }

    /// Another finger joined (a pinch): this press is no longer a tap or a one-finger drag.
    pub fn cancel(&mut self) {
        *self = Self::default();
    }

    pub fn is_pressed(&self) -> bool {
        self.pressed_at.is_some()
    }
}

/// Windows at least this wide (logical points) show the controls, the teaching view and the plot
/// side by side.
pub const WIDE: f32 = 1100.0;
/// Narrower than this (a phone), the controls start closed and the side panels are drawers over
/// most of the width.
pub const NARROW: f32 = 720.0;
/// The top bar's height in narrower windows (its toggles open the side panel and the plot).
pub const BAR_HEIGHT: f32 = 34.0;

/// Which side panel a window narrower than [`WIDE`] shows (one at a time).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Side {
    /// The controls in a medium window, nothing on a phone.
    #[default]
    Auto,
    Closed,
    Controls,
    Teaching,
}

/// What the user has opened or closed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Drawers {
    pub side: Side,
    pub plots: bool,
}

impl Default for Drawers {
    fn default() -> Self {
        Self { side: Side::Auto, plots: true }
    }
}

/// Where the panels go in a window: sizes in logical points, `None` = not shown.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PanelPlan {
    /// A top bar with the toggles (windows narrower than [`WIDE`]).
    pub bar: bool,
    pub controls: Option<f32>,
    pub teaching: Option<f32>,
    pub plots: Option<f32>,
}

impl PanelPlan {
    /// The panels for a `width` x `height` window; `selected`: a human is selected.
    pub fn of(width: f32, height: f32, drawers: Drawers, selected: bool) -> Self {
        let plots_height =
            |share: f32, lo: f32, hi: f32| drawers.plots.then(|| (share * height).clamp(lo, hi));
        if width >= WIDE {
            return Self {
                bar: false,
                controls: Some(290.0),
                teaching: selected.then_some(340.0),
                plots: plots_height(0.3, 160.0, 260.0),
            };
        }
        let narrow = width < NARROW;
        let side = match drawers.side {
            Side::Auto if narrow => Side::Closed,
            Side::Auto => Side::Controls,
            Side::Teaching if !selected => Side::Closed,
            side => side,
        };
        let (controls, teaching) =
            if narrow { ((0.9 * width).min(340.0), (0.9 * width).min(360.0)) } else { (270.0, 330.0) };
        Self {
            bar: true,
            controls: (side == Side::Controls).then_some(controls),
            teaching: (side == Side::Teaching).then_some(teaching),
            plots: if narrow { plots_height(0.28, 120.0, 240.0) } else { plots_height(0.28, 140.0, 220.0) },
        }
    }

    /// The scene's share of the window's area.
    pub fn scene_share(&self, width: f32, height: f32) -> f32 {
        let w = width - self.controls.unwrap_or(0.0) - self.teaching.unwrap_or(0.0);
        let h = height - self.plots.unwrap_or(0.0) - if self.bar { BAR_HEIGHT } else { 0.0 };
        (w.max(0.0) * h.max(0.0)) / (width * height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoom_keeps_the_anchor_in_place() {
        let mut view = SceneView { centre: Vec2::new(1.0, -2.0), zoom: 1.5 };
        let anchor = Vec2::new(3.0, 1.0);
        // The anchor's offset from the centre, in screen units (metres x zoom), must not change.
        let before = (anchor - view.centre) * view.zoom;
        view.zoom_about(2.0, anchor);
        assert!((view.zoom - 3.0).abs() < 1e-6);
        assert!(((anchor - view.centre) * view.zoom - before).length() < 1e-5);
    }

    #[test]
    fn zoom_is_clamped_and_refuses_nonsense() {
        let mut view = SceneView::default();
        view.zoom_about(1e9, Vec2::new(1.0, 1.0));
        assert_eq!(view.zoom, ZOOM_RANGE.1);
        view.zoom_about(1e-9, Vec2::ZERO);
        assert_eq!(view.zoom, ZOOM_RANGE.0);
        let before = view;
        view.zoom_about(f32::NAN, Vec2::ZERO);
        view.zoom_about(-2.0, Vec2::ZERO);
        view.zoom_about(2.0, Vec2::new(f32::INFINITY, 0.0));
        view.pan(Vec2::new(f32::NAN, 1.0));
        assert_eq!(view, before);
    }

    #[test]
    fn a_drag_moves_the_scene_with_the_pointer() {
        let mut view = SceneView::default();
        // The pointer moved from world (0, 0) to world (1, 0): the scene follows, so the centre
        // now shows what was 1 m to the left.
        view.pan(Vec2::new(1.0, 0.0));
        assert_eq!(view.centre, Vec2::new(-1.0, 0.0));
    }

    #[test]
    fn a_pinch_spreading_the_fingers_zooms_in_about_them() {
        let mut view = SceneView::default();
        let (a0, b0) = (Vec2::new(1.0, 1.0), Vec2::new(3.0, 1.0));
        let (a1, b1) = (Vec2::new(0.0, 1.0), Vec2::new(4.0, 1.0));
        view.pinch((a0, b0), (a1, b1));
        assert!((view.zoom - 2.0).abs() < 1e-6);
        // The midpoint (2, 1) stayed under the fingers' midpoint, which did not move.
        let mid = Vec2::new(2.0, 1.0);
        assert!(((mid - view.centre) * view.zoom - mid).length() < 1e-5);
    }

    #[test]
    fn taps_and_drags_are_told_apart() {
        let mut g = PointerGesture::default();
        g.press(Vec2::new(100.0, 100.0));
        assert_eq!(g.moved(Vec2::new(103.0, 102.0)), None, "a shaky tap does not pan");
        assert!(g.release(), "released near the press: a tap");

        g.press(Vec2::new(100.0, 100.0));
        assert_eq!(g.moved(Vec2::new(105.0, 100.0)), None);
        assert_eq!(
            g.moved(Vec2::new(120.0, 100.0)),
            Some((Vec2::new(105.0, 100.0), Vec2::new(120.0, 100.0)))
        );
        assert_eq!(
            g.moved(Vec2::new(121.0, 100.0)),
            Some((Vec2::new(120.0, 100.0), Vec2::new(121.0, 100.0)))
        );
        assert!(!g.release(), "a drag is not a tap");

        g.press(Vec2::ZERO);
        g.cancel();
        assert!(!g.release(), "a press that became a pinch is not a tap");
        assert!(!g.release(), "a release without a press is not a tap");
        assert_eq!(g.moved(Vec2::new(50.0, 0.0)), None);
    }
    #[test]
    fn the_scene_stays_the_main_thing_at_every_size() {
        let closed = Drawers::default();
        for (w, h) in [(1280.0, 800.0), (1024.0, 768.0), (390.0, 844.0), (1000.0, 700.0)] {
            for selected in [false, true] {
                let plan = PanelPlan::of(w, h, closed, selected);
                let share = plan.scene_share(w, h);
                assert!(
                    share >= 0.35,
                    "{w}x{h} (selected {selected}): the scene has {share:.2} of the window"
                );
                let side = plan.controls.unwrap_or(0.0) + plan.teaching.unwrap_or(0.0);
                assert!(side <= 0.6 * w, "{w}x{h}: the side panels take {side} of {w}");
            }
        }
    }

    #[test]
    fn narrow_windows_show_one_drawer_at_a_time() {
        // A phone starts with the scene and the plot under it, the controls behind a toggle.
        let phone = PanelPlan::of(390.0, 844.0, Drawers::default(), false);
        assert_eq!((phone.bar, phone.controls, phone.teaching), (true, None, None));
        assert!(phone.plots.is_some());
        let controls = Drawers { side: Side::Controls, plots: true };
        let plan = PanelPlan::of(390.0, 844.0, controls, true);
        assert!(plan.controls.is_some_and(|w| w <= 351.0) && plan.teaching.is_none());
        // A selected human's view replaces the controls in a medium window.
        let teaching = Drawers { side: Side::Teaching, plots: false };
        let plan = PanelPlan::of(1024.0, 768.0, teaching, true);
        assert_eq!((plan.controls, plan.teaching.is_some(), plan.plots), (None, true, None));
        // With nobody selected there is no teaching view to show.
        assert_eq!(PanelPlan::of(1024.0, 768.0, teaching, false).teaching, None);
        // Wide windows show everything side by side.
        let wide = PanelPlan::of(1280.0, 800.0, Drawers::default(), true);
        assert!(!wide.bar && wide.controls.is_some() && wide.teaching.is_some() && wide.plots.is_some());
    }
}
