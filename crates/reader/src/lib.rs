//! The recognition pipeline end to end: from a photo (or a folder of labelled glyphs) to a
//! program, and the training and evaluation around it.
//!
//! The crates below this one each do one step — `hpl-vision` finds glyphs, `hpl-features`
//! describes them, `hpl-classify` classifies numbers — and know nothing of files or models.
//! This crate ties them together so that the CLI and, later, the web app call one function:
//!
//! * [`Model`]: a fitted classifier plus the class-centroid histograms its features need, saved
//!   as one JSON file; the shipped default is embedded in the binary ([`Model::shipped`]).
//! * [`Reader`]: photo bytes → [`Reading`] (program, per-symbol class, confidence, box, and an
//!   `unsure` flag when the model's confidence is below the model's threshold — children are asked
//!   to redraw those rather than have them silently guessed).
//! * [`dataset`]: loading `DIR/<id>/*.png` glyph folders and `*.json` ground-truth page folders.
//! * [`training`] and [`evaluation`]: fit a model, confusion matrices, exact-sequence rate on
//!   pages, and the seven-classifier comparison.
//! * [`collect`]: a photo plus the program its author meant → labelled training glyphs and a
//!   labelled page, so that real drawings can be trained and evaluated on.
//! * [`overlay`] and [`plot`]: pictures for people — what was read, drawn on the photo, and the
//!   confusion matrix as an image.

#![deny(missing_docs)]

pub mod collect;
pub mod dataset;
mod error;
pub mod evaluation;
mod font;
mod model;
pub mod overlay;
pub mod plot;
mod reading;
pub mod training;

pub use error::ReadError;
pub use model::{GlyphViews, Model, Prediction, TrainingSummary};
pub use reading::{FIRST_LOOK_MIN_LONG_SIDE, Look, ReadSymbol, Reader, Reading, look};
