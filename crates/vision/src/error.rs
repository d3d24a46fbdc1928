//! [`VisionError`]: why a photo could not be read or analysed.

/// Why a photo could not be read or analysed. Messages are meant for a teacher.
#[derive(Debug, thiserror::Error)]
pub enum VisionError {
    /// Zero bytes.
    #[error("the file is empty")]
    Empty,
    /// The header announces more pixels than allowed.
    #[error("the picture is too large ({width} × {height} pixels; the limit is {limit} pixels)")]
    TooLarge {
        /// Announced width.
        width: u32,
        /// Announced height.
        height: u32,
        /// The limit in pixels.
        limit: u64,
    },
    /// The file has more bytes than allowed.
    #[error("the file is too large ({bytes} bytes; the limit is {limit} bytes)")]
    FileTooLarge {
        /// File size.
        bytes: u64,
        /// The limit in bytes.
        limit: u64,
    },
    /// Not a format we read.
    #[error("unsupported picture format: {0}")]
    UnsupportedFormat(String),
    /// The data is damaged.
    #[error("the picture could not be read: {0}")]
    Decode(String),
    /// The file ends before the picture does (an upload or a copy cut short): reading what is
    /// there would give a program with its end missing, without saying so.
    #[error(
        "the photo file is incomplete: it ends before the picture does, so part of the page is \
         missing; please send the photo again"
    )]
    Incomplete,
    /// No ink at all was found.
    #[error("no drawing was found in the picture")]
    NoInk,
    /// Reading the file failed.
    #[error("the file could not be read: {0}")]
    Io(#[from] std::io::Error),
}
