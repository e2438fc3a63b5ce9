//! Property tests of ORCA on random, messy scenes: overlapping starts, goals at the start,
//! 0 to 50 agents. No NaN, no panic, no agent faster than its max speed.

use empowernav::orca::crowdnav::{CrowdNavOrca, CrowdNavOrcaParams, ObservedAgent, SelfState};
use empowernav::orca::{Obstacles, OrcaAgent, Simulator, Vector2};
use proptest::prelude::*;

fn agent_strategy() -> impl Strategy<Value = (f32, f32, f32, f32, f32, f32, bool)> {
    (
        -2.0f32..2.0,  // x: a small area, so starts overlap
        -2.0f32..2.0,  // y
        -3.0f32..3.0,  // goal x
        -3.0f32..3.0,  // goal y
        0.0f32..0.5,   // radius (0 included)
        0.0f32..1.5,   // max speed (0 included)
        any::<bool>(), // goal at the start
    )
}

fn simulator(agents: &[(f32, f32, f32, f32, f32, f32, bool)], duplicate_first: bool) -> Simulator {
    let mut list: Vec<OrcaAgent> = agents
        .iter()
        .map(|&(x, y, gx, gy, radius, max_speed, at_goal)| {
            let position = Vector2::new(x, y);
            let goal = if at_goal { position } else { Vector2::new(gx, gy) };
            OrcaAgent {
                position,
                pref_velocity: goal - position,
                radius,
                max_speed,
                neighbor_dist: 10.0,
                max_neighbors: 10,
                time_horizon: 5.0,
                time_horizon_obst: 5.0,
                ..Default::default()
            }
        })
        .collect();
    if duplicate_first && !list.is_empty() {
        // Two agents at exactly the same place with the same velocity.
        list.push(list[0]);
    }
    let square = vec![
        Vector2::new(-0.5, -0.5),
        Vector2::new(0.5, -0.5),
        Vector2::new(0.5, 0.5),
        Vector2::new(-0.5, 0.5),
    ];
    Simulator::new(0.25, list, Obstacles::new(&[square]))
}

/// Steps a scene 10 times and checks every velocity: finite, and at most `max_speed * slack + 1e-5`.
fn check(mut sim: Simulator, slack: f32) -> Result<(), TestCaseError> {
    for _ in 0..10 {
        sim.do_step();
        for a in &sim.agents {
            prop_assert!(a.position.is_finite() && a.velocity.is_finite(), "NaN in {:?}", a);
            let speed = (a.velocity.x * a.velocity.x + a.velocity.y * a.velocity.y).sqrt();
            prop_assert!(speed <= a.max_speed * slack + 1e-5, "speed {} > max {}", speed, a.max_speed);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn strict_orca_stays_finite_and_within_max_speed(
        agents in prop::collection::vec(agent_strategy(), 0..=50),
        duplicate in any::<bool>(),
    ) {
        let mut sim = simulator(&agents, duplicate);
        sim.strict_max_speed = true;
        check(sim, 1.0)?;
    }

    /// RVO2's own arithmetic may overshoot the speed circle when agents overlap (by 2% seen
    /// here), so the RVO2-exact mode is only held to finiteness.
    #[test]
    fn rvo2_exact_orca_stays_finite(
        agents in prop::collection::vec(agent_strategy(), 0..=50),
        duplicate in any::<bool>(),
    ) {
        check(simulator(&agents, duplicate), f32::INFINITY)?;
    }

    #[test]
    fn crowdnav_orca_stays_finite_and_within_v_pref(
        agents in prop::collection::vec(agent_strategy(), 1..=50),
    ) {
        let mut orca = CrowdNavOrca::default();
        let params = CrowdNavOrcaParams { strict_max_speed: true, ..Default::default() };
        let states: Vec<SelfState> = agents
            .iter()
            .map(|&(x, y, gx, gy, r, v, at_goal)| SelfState {
                position: [x.into(), y.into()],
                velocity: [0.0, 0.0],
                goal: if at_goal { [x.into(), y.into()] } else { [gx.into(), gy.into()] },
                radius: r.into(),
                v_pref: v.into(),
            })
            .collect();
        for (i, me) in states.iter().enumerate() {
            let others = states.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, s)| ObservedAgent {
                position: s.position,
                velocity: s.velocity,
                radius: s.radius,
            });
            let [vx, vy] = orca.action(me, others, &Default::default(), &params, 0.25);
            prop_assert!(vx.is_finite() && vy.is_finite());
            prop_assert!((vx * vx + vy * vy).sqrt() <= me.v_pref + 1e-5);
        }
    }
}
