//! The scene: the simulation's own entities get circle meshes (humans coloured by their current
//! empowerment, the robot blue with a heading bar), plus goals, short trails and a red ring that
//! flashes on a human in discomfort.

use bevy::camera::visibility::RenderLayers;
use bevy::camera::{CameraOutputMode, ScalingMode, Viewport};
use bevy::prelude::*;
use bevy::render::render_resource::BlendState;
use bevy::window::PrimaryWindow;
use bevy_egui::PrimaryEguiContext;

use super::palette;
use crate::live::LiveSeries;
use crate::live::view::SceneView;
use crate::sim::{Goal, Human, Position, Radius, Robot, SceneWalls, SimClock, SimConfig, Velocity, Visible};

/// Seconds of trail behind each agent.
const TRAIL_SECONDS: f64 = 2.5;

pub struct SceneViewPlugin;

impl Plugin for SceneViewPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<SceneViewport>()
            .add_systems(Startup, setup_system)
            .add_systems(
                Update,
                (
                    walls_system,
                    decorate_new_agents_system,
                    follow_simulation_system,
                    trail_system,
                    camera_viewport_system,
                )
                    .chain()
                    .after(super::stepping::Stepping),
            )
            .add_systems(bevy_egui::EguiPrimaryContextPass, numbers_system.after(super::panels::Layout));
    }
}

/// Each human's number beside it, in the colour of its line in the plot (a toggle; the panels
/// leave the scene's area in [`SceneViewport`]).
fn numbers_system(
    mut contexts: bevy_egui::EguiContexts,
    ui_state: Res<super::UiState>,
    viewport: Res<SceneViewport>,
    timeline: Res<crate::live::LiveTimeline>,
    compare: Res<crate::live::compare::CompareMode>,
    camera: Query<(&Camera, &GlobalTransform), With<SceneCamera>>,
    humans: Query<(&Human, &Position, &Radius)>,
) -> Result {
    let (Some(area), Ok((camera, transform))) = (viewport.0, camera.single()) else { return Ok(()) };
    if !ui_state.show_indices || compare.0.is_some() {
        return Ok(());
    }
    let ctx = contexts.ctx_mut()?;
    // Within the window as it is now: the area is last layout's, and a window that just shrank
    // would put the clip (a scissor rectangle) outside the render target.
    let clip = bevy_egui::egui::Rect::from_min_max(
        bevy_egui::egui::pos2(area.min.x, area.min.y),
        bevy_egui::egui::pos2(area.max.x, area.max.y),
    )
    .intersect(ctx.viewport_rect());
    if !clip.is_positive() {
        return Ok(());
    }
    let painter = ctx
        .layer_painter(bevy_egui::egui::LayerId::new(bevy_egui::egui::Order::Background, "numbers".into()))
        .with_clip_rect(clip);
    let shown = timeline.scrubbed();
    for (human, position, radius) in &humans {
        let at = shown
            .and_then(|f| f.humans.get(human.index))
            .map_or(position.0.as_vec2(), |h| Vec2::new(h.position[0] as f32, h.position[1] as f32));
        let corner = at + Vec2::splat(radius.0 as f32 * 0.8);
        // Window coordinates (logical pixels), the viewport's offset included.
        let Ok(p) = camera.world_to_viewport(transform, corner.extend(0.0)) else { continue };
        painter.text(
            bevy_egui::egui::pos2(p.x, p.y),
            bevy_egui::egui::Align2::LEFT_BOTTOM,
            human.index.to_string(),
            bevy_egui::egui::FontId::proportional(14.0),
            palette::human_colour(human.index),
        );
    }
    Ok(())
}

/// The part of the window left to the scene by the panels (logical pixels), set by the panels.
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct SceneViewport(pub Option<Rect>);

