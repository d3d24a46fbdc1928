//! Names of places, maps and arrows in each language.
//!
//! A place on a shipped map has a message `place-<map>-<location>` whose value is its name
//! ("Genève", "das Haus") and whose attribute `.at` is the phrase that puts something there in
//! a sentence ("à Genève", "beim Haus"): sentences use the phrase, so that French contracts
//! "à le puits" to "au puits" and German chooses "in Bern" or "bei der Mühle". A location id
//! of a letter and a number (`a1`) on any map is a grid cell ("A1", "sur la case A1"); any
//! other id is tidied ("new_town" → "New Town") and put in `place-any`.

use hpl_core::Symbol;

use crate::Language;
use crate::catalogue::{Arg, WordsError, has_message, words};

/// A place's name in `language`: "Genève" for (`justhink`, `geneve`) in French, "das Haus"
/// for (`line`, `home`) in German, "A1" for a grid cell, "New Town" for an unknown `new_town`.
pub fn place_name(language: Language, map: &str, location: &str) -> String {
    place(language, map, location, None, &mut Vec::new())
}

/// The phrase that puts something at a place, as sentences use it: "in Geneva", "au puits",
/// "auf dem Feld A3", "a Ginevra".
pub fn place_at(language: Language, map: &str, location: &str) -> String {
    place(language, map, location, Some("at"), &mut Vec::new())
}

pub(crate) fn place(
    language: Language,
    map: &str,
    location: &str,
    attr: Option<&str>,
    errors: &mut Vec<WordsError>,
) -> String {
    let id = format!("place-{map}-{location}");
    // English has every place the catalogue knows; another language missing one falls back
    // to English (and the tests fail).
    if has_message(Language::En, &id) {
        return words(language, &id, attr, &[], errors);
    }
    if let Some(cell) = cell(location) {
        return words(
            language,
            "place-cell",
            attr,
            &[("cell", Arg::Text(cell))],
            errors,
        );
    }
    words(
        language,
        "place-any",
        attr,
        &[("name", Arg::Text(tidy(location)))],
        errors,
    )
}

/// `a1`, `E4`, `c12` → "A1", "E4", "C12".
fn cell(location: &str) -> Option<String> {
    let mut chars = location.chars();
    let letter = chars.next().filter(|c| c.is_ascii_alphabetic())?;
    let digits: String = chars.collect();
    let is_number = (1..=2).contains(&digits.len()) && digits.chars().all(|c| c.is_ascii_digit());
    is_number.then(|| format!("{}{digits}", letter.to_ascii_uppercase()))
}

/// `st_gallen` → "St Gallen": underscores become spaces, each word starts with a capital.
fn tidy(id: &str) -> String {
    id.split('_')
        .filter(|w| !w.is_empty())
        .map(|w| {
            let mut chars = w.chars();
            match chars.next() {
                Some(first) => first.to_uppercase().chain(chars).collect(),
                None => String::new(),
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A shipped map's title ("Villes suisses"); `None` for a map the catalogue does not know.
pub fn map_title(language: Language, map: &str) -> Option<String> {
    map_message(language, map, "title")
}

/// A shipped map's one-line description; `None` for a map the catalogue does not know.
pub fn map_description(language: Language, map: &str) -> Option<String> {
    map_message(language, map, "description")
}

fn map_message(language: Language, map: &str, part: &str) -> Option<String> {
    let id = format!("map-{map}-{part}");
    has_message(Language::En, &id).then(|| words(language, &id, None, &[], &mut Vec::new()))
}

/// What an arrow does, in words: "turn left", "virage à droite".
pub fn arrow_name(language: Language, symbol: Symbol) -> String {
    words(
        language,
        &format!("arrow-{}", symbol.id()),
        None,
        &[],
        &mut Vec::new(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swiss_towns_have_their_names_in_each_language() {
        let cases = [
            ("geneve", ["Geneva", "Genève", "Genf", "Ginevra"]),
            ("luzern", ["Lucerne", "Lucerne", "Luzern", "Lucerna"]),
            (
                "st_gallen",
                ["St. Gallen", "Saint-Gall", "St. Gallen", "San Gallo"],
            ),
            ("chur", ["Chur", "Coire", "Chur", "Coira"]),
            ("basel", ["Basel", "Bâle", "Basel", "Basilea"]),
        ];
        for (id, names) in cases {
            for (language, name) in Language::ALL.into_iter().zip(names) {
                assert_eq!(
                    place_name(language, "justhink", id),
                    name,
                    "{language} {id}"
                );
            }
        }
        assert_eq!(place_at(Language::Fr, "justhink", "geneve"), "à Genève");
        assert_eq!(place_at(Language::De, "justhink", "zurich"), "in Zürich");
    }

    #[test]
    fn line_places_are_words_with_their_articles() {
        assert_eq!(place_name(Language::Fr, "line", "home"), "la maison");
        assert_eq!(place_name(Language::De, "line", "home"), "das Haus");
        assert_eq!(place_at(Language::Fr, "line", "well"), "au puits");
        assert_eq!(place_at(Language::De, "line", "mill"), "bei der Mühle");
        assert_eq!(place_at(Language::It, "line", "tree"), "all'albero");
    }

    #[test]
    fn cells_and_unknown_places_are_tidied() {
        assert_eq!(place_name(Language::En, "grid", "a1"), "A1");
        assert_eq!(place_at(Language::De, "grid", "e4"), "auf dem Feld E4");
        assert_eq!(place_name(Language::Fr, "my-map", "c12"), "C12");
        assert_eq!(place_name(Language::En, "my-map", "new_town"), "New Town");
        assert_eq!(place_at(Language::It, "my-map", "old__mill_"), "a Old Mill");
        assert_eq!(place_name(Language::En, "my-map", "a123"), "A123");
        // An id that cannot be a Fluent identifier is tidied, not looked up.
        assert_eq!(place_name(Language::En, "line", "zürich see"), "Zürich see");
        assert_eq!(place_name(Language::De, "justhink", "lugano"), "Lugano");
    }

    #[test]
    fn maps_and_arrows_have_words() {
        assert_eq!(
            map_title(Language::De, "justhink").unwrap(),
            "Schweizer Städte"
        );
        assert_eq!(map_title(Language::En, "nowhere"), None);
        assert_eq!(
            arrow_name(Language::Fr, Symbol::RotateLeft),
            "tourner à gauche"
        );
        assert_eq!(
            arrow_name(Language::En, Symbol::ForwardRight),
            "curve right"
        );
    }
}
