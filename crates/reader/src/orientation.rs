//! Which way up a photo is.
//!
//! A phone held flat over a desk cannot tell which way up it is, so a photo of a page can come
//! out sideways or upside down, with an EXIF tag that says it is upright or with none. The
//! marks say which way up they are meant: turned a quarter, ↑ and ↓ become → and ←, which are
//! no symbols, and ↱ and ↰ turned any way are no symbols either (upside down, ↱ is ↲).
//!
//! The method, and why:
//! * Only a reading in doubt is questioned: one whose mean log-confidence per symbol is below
//!   the reader's threshold (−0.15, about 0.86 on average). A sideways or upside-down page
//!   almost always falls below it (→ is nothing the model knows, and ↱ upside down reads as a
//!   loop at best), and an upright page read sure of its symbols — the usual photo — costs
//!   nothing more.
//! * Each glyph's mask is classified turned by each quarter turn ([`turn_scores`]); a turn's
//!   score is the mean over the glyphs of the log-probability of the most probable class: how
//!   well the marks read as symbols that way up. It reuses the masks already found, so the
//!   page is not analysed four times.
//! * The photo is turned only when another turn scores clearly better than the photo as it is
//!   ([`TURN_MARGIN`]): the photo's own way up is the likelier, so a near tie stays as it is.
//!   The turned photo is then read afresh (its rows are not the upright rows), and that reading
//!   is kept only if its symbols are, on average, surer than the first reading's and it is a
//!   different program (a lone ↻ reads as ↻ every way up: nothing to turn). Upside down, it
//!   must also hold a ↱ or ↰ ([`says_which_way_up`]): a page of ↑, ↓, ↻ and ↺ reads as a
//!   program both ways up, so surer symbols alone do not turn it.
//! * A photo that is sideways is read both ways round (turned left and turned right), and the
//!   surer reading tells which way. When both read surer than the photo as it is, the surer by
//!   less than the reader's tie margin, and as different programs, the photo is refused: it is
//!   sideways, but nothing tells which way (a page of ↑, ↓, ↻ and ↺ reads as well turned left
//!   as turned right), and a guess would be a wrong program half the time. The child is asked
//!   to take the photo again, upright.
//!
//! What it cannot do: a page of only ↑, ↓, ↻ and ↺ turned upside down is still a valid
//! program (↑ becomes ↓, the order reverses, ↻ stays ↻); only the drawings' own habits could
//! tell it from the upright page, and it is read as it is.

use crate::Model;
use hpl_core::{Program, Symbol};
use image::GrayImage;
use rayon::prelude::*;
use serde::Serialize;

/// How far a photo was turned (clockwise) to read it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum Turn {
    /// Read as it is.
    #[default]
    None,
    /// A quarter turn clockwise.
    Right,
    /// Upside down.
    Half,
    /// A quarter turn anticlockwise.
    Left,
}

impl Turn {
    /// The four turns, by quarter turns clockwise (0–3).
    pub const ALL: [Turn; 4] = [Turn::None, Turn::Right, Turn::Half, Turn::Left];

    /// Quarter turns clockwise, 0–3.
    pub fn quarters(self) -> usize {
        match self {
            Turn::None => 0,
            Turn::Right => 1,
            Turn::Half => 2,
            Turn::Left => 3,
        }
    }

    /// Degrees clockwise: 0, 90, 180 or 270.
    pub fn degrees(self) -> u32 {
        self.quarters() as u32 * 90
    }

    /// The turn the other way round.
    pub fn opposite(self) -> Turn {
        Turn::ALL[(self.quarters() + 2) % 4]
    }

    /// `image` turned this way.
    pub fn apply<P: image::Pixel + 'static>(
        self,
        image: &image::ImageBuffer<P, Vec<P::Subpixel>>,
    ) -> image::ImageBuffer<P, Vec<P::Subpixel>> {
        match self {
            Turn::None => image.clone(),
            Turn::Right => image::imageops::rotate90(image),
            Turn::Half => image::imageops::rotate180(image),
            Turn::Left => image::imageops::rotate270(image),
        }
    }

    /// A box in the pixels of a `width` × `height` picture turned this way, in the picture's
    /// own pixels (as it was before the turn).
    pub fn unturn_box(self, b: hpl_core::BBox, width: u32, height: u32) -> hpl_core::BBox {
        use hpl_core::BBox;
        let flip = |v: u32, size: u32| size.saturating_sub(v);
        match self {
            Turn::None => b,
            // Turned right, the picture's (x, y) is at (height - 1 - y, x).
            Turn::Right => BBox::new(b.y0, flip(b.x1, height), b.y1, flip(b.x0, height)),
            Turn::Half => BBox::new(
                flip(b.x1, width),
                flip(b.y1, height),
                flip(b.x0, width),
                flip(b.y0, height),
            ),
            // Turned left, the picture's (x, y) is at (y, width - 1 - x).
            Turn::Left => BBox::new(flip(b.y1, width), b.x0, flip(b.y0, width), b.x1),
        }
    }
}

/// How much better (in mean log-probability per glyph) another turn must score than the photo
/// as it is for the photo to be turned.
pub const TURN_MARGIN: f64 = 0.15;

