//! The step's systems: sense -> act -> judge -> move -> score (CrowdNav's `env.step` order).
//! Each gathers its inputs from queries, calls plain functions, and writes results back.

use bevy::math::DVec2;
use bevy::prelude::*;

use super::components::*;
use super::resources::*;
use crate::config::{CollisionRule, HumanPolicyKind};
use crate::metrics::{Outcome, StepEvent, point_to_segment_dist};
use crate::orca::crowdnav::CrowdNavOrca;
use crate::policy::linear::linear_velocity;
use crate::policy::orca::orca_velocity;
use crate::policy::{ObservableState, RobotObservation};

/// Sense: snapshot every agent's state at the start of the step.
pub fn sense_system(
    mut snapshot: ResMut<Snapshot>,
    humans: Query<(&Human, AgentStateQuery)>,
    robot: Query<(AgentStateQuery, &Visible), With<Robot>>,
) {
    let snapshot = &mut *snapshot;
    let count = humans.iter().count();
    snapshot.humans.clear();
    snapshot.humans.resize(count, Default::default());
    for (human, state) in &humans {
        snapshot.humans[human.index] = full_state(state);
    }
    snapshot.human_observables.clear();
    snapshot.human_observables.extend(snapshot.humans.iter().map(|&h| ObservableState::from(h)));
    if let Ok((state, visible)) = robot.single() {
        snapshot.robot = full_state(state);
        snapshot.robot_visible = visible.0;
    }
}

/// Per-thread ORCA buffers for the humans.
#[derive(Resource, Default)]
pub struct HumanOrcaScratch {
    orca: CrowdNavOrca,
    others: Vec<ObservableState>,
}

/// Act (humans): each human's velocity from the snapshot; each sees the other humans, and the
/// robot only when it is visible.
pub fn human_act_system(
    snapshot: Res<Snapshot>,
    sim: Res<SimConfig>,
    walls: Res<SceneWalls>,
    mut scratch: ResMut<HumanOrcaScratch>,
    mut humans: Query<(&Human, &mut Action, Option<&Controlled>)>,
) {
    let dt = sim.config.env.time_step;
    let HumanOrcaScratch { orca, others } = &mut *scratch;
    for (human, mut action, controlled) in &mut humans {
        let me = &snapshot.humans[human.index];
        if let Some(Controlled(v)) = controlled {
            // A person's command, at most at the human's preferred speed.
            let speed = v.length();
            action.0 = if speed > me.v_pref && speed > 0.0 { *v * (me.v_pref / speed) } else { *v };
            continue;
        }
        action.0 = match sim.config.humans.policy {
            HumanPolicyKind::Linear => linear_velocity(me.position, me.goal, me.v_pref),
            HumanPolicyKind::Orca => {
                others.clear();
                others.extend(
                    snapshot
                        .human_observables
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != human.index)
                        .map(|(_, o)| *o),
                );
                if snapshot.robot_visible {
                    others.push(snapshot.robot.into());
                }
                orca_velocity(orca, me, others.iter(), &walls.0, &sim.human_orca, dt)
            }
        };
    }
}

/// Act (robot): its policy's velocity from the robot's observation, with the humans' next states
/// (their actions are already chosen: this system runs after the humans').
pub fn robot_act_system(
    snapshot: Res<Snapshot>,
    sim: Res<SimConfig>,
    (clock, walls, route): (Res<SimClock>, Res<SceneWalls>, Res<super::RobotRoute>),
    mut lookahead: Local<Vec<ObservableState>>,
    humans: Query<(&Human, &Action), Without<Robot>>,
    mut robot: Query<(&mut RobotBrain, &mut Action), With<Robot>>,
    mut episode: ResMut<Episode>,
) {
    let Ok((mut brain, mut action)) = robot.single_mut() else { return };
    let dt = sim.config.env.time_step;
    lookahead.clear();
    lookahead.extend(snapshot.human_observables.iter().copied());
    for (human, a) in &humans {
        let h = &mut lookahead[human.index];
        h.position += a.0 * dt;
        h.velocity = a.0;
    }
    let ob = RobotObservation {
        robot: snapshot.robot,
        humans: &snapshot.human_observables,
        time_step: dt,
        global_time: clock.global_time,
        human_next: Some(&lookahead),
        walls: &walls.0,
        waypoint: route.waypoint(&walls.0, &snapshot.robot),
    };
    action.0 = brain.0.act(&ob);
    if let Some(why) = brain.0.failure()
        && episode.policy_failure.is_none()
    {
        episode.policy_failure = Some(crate::sim::PolicyFailure { step: clock.step, why });
    }
}

