//! The sharded PPO update (issue 12): a minibatch cut into 2 or 3 shards whose gradients are
//! computed on parallel threads and summed takes the same Adam step as the whole minibatch on
//! one thread, up to float rounding, and reports the same loss parts; the same shard count
//! gives bit-identical weights twice.

use ahc_nn::NetConfig;
use ahc_rl::ppo::{ActorCritic, Minibatch, PpoConfig};
use ahc_train::teacher_ac::{TeacherAc, teacher};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

const H: usize = 12; // history
const D: usize = 6; // current actor input
const C: usize = 5; // critic input
const A: usize = 3; // actions
const G: usize = 2; // critics
const M: usize = 96; // rows

fn net() -> NetConfig {
    NetConfig {
        encoder_hidden: vec![16],
        latent_dim: 4,
        actor_hidden: vec![32, 32],
        critic_hidden: vec![32, 32],
        ..NetConfig::cpu()
    }
}

fn minibatch() -> Minibatch {
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    let mut v = |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-1.0..1.0)).collect() };
    Minibatch {
        actor_obs: v(M * (H + D)),
        critic_obs: v(M * C),
        actions: v(M * A),
        old_log_prob: v(M).iter().map(|x| x - 2.0).collect(),
        old_mean: v(M * A),
        advantages: v(M),
        returns: v(M * G),
        old_values: v(M * G),
        kl_weight: Vec::new(),
    }
}

fn teacher_with(shards: usize) -> TeacherAc {
    let mut ac = teacher(&net(), H, D, C, A, G, 1.0, 5);
    ac.update_shards = shards;
    ac
}

fn params(ac: &TeacherAc) -> Vec<f32> {
    ahc_nn::flat::flat_params(ac.model.as_ref().unwrap())
}

#[test]
fn shards_take_the_same_step_as_one_thread() {
    let cfg = PpoConfig::default();
    let mb = minibatch();
    let mut one = teacher_with(1);
    let start = params(&one);
    let (mut s1, mut s3) = (Vec::new(), Vec::new());
    for _ in 0..3 {
        s1.push(one.update(&mb, &cfg, 1e-3).unwrap());
    }
    let p1 = params(&one);
    for shards in [2, 3] {
        let mut many = teacher_with(shards);
        assert_eq!(params(&many), start, "same seed, same initial weights");
        s3.clear();
        for _ in 0..3 {
            s3.push(many.update(&mb, &cfg, 1e-3).unwrap());
        }
        let pn = params(&many);
        let moved: f32 = p1.iter().zip(&start).map(|(a, b)| (a - b).abs()).sum();
        let diff: f32 = p1.iter().zip(&pn).map(|(a, b)| (a - b).abs()).sum();
        assert!(moved > 1e-3, "the updates moved the weights ({moved})");
        assert!(
            diff < 1e-4 * moved,
            "{shards} shards: weights differ by {diff} (the steps moved them {moved})"
        );
        for (a, b) in s1.iter().zip(&s3) {
            assert!((a.surrogate_loss - b.surrogate_loss).abs() < 1e-5);
            assert!((a.kl - b.kl).abs() < 1e-6);
            assert!((a.entropy - b.entropy).abs() < 1e-5);
            for (x, y) in a.value_loss.iter().zip(&b.value_loss) {
                assert!((x - y).abs() < 1e-5 * x.abs().max(1.0));
            }
        }
    }
    // Bit-identical twice with the same shard count.
    let mut again = teacher_with(2);
    let mut twice = teacher_with(2);
    for _ in 0..3 {
        again.update(&mb, &cfg, 1e-3).unwrap();
        twice.update(&mb, &cfg, 1e-3).unwrap();
    }
    assert_eq!(params(&again), params(&twice));
}

/// `ppo.max_kl` on the teacher: a minibatch that finds the policy past the bound takes back the
/// previous step (the weights are those before it) and takes none itself.
#[test]
fn a_step_that_crosses_max_kl_is_taken_back() {
    let mut mb = minibatch();
    let mut ac = teacher_with(1);
    // The rollout is the actor's own, so the KL before the first step is 0.
    let out = ac.act(
        &mb.actor_obs,
        &mb.critic_obs,
        &mut Pcg64Mcg::seed_from_u64(1),
    );
    mb.old_mean = out.mean;
    mb.old_log_prob = out.log_prob;
    mb.actions = out.actions;
    let cfg = PpoConfig {
        max_kl: 1e-3,
        ..PpoConfig::default()
    };
    let before = params(&ac);
    let u1 = ac.update(&mb, &cfg, 0.05).unwrap(); // a big step
    assert!(!u1.undone && u1.kl < 1e-3, "first KL {}", u1.kl);
    assert_ne!(params(&ac), before);
    let u2 = ac.update(&mb, &cfg, 0.05).unwrap();
    assert!(u2.kl > 1e-3, "the big step moved the policy only {}", u2.kl);
    assert!(u2.undone);
    assert_eq!(params(&ac), before, "the crossing step was not taken back");
}
