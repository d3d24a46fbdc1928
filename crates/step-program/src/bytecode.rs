//! A small assembler for the Aseba VM (protocol 5), so that programs can be uploaded (with
//! `hpl-robot`'s `Node::upload_bytecode`) without the Aseba compiler. It is written by hand
//! because no Rust crate assembles Aseba bytecode.
//!
//! The encodings, the event vector table and the gotchas follow
//! `shared/reference/aseba/BYTECODE.md` (sections 2–5, 7, 11 and 13):
//! - [`Instruction`] is one VM instruction; jump, branch and sub-call targets are [`Label`]s,
//!   resolved at assembly time (JUMP and CONDITIONAL_BRANCH displacements are relative to their
//!   own opcode word, SUB_CALL is absolute).
//! - [`Assembler`] collects event handlers ([`Assembler::event`]), instructions and labels, and
//!   [`Assembler::assemble`] (or [`Assembler::assemble_for`], which also checks the program
//!   against a node's description) yields a [`Program`]: the table `[2N+1, (id, address)*N]`
//!   followed by the code.
//! - The VM's when-flag reset walk starts at `4N+3` instead of `2N+1` (gotcha 1). If that word
//!   is not an instruction boundary, the walk would clear bit 9 of operands that look like a
//!   CONDITIONAL_BRANCH, so the assembler puts 1 or 2 never-executed filler words (`0x0000`)
//!   between the table and the code until `4N+3` is a boundary.
//! - Everything the playground would `abort()` on (gotcha 6) is refused: addresses outside the
//!   variable memory, jumps and branches outside the code, a program larger than the bytecode
//!   memory. The stack depth is *not* tracked.
//!
//! ```
//! use hpl_step_program::bytecode::{Assembler, BinaryOp, Instruction::*};
//!
//! // onevent motor: ticks = ticks + 1
//! let ticks = 74;
//! let mut asm = Assembler::new();
//! asm.event(0xFFF0)?;
//! asm.extend([Load(ticks), SmallImmediate(1), Binary(BinaryOp::Add), Store(ticks), Stop]);
//! let program = asm.assemble()?;
//! assert_eq!(program.words(), [3, 0xFFF0, 3, 0x304A, 0x1001, 0x8002, 0x404A, 0x0000]);
//! # Ok::<(), hpl_step_program::bytecode::AsmError>(())
//! ```

use std::collections::BTreeSet;

use hpl_aseba::NodeDescription;

/// The event id of `init` (`ASEBA_EVENT_INIT`): the code that runs first after Run.
pub const INIT_EVENT: u16 = 0xFFFF;

/// The largest payload of an EMIT, in words (one frame carries at most 516 bytes).
pub const MAX_EMIT_WORDS: u16 = 258;

/// What the assembler refuses.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum AsmError {
    /// A SMALL_IMMEDIATE outside −2048..=2047 (it is a signed 12-bit field).
    #[error("small immediate {0} is outside -2048..=2047")]
    SmallImmediateOutOfRange(i16),

    /// A 12-bit field (a variable address, an EMIT event id, a native id) that does not fit,
    /// or an address outside the node's memory.
    #[error("{what} {value} at word {at} is outside 0..{limit}")]
    OutOfRange {
        /// Which operand.
        what: &'static str,
        /// Its value (for a memory range, one past its last word).
        value: u32,
        /// The exclusive limit.
        limit: u32,
        /// The address of the instruction.
        at: usize,
    },

    /// A jump or branch displacement that does not fit its field.
    #[error("displacement {displacement} at word {at} does not fit the {bits}-bit field")]
    DisplacementOutOfRange {
        /// The address of the instruction.
        at: usize,
        /// The displacement asked for.
        displacement: i64,
        /// The field's width.
        bits: u32,
    },

    /// A JUMP to itself: `JUMP 0` loops until the event is killed.
    #[error("JUMP at word {at} jumps to itself")]
    JumpToSelf {
        /// The address of the instruction.
        at: usize,
    },

    /// A jump, branch or sub-call target outside the code (the VM asserts).
    #[error("target {target} of the instruction at word {at} is outside the code {start}..{end}")]
    TargetOutsideCode {
        /// The address of the instruction.
        at: usize,
        /// The target's address.
        target: usize,
        /// The first code word.
        start: usize,
        /// One past the last code word.
        end: usize,
    },

    /// A label used by an instruction but never bound.
    #[error("label {0:?} is used but never bound")]
    UndefinedLabel(Label),

    /// A label bound twice.
    #[error("label {0:?} is bound twice")]
    DuplicateLabel(Label),

    /// A label that another assembler made.
    #[error("label {0:?} does not belong to this assembler")]
    ForeignLabel(Label),

    /// Two handlers for the same event id.
    #[error("event {0:#06x} has two handlers")]
    DuplicateEvent(u16),

    /// An event handler with no code after it.
    #[error("the handler of event {0:#06x} has no code")]
    EmptyHandler(u16),

    /// An EMIT payload larger than one frame.
    #[error("EMIT of {size} words at word {at}: at most {MAX_EMIT_WORDS} fit in a frame")]
    EmitTooLarge {
        /// The address of the instruction.
        at: usize,
        /// The payload size asked for.
        size: u16,
    },

    /// The program does not fit the node's bytecode memory.
    #[error("program of {len} words does not fit the {max} words of bytecode memory")]
    TooLong {
        /// The program's length.
        len: usize,
        /// The bytecode memory's size.
        max: usize,
    },
}

