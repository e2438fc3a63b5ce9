//! Guided lessons: each a preset scene (or seed), a policy and visibility, one or two sentences,
//! and the human to watch (selected, with its teaching view open). Picked from the panel, or
//! opened by `gui --lesson N` / the browser's `?lesson=N`.

use crate::config::RobotPolicyKind;
use crate::empowerment::Measure;
use crate::live::compare::PaneRobot;
use crate::scenario::{AgentInit, Scene};

/// Where a lesson's scene comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum LessonScene {
    /// A hand-made scene.
    Made(Scene),
    /// CrowdNav's circle crossing with this many humans, from this seed.
    Seed { humans: i64, seed: u32 },
}

/// One lesson.
#[derive(Clone, Debug, PartialEq)]
pub struct Lesson {
    pub title: &'static str,
    pub text: &'static str,
    pub scene: LessonScene,
    pub policy: RobotPolicyKind,
    pub visible: bool,
    /// The human whose options the lesson is about.
    pub watch: usize,
    /// Open compare mode with these panes.
    pub compare: Option<Vec<PaneRobot>>,
    /// The measure the lesson's text is about (none: the one shown stays).
    pub measure: Option<Measure>,
}

fn agent(position: [f64; 2], goal: [f64; 2]) -> AgentInit {
    AgentInit { position, goal, velocity: [0.0, 0.0], radius: 0.3, v_pref: 1.0, theta: 0.0, route: vec![] }
}

/// A human standing where it wants to be (its goal is where it stands).
fn stander(at: [f64; 2]) -> AgentInit {
    agent(at, at)
}

/// The built-in lessons, in order (their numbers are their links: `?lesson=1` is the first).
pub fn lessons() -> Vec<Lesson> {
    use RobotPolicyKind::*;
    // Out of the way, with a long way to go (the episode lasts while it walks).
    let far_robot = agent([-9.0, 9.0], [9.0, 9.0]);
    vec![
        Lesson {
            title: "Empowerment is having options",
            text: "The colours show reach: of a human's 33 ways to move for a second (16 headings at \
                   two speeds, or standing), how many end in different places, as ln(count). Human 0 \
                   crosses open floor alone: all 33 end apart, reach ln 33 = 3.50 nats, the top of the \
                   scale (yellow). Human 2 stands in the middle of a tight knot: every way it could go is \
                   cut short at once, reach 0 (dark); the people around it keep only the ways that lead \
                   outward. Human 1 walks into the knot: watch its reach fall as it squeezes by, and rise \
                   once it is through. Other measures of the lone walker: map_exact is 0 and the \
                   stochastic estimator about 0, because nothing it does changes its (empty) map; the \
                   paper's estimator gives it about 4 nats, its highest anywhere, because its \
                   point-estimate transition lets the planning network decode the step.",
            scene: LessonScene::Made(Scene {
                seed: 1,
                robot: far_robot,
                humans: vec![
                    agent([-4.0, 3.0], [4.0, 3.0]),
                    agent([-3.0, -2.0], [3.0, -2.0]),
                    // A tight knot: a stander ringed by six, 0.02 m apart (0.62 m between centres).
                    stander([0.7, -2.0]),
                    stander([1.24, -1.69]),
                    stander([0.7, -1.38]),
                    stander([0.16, -1.69]),
                    stander([0.16, -2.31]),
                    stander([0.7, -2.62]),
                    stander([1.24, -2.31]),
                ],
                obstacles: vec![],
            }),
            policy: Orca,
            visible: false,
            watch: 1,
            compare: None,
            measure: Some(Measure::Reach),
        },
        Lesson {
            title: "A robot that cuts in front",
            text: "The robot drives straight to its goal (Linear) right across human 0's path, unseen. \
                   Watch human 0's reach and the end points of its 33 ways: those the robot's body \
                   will stand in are cut short (red), and its reach falls while the robot passes, \
                   before anything touches it.",
            scene: LessonScene::Made(Scene {
                seed: 2,
                robot: agent([-4.0, 0.6], [4.0, 0.6]),
                humans: vec![agent([0.0, -4.0], [0.0, 4.0]), agent([3.5, 3.5], [-3.5, -3.5])],
                obstacles: vec![],
            }),
            policy: Linear,
            visible: false,
            watch: 0,
            compare: None,
            measure: Some(Measure::Reach),
        },
        Lesson {
            title: "A bigger crowd",
            text: "Twenty people cross the same circle. There is less room for everyone, and the \
                   plot's mean reach sits lower than with five: the crowd, not the robot, takes most \
                   of the options away.",
            scene: LessonScene::Seed { humans: 20, seed: 1003 },
            policy: RobotPolicyKind::SARL,
            visible: false,
            watch: 0,
            compare: None,
            measure: Some(Measure::Reach),
        },
        Lesson {
            title: "Seen or unseen",
            text: "The same crossing with a robot the humans see and avoid. Untick \"robot visible \
                   to humans\" and press reset: an invisible robot is walked into (and cuts the paths \
                   that run into it); a visible one changes where people go, and so what they can do.",
            scene: LessonScene::Seed { humans: 5, seed: 1011 },
            policy: Orca,
            visible: true,
            watch: 2,
            compare: None,
            measure: Some(Measure::Reach),
        },
        Lesson {
            title: "The same crossing, two policies",
            text: "ORCA and SARL on one scene, beside the same crowd with no robot, on the paper's \
                   estimator. Each human's label is its E_hat minus the no-robot one: red where the \
                   estimate fell. Scrub the timeline to the worst moments.",
            scene: LessonScene::Seed { humans: 5, seed: 1003 },
            policy: Orca,
            visible: false,
            watch: 0,
            compare: Some(vec![
                PaneRobot::Policy(Orca),
                PaneRobot::Policy(RobotPolicyKind::SARL),
                PaneRobot::None,
            ]),
            measure: Some(Measure::Paper),
        },
    ]
    .into_iter()
    .chain(wall_lessons())
    .chain([designed_lesson()])
    .collect()
}

