//! Messages: the typed meaning of a frame's type and payload.
//!
//! [`Message`] has one variant per message this crate models, a [`Message::UserEvent`] for every
//! type below `0x8000`, and [`Message::Unknown`] for the remaining system types (breakpoints,
//! reboot, bootloader, …), so that any frame can be decoded and re-sent unchanged.
//!
//! Payload layouts (all little endian; `str` is a `u8` byte length followed by UTF-8 bytes):
//!
//! | message | payload |
//! |---|---|
//! | ListNodes, NodePresent, GetDescription | `u16 version` |
//! | GetNodeDescription | `u16 dest, u16 version` |
//! | Description | `str name, u16 protocol, u16 bytecodeSize, u16 stackSize, u16 variablesSize, u16 nNamedVars, u16 nLocalEvents, u16 nNatives` |
//! | NamedVariableDescription | `u16 size, str name` |
//! | LocalEventDescription | `str name, str description` |
//! | NativeFunctionDescription | `str name, str description, u16 nParams, {i16 size, str name}*` |
//! | Disconnected | empty |
//! | Variables | `u16 start, i16 values[]` |
//! | GetVariables | `u16 dest, u16 start, u16 length` |
//! | SetVariables | `u16 dest, u16 start, i16 values[]` |
//! | SetBytecode | `u16 dest, u16 start, u16 words[]` |
//! | Reset, Run, Pause, Step, Stop, GetExecutionState | `u16 dest` |
//! | ExecutionStateChanged | `u16 pc, u16 flags` |
//! | ArrayAccessOutOfBounds | `u16 pc, u16 size, u16 index` |
//! | DivisionByZero, EventExecutionKilled | `u16 pc` |
//! | NodeSpecificError | `u16 pc, str message` |
//! | user event (type < 0x8000) | `i16 args[]` |
//!
//! Design choices:
//! - Decoding is strict: a payload must be exactly as long as its fields (no missing and no
//!   trailing bytes, no odd byte after a word array), strings must be valid UTF-8, and no payload
//!   may exceed [`MAX_PAYLOAD_LEN`]. Aseba's own C++ decoder is laxer (it warns about unread
//!   bytes and drops an odd byte), but the VM never sends such frames, so strictness only catches
//!   real corruption. The one exception is [`Message::Unknown`], whose payload is opaque.
//! - Because decoding is strict and encoding refuses what decoding would not accept (strings over
//!   255 bytes, payloads over the maximum, user-event ids from `0x8000`, an `Unknown` with a
//!   modelled type), the codec is a bijection: whenever `Message::decode(k, p)` succeeds,
//!   re-encoding gives back exactly `k` and `p`, and whenever `m.encode_payload()` succeeds,
//!   decoding gives back `m`.
//! - The frame's `source` is not part of a message: it belongs to the transport (it is the node
//!   id in replies such as NodePresent, and 0 from a host). [`Message::from_frame`] and
//!   [`Message::to_frame`] bridge the two layers.

use crate::Error;
use crate::frame::{Frame, MAX_PAYLOAD_LEN};
use crate::kind;
use crate::wire::{Reader, Writer};

/// Most bytecode words one [`Message::SetBytecode`] may carry (`msg.cpp` `sendBytecode`).
pub const MAX_BYTECODE_CHUNK: usize = 256;

/// Header of a node description: sizes of the VM's memories and how many parts follow.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct DescriptionHeader {
    /// The node's name, such as `thymio-II`.
    pub name: String,
    /// The protocol version the node speaks.
    pub protocol_version: u16,
    /// Size of the bytecode memory, in words.
    pub bytecode_size: u16,
    /// Size of the stack, in words.
    pub stack_size: u16,
    /// Size of the variable memory, in words.
    pub variables_size: u16,
    /// Number of [`Message::NamedVariableDescription`] messages that follow.
    pub named_variable_count: u16,
    /// Number of [`Message::LocalEventDescription`] messages that follow.
    pub local_event_count: u16,
    /// Number of [`Message::NativeFunctionDescription`] messages that follow.
    pub native_function_count: u16,
}

/// One parameter of a native function.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct NativeParameter {
    /// Size in words; a negative size is a template (generic) size, the same for every
    /// parameter with the same negative value.
    pub size: i16,
    /// The parameter's name.
    pub name: String,
}

/// A native function, as described by a node.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct NativeFunction {
    /// The function's name, such as `leds.top`.
    pub name: String,
    /// Its documentation.
    pub description: String,
    /// Its parameters, in call order.
    pub parameters: Vec<NativeParameter>,
}

/// The VM flags of [`Message::ExecutionStateChanged`] (`consts.h`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct ExecutionFlags(pub u16);

