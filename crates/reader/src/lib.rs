//! Reading a photo of hand-drawn arrows into a program: the runtime that `hpl read`, the robot
//! commands and the web app share.
//!
//! The crates below this one each do one step — `hpl-vision` finds glyphs, `hpl-features`
//! describes them, `hpl-classify` classifies numbers — and know nothing of files or models.
//! This crate ties them together, and needs no training framework:
//!
//! * [`Model`]: a fitted classifier plus the class-centroid histograms its features need, saved
//!   as one binary file ([`model_file`]); the shipped default is embedded in the binary
//!   ([`Model::shipped`]).
//! * [`Reader`]: photo bytes → [`Reading`] (program, per-symbol class, confidence, box, and an
//!   `unsure` flag when the model's calibrated confidence is below its threshold — children are
//!   asked to redraw those rather than have them silently guessed). [`Reader::read_bytes`] is
//!   the one reading path.
//! * [`overlay`]: what was read, drawn on the photo.
//!
//! Data sets, training, evaluation and plots are in the `hpl-lab` crate.

#![deny(missing_docs)]

mod error;
mod model;
pub mod model_file;
pub mod orientation;
pub mod overlay;
mod reading;

pub use error::ReadError;
pub use model::{
    CALIBRATED_UNSURE_BELOW, DEFAULT_UNSURE_BELOW, GlyphViews, Model, Prediction, TrainingSummary,
    calibrate,
};
pub use reading::{
    FIRST_LOOK_MIN_LONG_SIDE, LOOK_AGAIN_BELOW, ReadSymbol, Reader, Reading, mask_as_crop,
};
