//! Where a teacher's PPO update spends its time: one minibatch step (forward, loss, backward,
//! Adam) of the cpu preset's networks on random rows, timed whole and by part.
//!
//! `cargo run --release -p ahc-train --example update_profile -- [GROUPS] [ROWS] [SHARDS] [REPS]`
//! (defaults: 4 reward groups as recover, 3,072 rows = 12,288 / 4 minibatches, 2 shards, 10).

use std::time::Instant;

use ahc_nn::NetConfig;
use ahc_rl::ppo::{ActorCritic, Minibatch, PpoConfig};
use burn::prelude::*;
use rand::Rng;

/// `n` values uniform in [-1, 1), a new draw on every call.
fn rand_vec(n: usize) -> Vec<f32> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static CALL: AtomicUsize = AtomicUsize::new(0);
    let mut rng = ahc_sim::rng::stream(0, CALL.fetch_add(1, Ordering::Relaxed), "update_profile");
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, d: usize| args.get(i).map_or(d, |s| s.parse().expect("a number"));
    let (groups, rows, shards, reps) = (arg(0, 4), arg(1, 3072), arg(2, 2), arg(3, 10));
    let net = NetConfig::cpu();
    let (history_dim, actor_in, critic_dim, actions) = (690, 120, 120, 20);
    let mut ac = ahc_train::teacher_ac::teacher(
        &net,
        history_dim,
        actor_in,
        critic_dim,
        actions,
        groups,
        1.0,
        0,
    );
    ac.update_shards = shards;
    let mb = Minibatch {
        actor_obs: rand_vec(rows * (history_dim + actor_in)),
        critic_obs: rand_vec(rows * critic_dim),
        actions: rand_vec(rows * actions),
        old_log_prob: rand_vec(rows).iter().map(|v| v - 20.0).collect(),
        old_mean: rand_vec(rows * actions),
        advantages: rand_vec(rows),
        returns: rand_vec(rows * groups),
        old_values: rand_vec(rows * groups),
        kl_weight: Vec::new(),
    };
    let cfg = PpoConfig::default();
    ac.update(&mb, &cfg, 1e-4).unwrap(); // warm-up
    let t = Instant::now();
    for _ in 0..reps {
        ac.update(&mb, &cfg, 1e-4).unwrap();
    }
    let whole = t.elapsed().as_secs_f64() / reps as f64;
    println!(
        "update step: {groups} groups, {rows} rows, {shards} shards: {:.1} ms ({:.0} rows/s)",
        whole * 1e3,
        rows as f64 / whole
    );

    // Parts on one thread, autodiff device: forward only, forward + backward.
    let dev = ahc_nn::autodiff_device();
    let model = ahc_train::teacher_ac::TeacherModel {
        actor: ahc_nn::TeacherActor::new(&net, history_dim, actor_in, actions, &dev),
        critics: ahc_nn::Critics::new(&net, critic_dim, groups, &dev),
    };
    let x = |w: usize| Tensor::<2>::from_data(TensorData::new(rand_vec(rows * w), [rows, w]), &dev);
    let hist = x(history_dim);
    let cur = x(actor_in);
    let crit = x(critic_dim);
    let time = |label: &str, f: &dyn Fn()| {
        f();
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        println!(
            "{label}: {:.1} ms",
            t.elapsed().as_secs_f64() / reps as f64 * 1e3
        );
    };
    time("encoder+actor forward", &|| {
        let _ = model.actor.forward(hist.clone(), cur.clone()).into_data();
    });
    time("encoder+actor forward+backward", &|| {
        let _ = model
            .actor
            .forward(hist.clone(), cur.clone())
            .sum()
            .backward();
    });
    time("critics forward", &|| {
        let _ = model.critics.forward(crit.clone()).into_data();
    });
    time("critics forward+backward", &|| {
        let _ = model.critics.forward(crit.clone()).sum().backward();
    });
    let one = ahc_nn::Critics::new(&net, critic_dim, 1, &dev);
    time("one critic forward+backward", &|| {
        let _ = one.forward(crit.clone()).sum().backward();
    });
    let a = x(256);
    let w = Tensor::<2>::from_data(TensorData::new(rand_vec(256 * 256), [256, 256]), &dev)
        .require_grad();
    time("bare matmul [rows,256]x[256,256] forward", &|| {
        let _ = a.clone().matmul(w.clone()).into_data();
    });
    time("ELU on [rows,256] forward", &|| {
        let _ = ahc_nn::Activation::Elu.apply(a.clone()).into_data();
    });
    time("burn elu on [rows,256] forward", &|| {
        let _ = burn::tensor::activation::elu(a.clone(), 1.0).into_data();
    });
    time("relu forward", &|| {
        let _ = burn::tensor::activation::relu(a.clone()).into_data();
    });
    time("leaky_relu forward", &|| {
        let _ = burn::tensor::activation::leaky_relu(a.clone(), 0.01).into_data();
    });
    time("exp forward", &|| {
        let _ = a.clone().exp().into_data();
    });
    time("add_scalar forward", &|| {
        let _ = a.clone().add_scalar(1.0).into_data();
    });
    time("tanh forward", &|| {
        let _ = a.clone().tanh().into_data();
    });
    time("into_data alone", &|| {
        let _ = a.clone().into_data();
    });
    time("matmul+ELU fwd+bwd", &|| {
        let _ = ahc_nn::Activation::Elu
            .apply(a.clone().matmul(w.clone()))
            .sum()
            .backward();
    });
    time("matmul+burn elu fwd+bwd", &|| {
        let _ = burn::tensor::activation::elu(a.clone().matmul(w.clone()), 1.0)
            .sum()
            .backward();
    });
    time("matmul+relu fwd+bwd", &|| {
        let _ = burn::tensor::activation::relu(a.clone().matmul(w.clone()))
            .sum()
            .backward();
    });
    let fast_elu = |z: Tensor<2>| {
        let pos = burn::tensor::activation::relu(z.clone());
        let neg = burn::tensor::activation::relu(z.neg())
            .neg()
            .exp()
            .sub_scalar(1.0);
        pos + neg
    };
    time("fast ELU forward", &|| {
        let _ = fast_elu(a.clone()).into_data();
    });
    time("matmul+fast ELU fwd+bwd", &|| {
        let _ = fast_elu(a.clone().matmul(w.clone())).sum().backward();
    });
    time("neg forward", &|| {
        let _ = a.clone().neg().into_data();
    });
    time("add forward", &|| {
        let _ = (a.clone() + a.clone()).into_data();
    });
    time("mul forward", &|| {
        let _ = (a.clone() * a.clone()).into_data();
    });
    let lin = burn::nn::LinearConfig::new(120, 256).init(&dev);
    let c120 = x(120);
    let w120 = Tensor::<2>::from_data(TensorData::new(rand_vec(120 * 256), [120, 256]), &dev);
    let b256 = Tensor::<1>::from_data(TensorData::new(rand_vec(256), [256]), &dev);
    time("Linear 120->256 forward", &|| {
        let _ = lin.forward(c120.clone()).into_data();
    });
    time("matmul [rows,120]x[120,256] forward", &|| {
        let _ = c120.clone().matmul(w120.clone()).into_data();
    });
    time("matmul + bias broadcast forward", &|| {
        let _ = (c120.clone().matmul(w120.clone()) + b256.clone().unsqueeze::<2>()).into_data();
    });
    let c128 = x(128);
    let w1 = Tensor::<2>::from_data(TensorData::new(rand_vec(128), [128, 1]), &dev);
    time("matmul [rows,128]x[128,1] forward", &|| {
        let _ = c128.clone().matmul(w1.clone()).into_data();
    });
    time("cat 4 x [rows,1]", &|| {
        let v: Vec<Tensor<2>> = (0..4)
            .map(|_| c128.clone().slice([0..rows, 0..1]))
            .collect();
        let _ = Tensor::cat(v, 1).into_data();
    });
    time("matmul fwd+bwd", &|| {
        let _ = a.clone().matmul(w.clone()).sum().backward();
    });
    let ar = a.clone().inner();
    time("inner (no autodiff) exp", &|| {
        let _ = ar.clone().exp().into_data();
    });
}
