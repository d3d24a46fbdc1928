//! Figures for teachers and printed cards, written the same way in every language but for the
//! decimal separator.
//!
//! Thousands are grouped with a no-break space from 10 000 on (as the SI and ISO 80000 write
//! them: the same in all four languages, where commas, points and apostrophes would each be
//! read differently), a minus is U+2212, and decimals take a point in English and a comma in
//! French, German and Italian (as Swiss schools teach them).

use crate::Language;

const NO_BREAK_SPACE: char = '\u{a0}';
const MINUS: char = '\u{2212}';

/// An integer: `5138`, `12 500` (a no-break space), `−135`.
pub fn format_integer(_language: Language, value: i64) -> String {
    let digits = value.unsigned_abs().to_string();
    let grouped = if digits.len() > 4 {
        let mut out = String::new();
        for (i, c) in digits.chars().enumerate() {
            if i > 0 && (digits.len() - i).is_multiple_of(3) {
                out.push(NO_BREAK_SPACE);
            }
            out.push(c);
        }
        out
    } else {
        digits
    };
    if value < 0 {
        format!("{MINUS}{grouped}")
    } else {
        grouped
    }
}

/// A decimal rounded to `decimals` places, trailing zeros after the separator dropped:
/// `4.9`, `4,9`, `10` (not `10.0`), `−0,5`. A value that rounds to zero has no sign.
pub fn format_decimal(language: Language, value: f64, decimals: usize) -> String {
    if !value.is_finite() {
        return value.to_string();
    }
    let text = format!("{:.*}", decimals, value.abs());
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    let (whole, fraction) = match text.split_once('.') {
        Some((w, f)) => (w, Some(f)),
        None => (text.as_str(), None),
    };
    let whole: i64 = whole.parse().unwrap_or(i64::MAX);
    let mut out = format_integer(language, whole);
    if let Some(f) = fraction {
        out.push(match language {
            Language::En => '.',
            Language::Fr | Language::De | Language::It => ',',
        });
        out.push_str(f);
    }
    let is_zero = text.chars().all(|c| c == '0' || c == '.');
    if value < 0.0 && !is_zero {
        out.insert(0, MINUS);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_group_from_ten_thousand() {
        let en = Language::En;
        assert_eq!(format_integer(en, 0), "0");
        assert_eq!(format_integer(en, 5138), "5138");
        assert_eq!(format_integer(en, 12_500), "12\u{a0}500");
        assert_eq!(format_integer(en, 1_234_567), "1\u{a0}234\u{a0}567");
        assert_eq!(format_integer(Language::De, -135), "\u{2212}135");
        assert_eq!(format_integer(en, -10_000), "\u{2212}10\u{a0}000");
    }

    #[test]
    fn decimals_take_the_languages_separator() {
        assert_eq!(format_decimal(Language::En, 4.86, 1), "4.9");
        assert_eq!(format_decimal(Language::Fr, 4.86, 1), "4,9");
        assert_eq!(format_decimal(Language::De, 10.0, 1), "10");
        assert_eq!(format_decimal(Language::It, 55.04, 1), "55");
        assert_eq!(format_decimal(Language::De, -135.1, 0), "\u{2212}135");
        assert_eq!(format_decimal(Language::En, -0.04, 1), "0");
        assert_eq!(format_decimal(Language::Fr, 12_345.67, 1), "12\u{a0}345,7");
    }
}
