//! Little-endian primitives shared by the frame and message codecs (crate-private).
//!
//! [`Reader`] never indexes a slice directly: every read goes through `slice::get` with checked
//! arithmetic, so a hostile payload can only produce an [`Error`], never a panic. It carries the
//! message type so that its errors say which message was malformed.
//!
//! [`Writer`] checks string lengths as it goes; the payload-length limit is checked once, by the
//! caller, on the finished payload.

use crate::Error;

/// Reads fields from one payload, front to back.
pub(crate) struct Reader<'a> {
    kind: u16,
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader over `buf`, the payload of a message of type `kind`.
    pub(crate) fn new(kind: u16, buf: &'a [u8]) -> Self {
        Self { kind, buf, pos: 0 }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], Error> {
        let bytes = self
            .pos
            .checked_add(n)
            .and_then(|end| self.buf.get(self.pos..end))
            .ok_or(Error::TruncatedPayload {
                kind: self.kind,
                offset: self.pos,
                needed: n,
            })?;
        self.pos += n;
        Ok(bytes)
    }

    /// Reads a `u16`.
    pub(crate) fn u16(&mut self) -> Result<u16, Error> {
        let b = self.take(2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    /// Reads an `i16`.
    pub(crate) fn i16(&mut self) -> Result<i16, Error> {
        let b = self.take(2)?;
        Ok(i16::from_le_bytes([b[0], b[1]]))
    }

    /// Reads a string: a `u8` length, then that many UTF-8 bytes.
    pub(crate) fn string(&mut self) -> Result<String, Error> {
        let len = usize::from(self.take(1)?[0]);
        let bytes = self.take(len)?;
        std::str::from_utf8(bytes)
            .map(str::to_owned)
            .map_err(|source| Error::BadUtf8 {
                kind: self.kind,
                source,
            })
    }

    fn rest(&mut self) -> Result<&'a [u8], Error> {
        let rest = self.buf.get(self.pos..).unwrap_or(&[]);
        if rest.len() % 2 != 0 {
            return Err(Error::BadPayloadLength {
                kind: self.kind,
                len: self.buf.len(),
            });
        }
        self.pos = self.buf.len();
        Ok(rest)
    }

    /// Reads all remaining bytes as `u16` words; an odd remainder is an error.
    pub(crate) fn rest_u16(&mut self) -> Result<Vec<u16>, Error> {
        Ok(self
            .rest()?
            .chunks_exact(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]))
            .collect())
    }

    /// Reads all remaining bytes as `i16` words; an odd remainder is an error.
    pub(crate) fn rest_i16(&mut self) -> Result<Vec<i16>, Error> {
        Ok(self
            .rest()?
            .chunks_exact(2)
            .map(|c| i16::from_le_bytes([c[0], c[1]]))
            .collect())
    }

    /// Checks that the whole payload was read.
    pub(crate) fn finish(self) -> Result<(), Error> {
        let extra = self.buf.len().saturating_sub(self.pos);
        if extra == 0 {
            Ok(())
        } else {
            Err(Error::TrailingBytes {
                kind: self.kind,
                extra,
            })
        }
    }
}

/// Appends fields to a payload.
#[derive(Default)]
pub(crate) struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    /// Appends a `u16`.
    pub(crate) fn u16(&mut self, v: u16) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// Appends an `i16`.
    pub(crate) fn i16(&mut self, v: i16) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// Appends a string with its `u8` length prefix.
    pub(crate) fn string(&mut self, s: &str) -> Result<(), Error> {
        let len = u8::try_from(s.len()).map_err(|_| Error::StringTooLong { len: s.len() })?;
        self.buf.push(len);
        self.buf.extend_from_slice(s.as_bytes());
        Ok(())
    }

    /// Appends raw bytes.
    pub(crate) fn bytes(&mut self, b: &[u8]) {
        self.buf.extend_from_slice(b);
    }

    /// The finished payload.
    pub(crate) fn into_inner(self) -> Vec<u8> {
        self.buf
    }
}
