//! Driving a Thymio II: over TCP (the Aseba playground's simulated Thymio, `asebaswitch`)
//! or over USB serial (a real robot), with one code path for both.
//!
//! Layers, one module each, on top of the pure codec [`hpl_aseba`]:
//! - [`address`]: [`RobotAddress`], parsed from `tcp:HOST:PORT` or `serial:PATH`, and
//!   [`NodeAddress`], one node behind it (`#N`); [`serial_ports`] lists the USB robots.
//! - [`link`]: [`Link`], an open byte stream with a background reader thread that frames and
//!   decodes messages; receives take a timeout; malformed frames are skipped and counted, a
//!   corrupt stream or a peer that closes gives an error, never a panic.
//! - [`node`]: [`Node`], one Aseba node on a link: discovery, description, variables by name
//!   (addresses always from the description), motors, bytecode upload, run and stop; it zeroes
//!   the motors whenever it lets go of the robot, including on drop.
//! - [`runner`]: the host side of a run of the step program ([`hpl_step_program`]): upload,
//!   send a table, feed the watchdog, follow the progress, stop on cancel; the motors end at 0
//!   on every path. It also tells whether a run is under way on a robot, and asks one to stop.
//! - [`claim`]: [`Claim`], one program per robot at a time among the processes of a computer.
//! - [`roster`]: [`Roster`], the class's robots by name (a TOML file) and their profiles.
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
//!   [`Node::stop_motors`], [`Node::stop`], on the error paths of motion commands and runs, and
//!   when a [`Node`] is dropped. Requests that the node description rules out are refused before
//!   they are sent, because on the playground a VM assertion aborts the simulator.
//! - **Tested against scripted peers and the real playground.** The link and node layers are
//!   tested against misbehaving and scripted peers on the loopback (ordinary tests). The tests
//!   against a real headless playground (`tests/sim*.rs`, with `hpl-robot-testkit`) are
//!   `#[ignore]`d with a reason and run by `scripts/sim/run-tests.sh` inside a private network
//!   namespace.
//! - **Serial without libudev.** `serialport` is used with its default features off: opening a
//!   device by path needs no libudev (only port enumeration would), so the crate builds with a
//!   Rust toolchain alone.

#![deny(missing_docs)]

pub mod address;
pub mod claim;
mod error;
pub mod link;
pub mod node;
pub mod roster;
pub mod runner;

pub use address::{NodeAddress, RobotAddress, serial_ports};
pub use claim::Claim;
pub use error::{Error, Result};
pub use hpl_aseba::{ExecutionFlags, Message, NodeDescription};
pub use link::{Link, Received};
pub use node::{ExecutionState, MAX_SPEED, Node, NodePresence, discover};
pub use roster::{Roster, RosterRobot};
