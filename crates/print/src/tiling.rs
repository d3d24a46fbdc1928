//! A picture larger than the paper, cut into pages that overlap, with the cuts chosen so that
//! no marked rectangle (a place name) is cut, and an assembly sheet.
//!
//! Along each axis the picture is split into *spans* at cut lines; tile (row, column) shows
//! the span of its row and column, plus [`OVERLAP_CM`] beyond every cut line it shares with a
//! neighbour, so that a slightly misaligned printer or a crooked cut leaves no white gap. Its
//! page carries marks in the margin on the extension of each cut line: trim a page along its
//! marks and lay it edge to edge with its neighbours (or trim only its left and top edges and
//! lay it over them, matching the picture).
//!
//! The cut lines are chosen per axis by dynamic programming over positions a millimetre apart:
//! the fewest spans that fit the paper, then spans as equal as possible (the least sum of
//! squared differences from the mean), never through a rectangle that must stay whole
//! ([`Tiling::new`]'s `keep_whole`). Of portrait and landscape the one with fewer pages wins,
//! portrait on a tie. A [`Layout::Poster`] is one page of the picture's own size.

use crate::PrintError;
use crate::canvas::Rect;
use crate::drawing::{Drawing, text_width_cm};
use std::sync::Arc;

/// The white margin round every tile, cm (most printers cannot print the outer 5 mm; the
/// cut marks and the page's label stand in it).
pub const PAGE_MARGIN_CM: f64 = 1.2;
/// How far a tile's picture goes on beyond a cut line it shares with a neighbour, cm.
pub const OVERLAP_CM: f64 = 0.5;
/// How far a cut line stays from a rectangle that must stay whole, cm.
pub const KEEP_CLEAR_CM: f64 = 0.2;
/// Cut marks: their width, and how far they stay from the page's edge and the picture, cm.
const MARK_WIDTH_CM: f64 = 0.03;
const MARK_EDGE_CM: f64 = 0.35;
const MARK_GAP_CM: f64 = 0.2;
/// Grey of the page labels.
const LABEL_GREY: f64 = 0.25;
/// Most spans tried beyond the fewest that fit, before a tiling is given up.
const MORE_SPANS: usize = 8;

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

    /// Its name, `A4` or `A3`.
    pub fn name(self) -> &'static str {
        match self {
            Paper::A4 => "A4",
            Paper::A3 => "A3",
        }
    }
}

/// What a picture is printed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Tiles on sheets of this paper.
    Sheets(Paper),
    /// One page of the picture's own size plus margins (a print shop, a plotter).
    Poster,
}

/// The words printed on tiles and on the assembly sheet (English by default; a language's
/// words come from the caller).
#[derive(Debug, Clone, PartialEq)]
pub struct TileWords {
    /// On every page, after the picture's title and the tile's name.
    pub print_note: String,
    /// On every tile, at its foot.
    pub cut_note: String,
    /// The assembly sheet's heading, after the picture's title.
    pub assembly_title: String,
    /// The assembly sheet's steps, in order.
    pub assembly_steps: Vec<String>,
}

impl Default for TileWords {
    fn default() -> TileWords {
        TileWords {
            print_note: "print at 100 % (no \u{201c}fit to page\u{201d})".into(),
            cut_note: "Cut along the marks. Lay the tiles edge to edge, as on the assembly sheet, \
                       and tape them on the back."
                .into(),
            assembly_title: "how to put the map together".into(),
            assembly_steps: vec![
                "Print every page at 100 % (no \u{201c}fit to page\u{201d}). Check a tile with a \
                 ruler: the map is at true scale."
                    .into(),
                "Cut each tile along the short marks in its margin (or cut only its left and top \
                 edges and lay it over its neighbours: the picture goes on under the cut)."
                    .into(),
                "Lay the tiles out as in the picture above, A1 at the top left, and tape them \
                 together on the back."
                    .into(),
            ],
        }
    }
}

/// How a picture is cut into pages (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Tiling {
    /// Width and height of the picture, cm.
    pub content_cm: (f64, f64),
    /// Width and height of each page as it is printed, cm.
    pub page_cm: (f64, f64),
    /// The columns' spans across the picture, cm from its left edge, left to right.
    pub columns: Vec<(f64, f64)>,
    /// The rows' spans down the picture, cm from its top edge, top to bottom.
    pub rows: Vec<(f64, f64)>,
}

