//! The Python peer (`tests/g1_peer.py`, Cyclone DDS) as a child process: installed on first use
//! by `scripts/setup-dds.sh`, configured for loopback-only unicast discovery (multicast is off
//! on `lo` here), killed on drop, and read with a deadline so no test can hang.

#![allow(dead_code)]

use std::io::Read;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Mutex, MutexGuard, Once};
use std::thread;
use std::time::{Duration, Instant};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The DDS tests run one at a time: each runs 500 Hz loops that a 2-core machine feels.
pub fn serial() -> MutexGuard<'static, ()> {
    static LOCK: Mutex<()> = Mutex::new(());
    LOCK.lock().unwrap_or_else(|p| p.into_inner())
}

/// Checks that the set-up (`make test` runs `scripts/setup-dds.sh`) put the Cyclone DDS binding
/// into .deps/py-dds; a test installs nothing itself.
pub fn ensure_py_dds() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let script = root().join("scripts/setup-dds.sh");
        let status = Command::new("bash")
            .arg(&script)
            .arg("--check")
            .status()
            .unwrap_or_else(|e| panic!("cannot run {}: {e}", script.display()));
        assert!(
            status.success(),
            "{} --check failed: the interop tests need cyclonedds in .deps/py-dds (run make setup)",
            script.display()
        );
    });
}

/// Cyclone DDS on `lo` only, no multicast, SPDP unicast to 127.0.0.1's well-known ports.
pub const CYCLONE_LOOPBACK: &str = "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>\
<NetworkInterface name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast></General>\
<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>\
<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";

/// A running peer; killed when dropped.
pub struct Peer {
    child: Child,
    stdout: Option<thread::JoinHandle<String>>,
    stderr: Option<thread::JoinHandle<String>>,
}

fn drain(mut r: impl Read + Send + 'static) -> thread::JoinHandle<String> {
    thread::spawn(move || {
        let mut s = String::new();
        let _ = r.read_to_string(&mut s);
        s
    })
}

impl Peer {
    pub fn spawn(args: &[&str]) -> Peer {
        ensure_py_dds();
        let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/g1_peer.py");
        let mut child = Command::new("python3")
            .arg(&script)
            .args(args)
            .env("PYTHONPATH", root().join(".deps/py-dds"))
            .env("CYCLONEDDS_URI", CYCLONE_LOOPBACK)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start python3 {}: {e}", script.display()));
        let stdout = child.stdout.take().map(drain);
        let stderr = child.stderr.take().map(drain);
        Peer {
            child,
            stdout,
            stderr,
        }
    }

    /// Whether the peer has exited.
    pub fn finished(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(Some(_)))
    }

    /// Waits for exit (at most `limit`) and parses the JSON report on stdout.
    pub fn report(mut self, limit: Duration) -> serde_json::Value {
        let deadline = Instant::now() + limit;
        let status = loop {
            if let Ok(Some(status)) = self.child.try_wait() {
                break status;
            }
            assert!(
                Instant::now() < deadline,
                "peer still running after {limit:?}: killed"
            );
            thread::sleep(Duration::from_millis(20));
        };
        let out = self
            .stdout
            .take()
            .map(|h| h.join().unwrap_or_default())
            .unwrap_or_default();
        let err = self
            .stderr
            .take()
            .map(|h| h.join().unwrap_or_default())
            .unwrap_or_default();
        assert!(status.success(), "peer failed ({status}):\n{err}");
        serde_json::from_str(out.trim())
            .unwrap_or_else(|e| panic!("peer report is not JSON ({e}):\n{out}\n{err}"))
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A JSON number array as f32s.
pub fn f32s(v: &serde_json::Value) -> Vec<f32> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN) as f32)
        .collect()
}