/// Judge: collision over the step, goal, timeout and danger, in CrowdNav's priority order.
pub fn judge_system(
    snapshot: Res<Snapshot>,
    sim: Res<SimConfig>,
    clock: Res<SimClock>,
    walls: Res<SceneWalls>,
    mut judgement: ResMut<StepJudgement>,
    mut episode: ResMut<Episode>,
    robot: Query<&Action, With<Robot>>,
) {
    let env = &sim.config.env;
    let dt = env.time_step;
    let robot_state = &snapshot.robot;
    let action = robot.single().map(|a| a.0).unwrap_or(DVec2::ZERO);

    // Relative motion over the step: the human's current velocity minus the robot's action.
    let judgement = &mut *judgement;
    judgement.gaps.clear();
    let mut collision = false;
    let mut dmin = f64::INFINITY;
    for human in &snapshot.humans {
        let px = human.position.x - robot_state.position.x;
        let py = human.position.y - robot_state.position.y;
        let vx = human.velocity.x - action.x;
        let vy = human.velocity.y - action.y;
        let ex = px + vx * dt;
        let ey = py + vy * dt;
        let gap = point_to_segment_dist(px, py, ex, ey, 0.0, 0.0) - human.radius - robot_state.radius;
        judgement.gaps.push(gap);
        if gap < 0.0 {
            collision = true;
        } else if !collision && gap < dmin {
            dmin = gap;
        }
    }

    let end = robot_state.position + action * dt;
    // A robot whose body touches a wall over the step has collided, as with a human.
    if !walls.0.is_empty() && walls.0.clearance_along(robot_state.position, end) < robot_state.radius {
        collision = true;
    }
    let reaching_goal = (end - robot_state.goal).length() < robot_state.radius;

    let (reward, event) = if clock.global_time >= env.time_limit - 1.0 {
        (0.0, StepEvent::Done(Outcome::Timeout))
    } else if collision {
        (env.collision_penalty, StepEvent::Done(Outcome::Collision))
    } else if reaching_goal {
        (env.success_reward, StepEvent::Done(Outcome::Success))
    } else if dmin < env.discomfort_dist {
        ((dmin - env.discomfort_dist) * env.discomfort_penalty_factor * dt, StepEvent::Danger(dmin))
    } else {
        (0.0, StepEvent::Nothing)
    };
    judgement.reward = reward;
    judgement.event = event;
    if let StepEvent::Done(outcome) = event
        && !(outcome == Outcome::Collision && env.collision == CollisionRule::Continue)
    {
        episode.outcome = Some(outcome);
    }
}

/// What the move phase changes: the action becomes velocity and position; humans note arrival.
type MoveQuery = (
    &'static Action,
    &'static mut Position,
    &'static mut Velocity,
    &'static mut Goal,
    &'static Radius,
    Option<&'static mut ReachedGoal>,
    Option<&'static mut Route>,
);

/// Move: every agent takes its action (also on the terminal step, as CrowdNav does), stopping at
/// a wall it would pass through (its velocity then is what it moved), then the humans that
/// reached their goal for the first time note when.
pub fn move_system(
    sim: Res<SimConfig>,
    walls: Res<SceneWalls>,
    mut clock: ResMut<SimClock>,
    mut agents: Query<MoveQuery>,
) {
    let dt = sim.config.env.time_step;
    clock.global_time += dt;
    clock.step += 1;
    for (action, mut position, mut velocity, mut goal, radius, reached, route) in &mut agents {
        let free = DVec2::new(position.0.x + action.0.x * dt, position.0.y + action.0.y * dt);
        let end = walls.0.moved(position.0, action.0, radius.0, dt);
        velocity.0 = if end == free { action.0 } else { (end - position.0) / dt };
        position.0 = end;
        let mut on_route = false;
        if let Some(mut route) = route
            && !route.0.is_empty()
        {
            if (position.0 - goal.0).length() < WAYPOINT_REACHED {
                goal.0 = route.0.remove(0);
            }
            on_route = !route.0.is_empty();
        }
        if let Some(mut reached) = reached
            && !on_route
            && reached.0.is_none()
            && (position.0 - goal.0).length() < radius.0
        {
            reached.0 = Some(clock.global_time);
        }
    }
}

/// Score: the episode's metrics from this step's judgement.
pub fn metrics_system(
    sim: Res<SimConfig>,
    clock: Res<SimClock>,
    judgement: Res<StepJudgement>,
    mut episode: ResMut<Episode>,
    robot: Query<&Velocity, With<Robot>>,
) {
    let velocity = robot.single().map(|v| v.0).unwrap_or(DVec2::ZERO);
    episode.metrics.record_step(
        &sim.thresholds,
        velocity.to_array(),
        &judgement.gaps,
        judgement.reward,
        judgement.event,
        clock.global_time,
    );
}
