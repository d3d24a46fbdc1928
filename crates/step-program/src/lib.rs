//! What runs on the robot: the step program, defined once, and its two renderings.
//!
//! The host never times a motion: it gives the robot a table of steps ([`Segment`]s from
//! [`hpl_core::motion`]) and the robot executes it on its own 100 Hz clock, with the energy
//! rule, the LEDs and a ground-edge log ([`definition`] says what the program does). The
//! program is written once, in a small statement/expression language ([`tree`]), and rendered
//! two ways:
//!
//! - as **VM bytecode** for one node ([`assemble()`]), which `hpl-robot`'s runner uploads and
//!   drives through the variables of [`host`];
//! - as **Aseba source** ([`source`]), wrapped by [`aesl::export`] in an Aseba Studio file that
//!   runs on the robot by itself, without a computer.
//!
//! [`bytecode`] is the assembler for the Aseba VM that the first rendering uses; [`identify`]
//! is a second, tiny program that lights a robot up so that a class can tell which one it is.
//!
//! The renderings cannot drift apart: both walk the same tree. The unit tests run the
//! bytecode on a reference VM interpreter and the tree evaluated directly on the same steps and
//! compare them tick by tick, and the playground tests (`tests/sim_aesl.rs`) run the exported
//! file, compiled by Aseba's own compiler, and the uploaded bytecode on the same steps in the
//! same world. `tests/golden/step-program.txt` and `tests/golden/program.aesl` (at the top of
//! the workspace) hold both renderings of a fixed program.
//!
//! ```
//! use hpl_core::{EnergyRule, Program, RobotProfile, motion};
//!
//! let program: Program = "up rotate_left up".parse().unwrap();
//! let segments = motion::segments(&program.symbols, &RobotProfile::default());
//! let rule = EnergyRule::default();
//! let file = hpl_step_program::aesl::export(&segments, &rule, "up rotate_left up")?;
//! assert!(file.contains("onevent motor"));
//! # Ok::<(), hpl_step_program::aesl::AeslError>(())
//! ```
//!
//! [`Segment`]: hpl_core::Segment

#![deny(missing_docs)]

pub mod aesl;
pub mod assemble;
pub mod bytecode;
pub mod definition;
#[cfg(test)]
mod eval;
pub mod host;
pub mod identify;
pub mod source;
pub mod tree;

pub use assemble::assemble;
pub use host::{
    Edge, HEADER_WORDS, Layout, MAX_EDGES, MAX_STEPS, RobotState, StepProgramError, offset,
    rule_words, start_header, table_words,
};