/// Each turn's score for glyphs with these masks (255 = ink), by quarter turns clockwise: the
/// mean over the glyphs of the log of the classifier's probability of its most probable class
/// for the mask turned that way. The mask is described as drawn only, not also mirrored as a
/// reading does (see `GlyphViews`): half the work, and the scores only compare turns. A mask
/// the classifier cannot describe counts as probability 1/1000 every way.
pub fn turn_scores<'a>(model: &Model, masks: impl Iterator<Item = &'a GrayImage>) -> [f64; 4] {
    let masks: Vec<&GrayImage> = masks.collect();
    if masks.is_empty() {
        return [0.0; 4];
    }
    let log_best = |mask: &GrayImage, turn: Turn| {
        hpl_features::describe(&turn.apply(mask)).map_or(1e-3f64.ln(), |features| {
            model
                .predict(&features)
                .classifier_confidence()
                .max(1e-6)
                .ln()
        })
    };
    let mut scores = [0.0; 4];
    for (turn, score) in Turn::ALL.into_iter().zip(scores.iter_mut()) {
        let sum: f64 = masks.par_iter().map(|m| log_best(m, turn)).sum();
        *score = sum / masks.len() as f64;
    }
    scores
}

/// The turn the marks ask for, by `scores` (see [`turn_scores`]): the best-scoring turn when
/// it beats the photo as it is by more than [`TURN_MARGIN`], otherwise none.
pub fn verdict(scores: &[f64; 4]) -> Option<Turn> {
    let best = Turn::ALL
        .into_iter()
        .max_by(|a, b| scores[a.quarters()].total_cmp(&scores[b.quarters()]))
        .expect("four turns");
    (best != Turn::None && scores[best.quarters()] - scores[0] > TURN_MARGIN).then_some(best)
}

/// Whether a reading of the photo turned by `turn` that gives `program` is evidence that the
/// photo was not upright. Turned a quarter, any reading is (→ and ← are no symbols). Upside
/// down, only one with a ↱ or ↰ is: ↱ upside down is ↲, no symbol, while ↑, ↓, ↻ and ↺ read as
/// symbols both ways up, so a page of only those says nothing of its way up. (No turn needs no
/// evidence: true.)
pub fn says_which_way_up(turn: Turn, program: &Program) -> bool {
    turn != Turn::Half
        || program
            .symbols
            .iter()
            .any(|&s| matches!(s, Symbol::ForwardRight | Symbol::ForwardLeft))
}

#[cfg(test)]
mod tests {
    use super::*;
    use hpl_core::BBox;
    use image::{GrayImage, Luma};

    #[test]
    fn a_box_turned_and_unturned_is_the_same_box() {
        // A picture with one pixel set at (x, y), turned every way: the box of the turned
        // pixel, unturned, is the box of the pixel.
        let (w, h) = (7u32, 4u32);
        for (x, y) in [(0, 0), (6, 0), (2, 3), (5, 1)] {
            let mut pic = GrayImage::new(w, h);
            pic.put_pixel(x, y, Luma([255]));
            for turn in Turn::ALL {
                let t = turn.apply(&pic);
                let (u, v, _) = t.enumerate_pixels().find(|p| p.2[0] == 255).unwrap();
                let back = turn.unturn_box(BBox::new(u, v, u + 1, v + 1), w, h);
                assert_eq!(
                    back,
                    BBox::new(x, y, x + 1, y + 1),
                    "{turn:?} of ({x}, {y})"
                );
            }
        }
    }

    #[test]
    fn upside_down_only_an_arc_arrow_says_which_way_up() {
        let program = |text: &str| text.parse::<Program>().unwrap();
        assert!(!says_which_way_up(
            Turn::Half,
            &program("up down rotate_left")
        ));
        assert!(says_which_way_up(Turn::Half, &program("up forward_left")));
        assert!(says_which_way_up(Turn::Half, &program("forward_right")));
        // Turned a quarter, ↑ and ↓ are → and ←: any reading says the photo was sideways.
        assert!(says_which_way_up(Turn::Right, &program("up down")));
        assert!(says_which_way_up(Turn::Left, &program("rotate_right")));
    }

    #[test]
    fn a_clear_winner_turns_and_a_near_tie_stays() {
        assert_eq!(verdict(&[-0.1, -0.5, -0.3, -0.6]), None);
        // Better, but not by the margin: the photo's own way up stands.
        assert_eq!(verdict(&[-0.3, -0.2, -0.5, -0.6]), None);
        assert_eq!(verdict(&[-0.6, -0.5, -0.1, -0.6]), Some(Turn::Half));
        assert_eq!(verdict(&[-0.5, -0.1, -0.6, -0.4]), Some(Turn::Right));
        assert_eq!(verdict(&[-0.5, -0.4, -0.6, -0.1]), Some(Turn::Left));
    }

    #[test]
    fn an_arrow_turned_a_quarter_reads_best_turned_back() {
        // Six synthetic glyphs, one of each symbol, turned right: their masks score best
        // turned back left, and the verdict says so.
        let model = Model::shipped().unwrap();
        let masks: Vec<GrayImage> = (0..6)
            .map(|seed| {
                let symbol = hpl_core::Symbol::ALL[seed % 6];
                let crop = hpl_synth::render_glyph(symbol, seed as u64 + 11);
                Turn::Right.apply(&hpl_vision::glyph_mask_in_crop(&crop, None).unwrap())
            })
            .collect();
        let scores = turn_scores(&model, masks.iter());
        assert_eq!(verdict(&scores), Some(Turn::Left), "{scores:?}");
    }
}