impl ExecutionFlags {
    /// Bit 0: an event is active (its handler has not reached STOP).
    pub const EVENT_ACTIVE: u16 = 1 << 0;
    /// Bit 1: the VM is in step-by-step mode (after Reset or SetBytecode, before Run).
    pub const STEP_BY_STEP: u16 = 1 << 1;
    /// Bit 2: an event is running.
    pub const EVENT_RUNNING: u16 = 1 << 2;

    /// The raw flags.
    pub fn bits(self) -> u16 {
        self.0
    }

    /// Whether an event is active.
    pub fn event_active(self) -> bool {
        self.0 & Self::EVENT_ACTIVE != 0
    }

    /// Whether the VM is in step-by-step mode.
    pub fn step_by_step(self) -> bool {
        self.0 & Self::STEP_BY_STEP != 0
    }

    /// Whether an event is running.
    pub fn event_running(self) -> bool {
        self.0 & Self::EVENT_RUNNING != 0
    }
}

/// An Aseba message of protocol version 5.
///
/// Fields named `dest` are the id of the node a command is for.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Message {
    /// Host to all nodes: announce yourselves.
    ListNodes {
        /// The host's protocol version.
        version: u16,
    },
    /// Node to host, answer to ListNodes; the frame's source is the node id.
    NodePresent {
        /// The node's protocol version.
        version: u16,
    },
    /// Host to all nodes: send your descriptions (answered only by protocol 4 and older).
    GetDescription {
        /// The host's protocol version.
        version: u16,
    },
    /// Host to one node: send your description (protocol 5).
    GetNodeDescription {
        /// The node.
        dest: u16,
        /// The host's protocol version.
        version: u16,
    },
    /// Node to host: description header, followed by its parts.
    Description(DescriptionHeader),
    /// Node to host: one named variable, in address order.
    NamedVariableDescription {
        /// Size in words.
        size: u16,
        /// The variable's name.
        name: String,
    },
    /// Node to host: one local event, in id order.
    LocalEventDescription {
        /// The event's name.
        name: String,
        /// Its documentation.
        description: String,
    },
    /// Node to host: one native function, in id order.
    NativeFunctionDescription(NativeFunction),
    /// Node to host: the node disconnects.
    Disconnected,
    /// Node to host: values of variables, answer to GetVariables.
    Variables {
        /// Address of the first value.
        start: u16,
        /// The values.
        values: Vec<i16>,
    },
    /// Host to node: read `length` variables from `start`.
    GetVariables {
        /// The node.
        dest: u16,
        /// First address.
        start: u16,
        /// Number of words.
        length: u16,
    },
    /// Host to node: write variables from `start` (no reply).
    SetVariables {
        /// The node.
        dest: u16,
        /// First address.
        start: u16,
        /// The values.
        values: Vec<i16>,
    },
    /// Host to node: write bytecode words from word `start` (implies Reset; at most
    /// [`MAX_BYTECODE_CHUNK`] words, see [`Message::set_bytecode`]).
    SetBytecode {
        /// The node.
        dest: u16,
        /// First word address.
        start: u16,
        /// The words.
        words: Vec<u16>,
    },
    /// Host to node: reset the VM (init event set up, step-by-step).
    Reset {
        /// The node.
        dest: u16,
    },
    /// Host to node: run.
    Run {
        /// The node.
        dest: u16,
    },
    /// Host to node: pause.
    Pause {
        /// The node.
        dest: u16,
    },
    /// Host to node: execute one instruction.
    Step {
        /// The node.
        dest: u16,
    },
    /// Host to node: stop (does not zero the motor targets).
    Stop {
        /// The node.
        dest: u16,
    },
    /// Host to node: send an ExecutionStateChanged.
    GetExecutionState {
        /// The node.
        dest: u16,
    },
    /// Node to host: program counter and VM flags.
    ExecutionStateChanged {
        /// The program counter.
        pc: u16,
        /// The VM flags.
        flags: ExecutionFlags,
    },
    /// Node to host: an array index was out of bounds (the VM drops to step-by-step).
    ArrayAccessOutOfBounds {
        /// The program counter.
        pc: u16,
        /// The array's size.
        size: u16,
        /// The offending index.
        index: u16,
    },
    /// Node to host: division or modulo by zero (the VM drops to step-by-step).
    DivisionByZero {
        /// The program counter.
        pc: u16,
    },
    /// Node to host: the running event was killed by a new one.
    EventExecutionKilled {
        /// The program counter where it was killed.
        pc: u16,
    },
    /// Node to host: a node-specific error.
    NodeSpecificError {
        /// The program counter.
        pc: u16,
        /// The error text.
        message: String,
    },
    /// A user (global) event: type `id` < `0x8000`, payload of `i16` arguments.
    UserEvent {
        /// The event's index, below `0x8000`.
        id: u16,
        /// Its arguments.
        args: Vec<i16>,
    },
    /// A system message this crate does not model, kept as raw bytes.
    Unknown {
        /// The message type: `0x8000` or above and not one of the modelled types.
        kind: u16,
        /// The raw payload.
        payload: Vec<u8>,
    },
}

