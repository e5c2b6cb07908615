//! A task defined outside the G1 code, driven through `ahc_rl::env::VecEnvironment`: here with a
//! scripted proportional-derivative controller, to show the interface end to end. (The PPO
//! trainer runs on the same trait.)
//!
//! `cargo run --release -p ahc-rl --example point_mass`

mod env;

use ahc_rl::env::VecEnvironment;
use env::PointMass;

fn main() {
    let mut env = PointMass::new(16, 0);
    let start = env.mean_distance();
    for _ in 0..60 {
        let obs = env.actor_obs().to_vec();
        // force toward the target, damped: a = 2 * error - 0.5 * velocity
        let actions: Vec<f32> = obs
            .chunks(4)
            .flat_map(|o| [2.0 * o[0] - 0.5 * o[2], 2.0 * o[1] - 0.5 * o[3]])
            .collect();
        env.step(&actions).expect("two actions per env");
    }
    println!(
        "mean distance to target: {start:.3} m at the start, {:.3} m after 60 steps",
        env.mean_distance()
    );
}
