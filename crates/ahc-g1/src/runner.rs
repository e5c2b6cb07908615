//! The deployment's loops around a [`Controller`]: a command thread at `command_hz` (500 Hz)
//! that takes the received LowStates (checked by [`accept_state`], rejections logged with their
//! reason), applies start / stop requests, ticks the controller and publishes its LowCmd; and
//! the policy loop at `policy_hz` (50 Hz) on the calling thread, which calls the [`Policy`] in
//! Run. [`Control`] starts, stops and ends a run from any thread (or stdin, see
//! [`spawn_stdin_keys`]). On shutdown the robot is put in Damping and the damping command is
//! published a few more times before the loops end.

use std::io::BufRead;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread;
use std::time::{Duration, Instant};

use crate::config::G1Config;
use crate::controller::{Controller, Mode, Transition};
use crate::log::{log, log_rejection};
use crate::policy::Policy;
use crate::safety::accept_state;
use crate::transport::Transport;

/// Damping commands published after shutdown is requested.
const FINAL_DAMPING_COMMANDS: usize = 10;
/// Rejection reasons kept in the report.
const REJECTIONS_KEPT: usize = 1000;

#[derive(Debug, Default)]
struct Flags {
    start: AtomicBool,
    stop: AtomicBool,
    shutdown: AtomicBool,
}

/// Requests to a running deployment; cheap to clone and share.
#[derive(Clone, Debug, Default)]
pub struct Control(Arc<Flags>);

impl Control {
    pub fn new() -> Self {
        Self::default()
    }
    /// Hold -> Run at the next command tick (refused, and logged, in other modes).
    pub fn start(&self) {
        self.0.start.store(true, Ordering::SeqCst);
    }
    /// Damping at the next command tick.
    pub fn stop(&self) {
        self.0.stop.store(true, Ordering::SeqCst);
    }
    /// Damping, a few damping commands, then the loops end.
    pub fn shutdown(&self) {
        self.0.shutdown.store(true, Ordering::SeqCst);
    }
    fn take(flag: &AtomicBool) -> bool {
        flag.swap(false, Ordering::SeqCst)
    }
    fn is_shutdown(&self) -> bool {
        self.0.shutdown.load(Ordering::SeqCst)
    }
    /// Whether shutdown was requested.
    pub fn is_shutdown_requested(&self) -> bool {
        self.is_shutdown()
    }
    /// Whether damping was requested and the command loop has not taken the request yet.
    pub fn is_stop_requested(&self) -> bool {
        self.0.stop.load(Ordering::SeqCst)
    }
}

/// Reads stdin lines: empty or `s` = start, `d` = stop (damping), `q` = stop and quit.
pub fn spawn_stdin_keys(control: Control) -> thread::JoinHandle<()> {
    thread::spawn(move || {
        eprintln!(
            "[ahc-g1] keys: Enter or 's' = start policy, 'd' = damping, 'q' = damping and quit"
        );
        for line in std::io::stdin().lock().lines() {
            let Ok(line) = line else { break };
            match line.trim() {
                "" | "s" => control.start(),
                "d" => control.stop(),
                "q" => {
                    control.stop();
                    control.shutdown();
                    break;
                }
                other => eprintln!("[ahc-g1] unknown key '{other}' (s, d, q)"),
            }
        }
    })
}

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct RunReport {
    pub transitions: Vec<Transition>,
    /// (time [s], reason) of rejected LowStates, the first 1000.
    pub rejections: Vec<(f64, String)>,
    pub rejected_count: u64,
    pub states_accepted: u64,
    pub commands_published: u64,
    pub publish_errors: u64,
    pub policy_steps: u64,
    pub final_mode: Option<Mode>,
}

