//! What a session opens on: the `gui` command's flags, or the browser's address. The caller
//! checks each value (a link, a scene file, an ONNX graph, a results row) before the window opens.

use std::path::PathBuf;

use crate::config::RobotPolicyKind;
use crate::policy::LearnedModels;

#[derive(Clone, Debug, Default)]
pub struct Opening {
    /// Open the teaching view on this human.
    pub select: Option<usize>,
    /// Open compare mode with these panes.
    pub compare: Option<Vec<super::compare::PaneRobot>>,
    /// The first scene's seed.
    pub seed: Option<u32>,
    /// A results folder and the index of the row to open.
    pub replay: Option<(PathBuf, usize)>,
    /// Take this human over.
    pub control: Option<usize>,
    /// Open this lesson (1-based).
    pub lesson: Option<usize>,
    /// Open this link's view (after the options above), and show these notices about the values
    /// it ignored (the browser's address).
    pub link: Option<super::link::Link>,
    pub link_notices: Vec<String>,
    /// Play this hand-made scene.
    pub scene: Option<crate::scenario::Scene>,
    /// Open with this policy (an ONNX one's graph is in `onnx`).
    pub policy: Option<RobotPolicyKind>,
    /// ONNX policies loaded (and checked) by the caller.
    pub onnx: LearnedModels,
}

impl Opening {
    /// The policies this opening shows: its policy, compare panes and lesson, and its link's (the
    /// browser fetches those whose models it has not yet before it opens).
    pub fn policies(&self) -> Vec<RobotPolicyKind> {
        fn panes(panes: &Option<Vec<super::compare::PaneRobot>>) -> Vec<RobotPolicyKind> {
            let policy = |p: &super::compare::PaneRobot| match p {
                super::compare::PaneRobot::Policy(kind) => Some(*kind),
                super::compare::PaneRobot::None => None,
            };
            panes.iter().flatten().filter_map(policy).collect()
        }
        let lesson = |n: Option<usize>| {
            let lesson = n.and_then(|n| super::lessons::lesson(n).ok());
            lesson
                .map(|l| std::iter::once(l.policy).chain(panes(&l.compare)).collect::<Vec<_>>())
                .unwrap_or_default()
        };
        let link = self.link.as_ref();
        // Repeats are harmless: `downloads::request` starts each download once.
        self.policy
            .into_iter()
            .chain(panes(&self.compare))
            .chain(lesson(self.lesson))
            .chain(link.and_then(|l| l.policy))
            .chain(link.map(|l| panes(&l.compare)).unwrap_or_default())
            .chain(lesson(link.and_then(|l| l.lesson)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::live::compare::PaneRobot;

    #[test]
    fn an_opening_names_the_policies_of_its_panes_lessons_and_link() {
        assert!(Opening::default().policies().is_empty());
        let link = crate::live::link::Link { lesson: Some(5), ..Default::default() };
        let opening = Opening {
            compare: Some(vec![PaneRobot::Policy(RobotPolicyKind::SAC), PaneRobot::None]),
            link: Some(link),
            ..Default::default()
        };
        let kinds = opening.policies();
        // Lesson 5 compares ORCA with SARL.
        for kind in [RobotPolicyKind::SAC, RobotPolicyKind::SARL, RobotPolicyKind::Orca] {
            assert!(kinds.contains(&kind), "{kinds:?}");
        }
        assert!(!kinds.contains(&RobotPolicyKind::Linear), "{kinds:?}");
    }
}
