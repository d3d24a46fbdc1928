//! The lab around the reader: what makes, measures and improves the models that
//! `hpl-reader` runs.
//!
//! * [`dataset`]: loading `DIR/<id>/*.png` glyph folders and `*.json` ground-truth page folders.
//! * [`training`]: fitting a [`hpl_reader::Model`] — the classifier on the study's features, and
//!   the glyph network averaged with it.
//! * [`evaluation`]: confusion matrices on glyphs, the exact-program rate on pages, and the
//!   seven-classifier comparison.
//! * [`calibration`]: whether a confidence means probability (reliability bins, ECE).
//! * [`plot`]: the confusion matrix as a picture.
//! * [`collect`]: a photo plus the program its author meant → labelled training glyphs and a
//!   labelled page, so that real drawings can be trained and evaluated on.
//!
//! The examples reproduce the figures the documentation cites (`page_report`,
//! `detexify_glyphs`) and help look at what goes wrong (`wrong_glyphs`, `dump_masks`,
//! `harvest_masks`).

#![deny(missing_docs)]

pub mod calibration;
pub mod collect;
pub mod dataset;
mod error;
pub mod evaluation;
pub mod plot;
pub mod training;

pub use error::LabError;
