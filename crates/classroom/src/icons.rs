//! The six arrows as big pictures (inline SVG), the same shapes children draw: the program
//! strip on the phone shows these, never symbol ids.

use hpl_core::Symbol;
use maud::{Markup, PreEscaped};

/// The SVG path (in a 0..100 box, y down) of a symbol's shaft, and its head as a polygon.
fn shape(symbol: Symbol) -> (&'static str, &'static str) {
    match symbol {
        Symbol::Up => ("M50 88 L50 26", "50,8 30,34 70,34"),
        Symbol::Down => ("M50 12 L50 74", "50,92 30,66 70,66"),
        // ↱: up, then right.
        Symbol::ForwardRight => ("M28 90 L28 36 Q28 28 36 28 L70 28", "90,28 66,10 66,46"),
        // ↰: up, then left.
        Symbol::ForwardLeft => ("M72 90 L72 36 Q72 28 64 28 L30 28", "10,28 34,10 34,46"),
        // ↻: most of a circle, clockwise from the top right round to the top left, the head
        // there pointing on (up and right).
        Symbol::RotateRight => (
            "M70.6 29.5 A32 32 0 1 1 29.4 29.5",
            "43.3,18 36.4,37.9 22.4,21",
        ),
        // ↺: the mirror image.
        Symbol::RotateLeft => (
            "M29.4 29.5 A32 32 0 1 0 70.6 29.5",
            "56.7,18 63.6,37.9 77.6,21",
        ),
    }
}

/// A symbol's arrow as an SVG element of class `arrow`.
pub fn arrow(symbol: Symbol) -> Markup {
    let (shaft, head) = shape(symbol);
    PreEscaped(format!(
        r#"<svg class="arrow" viewBox="0 0 100 100" aria-hidden="true"><path d="{shaft}" fill="none" stroke="currentColor" stroke-width="10" stroke-linecap="round" stroke-linejoin="round"/><polygon points="{head}" fill="currentColor"/></svg>"#
    ))
}

/// Every arrow's SVG by symbol id, for the page's script (the strip is redrawn there).
pub fn all() -> serde_json::Value {
    Symbol::ALL
        .iter()
        .map(|s| (s.id().to_owned(), serde_json::Value::String(arrow(*s).0)))
        .collect::<serde_json::Map<_, _>>()
        .into()
}
