//! A picture larger than the paper, cut into pages: each tile centred on its page with crop
//! marks at its corners and a label in the margin, to be trimmed along the marks and taped
//! edge to edge.

use crate::canvas::crop_marks_px;
use crate::{Canvas, font};
use image::{GrayImage, Luma, imageops};
use imageproc::drawing::draw_text_mut;

/// The white margin round every tile, cm (most printers cannot print the outer 5 mm).
pub const PAGE_MARGIN_CM: f64 = 1.5;

/// Grey of a page's label (0..=255).
const LABEL_GRAY: u8 = 90;

/// A sheet of paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Paper {
    /// 21 × 29.7 cm.
    A4,
    /// 29.7 × 42 cm.
    A3,
}

impl Paper {
    /// (short, long) side in cm.
    pub fn size_cm(self) -> (f64, f64) {
        match self {
            Paper::A4 => (21.0, 29.7),
            Paper::A3 => (29.7, 42.0),
        }
    }
}

/// One printed page of a tiled picture.
#[derive(Debug, Clone)]
pub struct Page {
    /// Row of the tile, from the top, 1-based.
    pub row: usize,
    /// Column of the tile, from the left, 1-based.
    pub column: usize,
    /// The page at the picture's resolution.
    pub image: GrayImage,
}

/// How a picture of a given size is cut into pages of a paper: the orientation (portrait or
/// landscape) that needs fewer pages, portrait on a tie.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tiling {
    /// Width and height of the picture, cm.
    pub content_cm: (f64, f64),
    /// Width and height of a page as it is printed, cm.
    pub page_cm: (f64, f64),
    /// Width and height of a tile (the page less its margins), cm.
    pub tile_cm: (f64, f64),
    /// Tiles across.
    pub columns: usize,
    /// Tiles down.
    pub rows: usize,
}

impl Tiling {
    /// The tiling of a picture of `width_cm` × `height_cm` on `paper`, with
    /// [`PAGE_MARGIN_CM`] round every tile.
    pub fn new(width_cm: f64, height_cm: f64, paper: Paper) -> Tiling {
        let (short, long) = paper.size_cm();
        let tiling = |pw: f64, ph: f64| {
            let tw = pw - 2.0 * PAGE_MARGIN_CM;
            let th = ph - 2.0 * PAGE_MARGIN_CM;
            Tiling {
                content_cm: (width_cm, height_cm),
                page_cm: (pw, ph),
                tile_cm: (tw, th),
                columns: (width_cm / tw).ceil().max(1.0) as usize,
                rows: (height_cm / th).ceil().max(1.0) as usize,
            }
        };
        let portrait = tiling(short, long);
        let landscape = tiling(long, short);
        if landscape.pages() < portrait.pages() {
            landscape
        } else {
            portrait
        }
    }

    /// Number of pages.
    pub fn pages(&self) -> usize {
        self.rows * self.columns
    }