#[derive(Default)]
struct Shared {
    report: RunReport,
    logged_transitions: usize,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic elsewhere must not stop the damping path: take the data as it is.
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn log_new_transitions(c: &Controller, shared: &mut Shared) {
    for t in &c.transitions()[shared.logged_transitions..] {
        log(
            t.time,
            &format!("mode {:?} -> {:?}: {}", t.from, t.to, t.reason),
        );
    }
    shared.logged_transitions = c.transitions().len();
}

struct CommandLoop {
    transport: Transport,
    controller: Arc<Mutex<Controller>>,
    shared: Arc<Mutex<Shared>>,
    control: Control,
    clock: Instant,
    period: Duration,
}

impl CommandLoop {
    fn step(&mut self, now: f64) {
        let payloads = match self.transport.take_states() {
            Ok(p) => p,
            Err(e) => {
                log(now, &format!("reading LowState failed: {e}"));
                Vec::new()
            }
        };
        let mut c = lock(&self.controller);
        let mut shared = lock(&self.shared);
        for payload in payloads {
            match accept_state(&payload.0) {
                Ok(state) => {
                    c.on_state(now, &state);
                    shared.report.states_accepted += 1;
                }
                Err(why) => {
                    let r = &mut shared.report;
                    r.rejected_count += 1;
                    if log_rejection(r.rejected_count) {
                        log(now, &format!("rejected #{}: {why}", r.rejected_count));
                    }
                    if r.rejections.len() < REJECTIONS_KEPT {
                        r.rejections.push((now, why.to_string()));
                    }
                }
            }
        }
        if Control::take(&self.control.0.stop) {
            c.damp(now, "stop command");
        }
        if Control::take(&self.control.0.start)
            && let Err(why) = c.start(now)
        {
            log(now, &why);
        }
        if self.control.is_shutdown() {
            c.damp(now, "shutdown");
        }
        let cmd = c.tick(now);
        log_new_transitions(&c, &mut shared);
        drop(c);
        if let Some(cmd) = cmd {
            match self.transport.publish(&cmd) {
                Ok(()) => shared.report.commands_published += 1,
                Err(e) => {
                    shared.report.publish_errors += 1;
                    if log_rejection(shared.report.publish_errors) {
                        log(now, &format!("publishing LowCmd failed: {e}"));
                    }
                }
            }
        }
    }

    fn run(mut self) {
        let mut next = Instant::now();
        let mut final_commands = 0;
        while final_commands < FINAL_DAMPING_COMMANDS {
            self.step(self.clock.elapsed().as_secs_f64());
            if self.control.is_shutdown() {
                final_commands += 1;
            }
            next += self.period;
            let now = Instant::now();
            match next.checked_duration_since(now) {
                Some(wait) => thread::sleep(wait),
                None => next = now, // late: do not burst to catch up
            }
        }
    }
}

/// Runs a deployment until [`Control::shutdown`]; `config` must have been validated.
pub fn run<P: Policy>(
    config: G1Config,
    transport: Transport,
    policy: &mut P,
    control: &Control,
) -> RunReport {
    let clock = Instant::now();
    let command_period = Duration::from_secs_f64(1.0 / f64::from(config.command_hz));
    let policy_period = Duration::from_secs_f64(1.0 / f64::from(config.policy_hz));
    let controller = Arc::new(Mutex::new(Controller::new(config)));
    let shared = Arc::new(Mutex::new(Shared::default()));
    log(0.0, "runtime started in ZeroTorque, waiting for LowState");
    let command_loop = CommandLoop {
        transport,
        controller: Arc::clone(&controller),
        shared: Arc::clone(&shared),
        control: control.clone(),
        clock,
        period: command_period,
    };
    let handle = thread::spawn(move || command_loop.run());
    let mut next = Instant::now();
    while !control.is_shutdown() && !handle.is_finished() {
        let obs = {
            let c = lock(&controller);
            (c.mode() == Mode::Run).then(|| c.observation()).flatten()
        };
        if let Some(obs) = obs {
            let result = policy.act(&obs);
            let now = clock.elapsed().as_secs_f64();
            lock(&controller).on_policy(now, result);
            lock(&shared).report.policy_steps += 1;
        }
        next += policy_period;
        match next.checked_duration_since(Instant::now()) {
            Some(wait) => thread::sleep(wait),
            None => next = Instant::now(),
        }
    }
    control.shutdown();
    if handle.join().is_err() {
        log(clock.elapsed().as_secs_f64(), "command loop panicked");
    }
    let c = lock(&controller);
    let mut report = std::mem::take(&mut lock(&shared).report);
    report.transitions = c.transitions().to_vec();
    report.final_mode = Some(c.mode());
    report
}