/// Shared meshes and materials.
#[derive(Resource)]
struct SceneAssets {
    unit_circle: Handle<Mesh>,
    ring: Handle<Mesh>,
    outer_ring: Handle<Mesh>,
    bar: Handle<Mesh>,
    dot: Handle<Mesh>,
    star: Handle<Mesh>,
    scale: Vec<Handle<ColorMaterial>>,
    robot: Handle<ColorMaterial>,
    robot_hidden: Handle<ColorMaterial>,
    red: Handle<ColorMaterial>,
    goal: Handle<ColorMaterial>,
    selection: Handle<ColorMaterial>,
    trail_human: Handle<ColorMaterial>,
    trail_robot: Handle<ColorMaterial>,
    unscored: Handle<ColorMaterial>,
    square: Handle<Mesh>,
    wall: Handle<ColorMaterial>,
    wall_fill: Handle<ColorMaterial>,
}

/// A wall's drawing (an edge, or a solid polygon's inside): replaced when the scene's walls are.
#[derive(Component)]
struct WallDrawing;

/// The camera that draws the scene (egui has its own).
#[derive(Component)]
pub struct SceneCamera;

/// Goals and trail dots: despawned with their episode.
#[derive(Component)]
struct Decoration {
    born: f64,
    trail: bool,
}

/// A human's discomfort ring (a child of the human).
#[derive(Component)]
struct DiscomfortRing;

/// The ring around the human the teaching view shows (a child of the human).
#[derive(Component)]
struct SelectionRing;

fn setup_system(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<ColorMaterial>>,
    mut egui_settings: ResMut<bevy_egui::EguiGlobalSettings>,
) {
    let mut material = |c: Color| materials.add(ColorMaterial::from_color(c));
    let assets = SceneAssets {
        unit_circle: meshes.add(Circle::new(1.0)),
        ring: meshes.add(Annulus::new(1.05, 1.35)),
        outer_ring: meshes.add(Annulus::new(1.45, 1.65)),
        bar: meshes.add(Rectangle::new(1.0, 0.18)),
        dot: meshes.add(Circle::new(0.04)),
        star: meshes.add(RegularPolygon::new(0.22, 5)),
        scale: (0..palette::STEPS)
            .map(|k| material(palette::bevy_colour(palette::scale(k as f32 / (palette::STEPS - 1) as f32))))
            .collect(),
        robot: material(palette::bevy_rgb8(crate::palette::ROBOT_RGB8)),
        robot_hidden: material(palette::bevy_rgb8(crate::palette::ROBOT_RGB8).with_alpha(0.45)),
        red: material(palette::bevy_rgb8(crate::palette::DISCOMFORT_RGB8)),
        goal: material(Color::srgba(0.3, 0.3, 0.3, 0.5)),
        selection: material(Color::srgb(0.1, 0.1, 0.1)),
        trail_human: material(Color::srgba(0.35, 0.35, 0.35, 0.5)),
        trail_robot: material(palette::bevy_rgb8(crate::palette::ROBOT_RGB8).with_alpha(0.6)),
        unscored: material(Color::srgb(0.6, 0.6, 0.6)),
        square: meshes.add(Rectangle::new(1.0, 1.0)),
        wall: material(palette::bevy_rgb8(crate::palette::WALL_RGB8)),
        wall_fill: material(palette::bevy_rgb8(crate::palette::WALL_FILL_RGB8)),
    };
    commands.insert_resource(assets);
    commands.insert_resource(ClearColor(Color::srgb(0.96, 0.96, 0.94)));
    // The scene's camera: metres, the scene always fits.
    egui_settings.auto_create_primary_context = false;
    commands.spawn((
        SceneCamera,
        Camera2d,
        Projection::Orthographic(OrthographicProjection {
            scaling_mode: ScalingMode::AutoMin { min_width: 11.0, min_height: 11.0 },
            ..OrthographicProjection::default_2d()
        }),
    ));
    // egui's camera draws the panels over the whole window.
    commands.spawn((
        PrimaryEguiContext,
        Camera2d,
        RenderLayers::none(),
        Camera {
            order: 1,
            output_mode: CameraOutputMode::Write {
                blend_state: Some(BlendState::ALPHA_BLENDING),
                clear_color: ClearColorConfig::None,
            },
            clear_color: ClearColorConfig::Custom(Color::NONE),
            ..default()
        },
    ));
}

