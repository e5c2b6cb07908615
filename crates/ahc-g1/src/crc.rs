//! Unitree's CRC32 of LowCmd / LowState.
//!
//! unitree_sdk2 computes `crc32_core((uint32_t*)&msg, (sizeof(msg) >> 2) - 1)`: the message's
//! in-memory C++ layout (naturally aligned members, structs padded to 4 bytes) read as
//! little-endian 32-bit words, all but the last word, which is the `crc` field itself. The
//! core shifts each word in MSB first through polynomial 0x04C11DB7 from 0xFFFFFFFF, with no
//! reflection and no final XOR: CRC-32/MPEG-2 over the words written big-endian.
//! Layout sizes: LowCmd_ 1004 bytes (250 words summed), LowState_ 2092 bytes (522 words).

use crate::cdr::{Sink, pad_to};
use crate::codec::Encode;
use crate::msg::{LowCmd, LowState};

/// Size of `unitree_hg::msg::dds_::LowCmd_` in memory.
pub const LOW_CMD_C_SIZE: usize = 1004;
/// Size of `unitree_hg::msg::dds_::LowState_` in memory.
pub const LOW_STATE_C_SIZE: usize = 2092;

const POLY: u32 = 0x04c1_1db7;

/// Unitree's `crc32_core` over `words`.
pub fn crc32_core(words: &[u32]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &word in words {
        for bit in (0..32).rev() {
            let top = (crc >> 31) ^ ((word >> bit) & 1);
            crc <<= 1;
            if top != 0 {
                crc ^= POLY;
            }
        }
    }
    crc
}

/// Lays a message out as the C++ struct is in memory (little-endian).
#[derive(Debug, Default)]
pub struct CLayoutWriter {
    buf: Vec<u8>,
}

impl CLayoutWriter {
    pub fn finish(self) -> Vec<u8> {
        self.buf
    }
    fn prim(&mut self, bytes: &[u8]) {
        pad_to(&mut self.buf, 0, bytes.len());
        self.buf.extend_from_slice(bytes);
    }
}

impl Sink for CLayoutWriter {
    fn begin_struct(&mut self, align: usize) {
        pad_to(&mut self.buf, 0, align);
    }
    fn end_struct(&mut self, align: usize) {
        pad_to(&mut self.buf, 0, align);
    }
    fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    fn i16(&mut self, v: i16) {
        self.prim(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.prim(&v.to_le_bytes());
    }
    fn f32(&mut self, v: f32) {
        self.prim(&v.to_le_bytes());
    }
}

/// The message's bytes as the C++ struct holds them.
pub fn c_layout<M: Encode>(msg: &M) -> Vec<u8> {
    let mut w = CLayoutWriter::default();
    msg.encode(&mut w);
    w.finish()
}

/// CRC over a C layout without its last word (the crc field).
fn crc_of_layout(bytes: &[u8]) -> u32 {
    let words: Vec<u32> = bytes[..bytes.len() - 4]
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    crc32_core(&words)
}

/// The CRC a LowCmd must carry (its own `crc` field is ignored).
pub fn low_cmd_crc(cmd: &LowCmd) -> u32 {
    crc_of_layout(&c_layout(cmd))
}

/// The CRC a LowState must carry (its own `crc` field is ignored).
pub fn low_state_crc(state: &LowState) -> u32 {
    crc_of_layout(&c_layout(state))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::MotorCmd;

    #[test]
    fn layout_sizes_match_unitree_structs() {
        assert_eq!(c_layout(&LowCmd::default()).len(), LOW_CMD_C_SIZE);
        assert_eq!(c_layout(&LowState::default()).len(), LOW_STATE_C_SIZE);
    }

    #[test]
    fn c_layout_pads_after_the_two_octets() {
        let mut cmd = LowCmd {
            mode_pr: 1,
            mode_machine: 5,
            ..LowCmd::default()
        };
        cmd.motor_cmd[0] = MotorCmd {
            mode: 1,
            q: 1.0,
            ..MotorCmd::default()
        };
        let bytes = c_layout(&cmd);
        assert_eq!(&bytes[..12], &[1, 5, 0, 0, 1, 0, 0, 0, 0, 0, 0x80, 0x3f]);
    }

    /// An independent CRC-32/MPEG-2 (the `crc` crate's table-driven one) over the words written
    /// big-endian must equal the bitwise word core.
    #[test]
    fn core_is_crc32_mpeg2_over_big_endian_words() {
        let mpeg2 = crc::Crc::<u32>::new(&crc::CRC_32_MPEG_2);
        let words: Vec<u32> = (0..250u32)
            .map(|i| i.wrapping_mul(0x9e37_79b9) ^ 0x5a5a)
            .collect();
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_be_bytes()).collect();
        assert_eq!(crc32_core(&words), mpeg2.checksum(&bytes));
        // The published check value of CRC-32/MPEG-2 ("123456789" -> 0x0376E6E7) pins the
        // reference itself.
        assert_eq!(mpeg2.checksum(b"123456789"), 0x0376_e6e7);
        assert_eq!(crc32_core(&[]), 0xffff_ffff);
    }

    #[test]
    fn crc_ignores_its_own_field_and_sees_every_other() {
        let mut cmd = LowCmd::default();
        let base = low_cmd_crc(&cmd);
        cmd.crc = 0xdead_beef;
        assert_eq!(low_cmd_crc(&cmd), base);
        cmd.reserve[3] = 1;
        assert_ne!(low_cmd_crc(&cmd), base);
        let mut state = LowState::default();
        let base = low_state_crc(&state);
        state.wireless_remote[39] = 1;
        assert_ne!(low_state_crc(&state), base);
    }
}
