//! Shared types at the bottom of the HPL workspace.
//!
//! Every other crate speaks in these types, so they are kept small and free of heavy
//! dependencies: the six [`Symbol`]s children draw, a [`Program`] (a sequence of symbols), an
//! axis-aligned [`BBox`] in pixel coordinates, the [`GroundTruth`] that the synthetic generator
//! writes next to each photo, and the [`RobotProfile`] that turns symbols into motion.
//!
//! Symbol identifiers (`up`, `down`, `forward_right`, `forward_left`, `rotate_right`,
//! `rotate_left`) are the project's names everywhere: data folders, CLI output, JSON and program
//! text. They are defined once here.

#![deny(missing_docs)]

mod bbox;
pub mod energy;
pub mod ground;
pub mod motion;
mod profile;
mod program;
mod symbol;
mod truth;

pub use bbox::BBox;
pub use energy::{EnergyMeter, EnergyRule, TopColour};
pub use ground::GroundResponse;
pub use motion::{Pose, Segment};
pub use profile::{Body, Bounds, RobotProfile};
pub use program::{Program, ProgramParseError};
pub use symbol::{SYMBOL_COUNT, Symbol, UnknownSymbol};
pub use truth::{GroundTruth, LayoutMode, TruthSymbol};
