//! Our ORCA against RVO2's own trajectories (tests/data/orca).

mod common;

use empowernav::orca::Vector2;
use empowernav::orca::replay::Scene;

fn load(path: &std::path::Path) -> Scene {
    let text = std::fs::read_to_string(path).expect("scene should be readable");
    serde_json::from_str(&text).expect("scene should parse")
}

fn max_err(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter().zip(b).flat_map(|(p, q)| [(p[0] - q[0]).abs(), (p[1] - q[1]).abs()]).fold(0.0, f64::max)
}

/// The README flags chaotic scenes as degenerate in their description.
fn is_degenerate(scene: &Scene) -> bool {
    scene.extra.get("description").and_then(|d| d.as_str()).is_some_and(|d| d.contains("degenerate"))
}

#[test]
fn reseeded_every_step_matches_rvo2_to_1e4() {
    let files = common::reference_files("orca");
    assert!(!files.is_empty());
    for path in files {
        let scene = load(&path);
        let mut sim = scene.simulator();
        let mut worst = 0.0f64;
        for (k, step) in scene.steps.iter().enumerate() {
            // Re-seed from the reference state before this doStep.
            let (positions, velocities) = if k == 0 {
                (&scene.state0.positions, &scene.state0.velocities)
            } else {
                (&scene.steps[k - 1].positions, &scene.steps[k - 1].velocities)
            };
            for (i, agent) in sim.agents.iter_mut().enumerate() {
                agent.position = Vector2::from_f64(positions[i][0], positions[i][1]);
                agent.velocity = Vector2::from_f64(velocities[i][0], velocities[i][1]);
                agent.pref_velocity =
                    Vector2::from_f64(step.pref_velocities[i][0], step.pref_velocities[i][1]);
            }
            sim.do_step();
            let ours_p: Vec<[f64; 2]> =
                sim.agents.iter().map(|a| [a.position.x.into(), a.position.y.into()]).collect();
            let ours_v: Vec<[f64; 2]> =
                sim.agents.iter().map(|a| [a.velocity.x.into(), a.velocity.y.into()]).collect();
            let err = max_err(&ours_p, &step.positions).max(max_err(&ours_v, &step.velocities));
            assert!(err <= 1e-4, "{}: step {k}: error {err:e} > 1e-4", scene.name);
            worst = worst.max(err);
        }
        eprintln!("{:<32} re-seeded: worst error {worst:e}", scene.name);
    }
}

#[test]
fn free_running_matches_rvo2_to_1e3_for_40_steps() {
    for path in common::reference_files("orca") {
        let scene = load(&path);
        let ours = scene.replay().expect("scene should replay");
        let mut worst = 0.0f64;
        let mut first_diverged = None;
        for (k, (o, r)) in ours.iter().zip(&scene.steps).enumerate() {
            let err = max_err(&o.positions, &r.positions).max(max_err(&o.velocities, &r.velocities));
            if k < 40 {
                worst = worst.max(err);
            }
            if err > 1e-3 && first_diverged.is_none() {
                first_diverged = Some(k);
            }
        }
        eprintln!(
            "{:<32} free: worst error over 40 steps {worst:e}; first step over 1e-3: {first_diverged:?}{}",
            scene.name,
            if is_degenerate(&scene) { " (degenerate)" } else { "" }
        );
        if !is_degenerate(&scene) {
            assert!(worst <= 1e-3, "{}: free-running error {worst:e} > 1e-3", scene.name);
        }
    }
}

#[test]
fn summary_of_our_replay_matches_the_generators() {
    for path in common::reference_files("orca") {
        let scene = load(&path);
        if is_degenerate(&scene) {
            continue;
        }
        let ours = scene.with_steps(scene.replay().unwrap());
        let (a, b) = (ours.summary.unwrap(), scene.summary.clone().unwrap());
        assert_eq!(a.reached_goal, b.reached_goal, "{}", scene.name);
        assert_eq!(a.first_step_all_within_radius, b.first_step_all_within_radius, "{}", scene.name);
        assert!((a.min_pairwise_gap - b.min_pairwise_gap).abs() < 1e-3, "{}", scene.name);
    }
}

/// The walls' acceptance: scenes with obstacles (doorways, corridors, pillars) follow RVO2 to
/// 1e-3 m free-running over every one of their steps (200), not only the first 40.
#[test]
fn obstacle_scenes_follow_rvo2_to_1e3_over_all_their_steps() {
    let mut seen = 0;
    for path in common::reference_files("orca") {
        let scene = load(&path);
        if scene.obstacles.is_empty() || is_degenerate(&scene) || scene.steps.len() < 200 {
            continue;
        }
        seen += 1;
        let ours = scene.replay().expect("scene should replay");
        let worst = ours
            .iter()
            .zip(&scene.steps)
            .map(|(o, r)| max_err(&o.positions, &r.positions))
            .fold(0.0, f64::max);
        eprintln!("{:<32} free over {} steps: worst position error {worst:e}", scene.name, scene.steps.len());
        assert!(worst <= 1e-3, "{}: {worst:e} m > 1e-3 m", scene.name);
    }
    assert!(seen >= 3, "the doorway, corridor and pillar scenes are in tests/data/orca");
}
