//! CDR as ROS 2 serialises messages: XCDR1, little-endian, behind the 4-byte encapsulation
//! header `00 01 00 00`; every primitive is aligned to its own size (at most 8) relative to
//! the first byte after the header; a string is a `u32` length counting its NUL terminator,
//! the bytes and the NUL; a sequence is a `u32` count and its elements; a fixed array is its
//! elements alone.

/// The encapsulation header of little-endian plain CDR (`CDR_LE`).
pub const HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Longest string or sequence a message may declare (elements): a larger count is a corrupt
/// message rather than something to allocate for.
pub const MAX_LEN: usize = 1 << 26;

/// A malformed CDR message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CdrError {
    /// The message ends before a field.
    #[error("the message ends at byte {at} while {need} more bytes were needed for {field}")]
    Truncated {
        /// Offset in the payload (after the header).
        at: usize,
        /// Bytes needed.
        need: usize,
        /// The field being read.
        field: &'static str,
    },
    /// The encapsulation header is not little-endian plain CDR.
    #[error(
        "encapsulation header {0:02x?} is not little-endian CDR (00 01 00 00): big-endian or XCDR2 payloads are not supported"
    )]
    Encapsulation([u8; 4]),
    /// A string is not NUL-terminated UTF-8.
    #[error("field {0}: the string is not NUL-terminated UTF-8")]
    BadString(&'static str),
    /// A string or sequence declares more elements than [`MAX_LEN`].
    #[error("field {field}: length {len} is more than the limit of {MAX_LEN}")]
    TooLong {
        /// The field.
        field: &'static str,
        /// The declared length.
        len: usize,
    },
}

/// Writes one CDR message.
#[derive(Debug, Clone)]
pub struct CdrWriter {
    buf: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> Self {
        Self::new()
    }
}

impl CdrWriter {
    /// An empty message (the header written).
    pub fn new() -> Self {
        Self {
            buf: HEADER.to_vec(),
        }
    }

    fn align(&mut self, n: usize) {
        let pos = self.buf.len() - HEADER.len();
        let pad = (n - pos % n) % n;
        self.buf.extend(std::iter::repeat_n(0u8, pad));
    }

    /// A `uint8` (or `bool`, `byte`).
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// A `bool`.
    pub fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `uint32`.
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float32`.
    pub fn f32(&mut self, v: f32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `string`.
    pub fn string(&mut self, s: &str) {
        self.len(s.len() + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    /// The element count of a sequence.
    pub fn len(&mut self, n: usize) {
        self.u32(u32::try_from(n).unwrap_or(u32::MAX));
    }

    /// A `uint8[]` sequence.
    pub fn bytes(&mut self, b: &[u8]) {
        self.len(b.len());
        self.buf.extend_from_slice(b);
    }

    /// The message's bytes, header included.
    pub fn finish(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads one CDR message.
#[derive(Debug, Clone)]
pub struct CdrReader<'a> {
    payload: &'a [u8],
    pos: usize,
}

impl<'a> CdrReader<'a> {
    /// A reader over a message (header included); fails unless the header is `CDR_LE`.
    pub fn new(message: &'a [u8]) -> Result<Self, CdrError> {
        let (header, payload) = message
            .split_first_chunk::<4>()
            .ok_or(CdrError::Truncated {
                at: 0,
                need: 4usize.saturating_sub(message.len()),
                field: "the encapsulation header",
            })?;
        if *header != HEADER {
            return Err(CdrError::Encapsulation(*header));
        }
        Ok(Self { payload, pos: 0 })
    }

    fn take(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], CdrError> {
        let end = self.pos.saturating_add(n);
        let out = self.payload.get(self.pos..end).ok_or(CdrError::Truncated {
            at: self.pos,
            need: end - self.payload.len().min(end),
            field,
        })?;
        self.pos = end;
        Ok(out)
    }

    fn array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], CdrError> {
        let pad = (N - self.pos % N) % N;
        self.take(pad, field)?;
        let bytes = self.take(N, field)?;
        let mut out = [0u8; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }

    /// A `uint8`.
    pub fn u8(&mut self, field: &'static str) -> Result<u8, CdrError> {
        Ok(self.array::<1>(field)?[0])
    }

    /// A `bool`.
    pub fn bool(&mut self, field: &'static str) -> Result<bool, CdrError> {
        Ok(self.u8(field)? != 0)
    }

    /// An `int32`.
    pub fn i32(&mut self, field: &'static str) -> Result<i32, CdrError> {
        self.array(field).map(i32::from_le_bytes)
    }

    /// A `uint32`.
    pub fn u32(&mut self, field: &'static str) -> Result<u32, CdrError> {
        self.array(field).map(u32::from_le_bytes)
    }

    /// A `float32`.
    pub fn f32(&mut self, field: &'static str) -> Result<f32, CdrError> {
        self.array(field).map(f32::from_le_bytes)
    }

    /// A `float64`.
    pub fn f64(&mut self, field: &'static str) -> Result<f64, CdrError> {
        self.array(field).map(f64::from_le_bytes)
    }

    /// The element count of a sequence (at most [`MAX_LEN`]).
    pub fn len(&mut self, field: &'static str) -> Result<usize, CdrError> {
        let len = self.u32(field)? as usize;
        if len > MAX_LEN {
            return Err(CdrError::TooLong { field, len });
        }
        Ok(len)
    }

    /// A `string`.
    pub fn string(&mut self, field: &'static str) -> Result<String, CdrError> {
        let len = self.len(field)?;
        let bytes = self.take(len, field)?;
        match bytes.split_last() {
            Some((0, text)) => std::str::from_utf8(text)
                .map(str::to_owned)
                .map_err(|_| CdrError::BadString(field)),
            _ => Err(CdrError::BadString(field)),
        }
    }

    /// A `uint8[]` sequence.
    pub fn bytes(&mut self, field: &'static str) -> Result<&'a [u8], CdrError> {
        let len = self.len(field)?;
        self.take(len, field)
    }
}