/// Whether `kind` is decoded into a dedicated variant (not `UserEvent`, not `Unknown`).
fn is_modelled(k: u16) -> bool {
    matches!(
        k,
        kind::LIST_NODES
            | kind::NODE_PRESENT
            | kind::GET_DESCRIPTION
            | kind::GET_NODE_DESCRIPTION
            | kind::DESCRIPTION
            | kind::NAMED_VARIABLE_DESCRIPTION
            | kind::LOCAL_EVENT_DESCRIPTION
            | kind::NATIVE_FUNCTION_DESCRIPTION
            | kind::DISCONNECTED
            | kind::VARIABLES
            | kind::GET_VARIABLES
            | kind::SET_VARIABLES
            | kind::SET_BYTECODE
            | kind::RESET
            | kind::RUN
            | kind::PAUSE
            | kind::STEP
            | kind::STOP
            | kind::GET_EXECUTION_STATE
            | kind::EXECUTION_STATE_CHANGED
            | kind::ARRAY_ACCESS_OUT_OF_BOUNDS
            | kind::DIVISION_BY_ZERO
            | kind::EVENT_EXECUTION_KILLED
            | kind::NODE_SPECIFIC_ERROR
    )
}

impl Message {
    /// The message type number (the frame's `type` field).
    pub fn kind(&self) -> u16 {
        match self {
            Message::ListNodes { .. } => kind::LIST_NODES,
            Message::NodePresent { .. } => kind::NODE_PRESENT,
            Message::GetDescription { .. } => kind::GET_DESCRIPTION,
            Message::GetNodeDescription { .. } => kind::GET_NODE_DESCRIPTION,
            Message::Description(_) => kind::DESCRIPTION,
            Message::NamedVariableDescription { .. } => kind::NAMED_VARIABLE_DESCRIPTION,
            Message::LocalEventDescription { .. } => kind::LOCAL_EVENT_DESCRIPTION,
            Message::NativeFunctionDescription(_) => kind::NATIVE_FUNCTION_DESCRIPTION,
            Message::Disconnected => kind::DISCONNECTED,
            Message::Variables { .. } => kind::VARIABLES,
            Message::GetVariables { .. } => kind::GET_VARIABLES,
            Message::SetVariables { .. } => kind::SET_VARIABLES,
            Message::SetBytecode { .. } => kind::SET_BYTECODE,
            Message::Reset { .. } => kind::RESET,
            Message::Run { .. } => kind::RUN,
            Message::Pause { .. } => kind::PAUSE,
            Message::Step { .. } => kind::STEP,
            Message::Stop { .. } => kind::STOP,
            Message::GetExecutionState { .. } => kind::GET_EXECUTION_STATE,
            Message::ExecutionStateChanged { .. } => kind::EXECUTION_STATE_CHANGED,
            Message::ArrayAccessOutOfBounds { .. } => kind::ARRAY_ACCESS_OUT_OF_BOUNDS,
            Message::DivisionByZero { .. } => kind::DIVISION_BY_ZERO,
            Message::EventExecutionKilled { .. } => kind::EVENT_EXECUTION_KILLED,
            Message::NodeSpecificError { .. } => kind::NODE_SPECIFIC_ERROR,
            Message::UserEvent { id, .. } => *id,
            Message::Unknown { kind, .. } => *kind,
        }
    }

    /// The node a host command is addressed to, for messages that carry a `dest`.
    pub fn dest(&self) -> Option<u16> {
        match self {
            Message::GetNodeDescription { dest, .. }
            | Message::GetVariables { dest, .. }
            | Message::SetVariables { dest, .. }
            | Message::SetBytecode { dest, .. }
            | Message::Reset { dest }
            | Message::Run { dest }
            | Message::Pause { dest }
            | Message::Step { dest }
            | Message::Stop { dest }
            | Message::GetExecutionState { dest } => Some(*dest),
            _ => None,
        }
    }

