//! Ground truth written next to each synthetic photo, and read back by evaluation.

use crate::{BBox, Program, Symbol};
use serde::{Deserialize, Serialize};

/// How the arrows are laid out on a photo.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LayoutMode {
    /// Arrows drawn in rows on one sheet of paper.
    Sheet,
    /// One arrow per card, cards laid on a table.
    Cards,
}

impl LayoutMode {
    /// `sheet` or `cards`.
    pub fn id(self) -> &'static str {
        match self {
            LayoutMode::Sheet => "sheet",
            LayoutMode::Cards => "cards",
        }
    }
}

/// One symbol of a ground-truth photo.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthSymbol {
    /// What was drawn.
    pub class: Symbol,
    /// Where, in the stored photo's pixel coordinates (after EXIF orientation is applied).
    #[serde(rename = "box")]
    pub bbox: BBox,
}

/// The JSON file written next to each synthetic sheet or card photo.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// File name of the photo, relative to the JSON file's folder.
    pub image: String,
    /// Sheet or cards.
    pub mode: LayoutMode,
    /// Width of the upright photo in pixels.
    pub width: u32,
    /// Height of the upright photo in pixels.
    pub height: u32,
    /// The symbols in program order.
    pub symbols: Vec<TruthSymbol>,
    /// What the generator put in the scene (`ink:pencil`, `paper:squared`, `table:dark`,
    /// `shadow`, `jpeg`…), so an evaluation can say which conditions fail. Empty for photos
    /// that did not come from the generator.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tags: Vec<String>,
}

impl GroundTruth {
    /// The program the photo encodes.
    pub fn program(&self) -> Program {
        Program::new(self.symbols.iter().map(|s| s.class).collect())
    }
}