/// The scene's walls, drawn anew whenever a reset brings other walls: each edge a dark bar
/// [`crate::palette::WALL_WIDTH`] thick, each convex solid filled (under the agents).
fn walls_system(
    mut commands: Commands,
    assets: Res<SceneAssets>,
    mut meshes: ResMut<Assets<Mesh>>,
    walls: Res<SceneWalls>,
    ui_state: Res<super::UiState>,
    mut selected: Local<Option<usize>>,
    drawn: Query<Entity, With<WallDrawing>>,
) {
    if !walls.is_changed() && *selected == ui_state.selected_wall {
        return;
    }
    *selected = ui_state.selected_wall;
    for entity in &drawn {
        commands.entity(entity).despawn();
    }
    for polygon in walls.0.polygons() {
        if polygon.len() >= 3 && is_convex(polygon) {
            let vertices: Vec<Vec2> = polygon.iter().map(|p| Vec2::new(p[0] as f32, p[1] as f32)).collect();
            if let Ok(fill) = ConvexPolygon::new(vertices) {
                commands.spawn((
                    WallDrawing,
                    Mesh2d(meshes.add(fill)),
                    MeshMaterial2d(assets.wall_fill.clone()),
                    Transform::from_xyz(0.0, 0.0, -0.2),
                ));
            }
        }
    }
    let edges = walls
        .0
        .polygons()
        .iter()
        .enumerate()
        .flat_map(|(i, p)| crate::walls::polygon_edges(p).map(move |(a, b)| (i, a, b)));
    for (polygon, a, b) in edges {
        let material = if Some(polygon) == *selected { assets.red.clone() } else { assets.wall.clone() };
        let point = |p: [f64; 2]| Vec2::new(p[0] as f32, p[1] as f32);
        let (a, b) = (point(a), point(b));
        let along = b - a;
        let width = crate::palette::WALL_WIDTH as f32;
        commands.spawn((
            WallDrawing,
            Mesh2d(assets.square.clone()),
            MeshMaterial2d(material),
            Transform::from_translation(((a + b) / 2.0).extend(-0.1))
                .with_rotation(Quat::from_rotation_z(along.y.atan2(along.x)))
                .with_scale(Vec3::new(along.length() + width, width, 1.0)),
        ));
    }
}

/// Whether a counter-clockwise polygon is convex (every turn left).
fn is_convex(polygon: &[[f64; 2]]) -> bool {
    let n = polygon.len();
    (0..n).all(|i| {
        let (a, b, c) = (polygon[i], polygon[(i + 1) % n], polygon[(i + 2) % n]);
        (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) >= 0.0
    })
}

