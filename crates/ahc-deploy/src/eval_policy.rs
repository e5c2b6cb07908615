//! A bundle's network as an `ahc_eval::EvalPolicy`: each env's row is its `history [h, 69]`
//! (oldest first) followed by its `obs [69]` (the env's own buffers, via
//! [`crate::runtime::write_input_row`]), fed to `PolicySpec::forward_into`; actions `[n, 20]`.
//! Multi-behavior: the student both walks and recovers.

use ahc_env::obs::PROPRIO_DIM;
use ahc_eval::{EvalPolicy, PolicyInput};
use ahc_onnx::{PolicySpec, Scratch};

use crate::runtime::write_input_row;

/// The reference forward pass over the env's rows.
#[derive(Clone, Debug)]
pub struct SpecPolicy {
    spec: PolicySpec,
    name: String,
    scratch: Scratch,
    row: Vec<f32>,
}

impl SpecPolicy {
    /// `name` is the row label in the evaluation tables.
    pub fn new(spec: PolicySpec, name: impl Into<String>) -> Self {
        Self {
            scratch: Scratch::new(&spec),
            row: vec![0.0; spec.input_dim()],
            spec,
            name: name.into(),
        }
    }
}

impl EvalPolicy for SpecPolicy {
    fn act(&mut self, input: &PolicyInput) -> Result<Vec<f32>, String> {
        let (n, d, a) = (input.n, self.spec.input_dim(), self.spec.action_dim());
        if input.obs.len() != n * PROPRIO_DIM || input.history.len() + input.obs.len() != n * d {
            return Err(format!(
                "input of {n} envs has obs {} and history {} values; the policy takes rows of \
                 {d} = history + {PROPRIO_DIM}",
                input.obs.len(),
                input.history.len()
            ));
        }
        let h = d - PROPRIO_DIM;
        let mut actions = vec![0.0; n * a];
        for i in 0..n {
            write_input_row(
                &input.history[i * h..(i + 1) * h],
                &input.obs[i * PROPRIO_DIM..(i + 1) * PROPRIO_DIM],
                &mut self.row,
            );
            self.spec
                .forward_into(
                    &self.row,
                    &mut self.scratch,
                    &mut actions[i * a..(i + 1) * a],
                )
                .map_err(|e| format!("env {i}: {e}"))?;
        }
        Ok(actions)
    }

    fn multi_behavior(&self) -> bool {
        true
    }

    fn name(&self) -> String {
        self.name.clone()
    }
}