/// Lesson 8: the robot designed with the metric (issue 27) beside the one it was made from.
fn designed_lesson() -> Lesson {
    let sarl_e = RobotPolicyKind::parse("sarl-e").expect("sarl-e is registered");
    Lesson {
        title: "A robot that keeps your options",
        text: "SARL and SARL-E on one crossing, beside the same crowd with no robot, coloured by \
               reach. SARL-E is SARL trained with a penalty for every option its step takes from \
               the people around it (their reach against the same crowd without a robot); it acts \
               as SARL does, by looking one step ahead with its value network. Each label is the \
               human's reach minus the no-robot one. Scrub to the worst moments and compare the \
               panes: where does each robot cost people the most, and what does SARL-E do there?",
        scene: LessonScene::Seed { humans: 5, seed: 1003 },
        policy: RobotPolicyKind::SARL,
        visible: true,
        watch: 0,
        compare: Some(vec![
            PaneRobot::Policy(RobotPolicyKind::SARL),
            PaneRobot::Policy(sarl_e),
            PaneRobot::None,
        ]),
        measure: Some(Measure::Reach),
    }
}

/// The lessons with walls (6 and 7).
fn wall_lessons() -> Vec<Lesson> {
    use RobotPolicyKind::*;
    vec![
        Lesson {
            title: "A doorway",
            text: "A wall with a doorway one body wide; human 0 comes through it towards the robot. \
                   ORCA's robot, which sees the wall and the human, slows and lets human 0 through \
                   first. Choose Linear and press reset: it drives straight through while human 0 \
                   waits behind the door. Either way human 0's reach dips by about half a nat where \
                   the robot passes close.",
            scene: LessonScene::Made(doorway()),
            policy: Orca,
            visible: true,
            watch: 0,
            // Compare panes colour by the paper estimator only; this lesson is about reach.
            compare: None,
            measure: Some(Measure::Reach),
        },
        Lesson {
            title: "A corridor",
            text: "A hallway 2 m wide. The walls take a few of the ways that lead sideways (those \
                   that would end against a wall end in the same place), so reach starts a little \
                   lower than on open floor: 3.40 nats for human 1 against 3.50. People walk down the \
                   hallway as the robot walks up: watch how much more the robot takes where there is \
                   no room to step aside.",
            scene: LessonScene::Made(corridor()),
            policy: Orca,
            visible: true,
            watch: 1,
            compare: None,
            measure: Some(Measure::Reach),
        },
    ]
}

/// Lesson 6's scene: a wall across y = 0 with a 1.2 m doorway at x = 0; human 0 comes through it
/// towards the robot, human 1 waits beside the wall on the robot's side.
fn doorway() -> Scene {
    let through = AgentInit { route: vec![[0.0, 0.0]], ..agent([0.4, 3.0], [-0.8, -4.5]) };
    Scene {
        seed: 6,
        robot: agent([0.0, -3.5], [0.0, 3.5]),
        humans: vec![through, stander([-2.5, -1.0])],
        obstacles: vec![vec![[-6.0, 0.0], [-0.6, 0.0]], vec![[0.6, 0.0], [6.0, 0.0]]],
    }
}

/// Lesson 7's scene: a hallway 2 m wide along y, three people walking down it.
fn corridor() -> Scene {
    Scene {
        seed: 7,
        robot: agent([0.0, -4.0], [0.0, 4.0]),
        humans: vec![
            agent([-0.4, 2.0], [-0.4, -5.5]),
            agent([0.4, 3.5], [0.3, -5.5]),
            agent([-0.3, 5.0], [0.4, -5.5]),
        ],
        obstacles: vec![vec![[-1.0, 7.0], [-1.0, -7.0]], vec![[1.0, -7.0], [1.0, 7.0]]],
    }
}

/// Lesson `n` (1-based, as links number them), or why not.
pub fn lesson(n: usize) -> Result<Lesson, String> {
    let all = lessons();
    if (1..=all.len()).contains(&n) {
        Ok(all[n - 1].clone())
    } else {
        Err(format!("lesson {n} does not exist: allowed 1..={}", all.len()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_lesson_scene_is_valid_and_numbered_from_1() {
        for (i, l) in lessons().iter().enumerate() {
            if let LessonScene::Made(scene) = &l.scene {
                crate::config::scene::check_scene(scene).unwrap_or_else(|e| panic!("lesson {}: {e}", i + 1));
                assert!(l.watch < scene.humans.len());
            }
            assert_eq!(lesson(i + 1).unwrap(), *l);
        }
        assert!(lesson(0).is_err() && lesson(9).unwrap_err().contains("allowed 1..=8"));
    }
}
