//! Test support for the robot crates (`hpl-step-program`, `hpl-robot`, `hpl-calibration`,
//! `hpl-cli`), used through `[dev-dependencies]` only, so that none of it (nor `tempfile`) is
//! part of what ships.
//!
//! - [`playground`] (Linux): [`Playground`], a real headless Aseba playground with one Thymio
//!   behind `asebaswitch`, and the robot's ground-truth pose over D-Bus. It refuses to start
//!   outside a private network namespace, because the playground listens on `0.0.0.0`;
//!   `scripts/sim/run-tests.sh` provides one.
//! - [`helpers`] (Linux): what the tests against the playground share: starting it only under
//!   `HPL_SIM=1`, connecting, poses, ground textures, the energy predicted on white.
//! - [`description`]: the playground Thymio's node description, from a captured fixture.
//! - [`vm`]: a reference interpreter of the Aseba VM, to check assembled programs tick by tick
//!   without a simulator.
//! - [`worked_example`]: BYTECODE.md's worked example, the words the assembler must reproduce
//!   and the VM must run.
//!
//! The tests that need the playground are `#[ignore]`d with a reason, so `cargo test` reports
//! them as ignored rather than passed; `scripts/sim/run-tests.sh` runs them with `--ignored` and
//! `HPL_SIM=1` inside the namespace. Run by hand with `--ignored` but without `HPL_SIM=1`, they
//! fail with a message pointing at the script.

#![deny(missing_docs)]

pub mod description;
#[cfg(target_os = "linux")]
pub mod helpers;
#[cfg(target_os = "linux")]
pub mod playground;
pub mod vm;
pub mod worked_example;

pub use description::playground_description;
#[cfg(target_os = "linux")]
pub use playground::{Playground, PlaygroundConfig, PlaygroundError, Pose, World};
pub use vm::Vm;
pub use worked_example::WORKED_EXAMPLE;
