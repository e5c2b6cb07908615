//! The protocol's rules on the real simulator, each on a scripted case (few envs, short):
//! a limp (zero-action) robot that falls fails a single-behavior trial; a teleported robot that
//! crosses succeeds; leaving the patch sideways ends the trial; a fall does not end a
//! multi-behavior trial; a robot that lies still fails recovery, one held standing succeeds and
//! one that falls again fails; the patches and commands lie in the paper's ranges.

use ahc_eval::{EvalConfig, EvalPolicy, Outcome, PatchRun, PolicyInput, ZeroPolicy, run_table};
use ahc_sim::ResetState;
use ahc_terrain::{EvalTask, TerrainKind};

fn cfg(envs: usize) -> EvalConfig {
    EvalConfig {
        envs_per_patch: envs,
        threads: 1,
        seed: 11,
        progress: false,
        ..EvalConfig::default()
    }
}

/// Standing in the default pose with the base at `(x, y)`, 0.76 m above the ground there.
fn standing(run: &PatchRun, x: f64, y: f64, vel: [f64; 6]) -> ResetState {
    let z = run.env().ground_height(x, y);
    let mut s = ResetState::standing([x, y, z], 0.76, run.env().config().sim.default_q());
    s.base_vel = vel;
    s
}

fn run_to_end(run: &mut PatchRun, policy: &mut dyn EvalPolicy) {
    while run.remaining() > 0 {
        run.step(policy).unwrap();
    }
}

#[test]
fn zero_action_robot_falls_and_fails_single_behavior() {
    let mut run = PatchRun::new(&cfg(2), EvalTask::Locomotion, TerrainKind::Flat, false).unwrap();
    run_to_end(
        &mut run,
        &mut ZeroPolicy {
            multi_behavior: false,
        },
    );
    for t in run.trials().iter().flatten() {
        assert_eq!(t.outcome, Outcome::Terminated, "{t:?}");
        assert!(t.distance < 1.0 && t.time < 5.0, "{t:?}");
    }
    let r = run.result();
    assert_eq!((r.trials, r.successes, r.success_rate), (2, 0, 0.0));
    assert!(r.mean_distance.unwrap() < 1.0);
}

#[test]
fn teleported_robot_that_crosses_succeeds() {
    let mut run = PatchRun::new(&cfg(2), EvalTask::Locomotion, TerrainKind::Flat, false).unwrap();
    let start: Vec<[f64; 3]> = run.env().slots().iter().map(|s| s.origin).collect();
    let mut policy = ZeroPolicy {
        multi_behavior: false,
    };
    let mut k = 0;
    while run.remaining() > 0 {
        k += 1;
        for (i, o) in start.iter().enumerate() {
            // 0.25 m per 0.02 s step: 8 m in 32 steps, always upright.
            let s = standing(&run, o[0] + 0.25 * k as f64, o[1], [0.0; 6]);
            run.env_mut().place(i, &s).unwrap();
        }
        run.step(&mut policy).unwrap();
        assert!(k < 60, "no decision after {k} steps");
    }
    for t in run.trials().iter().flatten() {
        assert_eq!(t.outcome, Outcome::Success, "{t:?}");
        assert!(t.distance >= 8.0 && t.time < 1.0, "{t:?}");
    }
    let r = run.result();
    assert_eq!(r.success_rate, 1.0);
    assert!(r.mean_distance.unwrap() >= 8.0);
}

