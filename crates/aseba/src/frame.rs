//! Framing: how messages are cut out of a byte stream.
//!
//! Every Aseba message travels as one frame, all fields little endian:
//!
//! ```text
//! u16 len | u16 source | u16 type | payload[len]
//! ```
//!
//! `len` counts the payload only, not the 6-byte header, and is at most [`MAX_PAYLOAD_LEN`]
//! (516 bytes, `ASEBA_MAX_EVENT_ARG_SIZE` in Aseba's `consts.h`). `source` is the sender's node
//! id; hosts send 0.
//!
//! Design choices:
//! - A [`Frame`] is validated on construction, so a frame value always fits on the wire and
//!   [`Frame::encode`] cannot fail.
//! - The frame layer knows nothing about message types: it carries `type` and the payload as
//!   bytes, and [`Message`](crate::Message) interprets them. A stream with a message type this
//!   crate does not know still frames correctly.
//! - [`FrameDecoder`] is incremental and sans-I/O: feed it whatever chunks a socket or serial
//!   port returns, then pull complete frames. It reads the length as soon as its two bytes arrive
//!   and refuses a length over the maximum at once, so a corrupt or hostile stream cannot make it
//!   allocate or wait for a huge payload. Because the protocol has no synchronisation marker,
//!   such an error is sticky: the stream cannot be re-aligned and the caller must reconnect (or
//!   call [`FrameDecoder::reset`]).

use crate::Error;

/// Size of the frame header (`len`, `source`, `type`) in bytes.
pub const HEADER_LEN: usize = 6;

/// Largest payload a frame may carry, in bytes (`ASEBA_MAX_EVENT_ARG_SIZE`).
pub const MAX_PAYLOAD_LEN: usize = 516;

/// One frame: a sender, a message type and a payload of at most [`MAX_PAYLOAD_LEN`] bytes.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Frame {
    source: u16,
    kind: u16,
    payload: Vec<u8>,
}

impl Frame {
    /// A frame from `source` with message type `kind`.
    ///
    /// # Errors
    /// [`Error::PayloadTooLong`] if the payload is longer than [`MAX_PAYLOAD_LEN`].
    pub fn new(source: u16, kind: u16, payload: Vec<u8>) -> Result<Self, Error> {
        check_payload_len(payload.len())?;
        Ok(Self {
            source,
            kind,
            payload,
        })
    }

    /// The sender's node id (0 for a host; a node's id in its replies).
    pub fn source(&self) -> u16 {
        self.source
    }

    /// The message type.
    pub fn kind(&self) -> u16 {
        self.kind
    }

    /// The payload bytes.
    pub fn payload(&self) -> &[u8] {
        &self.payload
    }

    /// Takes the payload out of the frame.
    pub fn into_payload(self) -> Vec<u8> {
        self.payload
    }

    /// Length of the encoded frame in bytes (header and payload).
    pub fn encoded_len(&self) -> usize {
        HEADER_LEN + self.payload.len()
    }

    /// Appends the encoded frame to `out`.
    pub fn encode_into(&self, out: &mut Vec<u8>) {
        // The constructor guarantees that the length fits in a u16.
        let len = self.payload.len() as u16;
        out.reserve(self.encoded_len());
        out.extend_from_slice(&len.to_le_bytes());
        out.extend_from_slice(&self.source.to_le_bytes());
        out.extend_from_slice(&self.kind.to_le_bytes());
        out.extend_from_slice(&self.payload);
    }

    /// The encoded frame.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.encoded_len());
        self.encode_into(&mut out);
        out
    }

    /// Parses one frame at the start of `buf`.
    ///
    /// Returns `Ok(None)` when `buf` does not yet hold a whole frame, or the frame and the
    /// number of bytes it used.
    ///
    /// # Errors
    /// [`Error::PayloadTooLong`] as soon as the first two bytes announce too long a payload.
    pub fn parse(buf: &[u8]) -> Result<Option<(Frame, usize)>, Error> {
        let Some(len) = read_u16(buf, 0) else {
            return Ok(None);
        };
        let len = usize::from(len);
        check_payload_len(len)?;
        let (Some(source), Some(kind)) = (read_u16(buf, 2), read_u16(buf, 4)) else {
            return Ok(None);
        };
        let total = HEADER_LEN + len;
        let Some(payload) = buf.get(HEADER_LEN..total) else {
            return Ok(None);
        };
        let frame = Frame {
            source,
            kind,
            payload: payload.to_vec(),
        };
        Ok(Some((frame, total)))
    }
}

