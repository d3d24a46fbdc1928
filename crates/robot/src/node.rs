//! A node: one Thymio II (real or simulated) on a [`Link`], with its description.
//!
//! Design choices:
//! - **Everything comes from the node's description.** [`Node::connect_to`] discovers the nodes
//!   behind the link ([`discover`]: ListNodes, then every NodePresent; the frame's source is the
//!   node id), picks the one named (`ADDRESS#N`) or the only one, refuses with the list when
//!   several answer and none is named, asks for its description (GetNodeDescription, protocol
//!   5) and assembles it with [`DescriptionBuilder`]. Variable addresses, memory sizes and the
//!   bytecode size are then looked up in it, never hard-coded: the playground's Thymio and a
//!   real one have different variable layouts.
//! - **Requests are checked before they are sent.** An unknown variable, a write of the wrong
//!   length, an address range outside the variable memory, a motor speed outside ±500 or a
//!   program larger than the bytecode memory are refused locally. This matters on the
//!   playground, where a VM assertion aborts the whole simulator.
//! - **Replies are matched, not assumed.** Behind `asebaswitch` every client sees every reply
//!   to every client, and Aseba's messages carry no request id. A reply is a message *from the
//!   node id* of the expected type; a variable read is fenced: it first asks for a marker range
//!   (a start and length drawn at random for this read) and takes the first reply of the range
//!   it wants only after the marker's reply, so that a reply to another client's earlier
//!   request (stale values) is never taken for this one. The node handles messages in order,
//!   so any reply after the marker's reflects the memory after this read was asked for. Other
//!   messages from the node are kept, up to [`STASH_LIMIT`], for [`Node::next_message`];
//!   replies to other clients' reads and messages from other sources are dropped.
//! - **Read-only handles write nothing.** A handle that only reads (as `hpl robot list` does)
//!   never writes to the robot, not even on close, so it cannot disturb another client's run.
//! - **The motors are zeroed whenever this crate lets go of a robot it drove.** Aseba's Stop
//!   and Reset do not zero `motor.*.target`, so a robot left alone keeps driving. Once a handle
//!   has written to the robot, [`Node::stop_motors`] writes 0 to both targets and reads them
//!   back; [`Node::stop`] stops the VM and then the motors; failures of motion commands zero the
//!   motors best-effort before returning the error; and dropping a [`Node`] stops the program it
//!   started (otherwise a running `motor` handler could set the targets again) and zeroes the
//!   motors, best-effort, waiting at most [`DROP_TIMEOUT`] for the node to confirm. Use
//!   [`Node::close`] to see whether that worked.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use hpl_aseba::message::MAX_BYTECODE_CHUNK;
use hpl_aseba::{BuildStatus, DescriptionBuilder, ExecutionFlags, Message, NodeDescription};

use crate::address::{NodeAddress, RobotAddress};
use crate::error::{Error, Result};
use crate::link::{Link, Received};

/// The protocol version this crate speaks (from [`hpl_aseba::PROTOCOL_VERSION`]).
pub const PROTOCOL_VERSION: u16 = hpl_aseba::PROTOCOL_VERSION;

/// Largest motor target magnitude a Thymio II takes (`motor.*.target` in -500..=500).
pub const MAX_SPEED: i16 = 500;

/// Name of the left motor's target variable.
pub const MOTOR_LEFT_TARGET: &str = "motor.left.target";

/// Name of the right motor's target variable.
pub const MOTOR_RIGHT_TARGET: &str = "motor.right.target";

/// Most unsolicited messages from the node kept for [`Node::next_message`]; older ones are
/// dropped first.
pub const STASH_LIMIT: usize = 256;

/// How long dropping a [`Node`] waits for the node to confirm that the motors are at 0.
pub const DROP_TIMEOUT: Duration = Duration::from_millis(500);

/// Interval between repeated ListNodes while discovering a node.
const LIST_NODES_INTERVAL: Duration = Duration::from_millis(500);