type NewAgent = (Entity, &'static Radius, &'static Goal, Option<&'static Human>);
/// Humans and the robot.
type AnyAgent = Or<(With<Human>, With<Robot>)>;
type JustSpawned = Or<(Added<Human>, Added<Robot>)>;

/// New agents (a new episode) get their meshes; the old episode's goals and trails go.
fn decorate_new_agents_system(
    mut commands: Commands,
    assets: Res<SceneAssets>,
    new_agents: Query<NewAgent, JustSpawned>,
    decorations: Query<Entity, With<Decoration>>,
    clock: Res<SimClock>,
) {
    if new_agents.is_empty() {
        return;
    }
    for entity in &decorations {
        commands.entity(entity).despawn();
    }
    for (entity, radius, goal, human) in &new_agents {
        let r = radius.0 as f32;
        let goal_at = goal.0.as_vec2();
        match human {
            Some(_) => {
                commands
                    .entity(entity)
                    .insert((
                        Mesh2d(assets.unit_circle.clone()),
                        MeshMaterial2d(assets.unscored.clone()),
                        Transform::from_scale(Vec3::splat(r)),
                    ))
                    .with_children(|c| {
                        c.spawn((
                            DiscomfortRing,
                            Mesh2d(assets.ring.clone()),
                            MeshMaterial2d(assets.red.clone()),
                            Transform::from_xyz(0.0, 0.0, 0.5),
                            Visibility::Hidden,
                        ));
                        c.spawn((
                            SelectionRing,
                            Mesh2d(assets.outer_ring.clone()),
                            MeshMaterial2d(assets.selection.clone()),
                            Transform::from_xyz(0.0, 0.0, 0.5),
                            Visibility::Hidden,
                        ));
                    });
                commands.spawn((
                    Decoration { born: clock.global_time, trail: false },
                    Mesh2d(assets.dot.clone()),
                    MeshMaterial2d(assets.goal.clone()),
                    Transform::from_translation(goal_at.extend(1.0)).with_scale(Vec3::splat(2.0)),
                ));
            }
            None => {
                commands
                    .entity(entity)
                    .insert((
                        Mesh2d(assets.unit_circle.clone()),
                        MeshMaterial2d(assets.robot.clone()),
                        Transform::from_scale(Vec3::splat(r)),
                    ))
                    .with_children(|c| {
                        // The heading: a bar from the centre to the rim along local +x.
                        c.spawn((
                            Mesh2d(assets.bar.clone()),
                            MeshMaterial2d(assets.red.clone()),
                            Transform::from_xyz(0.5, 0.0, 0.5),
                        ));
                    });
                commands.spawn((
                    Decoration { born: clock.global_time, trail: false },
                    Mesh2d(assets.star.clone()),
                    MeshMaterial2d(assets.red.clone()),
                    Transform::from_translation(goal_at.extend(1.0)),
                ));
            }
        }
    }
}

type HumanView = (
    &'static Human,
    &'static Position,
    &'static Radius,
    &'static mut Transform,
    &'static mut MeshMaterial2d<ColorMaterial>,
    &'static Children,
);
type RobotView = (
    &'static Position,
    &'static Velocity,
    &'static Radius,
    &'static Visible,
    &'static mut Transform,
    &'static mut MeshMaterial2d<ColorMaterial>,
);

/// What the scene follows: the session's series and timeline, and the UI's selection.
#[derive(bevy::ecs::system::SystemParam)]
struct Shown<'w> {
    settings: Res<'w, crate::live::LiveSettings>,
    series: Res<'w, LiveSeries>,
    timeline: Res<'w, crate::live::LiveTimeline>,
    ui_state: Res<'w, super::UiState>,
    sim: Res<'w, SimConfig>,
}

/// Every frame: positions, the robot's heading and visibility, empowerment colours, rings.
fn follow_simulation_system(
    assets: Res<SceneAssets>,
    shown: Shown,
    mut humans: Query<HumanView, Without<Robot>>,
    mut robot: Query<RobotView, (With<Robot>, Without<Human>)>,
    mut rings: Query<&mut Visibility, (With<DiscomfortRing>, Without<SelectionRing>)>,
    mut selection: Query<&mut Visibility, (With<SelectionRing>, Without<DiscomfortRing>)>,
) {
    let Shown { settings, series, timeline, ui_state, sim } = shown;
    let discomfort_dist = sim.config.env.discomfort_dist;
    // Scrubbed back: the kept step, not the world's (which stays at the head).
    let shown = timeline.scrubbed();
    // Coloured by the last scored state at or before the step shown (the head is not scored yet).
    let coloured = timeline.coloured_by();
    for (human, position, radius, mut transform, mut material, children) in &mut humans {
        let at = match shown.and_then(|f| f.humans.get(human.index)) {
            Some(h) => Vec2::new(h.position[0] as f32, h.position[1] as f32),
            None => position.0.as_vec2(),
        };
        let value = coloured.and_then(|f| f.value(human.index, settings.measure));
        transform.translation = at.extend(2.0);
        transform.scale = Vec3::splat(radius.0 as f32);
        let wanted = match value {
            Some(e) => &assets.scale[palette::step_in(e, settings.measure.scale().range)],
            None => &assets.unscored,
        };
        if material.0 != *wanted {
            material.0 = wanted.clone();
        }
        let flashing = match shown {
            Some(f) => f.discomforted(discomfort_dist).contains(&human.index),
            None => series.discomforted_now.contains(&human.index),
        };
        // The selection ring also marks the human whose line the pointer is on.
        let selected =
            ui_state.selected_human == Some(human.index) || ui_state.hovered() == Some(human.index);
        let show = |on: bool| if on { Visibility::Inherited } else { Visibility::Hidden };
        for child in children.iter() {
            if let Ok(mut visibility) = rings.get_mut(child) {
                *visibility = show(flashing);
            }
            if let Ok(mut visibility) = selection.get_mut(child) {
                *visibility = show(selected);
            }
        }
    }
    if let Ok((position, velocity, radius, visible, mut transform, mut material)) = robot.single_mut() {
        let (at, v) = match shown.and_then(|f| f.robot.as_ref()) {
            Some(r) => (bevy::math::DVec2::from(r.position), bevy::math::DVec2::from(r.velocity)),
            None => (position.0, velocity.0),
        };
        transform.translation = at.as_vec2().extend(2.5);
        transform.scale = Vec3::splat(radius.0 as f32);
        if v.length_squared() > 1e-12 {
            transform.rotation = Quat::from_rotation_z(v.y.atan2(v.x) as f32);
        }
        let wanted = if visible.0 { &assets.robot } else { &assets.robot_hidden };
        if material.0 != *wanted {
            material.0 = wanted.clone();
        }
    }
}

