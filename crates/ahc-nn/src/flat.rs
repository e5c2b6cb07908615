//! A module's float parameters and their gradients as one flat `Vec<f32>`, in the module's
//! visiting order (the same order for every copy of the same architecture): what the
//! fine-tuning workers exchange, project (PCGrad) and broadcast.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::prelude::*;

struct Collect {
    out: Vec<f32>,
}

impl ModuleVisitor for Collect {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let data = param.val().into_data();
        self.out.extend(data.iter::<f32>());
    }
}

/// The parameters, flattened.
pub fn flat_params<M: Module>(module: &M) -> Vec<f32> {
    let mut c = Collect { out: Vec::new() };
    module.visit(&mut c);
    c.out
}

/// Number of float parameters.
pub fn num_params<M: Module>(module: &M) -> usize {
    struct Count(usize);
    impl ModuleVisitor for Count {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.0 += param.val().shape().num_elements();
        }
    }
    let mut c = Count(0);
    module.visit(&mut c);
    c.0
}

struct Assign<'a> {
    flat: &'a [f32],
    at: usize,
}

impl ModuleMapper for Assign<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        param.map(|t| {
            let shape = t.shape();
            let n = shape.num_elements();
            let values = self.flat[self.at..self.at + n].to_vec();
            self.at += n;
            let grad = t.is_require_grad();
            let fresh = Tensor::<D>::from_data(TensorData::new(values, shape), &t.device());
            if grad { fresh.require_grad() } else { fresh }
        })
    }
}

/// The module with its parameters replaced by `flat` (same ids, devices and gradient settings).
///
/// # Errors
/// When `flat` does not have exactly [`num_params`] values.
pub fn set_flat_params<M: Module>(module: M, flat: &[f32]) -> Result<M, String> {
    let want = num_params(&module);
    if flat.len() != want {
        return Err(format!(
            "set_flat_params: {} values for a module of {want} parameters",
            flat.len()
        ));
    }
    let mut a = Assign { flat, at: 0 };
    Ok(module.map(&mut a))
}

struct CollectGrads<'a> {
    grads: &'a GradientsParams,
    out: Vec<f32>,
}

impl ModuleVisitor for CollectGrads<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        match self.grads.get::<D>(param.id) {
            Some(g) => self.out.extend(g.into_data().iter::<f32>()),
            None => {
                let n = param.val().shape().num_elements();
                self.out.extend(std::iter::repeat_n(0.0, n));
            }
        }
    }
}

/// The gradient of every parameter of `module`, flattened (zeros where a parameter got none).
pub fn flat_grads<M: Module>(module: &M, grads: &GradientsParams) -> Vec<f32> {
    let mut c = CollectGrads {
        grads,
        out: Vec::new(),
    };
    module.visit(&mut c);
    c.out
}

struct Replace<'a> {
    grads: &'a mut GradientsParams,
    flat: &'a [f32],
    at: usize,
}

impl ModuleVisitor for Replace<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let shape = param.val().shape();
        let n = shape.num_elements();
        let values = self.flat[self.at..self.at + n].to_vec();
        self.at += n;
        if let Some(old) = self.grads.remove::<D>(param.id) {
            let dev = old.device();
            self.grads.register::<D>(
                param.id,
                Tensor::<D>::from_data(TensorData::new(values, shape), &dev),
            );
        }
    }
}

