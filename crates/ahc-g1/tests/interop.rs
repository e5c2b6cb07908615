//! ahc-g1 against an independent peer: Eclipse Cyclone DDS's Python binding with the unitree_hg
//! types and Unitree's CRC written again in Python (`tests/g1_peer.py`), on loopback.

mod common;

use std::thread;
use std::time::{Duration, Instant};

use ahc_g1::codec::{low_cmd_from_wire, low_state_from_wire, to_wire};
use ahc_g1::crc::{low_cmd_crc, low_state_crc};
use ahc_g1::safety::accept_state;
use ahc_g1::{Control, G1Config, LowCmd, LowState, Mode, Transport};
use common::{Peer, f32s, serial};

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The reference messages of `g1_peer.py encode`, built with the same formulas.
fn reference_cmd() -> LowCmd {
    let mut c = LowCmd {
        mode_pr: 1,
        mode_machine: 5,
        reserve: [1, 2, 3, 4],
        ..LowCmd::default()
    };
    for (i, m) in c.motor_cmd.iter_mut().enumerate() {
        let f = i as f32;
        m.mode = (i % 2) as u8;
        (m.q, m.dq, m.tau) = ((0.01 * i as f64) as f32, -0.5 * f, 0.25 * f);
        (m.kp, m.kd, m.reserve) = (10.0 + f, 1.0 + 0.125 * f, 1000 + i as u32);
    }
    c.crc = low_cmd_crc(&c);
    c
}

fn reference_state() -> LowState {
    let mut s = LowState {
        version: [7, 8],
        mode_machine: 5,
        tick: 123_456,
        reserve: [9, 10, 11, 12],
        ..LowState::default()
    };
    s.imu_state.quaternion = [0.9, 0.1, -0.2, 0.3];
    s.imu_state.gyroscope = [0.5, -0.25, 0.125];
    s.imu_state.accelerometer = [0.0, 0.0, 9.81];
    s.imu_state.temperature = -3;
    for (i, m) in s.motor_state.iter_mut().enumerate() {
        let f = i as f64;
        m.mode = 1;
        (m.q, m.dq, m.ddq, m.tau_est) = (
            (0.02 * f) as f32,
            (0.1 * f) as f32,
            (0.0 - f) as f32,
            (0.5 * f) as f32,
        );
        m.temperature = [30 + i as i16, -(i as i16)];
        m.vol = 48.5;
        m.sensor = [i as u32, 2 * i as u32];
        m.motorstate = 0x100 + i as u32;
        m.reserve = [i as u32, i as u32 + 1, i as u32 + 2, i as u32 + 3];
    }
    for (k, b) in s.wireless_remote.iter_mut().enumerate() {
        *b = ((3 * k) % 256) as u8;
    }
    s.crc = low_state_crc(&s);
    s
}

/// Our XCDR1 bytes equal Cyclone's byte for byte, and our CRCs equal the Python crc32_core's.
#[test]
fn wire_bytes_and_crc_match_cyclone_and_python() {
    let report = Peer::spawn(&["encode"]).report(Duration::from_secs(60));
    let (cmd, state) = (reference_cmd(), reference_state());
    let py_cmd = report["lowcmd_hex"].as_str().unwrap_or_default();
    let py_state = report["lowstate_hex"].as_str().unwrap_or_default();
    assert_eq!(hex(&to_wire(&cmd)), py_cmd, "LowCmd_ XCDR1 bytes");
    assert_eq!(hex(&to_wire(&state)), py_state, "LowState_ XCDR1 bytes");
    assert_eq!(
        report["lowcmd_crc"].as_u64(),
        Some(u64::from(cmd.crc)),
        "LowCmd CRC"
    );
    assert_eq!(
        report["lowstate_crc"].as_u64(),
        Some(u64::from(state.crc)),
        "LowState CRC"
    );
    let bytes: Vec<u8> = (0..py_state.len() / 2)
        .map(|i| u8::from_str_radix(&py_state[2 * i..2 * i + 2], 16).unwrap_or(0))
        .collect();
    assert_eq!(low_state_from_wire(&bytes).unwrap(), state);
    assert_eq!(accept_state(&bytes).unwrap(), state);
    assert_eq!(low_cmd_from_wire(&to_wire(&cmd)).unwrap(), cmd);
}

