//! Can the stand-up clips be played back open loop? For each clip (supine, prone) and each
//! start phase given, one env of the recovery task starts at rest in the clip's pose at that
//! phase (`recover.clip_start_share = 1`), and the PD controller tracks the clip's joint angles
//! from there on (`q_target = q_default + a` at action scale 1, no posture scale), then holds
//! the default pose to the 10 s time-out. No policy, no lift, no randomization. Prints per
//! start: whether the head reached 1 m, falls from standing (base below 0.5 m after it), and
//! the head height at the end: whether the clip's way up is physically feasible from there.
//!
//! ```sh
//! cargo run --release -p ahc-train --example clip_playback -- [PHASES=0,0.3,0.5,0.6,0.7,0.8,0.9]
//! ```

use ahc_env::{EnvConfig, VecEnv};
use ahc_motion::{Posture, stand_up};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let phases: Vec<f64> = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "0,0.3,0.5,0.6,0.7,0.8,0.9".into())
        .split(',')
        .map(|s| s.parse().map_err(|e| format!("PHASES ({s}): {e}")))
        .collect::<Result<_, String>>()?;
    let mut cfg = EnvConfig::recover();
    cfg.randomization.set_all(false);
    cfg.random_initial_episode_length = false;
    cfg.recover.force_curriculum.enabled = false;
    cfg.recover.clip_start_share = 1.0;
    cfg.sim.action_scale = 1.0;
    cfg.sim.upright_action_scale = None;
    let dt = cfg.sim.policy_dt();
    let steps = (cfg.recover.episode_length / dt).round() as usize;
    let d = cfg.sim.default_q();
    println!(
        "{:>7} {:>6} {:>10} {:>6} {:>10}",
        "clip", "phase", "reached_1m", "falls", "final_head"
    );
    for (posture, prone_share) in [(Posture::Supine, 0.0), (Posture::Prone, 1.0)] {
        let clip = stand_up(posture, 1.0 / dt);
        for &p in &phases {
            let mut c = cfg.clone();
            c.recover.prone_share = prone_share;
            c.recover.clip_start_phase = [p, p];
            let mut env = VecEnv::new(c, 1, 1, 3)?;
            let (mut reached, mut up, mut falls) = (false, false, 0);
            let t0 = p * clip.duration();
            for k in 1..steps {
                let q = clip.joints_at(t0 + k as f64 * dt);
                let a: Vec<f32> = (0..q.len()).map(|j| (q[j] - d[j]) as f32).collect();
                env.step(&a)?;
                let (base, head) = (env.base_heights()[0], env.head_heights()[0]);
                reached |= head >= 1.0;
                up |= head >= 1.0;
                if up && base < 0.5 {
                    up = false;
                    falls += 1;
                }
            }
            println!(
                "{:>7} {p:>6.2} {:>10} {falls:>6} {:>10.3}",
                posture.name(),
                reached,
                env.head_heights()[0]
            );
        }
    }
    Ok(())
}
