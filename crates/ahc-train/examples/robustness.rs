//! Which randomization term breaks a teacher: the deterministic (mean) policy of a teacher run
//! on its own env config with no randomization, then with each term of the table alone at a
//! level (share of its range, as the curriculum draws it), and with all terms at that level.
//! Prints the share of envs that survive the whole rollout, per case.
//!
//! ```sh
//! cargo run --release -p ahc-train --example robustness -- RUN [LEVEL=1.0] [ENVS=32] [SECONDS=10] [all]
//! ```
//!
//! With `all` only the two ends: nothing randomized, and every term at the level.

use std::path::PathBuf;

use ahc_env::VecEnv;
use ahc_env::randomization::RandomizationConfig;
use ahc_train::teacher_env::write_actor_rows;
use ahc_train::teacher_policy::TeacherPolicy;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let run = PathBuf::from(
        args.first()
            .ok_or("usage: robustness RUN [LEVEL] [ENVS] [SECONDS] [all]")?,
    );
    let num = |i: usize, d: f64| -> Result<f64, String> {
        args.get(i).map_or(Ok(d), |s| {
            s.parse().map_err(|e| format!("argument {i} ({s}): {e}"))
        })
    };
    let (level, envs, seconds) = (num(1, 1.0)?, num(2, 32.0)? as usize, num(3, 10.0)?);
    let policy = TeacherPolicy::load(&run)?;
    let base = policy.cfg.env.clone();
    let steps = (seconds / base.sim.policy_dt()).round() as usize;
    let survive = |set: &dyn Fn(&mut RandomizationConfig)| -> Result<f64, ahc_env::EnvError> {
        let mut cfg = base.clone();
        cfg.random_initial_episode_length = false;
        cfg.randomization.set_all(false);
        set(&mut cfg.randomization);
        // The level is the curriculum's: on, starting (and staying, over one episode) there.
        cfg.randomization.curriculum.enabled = true;
        cfg.randomization.curriculum.initial_level = level;
        let mut env = VecEnv::new(cfg, envs, 0, 7)?;
        let mut rows = Vec::new();
        let mut fell = vec![false; envs];
        for _ in 0..steps {
            write_actor_rows(&env.history, &env.obs, &env.privileged, envs, &mut rows);
            env.step(&policy.mean(&rows))?;
            for (i, f) in fell.iter_mut().enumerate() {
                *f |= env.terminated[i];
            }
        }
        Ok(fell.iter().filter(|f| !**f).count() as f64 / envs as f64)
    };
    println!(
        "{} (iteration {}): {envs} envs x {seconds} s, deterministic policy, level {level}",
        run.display(),
        policy.iteration
    );
    println!("{:<20} {:>8}", "randomized", "survived");
    println!("{:<20} {:>8.3}", "nothing", survive(&|_| {})?);
    let only_ends = args.get(4).is_some_and(|a| a == "all");
    for (term, _) in RandomizationConfig::default().terms() {
        if only_ends {
            break;
        }
        let share = survive(&|r| {
            for (name, u) in r.terms_mut() {
                u.enabled = name == term;
            }
        })?;
        println!("{term:<20} {share:>8.3}");
    }
    println!("{:<20} {:>8.3}", "all", survive(&|r| r.set_all(true))?);
    Ok(())
}