/// How long discovery goes on listening after the last new node answered: a switch or a
/// wireless dongle passes ListNodes to every robot behind it, and their answers arrive within
/// a few tens of milliseconds of each other.
pub const DISCOVERY_QUIET: Duration = Duration::from_millis(250);

/// Longest marker range a fenced read asks for (see the module docs).
const MARKER_MAX_WORDS: u16 = 32;

/// A node that answered ListNodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct NodePresence {
    /// The node id.
    pub id: u16,
    /// The protocol version it speaks.
    pub version: u16,
}

/// The nodes behind an open link, in increasing id order: sends ListNodes (again every
/// 500 ms until one answers), then collects NodePresent answers until none new has come for
/// [`DISCOVERY_QUIET`], or `wanted` has answered, or `timeout` has passed. Other messages are
/// dropped. An empty list means that nothing answered within `timeout`.
///
/// # Errors
/// The link's errors ([`Error::Disconnected`], [`Error::CorruptStream`], …).
pub fn discover(
    link: &mut Link,
    timeout: Duration,
    wanted: Option<u16>,
) -> Result<Vec<NodePresence>> {
    discover_keeping(link, timeout, wanted, false, &mut VecDeque::new())
}

/// [`discover`], keeping in `others` the messages of the nodes found that arrived meanwhile
/// (a node may say more right after NodePresent). With `describe_first`, the first node to
/// answer is asked for its description at once, so that it arrives while discovery listens
/// for more nodes.
fn discover_keeping(
    link: &mut Link,
    timeout: Duration,
    wanted: Option<u16>,
    describe_first: bool,
    others: &mut VecDeque<Received>,
) -> Result<Vec<NodePresence>> {
    let start = Instant::now();
    let deadline = start + timeout;
    let mut next_ask = start;
    let mut found: Vec<NodePresence> = Vec::new();
    let mut last_new = start;
    loop {
        let now = Instant::now();
        if now >= deadline || (!found.is_empty() && now >= last_new + DISCOVERY_QUIET) {
            break;
        }
        if found.is_empty() && now >= next_ask {
            link.send(&Message::ListNodes {
                version: PROTOCOL_VERSION,
            })?;
            next_ask = now + LIST_NODES_INTERVAL;
        }
        let until = if found.is_empty() {
            deadline.min(next_ask)
        } else {
            deadline.min(last_new + DISCOVERY_QUIET)
        };
        let Some(received) = link.recv(until.saturating_duration_since(now))? else {
            continue;
        };
        if let Received {
            source,
            message: Message::NodePresent { version },
        } = received
        {
            if !found.iter().any(|n| n.id == source) {
                if found.is_empty() && describe_first && wanted.is_none() {
                    link.send(&Message::GetNodeDescription {
                        dest: source,
                        version: PROTOCOL_VERSION,
                    })?;
                }
                found.push(NodePresence {
                    id: source,
                    version,
                });
                last_new = Instant::now();
            }
            if wanted == Some(source) {
                break;
            }
        } else if found.iter().any(|n| n.id == received.source) && others.len() < STASH_LIMIT {
            others.push_back(received);
        }
    }
    found.sort_by_key(|n| n.id);
    Ok(found)
}

/// Most variable words in one SetVariables or GetVariables: a 516-byte payload holds
/// `dest, start` and 256 words.
const MAX_WORDS_PER_MESSAGE: usize = 256;

/// The VM's state as reported by ExecutionStateChanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ExecutionState {
    /// The program counter.
    pub pc: u16,
    /// The VM flags (event active, step-by-step, event running).
    pub flags: ExecutionFlags,
}

/// A connected Aseba node. See the [module docs](self).
#[derive(Debug)]
pub struct Node {
    link: Link,
    /// The address the link was opened from, when known.
    address: Option<RobotAddress>,
    id: u16,
    description: NodeDescription,
    timeout: Duration,
    stash: VecDeque<Message>,
    /// Whether this handle sent Run since the last upload or Stop.
    program_started: bool,
    /// Whether this handle has written anything to the robot (variables, bytecode, Run,
    /// Stop): only then does letting go of it zero the motors.
    wrote: bool,
    /// The state of the generator of marker ranges (xorshift64).
    marker_state: u64,
    /// Whether `close` already ran (so that `drop` does not repeat it).
    closed: bool,
}

