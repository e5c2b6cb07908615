//! The retargeted LAFAN1 G1 CSV format (Unitree's release): no header, one row per frame,
//! 36 comma-separated columns: root x y z [m], root quaternion x y z w (scalar last), then the
//! 29 joint angles [rad] in the robot's motor order. The release is sampled at 30 fps
//! ([`LAFAN_FPS`]); the rate is not stored in the file.
//!
//! Loading keeps the 20 paper joints (`ahc_sim::robot::from_motor_order`): the waist (motors
//! 12-14) and the wrists (19-21, 26-28) are dropped. Writing puts 0 in those columns. Rows and
//! columns in errors are 1-based, as a spreadsheet shows them.

use std::fs;
use std::path::{Path, PathBuf};

use ahc_sim::robot::{NUM_MOTORS, from_motor_order, to_motor_order};

use crate::clip::MotionClip;
use crate::error::MotionError;

/// Frame rate [Hz] of Unitree's retargeted LAFAN1 files.
pub const LAFAN_FPS: f64 = 30.0;
/// Columns per row: 3 root position + 4 root quaternion + 29 motors.
pub const NUM_COLUMNS: usize = 7 + NUM_MOTORS;
/// 1-based column of motor 0 (add the motor index for the others).
pub const FIRST_JOINT_COLUMN: usize = 8;

fn csv_error(path: &Path, row: usize, column: usize, reason: impl Into<String>) -> MotionError {
    MotionError::Csv {
        path: path.to_path_buf(),
        row,
        column,
        reason: reason.into(),
    }
}

/// Parses one row (`row` is 1-based) into its 36 values.
fn parse_row(path: &Path, row: usize, line: &str) -> Result<[f64; NUM_COLUMNS], MotionError> {
    if line.trim().is_empty() {
        return Err(csv_error(path, row, 1, "empty row"));
    }
    let cells: Vec<&str> = line.split(',').collect();
    if cells.len() != NUM_COLUMNS {
        let column = cells.len().min(NUM_COLUMNS) + 1;
        return Err(csv_error(
            path,
            row,
            column,
            format!("expected {NUM_COLUMNS} columns, found {}", cells.len()),
        ));
    }
    let mut values = [0.0; NUM_COLUMNS];
    for (c, cell) in cells.iter().enumerate() {
        let text = cell.trim();
        let v: f64 = text
            .parse()
            .map_err(|_| csv_error(path, row, c + 1, format!("'{text}' is not a number")))?;
        if !v.is_finite() {
            return Err(csv_error(
                path,
                row,
                c + 1,
                format!("'{text}' is not finite"),
            ));
        }
        values[c] = v;
    }
    Ok(values)
}

/// Parses the text of a CSV file (`path` only names it in errors) into a clip at `fps` [Hz].
pub fn parse_csv(path: &Path, text: &str, fps: f64) -> Result<MotionClip, MotionError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(MotionError::Argument(format!(
            "frame rate for {} must be finite and positive, got {fps}",
            path.display()
        )));
    }
    let lines: Vec<&str> = text.lines().collect();
    // Trailing blank lines (a final newline, editor padding) are not frames.
    let used = lines
        .iter()
        .rposition(|l| !l.trim().is_empty())
        .map_or(0, |i| i + 1);
    if used == 0 {
        return Err(csv_error(path, 1, 1, "file is empty (no rows)"));
    }
    let name = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let mut clip = MotionClip {
        name,
        fps,
        root_pos: Vec::with_capacity(used),
        root_quat_xyzw: Vec::with_capacity(used),
        joints: Vec::with_capacity(used),
    };
    for (i, line) in lines[..used].iter().enumerate() {
        let v = parse_row(path, i + 1, line)?;
        clip.root_pos.push([v[0], v[1], v[2]]);
        clip.root_quat_xyzw.push([v[3], v[4], v[5], v[6]]);
        let motors: [f64; NUM_MOTORS] = std::array::from_fn(|m| v[FIRST_JOINT_COLUMN - 1 + m]);
        clip.joints.push(from_motor_order(&motors));
    }
    Ok(clip)
}

/// Loads one CSV file recorded at `fps` [Hz] (use [`LAFAN_FPS`] for Unitree's release). The
/// clip is named after the file stem. Values are parsed, not range-checked: call
/// [`MotionClip::validate`] (or [`MotionClip::clamp_to_limits`]) next.
pub fn load_csv(path: impl AsRef<Path>, fps: f64) -> Result<MotionClip, MotionError> {
    let path = path.as_ref();
    let text = fs::read_to_string(path).map_err(|e| MotionError::io("read", path, e))?;
    parse_csv(path, &text, fps)
}

/// Loads every `*.csv` file of `dir` (not recursive), sorted by file name, all at `fps` [Hz].
pub fn load_dir(dir: impl AsRef<Path>, fps: f64) -> Result<Vec<MotionClip>, MotionError> {
    let dir = dir.as_ref();
    let mut paths: Vec<PathBuf> = Vec::new();
    for entry in fs::read_dir(dir).map_err(|e| MotionError::io("list", dir, e))? {
        let p = entry.map_err(|e| MotionError::io("list", dir, e))?.path();
        if p.is_file() && p.extension().is_some_and(|x| x == "csv") {
            paths.push(p);
        }
    }
    paths.sort();
    paths.iter().map(|p| load_csv(p, fps)).collect()
}

/// The CSV text of `clip` (36 columns, locked motors 0, shortest round-trip number format).
pub fn format_csv(clip: &MotionClip) -> Result<String, MotionError> {
    clip.check_frame_counts()?;
    let n = clip.len();
    let mut text = String::with_capacity(n * NUM_COLUMNS * 12);
    for f in 0..n {
        let motors = to_motor_order(&clip.joints[f], 0.0);
        let values = clip.root_pos[f]
            .iter()
            .chain(&clip.root_quat_xyzw[f])
            .chain(&motors);
        for (c, v) in values.enumerate() {
            if c > 0 {
                text.push(',');
            }
            text.push_str(&v.to_string());
        }
        text.push('\n');
    }
    Ok(text)
}

/// Writes `clip` to `path` in the 36-column format, atomically: the text goes to a temporary
/// file beside `path` that is then renamed over it, so readers never see half a file.
pub fn write_csv(clip: &MotionClip, path: impl AsRef<Path>) -> Result<(), MotionError> {
    let path = path.as_ref();
    let text = format_csv(clip)?;
    Ok(ahc_atomic::replace(path, text.as_bytes())?)
}
