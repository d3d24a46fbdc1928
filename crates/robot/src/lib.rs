//! Talking to a Thymio II: over TCP (the Aseba playground's simulated Thymio, `asebaswitch`)
//! or over USB serial (a real robot), with one code path for both.
//!
//! Layers, one module each, on top of the pure codec [`hpl_aseba`]:
//! - [`address`]: [`RobotAddress`], parsed from `tcp:HOST:PORT` or `serial:PATH`.
//! - [`link`]: [`Link`], an open byte stream with a background reader thread that frames and
//!   decodes messages; receives take a timeout; malformed frames are skipped and counted, a
//!   corrupt stream or a peer that closes gives an error, never a panic.
//! - [`node`]: [`Node`], one Aseba node on a link: discovery, description, variables by name
//!   (addresses always from the description), motors, bytecode upload, run and stop; it zeroes
//!   the motors whenever it lets go of the robot, including on drop.
//! - [`bytecode`]: an assembler for the Aseba VM: [`bytecode::Instruction`]s, labels and event
//!   handlers in, the words for [`Node::upload_bytecode`] out.
//! - [`step_program`]: the program the robot runs: a step table timed by its own 100 Hz
//!   `motor` event, the energy rule and its LEDs, a host watchdog and a ground-edge log.
//! - [`runner`]: the host side of a run: upload, send a table, feed the watchdog, follow the
//!   progress, stop on cancel; the motors end at 0 on every path.
//! - [`sim`] (Linux): test support that runs a real headless playground with one Thymio behind
//!   `asebaswitch`, and reads the robot's ground-truth pose over D-Bus.
//!
//! ```no_run
//! use std::time::Duration;
//! use hpl_robot::{Node, RobotAddress};
//!
//! let address: RobotAddress = "tcp:127.0.0.1:33334".parse()?;
//! let mut node = Node::connect(&address, Duration::from_secs(5))?;
//! node.set_motors(200, 200)?; // about 6.6 cm/s
//! std::thread::sleep(Duration::from_secs(1));
//! node.stop_motors()?;
//! # Ok::<(), hpl_robot::Error>(())
//! ```
//!
//! Design choices that span the modules:
//! - **Synchronous, with threads, not async.** A robot link carries a few small messages per
//!   second; a blocking API with explicit timeouts is simpler to use from a command-line tool and
//!   from tests, and `serialport` is blocking anyway. The one background thread per link exists so
//!   that every receive can time out uniformly on TCP and serial.
//! - **Safety first.** Aseba's Stop and Reset leave the motor targets as they were, so a robot
//!   keeps driving after a program or a client stops. This crate writes 0 to both targets in
//!   [`Node::stop_motors`], [`Node::stop`], on the error paths of motion commands, and when a
//!   [`Node`] is dropped. Requests that the node description rules out are refused before they
//!   are sent, because on the playground a VM assertion aborts the simulator.
//! - **Simulator tests are opt-in and honest.** The tests that need the playground
//!   (`tests/sim.rs`) are `#[ignore]`d with a reason, so `cargo test` reports them as ignored
//!   rather than passed, and `scripts/sim/run-tests.sh` runs them with `--ignored` inside a private
//!   network namespace with `HPL_SIM=1`. Run by hand with `--ignored` but without `HPL_SIM=1`,
//!   they fail with a message pointing at the script, and [`sim::Simulator::start`] itself refuses
//!   to start outside a private network namespace, because the playground listens on `0.0.0.0`.
//!   The tests of the link and node layers against misbehaving and scripted peers are ordinary
//!   tests and always run.
//! - **Serial without libudev.** `serialport` is used with its default features off: opening a
//!   device by path needs no libudev (only port enumeration would), so the crate builds with a
//!   Rust toolchain alone.

#![deny(missing_docs)]

pub mod address;
pub mod aesl;
pub mod bytecode;
pub mod calibration;
mod error;
pub mod link;
pub mod node;
pub mod runner;
#[cfg(target_os = "linux")]
pub mod sim;
pub mod step_program;
#[cfg(test)]
mod test_support;

pub use address::RobotAddress;
pub use error::{Error, Result};
pub use hpl_aseba::{ExecutionFlags, Message, NodeDescription};
pub use link::{Link, Received};
pub use node::{ExecutionState, MAX_SPEED, Node};
