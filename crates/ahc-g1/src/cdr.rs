//! XCDR1 (plain CDR, OMG XTypes 1.3 section 7.4.3.5 / RTPS 2.x section 10) for `@final` structs
//! of primitives and fixed arrays, which is all the `unitree_hg` types use.
//!
//! A serialized payload = a 4-byte encapsulation header (representation identifier, 2 bytes
//! big-endian: `CDR_BE` 0x0000 or `CDR_LE` 0x0001; options, 2 bytes, whose low 2 bits count
//! padding bytes appended at the end) and the body. In the body each primitive is aligned to
//! its own size (1, 2, 4) counted from the body's start; structs and arrays add no alignment
//! of their own and no tail padding (unlike C, see [`crate::crc`]).

/// Representation identifier of little-endian XCDR1.
pub const CDR_LE: [u8; 2] = [0x00, 0x01];
/// Representation identifier of big-endian XCDR1.
pub const CDR_BE: [u8; 2] = [0x00, 0x00];

/// Receives a message's fields in IDL order: implemented by the CDR writer and by the C-layout
/// writer that the CRC runs over.
pub trait Sink {
    /// A (nested) struct starts; `align` is its C alignment (the widest member).
    fn begin_struct(&mut self, align: usize);
    /// A struct ends; `align` as at its start.
    fn end_struct(&mut self, align: usize);
    fn u8(&mut self, v: u8);
    fn i16(&mut self, v: i16);
    fn u32(&mut self, v: u32);
    fn f32(&mut self, v: f32);
}

/// Pads `buf` with zeros until its length is a multiple of `align`, counted from `origin`.
pub(crate) fn pad_to(buf: &mut Vec<u8>, origin: usize, align: usize) {
    while !(buf.len() - origin).is_multiple_of(align) {
        buf.push(0);
    }
}

/// Writes a little-endian XCDR1 body (after the header).
#[derive(Debug)]
pub struct CdrWriter {
    buf: Vec<u8>,
    origin: usize,
}

impl CdrWriter {
    /// A writer whose buffer starts with the `CDR_LE` encapsulation header.
    pub fn with_header(capacity: usize) -> Self {
        let mut buf = Vec::with_capacity(capacity + 4);
        buf.extend_from_slice(&CDR_LE);
        buf.extend_from_slice(&[0, 0]);
        CdrWriter { buf, origin: 4 }
    }

    /// A writer of the body alone (DDS stacks that add the header themselves).
    pub fn body_only(capacity: usize) -> Self {
        CdrWriter {
            buf: Vec::with_capacity(capacity),
            origin: 0,
        }
    }

    pub fn finish(self) -> Vec<u8> {
        self.buf
    }

    fn prim(&mut self, bytes: &[u8]) {
        pad_to(&mut self.buf, self.origin, bytes.len());
        self.buf.extend_from_slice(bytes);
    }
}

impl Sink for CdrWriter {
    fn begin_struct(&mut self, _align: usize) {}
    fn end_struct(&mut self, _align: usize) {}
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

/// Why a payload could not be read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CdrError {
    #[error("payload of {len} bytes is shorter than the 4-byte encapsulation header")]
    NoHeader { len: usize },
    #[error(
        "encapsulation {id:02x?} is not XCDR1 (expected CDR_LE 00 01 or CDR_BE 00 00; XCDR2 and \
         parameter lists are not used by unitree_hg)"
    )]
    Representation { id: [u8; 2] },
    #[error("{type_name}: body of {got} bytes, expected {expected} (wrong type or truncated)")]
    WrongSize {
        type_name: &'static str,
        expected: usize,
        got: usize,
    },
}

/// Reads an XCDR1 body of known size; bounds are checked once up front by the caller
/// ([`split_header`] + the size check), so reads past the end yield zeros only on a logic error.
#[derive(Debug)]
pub struct CdrReader<'a> {
    body: &'a [u8],
    pos: usize,
    little: bool,
}

impl<'a> CdrReader<'a> {
    pub fn new(body: &'a [u8], little: bool) -> Self {
        CdrReader {
            body,
            pos: 0,
            little,
        }
    }

    fn take<const N: usize>(&mut self) -> [u8; N] {
        while !self.pos.is_multiple_of(N) {
            self.pos += 1;
        }
        let mut out = [0u8; N];
        if let Some(src) = self.body.get(self.pos..self.pos + N) {
            out.copy_from_slice(src);
        }
        self.pos += N;
        if !self.little {
            out.reverse();
        }
        out
    }

    pub fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    pub fn i16(&mut self) -> i16 {
        i16::from_le_bytes(self.take())
    }
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    pub fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }

    /// Bytes consumed so far.
    pub fn position(&self) -> usize {
        self.pos
    }
}

/// Splits a serialized payload into (little-endian?, body without trailing padding).
pub fn split_header(payload: &[u8]) -> Result<(bool, &[u8]), CdrError> {
    if payload.len() < 4 {
        return Err(CdrError::NoHeader { len: payload.len() });
    }
    let id = [payload[0], payload[1]];
    let little = match id {
        CDR_LE => true,
        CDR_BE => false,
        _ => return Err(CdrError::Representation { id }),
    };
    let padding = (payload[3] & 0x03) as usize;
    let body = &payload[4..];
    let body = &body[..body.len().saturating_sub(padding)];
    Ok((little, body))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_align_from_the_body_start() {
        let mut w = CdrWriter::with_header(16);
        w.u8(7);
        w.i16(-2);
        w.u8(9);
        w.f32(1.0);
        let bytes = w.finish();
        assert_eq!(
            bytes,
            vec![0, 1, 0, 0, 7, 0, 0xfe, 0xff, 9, 0, 0, 0, 0, 0, 0x80, 0x3f]
        );
        let (little, body) = split_header(&bytes).unwrap();
        assert!(little);
        let mut r = CdrReader::new(body, true);
        assert_eq!((r.u8(), r.i16(), r.u8(), r.f32()), (7, -2, 9, 1.0));
        assert_eq!(r.position(), body.len());
    }

    #[test]
    fn big_endian_and_padding_are_understood() {
        let payload = [0, 0, 0, 2, 0x12, 0x34, 0x56, 0x78, 0xaa, 0xbb];
        let (little, body) = split_header(&payload).unwrap();
        assert!(!little);
        assert_eq!(body.len(), 4);
        assert_eq!(CdrReader::new(body, false).u32(), 0x1234_5678);
    }

    #[test]
    fn bad_headers_are_named() {
        assert_eq!(split_header(&[0, 1]), Err(CdrError::NoHeader { len: 2 }));
        let err = split_header(&[0, 7, 0, 0]).unwrap_err();
        assert_eq!(err, CdrError::Representation { id: [0, 7] });
        assert!(err.to_string().contains("00, 07"), "{err}");
    }
}
