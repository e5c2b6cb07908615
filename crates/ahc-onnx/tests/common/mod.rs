//! Shared test helpers: seeded random specs and observation rows, and Python's onnxruntime as
//! the reference ONNX runtime (`tests/ort_run.py` as a child process, installed on first use by
//! `scripts/setup-onnx.sh` into .deps/py-onnx, read with a deadline so no test can hang).

#![allow(dead_code)]

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::thread;
use std::time::{Duration, Instant};

use ahc_onnx::{Activation, Body, Dense, MlpSpec, Normalizer, PolicySpec};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The student's widths: 10 x 69 history ++ 69 current, 20 actions, 2 experts.
pub const D: usize = 759;
pub const A: usize = 20;
pub const K: usize = 2;
pub const HIDDEN: [usize; 2] = [64, 32];

pub fn rng(seed: u64) -> Pcg64 {
    Pcg64::seed_from_u64(seed)
}

/// PyTorch's default init, `U(-1/sqrt(in), 1/sqrt(in))` for weights and biases.
pub fn dense(rng: &mut Pcg64, in_dim: usize, out_dim: usize) -> Dense {
    let bound = 1.0 / (in_dim as f32).sqrt();
    let mut draw = |n: usize| (0..n).map(|_| rng.random_range(-bound..bound)).collect();
    Dense {
        in_dim,
        out_dim,
        weight: draw(in_dim * out_dim),
        bias: draw(out_dim),
    }
}

pub fn mlp(
    rng: &mut Pcg64,
    input: usize,
    hidden: &[usize],
    output: usize,
    activation: Activation,
) -> MlpSpec {
    let widths: Vec<usize> = std::iter::once(input)
        .chain(hidden.iter().copied())
        .chain([output])
        .collect();
    let layers = widths.windows(2).map(|w| dense(rng, w[0], w[1])).collect();
    MlpSpec { layers, activation }
}

pub fn normalizer(rng: &mut Pcg64, d: usize) -> Normalizer {
    Normalizer {
        mean: (0..d).map(|_| rng.random_range(-1.0..1.0)).collect(),
        inv_std: (0..d).map(|_| rng.random_range(0.2..3.0)).collect(),
        clip: 5.0,
    }
}

/// A random spec: `experts = None` for a plain MLP, `Some(k)` for a mixture of k.
pub fn spec(
    seed: u64,
    experts: Option<usize>,
    activation: Activation,
    d: usize,
    hidden: &[usize],
    a: usize,
) -> PolicySpec {
    let mut r = rng(seed);
    let normalizer = normalizer(&mut r, d);
    let body = match experts {
        None => Body::Mlp(mlp(&mut r, d, hidden, a, activation)),
        Some(k) => Body::Moe {
            experts: (0..k)
                .map(|_| mlp(&mut r, d, hidden, a, activation))
                .collect(),
            gate: mlp(&mut r, d, hidden, k, activation),
        },
    };
    PolicySpec { normalizer, body }
}

/// `n` rows `[n, D]`: `x = mean + u / inv_std`, `u ~ U(-8, 8)`, so that about 3/8 of the
/// normalized values lie beyond the clip of 5.
pub fn rows(seed: u64, spec: &PolicySpec, n: usize) -> Vec<f32> {
    let mut r = rng(seed);
    let nz = &spec.normalizer;
    (0..n)
        .flat_map(|_| {
            nz.mean
                .iter()
                .zip(&nz.inv_std)
                .map(|(m, s)| m + r.random_range(-8.0f32..8.0) / s)
                .collect::<Vec<_>>()
        })
        .collect()
}

/// How many values of `x` the normalizer clips.
pub fn clipped(spec: &PolicySpec, x: &[f32]) -> usize {
    let nz = &spec.normalizer;
    let d = nz.mean.len();
    x.iter()
        .enumerate()
        .filter(|(i, v)| ((**v - nz.mean[i % d]) * nz.inv_std[i % d]).abs() > nz.clip)
        .count()
}

pub const ACTIVATIONS: [Activation; 3] = [
    Activation::Elu,
    Activation::LeakyRelu { slope: 0.2 },
    Activation::Tanh,
];

