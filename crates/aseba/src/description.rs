//! Node descriptions: what a node's VM looks like, assembled from several messages.
//!
//! A node answers GetNodeDescription with one [`Message::Description`] (the header: memory sizes
//! and how many parts follow) and then one message per named variable, local event and native
//! function. [`DescriptionBuilder`] collects them and says when the set is complete; the result
//! is a [`NodeDescription`] with lookups by name.
//!
//! Design choices:
//! - Variable addresses are not sent: a variable's address is the running sum of the sizes of
//!   the variables before it, in description order (Aseba's `TargetDescription::getVariablesMap`).
//!   The builder computes them as parts arrive, and the first address free for a program's own
//!   variables, [`NodeDescription::user_variables_start`], is the sum of all sizes (74 on the
//!   playground's simulated Thymio). Nothing here is hard-coded for a Thymio: always resolve
//!   addresses, event ids and native ids from the node's own description.
//! - Local events and natives are identified by their index in the description. A local event's
//!   VM event id (what goes into the bytecode's event table) is `0xFFFE - index`
//!   ([`LOCAL_EVENTS_START`] − index); a native's id (the operand of NATIVE_CALL) is its index.
//! - The builder is per node and knows nothing of frames: the caller passes it only messages
//!   whose frame source is the node being described. It ignores messages that are not
//!   description messages, so the caller can feed it everything from that node. Parts of one
//!   kind keep their arrival order; the three kinds may interleave. A new `Description` header
//!   restarts the assembly (the node was asked again).
//! - Lookups are linear scans: descriptions are small (about 100 entries) and looked up rarely.
//!   If a name appears twice, the first one wins.

use crate::Error;
use crate::message::{DescriptionHeader, Message, NativeFunction};

/// VM event id of local event 0; local event `i` has id `LOCAL_EVENTS_START - i`.
pub const LOCAL_EVENTS_START: u16 = 0xFFFE;

/// VM event id of the init event (the code that runs after Reset).
pub const EVENT_INIT: u16 = 0xFFFF;

/// A named variable with its computed address.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Variable {
    /// The variable's name, such as `motor.left.target`.
    pub name: String,
    /// Its first word address.
    pub address: u16,
    /// Its size in words.
    pub size: u16,
}

/// A local event (an event raised by the node itself, such as `motor` or `button.center`).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct LocalEvent {
    /// The event's name.
    pub name: String,
    /// Its documentation.
    pub description: String,
}

/// A complete node description.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeDescription {
    header: DescriptionHeader,
    variables: Vec<Variable>,
    local_events: Vec<LocalEvent>,
    natives: Vec<NativeFunction>,
    user_variables_start: u16,
}