/// Binary operator codes, shared by BINARY_ARITHMETIC and CONDITIONAL_BRANCH (BYTECODE.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u16)]
pub enum BinaryOp {
    /// `<<`
    Shl = 0,
    /// `>>` (arithmetic)
    Shr = 1,
    /// `+`
    Add = 2,
    /// `-`
    Sub = 3,
    /// `*`
    Mul = 4,
    /// `/` (truncates toward zero)
    Div = 5,
    /// `%` (sign of the dividend)
    Mod = 6,
    /// `|`
    BitOr = 7,
    /// `^`
    BitXor = 8,
    /// `&`
    BitAnd = 9,
    /// `==`
    Eq = 10,
    /// `!=`
    Ne = 11,
    /// `>`
    Gt = 12,
    /// `>=`
    Ge = 13,
    /// `<`
    Lt = 14,
    /// `<=`
    Le = 15,
    /// logical `or` (0/1)
    Or = 16,
    /// logical `and` (0/1)
    And = 17,
}

impl BinaryOp {
    /// All operators, in code order.
    pub const ALL: [BinaryOp; 18] = [
        Self::Shl,
        Self::Shr,
        Self::Add,
        Self::Sub,
        Self::Mul,
        Self::Div,
        Self::Mod,
        Self::BitOr,
        Self::BitXor,
        Self::BitAnd,
        Self::Eq,
        Self::Ne,
        Self::Gt,
        Self::Ge,
        Self::Lt,
        Self::Le,
        Self::Or,
        Self::And,
    ];

    /// The operator code (`word & 0xFF`).
    pub fn code(self) -> u16 {
        self as u16
    }
}

/// Unary operator codes of UNARY_ARITHMETIC (BYTECODE.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u16)]
pub enum UnaryOp {
    /// `-a`
    Neg = 0,
    /// `abs(a)`
    Abs = 1,
    /// `~a`
    BitNot = 2,
}

impl UnaryOp {
    /// The operator code (`word & 0xFF`).
    pub fn code(self) -> u16 {
        self as u16
    }
}

/// A jump target, made by [`Assembler::label`] and placed by [`Assembler::bind`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Label {
    owner: u64,
    index: usize,
}

/// One VM instruction (BYTECODE.md §3). Operand ranges are checked at assembly time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Instruction {
    /// `0x0000`: end the event (or fill).
    Stop,
    /// `0x1000 | v`: push a signed 12-bit value, −2048..=2047.
    SmallImmediate(i16),
    /// `0x2000, v`: push any value.
    LargeImmediate(i16),
    /// `0x3000 | addr`: push `var[addr]`.
    Load(u16),
    /// `0x4000 | addr`: pop into `var[addr]`.
    Store(u16),
    /// `0x5000 | base, size`: pop an index `i`, push `var[base + i]` (bounds-checked by the VM).
    LoadIndirect {
        /// The array's address.
        base: u16,
        /// The array's size.
        size: u16,
    },
    /// `0x6000 | base, size`: pop the index (top), then the value: `var[base + i] = value`.
    StoreIndirect {
        /// The array's address.
        base: u16,
        /// The array's size.
        size: u16,
    },
    /// `0x7000 | op`: `a → op(a)`.
    Unary(UnaryOp),
    /// `0x8000 | op`: `a b → a op b` (`b` on top).
    Binary(BinaryOp),
    /// `0x9000 | d`: jump to the label (signed 12-bit displacement from this word, never 0).
    Jump(Label),
    /// `0x9001`: a no-op (`JUMP +1`).
    Nop,
    /// `0xA000 | [when 0x100] | op, d`: pop `b` then `a`; if `a op b` is **false** (or, with
    /// `when`, was already true last time) jump to `target`, else fall through. Bit 9
    /// (was-true) is always assembled as 0.
    Branch {
        /// The comparison.
        op: BinaryOp,
        /// Edge-triggered `when` instead of `if`.
        when: bool,
        /// Where to go when the condition is false.
        target: Label,
    },
    /// `0xB000 | event, addr, size`: send user event `event` (< 4096) with `var[addr..addr+size]`.
    Emit {
        /// The global event id.
        event: u16,
        /// The payload's address.
        addr: u16,
        /// The payload's size in words.
        size: u16,
    },
    /// `0xC000 | id`: call native `id`; it pops its own arguments (variable addresses).
    NativeCall(u16),
    /// `0xD000 | dest`: push the return address and jump to the absolute address of the label.
    SubCall(Label),
    /// `0xE000`: return from a subroutine.
    SubRet,
}

impl Instruction {
    /// The instruction's size in words (BYTECODE.md §3, `getWordSize`).
    pub fn size(&self) -> usize {
        match self {
            Instruction::LargeImmediate(_)
            | Instruction::LoadIndirect { .. }
            | Instruction::StoreIndirect { .. }
            | Instruction::Branch { .. } => 2,
            Instruction::Emit { .. } => 3,
            _ => 1,
        }
    }

    /// The labels the instruction refers to.
    fn label(&self) -> Option<Label> {
        match *self {
            Instruction::Jump(l) | Instruction::SubCall(l) => Some(l),
            Instruction::Branch { target, .. } => Some(target),
            _ => None,
        }
    }

