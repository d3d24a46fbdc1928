//! A photo's reading as `hpl read --json` prints it.

use hpl_reader::{ReadSymbol, Reading};
use serde::Serialize;

/// One photo's reading: `{"path", "mode", "program", "symbols", "unsure", "ignored",
/// "turned", "busy_table", "blank_cards", "cards_touch", "unfound_cards"}`.
///
/// `program` is the symbols' ids in program order; `symbols` each symbol with its `class`,
/// `confidence`, `box` (pixels of the photo as stored, EXIF applied), `unsure` and `row`;
/// `unsure` the positions of the symbols to check, **counting from 1** as people do (`[3]` is
/// the third symbol, the one `hpl read` calls "symbol 3"); `ignored` the boxes of the marks
/// that were left out as not arrows (specks, titles, stray lines), so that a page can show
/// them as ignored; `turned` the degrees clockwise the photo was turned to read it (see
/// `hpl_reader::orientation`); `busy_table` whether the cards lay on a patterned table, where
/// some may have gone unfound (check that every card was read); `blank_cards` the boxes of the
/// cards found that gave no arrow (blank, or drawn too faint or too small to read: check each
/// of them); `cards_touch` whether cards lay pushed together (edge to edge, or one over the
/// next), where arrows are often missed or misread (lay them apart and take the photo again);
/// `unfound_cards` the boxes of places in the rows where a card lies that was not found, because
/// it barely stands out from the table (its arrow is not in the program: lay the cards on a
/// plain table darker than them, out of shadows, and take the photo again).
#[derive(Debug, Clone, Serialize)]
pub struct ReadReport<'a> {
    /// The photo as the caller names it (a path given on the command line, or the stored
    /// photo's name in the classroom server).
    pub path: String,
    /// `sheet` or `cards`.
    pub mode: &'static str,
    /// The symbol ids in program order.
    pub program: Vec<&'static str>,
    /// Every symbol read.
    pub symbols: &'a [ReadSymbol],
    /// Positions, counting from 1, of the symbols the model is not sure of.
    pub unsure: Vec<usize>,
    /// Marks left out as not arrows, in pixels of the photo as stored.
    pub ignored: &'a [hpl_core::BBox],
    /// Degrees clockwise (0, 90, 180 or 270) the photo was turned to read it, because its
    /// marks said it was taken sideways or upside down; boxes are in the photo as stored.
    pub turned: u32,
    /// The cards lay on a patterned table (a checked or striped tablecloth): some may have
    /// gone unfound, so every card should be checked.
    pub busy_table: bool,
    /// Cards found that gave no arrow, in pixels of the photo as stored: the program may lack
    /// an arrow at each.
    pub blank_cards: &'a [hpl_core::BBox],
    /// Cards lay pushed together (edge to edge, or one over the next): arrows may be missing
    /// or misread, so the cards should be laid apart and the photo taken again.
    pub cards_touch: bool,
    /// Places where a card lies that was not found, in pixels of the photo as stored: its
    /// arrow is missing from the program.
    pub unfound_cards: &'a [hpl_core::BBox],
}

impl<'a> ReadReport<'a> {
    /// The report of `reading`, the photo named `path`.
    pub fn new(path: impl Into<String>, reading: &'a Reading) -> ReadReport<'a> {
        ReadReport {
            path: path.into(),
            mode: reading.mode.id(),
            program: reading.symbols.iter().map(|s| s.class.id()).collect(),
            symbols: &reading.symbols,
            unsure: reading.unsure_positions().iter().map(|i| i + 1).collect(),
            ignored: &reading.rejected,
            turned: reading.turned.degrees(),
            busy_table: reading.busy_table,
            blank_cards: &reading.blank_cards,
            cards_touch: reading.cards_touch,
            unfound_cards: &reading.unfound_cards,
        }
    }

    /// The report as a JSON value, its keys in alphabetical order at every level (the order
    /// `hpl read --json` has always printed).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hpl_core::{BBox, LayoutMode, Symbol};

    fn symbol(class: Symbol, unsure: bool) -> ReadSymbol {
        ReadSymbol {
            class,
            confidence: if unsure { 0.4 } else { 0.95 },
            classifier_confidence: if unsure { 0.4 } else { 0.95 },
            bbox: BBox::new(0, 0, 10, 10),
            unsure,
            row: 0,
            mask: image::GrayImage::new(1, 1),
        }
    }

    #[test]
    fn unsure_positions_count_from_one_as_people_do() {
        let reading = Reading {
            mode: LayoutMode::Sheet,
            symbols: vec![
                symbol(Symbol::Up, false),
                symbol(Symbol::RotateLeft, true),
                symbol(Symbol::Down, false),
                symbol(Symbol::Up, true),
            ],
            rejected: vec![BBox::new(1, 2, 3, 4)],
            photo: hpl_vision::Photo {
                rgb: image::RgbImage::new(4, 4),
                scale: 1.0,
                original_width: 4,
                original_height: 4,
            },
            turned: hpl_reader::orientation::Turn::None,
            busy_table: true,
            blank_cards: vec![BBox::new(5, 6, 7, 8)],
            cards_touch: true,
            unfound_cards: vec![BBox::new(9, 10, 11, 12)],
        };
        let json = ReadReport::new("a.jpg", &reading).to_json();
        assert_eq!(json["unsure"], serde_json::json!([2, 4]));
        assert_eq!(json["symbols"][1]["unsure"], true);
        assert_eq!(json["program"][1], "rotate_left");
        assert_eq!(json["ignored"], serde_json::json!([[1, 2, 3, 4]]));
        assert_eq!(json["turned"], 0);
        assert_eq!(json["busy_table"], true);
        assert_eq!(json["blank_cards"], serde_json::json!([[5, 6, 7, 8]]));
        assert_eq!(json["cards_touch"], true);
        assert_eq!(json["unfound_cards"], serde_json::json!([[9, 10, 11, 12]]));
    }
}