impl Node {
    /// Connects to the only robot at `address`: opens the link, discovers the node and fetches
    /// its description, all within `timeout`. `timeout` is also the time later requests wait
    /// for their replies (see [`set_timeout`](Self::set_timeout)).
    ///
    /// # Errors
    /// [`Error::SeveralNodes`] when more than one node answers, and as [`Link::open`] and
    /// [`Node::from_link`].
    pub fn connect(address: &RobotAddress, timeout: Duration) -> Result<Node> {
        Node::connect_to(&NodeAddress::from(address.clone()), timeout)
    }

    /// Connects to the node `address` names (or the only node behind its link): as
    /// [`connect`](Self::connect).
    ///
    /// # Errors
    /// [`Error::NoSuchNode`] when the node named does not answer, [`Error::SeveralNodes`] when
    /// none is named and several answer, and as [`Link::open`] and [`Node::from_link`].
    pub fn connect_to(address: &NodeAddress, timeout: Duration) -> Result<Node> {
        let link = Link::open(&address.link, timeout)?;
        let mut node = Node::from_link_to(link, address.node, timeout)?;
        node.address = Some(address.link.clone());
        Ok(node)
    }

    /// Discovers the only node on an open link and fetches its description within `timeout`.
    ///
    /// # Errors
    /// As [`from_link_to`](Self::from_link_to).
    pub fn from_link(link: Link, timeout: Duration) -> Result<Node> {
        Node::from_link_to(link, None, timeout)
    }

