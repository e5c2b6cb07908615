//! Curriculum: initial spread, level moves, legged_gym's decision rule.

use ahc_terrain::{LevelMove, TerrainCurriculum, legged_gym_move};

#[test]
fn envs_spread_over_columns_and_initial_levels() {
    let c = TerrainCurriculum::new(1000, 10, 12, 4, 3).unwrap();
    assert_eq!(c.num_envs(), 1000);
    let mut seen = [0usize; 10];
    for env in 0..1000 {
        assert_eq!(c.column(env), env % 12);
        seen[c.level(env)] += 1;
    }
    // Uniform on 0..=4: each level about 200 times, nothing above 4.
    for (l, &n) in seen.iter().enumerate() {
        if l <= 4 {
            assert!((120..=280).contains(&n), "level {l}: {n}");
        } else {
            assert_eq!(n, 0, "level {l}");
        }
    }
    let m = c.mean_level();
    assert!((m - 2.0).abs() < 0.25, "mean {m}");
}

#[test]
fn max_init_level_is_clamped_to_the_top() {
    let c = TerrainCurriculum::new(200, 3, 4, 9, 0).unwrap();
    assert!((0..200).all(|e| c.level(e) < 3));
    assert!((0..200).any(|e| c.level(e) == 2));
    let zero = TerrainCurriculum::new(50, 10, 4, 0, 0).unwrap();
    assert!((0..50).all(|e| zero.level(e) == 0));
    assert_eq!(zero.mean_level(), 0.0);
}

#[test]
fn up_down_stay() {
    let mut c = TerrainCurriculum::new(1, 10, 1, 0, 5).unwrap();
    assert_eq!(c.apply(0, LevelMove::Down), 0, "down saturates at 0");
    assert_eq!(c.apply(0, LevelMove::Up), 1);
    assert_eq!(c.apply(0, LevelMove::Up), 2);
    assert_eq!(c.apply(0, LevelMove::Stay), 2);
    assert_eq!(c.apply(0, LevelMove::Down), 1);
    assert_eq!(c.level(0), 1);
    for _ in 0..8 {
        c.apply(0, LevelMove::Up);
    }
    assert_eq!(c.level(0), 9);
}

#[test]
fn up_past_the_top_draws_a_random_level() {
    let levels = 10;
    let mut c = TerrainCurriculum::new(300, levels, 12, 0, 8).unwrap();
    let mut landed = [0usize; 10];
    for env in 0..300 {
        for _ in 0..levels - 1 {
            c.apply(env, LevelMove::Up);
        }
        assert_eq!(c.level(env), levels - 1);
        let l = c.apply(env, LevelMove::Up);
        assert!(l < levels);
        landed[l] += 1;
    }
    // Uniform over 0..10: every level is hit, none dominates.
    assert!(landed.iter().all(|&n| n > 5 && n < 80), "{landed:?}");
}

#[test]
fn same_seed_same_draws() {
    let run = |seed| {
        let mut c = TerrainCurriculum::new(64, 10, 12, 4, seed).unwrap();
        for env in 0..64 {
            for _ in 0..12 {
                c.apply(env, LevelMove::Up);
            }
        }
        (0..64).map(|e| c.level(e)).collect::<Vec<_>>()
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
}

#[test]
fn invalid_sizes_are_rejected() {
    assert_eq!(
        TerrainCurriculum::new(4, 0, 12, 4, 0).unwrap_err().field(),
        Some("levels")
    );
    assert_eq!(
        TerrainCurriculum::new(4, 10, 0, 4, 0).unwrap_err().field(),
        Some("columns")
    );
}

#[test]
fn legged_gym_rule() {
    // Up: more than half a patch (4 m) from the origin.
    assert_eq!(legged_gym_move(4.1, 8.0, 10.0), LevelMove::Up);
    assert_eq!(
        legged_gym_move(4.0, 8.0, 2.0),
        LevelMove::Stay,
        "exactly half is not up"
    );
    // Down: less than half of the commanded distance.
    assert_eq!(legged_gym_move(1.9, 8.0, 4.0), LevelMove::Down);
    assert_eq!(
        legged_gym_move(2.0, 8.0, 4.0),
        LevelMove::Stay,
        "exactly half is not down"
    );
    assert_eq!(legged_gym_move(3.0, 8.0, 4.0), LevelMove::Stay);
    // Up wins over down when both hold (a long command the robot half followed).
    assert_eq!(legged_gym_move(5.0, 8.0, 20.0), LevelMove::Up);
    // Standing still with a zero command stays.
    assert_eq!(legged_gym_move(0.0, 8.0, 0.0), LevelMove::Stay);
}