/// Overwrites the gradients in `grads` (as `GradientsParams::from_grads` made them for `module`)
/// with `flat`; parameters without a gradient stay without one.
///
/// # Errors
/// When `flat` does not have exactly [`num_params`] values.
pub fn set_flat_grads<M: Module>(
    module: &M,
    grads: &mut GradientsParams,
    flat: &[f32],
) -> Result<(), String> {
    let want = num_params(module);
    if flat.len() != want {
        return Err(format!(
            "set_flat_grads: {} values for a module of {want} parameters",
            flat.len()
        ));
    }
    let mut r = Replace { grads, flat, at: 0 };
    module.visit(&mut r);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MoeActor, NetConfig};

    #[test]
    fn round_trip_and_gradients_in_the_same_order() {
        let dev = crate::autodiff_device();
        let net = NetConfig::cpu();
        let m = MoeActor::new(&net, 7, 3, &dev);
        let p = flat_params(&m);
        assert_eq!(p.len(), num_params(&m));
        let shifted: Vec<f32> = p.iter().map(|v| v + 1.0).collect();
        let m2 = set_flat_params(m, &shifted).unwrap();
        assert_eq!(flat_params(&m2), shifted);
        assert!(set_flat_params(m2.clone(), &shifted[1..]).is_err());

        // d(sum of log_std)/d(log_std) = 1, zero for everything else: the flat gradient is 1
        // exactly at log_std's place in the flat parameter vector.
        let loss = m2.log_std().sum();
        let grads = GradientsParams::from_grads(loss.backward(), &m2);
        let g = flat_grads(&m2, &grads);
        assert_eq!(g.len(), shifted.len());
        assert_eq!(g.iter().filter(|v| **v == 1.0).count(), 3);
        assert_eq!(g.iter().filter(|v| **v != 0.0).count(), 3);
        // The trained module is still trainable after set_flat_params.
        let mut grads = grads;
        let twos = vec![2.0f32; g.len()];
        set_flat_grads(&m2, &mut grads, &twos).unwrap();
        assert!(
            flat_grads(&m2, &grads)
                .iter()
                .all(|v| *v == 0.0 || *v == 2.0)
        );
    }
}

struct Reinit {
    /// `None`: only set the ids (weights loaded next).
    rng: Option<rand_pcg::Pcg64>,
    /// Field names from the module's root to the parameter being mapped.
    path: Vec<String>,
}

impl ModuleMapper for Reinit {
    fn enter_module(&mut self, name: &str, _container_type: &str) {
        self.path.push(name.to_string());
    }

    fn exit_module(&mut self, _name: &str, _container_type: &str) {
        self.path.pop();
    }

    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        use rand::Rng;
        // Only what burn initializes from its process-global generator: linear layers' weights
        // and biases. Anything else (a policy's `log_std`, set from the config) is constant
        // already and keeps its value.
        // Every parameter gets an id made from its path, not burn's random one: Adam's state is
        // keyed by parameter id, so a resumed run's fresh module must carry the ids of the run
        // that saved the state, and one seed must write the same optimizer file.
        let (_, tensor, mapper) = param.consume();
        let param = Param::from_mapped_value(path_id(&self.path), tensor, mapper);
        let field = self.path.last().map(String::as_str);
        let redraw = matches!((D, field), (2, Some("weight")) | (1, Some("bias")));
        let Some(rng) = self.rng.as_mut().filter(|_| redraw) else {
            return param;
        };
        param.map(|t| {
            let shape = t.shape();
            let n = shape.num_elements();
            let dims = shape.dims::<D>();
            let values: Vec<f32> = if D == 2 {
                let bound = 1.0 / (dims[0] as f32).sqrt();
                (0..n).map(|_| rng.random_range(-bound..bound)).collect()
            } else {
                vec![0.0; n]
            };
            let grad = t.is_require_grad();
            let fresh = Tensor::<D>::from_data(TensorData::new(values, shape), &t.device());
            if grad { fresh.require_grad() } else { fresh }
        })
    }
}

/// A parameter id from the parameter's path in its module (FNV-1a of `a.b.c`).
fn path_id(path: &[String]) -> burn::module::ParamId {
    let hash = path
        .join(".")
        .bytes()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
        });
    burn::module::ParamId::from(hash)
}

/// The module with its linear layers drawn from a seeded generator (weights `[in, out]`:
/// uniform in `+-1/sqrt(in)`; biases: zero), independent of burn's process-global RNG, so two
/// runs with one seed, and workers in threads or in separate processes, start from the same
/// parameters. Other parameters (a policy's `log_std`) keep the values they were built with.
/// Every parameter's id is derived from its path, so optimizer state saved by one run applies
/// to the same module built by another (resume).
pub fn seeded_init<M: Module>(module: M, seed: u64) -> M {
    use rand::SeedableRng;
    let mut r = Reinit {
        rng: Some(rand_pcg::Pcg64::seed_from_u64(seed)),
        path: Vec::new(),
    };
    module.map(&mut r)
}

/// The module with every parameter's id derived from its path (values untouched): for a module
/// whose weights are loaded right after, so that its optimizer state is saved and restored
/// under the same ids in every process.
pub fn path_ids<M: Module>(module: M) -> M {
    let mut r = Reinit {
        rng: None,
        path: Vec::new(),
    };
    module.map(&mut r)
}