    /// Decodes the payload of a message of type `kind`.
    ///
    /// Never panics, whatever the input.
    ///
    /// # Errors
    /// [`Error::PayloadTooLong`], [`Error::TruncatedPayload`], [`Error::TrailingBytes`],
    /// [`Error::BadPayloadLength`] or [`Error::BadUtf8`] for a payload that does not match its
    /// type's layout.
    pub fn decode(kind: u16, payload: &[u8]) -> Result<Message, Error> {
        if payload.len() > MAX_PAYLOAD_LEN {
            return Err(Error::PayloadTooLong {
                len: payload.len(),
                max: MAX_PAYLOAD_LEN,
            });
        }
        if kind < kind::USER_EVENT_LIMIT {
            let args = Reader::new(kind, payload).rest_i16()?;
            return Ok(Message::UserEvent { id: kind, args });
        }
        if !is_modelled(kind) {
            return Ok(Message::Unknown {
                kind,
                payload: payload.to_vec(),
            });
        }
        let mut r = Reader::new(kind, payload);
        let message = match kind {
            kind::LIST_NODES => Message::ListNodes { version: r.u16()? },
            kind::NODE_PRESENT => Message::NodePresent { version: r.u16()? },
            kind::GET_DESCRIPTION => Message::GetDescription { version: r.u16()? },
            kind::GET_NODE_DESCRIPTION => Message::GetNodeDescription {
                dest: r.u16()?,
                version: r.u16()?,
            },
            kind::DESCRIPTION => Message::Description(DescriptionHeader {
                name: r.string()?,
                protocol_version: r.u16()?,
                bytecode_size: r.u16()?,
                stack_size: r.u16()?,
                variables_size: r.u16()?,
                named_variable_count: r.u16()?,
                local_event_count: r.u16()?,
                native_function_count: r.u16()?,
            }),
            kind::NAMED_VARIABLE_DESCRIPTION => Message::NamedVariableDescription {
                size: r.u16()?,
                name: r.string()?,
            },
            kind::LOCAL_EVENT_DESCRIPTION => Message::LocalEventDescription {
                name: r.string()?,
                description: r.string()?,
            },
            kind::NATIVE_FUNCTION_DESCRIPTION => {
                let name = r.string()?;
                let description = r.string()?;
                let count = r.u16()?;
                // No `with_capacity(count)`: the count is untrusted. Each parameter takes at
                // least 3 bytes, so a lying count fails on truncation within 172 iterations.
                let mut parameters = Vec::new();
                for _ in 0..count {
                    parameters.push(NativeParameter {
                        size: r.i16()?,
                        name: r.string()?,
                    });
                }
                Message::NativeFunctionDescription(NativeFunction {
                    name,
                    description,
                    parameters,
                })
            }
            kind::DISCONNECTED => Message::Disconnected,
            kind::VARIABLES => Message::Variables {
                start: r.u16()?,
                values: r.rest_i16()?,
            },
            kind::GET_VARIABLES => Message::GetVariables {
                dest: r.u16()?,
                start: r.u16()?,
                length: r.u16()?,
            },
            kind::SET_VARIABLES => Message::SetVariables {
                dest: r.u16()?,
                start: r.u16()?,
                values: r.rest_i16()?,
            },
            kind::SET_BYTECODE => Message::SetBytecode {
                dest: r.u16()?,
                start: r.u16()?,
                words: r.rest_u16()?,
            },
            kind::RESET => Message::Reset { dest: r.u16()? },
            kind::RUN => Message::Run { dest: r.u16()? },
            kind::PAUSE => Message::Pause { dest: r.u16()? },
            kind::STEP => Message::Step { dest: r.u16()? },
            kind::STOP => Message::Stop { dest: r.u16()? },
            kind::GET_EXECUTION_STATE => Message::GetExecutionState { dest: r.u16()? },
            kind::EXECUTION_STATE_CHANGED => Message::ExecutionStateChanged {
                pc: r.u16()?,
                flags: ExecutionFlags(r.u16()?),
            },
            kind::ARRAY_ACCESS_OUT_OF_BOUNDS => Message::ArrayAccessOutOfBounds {
                pc: r.u16()?,
                size: r.u16()?,
                index: r.u16()?,
            },
            kind::DIVISION_BY_ZERO => Message::DivisionByZero { pc: r.u16()? },
            kind::EVENT_EXECUTION_KILLED => Message::EventExecutionKilled { pc: r.u16()? },
            kind::NODE_SPECIFIC_ERROR => Message::NodeSpecificError {
                pc: r.u16()?,
                message: r.string()?,
            },
            // `is_modelled` above lists exactly the arms of this match.
            _ => {
                return Ok(Message::Unknown {
                    kind,
                    payload: payload.to_vec(),
                });
            }
        };
        r.finish()?;
        Ok(message)
    }

