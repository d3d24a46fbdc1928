//! A small language for programs on the robot: the words they read and write, expressions,
//! statements, subroutines and event handlers. The step program is written in it once
//! ([`crate::definition`]); [`crate::assemble()`] turns it into VM bytecode and
//! [`crate::source`] into Aseba source text, so the two renderings cannot say different things.
//!
//! It holds only what the step program needs: 16-bit words, `+ - * / %`, `abs`, the six
//! comparisons, `if`/`else`, native calls, and subroutines with at most one argument (Aseba
//! subroutines take none, so the argument travels in a variable of the program).
//!
//! Expressions are built with Rust's operators: `var(CLOCK) + 1`, `(var(A) + var(B)) / 2`.

use std::ops;

use crate::bytecode::BinaryOp;
use crate::host::RobotState;

/// Where a word lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// The program's own variable word at this offset from the node's first user variable
    /// ([`crate::host::offset`]).
    Var(u16),
    /// A variable of the node, by name, and the word in it (`None` for a one-word variable).
    Node(&'static str, Option<u16>),
}

/// A 16-bit value computed on the robot. Arithmetic wraps, division truncates toward zero and
/// `%` takes the sign of the dividend, as on the Aseba VM.
#[derive(Debug, Clone)]
pub enum Expr {
    /// A constant.
    Const(i16),
    /// The word at a place.
    Get(Place),
    /// A word of the program's array that starts at this offset, chosen at run time (the VM
    /// checks the index against the array's size).
    Element(u16, Box<Expr>),
    /// `abs(x)`.
    Abs(Box<Expr>),
    /// An arithmetic operator (`+ - * / %`).
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// The argument of the subroutine that is running.
    Arg,
}

/// The program's own variable at `offset`, as a value.
pub fn var(offset: u16) -> Expr {
    Expr::Get(Place::Var(offset))
}

/// Word `index` of the program's array at `array`, as a value.
pub fn element(array: u16, index: Expr) -> Expr {
    Expr::Element(array, Box::new(index))
}

/// `abs(x)`.
pub fn abs(x: Expr) -> Expr {
    Expr::Abs(Box::new(x))
}

/// An offset is the program's own variable there ([`Place::Var`]).
impl From<u16> for Place {
    fn from(offset: u16) -> Place {
        Place::Var(offset)
    }
}

impl From<i16> for Expr {
    fn from(v: i16) -> Expr {
        Expr::Const(v)
    }
}

impl From<Place> for Expr {
    fn from(p: Place) -> Expr {
        Expr::Get(p)
    }
}

macro_rules! arithmetic {
    ($($trait:ident $method:ident $op:ident),*) => {$(
        impl<R: Into<Expr>> ops::$trait<R> for Expr {
            type Output = Expr;
            fn $method(self, rhs: R) -> Expr {
                Expr::Binary(BinaryOp::$op, Box::new(self), Box::new(rhs.into()))
            }
        }
    )*};
}
arithmetic!(Add add Add, Sub sub Sub, Mul mul Mul, Div div Div, Rem rem Mod);

/// A comparison, the condition of an `if`.
#[derive(Debug, Clone)]
pub struct Cond {
    /// One of `Eq`, `Ne`, `Lt`, `Le`, `Gt`, `Ge`.
    pub op: BinaryOp,
    /// The left side.
    pub lhs: Expr,
    /// The right side.
    pub rhs: Expr,
}

impl Expr {
    fn compare(self, op: BinaryOp, rhs: impl Into<Expr>) -> Cond {
        Cond {
            op,
            lhs: self,
            rhs: rhs.into(),
        }
    }
    /// `self == rhs`.
    pub fn eq(self, rhs: impl Into<Expr>) -> Cond {
        self.compare(BinaryOp::Eq, rhs)
    }
    /// `self != rhs`.
    pub fn ne(self, rhs: impl Into<Expr>) -> Cond {
        self.compare(BinaryOp::Ne, rhs)
    }
    /// `self < rhs`.
    pub fn lt(self, rhs: impl Into<Expr>) -> Cond {
        self.compare(BinaryOp::Lt, rhs)
    }
    /// `self <= rhs`.
    pub fn le(self, rhs: impl Into<Expr>) -> Cond {
        self.compare(BinaryOp::Le, rhs)
    }
    /// `self > rhs`.
    pub fn gt(self, rhs: impl Into<Expr>) -> Cond {
        self.compare(BinaryOp::Gt, rhs)
    }
    /// `self >= rhs`.
    pub fn ge(self, rhs: impl Into<Expr>) -> Cond {
        self.compare(BinaryOp::Ge, rhs)
    }
}