/// The repository root.
pub fn root() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    root.canonicalize().unwrap_or(root)
}

/// The pip --target folder that `scripts/setup-onnx.sh` fills.
pub fn py_onnx() -> PathBuf {
    root().join(".deps/py-onnx")
}

/// How long the set-up's check may take (an import of onnxruntime: about a second).
const SETUP_LIMIT: Duration = Duration::from_secs(120);
/// How long one onnxruntime child may take (import, load, a few runs: about a second).
const ORT_LIMIT: Duration = Duration::from_secs(180);

/// What a finished child left: its exit status and both streams.
struct Finished {
    status: std::process::ExitStatus,
    stdout: String,
    stderr: String,
}

fn drain(mut r: impl Read + Send + 'static) -> thread::JoinHandle<String> {
    thread::spawn(move || {
        let mut bytes = Vec::new();
        let _ = r.read_to_end(&mut bytes);
        String::from_utf8_lossy(&bytes).into_owned()
    })
}

/// Runs `cmd` to completion, killed after `limit`; `Err` names the command (`what`) and carries
/// its stderr when it cannot start or runs out of time.
fn run_with_deadline(mut cmd: Command, what: &str, limit: Duration) -> Result<Finished, String> {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start `{what}`: {e}"))?;
    let stdout = child.stdout.take().map(drain);
    let stderr = child.stderr.take().map(drain);
    let join = |h: Option<thread::JoinHandle<String>>| {
        h.map(|h| h.join().unwrap_or_default()).unwrap_or_default()
    };
    let deadline = Instant::now() + limit;
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if Instant::now() < deadline => thread::sleep(Duration::from_millis(10)),
            Ok(None) => {
                let _ = child.kill();
                let _ = child.wait();
                let err = join(stderr);
                return Err(format!(
                    "`{what}` still running after {limit:?}: killed. stderr:\n{err}"
                ));
            }
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("cannot wait for `{what}`: {e}"));
            }
        }
    };
    Ok(Finished {
        status,
        stdout: join(stdout),
        stderr: join(stderr),
    })
}

/// Checks once per test binary that the set-up (`make test` runs `scripts/setup-onnx.sh`) put
/// onnxruntime into .deps/py-onnx; a test installs nothing itself. Every caller sees the same
/// failure if it fails.
pub fn ensure_py_onnx() {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    let done = DONE.get_or_init(|| {
        let script = root().join("scripts/setup-onnx.sh");
        let what = format!("bash {}", script.display());
        let mut cmd = Command::new("bash");
        cmd.arg(&script).arg("--check");
        let out = run_with_deadline(cmd, &what, SETUP_LIMIT)?;
        if out.status.success() {
            Ok(())
        } else {
            Err(format!(
                "`{what} --check` failed ({}): the equivalence tests need onnxruntime in {} \
                 (run make setup).\n\
                 stdout:\n{}\nstderr:\n{}",
                out.status,
                py_onnx().display(),
                out.stdout,
                out.stderr
            ))
        }
    });
    if let Err(e) = done {
        panic!("{e}");
    }
}

/// One output tensor of one run.
#[derive(Debug, Clone)]
pub struct OrtOutput {
    pub name: String,
    pub shape: Vec<usize>,
    pub values: Vec<f32>,
}

/// What `tests/ort_run.py` reports for one model and its inputs.
#[derive(Debug, Clone)]
pub struct OrtReport {
    /// `onnxruntime.__version__`.
    pub version: String,
    /// The graph input's declared shape as onnxruntime reads it: a symbolic dimension is a
    /// JSON string, a fixed one a number.
    pub input_shape: Vec<serde_json::Value>,
    /// The graph's output names, in order.
    pub outputs: Vec<String>,
    /// Per input, the outputs in graph order.
    pub runs: Vec<Vec<OrtOutput>>,
}

/// A temporary folder, removed on drop (a failed test leaves nothing behind either).
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> TempDir {
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let n = COUNT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("ahc-onnx-ort-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir)
            .unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn json_f32s(v: &serde_json::Value, what: &str) -> Vec<f32> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what}: not an array"))
        .iter()
        // null is how the script writes NaN and infinities: NaN fails every tolerance.
        .map(|x| x.as_f64().map_or(f32::NAN, |x| x as f32))
        .collect()
}