/// One tile of a [`Tiling`].
#[derive(Debug, Clone, PartialEq)]
pub struct Tile {
    /// Row, from the top, 1-based.
    pub row: usize,
    /// Column, from the left, 1-based.
    pub column: usize,
    /// Its name: the column's letter and the row's number (`A1` at the top left).
    pub name: String,
    /// The part of the picture it stands for (between its cut lines), picture cm.
    pub visible: Rect,
    /// The part of the picture printed on it (the visible part and the overlaps), picture cm.
    pub printed: Rect,
}

/// The letters of a column: A … Z, AA, AB, ….
pub fn column_letters(column: usize) -> String {
    let mut n = column;
    let mut s = Vec::new();
    while n > 0 {
        let d = (n - 1) % 26;
        s.push(b'A' + d as u8);
        n = (n - 1) / 26;
    }
    s.reverse();
    String::from_utf8(s).expect("ASCII letters")
}

/// The spans of an axis `length` long cut into pieces whose printed part (span plus the
/// overlap on every inner side) is at most `printable`, with no cut within `keep_clear` of an
/// interval of `keep`. `None` when no such cut exists with up to [`MORE_SPANS`] more spans
/// than the fewest.
fn split_axis(length: f64, printable: f64, keep: &[(f64, f64)]) -> Option<Vec<(f64, f64)>> {
    if length <= printable + 1e-9 {
        return Some(vec![(0.0, length)]);
    }
    // Positions in tenths of a millimetre would be finer than any printer; millimetres do.
    let step = 0.1;
    let positions = (length / step).floor() as usize;
    let at = |i: usize| i as f64 * step;
    let allowed: Vec<bool> = (0..=positions)
        .map(|i| {
            let x = at(i);
            x > 0.0
                && x < length
                && keep
                    .iter()
                    .all(|&(a, b)| x < a - KEEP_CLEAR_CM || x > b + KEEP_CLEAR_CM)
        })
        .collect();
    let end_max = printable - OVERLAP_CM;
    let middle_max = printable - 2.0 * OVERLAP_CM;
    if middle_max <= 0.0 {
        return None;
    }
    let fewest = 2 + ((length - 2.0 * end_max) / middle_max).ceil().max(0.0) as usize;
    let reach = |max: f64| (max / step + 1e-6).floor() as usize;
    for n in fewest..=fewest + MORE_SPANS {
        let mean = length / n as f64;
        let cost = |span: f64| (span - mean) * (span - mean);
        // best[k][i]: least cost of the first k + 1 spans with cut k at position i.
        let mut best = vec![vec![f64::INFINITY; positions + 1]; n - 1];
        let mut from = vec![vec![usize::MAX; positions + 1]; n - 1];
        for i in 1..=positions.min(reach(end_max)) {
            if allowed[i] {
                best[0][i] = cost(at(i));
            }
        }
        for k in 1..n - 1 {
            for i in 1..=positions {
                if !allowed[i] {
                    continue;
                }
                let lo = i.saturating_sub(reach(middle_max)).max(1);
                for j in lo..i {
                    let c = best[k - 1][j];
                    if c.is_finite() {
                        let total = c + cost(at(i) - at(j));
                        if total < best[k][i] {
                            best[k][i] = total;
                            from[k][i] = j;
                        }
                    }
                }
            }
        }
        let last = (1..=positions)
            .filter(|&i| best[n - 2][i].is_finite() && length - at(i) <= end_max + 1e-9)
            .min_by(|&a, &b| {
                let ca = best[n - 2][a] + cost(length - at(a));
                let cb = best[n - 2][b] + cost(length - at(b));
                ca.total_cmp(&cb)
            });
        if let Some(mut i) = last {
            let mut cuts = vec![at(i)];
            for k in (1..n - 1).rev() {
                i = from[k][i];
                cuts.push(at(i));
            }
            cuts.reverse();
            let mut spans = Vec::with_capacity(n);
            let mut start = 0.0;
            for c in cuts {
                spans.push((start, c));
                start = c;
            }
            spans.push((start, length));
            return Some(spans);
        }
    }
    None
}