impl NodeDescription {
    /// Assembles a description from messages, ignoring those that are not description
    /// messages.
    ///
    /// # Errors
    /// As [`DescriptionBuilder::push`], and [`Error::IncompleteDescription`] if the messages end
    /// before the description is complete.
    pub fn from_messages<'a>(
        messages: impl IntoIterator<Item = &'a Message>,
    ) -> Result<NodeDescription, Error> {
        let mut builder = DescriptionBuilder::new();
        for m in messages {
            builder.push(m)?;
        }
        builder.finish()
    }

    /// The header as the node sent it.
    pub fn header(&self) -> &DescriptionHeader {
        &self.header
    }

    /// The node's name.
    pub fn name(&self) -> &str {
        &self.header.name
    }

    /// The node's protocol version.
    pub fn protocol_version(&self) -> u16 {
        self.header.protocol_version
    }

    /// Size of the bytecode memory, in words.
    pub fn bytecode_size(&self) -> u16 {
        self.header.bytecode_size
    }

    /// Size of the stack, in words.
    pub fn stack_size(&self) -> u16 {
        self.header.stack_size
    }

    /// Size of the variable memory, in words.
    pub fn variables_size(&self) -> u16 {
        self.header.variables_size
    }

    /// The named variables, in address order.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The local events, in index order.
    pub fn local_events(&self) -> &[LocalEvent] {
        &self.local_events
    }

    /// The native functions, in id order.
    pub fn natives(&self) -> &[NativeFunction] {
        &self.natives
    }

    /// `(address, size)` of the named variable `name`.
    pub fn variable(&self, name: &str) -> Option<(u16, u16)> {
        self.variables
            .iter()
            .find(|v| v.name == name)
            .map(|v| (v.address, v.size))
    }

    /// The id (index) of the native function `name`, the operand of NATIVE_CALL.
    pub fn native(&self, name: &str) -> Option<u16> {
        index_of(self.natives.iter().map(|f| f.name.as_str()), name)
    }

    /// The native function `name` with its parameters.
    pub fn native_function(&self, name: &str) -> Option<&NativeFunction> {
        self.natives.iter().find(|f| f.name == name)
    }

    /// The index of the local event `name` in the description.
    pub fn local_event_index(&self, name: &str) -> Option<u16> {
        index_of(self.local_events.iter().map(|e| e.name.as_str()), name)
    }

    /// The VM event id of the local event `name`: `0xFFFE - index` (so `motor`, index 14 on a
    /// Thymio, is `0xFFF0`). This is the id to put in the bytecode's event table.
    pub fn local_event(&self, name: &str) -> Option<u16> {
        LOCAL_EVENTS_START.checked_sub(self.local_event_index(name)?)
    }

    /// First variable address free for a program's own variables: the sum of all named
    /// variables' sizes.
    pub fn user_variables_start(&self) -> u16 {
        self.user_variables_start
    }
}

fn index_of<'a>(mut names: impl Iterator<Item = &'a str>, name: &str) -> Option<u16> {
    names
        .position(|n| n == name)
        .and_then(|i| u16::try_from(i).ok())
}

/// What [`DescriptionBuilder::push`] did with a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BuildStatus {
    /// The message is not part of a description; nothing changed.
    Ignored,
    /// The message was taken; more parts are expected.
    NeedMore,
    /// The message was taken and the description is complete: call
    /// [`finish`](DescriptionBuilder::finish).
    Complete,
}

/// Collects a Description message and its parts into a [`NodeDescription`].
///
/// ```
/// use hpl_aseba::{BuildStatus, DescriptionBuilder, DescriptionHeader, Message};
///
/// let mut builder = DescriptionBuilder::new();
/// let header = DescriptionHeader {
///     name: "node".into(),
///     protocol_version: 5,
///     bytecode_size: 100,
///     stack_size: 32,
///     variables_size: 50,
///     named_variable_count: 2,
///     local_event_count: 0,
///     native_function_count: 0,
/// };
/// assert_eq!(builder.push(&Message::Description(header)).unwrap(), BuildStatus::NeedMore);
/// let var = |size, name: &str| Message::NamedVariableDescription { size, name: name.into() };
/// assert_eq!(builder.push(&var(3, "a")).unwrap(), BuildStatus::NeedMore);
/// assert_eq!(builder.push(&var(2, "b")).unwrap(), BuildStatus::Complete);
/// let description = builder.finish().unwrap();
/// assert_eq!(description.variable("b"), Some((3, 2)));
/// assert_eq!(description.user_variables_start(), 5);
/// ```
#[derive(Debug, Clone, Default)]
pub struct DescriptionBuilder {
    header: Option<DescriptionHeader>,
    variables: Vec<Variable>,
    next_address: u16,
    local_events: Vec<LocalEvent>,
    natives: Vec<NativeFunction>,
}

