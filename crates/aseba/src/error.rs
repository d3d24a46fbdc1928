//! The crate's single error type.
//!
//! Every fallible operation of the codec (framing, message encoding and decoding, description
//! assembly) returns [`Error`]. One enum keeps the API simple for a caller that only forwards
//! errors, while the variants stay precise enough to tell a corrupt stream (for example
//! [`Error::PayloadTooLong`] from a frame header) from a peer that speaks a slightly different
//! dialect (for example [`Error::TrailingBytes`]).
//!
//! Message types appear as `kind` fields and are printed in hexadecimal, as in the Aseba sources.

use std::str::Utf8Error;

/// Everything that can go wrong while encoding or decoding Aseba data.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A buffer ends in the middle of a frame (only from whole-buffer decoding; the incremental
    /// decoder waits for more bytes instead).
    #[error("truncated frame: {needed} bytes needed, {available} available")]
    TruncatedFrame {
        /// Bytes the frame needs (header and payload).
        needed: usize,
        /// Bytes that were available.
        available: usize,
    },

    /// A payload is longer than [`MAX_PAYLOAD_LEN`](crate::frame::MAX_PAYLOAD_LEN), either
    /// announced by a frame header or produced by encoding a message.
    #[error("payload of {len} bytes is longer than the maximum of {max}")]
    PayloadTooLong {
        /// The offending length in bytes.
        len: usize,
        /// The maximum allowed length in bytes.
        max: usize,
    },

    /// A payload ended before a field of its message type was complete.
    #[error(
        "payload of message type {kind:#06x} ends early: field at offset {offset} needs {needed} bytes"
    )]
    TruncatedPayload {
        /// The message type.
        kind: u16,
        /// Offset in the payload of the field that could not be read.
        offset: usize,
        /// Size in bytes of that field.
        needed: usize,
    },

    /// A payload has bytes left over after the last field of its message type.
    #[error("payload of message type {kind:#06x} has {extra} unexpected trailing bytes")]
    TrailingBytes {
        /// The message type.
        kind: u16,
        /// Number of bytes left over.
        extra: usize,
    },

    /// A payload made of 16-bit words (variables, bytecode, event arguments) has a length that
    /// does not fit the message type, typically an odd number of bytes.
    #[error("payload of message type {kind:#06x} has an invalid length of {len} bytes")]
    BadPayloadLength {
        /// The message type.
        kind: u16,
        /// The payload length in bytes.
        len: usize,
    },

    /// A string to encode does not fit the protocol's `u8` length prefix.
    #[error("string of {len} bytes is longer than the maximum of 255")]
    StringTooLong {
        /// The string's length in UTF-8 bytes.
        len: usize,
    },

    /// A string in a payload is not valid UTF-8.
    #[error("string in message type {kind:#06x} is not valid UTF-8")]
    BadUtf8 {
        /// The message type.
        kind: u16,
        /// The UTF-8 error.
        #[source]
        source: Utf8Error,
    },

    /// A user event id must be below `0x8000`: higher message types are system messages.
    #[error("user event id {id:#06x} is not below 0x8000")]
    InvalidUserEventId {
        /// The offending id.
        id: u16,
    },

    /// [`Message::Unknown`](crate::Message::Unknown) was given a type that this crate decodes
    /// into another variant (or a user-event type), so it would not decode back to itself.
    #[error("message type {kind:#06x} has its own variant and cannot be encoded as Unknown")]
    ReservedKind {
        /// The offending message type.
        kind: u16,
    },

    /// Bytecode to upload would end past word address 65535.
    #[error("bytecode of {len} words starting at word {start} does not fit 16-bit addresses")]
    BytecodeTooLong {
        /// First word address.
        start: u16,
        /// Number of words.
        len: usize,
    },

    /// A description part arrived before any `Description` message.
    #[error("description part of type {kind:#06x} arrived before the Description message")]
    DescriptionNotStarted {
        /// The message type of the part.
        kind: u16,
    },

    /// More description parts of one kind arrived than the `Description` message announced.
    #[error("more {what} than the {expected} announced by the Description message")]
    TooManyDescriptionParts {
        /// Which kind of part: `"named variables"`, `"local events"` or `"native functions"`.
        what: &'static str,
        /// The number announced.
        expected: u16,
    },

    /// The running sum of variable sizes (the next variable's address) does not fit in 16 bits.
    #[error("variable {name:?} would end at address {end}, which does not fit in 16 bits")]
    AddressOverflow {
        /// The variable's name.
        name: String,
        /// The address one past its last word.
        end: u32,
    },

    /// [`DescriptionBuilder::finish`](crate::DescriptionBuilder::finish) was called before all
    /// announced parts arrived.
    #[error("description incomplete: {missing}")]
    IncompleteDescription {
        /// What is missing, in words.
        missing: String,
    },
}
