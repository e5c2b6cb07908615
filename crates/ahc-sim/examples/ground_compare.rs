//! The same robot, the same start and the same PD targets on MuJoCo's plane, on a flat height
//! field collided alone, and on the same field as `build_g1` builds it (standing on the plane,
//! its flat vertices sunk below it): how far each run drifts from the plane's, and what the
//! contacts look like. Shows why a field without pits stands on the plane (`model::add_ground`).
//!
//!   cargo run --release --example ground_compare [TRIALS] [CELL_M]
//!
//! The field collided alone is the flat field with one vertex in a far corner 1 cm down (a field
//! with pits is not put on the plane).
//! Each trial starts lying (the base 0.25 m up, rolled or pitched by a quarter turn) or standing,
//! then follows a smoothed random walk of joint targets around the default pose for 5 s (250
//! policy steps). Printed per start kind: mean base height, mean contact count and mean ground
//! contacts of non-foot bodies on each ground, the mean |z_plane - z_field| and the time at which
//! the base positions first differ by more than 0.05 m.

use ahc_sim::{Ground, ResetState, RobotSim, SimConfig, build_g1};
use ahc_terrain::HeightField;

/// A small deterministic generator (the example needs the same stream for both grounds).
struct Lcg(u64);
impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn start(kind: usize, trial: usize, cfg: &SimConfig) -> ResetState {
    let q = cfg.default_q();
    if kind == 0 {
        return ResetState::standing([0.0; 3], cfg.standing_height, q);
    }
    // A quarter turn about x (on the side) or y (on the back or front), by trial.
    let h = std::f64::consts::FRAC_PI_4;
    let (c, s) = (h.cos(), h.sin());
    let quat = match trial % 4 {
        0 => [c, s, 0.0, 0.0],
        1 => [c, -s, 0.0, 0.0],
        2 => [c, 0.0, s, 0.0],
        _ => [c, 0.0, -s, 0.0],
    };
    let mut st = ResetState::standing([0.0; 3], 0.25, q);
    st.base_quat = quat;
    st
}

struct Stats {
    height: f64,
    ncon: f64,
    body_ground: f64,
    steps: usize,
    /// Ground contacts seen, and those whose normal is more than 2 degrees off vertical.
    ground_contacts: usize,
    tilted: usize,
    /// Sum of the tilted normals' angles from vertical [deg].
    tilt_deg: f64,
    /// Sum of penetration depths of the ground contacts [m].
    depth: f64,
}

