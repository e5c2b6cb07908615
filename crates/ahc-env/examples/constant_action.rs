//! How long the walk env's robot stands under a constant action (no policy): a sweep over
//! symmetric hip-pitch / knee / ankle-pitch offsets, printing the mean episode length and the
//! termination reasons. Tells whether some fixed posture balances the robot, i.e. how far a
//! standing policy has to move from zero.
//!
//!   cargo run --release -p ahc-env --example constant_action

use ahc_env::{EnvConfig, TaskKind, VecEnv};

fn main() {
    let mut cfg = EnvConfig::for_task(TaskKind::Walk);
    cfg.randomization.set_all(false);
    cfg.obs_noise.enabled = false;
    cfg.command = ahc_env::command::CommandConfig::zero();
    let values = [-1.0f32, -0.5, 0.0, 0.5, 1.0];
    // Paper order: per leg hip pitch 0, knee 3, ankle pitch 4 (left), +6 for the right leg.
    let mut combos = Vec::new();
    for &hip in &values {
        for &knee in &values {
            for &ankle in &values {
                combos.push([hip, knee, ankle]);
            }
        }
    }
    let n = combos.len();
    let mut env = VecEnv::new(cfg, n, 0, 1).unwrap();
    let mut actions = vec![0.0f32; n * 20];
    for (e, c) in combos.iter().enumerate() {
        for leg in [0, 6] {
            actions[e * 20 + leg] = c[0];
            actions[e * 20 + leg + 3] = c[1];
            actions[e * 20 + leg + 4] = c[2];
        }
    }
    let mut length = vec![0usize; n];
    let mut done = vec![false; n];
    for step in 0..1000 {
        env.step(&actions).unwrap();
        for e in 0..n {
            if !done[e] && (env.terminated[e] || env.truncated[e]) {
                done[e] = true;
                length[e] = step + 1;
            }
        }
        if done.iter().all(|d| *d) {
            break;
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&e| std::cmp::Reverse(if done[e] { length[e] } else { 1001 }));
    println!("hip knee ankle -> policy steps standing (1001 = all 20 s)");
    for e in order.iter().take(12).chain(order.iter().rev().take(3)) {
        let c = combos[*e];
        let l = if done[*e] { length[*e] } else { 1001 };
        println!("{:+.1} {:+.1} {:+.1} -> {l}", c[0], c[1], c[2]);
    }
    let zero = combos.iter().position(|c| *c == [0.0; 3]).unwrap();
    println!("zero action -> {}", length[zero]);
}
