//! The crate's error type.
//!
//! One enum for the link and the node layers, so that a caller that only forwards errors has
//! one type to carry, while the variants keep apart what a caller may want to handle
//! differently: a bad address (fix the command line), a peer that went away
//! ([`Error::Disconnected`]: reconnect), a corrupt byte stream ([`Error::CorruptStream`]: the
//! framing cannot be re-aligned, reconnect), a node that did not answer in time
//! ([`Error::Timeout`]), and requests the node description rules out (unknown variable, wrong
//! length, too long a program) that are refused before anything is sent.

use std::io;
use std::time::Duration;

/// Everything that can go wrong while talking to a robot.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A robot address string is not `tcp:HOST:PORT` or `serial:PATH`.
    #[error(
        "invalid robot address {input:?}: {reason} (expected tcp:HOST:PORT or serial:PATH, and #N for one node behind it)"
    )]
    InvalidAddress {
        /// The string as given.
        input: String,
        /// What is wrong with it.
        reason: String,
    },

    /// A TCP connection could not be opened.
    #[error("cannot connect to {peer}: {source}")]
    Connect {
        /// The address, as `tcp:HOST:PORT`.
        peer: String,
        /// The underlying error.
        #[source]
        source: io::Error,
    },

    /// A serial port could not be opened or configured.
    #[error("cannot open serial port {path}: {source}")]
    Serial {
        /// The device path.
        path: String,
        /// The underlying error.
        #[source]
        source: serialport::Error,
    },

    /// Reading from or writing to an open link failed.
    #[error("I/O error on {peer}: {source}")]
    Io {
        /// The link's peer.
        peer: String,
        /// The underlying error.
        #[source]
        source: io::Error,
    },

    /// The peer closed the connection, or said it was going away (Aseba `Disconnected`).
    #[error("{peer} closed the connection{detail}")]
    Disconnected {
        /// The link's peer.
        peer: String,
        /// More about how it happened (empty, or starting with a separator).
        detail: String,
    },

    /// The peer sent bytes that cannot be framed (a header announcing too long a payload).
    /// The Aseba framing has no synchronisation marker, so the link is unusable from then on.
    #[error("corrupt byte stream from {peer}: {source}")]
    CorruptStream {
        /// The link's peer.
        peer: String,
        /// What the frame decoder found.
        #[source]
        source: hpl_aseba::Error,
    },

    /// A message could not be encoded (a bug in the caller's arguments, found before sending).
    #[error("cannot encode message: {0}")]
    Encode(#[source] hpl_aseba::Error),

    /// The node's description is inconsistent.
    #[error("invalid node description: {0}")]
    Description(#[source] hpl_aseba::Error),

    /// Several nodes answer behind one address, and none was named.
    #[error("{peer} leads to {} robots (nodes {}): name one, e.g. {peer}#{}", .nodes.len(), list(.nodes), .nodes.first().copied().unwrap_or(1))]
    SeveralNodes {
        /// The link's peer.
        peer: String,
        /// The node ids that answered, in increasing order.
        nodes: Vec<u16>,
    },

    /// The node named is not among those that answer.
    #[error("no node {node} answers at {peer}{}", present(.nodes))]
    NoSuchNode {
        /// The link's peer.
        peer: String,
        /// The node asked for.
        node: u16,
        /// The node ids that answered.
        nodes: Vec<u16>,
    },

    /// Another run holds the robot.
    #[error("{robot} is busy: {holder}; wait for it to end, or stop it with `hpl stop {robot}`")]
    Busy {
        /// The robot, as `ADDRESS#NODE`.
        robot: String,
        /// Who holds it, in words.
        holder: String,
    },

    /// The claims folder cannot be used.
    #[error("cannot record the claim on the robot in {path}: {source}")]
    Claim {
        /// The claim file or its folder.
        path: String,
        /// The underlying error.
        #[source]
        source: io::Error,
    },

    /// The robots file cannot be used.
    #[error("robots file {path}: {reason}")]
    Roster {
        /// The file.
        path: String,
        /// What is wrong with it.
        reason: String,
    },

    /// No expected reply arrived in time.
    #[error("timed out after {after:?} waiting for {what}")]
    Timeout {
        /// What was awaited.
        what: String,
        /// How long.
        after: Duration,
    },

    /// The node's description has no variable of this name.
    #[error("node {node:?} has no variable {name:?}")]
    UnknownVariable {
        /// The node's name.
        node: String,
        /// The variable asked for.
        name: String,
    },

    /// A write to a variable did not give exactly one value per word of the variable.
    #[error("variable {name:?} has {expected} words, but {got} values were given")]
    WrongLength {
        /// The variable.
        name: String,
        /// Its size in words.
        expected: u16,
        /// The number of values given.
        got: usize,
    },

    /// A memory range lies outside the node's variable memory.
    #[error("variable range {start}..{end} is outside the node's {size} words of variables")]
    OutOfMemory {
        /// First address.
        start: u32,
        /// One past the last address.
        end: u32,
        /// Size of the variable memory.
        size: u16,
    },

    /// A motor speed outside what the Thymio accepts.
    #[error("motor speed {value} is outside -{max}..={max}")]
    SpeedOutOfRange {
        /// The speed asked for.
        value: i16,
        /// The largest magnitude allowed.
        max: i16,
    },

    /// The motor targets read back non-zero right after 0 was written to them: a running
    /// program sets them.
    #[error(
        "the motor targets read back {left}, {right} after writing 0: a running program sets them (stop it first)"
    )]
    MotorsNotStopped {
        /// `motor.left.target` as read back.
        left: i16,
        /// `motor.right.target` as read back.
        right: i16,
    },

    /// A program that is empty or does not fit the node's bytecode memory.
    #[error("bytecode of {len} words does not fit: the node takes 1 to {max} words")]
    BytecodeSize {
        /// The program's length in words.
        len: usize,
        /// The node's bytecode memory, in words.
        max: u16,
    },

    /// The node's description lacks something this operation needs (such as motor variables).
    #[error("node {node:?} does not describe {what}")]
    Unsupported {
        /// The node's name.
        node: String,
        /// What is missing.
        what: String,
    },

    /// The step program cannot be built for this node.
    #[error(transparent)]
    StepProgram(#[from] hpl_step_program::StepProgramError),

    /// A program, profile or energy rule that cannot be run (too many steps, a rule that does
    /// not fit the robot's arithmetic, ...).
    #[error("cannot run this program: {0}")]
    InvalidRun(String),

    /// The on-robot program is not in a state the host expects (it was replaced or reset).
    #[error("the robot's program is not running as expected: {0}")]
    ProgramLost(String),
}

/// Node ids as `1, 2, 3`.
fn list(nodes: &[u16]) -> String {
    nodes
        .iter()
        .map(u16::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// `" (nodes 1, 2 answer)"`, or `" (no node answers)"`.
fn present(nodes: &[u16]) -> String {
    match nodes {
        [] => " (no node answers)".to_owned(),
        [one] => format!(" (node {one} answers)"),
        _ => format!(" (nodes {} answer)", list(nodes)),
    }
}

impl Error {
    /// Whether the link to the robot is gone or unusable, so that nothing more reaches the
    /// robot (it stops by itself when its watchdog runs out).
    pub fn is_link_lost(&self) -> bool {
        matches!(
            self,
            Error::Disconnected { .. } | Error::Io { .. } | Error::CorruptStream { .. }
        )
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
