//! The 36-column CSV format: round trip, the 29 -> 20 joint map, and errors that name the
//! file, the row and the column.

use std::path::{Path, PathBuf};

use ahc_motion::csv::{NUM_COLUMNS, format_csv, load_csv, load_dir, write_csv};
use ahc_motion::{MotionClip, MotionError, quat};
use ahc_sim::robot::{JOINTS, NUM_JOINTS};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ahc-motion-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// One valid row whose motor `m` holds `0.01 * m + 0.001`.
fn row(columns: usize) -> String {
    let mut cells: Vec<String> = ["0.1", "0.2", "0.75", "0", "0", "0", "1"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    cells.extend((0..29).map(|m| format!("{}", 0.01 * m as f64 + 0.001)));
    cells.resize(columns, "0.5".to_string());
    cells.join(",")
}

fn write_text(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Loads `text` from a file and returns the CSV error's `(row, column, reason, message)`.
fn csv_error(dir: &Path, name: &str, text: &str) -> (usize, usize, String, String) {
    let path = write_text(dir, name, text);
    let err = load_csv(&path, 30.0).unwrap_err();
    let message = err.to_string();
    assert!(message.contains(&path.display().to_string()), "{message}");
    match err {
        MotionError::Csv {
            path: p,
            row,
            column,
            reason,
        } => {
            assert_eq!(p, path);
            (row, column, reason, message)
        }
        other => panic!("expected a CSV error, got {other:?}"),
    }
}

#[test]
fn written_clip_reads_back_to_1e_9() {
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    let frames = 40;
    let clip = MotionClip {
        name: "random".into(),
        fps: 30.0,
        root_pos: (0..frames)
            .map(|_| std::array::from_fn(|_| rng.random_range(-3.0..3.0)))
            .collect(),
        root_quat_xyzw: (0..frames)
            .map(|_| quat::normalize(std::array::from_fn(|_| rng.random_range(-1.0..1.0))))
            .collect(),
        joints: (0..frames)
            .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0) / 3.0))
            .collect(),
    };
    let dir = scratch("roundtrip");
    let path = dir.join("random.csv");
    write_csv(&clip, &path).unwrap();
    let back = load_csv(&path, 30.0).unwrap();
    assert_eq!(back.name, "random");
    assert_eq!(back.len(), frames);
    for f in 0..frames {
        for k in 0..3 {
            assert!((back.root_pos[f][k] - clip.root_pos[f][k]).abs() < 1e-9);
        }
        for k in 0..4 {
            assert!((back.root_quat_xyzw[f][k] - clip.root_quat_xyzw[f][k]).abs() < 1e-9);
        }
        for j in 0..NUM_JOINTS {
            assert!((back.joints[f][j] - clip.joints[f][j]).abs() < 1e-9);
        }
    }
    // 36 columns, waist and wrists written as 0, no temporary file left behind.
    let text = std::fs::read_to_string(&path).unwrap();
    let first: Vec<f64> = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    assert_eq!(first.len(), NUM_COLUMNS);
    for locked in [12, 13, 14, 19, 20, 21, 26, 27, 28] {
        assert_eq!(first[7 + locked], 0.0, "motor {locked}");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    assert_eq!(load_dir(&dir, 30.0).unwrap().len(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn motor_order_maps_to_paper_order() {
    let dir = scratch("mapping");
    let path = write_text(&dir, "map.csv", &format!("{}\n", row(36)));
    let clip = load_csv(&path, 30.0).unwrap();
    let motor = |m: usize| 0.01 * m as f64 + 0.001;
    let q = clip.joints[0];
    assert_eq!(
        q[12],
        motor(15),
        "left shoulder pitch (motor 15) is paper joint 12"
    );
    assert_eq!(
        q[16],
        motor(22),
        "right shoulder pitch (motor 22) is paper joint 16"
    );
    assert_eq!(q[11], motor(11));
    for (i, j) in JOINTS.iter().enumerate() {
        assert_eq!(q[i], motor(j.motor_index), "{}", j.name);
    }
    for dropped in [12, 13, 14, 19, 20, 21, 26, 27, 28] {
        assert!(
            !q.contains(&motor(dropped)),
            "motor {dropped} must be dropped"
        );
    }
    assert_eq!(clip.root_pos[0], [0.1, 0.2, 0.75]);
    assert_eq!(clip.root_quat_xyzw[0], [0.0, 0.0, 0.0, 1.0]);
    // The text written back holds the same motor values in the same columns.
    let text = format_csv(&clip).unwrap();
    let cells: Vec<&str> = text.trim_end().split(',').collect();
    assert_eq!(cells[7 + 15], format!("{}", motor(15)));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn malformed_files_name_row_and_column() {
    let dir = scratch("malformed");
    let good = row(36);

    let rows = [good.clone(), good.clone(), row(35), good.clone()].join("\n");
    let (r, c, reason, msg) = csv_error(&dir, "short.csv", &rows);
    assert_eq!((r, c), (3, 36), "{msg}");
    assert!(reason.contains("expected 36 columns, found 35"), "{msg}");
    assert!(msg.contains("row 3, column 36"), "{msg}");

    let (r, c, _, msg) = csv_error(&dir, "long.csv", &[good.clone(), row(37)].join("\n"));
    assert_eq!((r, c), (2, 37), "{msg}");

    let mut cells: Vec<&str> = good.split(',').collect();
    cells[9] = "abc";
    let bad = cells.join(",");
    let (r, c, reason, msg) = csv_error(&dir, "abc.csv", &[good.as_str(), &bad].join("\n"));
    assert_eq!((r, c), (2, 10), "{msg}");
    assert!(reason.contains("'abc' is not a number"), "{msg}");

    let mut cells: Vec<&str> = good.split(',').collect();
    cells[4] = "NaN";
    let nan = cells.join(",");
    let text = [good.as_str(), &good, &good, &nan].join("\n");
    let (r, c, reason, msg) = csv_error(&dir, "nan.csv", &text);
    assert_eq!((r, c), (4, 5), "{msg}");
    assert!(reason.contains("not finite"), "{msg}");

    for (name, text) in [("empty.csv", ""), ("blank.csv", "\n \n")] {
        let (r, c, reason, msg) = csv_error(&dir, name, text);
        assert_eq!((r, c), (1, 1), "{msg}");
        assert!(reason.contains("empty"), "{msg}");
    }

    let text = [good.as_str(), "", &good].join("\n");
    let (r, c, reason, msg) = csv_error(&dir, "gap.csv", &text);
    assert_eq!((r, c), (2, 1), "{msg}");
    assert!(reason.contains("empty row"), "{msg}");

    // A trailing newline and CRLF line ends are fine.
    let path = write_text(&dir, "crlf.csv", &format!("{good}\r\n{good}\r\n"));
    assert_eq!(load_csv(&path, 30.0).unwrap().len(), 2);

    let missing = dir.join("missing.csv");
    let msg = load_csv(&missing, 30.0).unwrap_err().to_string();
    assert!(
        msg.contains("cannot read") && msg.contains("missing.csv"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn clip_with_unequal_frame_counts_is_not_written() {
    let mut clip = ahc_motion::stand_up(ahc_motion::Posture::Supine, 30.0);
    clip.root_pos.pop();
    let dir = scratch("unequal");
    let e = write_csv(&clip, dir.join("x.csv")).unwrap_err().to_string();
    assert!(
        e.contains("standup_supine") && e.contains("root positions"),
        "{e}"
    );
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing written"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