impl Tiling {
    /// The tiling of a picture of `width_cm` × `height_cm` on `layout`, with no cut line
    /// through any rectangle of `keep_whole` (picture cm, y down).
    ///
    /// # Errors
    /// [`PrintError::BadSize`] for a size that is not positive, [`PrintError::CannotTile`] when
    /// the rectangles to keep whole leave no way to cut the picture.
    pub fn new(
        width_cm: f64,
        height_cm: f64,
        layout: Layout,
        keep_whole: &[Rect],
    ) -> Result<Tiling, PrintError> {
        for side in [width_cm, height_cm] {
            if !(side.is_finite() && side > 0.0) {
                return Err(PrintError::BadSize(side));
            }
        }
        let paper = match layout {
            Layout::Poster => {
                return Ok(Tiling {
                    content_cm: (width_cm, height_cm),
                    page_cm: (
                        width_cm + 2.0 * PAGE_MARGIN_CM,
                        height_cm + 2.0 * PAGE_MARGIN_CM,
                    ),
                    columns: vec![(0.0, width_cm)],
                    rows: vec![(0.0, height_cm)],
                });
            }
            Layout::Sheets(paper) => paper,
        };
        let xs: Vec<(f64, f64)> = keep_whole.iter().map(|r| (r.x0, r.x1)).collect();
        let ys: Vec<(f64, f64)> = keep_whole.iter().map(|r| (r.y0, r.y1)).collect();
        let (short, long) = paper.size_cm();
        let tiling = |pw: f64, ph: f64| {
            let columns = split_axis(width_cm, pw - 2.0 * PAGE_MARGIN_CM, &xs)?;
            let rows = split_axis(height_cm, ph - 2.0 * PAGE_MARGIN_CM, &ys)?;
            Some(Tiling {
                content_cm: (width_cm, height_cm),
                page_cm: (pw, ph),
                columns,
                rows,
            })
        };
        match (tiling(short, long), tiling(long, short)) {
            (Some(p), Some(l)) => Ok(if l.pages() < p.pages() { l } else { p }),
            (Some(t), None) | (None, Some(t)) => Ok(t),
            (None, None) => Err(PrintError::CannotTile {
                width_cm,
                height_cm,
                paper: paper.name(),
            }),
        }
    }

    /// Number of tiles (the assembly sheet not counted).
    pub fn pages(&self) -> usize {
        self.rows.len() * self.columns.len()
    }

    /// Whether the picture is one page (a poster, or a picture that fits the paper).
    pub fn is_single(&self) -> bool {
        self.pages() == 1
    }

    /// The tiles, row by row from the top left.
    pub fn tiles(&self) -> Vec<Tile> {
        let (nr, nc) = (self.rows.len(), self.columns.len());
        let mut tiles = Vec::with_capacity(self.pages());
        for (r, &(y0, y1)) in self.rows.iter().enumerate() {
            for (c, &(x0, x1)) in self.columns.iter().enumerate() {
                let grow = |first: bool, last: bool, a: f64, b: f64| {
                    (
                        if first { a } else { a - OVERLAP_CM },
                        if last { b } else { b + OVERLAP_CM },
                    )
                };
                let (px0, px1) = grow(c == 0, c + 1 == nc, x0, x1);
                let (py0, py1) = grow(r == 0, r + 1 == nr, y0, y1);
                tiles.push(Tile {
                    row: r + 1,
                    column: c + 1,
                    name: format!("{}{}", column_letters(c + 1), r + 1),
                    visible: Rect { x0, y0, x1, y1 },
                    printed: Rect {
                        x0: px0,
                        y0: py0,
                        x1: px1,
                        y1: py1,
                    },
                });
            }
        }
        tiles
    }

    /// The page of `tile`: its part of `content` at the margin, cut marks in the margin on
    /// every cut line, and labels naming `title` and the tile.
    ///
    /// # Errors
    /// [`PrintError::BadSize`] when the page has no positive size.
    pub fn tile_page(
        &self,
        tile: &Tile,
        content: &Arc<Drawing>,
        title: &str,
        words: &TileWords,
    ) -> Result<Drawing, PrintError> {
        let (pw, ph) = self.page_cm;
        let m = PAGE_MARGIN_CM;
        let mut page = Drawing::new(pw, ph)?;
        let (dx, dy) = (m - tile.printed.x0, m - tile.printed.y0);
        let shown = Rect::new(m, m, tile.printed.width(), tile.printed.height());
        page.place(content.clone(), (dx, dy), shown);
        let v = Rect {
            x0: tile.visible.x0 + dx,
            y0: tile.visible.y0 + dy,
            x1: tile.visible.x1 + dx,
            y1: tile.visible.y1 + dy,
        };
        // Marks in the margins on the extension of the four cut lines.
        let (top, bottom) = (shown.y0 - MARK_GAP_CM, shown.y1 + MARK_GAP_CM);
        let (left, right) = (shown.x0 - MARK_GAP_CM, shown.x1 + MARK_GAP_CM);
        for x in [v.x0, v.x1] {
            page.line((x, MARK_EDGE_CM), (x, top), MARK_WIDTH_CM, 0.0);
            page.line((x, bottom), (x, ph - MARK_EDGE_CM), MARK_WIDTH_CM, 0.0);
        }
        for y in [v.y0, v.y1] {
            page.line((MARK_EDGE_CM, y), (left, y), MARK_WIDTH_CM, 0.0);
            page.line((right, y), (pw - MARK_EDGE_CM, y), MARK_WIDTH_CM, 0.0);
        }
        if !self.is_single() {
            let label = format!(
                "{title} \u{b7} {} \u{b7} {} \u{d7} {} \u{b7} {}",
                tile.name,
                self.columns.len(),
                self.rows.len(),
                words.print_note
            );
            fit_line(&mut page, (v.x0 + 0.3, 0.3), v.width() - 0.6, 0.42, &label);
            fit_line(
                &mut page,
                (v.x0 + 0.3, ph - m + MARK_GAP_CM + 0.15),
                v.width() - 0.6,
                0.32,
                &words.cut_note,
            );
        } else {
            let label = format!("{title} \u{b7} {}", words.print_note);
            fit_line(&mut page, (v.x0 + 0.3, 0.3), v.width() - 0.6, 0.42, &label);
        }
        Ok(page)
    }

