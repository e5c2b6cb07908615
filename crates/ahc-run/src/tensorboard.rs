//! TensorBoard event files, written by hand: a TFRecord stream of `Event` protocol buffers with
//! scalar summaries. Enough of the format to be read by TensorBoard and tbparse:
//!
//! record = `len: u64 LE`, `masked_crc32c(len bytes): u32 LE`, `data`, `masked_crc32c(data): u32 LE`;
//! `Event { wall_time: double = 1, step: int64 = 2, file_version: string = 3, summary: Summary = 5 }`,
//! `Summary { value: repeated Value = 1 }`, `Value { tag: string = 1, simple_value: float = 2 }`.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::RunError;

/// CRC-32C (Castagnoli), bitwise table-free form (event files are small).
pub fn crc32c(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0x82F6_3B78
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// TFRecord's masked CRC.
pub fn masked_crc(data: &[u8]) -> u32 {
    let c = crc32c(data);
    (c.rotate_right(15)).wrapping_add(0xA282_EAD8)
}

fn varint(mut v: u64, out: &mut Vec<u8>) {
    loop {
        let byte = (v & 0x7F) as u8;
        v >>= 7;
        if v == 0 {
            out.push(byte);
            return;
        }
        out.push(byte | 0x80);
    }
}

fn field_bytes(num: u32, bytes: &[u8], out: &mut Vec<u8>) {
    varint(u64::from(num << 3 | 2), out);
    varint(bytes.len() as u64, out);
    out.extend_from_slice(bytes);
}

fn event(wall_time: f64, step: i64, body: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut e = Vec::new();
    e.push(1 << 3 | 1); // wall_time, 64-bit
    e.extend_from_slice(&wall_time.to_le_bytes());
    varint(2 << 3, &mut e); // step, varint
    varint(step as u64, &mut e);
    body(&mut e);
    e
}

/// One TFRecord: length, its CRC, the payload, its CRC.
fn framed(data: &[u8]) -> Vec<u8> {
    let len = (data.len() as u64).to_le_bytes();
    let mut buf = Vec::with_capacity(data.len() + 16);
    buf.extend_from_slice(&len);
    buf.extend_from_slice(&masked_crc(&len).to_le_bytes());
    buf.extend_from_slice(data);
    buf.extend_from_slice(&masked_crc(data).to_le_bytes());
    buf
}

/// Appends scalar events to `events.out.tfevents.<time>.ahc` in a folder.
pub struct EventWriter {
    file: File,
    pub path: PathBuf,
}

impl EventWriter {
    pub fn create(dir: &Path) -> Result<Self, RunError> {
        std::fs::create_dir_all(dir).map_err(|e| RunError::io(dir, e))?;
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let path = dir.join(format!("events.out.tfevents.{now}.ahc"));
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| RunError::io(&path, e))?;
        let mut w = Self { file, path };
        let e = event(wall(), 0, |e| field_bytes(3, b"brain.Event:2", e));
        w.record(&e)?;
        Ok(w)
    }

    fn record(&mut self, data: &[u8]) -> Result<(), RunError> {
        // One write per record: a kill leaves at most a truncated last record, which readers skip.
        self.file
            .write_all(&framed(data))
            .map_err(|e| RunError::io(&self.path, e))
    }

    /// Writes scalars `(tag, value)` at `step`.
    pub fn scalars(&mut self, step: i64, values: &[(String, f64)]) -> Result<(), RunError> {
        let e = event(wall(), step, |e| {
            let mut summary = Vec::new();
            for (tag, v) in values {
                let mut value = Vec::new();
                field_bytes(1, tag.as_bytes(), &mut value);
                value.push(2 << 3 | 5); // simple_value, 32-bit
                value.extend_from_slice(&(*v as f32).to_le_bytes());
                field_bytes(1, &value, &mut summary);
            }
            field_bytes(5, &summary, e);
        });
        self.record(&e)?;
        self.file.flush().map_err(|e| RunError::io(&self.path, e))
    }
}

fn wall() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Reads back the records of an event file (for tests and `ahc report`): each record's payload,
/// with both CRCs checked; stops at a truncated tail.
pub fn read_records(path: &Path) -> Result<Vec<Vec<u8>>, RunError> {
    let bytes = std::fs::read(path).map_err(|e| RunError::io(path, e))?;
    let mut out = Vec::new();
    let mut at = 0;
    while at + 12 <= bytes.len() {
        let len_bytes = &bytes[at..at + 8];
        let len = u64::from_le_bytes(len_bytes.try_into().expect("8 bytes")) as usize;
        let crc = u32::from_le_bytes(bytes[at + 8..at + 12].try_into().expect("4 bytes"));
        if crc != masked_crc(len_bytes) {
            return Err(RunError::Invalid {
                path: path.into(),
                reason: format!("bad length CRC at byte {at}"),
            });
        }
        if at + 12 + len + 4 > bytes.len() {
            break;
        }
        let data = &bytes[at + 12..at + 12 + len];
        let dcrc = u32::from_le_bytes(
            bytes[at + 12 + len..at + 16 + len]
                .try_into()
                .expect("4 bytes"),
        );
        if dcrc != masked_crc(data) {
            return Err(RunError::Invalid {
                path: path.into(),
                reason: format!("bad data CRC at byte {at}"),
            });
        }
        out.push(data.to_vec());
        at += 16 + len;
    }
    Ok(out)
}

