//! A protocol-buffers wire-format writer: just what ONNX's messages need.
//!
//! A field is a key `(field_number << 3) | wire_type` as a varint, then its payload: a varint
//! (wire type 0: integers and enums, two's complement for negatives), 4 little-endian bytes
//! (wire type 5: float), or a varint length and that many bytes (wire type 2: strings, bytes,
//! nested messages). Repeated fields are written one element a field (the unpacked proto2
//! form, which every parser accepts).

/// Wire types used here.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum WireType {
    /// Varint.
    Varint = 0,
    /// Length-delimited.
    Len = 2,
    /// Fixed 32 bits, little-endian.
    Fixed32 = 5,
}

/// Appends `v` as a base-128 varint: 7 bits a byte, least significant first, the top bit set on
/// every byte but the last (300 -> `AC 02`).
pub fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8 & 0x7f) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// A message being written.
#[derive(Debug, Clone, Default)]
pub struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    /// An empty message.
    pub fn new() -> Self {
        Self::default()
    }

    /// The encoded bytes.
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }

    /// The field key.
    pub fn key(&mut self, field: u32, wire: WireType) {
        put_varint(&mut self.buf, (u64::from(field) << 3) | wire as u64);
    }

    /// An `int64` field (negatives as their 64-bit two's complement, 10 bytes).
    pub fn int64(&mut self, field: u32, v: i64) {
        self.key(field, WireType::Varint);
        put_varint(&mut self.buf, v as u64);
    }

    /// An `int32` or enum field (negatives sign-extended to 64 bits, as protobuf requires).
    pub fn int32(&mut self, field: u32, v: i32) {
        self.int64(field, i64::from(v));
    }

    /// A `float` field.
    pub fn float(&mut self, field: u32, v: f32) {
        self.key(field, WireType::Fixed32);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `bytes` field.
    pub fn bytes(&mut self, field: u32, v: &[u8]) {
        self.key(field, WireType::Len);
        put_varint(&mut self.buf, v.len() as u64);
        self.buf.extend_from_slice(v);
    }

    /// A `string` field (UTF-8).
    pub fn string(&mut self, field: u32, v: &str) {
        self.bytes(field, v.as_bytes());
    }

    /// A nested message field, written by `body`.
    pub fn message(&mut self, field: u32, body: impl FnOnce(&mut Writer)) {
        let mut inner = Writer::new();
        body(&mut inner);
        self.bytes(field, &inner.buf);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn varint(v: u64) -> Vec<u8> {
        let mut out = Vec::new();
        put_varint(&mut out, v);
        out
    }

    #[test]
    fn varints_match_the_protobuf_documentation() {
        assert_eq!(varint(0), [0x00]);
        assert_eq!(varint(1), [0x01]);
        assert_eq!(varint(127), [0x7f]);
        assert_eq!(varint(128), [0x80, 0x01]);
        assert_eq!(varint(300), [0xac, 0x02]);
        assert_eq!(varint(16_384), [0x80, 0x80, 0x01]);
        let mut max = vec![0xff; 9];
        max.push(0x01);
        assert_eq!(varint(u64::MAX), max);
    }

    #[test]
    fn fields_have_key_and_payload() {
        let mut w = Writer::new();
        w.int64(1, 150); // the documentation's example: 08 96 01
        w.string(2, "testing"); // 12 07 74 65 73 74 69 6e 67
        w.float(3, 1.0); // 1d 00 00 80 3f
        w.int32(4, -1); // 20 then ten bytes
        let b = w.into_bytes();
        let mut expected = vec![0x08, 0x96, 0x01, 0x12, 0x07];
        expected.extend_from_slice(b"testing");
        expected.extend_from_slice(&[0x1d, 0x00, 0x00, 0x80, 0x3f, 0x20]);
        expected.extend_from_slice(&[0xff; 9]);
        expected.push(0x01);
        assert_eq!(b, expected);
    }

    #[test]
    fn nested_message_is_length_prefixed() {
        let mut w = Writer::new();
        w.message(3, |m| m.int64(1, 150));
        assert_eq!(w.into_bytes(), [0x1a, 0x03, 0x08, 0x96, 0x01]);
    }

    #[test]
    fn long_payload_gets_multibyte_length() {
        let mut w = Writer::new();
        w.bytes(9, &[7u8; 200]);
        let b = w.into_bytes();
        assert_eq!(&b[..3], [0x4a, 0xc8, 0x01]);
        assert_eq!(b.len(), 3 + 200);
    }
}
