//! The multi-behavior student: the MoE actor (`ahc_nn::MoeActor`, 2 experts + gate) over
//! proprioception and its history only, with its running normalizer and Adam.
//!
//! # Input (from [`student_rows`])
//! `[N, H*69 + 69]` = history (oldest first) ++ current proprioception, raw; normalized inside.
//! Output: mean actions `[N, 20]` and gate weights `[N, K]`.

use ahc_nn::{MoeActor, NetConfig, RunningNorm};
use burn::grad_clipping::GradientClippingConfig;
use burn::module::Module;
use burn::optim::{AdamConfig, ModuleOptimizer};

use crate::tensors::{t2, vals};

/// The student's input rows from an env's history and proprioception: `[N, H*D + D]`.
pub fn student_rows(history: &[f32], obs: &[f32], n: usize) -> Vec<f32> {
    let mut rows = Vec::new();
    ahc_robot::rows::write_rows(&[history, obs], n, &mut rows);
    rows
}

/// The student actor with its optimizer and normalizer.
pub struct Student {
    /// Autodiff copy (taken out only during an optimizer step).
    pub model: Option<MoeActor>,
    pub optim: ModuleOptimizer,
    pub norm: RunningNorm,
    pub input_dim: usize,
    pub action_dim: usize,
    /// Inference copy, refreshed after each update.
    inference: Option<MoeActor>,
}

impl Student {
    /// The weights are drawn from `seed` (burn's global generator is not used).
    pub fn new(
        net: &NetConfig,
        input_dim: usize,
        action_dim: usize,
        max_grad_norm: f32,
        seed: u64,
    ) -> Self {
        let device = ahc_nn::autodiff_device();
        let model = ahc_nn::flat::seeded_init(
            MoeActor::new(net, input_dim, action_dim, &device),
            crate::init_seed(seed, "student"),
        );
        Self {
            model: Some(model),
            optim: AdamConfig::new()
                .with_grad_clipping(Some(GradientClippingConfig::Norm(max_grad_norm)))
                .init(),
            norm: RunningNorm::new(input_dim),
            input_dim,
            action_dim,
            inference: None,
        }
    }

    /// The autodiff model.
    pub fn model(&self) -> &MoeActor {
        self.model
            .as_ref()
            .expect("the model is only taken during an optimizer step")
    }

    /// Drops the inference copy (after the weights changed).
    pub fn invalidate(&mut self) {
        self.inference = None;
    }

    /// `(mean [N, A], gate [N, K])` for raw rows `[N, input_dim]`, with the current normalizer.
    pub fn infer(&mut self, rows: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let n = rows.len() / self.input_dim;
        if n == 0 {
            return (Vec::new(), Vec::new());
        }
        if self.inference.is_none() {
            self.inference = Some(self.model().valid());
        }
        let mut x = rows.to_vec();
        self.norm.normalize(&mut x);
        let dev = ahc_nn::device();
        let m = self.inference.as_ref().expect("set above");
        let (mean, gate) = m.forward(t2(&x, n, self.input_dim, &dev));
        (vals(mean), vals(gate))
    }

    /// The actor's log standard deviation per action, `[A]`.
    pub fn log_std(&self) -> Vec<f32> {
        vals(self.model().log_std())
    }
}