    /// Discovers the nodes on an open link ([`discover`]), picks node `wanted` (or the only
    /// one) and fetches its description within `timeout`.
    ///
    /// # Errors
    /// [`Error::Timeout`] if no node answers or its description does not arrive in time,
    /// [`Error::NoSuchNode`] / [`Error::SeveralNodes`] as in [`connect_to`](Self::connect_to),
    /// [`Error::Description`] if the description is inconsistent, and the link's errors
    /// ([`Error::Disconnected`], [`Error::CorruptStream`], …).
    pub fn from_link_to(mut link: Link, wanted: Option<u16>, timeout: Duration) -> Result<Node> {
        let start = Instant::now();
        let deadline = start + timeout;
        let mut early = VecDeque::new();
        let present = discover_keeping(&mut link, timeout, wanted, true, &mut early)?;
        if present.is_empty() {
            return Err(Error::Timeout {
                what: format!("a node on {} to answer ListNodes", link.peer()),
                after: timeout,
            });
        }
        let ids: Vec<u16> = present.iter().map(|n| n.id).collect();
        let chosen = match wanted {
            Some(node) => present
                .iter()
                .find(|n| n.id == node)
                .ok_or(Error::NoSuchNode {
                    peer: link.peer().to_owned(),
                    node,
                    nodes: ids,
                })?,
            None if present.len() == 1 => &present[0],
            None => {
                return Err(Error::SeveralNodes {
                    peer: link.peer().to_owned(),
                    nodes: ids,
                });
            }
        };
        let (id, version) = (chosen.id, chosen.version);

        // The only node was asked for its description during discovery.
        if wanted.is_some() {
            link.send(&Message::GetNodeDescription {
                dest: id,
                version: PROTOCOL_VERSION,
            })?;
        }
        let mut builder = DescriptionBuilder::new();
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(Error::Timeout {
                    what: format!(
                        "the description of node {id} on {} (it speaks protocol {version})",
                        link.peer()
                    ),
                    after: timeout,
                });
            }
            let received = match early.pop_front() {
                Some(received) => received,
                None => match link.recv(left)? {
                    Some(received) => received,
                    None => continue,
                },
            };
            if received.source != id {
                continue;
            }
            if received.message == Message::Disconnected {
                return Err(node_left(&link, id));
            }
            if builder
                .push(&received.message)
                .map_err(Error::Description)?
                == BuildStatus::Complete
            {
                break;
            }
        }
        let description = builder.finish().map_err(Error::Description)?;
        Ok(Node {
            link,
            address: None,
            id,
            description,
            timeout,
            stash: VecDeque::new(),
            program_started: false,
            wrote: false,
            marker_state: marker_seed(id),
            closed: false,
        })
    }

    /// The node's address, `LINK#ID`, when the node was connected from an address.
    pub fn address(&self) -> Option<NodeAddress> {
        self.address
            .clone()
            .map(|link| NodeAddress::new(link, Some(self.id)))
    }

    /// The node id (the source of the node's frames).
    pub fn id(&self) -> u16 {
        self.id
    }

    /// The node's description.
    pub fn description(&self) -> &NodeDescription {
        &self.description
    }

    /// The link, for its peer name and counters.
    pub fn link(&self) -> &Link {
        &self.link
    }

    /// How long requests wait for their replies.
    pub fn timeout(&self) -> Duration {
        self.timeout
    }

    /// Sets how long requests wait for their replies.
    pub fn set_timeout(&mut self, timeout: Duration) {
        self.timeout = timeout;
    }

    /// `(address, size)` of the variable `name`.
    ///
    /// # Errors
    /// [`Error::UnknownVariable`] if the description has no such variable.
    pub fn variable(&self, name: &str) -> Result<(u16, u16)> {
        self.description
            .variable(name)
            .ok_or_else(|| Error::UnknownVariable {
                node: self.description.name().to_owned(),
                name: name.to_owned(),
            })
    }

    /// Reads the whole variable `name`.
    ///
    /// # Errors
    /// [`Error::UnknownVariable`], and as [`read_memory`](Self::read_memory).
    pub fn get_variable(&mut self, name: &str) -> Result<Vec<i16>> {
        let (address, size) = self.variable(name)?;
        self.read_memory(address, size)
    }

    /// Writes the whole variable `name`: `values` must have one value per word.
    ///
    /// # Errors
    /// [`Error::UnknownVariable`], [`Error::WrongLength`], and as
    /// [`write_memory`](Self::write_memory).
    pub fn set_variable(&mut self, name: &str, values: &[i16]) -> Result<()> {
        let (address, size) = self.variable(name)?;
        if values.len() != usize::from(size) {
            return Err(Error::WrongLength {
                name: name.to_owned(),
                expected: size,
                got: values.len(),
            });
        }
        self.write_memory(address, values)
    }

    /// Reads `length` words of variable memory from address `start` (for a program's own
    /// variables, which have no name in the description).
    ///
    /// # Errors
    /// [`Error::OutOfMemory`] for a range outside the variable memory (nothing is sent),
    /// [`Error::Timeout`] if the node does not answer, and the link's errors.
    pub fn read_memory(&mut self, start: u16, length: u16) -> Result<Vec<i16>> {
        self.check_range(start, usize::from(length))?;
        let mut values = Vec::with_capacity(usize::from(length));
        let mut at = start;
        let mut left = usize::from(length);
        while left > 0 {
            let n = left.min(MAX_WORDS_PER_MESSAGE);
            let n16 = n as u16; // n <= 256
            let (marker_start, marker_length) = self.next_marker(at, n16);
            self.link.send(&Message::GetVariables {
                dest: self.id,
                start: marker_start,
                length: marker_length,
            })?;
            self.link.send(&Message::GetVariables {
                dest: self.id,
                start: at,
                length: n16,
            })?;
            self.wait_reply("the reply that fences a variable read", |m| match m {
                Message::Variables { start, values }
                    if *start == marker_start && values.len() == usize::from(marker_length) =>
                {
                    Some(())
                }
                _ => None,
            })?;
            let chunk = self.wait_reply(
                &format!(
                    "the values of variables {at}..{}",
                    u32::from(at) + u32::from(n16)
                ),
                |m| match m {
                    Message::Variables { start, values } if *start == at && values.len() == n => {
                        Some(values.clone())
                    }
                    _ => None,
                },
            )?;
            values.extend(chunk);
            at += n16;
            left -= n;
        }
        Ok(values)
    }

    /// Writes `values` to variable memory from address `start`. Aseba sends no reply to a
    /// write; a later read (as in [`stop_motors`](Self::stop_motors)) confirms it, because the
    /// node handles messages in order.
    ///
    /// # Errors
    /// [`Error::OutOfMemory`] for a range outside the variable memory (nothing is sent), and the
    /// link's errors.
    pub fn write_memory(&mut self, start: u16, values: &[i16]) -> Result<()> {
        self.check_range(start, values.len())?;
        self.wrote = true;
        let mut at = start;
        for chunk in values.chunks(MAX_WORDS_PER_MESSAGE) {
            self.link.send(&Message::SetVariables {
                dest: self.id,
                start: at,
                values: chunk.to_vec(),
            })?;
            at += chunk.len() as u16; // the range check keeps this within u16
        }
        Ok(())
    }

    /// Sets both motor targets (-500..=500; 500 is about 16.6 cm/s on the playground, 1 unit
    /// ≈ 0.332 mm/s). When the two targets are adjacent in the node's memory, as on a Thymio,
    /// both are written by one message, so that the wheels change speed on the same step.
    ///
    /// # Errors
    /// [`Error::SpeedOutOfRange`] (nothing is sent), [`Error::UnknownVariable`] if the node has
    /// no motor targets, and the link's errors (after which the motors are zeroed
    /// best-effort).
    pub fn set_motors(&mut self, left: i16, right: i16) -> Result<()> {
        for value in [left, right] {
            if !(-MAX_SPEED..=MAX_SPEED).contains(&value) {
                return Err(Error::SpeedOutOfRange {
                    value,
                    max: MAX_SPEED,
                });
            }
        }
        let result = self.write_motor_targets(left, right);
        self.zero_motors_on_error(result)
    }

    /// Writes both motor targets, in one message when they are adjacent (as on a Thymio), so
    /// that both wheels change speed on the same simulation step. Two messages could land on
    /// different steps and turn the robot (by about 1.2° at speed 200 on the playground).
    fn write_motor_targets(&mut self, left: i16, right: i16) -> Result<()> {
        let (l, r) = self.motor_addresses()?;
        if u32::from(r) == u32::from(l) + 1 {
            self.write_memory(l, &[left, right])
        } else {
            self.write_memory(l, &[left])?;
            self.write_memory(r, &[right])
        }
    }

    /// Writes 0 to `motor.left.target` and `motor.right.target` (in one message when they are
    /// adjacent, as in [`set_motors`](Self::set_motors)), then reads them back. Stop and Reset
    /// do not do this.
    ///
    /// # Errors
    /// [`Error::MotorsNotStopped`] if a target reads back non-zero (a running program set it
    /// again: call [`stop`](Self::stop)), [`Error::UnknownVariable`] if the node has no motor
    /// targets, and the link's errors.
    pub fn stop_motors(&mut self) -> Result<()> {
        self.write_motor_targets(0, 0)?;
        let (l, r) = self.motor_addresses()?;
        let (left, right) = if u32::from(r) == u32::from(l) + 1 {
            let both = self.read_memory(l, 2)?;
            (both[0], both[1])
        } else {
            (self.read_memory(l, 1)?[0], self.read_memory(r, 1)?[0])
        };
        if (left, right) == (0, 0) {
            Ok(())
        } else {
            Err(Error::MotorsNotStopped { left, right })
        }
    }

    /// Uploads a program (SetBytecode, at most 256 words per message) and waits for the VM's
    /// ExecutionStateChanged after each message. The VM is then reset, with the init event set
    /// up but not running: call [`run`](Self::run).
    ///
    /// # Errors
    /// [`Error::BytecodeSize`] if `words` is empty or longer than the node's bytecode memory
    /// (nothing is sent), [`Error::Timeout`] if the VM does not answer, and the link's errors;
    /// on every error after sending started, the motors are zeroed best-effort.
    pub fn upload_bytecode(&mut self, words: &[u16]) -> Result<ExecutionState> {
        let max = self.description.bytecode_size();
        if words.is_empty() || words.len() > usize::from(max) {
            return Err(Error::BytecodeSize {
                len: words.len(),
                max,
            });
        }
        let messages = Message::set_bytecode(self.id, 0, words).map_err(Error::Encode)?;
        self.wrote = true;
        let result = (|| {
            let mut state = None;
            for (i, message) in messages.iter().enumerate() {
                self.link.send(message)?;
                self.program_started = false;
                let what = format!("the VM to take bytecode words {}..", i * MAX_BYTECODE_CHUNK);
                state = Some(self.wait_state(&what)?);
            }
            Ok(state.expect("set_bytecode returns at least one message"))
        })();
        self.zero_motors_on_error(result)
    }

    /// Runs the uploaded program (Run) and returns the VM's state.
    ///
    /// # Errors
    /// [`Error::Timeout`] if the VM does not answer, and the link's errors; the motors are then
    /// zeroed best-effort.
    pub fn run(&mut self) -> Result<ExecutionState> {
        self.wrote = true;
        let result = self
            .link
            .send(&Message::Run { dest: self.id })
            .and_then(|()| {
                self.program_started = true;
                self.wait_state("the VM to run")
            });
        self.zero_motors_on_error(result)
    }

    /// Stops the program (Stop), then the motors ([`stop_motors`](Self::stop_motors)), and
    /// returns the VM's state after Stop.
    ///
    /// # Errors
    /// As [`run`](Self::run) and [`stop_motors`](Self::stop_motors).
    pub fn stop(&mut self) -> Result<ExecutionState> {
        self.wrote = true;
        let state = self
            .link
            .send(&Message::Stop { dest: self.id })
            .and_then(|()| self.wait_state("the VM to stop"));
        if state.is_ok() {
            self.program_started = false;
        }
        let state = self.zero_motors_on_error(state)?;
        self.stop_motors()?;
        Ok(state)
    }

    /// Asks for the VM's state (GetExecutionState).
    ///
    /// # Errors
    /// [`Error::Timeout`] if the VM does not answer, and the link's errors.
    pub fn execution_state(&mut self) -> Result<ExecutionState> {
        self.link
            .send(&Message::GetExecutionState { dest: self.id })?;
        self.wait_state("the VM's execution state")
    }

    /// The next message from the node that was not a reply to a request (user events, VM
    /// errors such as DivisionByZero, …), waiting at most `timeout`.
    ///
    /// # Errors
    /// [`Error::Disconnected`] if the node says it is going away, and the link's errors.
    pub fn next_message(&mut self, timeout: Duration) -> Result<Option<Message>> {
        if let Some(m) = self.stash.pop_front() {
            return Ok(Some(m));
        }
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.link.recv(left)? {
                None => return Ok(None),
                Some(r) if r.source == self.id => {
                    if r.message == Message::Disconnected {
                        return Err(node_left(&self.link, self.id));
                    }
                    return Ok(Some(r.message));
                }
                Some(_) if left.is_zero() => return Ok(None),
                Some(_) => {}
            }
        }
    }

    /// Lets go of the robot: when this handle wrote to it, stops the program this handle
    /// started, zeroes the motors and waits for the node to confirm; then closes the link.
    /// Dropping a node does the same, best-effort and silently. A handle that only read writes
    /// nothing.
    ///
    /// # Errors
    /// As [`stop_motors`](Self::stop_motors).
    pub fn close(mut self) -> Result<()> {
        self.closed = true;
        self.halt()
    }

    /// Stop the program if this handle started one, then zero the motors and confirm.
    /// The motors are zeroed even if sending Stop failed.
    fn halt(&mut self) -> Result<()> {
        if !self.wrote {
            return Ok(());
        }
        let stopped = if self.program_started {
            self.program_started = false;
            self.link.send(&Message::Stop { dest: self.id })
        } else {
            Ok(())
        };
        let zeroed = match self.motor_addresses() {
            Ok(_) => self.stop_motors(),
            // A node without motors has nothing to stop.
            Err(Error::UnknownVariable { .. }) => Ok(()),
            Err(e) => Err(e),
        };
        stopped.and(zeroed)
    }

    fn motor_addresses(&self) -> Result<(u16, u16)> {
        let (l, _) = self.variable(MOTOR_LEFT_TARGET)?;
        let (r, _) = self.variable(MOTOR_RIGHT_TARGET)?;
        Ok((l, r))
    }

    /// On an error, write 0 to the motor targets without waiting for anything, and return the
    /// error unchanged.
    fn zero_motors_on_error<T>(&mut self, result: Result<T>) -> Result<T> {
        if result.is_err() {
            let _ = self.write_motor_targets(0, 0);
        }
        result
    }

    /// A marker range for a fenced read of `length` words at `start`: a random range inside the
    /// variable memory that differs from the one read.
    fn next_marker(&mut self, start: u16, length: u16) -> (u16, u16) {
        let size = self.description.variables_size().max(1);
        loop {
            let mut x = self.marker_state;
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            self.marker_state = x;
            let at = (x % u64::from(size)) as u16;
            let room = (size - at).min(MARKER_MAX_WORDS);
            let len = 1 + ((x >> 32) % u64::from(room)) as u16;
            if (at, len) != (start, length) || size == 1 {
                return (at, len);
            }
        }
    }

    fn check_range(&self, start: u16, length: usize) -> Result<()> {
        let size = self.description.variables_size();
        let end = u32::from(start) + length as u32;
        if end > u32::from(size) {
            return Err(Error::OutOfMemory {
                start: u32::from(start),
                end,
                size,
            });
        }
        Ok(())
    }

    fn wait_state(&mut self, what: &str) -> Result<ExecutionState> {
        self.wait_reply(what, |m| match m {
            Message::ExecutionStateChanged { pc, flags } => Some(ExecutionState {
                pc: *pc,
                flags: *flags,
            }),
            _ => None,
        })
    }

    /// Waits for the first message from the node that `pick` accepts, keeping the others.
    fn wait_reply<T>(
        &mut self,
        what: &str,
        mut pick: impl FnMut(&Message) -> Option<T>,
    ) -> Result<T> {
        let deadline = Instant::now() + self.timeout;
        let timed_out = |node: &Node| Error::Timeout {
            what: format!("{what} (node {} on {})", node.id, node.link.peer()),
            after: node.timeout,
        };
        loop {
            // Checked before every receive, so that a stream of other traffic cannot hold
            // this loop past its deadline.
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(timed_out(self));
            }
            let Some(received) = self.link.recv(left)? else {
                return Err(timed_out(self));
            };
            if received.source != self.id {
                continue;
            }
            if received.message == Message::Disconnected {
                return Err(node_left(&self.link, self.id));
            }
            if let Some(value) = pick(&received.message) {
                return Ok(value);
            }
            if matches!(received.message, Message::Variables { .. }) {
                // A reply to another read, this client's or another's: never unsolicited.
                continue;
            }
            if self.stash.len() == STASH_LIMIT {
                self.stash.pop_front();
            }
            self.stash.push_back(received.message);
        }
    }
}

impl Drop for Node {
    fn drop(&mut self) {
        if !self.closed {
            self.timeout = self.timeout.min(DROP_TIMEOUT);
            let _ = self.halt();
        }
    }
}

/// A seed for the marker generator that differs between processes, handles and moments.
fn marker_seed(id: u16) -> u64 {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    let seed = nanos ^ (u64::from(std::process::id()) << 32) ^ u64::from(id).rotate_left(17);
    seed | 1 // xorshift never leaves 0
}

fn node_left(link: &Link, id: u16) -> Error {
    Error::Disconnected {
        peer: link.peer().to_owned(),
        detail: format!(": node {id} sent Disconnected"),
    }
}