/// Decodes a buffer that holds a whole number of frames.
///
/// # Errors
/// [`Error::PayloadTooLong`] for a header announcing too long a payload, and
/// [`Error::TruncatedFrame`] if the buffer ends inside a frame.
pub fn decode_all(mut buf: &[u8]) -> Result<Vec<Frame>, Error> {
    let mut frames = Vec::new();
    while !buf.is_empty() {
        match Frame::parse(buf)? {
            Some((frame, used)) => {
                frames.push(frame);
                buf = buf.get(used..).unwrap_or(&[]);
            }
            None => {
                let needed =
                    read_u16(buf, 0).map_or(HEADER_LEN, |len| HEADER_LEN + usize::from(len));
                return Err(Error::TruncatedFrame {
                    needed,
                    available: buf.len(),
                });
            }
        }
    }
    Ok(frames)
}

/// Incremental frame decoder: push byte chunks of any size, pull complete frames.
///
/// ```
/// use hpl_aseba::frame::FrameDecoder;
///
/// let mut decoder = FrameDecoder::new();
/// decoder.push(&[0x02, 0x00, 0x00]);
/// assert_eq!(decoder.next_frame().unwrap(), None);
/// decoder.push(&[0x00, 0x11, 0xa0, 0x05, 0x00]);
/// let frame = decoder.next_frame().unwrap().unwrap();
/// assert_eq!((frame.kind(), frame.payload()), (0xA011, &[5u8, 0][..]));
/// ```
///
/// The decoder buffers the bytes pushed but not yet returned as frames; call
/// [`next_frame`](Self::next_frame) until it returns `Ok(None)` after each push to keep that
/// buffer below one frame.
#[derive(Debug, Clone, Default)]
pub struct FrameDecoder {
    buf: Vec<u8>,
    start: usize,
    failed: Option<Error>,
}

