//! The vision front end of HPL: from a phone photo to ordered glyph masks.
//!
//! Pipeline, one module per stage, in the data's order:
//!
//! 1. `decode` ([`load_photo`]) — format sniffing, header-size check before decoding,
//!    DCT-domain downscaling of JPEGs, EXIF orientation.
//! 2. `preprocess` — flat-field (block-max closing for the layout and cards; for a sheet the
//!    lower of that and a median of block quartiles), colour-aware ink strength, hysteresis
//!    binarisation with a global contrast floor (thresholds measured tile by tile on a sheet),
//!    3×3 closing, halos cut mark by mark.
//! 3. `layout` — the sheet and the cards on the low-resolution block maps. Steps 2–3 are the
//!    first look (`look`) that both readings share; [`analyse()`] then picks one.
//! 4. `sheet` or `cards` — the two readings: a sheet is binarised as a whole, its rulings
//!    divided out (`rulings`: restricted Hough, cross-runs no thicker than the line's own), then
//!    segmented (`segment`: stroke grouping, distractor rejection); each card is redone at pixel
//!    resolution (card pixels and their convex hull, per-card thresholds, grid removal, the
//!    card's glyph), and the places in the rows where a card lies that the layout missed are
//!    looked at by the edges a card has (`unfound`).
//! 5. `order` — reading order by row chaining ([`reading_order`]).
//!
//! Beside the page: `crop_mask` makes the mask of one glyph from a colour crop around it
//! ([`glyph_mask_in_crop`], the masks a model is trained and used on), and `single_glyph` finds
//! the glyph of an image known to hold one ([`glyph_mask_from_image`]).
//!
//! Every step works on planes (`plane`: one value per pixel, row-major); the generic operations
//! on them (running extrema, median, rank, box and binomial means, morphology, hysteresis,
//! labelling, transpose) live in `filters`, each tested against its naive definition.
//!
//! Everything runs on the *working image* (long side ≤ 1600 px by default, see
//! [`working_long_side_for`]); all boxes are in its coordinates, and [`Photo::scale`] maps them
//! back to the original photo.

#![deny(missing_docs)]

mod analyse;
mod cards;
mod crop_mask;
mod decode;
mod error;
mod filters;
mod layout;
mod look;
mod order;
mod page;
mod photo;
mod plane;
mod preprocess;
mod rulings;
mod seams;
mod segment;
mod sheet;
mod single_glyph;
mod unfound;

pub use analyse::analyse;
pub use crop_mask::{glyph_mask_in_crop, ink_strength};
pub use decode::{load_photo, load_photo_file, photo_from_rgb, read_photo_bytes};
pub use error::VisionError;
pub use order::reading_order;
pub use page::{Glyph, Page};
pub use photo::{LoadOptions, Photo, working_long_side_for};
pub use single_glyph::glyph_mask_from_image;