    /// Encodes the instruction at address `at`, with `target` the resolved address of its
    /// label (if it has one).
    fn encode(&self, at: usize, target: usize, out: &mut Vec<u16>) -> Result<(), AsmError> {
        let field12 = |what: &'static str, value: u16| {
            if value < 0x1000 {
                Ok(value)
            } else {
                Err(AsmError::OutOfRange {
                    what,
                    value: value.into(),
                    limit: 0x1000,
                    at,
                })
            }
        };
        let displacement = target as i64 - at as i64;
        match *self {
            Instruction::Stop => out.push(0x0000),
            Instruction::SmallImmediate(v) => {
                if !(-2048..=2047).contains(&v) {
                    return Err(AsmError::SmallImmediateOutOfRange(v));
                }
                out.push(0x1000 | (v as u16 & 0x0FFF));
            }
            Instruction::LargeImmediate(v) => out.extend([0x2000, v as u16]),
            Instruction::Load(a) => out.push(0x3000 | field12("LOAD address", a)?),
            Instruction::Store(a) => out.push(0x4000 | field12("STORE address", a)?),
            Instruction::LoadIndirect { base, size } => {
                out.extend([0x5000 | field12("LOAD_INDIRECT base", base)?, size]);
            }
            Instruction::StoreIndirect { base, size } => {
                out.extend([0x6000 | field12("STORE_INDIRECT base", base)?, size]);
            }
            Instruction::Unary(op) => out.push(0x7000 | op.code()),
            Instruction::Binary(op) => out.push(0x8000 | op.code()),
            Instruction::Jump(_) => {
                if displacement == 0 {
                    return Err(AsmError::JumpToSelf { at });
                }
                if !(-2048..=2047).contains(&displacement) {
                    return Err(AsmError::DisplacementOutOfRange {
                        at,
                        displacement,
                        bits: 12,
                    });
                }
                out.push(0x9000 | (displacement as u16 & 0x0FFF));
            }
            Instruction::Nop => out.push(0x9001),
            Instruction::Branch { op, when, .. } => {
                if !(i64::from(i16::MIN)..=i64::from(i16::MAX)).contains(&displacement) {
                    return Err(AsmError::DisplacementOutOfRange {
                        at,
                        displacement,
                        bits: 16,
                    });
                }
                let when = if when { 0x0100 } else { 0 };
                out.extend([0xA000 | when | op.code(), displacement as i16 as u16]);
            }
            Instruction::Emit { event, addr, size } => {
                if size > MAX_EMIT_WORDS {
                    return Err(AsmError::EmitTooLarge { at, size });
                }
                out.extend([0xB000 | field12("EMIT event id", event)?, addr, size]);
            }
            Instruction::NativeCall(id) => out.push(0xC000 | field12("native id", id)?),
            Instruction::SubCall(_) => {
                let dest = u16::try_from(target).unwrap_or(u16::MAX);
                out.push(0xD000 | field12("SUB_CALL target", dest)?);
            }
            Instruction::SubRet => out.push(0xE000),
        }
        Ok(())
    }
}

/// The node's memory sizes a program is checked against ([`Assembler::assemble_for`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Bytecode memory, in words.
    pub bytecode_size: u16,
    /// Variable memory, in words.
    pub variables_size: u16,
    /// Number of native functions.
    pub natives: u16,
}

