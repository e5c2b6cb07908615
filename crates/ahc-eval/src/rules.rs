//! The trial rules of the paper's protocol (Section "Simulation Results", Table 1), as a pure
//! function of what one env reports after each policy step. Positions are world frame [m],
//! heights are above the ground under the base [m], time is the episode clock [s].
//!
//! Locomotion (start point `s` on the patch's low-x side, command along +x):
//! - progress `p = x - s_x`; distance = `clamp(p, 0, success_distance)` at the end of the trial
//!   (before a divergence: the last step before it);
//! - success: `p >= success_distance` (8 m: the full patch) before the time limit;
//! - off patch: the base's `y` outside the patch (walking off a side) ends the trial (a
//!   failure). The x edges do not: passing the far edge is the crossing itself, and behind the
//!   start (0.5 m inside the low-x edge) a backward fall would otherwise end a multi-behavior
//!   trial that the protocol lets go on; the border there is flat and the distance is clamped
//!   at 0, so going backwards cannot help a trial;
//! - a termination by the env is a failure: the walk task's falls, which the env applies only to
//!   single-behavior policies (a multi-behavior policy may fall and get up), and divergence;
//! - the time limit without crossing is a failure.
//!
//! Recovery (fallen start):
//! - stood: the head height reached `stand_head_height` (the recover task's 1 m target);
//! - after standing, a base height below `fall_base_height` (HoST's 0.5 m) is a fall again and
//!   ends the trial as a failure;
//! - success: stood, never fell again, and reached the time limit (10 s);
//! - the recover task's terminations (joint or base speed limits) and divergence are failures.
//!
//! On one step the checks run in the order written above for each task (locomotion:
//! divergence, termination, off patch, success, time-out).

use ahc_env::slot::EpisodeEnd;
use serde::{Deserialize, Serialize};

/// What an env reports after a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Episode time [s].
    pub time: f64,
    /// Base position `(x, y)`, world frame [m].
    pub pos: [f64; 2],
    /// Base height above the ground [m].
    pub base_height: f64,
    /// Head height above the ground [m].
    pub head_height: f64,
    /// How the env ended the episode this step, if it did.
    pub end: Option<EpisodeEnd>,
}

/// How a trial ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Locomotion: crossed; recovery: stood up and stayed up to the time limit.
    Success,
    /// The env's task terminated the episode (walk: a fall, single-behavior only; recover:
    /// a speed limit).
    Terminated,
    /// Locomotion: left the patch sideways.
    OffPatch,
    /// Locomotion: the time ran out before the crossing.
    TimeOut,
    /// Recovery: never reached the standing head height.
    NeverStood,
    /// Recovery: stood, then fell again.
    FellAgain,
    /// The simulation diverged (the simulator reset the env).
    Diverged,
}

impl Outcome {
    pub fn is_success(self) -> bool {
        self == Self::Success
    }

    /// The snake-case name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Success => "success",
            Self::Terminated => "terminated",
            Self::OffPatch => "off_patch",
            Self::TimeOut => "time_out",
            Self::NeverStood => "never_stood",
            Self::FellAgain => "fell_again",
            Self::Diverged => "diverged",
        }
    }
}

/// A decided trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trial {
    pub outcome: Outcome,
    /// Episode time when it was decided [s].
    pub time: f64,
    /// Locomotion: distance covered along +x [m]; recovery: 0.
    pub distance: f64,
}

/// The locomotion rules of one env.
#[derive(Clone, Debug, PartialEq)]
pub struct LocomotionRules {
    /// Start point `(x, y)` [m].
    pub start: [f64; 2],
    /// Patch `[x0, y0, x1, y1]` [m].
    pub bounds: [f64; 4],
    /// Progress that counts as crossing [m].
    pub success_distance: f64,
}

/// The recovery rules.
#[derive(Clone, Debug, PartialEq)]
pub struct RecoveryRules {
    /// Head height that counts as standing [m].
    pub stand_head_height: f64,
    /// After standing, a base height below this is a fall [m].
    pub fall_base_height: f64,
}

/// Follows one env's trial step by step.
#[derive(Clone, Debug, PartialEq)]
pub enum Judge {
    Locomotion {
        rules: LocomotionRules,
        /// Distance at the last non-diverged step [m].
        distance: f64,
    },
    Recovery {
        rules: RecoveryRules,
        stood: bool,
    },
}

impl Judge {
    pub fn locomotion(rules: LocomotionRules) -> Self {
        Self::Locomotion {
            rules,
            distance: 0.0,
        }
    }

    pub fn recovery(rules: RecoveryRules) -> Self {
        Self::Recovery {
            rules,
            stood: false,
        }
    }