impl DescriptionBuilder {
    /// An empty builder, waiting for a Description message.
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes one message from the node being described.
    ///
    /// # Errors
    /// [`Error::DescriptionNotStarted`] for a part before the header,
    /// [`Error::TooManyDescriptionParts`] for more parts than announced, and
    /// [`Error::AddressOverflow`] if the variables go past address 65535.
    pub fn push(&mut self, message: &Message) -> Result<BuildStatus, Error> {
        if let Message::Description(header) = message {
            *self = Self {
                header: Some(header.clone()),
                ..Self::default()
            };
            return Ok(self.status());
        }
        let Some(header) = &self.header else {
            return match message {
                Message::NamedVariableDescription { .. }
                | Message::LocalEventDescription { .. }
                | Message::NativeFunctionDescription(_) => Err(Error::DescriptionNotStarted {
                    kind: message.kind(),
                }),
                _ => Ok(BuildStatus::Ignored),
            };
        };
        match message {
            Message::NamedVariableDescription { size, name } => {
                check_room(
                    self.variables.len(),
                    header.named_variable_count,
                    "named variables",
                )?;
                let end = u32::from(self.next_address) + u32::from(*size);
                let next = u16::try_from(end).map_err(|_| Error::AddressOverflow {
                    name: name.clone(),
                    end,
                })?;
                self.variables.push(Variable {
                    name: name.clone(),
                    address: self.next_address,
                    size: *size,
                });
                self.next_address = next;
            }
            Message::LocalEventDescription { name, description } => {
                check_room(
                    self.local_events.len(),
                    header.local_event_count,
                    "local events",
                )?;
                self.local_events.push(LocalEvent {
                    name: name.clone(),
                    description: description.clone(),
                });
            }
            Message::NativeFunctionDescription(f) => {
                check_room(
                    self.natives.len(),
                    header.native_function_count,
                    "native functions",
                )?;
                self.natives.push(f.clone());
            }
            _ => return Ok(BuildStatus::Ignored),
        }
        Ok(self.status())
    }

    fn status(&self) -> BuildStatus {
        if self.is_complete() {
            BuildStatus::Complete
        } else {
            BuildStatus::NeedMore
        }
    }

    /// Whether the header and every part it announced have arrived.
    pub fn is_complete(&self) -> bool {
        self.header.as_ref().is_some_and(|h| {
            self.variables.len() == usize::from(h.named_variable_count)
                && self.local_events.len() == usize::from(h.local_event_count)
                && self.natives.len() == usize::from(h.native_function_count)
        })
    }

    /// The finished description.
    ///
    /// # Errors
    /// [`Error::IncompleteDescription`] if it is not complete.
    pub fn finish(self) -> Result<NodeDescription, Error> {
        let Some(header) = self.header else {
            return Err(Error::IncompleteDescription {
                missing: "the Description message".to_owned(),
            });
        };
        let missing: Vec<String> = [
            (
                "named variables",
                self.variables.len(),
                header.named_variable_count,
            ),
            (
                "local events",
                self.local_events.len(),
                header.local_event_count,
            ),
            (
                "native functions",
                self.natives.len(),
                header.native_function_count,
            ),
        ]
        .into_iter()
        .filter(|&(_, got, want)| got < usize::from(want))
        .map(|(what, got, want)| format!("{got} of {want} {what}"))
        .collect();
        if !missing.is_empty() {
            return Err(Error::IncompleteDescription {
                missing: missing.join(", "),
            });
        }
        Ok(NodeDescription {
            header,
            variables: self.variables,
            local_events: self.local_events,
            natives: self.natives,
            user_variables_start: self.next_address,
        })
    }
}

