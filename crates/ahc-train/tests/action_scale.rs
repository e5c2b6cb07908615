//! A teacher trained at another action scale than the env it acts in (issue 13: the recovery
//! teacher uses `q_default + 1.0 a`, the student and the walker `q_default + 0.25 a`): its
//! actions are converted through the joint targets, so it asks for what it was trained to.

use ahc_sim::{ActionMode, NUM_JOINTS};
use ahc_train::teacher_policy::TeacherPolicy;
use ahc_train::teacher_run::{Preset, TrainConfig, train};

#[test]
fn a_teacher_at_scale_1_acts_in_a_quarter_scale_env_through_the_joint_targets() {
    let dir = std::env::temp_dir().join(format!("ahc-action-scale-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut cfg = TrainConfig::preset(ahc_env::TaskKind::Recover, Preset::Cpu);
    cfg.num_envs = 4;
    cfg.ppo.steps_per_env = 4;
    cfg.iterations = 1;
    cfg.threads = 1;
    cfg.env.sim.action_scale = 1.0;
    train(cfg, &dir, false, Vec::new()).unwrap();
    let t = TeacherPolicy::load(&dir).unwrap();

    let w = t.input_dim();
    let n = 3;
    let rows: Vec<f32> = (0..n * w)
        .map(|i| ((i * 7919) % 200) as f32 / 100.0 - 1.0)
        .collect();
    let quarter = ahc_sim::SimConfig::default();
    assert_eq!(quarter.action_scale, 0.25);
    let got = t.mean_for_env(&rows, &quarter).unwrap();
    // By hand: every last-action slot (10 history steps and the current obs, 49..69 of each
    // 69-value block) from env units to the teacher's (x 0.25), the mean back (x 4).
    let mut mine = rows.clone();
    for row in mine.chunks_mut(w) {
        for b in 0..11 {
            for v in &mut row[b * 69 + 49..(b + 1) * 69] {
                *v *= 0.25;
            }
        }
    }
    let want: Vec<f32> = t.mean(&mine).iter().map(|v| v * 4.0).collect();
    assert_eq!(got.len(), n * NUM_JOINTS);
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() < 1e-5, "{g} vs {w}");
    }
    // The same scale: the plain mean.
    let own = t.cfg.env.sim.clone();
    assert_eq!(t.mean_for_env(&rows, &own).unwrap(), t.mean(&rows));
    let ls = t.log_std_for_env(&quarter).unwrap();
    assert!((ls[0] - (t.log_std()[0] + 4f32.ln())).abs() < 1e-6);
    // No factor exists for actions relative to the current joint positions.
    let current = ahc_sim::SimConfig {
        action_mode: ActionMode::Current,
        ..quarter
    };
    let e = t.mean_for_env(&rows, &current).unwrap_err();
    assert!(matches!(e, ahc_train::TrainError::Run { .. }), "{e:?}");
    assert!(e.to_string().contains("action_mode"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
