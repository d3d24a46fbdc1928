//! Speed of printing the largest shipped map (`justhink`, 99 × 77 cm) as a PDF: A4 tiles with
//! the assembly sheet, and one poster page, each with the names and with the ink saver.
//! Run with `cargo bench -p hpl-playground --bench print`.

use hpl_playground::Map;
use hpl_playground::render::{self, Layout, MapStyle, Paper};
use hpl_print::TileWords;
use std::sync::OnceLock;

fn main() {
    divan::main();
}

fn map() -> &'static Map {
    static M: OnceLock<Map> = OnceLock::new();
    M.get_or_init(|| Map::builtin("justhink").expect("shipped map"))
}

fn pdf(layout: Layout, ink_saver: bool) -> usize {
    let style = MapStyle {
        ink_saver,
        ..MapStyle::default()
    };
    let print = render::print_map(map(), layout, &style, &TileWords::default()).expect("print");
    hpl_print::pdf::write(&print.pages).len()
}

/// Tiles on A4 and the assembly sheet, one PDF.
#[divan::bench(sample_count = 10)]
fn a4_tiles() -> usize {
    pdf(Layout::Sheets(Paper::A4), false)
}

/// The same with the ink saver's hatch.
#[divan::bench(sample_count = 10)]
fn a4_tiles_ink_saver() -> usize {
    pdf(Layout::Sheets(Paper::A4), true)
}

/// One page of the map's own size.
#[divan::bench(sample_count = 10)]
fn poster() -> usize {
    pdf(Layout::Poster, false)
}