    /// Every page: the assembly sheet first when there are several tiles, then the tiles
    /// row by row.
    ///
    /// # Errors
    /// As [`tile_page`](Self::tile_page).
    pub fn pages_of(
        &self,
        content: &Arc<Drawing>,
        title: &str,
        words: &TileWords,
    ) -> Result<Vec<Drawing>, PrintError> {
        let mut pages = Vec::with_capacity(self.pages() + 1);
        if !self.is_single() {
            pages.push(self.assembly_page(content, title, words)?);
        }
        for tile in self.tiles() {
            pages.push(self.tile_page(&tile, content, title, words)?);
        }
        Ok(pages)
    }

    /// The assembly sheet: the whole picture small with the tile grid and each tile's name,
    /// and how to put the tiles together.
    ///
    /// # Errors
    /// [`PrintError::BadSize`] when the page has no positive size; [`PrintError::TextDoesNotFit`]
    /// when the steps are too long for the page.
    pub fn assembly_page(
        &self,
        content: &Arc<Drawing>,
        title: &str,
        words: &TileWords,
    ) -> Result<Drawing, PrintError> {
        let (pw, ph) = self.page_cm;
        let m = PAGE_MARGIN_CM;
        let mut page = Drawing::new(pw, ph)?;
        let heading = format!("{title}: {}", words.assembly_title);
        fit_line(&mut page, (m, m), pw - 2.0 * m, 0.8, &heading);
        let text_size = 0.45;
        let steps: Vec<String> = words
            .assembly_steps
            .iter()
            .enumerate()
            .map(|(i, s)| format!("{}. {s}", i + 1))
            .collect();
        let mut lines = 0;
        for s in &steps {
            lines += crate::drawing::wrap(s, text_size, pw - 2.0 * m)?.len();
        }
        let steps_height =
            crate::drawing::text_block_height(lines, text_size) + 0.3 * steps.len() as f64;
        let (w, h) = self.content_cm;
        let top = m + 1.5;
        let room = Rect::new(m, top, pw - 2.0 * m, ph - top - m - steps_height - 0.8);
        let scale = (room.width() / w).min(room.height() / h);
        let at = (room.x0 + (room.width() - w * scale) / 2.0, room.y0);
        page.place_scaled(
            content.clone(),
            at,
            scale,
            Rect::new(at.0, at.1, w * scale, h * scale),
        );
        let to_page = |x: f64, y: f64| (at.0 + x * scale, at.1 + y * scale);
        for tile in self.tiles() {
            let (x0, y0) = to_page(tile.visible.x0, tile.visible.y0);
            let (x1, y1) = to_page(tile.visible.x1, tile.visible.y1);
            let r = Rect { x0, y0, x1, y1 };
            page.stroke(
                crate::drawing::Path::rect(r),
                0.04,
                0.0,
                crate::drawing::Cap::Butt,
            );
            let size = (0.25 * r.width().min(r.height())).clamp(0.3, 1.0);
            let tw = text_width_cm(size, &tile.name);
            let plate = Rect::new(
                (x0 + x1) / 2.0 - tw / 2.0 - 0.15,
                (y0 + y1) / 2.0 - size / 2.0 - 0.1,
                tw + 0.3,
                size + 0.2,
            );
            page.fill(
                crate::drawing::Path::rounded_rect(plate, 0.1),
                crate::drawing::Paint::Grey(1.0),
            );
            page.text((plate.x0 + 0.15, plate.y0 + 0.1), size, &tile.name, 0.0);
        }
        let mut y = at.1 + h * scale + 0.8;
        for s in &steps {
            let used =
                page.text_in_box(Rect::new(m, y, pw - 2.0 * m, ph - m - y), text_size, s, 0.0)?;
            y += used + 0.3;
        }
        Ok(page)
    }
}

