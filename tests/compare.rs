//! Compare mode and its timeline, headless: lockstep panes equal separate runs step for step,
//! scrubbing then playing gives an uninterrupted run's states, the worst moments are ranked right,
//! and bad pane lists are refused.

use empowernav::config::{Config, RobotPolicyKind};
use empowernav::empowerment::Measure;
use empowernav::live::LiveModels;
use empowernav::live::compare::{Compare, PaneRobot};
use empowernav::scenario::generate;
use empowernav::sim::Env;
use std::path::PathBuf;

fn models() -> LiveModels {
    LiveModels::load(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/models"))
}

fn open(robots: &[PaneRobot], seed: u32, visible: bool) -> (Compare, Config, LiveModels) {
    let m = models();
    let mut config = Config::default();
    config.robot.visible = visible;
    let scene = generate(&config.scenario_spec(), seed).unwrap();
    let compare = Compare::new(&config, robots, &scene, &m).unwrap();
    (compare, config, m)
}

#[test]
fn lockstep_panes_equal_separate_runs_step_for_step() {
    use PaneRobot::*;
    for visible in [false, true] {
        let robots = [Policy(RobotPolicyKind::Orca), Policy(RobotPolicyKind::SARL), None];
        let (mut compare, config, m) = open(&robots, 1003, visible);
        while compare.step_forward() {}
        assert!(compare.is_done());
        let scene = compare.scene.clone();
        for (p, pane) in compare.panes.iter().enumerate() {
            // The same episode alone, stepped through the environment API, with every measure.
            let estimator = empowernav::sim::Scorers { estimator: m.estimator.clone(), exact: true };
            let (mut env, policy): (Env, Box<dyn empowernav::policy::RobotPolicy>) = match pane.robot {
                None => (Env::without_robot(config.clone(), estimator), Box::new(empowernav::policy::Absent)),
                Policy(kind) => {
                    let mut c = config.clone();
                    c.robot.policy = kind;
                    (
                        Env::with_estimator(c.clone(), estimator.clone()),
                        empowernav::policy::make_robot_policy(kind, &c, &m.models).unwrap(),
                    )
                }
            };
            env.reset(&scene, policy, visible && pane.robot != None);
            let mut k = 0;
            loop {
                let step = env.step();
                let f = &pane.frames[k];
                let paper: Vec<f32> =
                    (0..f.humans.len()).filter_map(|h| f.value(h, Measure::Paper)).collect();
                assert_eq!(paper, env.scoring().values, "pane {p} step {k}");
                // The exact references too, so a pane shows whichever measure the view does.
                let reach: Vec<f32> = env.scoring().exact_values.iter().map(|e| e.reach as f32).collect();
                let shown: Vec<f32> =
                    (0..f.humans.len()).filter_map(|h| f.value(h, Measure::Reach)).collect();
                assert_eq!(shown, reach, "pane {p} step {k}");
                assert!(!reach.is_empty());
                assert_eq!(f.gaps.as_deref(), Some(&step.gaps[..]), "pane {p} step {k}");
                let next = &pane.frames[k + 1];
                for (h, o) in next.humans.iter().zip(&step.observation.humans) {
                    assert_eq!(h.position, [o.position.x, o.position.y], "pane {p} step {}", k + 1);
                }
                if pane.robot != None {
                    let r = next.robot.unwrap().position;
                    assert_eq!(r, [step.observation.robot.position.x, step.observation.robot.position.y]);
                }
                k += 1;
                if step.done {
                    assert_eq!(next.outcome, env.outcome(), "pane {p}");
                    assert_eq!(pane.frames.len(), k + 1, "pane {p}: no frame after the end");
                    break;
                }
            }
            // And Mean Empowerment's input equals `eval`'s.
            let values: Vec<f32> = pane
                .frames
                .iter()
                .flat_map(|f| (0..f.humans.len()).filter_map(|h| f.value(h, Measure::Paper)))
                .collect();
            assert_eq!(values, env.result().metrics.empowerment, "pane {p}");
        }
        // A finished pane holds its last frame while the others run on.
        let head = compare.head();
        let shortest = compare.panes.iter().map(|p| p.frames.len()).min().unwrap();
        assert!(shortest <= head + 1);
        assert_eq!(compare.panes[0].frame(head + 10), compare.panes[0].frames.last().unwrap());
    }
}

#[test]
fn scrubbing_back_then_playing_on_shows_an_uninterrupted_run() {
    use PaneRobot::*;
    let robots =
        [Policy(RobotPolicyKind::SAC), Policy(RobotPolicyKind::Linear), None, Policy(RobotPolicyKind::Orca)];
    let (mut a, _, _) = open(&robots, 1011, true);
    let (mut b, _, _) = open(&robots, 1011, true);
    // a: forward to 30, back to 7, one back, then play to the end; b: straight through.
    a.seek(30);
    assert_eq!(a.cursor, 30);
    a.seek(7);
    a.step_back();
    assert_eq!(a.cursor, 6);
    let mut shown_a = Vec::new();
    while a.step_forward() {
        shown_a.push((a.cursor, a.panes.iter().map(|p| p.frame(a.cursor).clone()).collect::<Vec<_>>()));
    }
    let mut shown_b = Vec::new();
    b.seek(6);
    while b.step_forward() {
        shown_b.push((b.cursor, b.panes.iter().map(|p| p.frame(b.cursor).clone()).collect::<Vec<_>>()));
    }
    assert_eq!(shown_a.len(), shown_b.len());
    for (x, y) in shown_a.iter().zip(&shown_b) {
        assert_eq!(x.0, y.0);
        for (p, (fx, fy)) in x.1.iter().zip(&y.1).enumerate() {
            assert_eq!(fx, fy, "step {} pane {p}", x.0);
        }
    }
    assert_eq!(a.cursor, a.head());
    // Scrubbing answers from what was kept: no new step.
    let head = a.head();
    a.seek(0);
    assert_eq!((a.cursor, a.head()), (0, head));
    a.step_back();
    assert_eq!(a.cursor, 0, "nothing before the start");
}

#[test]
fn the_worst_moments_are_the_largest_drops_in_order() {
    use PaneRobot::*;
    let (mut c, _, _) = open(&[Policy(RobotPolicyKind::Linear), None], 1000, false);
    c.seek(3);
    // Crafted values: pane 0 human 1 drops 0.5 at step 2; pane 1 human 0 drops 0.9 at step 1, and
    // 0.5 at step 3 (a tie with pane 0's, broken by pane order); rises are not drops.
    let humans = c.panes[0].frames[0].humans.len();
    // Set as the shown measure (reach), whose values the ranking and the differences read.
    let set = |c: &mut Compare, p: usize, k: usize, v: Vec<f32>| {
        let values = &mut c.panes[p].frames[k].values;
        for (h, x) in v.into_iter().enumerate() {
            values[h][Measure::Reach.index()] = Some(x);
        }
    };
    let flat = |x: f32| vec![x; humans];
    for p in 0..2 {
        for k in 0..4 {
            set(&mut c, p, k, flat(2.0));
        }
    }
    let mut v = flat(2.0);
    v[1] = 1.5;
    set(&mut c, 0, 2, v.clone());
    set(&mut c, 0, 3, v);
    let mut v = flat(2.0);
    v[0] = 1.1;
    set(&mut c, 1, 1, v.clone());
    v[0] = 2.0;
    set(&mut c, 1, 2, v.clone());
    v[0] = 1.5;
    set(&mut c, 1, 3, v);
    let moments = c.worst_moments(10, Measure::Reach);
    let got: Vec<(usize, usize, usize, f32)> =
        moments.iter().map(|m| (m.pane, m.human, m.step, m.drop)).collect();
    assert_eq!(got, vec![(1, 0, 1, 0.9), (0, 1, 2, 0.5), (1, 0, 3, 0.5)]);
    assert!(moments[0].distance.is_none(), "no robot in the no-robot pane");
    assert!(moments[1].distance.is_some());
    assert_eq!(c.worst_moments(1, Measure::Reach).len(), 1);
    // Differences are to the no-robot pane.
    assert_eq!(c.reference(), 1);
    assert_eq!(c.difference(0, 1, 2, Measure::Reach), Some(-0.5));
    assert_eq!(c.difference(1, 0, 2, Measure::Reach), Option::None, "the reference pane itself");
    // Another measure's values are its own (these were not set).
    assert_ne!(c.difference(0, 1, 2, Measure::Paper), Some(-0.5));
}

#[test]
fn bad_pane_lists_are_refused_naming_the_problem() {
    for (list, message) in [
        ("orca", "1 panes; allowed 2..=4"),
        ("orca,sarl,sac,linear,none", "5 panes"),
        ("orca,orca", "named twice"),
        (
            "orca,teleport",
            "`teleport` is not one of orca, linear, sarl, sac, sarl-walls, sac-walls, sarl-e, none",
        ),
        ("", "`` is not one of"),
    ] {
        let e = PaneRobot::parse_list(list).unwrap_err();
        assert!(e.contains(message), "{list}: {e}");
    }
    assert_eq!(
        PaneRobot::parse_list("orca, sarl,none").unwrap(),
        vec![
            PaneRobot::Policy(RobotPolicyKind::Orca),
            PaneRobot::Policy(RobotPolicyKind::SARL),
            PaneRobot::None
        ]
    );
}