#[test]
fn leaving_the_patch_sideways_ends_the_trial() {
    let mut run = PatchRun::new(&cfg(1), EvalTask::Locomotion, TerrainKind::Hurdle, true).unwrap();
    let o = run.env().slots()[0].origin;
    let y1 = f64::from(run.env().eval_patch().unwrap().bounds[3]);
    let mut policy = ZeroPolicy {
        multi_behavior: true,
    };
    let mut k = 0;
    while run.remaining() > 0 {
        k += 1;
        let s = standing(
            &run,
            o[0] + 0.01 * k as f64,
            o[1] + 0.3 * k as f64,
            [0.0; 6],
        );
        run.env_mut().place(0, &s).unwrap();
        run.step(&mut policy).unwrap();
        assert!(k < 40, "no decision after {k} steps");
    }
    let t = run.trials()[0].unwrap();
    assert_eq!(t.outcome, Outcome::OffPatch, "{t:?}");
    // Decided on the first step past the side, 4 m from the centre line at 0.3 m per step.
    assert_eq!(k, 14);
    assert!(o[1] + 0.3 * 13.0 < y1 && t.distance < 0.5, "{t:?}");
    assert!(run.env().is_halted(0));
}

#[test]
fn a_fall_does_not_end_a_multi_behavior_trial() {
    let mut run = PatchRun::new(&cfg(3), EvalTask::Locomotion, TerrainKind::Flat, true).unwrap();
    let commands: Vec<[f64; 3]> = run.env().slots().iter().map(|s| s.command).collect();
    let mut policy = ZeroPolicy {
        multi_behavior: true,
    };
    let mut fallen = [false; 3];
    // 3 s: the robots topple within about a second and a half under PD alone.
    for _ in 0..150 {
        run.step(&mut policy).unwrap();
        for (f, h) in fallen.iter_mut().zip(run.env().base_heights()) {
            *f |= h < 0.4;
        }
    }
    assert_eq!(fallen, [true; 3], "every robot fell");
    assert_eq!(run.remaining(), 3, "and every trial goes on");
    run_to_end(&mut run, &mut policy);
    for t in run.trials().iter().flatten() {
        assert_eq!(t.outcome, Outcome::TimeOut, "{t:?}");
        assert!((t.time - 20.0).abs() < 1e-9 && t.distance < 1.0, "{t:?}");
    }
    // The forward command was drawn once, in the paper's range, and held past the training
    // resample interval (10 s).
    let now: Vec<[f64; 3]> = run.env().slots().iter().map(|s| s.command).collect();
    assert_eq!(now, commands);
    for c in commands {
        assert!(
            (0.4..=1.0).contains(&c[0]) && c[1] == 0.0 && c[2] == 0.0,
            "{c:?}"
        );
    }
}

#[test]
fn recovery_lying_still_fails_standing_up_succeeds_falling_again_fails() {
    let mut run = PatchRun::new(&cfg(3), EvalTask::Recovery, TerrainKind::Flat, false).unwrap();
    let o = run.env().slots()[0].origin;
    let mut policy = ZeroPolicy {
        multi_behavior: false,
    };
    let mut k = 0;
    while run.remaining() > 0 {
        k += 1;
        // Env 0 lies still. Env 1 is held standing from 2 s on (a scripted stand-up); env 2 is
        // stood up at 2-3 s, then pushed sideways at 1.5 m/s and left alone.
        if k > 100 && run.trials()[1].is_none() {
            let s = standing(&run, o[0] + 1.0, o[1], [0.0; 6]);
            run.env_mut().place(1, &s).unwrap();
        }
        if (100..150).contains(&k) {
            let vel = if k == 149 {
                [0.0, 1.5, 0.0, 0.0, 0.0, 0.0]
            } else {
                [0.0; 6]
            };
            let s = standing(&run, o[0] - 1.0, o[1], vel);
            run.env_mut().place(2, &s).unwrap();
        }
        run.step(&mut policy).unwrap();
    }
    let t: Vec<_> = run.trials().iter().map(|t| t.unwrap()).collect();
    assert_eq!(t[0].outcome, Outcome::NeverStood, "{:?}", t[0]);
    assert_eq!(t[1].outcome, Outcome::Success, "{:?}", t[1]);
    assert!((t[0].time - 10.0).abs() < 1e-9 && (t[1].time - 10.0).abs() < 1e-9);
    assert_eq!(t[2].outcome, Outcome::FellAgain, "{:?}", t[2]);
    assert!(t[2].time > 3.0 && t[2].time < 8.0, "{:?}", t[2]);
    let r = run.result();
    assert_eq!((r.successes, r.mean_distance), (1, None));
}

