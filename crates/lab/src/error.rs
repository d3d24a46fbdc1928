//! Errors of the lab, worded for the person at the keyboard.

use hpl_reader::ReadError;
use std::path::PathBuf;

/// Why a data set could not be used, a model not trained, or a photo not collected.
#[derive(Debug, thiserror::Error)]
pub enum LabError {
    /// Reading a photo, a glyph or a model failed.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// Training failed.
    #[error("training failed: {0}")]
    Training(#[from] hpl_classify::ClassifyError),
    /// A photo being collected holds another number of arrows than its program.
    #[error(
        "found {found} arrows but the program has {expected}: nothing was saved from this photo \
         (check what was read with `hpl read --overlay`, then fix the program or take the photo again)"
    )]
    ProgramMismatch {
        /// Glyphs found on the photo.
        found: usize,
        /// Symbols in the program.
        expected: usize,
    },
    /// A data set folder is unusable.
    #[error("data set {path}: {reason}")]
    Dataset {
        /// The folder.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// Writing an image failed.
    #[error("could not write image {path}: {reason}")]
    ImageWrite {
        /// The file.
        path: PathBuf,
        /// The encoder's complaint.
        reason: String,
    },
}

impl LabError {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> LabError {
        LabError::Read(ReadError::io(path, source))
    }
}

impl From<hpl_vision::VisionError> for LabError {
    fn from(e: hpl_vision::VisionError) -> LabError {
        LabError::Read(e.into())
    }
}