    /// Takes one step's sample; `Some` once the trial is decided (always when `s.end` is set).
    pub fn update(&mut self, s: &Sample) -> Option<Trial> {
        let trial = |outcome, distance| {
            Some(Trial {
                outcome,
                time: s.time,
                distance,
            })
        };
        match self {
            Self::Locomotion { rules, distance } => {
                if s.end == Some(EpisodeEnd::Diverged) {
                    return trial(Outcome::Diverged, *distance);
                }
                let [x, y] = s.pos;
                let progress = x - rules.start[0];
                *distance = progress.clamp(0.0, rules.success_distance);
                let [_, y0, _, y1] = rules.bounds;
                if s.end == Some(EpisodeEnd::Failure) {
                    trial(Outcome::Terminated, *distance)
                } else if y < y0 || y > y1 {
                    trial(Outcome::OffPatch, *distance)
                } else if progress >= rules.success_distance {
                    trial(Outcome::Success, *distance)
                } else if s.end == Some(EpisodeEnd::TimeOut) {
                    trial(Outcome::TimeOut, *distance)
                } else {
                    None
                }
            }
            Self::Recovery { rules, stood } => match s.end {
                Some(EpisodeEnd::Diverged) => trial(Outcome::Diverged, 0.0),
                Some(EpisodeEnd::Failure) => trial(Outcome::Terminated, 0.0),
                end => {
                    *stood |= s.head_height >= rules.stand_head_height;
                    if *stood && s.base_height < rules.fall_base_height {
                        trial(Outcome::FellAgain, 0.0)
                    } else if end == Some(EpisodeEnd::TimeOut) {
                        let outcome = if *stood {
                            Outcome::Success
                        } else {
                            Outcome::NeverStood
                        };
                        trial(outcome, 0.0)
                    } else {
                        None
                    }
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk() -> Judge {
        Judge::locomotion(LocomotionRules {
            start: [8.5, 12.0],
            bounds: [8.0, 8.0, 16.0, 16.0],
            success_distance: 8.0,
        })
    }

    fn at(time: f64, x: f64, y: f64, end: Option<EpisodeEnd>) -> Sample {
        Sample {
            time,
            pos: [x, y],
            base_height: 0.75,
            head_height: 1.2,
            end,
        }
    }

    #[test]
    fn locomotion_success_needs_the_full_distance() {
        let mut j = walk();
        assert_eq!(j.update(&at(1.0, 12.0, 12.0, None)), None);
        // 7.99 m is short of the crossing even past the far edge (x1 = 16).
        assert_eq!(j.update(&at(9.0, 16.49, 12.0, None)), None);
        let t = j.update(&at(10.0, 16.6, 12.0, None)).unwrap();
        assert_eq!(t.outcome, Outcome::Success);
        assert_eq!((t.time, t.distance), (10.0, 8.0));
    }

    #[test]
    fn locomotion_failures() {
        let mut j = walk();
        let t = j
            .update(&at(3.0, 10.0, 16.01, None))
            .expect("sideways off the patch ends the trial");
        assert_eq!(t.outcome, Outcome::OffPatch);
        assert!((t.distance - 1.5).abs() < 1e-12);
        let mut j = walk();
        let t = j.update(&at(0.5, 10.0, 7.99, None)).unwrap();
        assert_eq!((t.outcome, t.distance), (Outcome::OffPatch, 1.5));
        // Behind the low-x edge (a backward fall at the start) is no exit; the distance is 0.
        let mut j = walk();
        assert_eq!(j.update(&at(1.0, 7.9, 12.0, None)), None);
        let t = j
            .update(&at(20.0, 7.9, 12.0, Some(EpisodeEnd::TimeOut)))
            .unwrap();
        assert_eq!((t.outcome, t.distance), (Outcome::TimeOut, 0.0));
        let mut j = walk();
        let t = j
            .update(&at(1.5, 9.0, 12.0, Some(EpisodeEnd::Failure)))
            .unwrap();
        assert_eq!(t.outcome, Outcome::Terminated);
        let mut j = walk();
        let t = j
            .update(&at(20.0, 15.0, 12.0, Some(EpisodeEnd::TimeOut)))
            .unwrap();
        assert_eq!((t.outcome, t.distance), (Outcome::TimeOut, 6.5));
        // A divergence keeps the distance of the step before (the simulator reset the robot).
        let mut j = walk();
        j.update(&at(2.0, 11.5, 12.0, None));
        let t = j
            .update(&at(2.02, 8.5, 12.0, Some(EpisodeEnd::Diverged)))
            .unwrap();
        assert_eq!((t.outcome, t.distance), (Outcome::Diverged, 3.0));
    }

    fn rec() -> Judge {
        Judge::recovery(RecoveryRules {
            stand_head_height: 1.0,
            fall_base_height: 0.5,
        })
    }

    fn pose(time: f64, base: f64, head: f64, end: Option<EpisodeEnd>) -> Sample {
        Sample {
            time,
            pos: [0.0, 0.0],
            base_height: base,
            head_height: head,
            end,
        }
    }

    #[test]
    fn recovery_rules() {
        // Stands at 3 s and holds it: success at the time-out.
        let mut j = rec();
        assert_eq!(j.update(&pose(1.0, 0.2, 0.3, None)), None);
        assert_eq!(j.update(&pose(3.0, 0.7, 1.05, None)), None);
        let t = j
            .update(&pose(10.0, 0.72, 1.1, Some(EpisodeEnd::TimeOut)))
            .unwrap();
        assert_eq!(t.outcome, Outcome::Success);
        // Lying below the standing height the whole time.
        let mut j = rec();
        j.update(&pose(5.0, 0.45, 0.9, None));
        let t = j
            .update(&pose(10.0, 0.4, 0.95, Some(EpisodeEnd::TimeOut)))
            .unwrap();
        assert_eq!(t.outcome, Outcome::NeverStood);
        // Low base before standing is the fallen start, not a fall again; after it, it is.
        let mut j = rec();
        assert_eq!(j.update(&pose(0.5, 0.1, 0.2, None)), None);
        j.update(&pose(4.0, 0.75, 1.2, None));
        let t = j.update(&pose(6.0, 0.3, 0.6, None)).unwrap();
        assert_eq!((t.outcome, t.time), (Outcome::FellAgain, 6.0));
        let t = rec()
            .update(&pose(2.0, 0.3, 0.5, Some(EpisodeEnd::Failure)))
            .unwrap();
        assert_eq!(t.outcome, Outcome::Terminated);
    }
}
