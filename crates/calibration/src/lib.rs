//! `hpl calibrate`: measuring one robot's speed and turn rate on a printed strip.
//!
//! Thymios differ from robot to robot (wheel wear, tyres, motor constants, the floor), and the
//! playground's Thymio differs from all of them. [`calibrate`] measures the two numbers of a
//! [`RobotProfile`](hpl_core::RobotProfile) that carry those differences, `mm_per_s_per_unit`
//! and the effective `wheel_base_cm`, with nothing but the robot's own ground sensors and a
//! sheet of paper.
//!
//! ```no_run
//! use std::sync::atomic::AtomicBool;
//! use std::time::Duration;
//! use hpl_calibration::{calibrate, CalibrationOptions, Strip};
//! use hpl_robot::{Node, RobotAddress};
//!
//! let strip = Strip::default();
//! std::fs::write("strip.png", strip.render_png(300.0)?)?; // print at 100 %, A3 landscape
//! let address: RobotAddress = "tcp:127.0.0.1:33334".parse()?;
//! let mut node = Node::connect(&address, Duration::from_secs(5))?;
//! let options = CalibrationOptions::default(); // prior: the default profile
//! let cancel = AtomicBool::new(false);
//! let calibration = calibrate(&mut node, &strip, &options, &cancel, |m| eprintln!("{m}"))?;
//! println!("{calibration}");
//! let profile = calibration.apply(&options.prior);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The crate in three parts, in the order of a calibration:
//! - [`strip`]: the paper ([`Strip`]): the speed bars, the turn mark, where the sensors pass,
//!   and [`picture`], which draws it for the printer and for the simulator's ground;
//! - [`protocol`]: what the robot does ([`calibrate`]): six step-table runs over the strip,
//!   executed by `hpl-robot`'s [`StepRunner`](hpl_robot::runner::StepRunner), each returning
//!   the log of ground-sensor edges;
//! - [`patches`]: the ground measurement ([`calibrate_ground`]), on a separate strip of grey
//!   patches ([`PatchStrip`]) printed by the printer of the maps: what the robot's ground
//!   sensors read, standing still, on white paper, three greys and black, which the profile
//!   then predicts every grey and the energy rule's white and black from;
//! - [`fit`]: what the edges say (pure functions): the speed of each pass, the turn rate, and
//!   the profile they make ([`Calibration`]).
//!
//! **Safety.** The runs go through [`StepRunner::run`](hpl_robot::runner::StepRunner::run),
//! which leaves the motors at 0 on every path (success, error, cancel). During calibration the
//! energy rule keeps only its white and black readings (the edge thresholds): black costs no
//! extra and energy drains slowly, so that a long spin never runs out.

#![deny(missing_docs)]

mod error;
pub mod fit;
pub mod patches;
pub mod picture;
pub mod protocol;
pub mod strip;

pub use error::CalibrationError;
pub use fit::{Calibration, Pass, SpeedFit, SpinFit};
pub use patches::{
    GroundCalibration, GroundOptions, PatchReading, PatchStrip, calibrate_ground, fit_ground,
};
pub use protocol::{CalibrationOptions, Stage, calibrate};
pub use strip::{Bar, Strip};