/// The subroutine that [`Stmt::Halt`] calls in a program written as source.
pub const STOP_MOTORS: &str = "stop_motors";

/// One statement.
#[derive(Debug, Clone)]
pub enum Stmt {
    /// A comment for people reading the source (no code).
    Note(&'static str),
    /// `place = value`.
    Set(Place, Expr),
    /// `array[index] = value` (the value is computed first, then the index).
    SetElement {
        /// The array's offset.
        array: u16,
        /// The word in it.
        index: Expr,
        /// The value.
        value: Expr,
    },
    /// `array = [values]`: every word of one of the program's arrays.
    Fill {
        /// The array's offset.
        array: u16,
        /// One value per word.
        values: Vec<i16>,
    },
    /// `if cond then … else … end`.
    If {
        /// The condition.
        cond: Cond,
        /// What runs when it holds.
        then: Vec<Stmt>,
        /// What runs when it does not (may be empty).
        otherwise: Vec<Stmt>,
    },
    /// `call name(args)`: a native function, given its arguments as variables.
    Native {
        /// The native's name in the node description.
        name: &'static str,
        /// Its arguments.
        args: Vec<Place>,
    },
    /// `callsub name`, with the argument written to the subroutine's argument variable first.
    Call {
        /// The subroutine's name.
        sub: &'static str,
        /// Its argument, for a subroutine that takes one.
        arg: Option<Expr>,
    },
    /// Stops the run: `state` becomes this state, both motors stop, and the rest of the tick's
    /// driving is skipped. The bytecode jumps to its handler's stop code; the source calls the
    /// program's [`STOP_MOTORS`] subroutine and returns from the subroutine it is in.
    Halt(RobotState),
    /// Returns from the subroutine.
    Return,
}

/// `place = value`.
pub fn set(place: impl Into<Place>, value: impl Into<Expr>) -> Stmt {
    Stmt::Set(place.into(), value.into())
}

/// `if cond then … end`.
pub fn when(cond: Cond, then: Vec<Stmt>) -> Stmt {
    Stmt::If {
        cond,
        then,
        otherwise: Vec::new(),
    }
}

/// `if cond then … else … end`.
pub fn either(cond: Cond, then: Vec<Stmt>, otherwise: Vec<Stmt>) -> Stmt {
    Stmt::If {
        cond,
        then,
        otherwise,
    }
}

/// A subroutine.
#[derive(Debug, Clone)]
pub struct Sub {
    /// Its name.
    pub name: &'static str,
    /// What it does, in a sentence (a comment in the source).
    pub about: &'static str,
    /// The variable its argument travels in, for a subroutine that takes one.
    pub arg: Option<Place>,
    /// Its code.
    pub body: Vec<Stmt>,
}

/// The code that runs on one event.
#[derive(Debug, Clone)]
pub struct Handler {
    /// The event's name in the node description.
    pub event: &'static str,
    /// When it runs and what it does, in a sentence.
    pub about: &'static str,
    /// Its code.
    pub body: Vec<Stmt>,
}

/// A variable of a whole program, with its starting value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Declaration {
    /// Its offset ([`crate::host::offset`]).
    pub offset: u16,
    /// Its size in words.
    pub size: u16,
    /// Its value at the start: one word per word of the variable, or empty for none.
    pub init: Vec<i16>,
    /// What it holds, in a few words.
    pub about: String,
}

/// A whole program: its variables, the code that runs at the start, its subroutines and its
/// event handlers.
#[derive(Debug, Clone)]
pub struct Program {
    /// The variables, in offset order.
    pub declarations: Vec<Declaration>,
    /// What the start code does, in a few words.
    pub init_about: &'static str,
    /// The code that runs at the start.
    pub init: Vec<Stmt>,
    /// The subroutines.
    pub subs: Vec<Sub>,
    /// The event handlers.
    pub handlers: Vec<Handler>,
}

impl Program {
    /// The subroutine called `name`.
    pub fn sub(&self, name: &str) -> Option<&Sub> {
        self.subs.iter().find(|s| s.name == name)
    }
}