    /// The pages of `content` (a picture of [`content_cm`](Self::content_cm)), row by row,
    /// each labelled "`title`: page n of N, row r, column c" with the printing instructions.
    pub fn cut(&self, content: &Canvas<Luma<u8>>, title: &str) -> Vec<Page> {
        let s = content.px_per_cm();
        let full = content.image();
        let (tw, th) = self.tile_cm;
        let (width_cm, height_cm) = self.content_cm;
        let px = |cm: f64| (cm * s).round() as i64;
        let (page_w, page_h) = (px(self.page_cm.0) as u32, px(self.page_cm.1) as u32);
        let (full_w, full_h) = (i64::from(full.width()), i64::from(full.height()));
        let (ox, oy) = (px(PAGE_MARGIN_CM), px(PAGE_MARGIN_CM));
        let total = self.pages();
        let mut pages = Vec::with_capacity(total);
        for row in 0..self.rows {
            for col in 0..self.columns {
                let mut page = GrayImage::from_pixel(page_w, page_h, Luma([255]));
                // The tile: content px [x0, x1) × [y0, y1) from its top-left corner.
                let x0 = px(col as f64 * tw);
                let y0 = px(row as f64 * th);
                let x1 = px(((col + 1) as f64 * tw).min(width_cm));
                let y1 = px(((row + 1) as f64 * th).min(height_cm));
                let (cw, ch) = (x1.min(full_w) - x0, y1.min(full_h) - y0);
                if cw > 0 && ch > 0 {
                    let tile = imageops::crop_imm(full, x0 as u32, y0 as u32, cw as u32, ch as u32);
                    imageops::replace(&mut page, &*tile, ox, oy);
                }
                let (l, t) = (ox as f32, oy as f32);
                let (r, b) = ((ox + x1 - x0) as f32, (oy + y1 - y0) as f32);
                crop_marks_px(&mut page, (l, t, r, b), s, Luma([0]));
                let label = format!(
                    "{title}: page {} of {total}, row {}, column {} - print at 100 %, cut along the marks",
                    row * self.columns + col + 1,
                    row + 1,
                    col + 1
                );
                draw_text_mut(
                    &mut page,
                    Luma([LABEL_GRAY]),
                    (ox as f64 + 0.3 * s) as i32,
                    (0.5 * s) as i32,
                    (0.45 * s) as f32,
                    font(),
                    &label,
                );
                pages.push(Page {
                    row: row + 1,
                    column: col + 1,
                    image: page,
                });
            }
        }
        pages
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_orientation_with_fewer_pages_wins() {
        // 99 × 77 cm on A4: portrait tiles of 18 × 26.7 cm take 6 × 3 = 18 pages, landscape
        // ones (26.7 × 18) 4 × 5 = 20.
        let t = Tiling::new(99.0, 77.0, Paper::A4);
        assert_eq!((t.columns, t.rows, t.page_cm), (6, 3, (21.0, 29.7)));
        // 88 × 33 cm on A4: portrait 5 × 2 = 10, landscape 4 × 2 = 8.
        let t = Tiling::new(88.0, 33.0, Paper::A4);
        assert_eq!((t.columns, t.rows, t.page_cm), (4, 2, (29.7, 21.0)));
        // A tie (10 × 10 cm fits either way) stays portrait.
        let t = Tiling::new(10.0, 10.0, Paper::A3);
        assert_eq!((t.pages(), t.page_cm), (1, (29.7, 42.0)));
    }

    #[test]
    fn pages_hold_their_tiles_at_the_margin_with_marks_and_a_label() {
        // A 50 × 30 cm gradient at 10 px/cm on A4 landscape: 2 × 2 tiles of 26.7 × 18 cm
        // (portrait would take 3 × 2).
        let s = 10.0;
        let content = GrayImage::from_fn(500, 300, |x, y| Luma([(1 + (x + 2 * y) % 200) as u8]));
        let canvas = Canvas::from_image(content.clone(), s).unwrap();
        let tiling = Tiling::new(50.0, 30.0, Paper::A4);
        let pages = tiling.cut(&canvas, "test");
        assert_eq!(pages.len(), 4);
        let m = (PAGE_MARGIN_CM * s) as u32;
        let (tw, th) = (267, 180);
        for p in &pages {
            assert_eq!(p.image.dimensions(), (297, 210));
            let (cx, cy) = ((p.column as u32 - 1) * tw, (p.row as u32 - 1) * th);
            let (w, h) = ((500 - cx).min(tw), (300 - cy).min(th));
            for (x, y) in [(0, 0), (w / 2, h / 3), (w - 1, h - 1)] {
                assert_eq!(
                    p.image.get_pixel(m + x, m + y),
                    content.get_pixel(cx + x, cy + y)
                );
            }
            // Beyond a short last tile the page is white.
            if w < tw {
                assert_eq!(p.image.get_pixel(m + w + 5, m + 5).0[0], 255);
            }
            // A crop mark left of the tile's top-left corner; the label above it, in grey.
            assert_eq!(p.image.get_pixel(m - 5, m).0[0], 0);
            let label = (m..p.image.width())
                .flat_map(|x| (0..m - 3).map(move |y| (x, y)))
                .filter(|&(x, y)| p.image.get_pixel(x, y).0[0] < 255)
                .count();
            assert!(label > 50, "no label on page {}.{}", p.row, p.column);
        }
        assert_eq!(
            pages.iter().map(|p| (p.row, p.column)).collect::<Vec<_>>(),
            [(1, 1), (1, 2), (2, 1), (2, 2)]
        );
    }
}