fn check_room(have: usize, expected: u16, what: &'static str) -> Result<(), Error> {
    if have < usize::from(expected) {
        Ok(())
    } else {
        Err(Error::TooManyDescriptionParts { what, expected })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::message::NativeParameter;

    fn header(vars: u16, events: u16, natives: u16) -> Message {
        Message::Description(DescriptionHeader {
            name: "n".into(),
            protocol_version: 5,
            bytecode_size: 1534,
            stack_size: 32,
            variables_size: 586,
            named_variable_count: vars,
            local_event_count: events,
            native_function_count: natives,
        })
    }

    fn var(size: u16, name: &str) -> Message {
        Message::NamedVariableDescription {
            size,
            name: name.into(),
        }
    }

    fn event(name: &str) -> Message {
        Message::LocalEventDescription {
            name: name.into(),
            description: String::new(),
        }
    }

    fn native(name: &str) -> Message {
        Message::NativeFunctionDescription(NativeFunction {
            name: name.into(),
            description: String::new(),
            parameters: vec![NativeParameter {
                size: 1,
                name: "x".into(),
            }],
        })
    }

    #[test]
    fn interleaved_parts_and_ignored_messages() {
        let mut b = DescriptionBuilder::new();
        assert_eq!(b.push(&Message::Disconnected), Ok(BuildStatus::Ignored));
        assert_eq!(b.push(&header(2, 2, 1)), Ok(BuildStatus::NeedMore));
        assert_eq!(b.push(&event("e0")), Ok(BuildStatus::NeedMore));
        assert_eq!(b.push(&var(1, "_id")), Ok(BuildStatus::NeedMore));
        assert_eq!(
            b.push(&Message::NodePresent { version: 5 }),
            Ok(BuildStatus::Ignored)
        );
        assert_eq!(b.push(&native("f")), Ok(BuildStatus::NeedMore));
        assert_eq!(b.push(&var(32, "args")), Ok(BuildStatus::NeedMore));
        assert!(!b.is_complete());
        assert_eq!(b.push(&event("e1")), Ok(BuildStatus::Complete));
        assert!(b.is_complete());
        assert!(matches!(
            b.clone().push(&event("e2")),
            Err(Error::TooManyDescriptionParts {
                what: "local events",
                expected: 2
            })
        ));
        let d = b.finish().unwrap();
        assert_eq!(d.variable("_id"), Some((0, 1)));
        assert_eq!(d.variable("args"), Some((1, 32)));
        assert_eq!(d.variable("nope"), None);
        assert_eq!(d.user_variables_start(), 33);
        assert_eq!(d.local_event_index("e1"), Some(1));
        assert_eq!(d.local_event("e1"), Some(0xFFFD));
        assert_eq!(d.local_event("e0"), Some(LOCAL_EVENTS_START));
        assert_eq!(d.native("f"), Some(0));
        assert_eq!(d.native_function("f").unwrap().parameters.len(), 1);
        assert_eq!(d.native("g"), None);
    }

    #[test]
    fn empty_description_is_complete_at_once() {
        let mut b = DescriptionBuilder::new();
        assert_eq!(b.push(&header(0, 0, 0)), Ok(BuildStatus::Complete));
        let d = b.finish().unwrap();
        assert_eq!(d.user_variables_start(), 0);
        assert_eq!(d.name(), "n");
        assert_eq!(
            (d.bytecode_size(), d.stack_size(), d.variables_size()),
            (1534, 32, 586)
        );
    }

    #[test]
    fn errors() {
        let mut b = DescriptionBuilder::new();
        assert_eq!(
            b.push(&var(1, "a")),
            Err(Error::DescriptionNotStarted {
                kind: crate::kind::NAMED_VARIABLE_DESCRIPTION
            })
        );
        assert!(matches!(
            DescriptionBuilder::new().finish(),
            Err(Error::IncompleteDescription { .. })
        ));
        b.push(&header(3, 1, 0)).unwrap();
        b.push(&var(0xFFFF, "big")).unwrap();
        assert_eq!(
            b.push(&var(2, "over")),
            Err(Error::AddressOverflow {
                name: "over".into(),
                end: 0x10001
            })
        );
        assert_eq!(
            b.finish(),
            Err(Error::IncompleteDescription {
                missing: "1 of 3 named variables, 0 of 1 local events".into()
            })
        );
    }

    #[test]
    fn new_header_restarts() {
        let mut b = DescriptionBuilder::new();
        b.push(&header(1, 0, 0)).unwrap();
        b.push(&var(5, "a")).unwrap();
        assert_eq!(b.push(&header(1, 0, 0)), Ok(BuildStatus::NeedMore));
        assert_eq!(b.push(&var(2, "b")), Ok(BuildStatus::Complete));
        let d = b.finish().unwrap();
        assert_eq!(d.variable("a"), None);
        assert_eq!(d.variable("b"), Some((0, 2)));
    }

    #[test]
    fn from_messages() {
        let msgs = [header(1, 1, 1), var(4, "v"), event("e"), native("f")];
        let d = NodeDescription::from_messages(&msgs).unwrap();
        assert_eq!(d.user_variables_start(), 4);
        assert!(NodeDescription::from_messages(&msgs[..3]).is_err());
    }
}
