//! Checkpoints: bit-identical round trips, and errors naming the tensor, the shapes, the path.

use std::path::PathBuf;

use burn::module::Module;
use burn::prelude::*;

use super::{pseudo_random, t2, vals};
use crate::{Critics, Discriminator, MoeActor, NetConfig, NnError, TeacherActor, load, save};

const OBS: usize = 69;
const HIST: usize = 10 * OBS;

/// A fresh folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ahc-nn-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn input(rows: usize, cols: usize, seed: u64, dev: &Device) -> Tensor<2> {
    t2(&pseudo_random(rows * cols, seed), rows, cols, dev)
}

#[test]
fn save_load_round_trip_is_bit_identical() {
    let dev = crate::device();
    let dir = scratch("roundtrip");
    let cfg = NetConfig::cpu();

    let a = TeacherActor::new(&cfg, HIST, OBS, 20, &dev);
    let (h, o) = (input(5, HIST, 1, &dev), input(5, OBS, 2, &dev));
    let path = dir.join("teacher.safetensors");
    save(&a, &path).unwrap();
    let fresh = TeacherActor::new(&cfg, HIST, OBS, 20, &dev);
    assert_ne!(
        vals(fresh.forward(h.clone(), o.clone())),
        vals(a.forward(h.clone(), o.clone()))
    );
    let b = load(fresh, &path).unwrap();
    assert_eq!(vals(b.forward(h.clone(), o.clone())), vals(a.forward(h, o)));
    assert_eq!(vals(b.log_std()), vals(a.log_std()));

    let m = MoeActor::new(&cfg, OBS, 20, &dev);
    save(&m, dir.join("moe.safetensors")).unwrap();
    let m2 = load(
        MoeActor::new(&cfg, OBS, 20, &dev),
        dir.join("moe.safetensors"),
    )
    .unwrap();
    let x = input(4, OBS, 3, &dev);
    let (p, q) = (m.forward(x.clone()), m2.forward(x));
    assert_eq!(vals(p.0), vals(q.0));
    assert_eq!(vals(p.1), vals(q.1));

    let c = Critics::new(&cfg, OBS, 3, &dev);
    save(&c, dir.join("critics.safetensors")).unwrap();
    let c2 = load(
        Critics::new(&cfg, OBS, 3, &dev),
        dir.join("critics.safetensors"),
    )
    .unwrap();
    let x = input(4, OBS, 4, &dev);
    assert_eq!(vals(c.forward(x.clone())), vals(c2.forward(x)));

    // A module trained on the autodiff device saves and loads the same way.
    let ad = crate::autodiff_device();
    let d = Discriminator::new(&cfg, 100, &ad);
    save(&d, dir.join("disc.safetensors")).unwrap();
    let d2 = load(
        Discriminator::new(&cfg, 100, &dev),
        dir.join("disc.safetensors"),
    )
    .unwrap();
    let x = input(4, 100, 5, &dev);
    assert_eq!(vals(d.valid().forward(x.clone())), vals(d2.forward(x)));

    // Overwriting works and no temporary file is left behind.
    save(&a, &path).unwrap();
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(
        names.iter().all(|n| n.ends_with(".safetensors")),
        "{names:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn wrong_shape_names_the_tensor_and_both_shapes() {
    let dev = crate::device();
    let dir = scratch("shape");
    let path = dir.join("cpu.safetensors");
    save(
        &TeacherActor::new(&NetConfig::cpu(), HIST, OBS, 20, &dev),
        &path,
    )
    .unwrap();
    let err = load(
        TeacherActor::new(&NetConfig::paper(), HIST, OBS, 20, &dev),
        &path,
    )
    .unwrap_err();
    match &err {
        NnError::ShapeMismatch {
            tensor,
            expected,
            found,
            path: p,
            ..
        } => {
            assert_eq!(tensor, "encoder.layers.0.weight");
            assert_eq!(expected, &vec![HIST, 1024]);
            assert_eq!(found, &vec![HIST, 256]);
            assert_eq!(p, &path);
        }
        other => panic!("expected a shape mismatch, got {other}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("encoder.layers.0.weight") && msg.contains("[690, 256]"),
        "{msg}"
    );
    assert!(
        msg.contains("[690, 1024]") && msg.contains("cpu.safetensors"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_and_extra_tensors_are_named() {
    let dev = crate::device();
    let dir = scratch("names");
    let cfg = NetConfig::cpu();
    let one = dir.join("one.safetensors");
    let two = dir.join("two.safetensors");
    save(&Critics::new(&cfg, 8, 1, &dev), &one).unwrap();
    save(&Critics::new(&cfg, 8, 2, &dev), &two).unwrap();

    let err = load(Critics::new(&cfg, 8, 2, &dev), &one).unwrap_err();
    assert!(
        matches!(&err, NnError::MissingTensor { tensor, .. } if tensor.starts_with("critics.1.")),
        "{err}"
    );
    let err = load(Critics::new(&cfg, 8, 1, &dev), &two).unwrap_err();
    assert!(
        matches!(&err, NnError::UnexpectedTensor { tensor, .. } if tensor.starts_with("critics.1.")),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn corrupt_or_absent_files_name_the_path() {
    let dev = crate::device();
    let dir = scratch("corrupt");
    let cfg = NetConfig::cpu();

    let garbage = dir.join("garbage.safetensors");
    std::fs::write(&garbage, b"this is not a safetensors file").unwrap();
    let err = load(Critics::new(&cfg, 8, 1, &dev), &garbage).unwrap_err();
    assert!(matches!(err, NnError::Corrupt { .. }), "{err}");
    assert!(err.to_string().contains("garbage.safetensors"), "{err}");

    let good = dir.join("good.safetensors");
    save(&Critics::new(&cfg, 8, 1, &dev), &good).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let truncated = dir.join("truncated.safetensors");
    std::fs::write(&truncated, &bytes[..bytes.len() - 64]).unwrap();
    let err = load(Critics::new(&cfg, 8, 1, &dev), &truncated).unwrap_err();
    assert!(matches!(err, NnError::Corrupt { .. }), "{err}");
    assert!(err.to_string().contains("truncated.safetensors"), "{err}");

    let absent = dir.join("absent.safetensors");
    let err = load(Critics::new(&cfg, 8, 1, &dev), &absent).unwrap_err();
    assert!(
        matches!(err, NnError::Io { .. }) && err.to_string().contains("absent"),
        "{err}"
    );

    let err = save(
        &Critics::new(&cfg, 8, 1, &dev),
        dir.join("no/such/dir/x.safetensors"),
    )
    .unwrap_err();
    assert!(
        matches!(err, NnError::Write(_)) && err.to_string().contains("no/such/dir/x.safetensors"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