impl FrameDecoder {
    /// An empty decoder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends received bytes. After an error they are dropped (see
    /// [`next_frame`](Self::next_frame)).
    pub fn push(&mut self, bytes: &[u8]) {
        if self.failed.is_some() {
            return;
        }
        if self.start > 0 {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// The next complete frame, or `Ok(None)` if more bytes are needed.
    ///
    /// # Errors
    /// [`Error::PayloadTooLong`] if a header announces too long a payload. The error is sticky:
    /// every later call returns it again, until [`reset`](Self::reset).
    pub fn next_frame(&mut self) -> Result<Option<Frame>, Error> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let pending = self.buf.get(self.start..).unwrap_or(&[]);
        match Frame::parse(pending) {
            Ok(Some((frame, used))) => {
                self.start += used;
                if self.start == self.buf.len() {
                    self.buf.clear();
                    self.start = 0;
                }
                Ok(Some(frame))
            }
            Ok(None) => Ok(None),
            Err(e) => {
                self.buf = Vec::new();
                self.start = 0;
                self.failed = Some(e.clone());
                Err(e)
            }
        }
    }

    /// Number of bytes received but not yet returned as frames.
    pub fn buffered(&self) -> usize {
        self.buf.len() - self.start
    }

    /// Whether the decoder stopped on an error.
    pub fn has_failed(&self) -> bool {
        self.failed.is_some()
    }

    /// Drops buffered bytes and any error, as for a fresh connection.
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

fn check_payload_len(len: usize) -> Result<(), Error> {
    if len > MAX_PAYLOAD_LEN {
        Err(Error::PayloadTooLong {
            len,
            max: MAX_PAYLOAD_LEN,
        })
    } else {
        Ok(())
    }
}

fn read_u16(buf: &[u8], at: usize) -> Option<u16> {
    let b = buf.get(at..at + 2)?;
    Some(u16::from_le_bytes([b[0], b[1]]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ListNodes, version 5, from a host: written by hand from the README's layout.
    const LIST_NODES_V5: [u8; 8] = [0x02, 0x00, 0x00, 0x00, 0x11, 0xa0, 0x05, 0x00];

    #[test]
    fn encodes_header_little_endian() {
        let frame = Frame::new(0, 0xA011, vec![5, 0]).unwrap();
        assert_eq!(frame.encode(), LIST_NODES_V5);
        let frame = Frame::new(0x1234, 0x9000, vec![]).unwrap();
        assert_eq!(frame.encode(), [0, 0, 0x34, 0x12, 0x00, 0x90]);
    }

    #[test]
    fn rejects_long_payload_on_construction() {
        assert!(Frame::new(0, 1, vec![0; MAX_PAYLOAD_LEN]).is_ok());
        assert_eq!(
            Frame::new(0, 1, vec![0; MAX_PAYLOAD_LEN + 1]),
            Err(Error::PayloadTooLong { len: 517, max: 516 })
        );
    }

    #[test]
    fn parse_waits_for_whole_frame() {
        for n in 0..LIST_NODES_V5.len() {
            assert_eq!(Frame::parse(&LIST_NODES_V5[..n]), Ok(None), "prefix {n}");
        }
        let (frame, used) = Frame::parse(&LIST_NODES_V5).unwrap().unwrap();
        assert_eq!(used, 8);
        assert_eq!(
            (frame.source(), frame.kind(), frame.payload()),
            (0, 0xA011, &[5, 0][..])
        );
    }

    #[test]
    fn long_length_is_refused_from_two_bytes() {
        // 517 = 0x0205; the error comes before the rest of the header arrives.
        assert_eq!(
            Frame::parse(&[0x05, 0x02]),
            Err(Error::PayloadTooLong { len: 517, max: 516 })
        );
        let mut decoder = FrameDecoder::new();
        decoder.push(&[0xff]);
        assert_eq!(decoder.next_frame(), Ok(None));
        decoder.push(&[0xff]);
        assert!(decoder.next_frame().is_err());
        assert!(decoder.has_failed());
        decoder.push(&LIST_NODES_V5);
        assert!(decoder.next_frame().is_err(), "errors are sticky");
        assert_eq!(decoder.buffered(), 0);
        decoder.reset();
        decoder.push(&LIST_NODES_V5);
        assert!(decoder.next_frame().unwrap().is_some());
    }

    #[test]
    fn decoder_byte_by_byte_and_in_one_chunk() {
        let mut stream = Vec::new();
        stream.extend_from_slice(&LIST_NODES_V5);
        Frame::new(3, 0x900C, vec![5, 0])
            .unwrap()
            .encode_into(&mut stream);
        Frame::new(3, 0x9004, vec![])
            .unwrap()
            .encode_into(&mut stream);
        let expected = decode_all(&stream).unwrap();
        assert_eq!(expected.len(), 3);

        let mut decoder = FrameDecoder::new();
        let mut got = Vec::new();
        for b in &stream {
            decoder.push(std::slice::from_ref(b));
            while let Some(f) = decoder.next_frame().unwrap() {
                got.push(f);
            }
        }
        assert_eq!(got, expected);
        assert_eq!(decoder.buffered(), 0);

        let mut decoder = FrameDecoder::new();
        decoder.push(&stream);
        assert_eq!(decoder.buffered(), stream.len());
        let mut got = Vec::new();
        while let Some(f) = decoder.next_frame().unwrap() {
            got.push(f);
        }
        assert_eq!(got, expected);
    }

    #[test]
    fn decode_all_reports_truncation() {
        assert_eq!(
            decode_all(&LIST_NODES_V5[..7]),
            Err(Error::TruncatedFrame {
                needed: 8,
                available: 7
            })
        );
        assert_eq!(
            decode_all(&LIST_NODES_V5[..1]),
            Err(Error::TruncatedFrame {
                needed: 6,
                available: 1
            })
        );
        assert_eq!(decode_all(&[]), Ok(vec![]));
    }
}