    /// Decodes a frame's type and payload (the source is not part of the message).
    ///
    /// # Errors
    /// As [`Message::decode`].
    pub fn from_frame(frame: &Frame) -> Result<Message, Error> {
        Self::decode(frame.kind(), frame.payload())
    }

    /// Encodes the payload (without the frame header).
    ///
    /// # Errors
    /// [`Error::StringTooLong`] for a string over 255 bytes, [`Error::PayloadTooLong`] for a
    /// payload over [`MAX_PAYLOAD_LEN`], [`Error::InvalidUserEventId`] for a user event id from
    /// `0x8000`, [`Error::ReservedKind`] for an `Unknown` whose type is modelled or a user event.
    pub fn encode_payload(&self) -> Result<Vec<u8>, Error> {
        let mut w = Writer::default();
        match self {
            Message::ListNodes { version }
            | Message::NodePresent { version }
            | Message::GetDescription { version } => w.u16(*version),
            Message::GetNodeDescription { dest, version } => {
                w.u16(*dest);
                w.u16(*version);
            }
            Message::Description(h) => {
                w.string(&h.name)?;
                for v in [
                    h.protocol_version,
                    h.bytecode_size,
                    h.stack_size,
                    h.variables_size,
                    h.named_variable_count,
                    h.local_event_count,
                    h.native_function_count,
                ] {
                    w.u16(v);
                }
            }
            Message::NamedVariableDescription { size, name } => {
                w.u16(*size);
                w.string(name)?;
            }
            Message::LocalEventDescription { name, description } => {
                w.string(name)?;
                w.string(description)?;
            }
            Message::NativeFunctionDescription(f) => {
                w.string(&f.name)?;
                w.string(&f.description)?;
                let count = u16::try_from(f.parameters.len()).map_err(|_| too_long(usize::MAX))?;
                w.u16(count);
                for p in &f.parameters {
                    w.i16(p.size);
                    w.string(&p.name)?;
                }
            }
            Message::Disconnected => {}
            Message::Variables { start, values } => {
                w.u16(*start);
                values.iter().for_each(|v| w.i16(*v));
            }
            Message::GetVariables {
                dest,
                start,
                length,
            } => {
                w.u16(*dest);
                w.u16(*start);
                w.u16(*length);
            }
            Message::SetVariables {
                dest,
                start,
                values,
            } => {
                w.u16(*dest);
                w.u16(*start);
                values.iter().for_each(|v| w.i16(*v));
            }
            Message::SetBytecode { dest, start, words } => {
                w.u16(*dest);
                w.u16(*start);
                words.iter().for_each(|v| w.u16(*v));
            }
            Message::Reset { dest }
            | Message::Run { dest }
            | Message::Pause { dest }
            | Message::Step { dest }
            | Message::Stop { dest }
            | Message::GetExecutionState { dest } => w.u16(*dest),
            Message::ExecutionStateChanged { pc, flags } => {
                w.u16(*pc);
                w.u16(flags.bits());
            }
            Message::ArrayAccessOutOfBounds { pc, size, index } => {
                w.u16(*pc);
                w.u16(*size);
                w.u16(*index);
            }
            Message::DivisionByZero { pc } | Message::EventExecutionKilled { pc } => w.u16(*pc),
            Message::NodeSpecificError { pc, message } => {
                w.u16(*pc);
                w.string(message)?;
            }
            Message::UserEvent { id, args } => {
                if *id >= kind::USER_EVENT_LIMIT {
                    return Err(Error::InvalidUserEventId { id: *id });
                }
                args.iter().for_each(|v| w.i16(*v));
            }
            Message::Unknown { kind, payload } => {
                if *kind < kind::USER_EVENT_LIMIT || is_modelled(*kind) {
                    return Err(Error::ReservedKind { kind: *kind });
                }
                w.bytes(payload);
            }
        }
        let payload = w.into_inner();
        if payload.len() > MAX_PAYLOAD_LEN {
            return Err(too_long(payload.len()));
        }
        Ok(payload)
    }

    /// The message as a frame from `source` (0 for a host).
    ///
    /// # Errors
    /// As [`Message::encode_payload`].
    pub fn to_frame(&self, source: u16) -> Result<Frame, Error> {
        Frame::new(source, self.kind(), self.encode_payload()?)
    }

    /// The message as frame bytes from `source` (0 for a host), ready to send.
    ///
    /// # Errors
    /// As [`Message::encode_payload`].
    pub fn encode(&self, source: u16) -> Result<Vec<u8>, Error> {
        Ok(self.to_frame(source)?.encode())
    }

