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
        let len = (data.len() as u64).to_le_bytes();
        let mut buf = Vec::with_capacity(data.len() + 16);
        buf.extend_from_slice(&len);
        buf.extend_from_slice(&masked_crc(&len).to_le_bytes());
        buf.extend_from_slice(data);
        buf.extend_from_slice(&masked_crc(data).to_le_bytes());
        // One write per record: a kill leaves at most a truncated last record, which readers skip.
        self.file
            .write_all(&buf)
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
}
