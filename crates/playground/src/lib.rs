//! The playground: printable maps where dark ground costs energy, a simulator that predicts the
//! robot on them, an exact least-energy planner, and renderings.
//!
//! - [`map`]: the TOML map format, its validation, the ground ([`Map::gray_at`]) and the three
//!   shipped maps ([`Map::builtin`]).
//! - [`sim`]: the robot on a map, tick by tick at the robot's 100 Hz, with the motion
//!   primitives of [`hpl_core::motion`] and the energy rule of [`hpl_core::energy`]: one
//!   definition of each, shared with the robot.
//! - [`planner`]: Dijkstra over the poses the primitives reach, each move costed by the
//!   simulator from its own start pose; least energy or fewest steps, and feedback on a
//!   child's program.
//! - [`render`]: a preview PNG with the robot's path, and the true-scale print (vector PDF or
//!   PNG; a poster, or A4 or A3 tiles with an assembly sheet), drawn with hpl-print.
//! - [`mod@print`]: task cards and the teacher's answer key.
//! - [`outcome`]: what a child's program did, as data; `hpl-words` makes the feedback in every
//!   language from it (no sentence for a child is made here).
//! - [`run_picture`]: one run for a child and a teacher: path, step numbers, where and why it
//!   ended, a legend and the energy bar, in the words it is given.
//! - [`tasks`]: the scaffolded tasks (text, teacher's note, map, start, target, success
//!   rule) and the check of a program against one.
//! - [`world`]: an Aseba playground world (`.playground` + ground texture) of a map.

#![deny(missing_docs)]

pub mod map;
pub mod outcome;
pub mod planner;
pub mod print;
pub mod render;
pub mod run_picture;
pub mod sim;
pub mod tasks;
pub mod world;

pub use map::{Map, MapError, MapSummary, PoseDeg, StartPose};
pub use outcome::{Outcome, Unmet};
pub use planner::{Feedback, Objective, Plan, PlanError, feedback, plan};
pub use sim::{SimError, SimResult, Simulator, Verdict, simulate};
