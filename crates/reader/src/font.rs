//! The one font used in pictures (DejaVu Sans Mono, embedded so no system font is needed; its
//! licence is in `assets/fonts/DejaVu-LICENSE.txt`). It covers the arrows ↑ ↓ ↱ ↰ ↻ ↺.

use ab_glyph::FontRef;
use std::sync::OnceLock;

static FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSansMono.ttf");

/// The embedded font, parsed once.
pub fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).expect("embedded font is valid"))
}

#[cfg(test)]
mod tests {
    use ab_glyph::Font;

    #[test]
    fn font_has_the_arrows() {
        let font = super::font();
        for c in ['↑', '↓', '↱', '↰', '↻', '↺'] {
            assert_ne!(font.glyph_id(c).0, 0, "missing glyph for {c}");
        }
    }
}
