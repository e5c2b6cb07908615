//! The event files ahc writes, read by TensorBoard's own reader (`EventFileLoader` from the
//! PyPI wheel `tensorboard`, which `scripts/setup-tb.sh` puts into .deps/py-tb; `make test`
//! runs it first): every logged scalar arrives with its step, tag and value, and a resumed run's
//! event files hold each iteration once, with the values logged after the resume.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

use ahc_run::metrics::Metrics;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `step tag value` per scalar of every event file in `tb`, in file-name order.
const READER: &str = r#"
import os, sys
from tensorboard.backend.event_processing.event_file_loader import EventFileLoader
tb = sys.argv[1]
for name in sorted(os.listdir(tb)):
    for e in EventFileLoader(os.path.join(tb, name)).Load():
        for v in e.summary.value:
            x = v.simple_value if v.HasField("simple_value") else v.tensor.float_val[0]
            print(e.step, v.tag, repr(float(x)))
"#;

#[test]
fn tensorboard_reads_every_scalar_once_after_a_resume() {
    let setup = root().join("scripts/setup-tb.sh");
    let ok = Command::new("bash")
        .arg(&setup)
        .arg("--check")
        .status()
        .expect("bash runs");
    assert!(
        ok.success(),
        "{} --check failed: this test needs TensorBoard's reader in .deps/py-tb (run make setup)",
        setup.display()
    );
    let dir = std::env::temp_dir().join(format!("ahc-tb-reader-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let row = |it: u64, base: f64| {
        BTreeMap::from([
            ("episode/length".to_string(), base + it as f64),
            ("ppo/kl".to_string(), 0.25 * it as f64),
        ])
    };
    let mut m = Metrics::open(&dir, 0).unwrap();
    for it in 0..4 {
        m.log(it, &row(it, 100.0)).unwrap();
    }
    drop(m);
    // Resumed from a checkpoint after iteration 1: 2 and 3 are logged again, then 4.
    let mut m = Metrics::open(&dir, 2).unwrap();
    for it in 2..5 {
        m.log(it, &row(it, 200.0)).unwrap();
    }
    drop(m);
    let out = Command::new("python3")
        .arg("-c")
        .arg(READER)
        .arg(dir.join("tb"))
        .env("PYTHONPATH", root().join(".deps/py-tb"))
        .output()
        .expect("python3 runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut got: BTreeMap<(i64, String), Vec<f64>> = BTreeMap::new();
    for line in text.lines() {
        let mut f = line.split_whitespace();
        let step: i64 = f.next().unwrap().parse().unwrap();
        let tag = f.next().unwrap().to_string();
        let v: f64 = f.next().unwrap().parse().unwrap();
        got.entry((step, tag)).or_default().push(v);
    }
    let mut want: BTreeMap<(i64, String), Vec<f64>> = BTreeMap::new();
    for it in 0..5u64 {
        let base = if it < 2 { 100.0 } else { 200.0 };
        for (tag, v) in row(it, base) {
            want.insert((it as i64, tag), vec![v]);
        }
    }
    assert_eq!(got, want, "what TensorBoard read:\n{text}");
    std::fs::remove_dir_all(&dir).ok();
}
