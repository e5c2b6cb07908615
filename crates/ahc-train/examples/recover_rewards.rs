//! Does the recovery reward prefer standing still to what a teacher does? Per-step reward of
//! each reward group (and the terms that differ most) in two cases, on the teacher's own env
//! config with no lift force and no randomization:
//! - `policy`: the teacher's mean action over 10 s episodes from the fallen start, split into
//!   the steps with the head at or above `recover.terms.head_height_min` (1 m; `policy, up`)
//!   and the rest (`policy, down`);
//! - `still`: every env placed standing at rest in the default pose before each step, with a
//!   zero action: the best a robot standing still can be paid for one step.
//!
//! Values are the env's scaled per-step term values (`scale * value * dt`), summed per group.
//! Each group's advantage is normalized on its own before the weighted sum (multi-critic PPO),
//! so compare the cases within a group, not the groups with each other.
//!
//! ```sh
//! cargo run --release -p ahc-train --example recover_rewards -- RUN [ENVS=32]
//! ```

use std::path::PathBuf;

use ahc_env::VecEnv;
use ahc_sim::ResetState;
use ahc_train::teacher_env::write_actor_rows;
use ahc_train::teacher_policy::TeacherPolicy;

/// Sums of per-step term values and the number of steps summed.
struct Tally {
    terms: Vec<f64>,
    steps: usize,
}

impl Tally {
    fn new(n: usize) -> Self {
        Self {
            terms: vec![0.0; n],
            steps: 0,
        }
    }
    fn add(&mut self, values: &[f64]) {
        self.terms.iter_mut().zip(values).for_each(|(a, b)| *a += b);
        self.steps += 1;
    }
    fn mean(&self, k: usize) -> f64 {
        self.terms[k] / self.steps.max(1) as f64
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let run = PathBuf::from(args.first().ok_or("usage: recover_rewards RUN [ENVS]")?);
    let envs: usize = args
        .get(1)
        .map_or(Ok(32), |s| s.parse())
        .map_err(|e| format!("ENVS: {e}"))?;
    let policy = TeacherPolicy::load(&run)?;
    let mut cfg = policy.cfg.env.clone();
    if cfg.task != ahc_env::TaskKind::Recover {
        return Err(format!("{}: not a recovery teacher", run.display()).into());
    }
    cfg.random_initial_episode_length = false;
    cfg.randomization.set_all(false);
    cfg.recover.force_curriculum.enabled = false;
    let steps = (cfg.recover.episode_length / cfg.sim.policy_dt()).round() as usize;
    let up_height = cfg.recover.terms.head_height_min as f32;

    let mut env = VecEnv::new(cfg.clone(), envs, 0, 7)?;
    let terms = env.terms();
    let (mut up, mut down) = (Tally::new(terms.len()), Tally::new(terms.len()));
    let mut rows = Vec::new();
    for _ in 0..steps - 1 {
        write_actor_rows(&env.history, &env.obs, &env.privileged, envs, &mut rows);
        env.step(&policy.mean(&rows))?;
        let head = env.head_heights();
        for (i, slot) in env.slots().iter().enumerate() {
            if head[i] >= up_height {
                up.add(&slot.term_values);
            } else {
                down.add(&slot.term_values);
            }
        }
    }

    let standing = ResetState::standing([0.0, 0.0, 0.0], 0.76, cfg.sim.default_q());
    let mut env = VecEnv::new(cfg, envs, 0, 7)?;
    let mut still = Tally::new(terms.len());
    for _ in 0..50 {
        for i in 0..envs {
            env.place(i, &standing)?;
        }
        env.step(&vec![0.0; envs * ahc_sim::NUM_JOINTS])?;
        for slot in env.slots() {
            still.add(&slot.term_values);
        }
    }

    println!(
        "{} (iteration {}): {envs} envs, per-step rewards (scale x value x dt); {} policy steps \
         with the head up, {} down",
        run.display(),
        policy.iteration,
        up.steps,
        down.steps
    );
    println!(
        "{:<28} {:>12} {:>12} {:>12}",
        "group / term", "policy, up", "policy, down", "still"
    );
    for g in env.group_names() {
        let sum = |t: &Tally| {
            (0..terms.len())
                .filter(|&k| terms[k].2 == g)
                .map(|k| t.mean(k))
                .sum::<f64>()
        };
        println!(
            "{:<28} {:>12.4} {:>12.4} {:>12.4}",
            format!("[{g}]"),
            sum(&up),
            sum(&down),
            sum(&still)
        );
        let mut ks: Vec<usize> = (0..terms.len()).filter(|&k| terms[k].2 == g).collect();
        ks.sort_by(|&a, &b| {
            let d = |k: usize| (still.mean(k) - up.mean(k)).abs();
            d(b).total_cmp(&d(a))
        });
        for &k in ks.iter().take(4) {
            println!(
                "  {:<26} {:>12.4} {:>12.4} {:>12.4}",
                terms[k].0,
                up.mean(k),
                down.mean(k),
                still.mean(k)
            );
        }
    }
    Ok(())
}
