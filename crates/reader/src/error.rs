//! Errors of the pipeline, worded for the person at the keyboard.

use std::path::PathBuf;

/// Why a photo, glyph, model or data set could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The image could not be decoded or analysed.
    #[error(transparent)]
    Vision(#[from] hpl_vision::VisionError),
    /// A glyph could not be described.
    #[error("could not describe the glyph: {0}")]
    Features(#[from] hpl_features::FeatureError),
    /// Training failed.
    #[error("training failed: {0}")]
    Classify(#[from] hpl_classify::ClassifyError),
    /// The photo was analysed but holds no arrows. The (empty) reading is kept, with the
    /// marks that were seen and ignored, so that an overlay can still show the child what the
    /// camera saw.
    #[error("no arrows found in the photo")]
    NoArrows(Box<crate::Reading>),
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
    /// A model file is unusable.
    #[error("model {path}: {reason}")]
    Model {
        /// The file (or `<shipped>`).
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A data set folder is unusable.
    #[error("data set {path}: {reason}")]
    Dataset {
        /// The folder.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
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

impl ReadError {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> ReadError {
        ReadError::Io {
            path: path.into(),
            source,
        }
    }
}