impl Limits {
    /// The sizes in a node's description.
    pub fn from_description(d: &NodeDescription) -> Self {
        Limits {
            bytecode_size: d.bytecode_size(),
            variables_size: d.variables_size(),
            natives: u16::try_from(d.natives().len()).unwrap_or(u16::MAX),
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Item {
    Instruction(Instruction),
    Bind(Label),
    Event(u16),
}

/// Builds a program: event handlers, instructions, labels. See the [module](self) docs.
#[derive(Debug, Clone)]
pub struct Assembler {
    id: u64,
    labels: usize,
    items: Vec<Item>,
}

impl Default for Assembler {
    fn default() -> Self {
        Self::new()
    }
}

impl Assembler {
    /// An empty program.
    pub fn new() -> Self {
        use std::sync::atomic::{AtomicU64, Ordering};
        static NEXT: AtomicU64 = AtomicU64::new(0);
        Assembler {
            id: NEXT.fetch_add(1, Ordering::Relaxed),
            labels: 0,
            items: Vec::new(),
        }
    }

    /// Starts the handler of event `id` here ([`INIT_EVENT`], a local event's
    /// `0xFFFE - index`, or a global event's number). The handler runs until a `Stop`.
    ///
    /// # Errors
    /// [`AsmError::DuplicateEvent`] if `id` already has a handler.
    pub fn event(&mut self, id: u16) -> Result<&mut Self, AsmError> {
        if self
            .items
            .iter()
            .any(|i| matches!(i, Item::Event(e) if *e == id))
        {
            return Err(AsmError::DuplicateEvent(id));
        }
        self.items.push(Item::Event(id));
        Ok(self)
    }

    /// A new, unbound label.
    pub fn label(&mut self) -> Label {
        self.labels += 1;
        Label {
            owner: self.id,
            index: self.labels - 1,
        }
    }

    /// Places `label` at the next instruction.
    ///
    /// # Errors
    /// [`AsmError::DuplicateLabel`] if it is already bound, [`AsmError::ForeignLabel`] if
    /// another assembler made it.
    pub fn bind(&mut self, label: Label) -> Result<&mut Self, AsmError> {
        self.check_label(label)?;
        if self
            .items
            .iter()
            .any(|i| matches!(i, Item::Bind(l) if *l == label))
        {
            return Err(AsmError::DuplicateLabel(label));
        }
        self.items.push(Item::Bind(label));
        Ok(self)
    }

    /// Appends one instruction.
    pub fn push(&mut self, instruction: Instruction) -> &mut Self {
        self.items.push(Item::Instruction(instruction));
        self
    }

    /// Appends instructions.
    pub fn extend(&mut self, instructions: impl IntoIterator<Item = Instruction>) -> &mut Self {
        for i in instructions {
            self.push(i);
        }
        self
    }

    /// Pushes the constant `v` as the Aseba compiler does: SMALL_IMMEDIATE for −2047..=2047,
    /// LARGE_IMMEDIATE otherwise (so −2048 is LARGE).
    pub fn constant(&mut self, v: i16) -> &mut Self {
        if (-2047..=2047).contains(&v) {
            self.push(Instruction::SmallImmediate(v))
        } else {
            self.push(Instruction::LargeImmediate(v))
        }
    }

    /// `var[addr] = v`.
    pub fn set(&mut self, addr: u16, v: i16) -> &mut Self {
        self.constant(v).push(Instruction::Store(addr))
    }

    /// Calls native `id` as the compiler does (BYTECODE.md §6): pushes the template sizes in
    /// reverse order, then the argument *addresses*, last argument first, then NATIVE_CALL.
    /// Constant arguments must be stored into scratch variables first.
    pub fn call_native(
        &mut self,
        id: u16,
        template_sizes: &[i16],
        arg_addresses: &[u16],
    ) -> &mut Self {
        for &s in template_sizes.iter().rev() {
            self.constant(s);
        }
        for &a in arg_addresses.iter().rev() {
            self.constant(a as i16);
        }
        self.push(Instruction::NativeCall(id))
    }

    fn check_label(&self, label: Label) -> Result<(), AsmError> {
        if label.owner == self.id && label.index < self.labels {
            Ok(())
        } else {
            Err(AsmError::ForeignLabel(label))
        }
    }

    /// Assembles with only the encoding's own limits (12-bit fields, 16-bit branch offsets).
    ///
    /// # Errors
    /// Any [`AsmError`] the instructions or labels call for.
    pub fn assemble(&self) -> Result<Program, AsmError> {
        self.assemble_with(None)
    }

    /// Assembles and checks the program against the node: it fits the bytecode memory, every
    /// address (LOAD, STORE, indirect arrays, EMIT payload) lies in the variable memory, and
    /// every native id exists.
    ///
    /// # Errors
    /// Any [`AsmError`].
    pub fn assemble_for(&self, d: &NodeDescription) -> Result<Program, AsmError> {
        self.assemble_with(Some(Limits::from_description(d)))
    }

    /// Assembles, checking against `limits` when given.
    ///
    /// # Errors
    /// Any [`AsmError`].
    pub fn assemble_with(&self, limits: Option<Limits>) -> Result<Program, AsmError> {
        let events: Vec<u16> = self
            .items
            .iter()
            .filter_map(|i| match i {
                Item::Event(e) => Some(*e),
                _ => None,
            })
            .collect();
        let table = 2 * events.len() + 1;
        let walk_start = 2 * table + 1;
        // Gotcha 1: find the filler count k that puts an instruction boundary at 4N+3.
        let mut layout = None;
        for k in 0..=2 {
            let l = self.layout(table + k)?;
            if walk_start >= l.end || l.boundaries.contains(&walk_start) {
                layout = Some((k, l));
                break;
            }
        }
        // Some k in 0..=2 always works: no instruction is longer than 3 words.
        let (padding, layout) = layout.expect("an aligned layout for k in 0..=2");
        let mut words = Vec::with_capacity(layout.end);
        words.push(table as u16);
        for (e, &addr) in events.iter().zip(&layout.events) {
            words.extend([*e, addr as u16]);
        }
        words.resize(table + padding, 0x0000);
        let code = table + padding..layout.end;
        for (at, instruction) in &layout.instructions {
            let target = match instruction.label() {
                None => 0,
                Some(l) => {
                    self.check_label(l)?;
                    let t = layout.labels[l.index].ok_or(AsmError::UndefinedLabel(l))?;
                    if !code.contains(&t) {
                        return Err(AsmError::TargetOutsideCode {
                            at: *at,
                            target: t,
                            start: code.start,
                            end: code.end,
                        });
                    }
                    t
                }
            };
            instruction.encode(*at, target, &mut words)?;
            if let Some(limits) = limits {
                check_limits(instruction, *at, &limits)?;
            }
        }
        debug_assert_eq!(words.len(), layout.end);
        if let Some(limits) = limits
            && words.len() > usize::from(limits.bytecode_size)
        {
            return Err(AsmError::TooLong {
                len: words.len(),
                max: limits.bytecode_size.into(),
            });
        }
        if words.len() > usize::from(u16::MAX) {
            return Err(AsmError::TooLong {
                len: words.len(),
                max: u16::MAX.into(),
            });
        }
        let labels = layout.labels;
        Ok(Program {
            words,
            padding,
            labels,
            owner: self.id,
        })
    }

    fn layout(&self, start: usize) -> Result<Layout, AsmError> {
        let mut l = Layout {
            labels: vec![None; self.labels],
            events: Vec::new(),
            instructions: Vec::new(),
            boundaries: BTreeSet::new(),
            end: start,
        };
        let mut pending_event = None;
        for item in &self.items {
            match *item {
                Item::Event(e) => {
                    if let Some(e) = pending_event {
                        return Err(AsmError::EmptyHandler(e));
                    }
                    pending_event = Some(e);
                    l.events.push(l.end);
                }
                Item::Bind(label) => l.labels[label.index] = Some(l.end),
                Item::Instruction(i) => {
                    pending_event = None;
                    l.boundaries.insert(l.end);
                    l.instructions.push((l.end, i));
                    l.end += i.size();
                }
            }
        }
        if let Some(e) = pending_event {
            return Err(AsmError::EmptyHandler(e));
        }
        // The filler words are 1-word STOPs: boundaries too.
        l.boundaries.extend(1..start);
        Ok(l)
    }
}

fn check_limits(i: &Instruction, at: usize, limits: &Limits) -> Result<(), AsmError> {
    let vars = u32::from(limits.variables_size);
    let range = |what, start: u16, size: u16| {
        let end = u32::from(start) + u32::from(size);
        if end > vars || u32::from(start) >= vars {
            Err(AsmError::OutOfRange {
                what,
                value: end.max(u32::from(start) + 1),
                limit: vars + 1,
                at,
            })
        } else {
            Ok(())
        }
    };
    match *i {
        Instruction::Load(a) => range("LOAD address", a, 1),
        Instruction::Store(a) => range("STORE address", a, 1),
        Instruction::LoadIndirect { base, size } => range("LOAD_INDIRECT array end", base, size),
        Instruction::StoreIndirect { base, size } => range("STORE_INDIRECT array end", base, size),
        Instruction::Emit { addr, size, .. } => range("EMIT payload end", addr, size),
        Instruction::NativeCall(id) if id >= limits.natives => Err(AsmError::OutOfRange {
            what: "native id",
            value: id.into(),
            limit: limits.natives.into(),
            at,
        }),
        _ => Ok(()),
    }
}

struct Layout {
    labels: Vec<Option<usize>>,
    events: Vec<usize>,
    instructions: Vec<(usize, Instruction)>,
    boundaries: BTreeSet<usize>,
    end: usize,
}

/// An assembled program: the event vector table followed by the code.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Program {
    words: Vec<u16>,
    padding: usize,
    labels: Vec<Option<usize>>,
    owner: u64,
}

impl Program {
    /// The words, ready for `hpl-robot`'s `Node::upload_bytecode`.
    pub fn words(&self) -> &[u16] {
        &self.words
    }

    /// The words, by value.
    pub fn into_words(self) -> Vec<u16> {
        self.words
    }

    /// The number of filler words put between the table and the code (0, 1 or 2) to keep the
    /// VM's when-flag walk aligned (BYTECODE.md gotcha 1).
    pub fn padding(&self) -> usize {
        self.padding
    }

    /// The address of the handler of event `id`, as the VM finds it (first match in the table).
    pub fn event_address(&self, id: u16) -> Option<u16> {
        let table = usize::from(*self.words.first()?);
        self.words
            .get(1..table)?
            .chunks_exact(2)
            .find(|c| c[0] == id)
            .map(|c| c[1])
    }

    /// The address a label was bound to.
    pub fn label_address(&self, label: Label) -> Option<usize> {
        if label.owner != self.owner {
            return None;
        }
        self.labels.get(label.index).copied().flatten()
    }
}

/// Replays the VM's when-flag reset walk (`AsebaVMResetWhenFlags`, BYTECODE.md gotcha 1) over
/// `words` and returns the addresses it treats as CONDITIONAL_BRANCH opcodes (whose bit 9 it
/// clears). The walk starts at `2 * words[0] + 1` and steps by the size that each word's opcode
/// implies.
pub fn when_walk_hits(words: &[u16]) -> Vec<usize> {
    let Some(&first) = words.first() else {
        return Vec::new();
    };
    let mut pc = 2 * usize::from(first) + 1;
    let mut hits = Vec::new();
    while pc < words.len() {
        let size = match words[pc] >> 12 {
            0x2 | 0x5 | 0x6 | 0xA => 2,
            0xB => 3,
            _ => 1,
        };
        if words[pc] >> 12 == 0xA {
            hits.push(pc);
        }
        pc += size;
    }
    hits
}

#[cfg(test)]
mod tests {
    use super::Instruction::*;
    use super::*;
    use hpl_robot_testkit::worked_example::{COUNT, DONE, WORKED_EXAMPLE};

    fn one(i: Instruction) -> Vec<u16> {
        let mut out = Vec::new();
        i.encode(0, 0, &mut out).unwrap();
        out
    }

    fn thymio() -> Limits {
        Limits {
            bytecode_size: 1534,
            variables_size: 586,
            natives: 52,
        }
    }

    #[test]
    fn encodes_each_instruction_as_in_the_tables() {
        assert_eq!(one(Stop), [0x0000]);
        assert_eq!(one(SmallImmediate(0)), [0x1000]);
        assert_eq!(one(SmallImmediate(1)), [0x1001]);
        assert_eq!(one(SmallImmediate(-1)), [0x1FFF]);
        assert_eq!(one(SmallImmediate(2047)), [0x17FF]);
        assert_eq!(one(SmallImmediate(-2048)), [0x1800]);
        assert_eq!(one(LargeImmediate(30000)), [0x2000, 30000]);
        assert_eq!(one(LargeImmediate(-24064)), [0x2000, 0xA200]);
        assert_eq!(one(Load(74)), [0x304A]);
        assert_eq!(one(Store(583)), [0x4247]);
        assert_eq!(one(Load(4095)), [0x3FFF]);
        assert_eq!(one(LoadIndirect { base: 76, size: 3 }), [0x504C, 3]);
        assert_eq!(one(StoreIndirect { base: 76, size: 3 }), [0x604C, 3]);
        assert_eq!(one(Unary(UnaryOp::Neg)), [0x7000]);
        assert_eq!(one(Unary(UnaryOp::Abs)), [0x7001]);
        assert_eq!(one(Unary(UnaryOp::BitNot)), [0x7002]);
        for (code, op) in BinaryOp::ALL.iter().enumerate() {
            assert_eq!(one(Binary(*op)), [0x8000 | code as u16]);
        }
        assert_eq!(one(Binary(BinaryOp::Sub)), [0x8003]);
        assert_eq!(one(Nop), [0x9001]);
        // test B: emit ping [x, v] → b000 0248 0002
        assert_eq!(
            one(Emit {
                event: 0,
                addr: 0x248,
                size: 2
            }),
            [0xB000, 0x0248, 0x0002]
        );
        assert_eq!(one(NativeCall(35)), [0xC023]);
        assert_eq!(one(SubRet), [0xE000]);
        for i in [
            LargeImmediate(1),
            LoadIndirect { base: 0, size: 1 },
            StoreIndirect { base: 0, size: 1 },
            Emit {
                event: 0,
                addr: 0,
                size: 1,
            },
            Stop,
            Binary(BinaryOp::Add),
        ] {
            assert_eq!(one(i).len(), i.size(), "{i:?}");
        }
    }

    #[test]
    fn refuses_operands_that_do_not_fit() {
        let mut out = Vec::new();
        assert_eq!(
            SmallImmediate(2048).encode(0, 0, &mut out),
            Err(AsmError::SmallImmediateOutOfRange(2048))
        );
        assert!(SmallImmediate(-2049).encode(0, 0, &mut out).is_err());
        assert!(matches!(
            Load(4096).encode(0, 0, &mut out),
            Err(AsmError::OutOfRange { limit: 4096, .. })
        ));
        assert!(Store(0x1000).encode(0, 0, &mut out).is_err());
        assert!(
            LoadIndirect {
                base: 4096,
                size: 1
            }
            .encode(0, 0, &mut out)
            .is_err()
        );
        assert!(NativeCall(4096).encode(0, 0, &mut out).is_err());
        assert!(
            Emit {
                event: 4096,
                addr: 0,
                size: 1
            }
            .encode(0, 0, &mut out)
            .is_err()
        );
        assert_eq!(
            Emit {
                event: 1,
                addr: 0,
                size: 259
            }
            .encode(7, 0, &mut out),
            Err(AsmError::EmitTooLarge { at: 7, size: 259 })
        );
        assert!(out.is_empty());
    }

    #[test]
    fn constant_follows_the_compiler() {
        let mut a = Assembler::new();
        a.event(INIT_EVENT).unwrap();
        a.constant(2047)
            .constant(-2047)
            .constant(-2048)
            .constant(2048);
        a.push(Stop);
        let p = a.assemble().unwrap();
        assert_eq!(
            &p.words()[3..],
            [0x17FF, 0x1801, 0x2000, 0xF800, 0x2000, 0x0800, 0x0000]
        );
    }

    /// BYTECODE.md section 10 (test A): 43 words, identical to the compiler's output.
    #[test]
    fn reproduces_the_worked_example_word_for_word() {
        let (count, done, left, right) = (COUNT, DONE, 57, 58);
        let leds_top = 35;
        let mut a = Assembler::new();
        let end = a.label();
        a.event(0xFFF0).unwrap();
        a.extend([Load(count), SmallImmediate(0)]);
        a.push(Branch {
            op: BinaryOp::Gt,
            when: false,
            target: end,
        });
        a.extend([
            Load(count),
            SmallImmediate(1),
            Binary(BinaryOp::Sub),
            Store(count),
        ]);
        a.extend([Load(count), SmallImmediate(0)]);
        a.push(Branch {
            op: BinaryOp::Eq,
            when: false,
            target: end,
        });
        a.set(left, 0).set(right, 0).set(done, 1);
        // call leds.top(0, 32, 0): constants in temporaries 583..585, blue first.
        a.set(583, 0).constant(583).set(584, 32).constant(584);
        a.set(585, 0).constant(585).push(NativeCall(leds_top));
        a.bind(end).unwrap().push(Stop);
        a.event(INIT_EVENT).unwrap();
        a.set(count, 166)
            .set(done, 0)
            .set(left, 200)
            .set(right, 200)
            .push(Stop);
        let p = a.assemble_with(Some(thymio())).unwrap();
        assert_eq!(p.words(), WORKED_EXAMPLE);
        assert_eq!(p.padding(), 0);
        assert_eq!(p.event_address(0xFFF0), Some(5));
        assert_eq!(p.event_address(INIT_EVENT), Some(34));
        assert_eq!(p.label_address(end), Some(33));
        // The walk starts at 4N+3 = 11: it resets the branch at 15, not the one at 7.
        assert_eq!(when_walk_hits(p.words()), [15]);
    }

    /// The section-9 frame of test A carries the same words.
    #[test]
    fn worked_example_matches_the_sniffed_frame() {
        let frame = "0500 f0ff 0500 ffff 2200 4a30 0010 0ca0 1a00 4a30 0110 0380 4a40 4a30 0010 \
                     0aa0 1200 0010 3940 0010 3a40 0110 4b40 0010 4742 4712 2010 4842 4812 0010 \
                     4942 4912 23c0 0000 a610 4a40 0010 4b40 c810 3940 c810 3a40 0000";
        let words: Vec<u16> = frame
            .split_whitespace()
            .map(|w| u16::from_str_radix(&format!("{}{}", &w[2..], &w[..2]), 16).unwrap())
            .collect();
        assert_eq!(words, WORKED_EXAMPLE);
    }

    /// BYTECODE.md §6: `call math.muldiv(md, a, b, c)` (one template, scalars at 0x54..0x57).
    #[test]
    fn native_call_pushes_templates_then_addresses_last_first() {
        let mut a = Assembler::new();
        a.event(INIT_EVENT).unwrap();
        a.call_native(14, &[1], &[0x54, 0x55, 0x56, 0x57])
            .push(Stop);
        let p = a.assemble().unwrap();
        assert_eq!(
            &p.words()[3..],
            [0x1001, 0x1057, 0x1056, 0x1055, 0x1054, 0xC00E, 0x0000]
        );
    }

    #[test]
    fn branches_and_jumps_are_relative_to_their_own_word() {
        // if/else and while templates of BYTECODE.md §5.
        let mut a = Assembler::new();
        let (top, out, els, end) = (a.label(), a.label(), a.label(), a.label());
        a.event(INIT_EVENT).unwrap();
        a.bind(top).unwrap();
        a.extend([Load(80), SmallImmediate(5)]); // 3, 4
        a.push(Branch {
            op: BinaryOp::Lt,
            when: false,
            target: out,
        }); // 5
        a.extend([
            Load(80),
            SmallImmediate(1),
            Binary(BinaryOp::Add),
            Store(80),
        ]); // 7..=10
        a.push(Jump(top)); // 11
        a.bind(out).unwrap();
        a.extend([Load(80), SmallImmediate(5)]); // 12, 13
        a.push(Branch {
            op: BinaryOp::Ge,
            when: true,
            target: els,
        }); // 14
        a.push(Jump(end)); // 16
        a.bind(els).unwrap().push(Nop); // 17
        a.bind(end).unwrap().push(Stop); // 18
        let w = a.assemble().unwrap().into_words();
        assert_eq!(&w[5..7], [0xA00E, 7]);
        assert_eq!(w[11], 0x9FF8); // JUMP -8
        assert_eq!(&w[14..16], [0xA10D, 3]); // WHEN, bit 9 clear
        assert_eq!(w[16], 0x9002);
    }

    #[test]
    fn sub_call_is_absolute() {
        let mut a = Assembler::new();
        let sub = a.label();
        a.event(INIT_EVENT).unwrap();
        a.extend([SubCall(sub), SubCall(sub), Stop]);
        a.bind(sub).unwrap();
        a.extend([
            Load(90),
            SmallImmediate(2),
            Binary(BinaryOp::Add),
            Store(90),
            SubRet,
        ]);
        let p = a.assemble().unwrap();
        assert_eq!(&p.words()[3..6], [0xD006, 0xD006, 0x0000]);
        assert_eq!(p.words()[10], 0xE000);
    }

    #[test]
    fn label_errors() {
        let mut a = Assembler::new();
        let l = a.label();
        a.event(INIT_EVENT).unwrap().push(Jump(l)).push(Stop);
        assert_eq!(a.assemble(), Err(AsmError::UndefinedLabel(l)));
        a.bind(l).unwrap();
        assert_eq!(a.bind(l).err(), Some(AsmError::DuplicateLabel(l)));
        a.push(Stop);
        assert!(a.assemble().is_ok());

        let mut other = Assembler::new();
        let foreign = other.label();
        assert_eq!(a.bind(foreign).err(), Some(AsmError::ForeignLabel(foreign)));
        a.push(Jump(foreign));
        assert_eq!(a.assemble(), Err(AsmError::ForeignLabel(foreign)));
    }

    #[test]
    fn event_errors() {
        let mut a = Assembler::new();
        a.event(0xFFF0).unwrap();
        assert_eq!(
            a.event(0xFFF0).err(),
            Some(AsmError::DuplicateEvent(0xFFF0))
        );
        assert_eq!(a.assemble(), Err(AsmError::EmptyHandler(0xFFF0)));
        assert_eq!(Assembler::new().assemble().unwrap().words(), [1]);
    }

    #[test]
    fn jump_errors() {
        // JUMP 0 (to itself)
        let mut a = Assembler::new();
        let l = a.label();
        a.event(INIT_EVENT).unwrap().bind(l).unwrap().push(Jump(l));
        assert_eq!(a.assemble(), Err(AsmError::JumpToSelf { at: 3 }));

        // Gotcha 6: a target outside the code (past the end, or before the table's end).
        let mut a = Assembler::new();
        let l = a.label();
        a.event(INIT_EVENT).unwrap().push(Jump(l)).bind(l).unwrap();
        assert!(matches!(
            a.assemble(),
            Err(AsmError::TargetOutsideCode {
                at: 3,
                target: 4,
                start: 3,
                end: 4
            })
        ));
        let mut a = Assembler::new();
        let l = a.label();
        a.bind(l)
            .unwrap()
            .event(INIT_EVENT)
            .unwrap()
            .push(SubCall(l));
        // The label is bound at the code's first word: fine.
        assert!(a.assemble().is_ok());

        // 12-bit JUMP displacement: +2047 and -2048 fit, +2048 and -2049 do not.
        let forward = |nops| {
            let mut a = Assembler::new();
            let fwd = a.label();
            a.event(INIT_EVENT).unwrap().push(Jump(fwd));
            a.extend(std::iter::repeat_n(Nop, nops));
            a.bind(fwd).unwrap().push(Stop);
            a.assemble()
        };
        assert_eq!(forward(2046).unwrap().words()[3], 0x97FF);
        assert!(matches!(
            forward(2047),
            Err(AsmError::DisplacementOutOfRange {
                at: 3,
                displacement: 2048,
                bits: 12
            })
        ));
        let backward = |nops| {
            let mut a = Assembler::new();
            let back = a.label();
            a.event(INIT_EVENT).unwrap().bind(back).unwrap();
            a.extend(std::iter::repeat_n(Nop, nops)).push(Jump(back));
            a.assemble()
        };
        assert_eq!(backward(2048).unwrap().words()[2051], 0x9800);
        assert!(matches!(
            backward(2049),
            Err(AsmError::DisplacementOutOfRange {
                displacement: -2049,
                bits: 12,
                ..
            })
        ));
        // ... and a SUB_CALL beyond 4095
        let mut a = Assembler::new();
        let sub = a.label();
        a.event(INIT_EVENT).unwrap().push(SubCall(sub));
        a.extend(std::iter::repeat_n(Nop, 4100));
        a.bind(sub).unwrap().push(SubRet);
        assert!(matches!(
            a.assemble(),
            Err(AsmError::OutOfRange {
                what: "SUB_CALL target",
                ..
            })
        ));
    }

    /// Gotcha 6: what the playground aborts on is refused against the node's sizes.
    #[test]
    fn checks_against_the_node() {
        let prog = |i: Instruction| {
            let mut a = Assembler::new();
            a.event(INIT_EVENT).unwrap().push(i).push(Stop);
            a.assemble_with(Some(thymio()))
        };
        assert!(prog(Store(585)).is_ok());
        assert!(matches!(prog(Store(586)), Err(AsmError::OutOfRange { .. })));
        // BYTECODE.md's crash test: STORE 4000 aborts the playground.
        assert!(prog(Store(4000)).is_err());
        assert!(prog(Load(586)).is_err());
        assert!(prog(LoadIndirect { base: 583, size: 3 }).is_ok());
        assert!(prog(StoreIndirect { base: 583, size: 4 }).is_err());
        assert!(
            prog(Emit {
                event: 0,
                addr: 584,
                size: 3
            })
            .is_err()
        );
        assert!(prog(NativeCall(51)).is_ok());
        assert!(prog(NativeCall(52)).is_err());
        // The bytecode memory
        let mut a = Assembler::new();
        a.event(INIT_EVENT).unwrap();
        a.extend(std::iter::repeat_n(Nop, 1530)).push(Stop);
        assert_eq!(a.assemble_with(Some(thymio())).unwrap().words().len(), 1534);
        a.push(Stop);
        assert_eq!(
            a.assemble_with(Some(thymio())),
            Err(AsmError::TooLong {
                len: 1535,
                max: 1534
            })
        );
    }

    /// Gotcha 1, test C: `p = -p; a = -24064` in init only puts the LARGE_IMMEDIATE's operand
    /// 0xA200 at 4N+3 = 7, where the walk would clear its bit 9; one filler word fixes it.
    #[test]
    fn keeps_the_when_walk_aligned() {
        let (p, a_var) = (74, 75);
        let mut a = Assembler::new();
        a.event(INIT_EVENT).unwrap();
        a.extend([Load(p), Unary(UnaryOp::Neg), Store(p)]);
        a.constant(-24064).push(Store(a_var)).push(Stop);
        let program = a.assemble().unwrap();
        // Without the fix: the compiler's words, where the walk hits the operand.
        let naive = [
            3, 0xFFFF, 3, 0x304A, 0x7000, 0x404A, 0x2000, 0xA200, 0x404B, 0x0000,
        ];
        assert_eq!(when_walk_hits(&naive), [7]);
        assert_eq!(program.padding(), 1);
        assert_eq!(
            program.words(),
            [
                3, 0xFFFF, 4, 0x0000, 0x304A, 0x7000, 0x404A, 0x2000, 0xA200, 0x404B, 0x0000
            ]
        );
        assert_eq!(when_walk_hits(program.words()), Vec::<usize>::new());

        // An EMIT at 5 covers 7 with its last operand, and with one filler its middle one:
        // two fillers are needed.
        let emit = Emit {
            event: 1,
            addr: 0xA000,
            size: 1,
        };
        let mut a = Assembler::new();
        a.event(INIT_EVENT).unwrap().extend([Nop, Nop, emit, Stop]);
        let program = a.assemble().unwrap();
        assert_eq!(program.padding(), 2);
        assert_eq!(program.event_address(INIT_EVENT), Some(5));
        assert_eq!(when_walk_hits(program.words()), Vec::<usize>::new());
        let mut a = Assembler::new();
        a.event(INIT_EVENT)
            .unwrap()
            .extend([Nop, Nop, Nop, emit, Stop]);
        assert_eq!(a.assemble().unwrap().padding(), 1);
        let mut a = Assembler::new();
        a.event(INIT_EVENT).unwrap().extend([Nop, emit, Nop, Stop]);
        assert_eq!(a.assemble().unwrap().padding(), 0);
    }

    mod properties {
        use super::*;
        use proptest::prelude::*;

        fn instruction() -> impl Strategy<Value = Instruction> {
            prop_oneof![
                Just(Stop),
                (-2048i16..=2047).prop_map(SmallImmediate),
                any::<i16>().prop_map(LargeImmediate),
                (0u16..4096).prop_map(Load),
                (0u16..4096, any::<u16>()).prop_map(|(base, size)| LoadIndirect { base, size }),
                (0u16..4096, any::<u16>()).prop_map(|(base, size)| StoreIndirect { base, size }),
                (0u16..4096, any::<u16>(), 0u16..=258).prop_map(|(event, addr, size)| Emit {
                    event,
                    addr,
                    size
                }),
                Just(Binary(BinaryOp::Add)),
            ]
        }

        proptest! {
            /// The VM's decoding, `((int16_t)(w << 4)) >> 4`, gives back every small immediate.
            #[test]
            fn small_immediate_round_trips(v in -2048i16..=2047) {
                let w = one(SmallImmediate(v))[0];
                prop_assert_eq!(w >> 12, 1);
                prop_assert_eq!(((w << 4) as i16) >> 4, v);
            }

            /// Whatever the handlers hold, the walk never lands inside an instruction, the table
            /// points at the handlers, and the layout matches the instruction sizes.
            #[test]
            fn layout_is_walk_aligned(
                handlers in prop::collection::vec(prop::collection::vec(instruction(), 1..12), 0..6)
            ) {
                let mut a = Assembler::new();
                let mut starts = Vec::new();
                for (e, body) in handlers.iter().enumerate() {
                    let l = a.label();
                    a.event(e as u16).unwrap().bind(l).unwrap().extend(body.iter().copied());
                    starts.push(l);
                }
                let p = a.assemble().unwrap();
                let w = p.words();
                let n = handlers.len();
                prop_assert_eq!(usize::from(w[0]), 2 * n + 1);
                let code: usize = handlers.iter().flatten().map(Instruction::size).sum();
                prop_assert_eq!(w.len(), 2 * n + 1 + p.padding() + code);
                for (e, l) in starts.iter().enumerate() {
                    let addr = p.event_address(e as u16).unwrap();
                    prop_assert_eq!(Some(usize::from(addr)), p.label_address(*l));
                    prop_assert!(addr != 0);
                }
                // Every word the walk decodes is an instruction start.
                let mut starts_at = BTreeSet::new();
                let mut at = 2 * n + 1;
                starts_at.extend(at..at + p.padding());
                at += p.padding();
                for i in handlers.iter().flatten() {
                    starts_at.insert(at);
                    at += i.size();
                }
                let mut pc = 4 * n + 3;
                while pc < w.len() {
                    prop_assert!(starts_at.contains(&pc), "walk at {} in {:04x?}", pc, w);
                    pc += match w[pc] >> 12 { 0x2 | 0x5 | 0x6 | 0xA => 2, 0xB => 3, _ => 1 };
                }
            }
        }
    }
}
