//! An optimizer's state (Adam's moments and step counts) as checkpoint bytes, written the same
//! way every time.
//!
//! burn keeps the state per parameter id in a hash map, so its own burnpack bytes list the
//! tensors in a different order in every process. [`to_bytes`] rewrites them in name order:
//! one seed, one file. The ids are those of [`crate::flat::seeded_init`] (derived from each
//! parameter's path), so a state saved by one process applies to the module another builds.

use std::path::Path;

use burn::optim::ModuleOptimizer;
use burn::tensor::Bytes;

/// The optimizer's state as canonical burnpack bytes (tensors in name order).
pub fn to_bytes(optim: &ModuleOptimizer) -> Result<Vec<u8>, String> {
    let raw = optim
        .into_bytes()
        .map_err(|e| format!("serializing an optimizer state: {e:?}"))?;
    canonical(raw).map_err(|e| format!("serializing an optimizer state: {e}"))
}

/// Rewrites burnpack bytes with their tensors in name order (metadata and scalars are sorted
/// maps already).
fn canonical(raw: Bytes) -> Result<Vec<u8>, burn_pack::Error> {
    let reader = burn_pack::Reader::from_bytes(raw)?;
    let metadata = reader.metadata().clone();
    let scalars = reader.scalars().clone();
    let tensors = reader.into_tensors()?; // sorted by name
    let mut writer = burn_pack::Writer::new(tensors);
    for (k, v) in &metadata {
        writer = writer.with_metadata(k, v);
    }
    for (k, v) in scalars {
        writer = writer.with_scalar(&k, v);
    }
    Ok(writer.into_bytes()?.to_vec())
}

/// `optim` with the state read from `bytes` (a checkpoint's file at `path`, named in errors).
pub fn from_bytes(
    optim: ModuleOptimizer,
    bytes: Vec<u8>,
    path: &Path,
) -> Result<ModuleOptimizer, String> {
    optim.from_bytes(Bytes::from_bytes_vec(bytes)).map_err(|e| {
        format!(
            "{}: not an optimizer state of this model: {e:?}",
            path.display()
        )
    })
}

/// Replaces `optim`'s state with the one in the file at `path`.
pub fn load(optim: &mut ModuleOptimizer, path: &Path) -> Result<(), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let current = std::mem::replace(optim, burn::optim::AdamConfig::new().init());
    *optim = from_bytes(current, bytes, path)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::optim::GradientsParams;
    use burn::prelude::*;

    use crate::flat::{flat_params, seeded_init};
    use crate::{Critics, NetConfig};

    fn trained(seed: u64) -> (Critics, ModuleOptimizer) {
        let dev = crate::autodiff_device();
        let mut m = seeded_init(Critics::new(&NetConfig::cpu(), 6, 2, &dev), seed);
        let mut optim = burn::optim::AdamConfig::new().init();
        for step in 0..3 {
            let x = Tensor::<2>::from_data(
                TensorData::new((0..12).map(|i| (i + step) as f32 * 0.1).collect(), [2, 6]),
                &dev,
            );
            let loss = m.forward(x).powf_scalar(2.0).mean();
            let grads = GradientsParams::from_grads(loss.backward(), &m);
            m = optim.step(1e-3, m, grads);
        }
        (m, optim)
    }

    #[test]
    fn same_seed_same_bytes_and_a_fresh_module_takes_the_state() {
        let (m1, o1) = trained(3);
        let (m2, o2) = trained(3);
        assert_eq!(flat_params(&m1), flat_params(&m2));
        let b1 = to_bytes(&o1).unwrap();
        assert_eq!(b1, to_bytes(&o2).unwrap(), "one seed must write one file");
        let (_, o3) = trained(4);
        assert_ne!(b1, to_bytes(&o3).unwrap());

        // A resumed run: a fresh module (same seed, so the same parameter ids) with the saved
        // state and weights must step exactly like the run that never stopped.
        let dev = crate::autodiff_device();
        let fresh = seeded_init(Critics::new(&NetConfig::cpu(), 6, 2, &dev), 3);
        let fresh = crate::flat::set_flat_params(fresh, &flat_params(&m1)).unwrap();
        let mut restored = from_bytes(
            burn::optim::AdamConfig::new().init(),
            b1.clone(),
            Path::new("test"),
        )
        .unwrap();
        let step = |m: Critics, o: &mut ModuleOptimizer| {
            let x = Tensor::<2>::from_data(TensorData::new(vec![0.5f32; 12], [2, 6]), &dev);
            let loss = m.forward(x).powf_scalar(2.0).mean();
            let grads = GradientsParams::from_grads(loss.backward(), &m);
            flat_params(&o.step(1e-3, m, grads))
        };
        let mut o1 = o1;
        let uninterrupted = step(m1, &mut o1);
        let resumed = step(fresh.clone(), &mut restored);
        assert_eq!(uninterrupted, resumed, "Adam's moments must carry over");
        // Without the state (Adam starting over) the step differs: the check above can fail.
        let mut blank = burn::optim::AdamConfig::new().init();
        assert_ne!(uninterrupted, step(fresh, &mut blank));
    }
}