/// Stands the robot still (zero action) for 1 s and prints every contact: the two geoms, the
/// point relative to the base, the distance and the normal force.
fn dump_settled_contacts(g1: &ahc_sim::G1Model, cfg: &SimConfig, ground: &str) {
    use ahc_sim::mujoco_rs::prelude::MjtObjBase as MjtObj;
    let reset = start(0, 0, cfg);
    let mut sim = RobotSim::new(g1, cfg, [0.0; 3]);
    sim.set_reset_state(reset.clone());
    sim.reset(&reset);
    let name = |g: i32| {
        g1.model
            .id_to_name(MjtObj::mjOBJ_GEOM, g as usize)
            .unwrap_or("?")
            .to_string()
    };
    let mut line = String::new();
    for k in 0..50 {
        sim.step(&[0.0; 20]);
        // Forces as the sim reads them (right after the solve; MjData's contact list is the
        // next step's by now). Self-contacts cancel in the sum.
        let total: f64 = sim.state().body_force.iter().map(|f| f[2]).sum();
        if k % 2 == 0 {
            line += &format!(" {total:.0}");
        }
    }
    println!("{ground}: total normal force [N] every 2nd policy step:{line}");
    let base = sim.state().base_pos;
    println!("{ground}: standing still 1 s, base z {:.4} m", base[2]);
    for c in sim.data().contact().iter() {
        println!(
            "  {:>22} - {:<22} at ({:+.3}, {:+.3}, {:+.4}) dist {:+.5}",
            name(c.geom1),
            name(c.geom2),
            c.pos[0] - base[0],
            c.pos[1] - base[1],
            c.pos[2],
            c.dist
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let trials: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(16);
    let cell: f32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.1);
    let cfg = SimConfig::default();
    let n = (10.0 / cell).round() as usize + 1;
    let field = HeightField::new(n, n, cell, [-5.0, -5.0]);
    let mut pitted = field.clone();
    pitted.heights[0] = -0.01;
    let plane = build_g1(&cfg, Ground::Plane).expect("plane model");
    let hfield = build_g1(&cfg, Ground::Terrain(&pitted)).expect("height-field model");
    let on_plane = build_g1(&cfg, Ground::Terrain(&field)).expect("field-on-plane model");
    let models = [&plane, &hfield, &on_plane];
    let names = ["plane", "field alone", "field on plane"];
    println!("height field: {n} x {n} vertices, cell {cell} m; {trials} trials per start");
    for (g1, g) in models.iter().zip(names) {
        dump_settled_contacts(g1, &cfg, g);
    }
    for (kind, name) in [(0, "standing"), (1, "lying")] {
        let mut stats = [0, 1, 2].map(|_| Stats {
            height: 0.0,
            ncon: 0.0,
            body_ground: 0.0,
            steps: 0,
            ground_contacts: 0,
            tilted: 0,
            tilt_deg: 0.0,
            depth: 0.0,
        });
        // Per other ground: sum of |dz| to the plane's run, steps, sum of split times, splits.
        let mut drift = [(0.0, 0usize, 0.0, 0usize); 3];
        for trial in 0..trials {
            let reset = start(kind, trial, &cfg);
            let mut sims = models.map(|g| {
                let mut s = RobotSim::new(g, &cfg, [0.0; 3]);
                s.set_reset_state(reset.clone());
                s.reset(&reset);
                s
            });
            let mut rng = Lcg(trial as u64 + 1);
            let mut action = [0.0f32; 20];
            let mut split = [None; 3];
            for step in 0..250 {
                for a in &mut action {
                    *a = (0.9 * f64::from(*a) + 0.3 * rng.unit()).clamp(-1.0, 1.0) as f32;
                }
                for (k, sim) in sims.iter_mut().enumerate() {
                    sim.step(&action);
                    let st = sim.state();
                    let s = &mut stats[k];
                    s.height += st.base_pos[2];
                    s.ncon += st.ncon as f64;
                    // Bodies 0 (world) and the two ankles' soles are not counted.
                    s.body_ground += st
                        .body_ground_contacts
                        .iter()
                        .map(|c| f64::from(*c))
                        .sum::<f64>();
                    s.steps += 1;
                    // MjData's list is the next step's by now: its geometry is valid.
                    let cos_2deg = 2.0f64.to_radians().cos();
                    for c in sim.data().contact().iter() {
                        let ground = sim.model().geom_bodyid()[c.geom1 as usize] == 0
                            || sim.model().geom_bodyid()[c.geom2 as usize] == 0;
                        if ground {
                            s.ground_contacts += 1;
                            if c.frame[2].abs() < cos_2deg {
                                s.tilted += 1;
                                s.tilt_deg += c.frame[2].abs().min(1.0).acos().to_degrees();
                            }
                            s.depth += (-c.dist).max(0.0);
                        }
                    }
                }
                let a = sims[0].state().base_pos;
                for k in 1..3 {
                    let b = sims[k].state().base_pos;
                    let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2))
                        .sqrt();
                    drift[k].0 += (a[2] - b[2]).abs();
                    drift[k].1 += 1;
                    if split[k].is_none() && d > 0.05 {
                        split[k] = Some(step as f64 * cfg.dt * cfg.decimation as f64);
                    }
                }
            }
            for k in 1..3 {
                if let Some(t) = split[k] {
                    drift[k].2 += t;
                    drift[k].3 += 1;
                }
            }
        }
        println!("{name}:");
        for (k, g) in names.iter().enumerate() {
            let s = &stats[k];
            let m = s.steps as f64;
            let gc = s.ground_contacts.max(1) as f64;
            println!(
                "  {g:14} mean base z {:.3} m, contacts {:.1}, body-ground contacts {:.1}, \
                 normals > 2 deg off vertical {:.1} % (by {:.0} deg on average), mean depth {:.2} mm",
                s.height / m,
                s.ncon / m,
                s.body_ground / m,
                100.0 * s.tilted as f64 / gc,
                s.tilt_deg / s.tilted.max(1) as f64,
                1e3 * s.depth / gc
            );
        }
        for k in 1..3 {
            let (dz, n, t, splits) = drift[k];
            println!(
                "  {} vs plane: mean |dz| {:.4} m; base 5 cm apart in {splits} of {trials} trials{}",
                names[k],
                dz / n as f64,
                if splits > 0 {
                    format!(", after {:.2} s on average", t / splits as f64)
                } else {
                    String::new()
                }
            );
        }
    }
}
