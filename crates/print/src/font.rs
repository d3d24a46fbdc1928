//! The one font of every picture HPL draws: DejaVu Sans Mono, embedded so that no system font
//! is needed (its licence is in `assets/fonts/DejaVu-LICENSE.txt`). It covers the arrows
//! ↑ ↓ ↱ ↰ ↻ ↺ that the overlays and task cards print.

use ab_glyph::{Font, FontRef};
use std::sync::OnceLock;

static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSansMono.ttf");

/// The embedded font, parsed once.
pub fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).expect("the embedded font is valid"))
}

/// Where the capital letters stand in a line of the font, as fractions of its size (the
/// height that [`crate::Canvas::text`] is given): the distance from the top of the line to the
/// top of the capitals, and the capitals' height (from the outline of `H`).
pub(crate) fn capitals() -> (f64, f64) {
    static CAPITALS: OnceLock<(f64, f64)> = OnceLock::new();
    *CAPITALS.get_or_init(|| {
        let f = font();
        let outline = f.outline(f.glyph_id('H')).expect("the font has an H");
        // Outline bounds are in font units, y up: `min.y` holds the top of the glyph.
        let top = f64::from(outline.bounds.min.y);
        let size = f64::from(f.height_unscaled());
        ((f64::from(f.ascent_unscaled()) - top) / size, top / size)
    })
}

#[cfg(test)]
mod tests {
    use ab_glyph::Font;

    #[test]
    fn capitals_stand_inside_the_line() {
        let (top, height) = super::capitals();
        assert!(
            top > 0.1 && height > 0.5 && top + height < 0.85,
            "{top} {height}"
        );
    }

    #[test]
    fn the_font_has_the_arrows() {
        let font = super::font();
        for c in ['↑', '↓', '↱', '↰', '↻', '↺', 'A', '%'] {
            assert_ne!(font.glyph_id(c).0, 0, "missing glyph for {c}");
        }
    }
}
