//! Where an estimator was trained: the humans' preferred speeds and radii of the simulation its
//! triples were collected in. Outside it the networks extrapolate (Mean Empowerment of -13 nats for
//! humans with v_pref 0.5, where in-domain values are 1.6 to 2.9), so every run that scores with an
//! estimator says whether its scenes lie inside, once, naming the field and the range.

use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::scenario::Scene;

/// The humans the training data held: [least, most] v_pref (m/s; their speeds are at most this)
/// and radius (m). Recorded in the model folder's config.toml by `empowerment train` (from the
/// data's env.toml); a folder trained before that has none, and CrowdNav's humans are assumed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingDomain {
    pub v_pref: [f64; 2],
    pub radius: [f64; 2],
    /// Whether its maps see walls (`map.walls`): taken from the model's map, never from a file.
    #[serde(skip)]
    pub sees_walls: bool,
}

impl TrainingDomain {
    /// The humans `config`'s scenes hold.
    pub fn of(config: &Config) -> Self {
        if config.env.randomize_attributes {
            Self {
                v_pref: crate::scenario::RANDOM_V_PREF,
                radius: crate::scenario::RANDOM_RADIUS,
                sees_walls: false,
            }
        } else {
            let h = &config.humans;
            Self { v_pref: [h.v_pref, h.v_pref], radius: [h.radius, h.radius], sees_walls: false }
        }
    }

    /// Why scenes of `config` (or the hand-made `scene`) leave the domain; none where they do not.
    pub fn leaves(&self, config: &Config, scene: Option<&Scene>) -> Option<String> {
        let inside = |v: f64, [lo, hi]: [f64; 2]| v >= lo - 1e-9 && v <= hi + 1e-9;
        let range = |[lo, hi]: [f64; 2]| if lo == hi { format!("{lo}") } else { format!("{lo}..={hi}") };
        let (v_pref, radius, whose) = match scene {
            Some(scene) => {
                let v = scene.humans.iter().map(|h| h.v_pref).fold([f64::INFINITY, f64::NEG_INFINITY], span);
                let r = scene.humans.iter().map(|h| h.radius).fold([f64::INFINITY, f64::NEG_INFINITY], span);
                if scene.humans.is_empty() {
                    return None;
                }
                (v, r, "the scene's humans have")
            }
            None => {
                let d = Self::of(config);
                let whose = if config.env.randomize_attributes {
                    "env.randomize_attributes gives"
                } else {
                    "humans have"
                };
                (d.v_pref, d.radius, whose)
            }
        };
        let mut why = Vec::new();
        let walled = scene.map_or(config.scenario.kind.has_walls(), |s| !s.obstacles.is_empty());
        if walled && !self.sees_walls {
            why.push(
                "the scene has walls; the estimator's maps have no walls channel (map.walls = false: \
                 assets/models/empowerment-walls has one)"
                    .to_string(),
            );
        }
        if !(inside(v_pref[0], self.v_pref) && inside(v_pref[1], self.v_pref)) {
            why.push(format!(
                "{whose} v_pref {}; the estimator was trained on {}",
                range(v_pref),
                range(self.v_pref)
            ));
        }
        if !(inside(radius[0], self.radius) && inside(radius[1], self.radius)) {
            why.push(format!("{whose} radius {}; trained on {}", range(radius), range(self.radius)));
        }
        (!why.is_empty()).then(|| why.join("; "))
    }
}

fn span([lo, hi]: [f64; 2], v: f64) -> [f64; 2] {
    [lo.min(v), hi.max(v)]
}

/// What `summary.json` and `run.json` say of it: `{"in_domain": false, "why": "..."}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DomainReport {
    pub in_domain: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why: Option<String>,
}

impl DomainReport {
    pub fn of(why: Option<String>) -> Self {
        Self { in_domain: why.is_none(), why }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crowdnav_s_humans_are_inside_and_slower_or_randomized_ones_are_named() {
        let crowdnav = Config::default();
        let domain = TrainingDomain::of(&crowdnav);
        assert_eq!(domain.leaves(&crowdnav, None), None);
        let mut slow = crowdnav.clone();
        slow.humans.v_pref = 0.5;
        let why = domain.leaves(&slow, None).unwrap();
        assert!(why.contains("v_pref 0.5; the estimator was trained on 1"), "{why}");
        let mut random = crowdnav.clone();
        random.env.randomize_attributes = true;
        let why = domain.leaves(&random, None).unwrap();
        assert!(
            why.contains("env.randomize_attributes gives v_pref 0.5..=1.5")
                && why.contains("radius 0.3..=0.5"),
            "{why}"
        );
    }

    #[test]
    fn a_walled_scenario_leaves_a_map_without_walls_and_not_one_with_them() {
        let mut doorway = Config::default();
        doorway.scenario.kind = crate::scenario::ScenarioKind::ALL
            .iter()
            .copied()
            .find(|k| k.has_walls())
            .expect("a walled scenario");
        let blind = TrainingDomain::of(&Config::default());
        let why = blind.leaves(&doorway, None).unwrap();
        assert!(why.contains("map.walls = false"), "{why}");
        let seeing = TrainingDomain { sees_walls: true, ..blind };
        assert_eq!(seeing.leaves(&doorway, None), None);
    }
}
