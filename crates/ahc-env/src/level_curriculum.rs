//! The mechanism of the success-driven curricula: a level in [0, 1] that moves by a step after
//! each window of judged episodes ([`LevelWindow`], [`LevelRule`]), and its settings
//! ([`LevelCurriculum`]). Two curricula use it: the randomization ranges
//! ([`crate::randomization::RandomizationCurriculum`]) and the phase range of the recovery
//! task's clip starts ([`crate::config::ClipCurriculum`]).

use std::marker::PhantomData;

use serde::{Deserialize, Serialize};

use crate::error::EnvError;

/// The defaults of one use of [`LevelCurriculum`] (a marker type per curriculum).
pub trait LevelDefaults {
    const INITIAL_LEVEL: f64;
    const STEP: f64;
    const UP_SHARE: f64;
    const DOWN_SHARE: f64;
}

/// A curriculum's settings: off or on, the level it starts at and its [`LevelRule`]. `K`
/// gives the defaults of the use (config files may leave any field out).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default, bound = "")]
pub struct LevelCurriculum<K: LevelDefaults> {
    pub enabled: bool,
    /// Level at the start of training, in [0, 1] (1 = the configured ranges).
    pub initial_level: f64,
    /// Change of the level per window.
    pub step: f64,
    /// Success share of a window at or above which the level rises.
    pub up_share: f64,
    /// Success share of a window below which the level falls.
    pub down_share: f64,
    /// Which use's defaults (no data).
    #[serde(skip)]
    pub defaults: PhantomData<K>,
}

impl<K: LevelDefaults> Default for LevelCurriculum<K> {
    fn default() -> Self {
        Self {
            enabled: false,
            initial_level: K::INITIAL_LEVEL,
            step: K::STEP,
            up_share: K::UP_SHARE,
            down_share: K::DOWN_SHARE,
            defaults: PhantomData,
        }
    }
}

impl<K: LevelDefaults> LevelCurriculum<K> {
    /// The level training starts at: `initial_level` when on, 1 (the configured ranges) when
    /// off.
    pub fn start_level(&self) -> f64 {
        if self.enabled {
            self.initial_level
        } else {
            1.0
        }
    }

    /// How a window moves the level.
    pub fn rule(&self) -> LevelRule {
        LevelRule {
            step: self.step,
            up_share: self.up_share,
            down_share: self.down_share,
        }
    }

    /// The level after a window in which `share` of the episodes succeeded.
    pub fn next_level(&self, level: f64, share: f64) -> f64 {
        self.rule().next_level(level, share)
    }

    /// Checks every field; `prefix` is the config table errors name
    /// (`randomization.curriculum`).
    pub fn validate(&self, prefix: &str) -> Result<(), EnvError> {
        self.rule().validate(prefix, self.initial_level)
    }
}

/// How a window's success share moves a level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelRule {
    /// Change of the level per window.
    pub step: f64,
    /// Success share of a window at or above which the level rises (by `step`, at most to 1).
    pub up_share: f64,
    /// Success share of a window below which the level falls (by `step`, at least to 0).
    pub down_share: f64,
}

impl LevelRule {
    /// The level after a window in which `share` of the episodes succeeded.
    pub fn next_level(&self, level: f64, share: f64) -> f64 {
        if share >= self.up_share {
            (level + self.step).min(1.0)
        } else if share < self.down_share {
            (level - self.step).max(0.0)
        } else {
            level
        }
    }

    /// Checks `initial_level` and the rule; `prefix` is the config table errors name.
    pub fn validate(&self, prefix: &str, initial_level: f64) -> Result<(), EnvError> {
        for (field, v) in [
            ("initial_level", initial_level),
            ("step", self.step),
            ("up_share", self.up_share),
            ("down_share", self.down_share),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(EnvError::config(
                    &format!("{prefix}.{field}"),
                    v,
                    "must lie in [0, 1]",
                ));
            }
        }
        if self.down_share > self.up_share {
            return Err(EnvError::config(
                &format!("{prefix}.down_share"),
                self.down_share,
                "must not exceed up_share",
            ));
        }
        Ok(())
    }
}

/// A level with the window of episodes that will move it next (saved with the env's state).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LevelWindow {
    /// In [0, 1].
    pub level: f64,
    /// Judged episodes of the current window that succeeded.
    pub successes: usize,
    /// Judged episodes of the current window.
    pub episodes: usize,
}

impl LevelWindow {
    /// `level` with an empty window.
    pub fn new(level: f64) -> Self {
        Self {
            level,
            successes: 0,
            episodes: 0,
        }
    }

    /// Counts one judged episode; when the window holds `len` of them, moves the level by
    /// `rule` and starts the next window.
    pub fn record(&mut self, rule: &LevelRule, success: bool, len: usize) {
        self.successes += usize::from(success);
        self.episodes += 1;
        if self.episodes >= len {
            let share = self.successes as f64 / self.episodes as f64;
            *self = Self::new(rule.next_level(self.level, share));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RULE: LevelRule = LevelRule {
        step: 0.25,
        up_share: 0.5,
        down_share: 0.25,
    };

    #[test]
    fn a_window_moves_the_level_once_full() {
        let mut w = LevelWindow::new(0.5);
        // 2 of 3 succeed: the share (0.67) passes up_share when the third episode fills it.
        w.record(&RULE, true, 3);
        w.record(&RULE, false, 3);
        assert_eq!(w.level, 0.5, "the window is not full yet");
        w.record(&RULE, true, 3);
        assert_eq!(w, LevelWindow::new(0.75));
        // None of 3: below down_share, the level falls.
        for _ in 0..3 {
            w.record(&RULE, false, 3);
        }
        assert_eq!(w.level, 0.5);
        // 1 of 3 (0.33): between the shares, kept.
        for s in [true, false, false] {
            w.record(&RULE, s, 3);
        }
        assert_eq!(w.level, 0.5);
    }

    #[test]
    fn the_level_stays_in_the_unit_interval() {
        assert_eq!(RULE.next_level(0.9, 1.0), 1.0);
        assert_eq!(RULE.next_level(0.1, 0.0), 0.0);
    }

    #[test]
    fn validate_names_the_field() {
        let bad = LevelRule {
            down_share: 0.75,
            ..RULE
        };
        let e = bad.validate("recover.clip_curriculum", 0.5).unwrap_err();
        assert!(
            e.to_string().contains("recover.clip_curriculum.down_share"),
            "{e}"
        );
        let e = RULE.validate("randomization.curriculum", 1.5).unwrap_err();
        assert!(
            e.to_string()
                .contains("randomization.curriculum.initial_level"),
            "{e}"
        );
    }
}
