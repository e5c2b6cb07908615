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
    // One factor: a fixed scale (the cpu preset schedules it by posture).
    cfg.env.sim.upright_action_scale = None;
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

/// The recovery recipe's posture schedule (1.0 lying, 0.075 standing) against a student at
/// 1.0 lying and 0.25 standing over the same bands (what `DistillConfig` gives such a pair):
/// the factor is 1 lying and 0.25 / 0.075 standing, the same joint targets come out of both
/// conventions, and each history block's last action is converted by the factor of the step
/// it was taken in.
#[test]
fn a_posture_scheduled_teacher_is_converted_state_by_state() {
    use ahc_train::label_units::LabelUnits;
    let recipe = ahc_sim::SimConfig {
        action_scale: 1.0,
        upright_action_scale: Some(0.075),
        upright_leg_band: [0.6, 1.3],
        upright_shin_band: Some([0.35, 0.6]),
        ..ahc_sim::SimConfig::default()
    };
    let student = ahc_sim::SimConfig {
        upright_action_scale: Some(0.25),
        ..recipe.clone()
    };
    let (n, blocks) = (2, 3);
    let mut u = LabelUnits::new(&recipe, &student, n, blocks).unwrap();
    let q = student.default_q();
    let upright = [0.0, 0.0, -1.0];
    let prone = [1.0, 0.0, 0.0];
    let standing = u.factor(&q, &upright);
    assert!((standing - 0.25 / 0.075).abs() < 1e-9, "{standing}");
    assert!((u.factor(&q, &prone) - 1.0).abs() < 1e-9);
    // Half way up the tilt band: between the two.
    let c = 0.7f64;
    let tilted = [(1.0 - c * c).sqrt(), 0.0, -c];
    let mid = u.factor(&q, &tilted);
    assert!(mid > 1.0 && mid < standing, "{mid}");
    // The same joint targets: a_env in the student's units, a_env * f in the teacher's.
    let a: Vec<f32> = (0..NUM_JOINTS).map(|i| (i as f32 - 9.5) / 10.0).collect();
    for g in [upright, prone, tilted] {
        let f = u.factor(&q, &g);
        let a_t: Vec<f32> = a.iter().map(|v| (*v as f64 * f) as f32).collect();
        let (te, tt) = (
            student.joint_targets(&q, &g, &a),
            recipe.joint_targets(&q, &g, &a_t),
        );
        for (x, y) in te.iter().zip(&tt) {
            assert!((x - y).abs() < 1e-6, "{g:?}: {x} vs {y}");
        }
    }

    // The ring: env 1 steps at factors 2, 3, 4 (oldest first); env 0 keeps the initial one.
    for f in [2.0, 3.0, 4.0] {
        u.record(1, f);
    }
    let w = blocks * ahc_env::obs::PROPRIO_DIM + 5;
    let mut row = vec![1.0f32; w];
    u.to_teacher_row(1, &mut row);
    for (k, v) in row.iter().enumerate() {
        let b = k / ahc_env::obs::PROPRIO_DIM;
        let at = k % ahc_env::obs::PROPRIO_DIM;
        let want = if b < blocks && at >= ahc_env::obs::PROPRIO_DIM - NUM_JOINTS {
            2.0 + b as f32
        } else {
            1.0
        };
        assert_eq!(*v, want, "slot {k}");
    }
    let mut row0 = vec![1.0f32; w];
    u.to_teacher_row(0, &mut row0);
    assert!((row0[ahc_env::obs::PROPRIO_DIM - 1] as f64 - standing).abs() < 1e-6);
    // One step more: the oldest drops out.
    u.record(1, 5.0);
    let mut row = vec![1.0f32; w];
    u.to_teacher_row(1, &mut row);
    assert_eq!(row[ahc_env::obs::PROPRIO_DIM - 1], 3.0);
    assert_eq!(row[blocks * ahc_env::obs::PROPRIO_DIM - 1], 5.0);

    // The ring round-trips; another shape is refused.
    let s = u.state();
    let mut v = LabelUnits::new(&recipe, &student, n, blocks).unwrap();
    v.restore(s.clone()).unwrap();
    assert_eq!(v.state(), s);
    let mut other = LabelUnits::new(&recipe, &student, n, blocks + 1).unwrap();
    assert!(other.restore(s).unwrap_err().contains("blocks"));
    // Actions relative to the current joint positions have no factor.
    let current = ahc_sim::SimConfig {
        action_mode: ActionMode::Current,
        ..student.clone()
    };
    let e = LabelUnits::new(&recipe, &current, n, blocks).unwrap_err();
    assert!(e.contains("action_mode"), "{e}");
}
