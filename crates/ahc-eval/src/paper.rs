//! The paper's published numbers, for reference rows beside our own: Table 1 of "Towards Adaptive
//! Humanoid Control via Multi-Behavior Distillation and Reinforced Fine-Tuning"
//! (`\label{table:performance}`, "Performance evaluation on locomotion and fail recovery tasks
//! across different terrains"). Success rates are fractions (the table prints 0.992, not 99.2),
//! distances metres; patches in the table's column order: plane, slope, hurdle, discrete.

/// One row of Table 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperRow {
    /// The row label.
    pub name: &'static str,
    /// Locomotion (success rate, mean distance [m]) per patch; `None` where the table has "-".
    pub locomotion: Option<[(f64, f64); 4]>,
    /// Recovery success rate per patch; `None` where the table has "-".
    pub recovery: Option<[f64; 4]>,
}

/// Table 1, row "Fail Recovery Policy" (the stage-1 recovery teacher).
pub const RECOVERY_TEACHER: PaperRow = PaperRow {
    name: "Fail Recovery Policy (paper, Table 1)",
    locomotion: None,
    recovery: Some([1.000, 0.757, 0.999, 0.942]),
};

/// Table 1, row "Walking Policy" (the stage-1 walking teacher).
pub const WALKING_TEACHER: PaperRow = PaperRow {
    name: "Walking Policy (paper, Table 1)",
    locomotion: Some([
        (0.971, 7.782),
        (0.000, 2.197),
        (0.161, 2.561),
        (0.127, 3.788),
    ]),
    recovery: None,
};

/// Table 1, row "Multi-Behaviors Policy" (the distilled student).
pub const MULTI_BEHAVIOR: PaperRow = PaperRow {
    name: "Multi-Behaviors Policy (paper, Table 1)",
    locomotion: Some([
        (0.993, 7.969),
        (0.160, 5.850),
        (0.756, 7.254),
        (0.702, 7.321),
    ]),
    recovery: Some([0.999, 0.904, 0.997, 0.947]),
};

/// Table 1, row "AHC" (the fine-tuned policy): the reference row of comparisons.
pub const AHC: PaperRow = PaperRow {
    name: "AHC (paper, Table 1)",
    locomotion: Some([
        (0.992, 7.951),
        (0.975, 7.987),
        (0.922, 7.866),
        (0.969, 7.951),
    ]),
    recovery: Some([1.000, 1.000, 0.985, 0.969]),
};
