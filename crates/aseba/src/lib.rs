//! Pure codec of the Aseba wire protocol, version 5, as spoken by a Thymio II and by the
//! Aseba playground's simulated Thymio.
//!
//! The crate turns bytes into typed messages and back, and nothing else: it opens no socket,
//! starts no thread and reads no clock ("sans-I/O"). A connection layer feeds it the bytes it
//! receives and sends the bytes it produces, which keeps the codec deterministic and testable
//! without a robot.
//!
//! Layers, one module each:
//! - [`frame`]: `u16 len, u16 source, u16 type, payload` framing, and an incremental
//!   [`FrameDecoder`] for byte streams cut at arbitrary points.
//! - [`message`]: [`Message`], the typed payload of each frame type, with strict decoding and
//!   encoding that round-trip exactly.
//! - [`description`]: [`NodeDescription`], assembled by a [`DescriptionBuilder`] from a
//!   Description message and its parts, with variable addresses and lookups by name.
//! - [`kind`]: the message type numbers.
//! - [`Error`]: the single error type. Decoding never panics: malformed input always gives an
//!   error.
//!
//! ```
//! use hpl_aseba::{FrameDecoder, Message, PROTOCOL_VERSION};
//!
//! // A host asks every node to announce itself (source 0 = host).
//! let bytes = Message::ListNodes { version: PROTOCOL_VERSION }.encode(0).unwrap();
//! assert_eq!(bytes, [0x02, 0x00, 0x00, 0x00, 0x11, 0xa0, 0x05, 0x00]);
//!
//! // Node 1 answers; its frame's source is its node id.
//! let reply = Message::NodePresent { version: 5 }.encode(1).unwrap();
//! let mut decoder = FrameDecoder::new();
//! decoder.push(&reply);
//! let frame = decoder.next_frame().unwrap().unwrap();
//! assert_eq!(frame.source(), 1);
//! assert_eq!(Message::from_frame(&frame).unwrap(), Message::NodePresent { version: 5 });
//! ```
//!
//! The protocol facts come from the project's notes on Aseba (`shared/reference/aseba/README.md`,
//! section "Wire protocol", and `BYTECODE.md`), which cite Aseba's `consts.h` and `msg.cpp`.

#![deny(missing_docs)]

pub mod description;
mod error;
pub mod frame;
pub mod kind;
pub mod message;
mod wire;

pub use description::{BuildStatus, DescriptionBuilder, LocalEvent, NodeDescription, Variable};
pub use error::Error;
pub use frame::{Frame, FrameDecoder};
pub use message::{DescriptionHeader, ExecutionFlags, Message, NativeFunction, NativeParameter};

/// The protocol version this crate implements (sent in ListNodes and GetNodeDescription).
pub const PROTOCOL_VERSION: u16 = 5;