/// `text` on one line from `top_left`, at `size_cm` or smaller so that it fits `width_cm`.
fn fit_line(page: &mut Drawing, top_left: (f64, f64), width_cm: f64, size_cm: f64, text: &str) {
    let w = text_width_cm(size_cm, text);
    let size = if w > width_cm && w > 0.0 {
        size_cm * width_cm / w
    } else {
        size_cm
    };
    page.text(top_left, size, text, LABEL_GREY);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spans_ok(spans: &[(f64, f64)], length: f64, printable: f64) {
        assert_eq!(spans[0].0, 0.0);
        assert!((spans.last().unwrap().1 - length).abs() < 1e-9);
        for w in spans.windows(2) {
            assert_eq!(w[0].1, w[1].0, "spans meet");
        }
        let n = spans.len();
        for (i, &(a, b)) in spans.iter().enumerate() {
            let inner = usize::from(i > 0) + usize::from(i + 1 < n);
            assert!(
                b - a + inner as f64 * OVERLAP_CM <= printable + 1e-9,
                "span {i} of {spans:?} does not fit {printable}"
            );
        }
    }

    #[test]
    fn spans_are_few_and_equal() {
        // 99 cm on A4 portrait (18.6 cm printable): 6 spans of 16.5 cm.
        let spans = split_axis(99.0, 18.6, &[]).unwrap();
        spans_ok(&spans, 99.0, 18.6);
        assert_eq!(spans.len(), 6);
        for (a, b) in &spans {
            assert!((b - a - 16.5).abs() < 0.051, "{spans:?}");
        }
        // What fits is one span, overlap or not.
        assert_eq!(split_axis(18.6, 18.6, &[]).unwrap(), [(0.0, 18.6)]);
    }

    #[test]
    fn no_cut_goes_through_what_must_stay_whole() {
        // Names over every ideal cut line: the cuts move aside, or there is one span more.
        let keep = [
            (15.0, 19.0),
            (31.0, 35.0),
            (48.0, 52.0),
            (64.0, 68.0),
            (80.0, 84.0),
        ];
        let spans = split_axis(99.0, 18.6, &keep).unwrap();
        spans_ok(&spans, 99.0, 18.6);
        for &(_, cut) in &spans[..spans.len() - 1] {
            for &(a, b) in &keep {
                assert!(
                    cut < a - KEEP_CLEAR_CM || cut > b + KEEP_CLEAR_CM,
                    "{cut} in {a}..{b}"
                );
            }
        }
        // Something wider than a page's reach cannot be kept whole.
        assert!(split_axis(99.0, 18.6, &[(10.0, 40.0)]).is_none());
    }

    #[test]
    fn tiles_overlap_at_inner_cuts_only() {
        let t = Tiling::new(99.0, 77.0, Layout::Sheets(Paper::A4), &[]).unwrap();
        assert_eq!(
            (t.columns.len(), t.rows.len(), t.page_cm),
            (6, 3, (21.0, 29.7))
        );
        let tiles = t.tiles();
        assert_eq!(tiles.len(), 18);
        assert_eq!(tiles[0].name, "A1");
        assert_eq!(tiles[7].name, "B2");
        let first = &tiles[0];
        assert_eq!(first.printed.x0, 0.0);
        assert!((first.printed.x1 - first.visible.x1 - OVERLAP_CM).abs() < 1e-9);
        let middle = &tiles[7];
        assert!((middle.visible.x0 - middle.printed.x0 - OVERLAP_CM).abs() < 1e-9);
        for tile in &tiles {
            assert!(tile.printed.width() <= 21.0 - 2.0 * PAGE_MARGIN_CM + 1e-9);
            assert!(tile.printed.height() <= 29.7 - 2.0 * PAGE_MARGIN_CM + 1e-9);
        }
        // 88 × 33 cm: landscape A4 needs 4 × 2 tiles, portrait 5 × 2.
        let t = Tiling::new(88.0, 33.0, Layout::Sheets(Paper::A4), &[]).unwrap();
        assert_eq!((t.pages(), t.page_cm), (8, (29.7, 21.0)));
        let poster = Tiling::new(99.0, 77.0, Layout::Poster, &[]).unwrap();
        assert!(poster.is_single());
        assert_eq!(
            poster.page_cm,
            (99.0 + 2.0 * PAGE_MARGIN_CM, 77.0 + 2.0 * PAGE_MARGIN_CM)
        );
        assert_eq!(column_letters(1), "A");
        assert_eq!(column_letters(26), "Z");
        assert_eq!(column_letters(28), "AB");
    }
}