/// The runtime against the peer robot: commands arrive with the right values, mode_machine
/// echoed and a valid CRC; corrupted LowStates are rejected with the reason; when the peer
/// stops publishing, the runtime damps within the watchdog and the peer sees kp = 0.
#[test]
fn runtime_drives_the_peer_robot_and_damps_when_state_stops() {
    let _serial = serial();
    let domain = 17;
    let transport = Transport::open("lo", domain).unwrap();
    // A 60 ms watchdog: the Python peer cannot hold 500 Hz to within 20 ms on a loaded 2-core
    // machine (seen: 22 ms gaps), and a spurious early damping is not what this test is about;
    // the state machine's 20 ms default is tested exactly in the controller's unit tests.
    let config = G1Config {
        watchdog_timeout: 0.06,
        ..G1Config::default()
    };
    let control = Control::new();
    let mut peer = Peer::spawn(&[
        "robot",
        "--domain",
        "17",
        "--seconds",
        "4.5",
        "--stop-state-at",
        "3.5",
        "--corrupt-ticks",
        "600,602",
    ]);
    let watcher = {
        let control = control.clone();
        thread::spawn(move || {
            let deadline = Instant::now() + Duration::from_secs(60);
            while !peer.finished() && Instant::now() < deadline {
                thread::sleep(Duration::from_millis(20));
            }
            control.shutdown();
            peer.report(Duration::from_secs(5))
        })
    };
    let mut policy = |_: &ahc_g1::RobotObservation| -> Result<[f32; 29], String> {
        Err("no policy in this test".into())
    };
    let report = ahc_g1::run(config.clone(), transport, &mut policy, &control);
    let peer = watcher.join().expect("peer watcher");
    eprintln!("runtime: {report:?}\npeer: {peer}");

    // Commands as the peer decoded them with its own IDL, CRC checked by its own crc32_core.
    let received = peer["received"].as_u64().unwrap_or(0);
    assert!(received > 200, "peer received {received} commands");
    assert_eq!(peer["crc_bad"].as_u64(), Some(0), "commands with a bad CRC");
    let published = peer["published"].as_u64().unwrap_or(0);
    assert!(
        published > 1400,
        "peer published {published} states in 3.5 s (500 Hz: 1750)"
    );
    assert!(peer["typed_checks"].as_u64().unwrap_or(0) > 3, "{peer}");
    assert_eq!(
        peer["typed_mismatch"].as_u64(),
        Some(0),
        "Cyclone's deserializer disagrees"
    );
    assert_eq!(peer["corrupted_ticks"], serde_json::json!([600, 602]));
    assert_eq!(
        peer["mode_machine"],
        serde_json::json!([5]),
        "mode_machine echoed"
    );
    assert_eq!(peer["mode_pr"], serde_json::json!([0]));
    assert_eq!(
        peer["motor_mode_ok"],
        serde_json::json!(true),
        "mode 1 on 0-28, 0 on 29-34"
    );
    let first = &peer["first"];
    assert_eq!(f32s(&first["kp"]), config.kp.to_vec(), "first command's kp");
    assert_eq!(f32s(&first["kd"]), config.kd.to_vec());
    assert!(
        f32s(&first["dq"])
            .iter()
            .chain(&f32s(&first["tau"]))
            .all(|&v| v == 0.0)
    );
    // The first command starts MoveToDefault at the measured pose (peer: 0.05 * (i % 5 - 2)).
    for (i, q) in f32s(&first["q"]).iter().enumerate() {
        let measured = 0.05 * ((i % 5) as f32 - 2.0);
        assert!(
            (q - measured).abs() < 0.02,
            "motor {i}: first target {q}, measured {measured}"
        );
    }

    // The corrupted states were rejected, with the reason logged.
    assert_eq!(report.rejected_count, 2, "{:?}", report.rejections);
    for (tick, (_, why)) in [600, 602].iter().zip(&report.rejections) {
        assert!(why.contains(&format!("tick {tick}: bad CRC")), "{why}");
    }

    // ZeroTorque -> MoveToDefault -> Hold, then the watchdog.
    let modes: Vec<Mode> = report.transitions.iter().map(|t| t.to).collect();
    assert_eq!(
        modes,
        vec![Mode::MoveToDefault, Mode::Hold, Mode::Damping],
        "{:?}",
        report.transitions
    );
    let damp = &report.transitions[2];
    assert!(damp.reason.contains("watchdog"), "{damp}");
    let age = damp.state_age.unwrap_or(f64::NAN);
    let limit = f64::from(config.watchdog_timeout) + 2.0 / f64::from(config.command_hz) + 0.003;
    assert!(
        age > f64::from(config.watchdog_timeout) && age <= limit,
        "damped at a state age of {age} s (limit {limit} s)"
    );
    // And the robot saw it: damping commands (kp 0, kd 8) after its last state.
    assert!(
        peer["after_stop_damped"].as_u64().unwrap_or(0) > 100,
        "{peer}"
    );
    assert_eq!(peer["kd_after_stop"], serde_json::json!([8.0]));
    let seen_ms = peer["first_damped_after_stop_ms"]
        .as_f64()
        .unwrap_or(f64::NAN);
    assert!(
        seen_ms < 1e3 * f64::from(config.watchdog_timeout) + 40.0,
        "peer saw damping {seen_ms} ms after its last state"
    );
    eprintln!(
        "watchdog: damped at state age {:.1} ms; peer saw kp = 0 {seen_ms:.1} ms after its last state",
        age * 1e3
    );
}

/// Round trip on loopback: peer LowState -> our take -> our LowCmd (tick echoed in reserve[0])
/// -> peer. Reports the latency the peer measured.
#[test]
fn loopback_round_trip_latency() {
    let _serial = serial();
    let mut transport = Transport::open_topics("lo", 23, "rt/lowcmd", "rt/lowstate").unwrap();
    let mut peer = Peer::spawn(&["robot", "--domain", "23", "--seconds", "4"]);
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut echoed = 0u32;
    while !peer.finished() && Instant::now() < deadline {
        for payload in transport.take_states().unwrap() {
            let Ok(state) = accept_state(&payload.0) else {
                continue;
            };
            let mut cmd = LowCmd {
                mode_machine: state.mode_machine,
                reserve: [state.tick, 0, 0, 0],
                ..LowCmd::default()
            };
            cmd.crc = low_cmd_crc(&cmd);
            transport.publish(&cmd).unwrap();
            echoed += 1;
        }
        thread::sleep(Duration::from_micros(100));
    }
    let report = peer.report(Duration::from_secs(5));
    let mut ms = f32s(&report["latency_ms"]);
    assert!(
        ms.len() > 500,
        "only {} round trips ({echoed} echoed): {report}",
        ms.len()
    );
    ms.sort_by(f32::total_cmp);
    let pct = |p: f32| ms[((ms.len() - 1) as f32 * p) as usize];
    eprintln!(
        "round trip over {} samples: median {:.3} ms, p90 {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        ms.len(),
        pct(0.5),
        pct(0.9),
        pct(0.99),
        pct(1.0)
    );
    assert!(pct(0.5) < 20.0, "median round trip {} ms", pct(0.5));
    assert_eq!(report["crc_bad"].as_u64(), Some(0));
}