    /// Splits a bytecode upload into [`Message::SetBytecode`] messages of at most
    /// [`MAX_BYTECODE_CHUNK`] words, the first one at word address `start`.
    ///
    /// Like Aseba's `sendBytecode`, it always returns at least one message, so an empty
    /// `words` gives one empty SetBytecode (which, like every SetBytecode, resets the VM).
    ///
    /// # Errors
    /// [`Error::BytecodeTooLong`] if the words would go past word address 65535.
    pub fn set_bytecode(dest: u16, start: u16, words: &[u16]) -> Result<Vec<Message>, Error> {
        let too_long = Error::BytecodeTooLong {
            start,
            len: words.len(),
        };
        if usize::from(start) + words.len() > usize::from(u16::MAX) + 1 {
            return Err(too_long);
        }
        if words.is_empty() {
            return Ok(vec![Message::SetBytecode {
                dest,
                start,
                words: Vec::new(),
            }]);
        }
        words
            .chunks(MAX_BYTECODE_CHUNK)
            .enumerate()
            .map(|(i, chunk)| {
                let offset = u16::try_from(i * MAX_BYTECODE_CHUNK).map_err(|_| too_long.clone())?;
                Ok(Message::SetBytecode {
                    dest,
                    start: start.checked_add(offset).ok_or_else(|| too_long.clone())?,
                    words: chunk.to_vec(),
                })
            })
            .collect()
    }
}

