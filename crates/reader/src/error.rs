//! Errors of reading, worded for the person at the keyboard.

use std::path::PathBuf;

/// Why a photo, glyph or model could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The image could not be decoded or analysed.
    #[error(transparent)]
    Vision(#[from] hpl_vision::VisionError),
    /// A glyph could not be described.
    #[error("could not describe the glyph: {0}")]
    Features(#[from] hpl_features::FeatureError),
    /// The photo was analysed but holds no arrows. The (empty) reading is kept, with the
    /// marks that were seen and ignored, so that an overlay can still show the child what the
    /// camera saw.
    #[error("no arrows found in the photo")]
    NoArrows(Box<crate::Reading>),
    /// The photo is sideways and its marks do not say which way (see
    /// [`crate::orientation`]): it is to be taken again, upright.
    #[error("the photo is sideways: take it again with the drawing upright")]
    Sideways,
    /// A model file is unusable.
    #[error("model {path}: {reason}")]
    Model {
        /// The file (or `<shipped model>`).
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Reading or writing a file failed. (The I/O error is in the message, not chained as a
    /// source, so that a report of the whole chain does not say it twice.)
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
}

impl ReadError {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, error: std::io::Error) -> ReadError {
        ReadError::Io {
            path: path.into(),
            error,
        }
    }
}
