//! Message type numbers (the frame's `type` field), as in Aseba's `consts.h`.
//!
//! They are plain `u16` constants rather than an enum because the field is open: every value
//! below [`USER_EVENT_LIMIT`] is a user event whose type is the event's index, and a peer may send
//! system types this crate does not model (they decode as
//! [`Message::Unknown`](crate::Message::Unknown)). All types of protocol version 5 are listed,
//! including those without a dedicated [`Message`](crate::Message) variant.

/// Types below this value are user events (the type is the event's index).
pub const USER_EVENT_LIMIT: u16 = 0x8000;

/// Node to host: header of a node description.
pub const DESCRIPTION: u16 = 0x9000;
/// Node to host: one named variable of a description.
pub const NAMED_VARIABLE_DESCRIPTION: u16 = 0x9001;
/// Node to host: one local event of a description.
pub const LOCAL_EVENT_DESCRIPTION: u16 = 0x9002;
/// Node to host: one native function of a description.
pub const NATIVE_FUNCTION_DESCRIPTION: u16 = 0x9003;
/// Node to host: the node is going away.
pub const DISCONNECTED: u16 = 0x9004;
/// Node to host: values of a range of variables.
pub const VARIABLES: u16 = 0x9005;
/// Node to host: an array index was out of bounds.
pub const ARRAY_ACCESS_OUT_OF_BOUNDS: u16 = 0x9006;
/// Node to host: a division or modulo by zero.
pub const DIVISION_BY_ZERO: u16 = 0x9007;
/// Node to host: a running event was killed by a new one.
pub const EVENT_EXECUTION_KILLED: u16 = 0x9008;
/// Node to host: a node-specific error with a message.
pub const NODE_SPECIFIC_ERROR: u16 = 0x9009;
/// Node to host: the VM's program counter and flags.
pub const EXECUTION_STATE_CHANGED: u16 = 0x900A;
/// Node to host: answer to a breakpoint request (no dedicated variant).
pub const BREAKPOINT_SET_RESULT: u16 = 0x900B;
/// Node to host: answer to [`LIST_NODES`]; the frame's source is the node id.
pub const NODE_PRESENT: u16 = 0x900C;

/// Host to nodes: ask for descriptions (answered only by protocol 4 and older).
pub const GET_DESCRIPTION: u16 = 0xA000;
/// Host to node: upload a part of the bytecode.
pub const SET_BYTECODE: u16 = 0xA001;
/// Host to node: reset the VM.
pub const RESET: u16 = 0xA002;
/// Host to node: run.
pub const RUN: u16 = 0xA003;
/// Host to node: pause.
pub const PAUSE: u16 = 0xA004;
/// Host to node: execute one instruction.
pub const STEP: u16 = 0xA005;
/// Host to node: stop.
pub const STOP: u16 = 0xA006;
/// Host to node: ask for an [`EXECUTION_STATE_CHANGED`].
pub const GET_EXECUTION_STATE: u16 = 0xA007;
/// Host to node: set a breakpoint (no dedicated variant).
pub const BREAKPOINT_SET: u16 = 0xA008;
/// Host to node: clear a breakpoint (no dedicated variant).
pub const BREAKPOINT_CLEAR: u16 = 0xA009;
/// Host to node: clear all breakpoints (no dedicated variant).
pub const BREAKPOINT_CLEAR_ALL: u16 = 0xA00A;
/// Host to node: read a range of variables.
pub const GET_VARIABLES: u16 = 0xA00B;
/// Host to node: write a range of variables.
pub const SET_VARIABLES: u16 = 0xA00C;
/// Host to node: persist the bytecode (no dedicated variant).
pub const WRITE_BYTECODE: u16 = 0xA00D;
/// Host to node: reboot (no dedicated variant).
pub const REBOOT: u16 = 0xA00E;
/// Host to node: suspend to RAM (no dedicated variant).
pub const SUSPEND_TO_RAM: u16 = 0xA00F;
/// Host to node: ask one node for its description (protocol 5).
pub const GET_NODE_DESCRIPTION: u16 = 0xA010;
/// Host to nodes: ask every node to announce itself with [`NODE_PRESENT`].
pub const LIST_NODES: u16 = 0xA011;