/// A dot behind every agent each step; dots older than [`TRAIL_SECONDS`] go.
fn trail_system(
    mut commands: Commands,
    assets: Res<SceneAssets>,
    clock: Res<SimClock>,
    mut last_step: Local<Option<usize>>,
    agents: Query<(&Position, Has<Robot>), AnyAgent>,
    dots: Query<(Entity, &Decoration)>,
) {
    if *last_step == Some(clock.step) {
        return;
    }
    *last_step = Some(clock.step);
    for (entity, dot) in &dots {
        if dot.trail && (clock.global_time - dot.born > TRAIL_SECONDS || dot.born > clock.global_time) {
            commands.entity(entity).despawn();
        }
    }
    for (position, is_robot) in &agents {
        let material = if is_robot { &assets.trail_robot } else { &assets.trail_human };
        commands.spawn((
            Decoration { born: clock.global_time, trail: true },
            Mesh2d(assets.dot.clone()),
            MeshMaterial2d(material.clone()),
            Transform::from_translation(position.0.as_vec2().extend(0.0)),
        ));
    }
}

/// The scene camera renders into the area the panels leave: at zoom 1 the whole scene fits, then
/// the user's pan and zoom ([`SceneView`]).
fn camera_viewport_system(
    viewport: Res<SceneViewport>,
    view: Res<SceneView>,
    sim: Res<SimConfig>,
    window: Single<&Window, With<PrimaryWindow>>,
    mut camera: Query<(&mut Camera, &mut Projection, &mut Transform), With<SceneCamera>>,
) {
    let Ok((mut camera, mut projection, mut transform)) = camera.single_mut() else { return };
    if transform.translation.truncate() != view.centre {
        transform.translation = view.centre.extend(transform.translation.z);
    }
    let scale = window.scale_factor();
    let physical = UVec2::new(window.physical_width(), window.physical_height());
    camera.viewport = viewport.0.and_then(|rect| {
        let min = (rect.min * scale).as_uvec2().min(physical);
        let max = (rect.max * scale).as_uvec2().min(physical);
        (max.x > min.x + 8 && max.y > min.y + 8).then(|| Viewport {
            physical_position: min,
            physical_size: max - min,
            ..default()
        })
    });
    let s = &sim.config.scenario;
    let extent = 2.0 * (s.circle_radius.max(s.square_width / 2.0) as f32 + 1.5);
    if let Projection::Orthographic(ortho) = &mut *projection {
        let current = match ortho.scaling_mode {
            ScalingMode::AutoMin { min_width, .. } => Some(min_width),
            _ => None,
        };
        if current != Some(extent) {
            ortho.scaling_mode = ScalingMode::AutoMin { min_width: extent, min_height: extent };
        }
        if ortho.scale != view.projection_scale() {
            ortho.scale = view.projection_scale();
        }
    }
}

/// The world point under a window position (logical pixels), if it is in the scene.
pub fn world_at(camera: &Camera, transform: &GlobalTransform, window_position: Vec2) -> Option<Vec2> {
    camera.viewport_to_world_2d(transform, window_position - camera.logical_viewport_rect()?.min).ok()
}