/// The `step` (field 2) of an `Event` record and whether it has a `summary` (field 5);
/// None for a record that does not parse.
pub fn event_step(data: &[u8]) -> Option<(i64, bool)> {
    let mut at = 0;
    let varint = |at: &mut usize| -> Option<u64> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let b = *data.get(*at)?;
            *at += 1;
            v |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Some(v);
            }
        }
        None
    };
    let (mut step, mut summary) = (0, false);
    while at < data.len() {
        let tag = varint(&mut at)?;
        match (tag >> 3, tag & 7) {
            (2, 0) => step = varint(&mut at)? as i64,
            (_, 0) => {
                varint(&mut at)?;
            }
            (_, 1) => at += 8,
            (field, 2) => {
                summary |= field == 5;
                at += usize::try_from(varint(&mut at)?).ok()?;
            }
            (_, 5) => at += 4,
            _ => return None,
        }
    }
    (at == data.len()).then_some((step, summary))
}

/// Rewinds the event files of `dir` (a run's `tb`) to the iterations before `start`, as a
/// resume rewinds metrics.csv: each file's scalar events of step `start` or later (logged
/// after the newest checkpoint) and a torn last record are dropped, the file rewritten
/// atomically where that changes it. Events without a summary (the file version) stay.
pub fn rewind(dir: &Path, start: u64) -> Result<(), RunError> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(RunError::io(dir, e)),
    };
    for entry in entries {
        let path = entry.map_err(|e| RunError::io(dir, e))?.path();
        let is_events = path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with("events.out.tfevents."));
        if !is_events {
            continue;
        }
        let size = std::fs::metadata(&path)
            .map_err(|e| RunError::io(&path, e))?
            .len();
        let mut out = Vec::new();
        for data in read_records(&path)? {
            let keep = match event_step(&data) {
                Some((step, true)) => step < start as i64,
                _ => true, // the file-version event, or a record this reader does not know
            };
            if keep {
                out.extend_from_slice(&framed(&data));
            }
        }
        if out.len() as u64 != size {
            ahc_atomic::replace(&path, &out)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32c_check_value() {
        // The standard check value of CRC-32C over "123456789".
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
    }

    #[test]
    fn writes_readable_records_with_the_tag() {
        let dir = std::env::temp_dir().join(format!("ahc-tb-{}", std::process::id()));
        let mut w = EventWriter::create(&dir).unwrap();
        w.scalars(3, &[("walk/return".into(), 1.5)]).unwrap();
        let recs = read_records(&w.path).unwrap();
        assert_eq!(recs.len(), 2, "file version + one scalar event");
        assert!(recs[0].windows(13).any(|x| x == b"brain.Event:2"));
        assert!(recs[1].windows(11).any(|x| x == b"walk/return"));
        assert!(recs[1].windows(4).any(|x| x == 1.5f32.to_le_bytes()));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn rewind_drops_the_events_past_the_checkpoint_and_a_torn_tail() {
        let dir = std::env::temp_dir().join(format!("ahc-tb-rewind-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut w = EventWriter::create(&dir).unwrap();
        for step in 0..5 {
            w.scalars(step, &[("a".into(), step as f64)]).unwrap();
        }
        drop(w);
        let file = std::fs::read_dir(&dir)
            .unwrap()
            .next()
            .unwrap()
            .unwrap()
            .path();
        // Killed in the middle of a record.
        let mut bytes = std::fs::read(&file).unwrap();
        bytes.extend_from_slice(&[7, 0, 0]);
        std::fs::write(&file, &bytes).unwrap();
        let steps = |p: &Path| -> Vec<(i64, bool)> {
            read_records(p)
                .unwrap()
                .iter()
                .map(|r| event_step(r).unwrap())
                .collect()
        };
        rewind(&dir, 3).unwrap();
        let file_version = (0, false);
        assert_eq!(
            steps(&file),
            vec![file_version, (0, true), (1, true), (2, true)]
        );
        let kept = std::fs::read(&file).unwrap();
        rewind(&dir, 3).unwrap();
        assert_eq!(
            std::fs::read(&file).unwrap(),
            kept,
            "a second rewind changes nothing"
        );
        rewind(&dir, 0).unwrap();
        assert_eq!(steps(&file), vec![file_version], "the file version stays");
        rewind(&dir.join("missing"), 0).unwrap();
        std::fs::remove_dir_all(&dir).ok();
    }
}