fn json_usizes(v: &serde_json::Value, what: &str) -> Vec<usize> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what}: not an array: {v}"))
        .iter()
        .map(|x| {
            x.as_u64()
                .unwrap_or_else(|| panic!("{what}: not a size: {x}")) as usize
        })
        .collect()
}

fn parse_report(text: &str, what: &str) -> OrtReport {
    let v: serde_json::Value = serde_json::from_str(text.trim())
        .unwrap_or_else(|e| panic!("`{what}` printed no JSON report ({e}):\n{text}"));
    let field = |k: &str| {
        v.get(k)
            .unwrap_or_else(|| panic!("`{what}`: report has no {k:?}"))
    };
    let input = &field("inputs")[0];
    OrtReport {
        version: field("onnxruntime").as_str().unwrap_or("?").to_string(),
        input_shape: input["shape"].as_array().cloned().unwrap_or_default(),
        outputs: field("outputs")
            .as_array()
            .map(|a| a.iter().map(|n| n.as_str().unwrap_or("?").into()).collect())
            .unwrap_or_default(),
        runs: field("runs")
            .as_array()
            .unwrap_or_else(|| panic!("`{what}`: runs is not an array"))
            .iter()
            .map(|run| {
                run.as_array()
                    .unwrap_or_else(|| panic!("`{what}`: a run is not an array"))
                    .iter()
                    .map(|o| OrtOutput {
                        name: o["name"].as_str().unwrap_or("?").to_string(),
                        shape: json_usizes(&o["shape"], what),
                        values: json_f32s(&o["values"], what),
                    })
                    .collect()
            })
            .collect(),
    }
}

/// Runs the model file at `model` through one onnxruntime session, once per input
/// `[rows, d]` (row counts may differ), and returns the report.
pub fn ort_run_file(model: &Path, inputs: &[&[f32]], d: usize) -> OrtReport {
    ensure_py_onnx();
    let tmp = TempDir::new();
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/ort_run.py");
    let mut args = vec![
        "-S".to_string(),
        script.display().to_string(),
        model.display().to_string(),
        d.to_string(),
    ];
    for (i, x) in inputs.iter().enumerate() {
        assert_eq!(x.len() % d, 0, "input {i} is not whole rows of {d}");
        let path = tmp.0.join(format!("input-{i}.f32"));
        let bytes: Vec<u8> = x.iter().flat_map(|v| v.to_le_bytes()).collect();
        std::fs::write(&path, bytes)
            .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
        args.push(path.display().to_string());
    }
    let pythonpath = py_onnx();
    let what = format!(
        "PYTHONPATH={} python3 {}",
        pythonpath.display(),
        args.join(" ")
    );
    let mut cmd = Command::new("python3");
    cmd.args(&args).env("PYTHONPATH", &pythonpath);
    let out = run_with_deadline(cmd, &what, ORT_LIMIT).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        out.status.success(),
        "`{what}` failed ({}). stderr:\n{}",
        out.status,
        out.stderr
    );
    let report = parse_report(&out.stdout, &what);
    assert_eq!(
        report.runs.len(),
        inputs.len(),
        "`{what}`: one run per input"
    );
    report
}

/// The same from the model's bytes (written to a temporary file).
pub fn ort_run_bytes(bytes: &[u8], inputs: &[&[f32]], d: usize) -> OrtReport {
    let tmp = TempDir::new();
    let path = tmp.0.join("model.onnx");
    std::fs::write(&path, bytes).unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
    ort_run_file(&path, inputs, d)
}

/// Runs `x [rows, d]` once; each output as (shape, values), in graph order.
pub fn ort_run(bytes: &[u8], x: &[f32], d: usize) -> Vec<(Vec<usize>, Vec<f32>)> {
    let mut report = ort_run_bytes(bytes, &[x], d);
    report
        .runs
        .remove(0)
        .into_iter()
        .map(|o| (o.shape, o.values))
        .collect()
}

/// Largest absolute difference.
pub fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}
