//! What can go wrong while decoding.

/// Why a JPEG could not be decoded.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum JpegError {
    /// The bytes end before the headers or a segment do.
    #[error("the JPEG ends too early ({0})")]
    Truncated(&'static str),
    /// The bytes are not a well-formed JPEG.
    #[error("damaged JPEG: {0}")]
    Corrupt(String),
    /// A well-formed JPEG of a kind this decoder does not read (progressive, arithmetic-coded,
    /// 12-bit, CMYK, …); another decoder may.
    #[error("unsupported JPEG: {0}")]
    Unsupported(String),
    /// The header claims more pixels than the caller allows.
    #[error("the JPEG claims {width}×{height} pixels, more than the {limit} allowed")]
    TooLarge {
        /// Width from the frame header.
        width: u32,
        /// Height from the frame header.
        height: u32,
        /// The limit in pixels.
        limit: u64,
    },
}

pub(crate) fn corrupt(what: impl Into<String>) -> JpegError {
    JpegError::Corrupt(what.into())
}