fn too_long(len: usize) -> Error {
    Error::PayloadTooLong {
        len,
        max: MAX_PAYLOAD_LEN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip(m: Message) {
        let payload = m.encode_payload().unwrap();
        assert_eq!(Message::decode(m.kind(), &payload), Ok(m.clone()), "{m:?}");
        let frame = m.to_frame(7).unwrap();
        assert_eq!(frame.source(), 7);
        assert_eq!(Message::from_frame(&frame), Ok(m));
    }

    fn s(x: &str) -> String {
        x.to_owned()
    }

    #[test]
    fn round_trip_discovery() {
        round_trip(Message::ListNodes { version: 5 });
        round_trip(Message::NodePresent { version: 5 });
        round_trip(Message::GetDescription { version: 4 });
        round_trip(Message::GetNodeDescription {
            dest: 1,
            version: 5,
        });
        round_trip(Message::Disconnected);
    }

    #[test]
    fn round_trip_description_parts() {
        round_trip(Message::Description(DescriptionHeader {
            name: s("thymio-II"),
            protocol_version: 5,
            bytecode_size: 1534,
            stack_size: 32,
            variables_size: 586,
            named_variable_count: 30,
            local_event_count: 17,
            native_function_count: 52,
        }));
        round_trip(Message::NamedVariableDescription {
            size: 2,
            name: s("prox.ground.delta"),
        });
        round_trip(Message::LocalEventDescription {
            name: s("motor"),
            description: s("motor timer, 100 Hz — ünïcödé"),
        });
        round_trip(Message::NativeFunctionDescription(NativeFunction {
            name: s("deque.get"),
            description: s("get elements"),
            parameters: vec![
                NativeParameter {
                    size: -1,
                    name: s("deque"),
                },
                NativeParameter {
                    size: -2,
                    name: s("element"),
                },
                NativeParameter {
                    size: 1,
                    name: s("index"),
                },
            ],
        }));
        round_trip(Message::NativeFunctionDescription(NativeFunction {
            name: s(""),
            description: s(""),
            parameters: vec![],
        }));
    }

    #[test]
    fn round_trip_variables_and_bytecode() {
        round_trip(Message::Variables {
            start: 55,
            values: vec![938, -77],
        });
        round_trip(Message::Variables {
            start: 0,
            values: vec![],
        });
        round_trip(Message::GetVariables {
            dest: 1,
            start: 74,
            length: 3,
        });
        round_trip(Message::SetVariables {
            dest: 1,
            start: 57,
            values: vec![0, 0],
        });
        round_trip(Message::SetVariables {
            dest: 1,
            start: 0,
            values: vec![i16::MIN; 256],
        });
        round_trip(Message::SetBytecode {
            dest: 1,
            start: 256,
            words: vec![0xffff; MAX_BYTECODE_CHUNK],
        });
    }

    #[test]
    fn round_trip_vm_control_and_errors() {
        for dest in [0, 1, 0xffff] {
            round_trip(Message::Reset { dest });
            round_trip(Message::Run { dest });
            round_trip(Message::Pause { dest });
            round_trip(Message::Step { dest });
            round_trip(Message::Stop { dest });
            round_trip(Message::GetExecutionState { dest });
        }
        round_trip(Message::ExecutionStateChanged {
            pc: 0x22,
            flags: ExecutionFlags(1),
        });
        round_trip(Message::ArrayAccessOutOfBounds {
            pc: 4,
            size: 3,
            index: 5,
        });
        round_trip(Message::DivisionByZero { pc: 5 });
        round_trip(Message::EventExecutionKilled { pc: 11 });
        round_trip(Message::NodeSpecificError {
            pc: 9,
            message: s("VM ASSERT !"),
        });
    }

    #[test]
    fn round_trip_user_events_and_unknown() {
        round_trip(Message::UserEvent {
            id: 0,
            args: vec![-1234, -1229],
        });
        round_trip(Message::UserEvent {
            id: 0x7fff,
            args: vec![7; 258],
        });
        round_trip(Message::Unknown {
            kind: kind::BREAKPOINT_SET_RESULT,
            payload: vec![1, 0, 1, 0],
        });
        round_trip(Message::Unknown {
            kind: 0xffff,
            payload: vec![],
        });
    }

    #[test]
    fn byte_exact_frames() {
        // Written by hand from the README's layout: u16 len, u16 source, u16 type, payload.
        let cases: Vec<(Message, u16, Vec<u8>)> = vec![
            (
                Message::ListNodes { version: 5 },
                0,
                vec![0x02, 0x00, 0x00, 0x00, 0x11, 0xa0, 0x05, 0x00],
            ),
            (
                Message::NodePresent { version: 5 },
                1,
                vec![0x02, 0x00, 0x01, 0x00, 0x0c, 0x90, 0x05, 0x00],
            ),
            (
                Message::GetNodeDescription {
                    dest: 1,
                    version: 5,
                },
                0,
                vec![0x04, 0x00, 0x00, 0x00, 0x10, 0xa0, 0x01, 0x00, 0x05, 0x00],
            ),
            (
                Message::GetVariables {
                    dest: 1,
                    start: 74,
                    length: 3,
                },
                0,
                vec![0x06, 0, 0, 0, 0x0b, 0xa0, 1, 0, 74, 0, 3, 0],
            ),
            (
                Message::SetVariables {
                    dest: 1,
                    start: 57,
                    values: vec![200, -200],
                },
                0,
                vec![
                    0x08, 0, 0, 0, 0x0c, 0xa0, 1, 0, 57, 0, 0xc8, 0x00, 0x38, 0xff,
                ],
            ),
            (
                // BYTECODE.md section 9, the Run frame of test A.
                Message::Run { dest: 1 },
                0,
                vec![0x02, 0x00, 0x00, 0x00, 0x03, 0xa0, 0x01, 0x00],
            ),
            (
                Message::ExecutionStateChanged {
                    pc: 0x22,
                    flags: ExecutionFlags(1),
                },
                1,
                vec![0x04, 0, 1, 0, 0x0a, 0x90, 0x22, 0, 1, 0],
            ),
            (
                Message::NamedVariableDescription {
                    size: 1,
                    name: s("_id"),
                },
                1,
                vec![0x06, 0, 1, 0, 0x01, 0x90, 1, 0, 3, b'_', b'i', b'd'],
            ),
            (
                Message::UserEvent {
                    id: 0,
                    args: vec![-1234, -1229],
                },
                1,
                vec![0x04, 0, 1, 0, 0, 0, 0x2e, 0xfb, 0x33, 0xfb],
            ),
            (
                Message::Disconnected,
                1,
                vec![0x00, 0x00, 0x01, 0x00, 0x04, 0x90],
            ),
        ];
        for (m, source, bytes) in cases {
            assert_eq!(m.encode(source).unwrap(), bytes, "{m:?}");
            let frames = crate::frame::decode_all(&bytes).unwrap();
            assert_eq!(frames.len(), 1);
            assert_eq!(frames[0].source(), source);
            assert_eq!(Message::from_frame(&frames[0]), Ok(m));
        }
    }

    #[test]
    fn set_bytecode_frame_of_test_a_header() {
        // BYTECODE.md section 9: `5a00 0000 01a0 | 0100 0000 | 0500 f0ff ...` (43 words).
        let mut words = vec![0u16; 43];
        words[..3].copy_from_slice(&[0x0005, 0xfff0, 0x0005]);
        let bytes = Message::set_bytecode(1, 0, &words).unwrap()[0]
            .encode(0)
            .unwrap();
        assert_eq!(bytes.len(), 6 + 90);
        assert_eq!(
            &bytes[..14],
            &[0x5a, 0, 0, 0, 0x01, 0xa0, 1, 0, 0, 0, 0x05, 0, 0xf0, 0xff]
        );
    }

    #[test]
    fn set_bytecode_splits_in_chunks() {
        let words: Vec<u16> = (0..569).collect();
        let msgs = Message::set_bytecode(1, 0, &words).unwrap();
        let starts: Vec<_> = msgs
            .iter()
            .map(|m| match m {
                Message::SetBytecode { start, words, .. } => (*start, words.len()),
                _ => unreachable!(),
            })
            .collect();
        assert_eq!(starts, [(0, 256), (256, 256), (512, 57)]);
        for m in &msgs {
            assert!(m.encode(0).unwrap().len() <= 6 + MAX_PAYLOAD_LEN);
        }
        assert_eq!(Message::set_bytecode(1, 10, &[]).unwrap().len(), 1);
        assert_eq!(Message::set_bytecode(1, 0xffff, &[1]).unwrap().len(), 1);
        assert!(matches!(
            Message::set_bytecode(1, 0xffff, &[1, 2]),
            Err(Error::BytecodeTooLong { .. })
        ));
    }

    #[test]
    fn execution_flags_accessors() {
        let f = ExecutionFlags(0b101);
        assert!(f.event_active() && !f.step_by_step() && f.event_running());
        let f = ExecutionFlags(ExecutionFlags::STEP_BY_STEP);
        assert!(!f.event_active() && f.step_by_step() && !f.event_running());
        assert_eq!(f.bits(), 2);
    }

    #[test]
    fn decode_rejects_malformed_payloads() {
        assert_eq!(
            Message::decode(kind::LIST_NODES, &[5]),
            Err(Error::TruncatedPayload {
                kind: kind::LIST_NODES,
                offset: 0,
                needed: 2
            })
        );
        assert_eq!(
            Message::decode(kind::LIST_NODES, &[5, 0, 0]),
            Err(Error::TrailingBytes {
                kind: kind::LIST_NODES,
                extra: 1
            })
        );
        assert_eq!(
            Message::decode(kind::VARIABLES, &[0, 0, 1]),
            Err(Error::BadPayloadLength {
                kind: kind::VARIABLES,
                len: 3
            })
        );
        assert_eq!(
            Message::decode(3, &[1]),
            Err(Error::BadPayloadLength { kind: 3, len: 1 })
        );
        assert!(matches!(
            Message::decode(kind::NAMED_VARIABLE_DESCRIPTION, &[1, 0, 2, 0xff, 0xfe]),
            Err(Error::BadUtf8 { .. })
        ));
        // A string announcing more bytes than there are.
        assert!(matches!(
            Message::decode(kind::LOCAL_EVENT_DESCRIPTION, &[10, b'a']),
            Err(Error::TruncatedPayload { .. })
        ));
        // A native function announcing 65535 parameters in a short payload.
        assert!(matches!(
            Message::decode(
                kind::NATIVE_FUNCTION_DESCRIPTION,
                &[0, 0, 0xff, 0xff, 1, 0, 0]
            ),
            Err(Error::TruncatedPayload { .. })
        ));
        assert!(matches!(
            Message::decode(kind::DISCONNECTED, &[0]),
            Err(Error::TrailingBytes { .. })
        ));
        assert!(matches!(
            Message::decode(0x1234, &[0; MAX_PAYLOAD_LEN + 2]),
            Err(Error::PayloadTooLong { .. })
        ));
    }

    #[test]
    fn encode_rejects_what_decode_would_not_accept() {
        assert_eq!(
            Message::LocalEventDescription {
                name: "x".repeat(256),
                description: s("")
            }
            .encode_payload(),
            Err(Error::StringTooLong { len: 256 })
        );
        assert!(
            Message::NamedVariableDescription {
                size: 1,
                name: "x".repeat(255)
            }
            .encode_payload()
            .is_ok()
        );
        assert_eq!(
            Message::SetVariables {
                dest: 1,
                start: 0,
                values: vec![0; 257]
            }
            .encode_payload(),
            Err(Error::PayloadTooLong { len: 518, max: 516 })
        );
        assert_eq!(
            Message::UserEvent {
                id: 0x8000,
                args: vec![]
            }
            .encode_payload(),
            Err(Error::InvalidUserEventId { id: 0x8000 })
        );
        for k in [kind::RUN, 0x0001] {
            assert_eq!(
                Message::Unknown {
                    kind: k,
                    payload: vec![]
                }
                .encode_payload(),
                Err(Error::ReservedKind { kind: k })
            );
        }
    }

    #[test]
    fn dest_of_commands() {
        assert_eq!(Message::Run { dest: 3 }.dest(), Some(3));
        assert_eq!(Message::ListNodes { version: 5 }.dest(), None);
    }
}