#[test]
fn patches_lie_in_the_papers_ranges() {
    for (task, bars) in [(EvalTask::Locomotion, 3), (EvalTask::Recovery, 8)] {
        let run = PatchRun::new(&cfg(1), task, TerrainKind::Discrete, false).unwrap();
        let t = run.env().terrain().expect("the eval strip");
        assert_eq!(t.patches.len(), 4);
        for p in &t.patches {
            let [x0, y0, x1, y1] = p.bounds;
            assert!(((x1 - x0) - 8.0).abs() < 1e-4 && ((y1 - y0) - 8.0).abs() < 1e-4);
            let heights: Vec<f32> = p.info.obstacles.iter().map(|o| o.height).collect();
            match p.kind {
                TerrainKind::Flat => assert!(heights.is_empty() && p.info.slope_deg == 0.0),
                TerrainKind::Slope => {
                    assert!(
                        (12.0..=16.0).contains(&p.info.slope_deg),
                        "{}",
                        p.info.slope_deg
                    )
                }
                TerrainKind::Hurdle => {
                    assert_eq!(heights.len(), bars, "{task:?}");
                    assert!(
                        heights.iter().all(|h| (0.08..=0.10).contains(h)),
                        "{heights:?}"
                    );
                }
                TerrainKind::Discrete => {
                    assert!(!heights.is_empty());
                    assert!(
                        heights.iter().all(|h| (0.08..=0.10).contains(h)),
                        "{heights:?}"
                    );
                }
            }
        }
        // The env stands on the patch it was built for.
        let p = run.env().eval_patch().unwrap();
        let b = run.env().slots()[0].sim.state().base_pos;
        assert_eq!(p.kind, TerrainKind::Discrete);
        assert!(p.contains(b[0] as f32, b[1] as f32));
    }
}

/// Returns a wrong number of actions.
struct Broken;

impl EvalPolicy for Broken {
    fn act(&mut self, input: &PolicyInput) -> Result<Vec<f32>, String> {
        assert_eq!(input.obs.len(), input.n * 69);
        assert_eq!(input.history.len(), input.n * 10 * 69);
        assert_eq!(input.privileged.len(), input.n * 51);
        Ok(vec![0.0; 3])
    }
    fn multi_behavior(&self) -> bool {
        false
    }
    fn name(&self) -> String {
        "broken".into()
    }
}

#[test]
fn a_policy_with_the_wrong_action_shape_is_named() {
    let mut run = PatchRun::new(&cfg(2), EvalTask::Locomotion, TerrainKind::Flat, false).unwrap();
    let e = run.step(&mut Broken).unwrap_err().to_string();
    assert!(e.contains("broken") && e.contains("40"), "{e}");
}

#[test]
fn the_table_covers_both_tasks_on_four_patches() {
    let report = run_table(
        &cfg(1),
        &mut ZeroPolicy {
            multi_behavior: false,
        },
    )
    .unwrap();
    let kinds = |rs: &[ahc_eval::PatchResult]| rs.iter().map(|r| r.terrain).collect::<Vec<_>>();
    assert_eq!(kinds(&report.locomotion), TerrainKind::ALL);
    assert_eq!(kinds(&report.recovery), TerrainKind::ALL);
    assert!(
        report
            .locomotion
            .iter()
            .chain(&report.recovery)
            .all(|r| r.trials == 1 && r.successes == 0)
    );
    let md = report.to_markdown();
    let row = md.lines().nth(4).unwrap();
    assert!(
        row.starts_with("| zero action (PD only) | 0.000 |"),
        "{row}"
    );
    let cells: Vec<&str> = row
        .trim()
        .trim_matches('|')
        .split('|')
        .map(str::trim)
        .collect();
    assert_eq!(cells.len(), 13, "{row}");
    assert!(
        cells.iter().all(|c| *c != "-"),
        "every column filled: {row}"
    );
}
