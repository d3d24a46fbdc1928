//! Words for printed materials and the picture of a run: legends, labels, the assembly sheet
//! and the rule card (ids `print-…`, listed in the crate's documentation).

use serde::Serialize;

use hpl_playground::Map;
use hpl_playground::run_picture::RunLegend;

use crate::Language;
use crate::catalogue::{Arg, has_message, words};

/// A titled list of short lines: the rule card, the assembly sheet.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Instructions {
    /// The title.
    pub title: String,
    /// The lines, in order.
    pub lines: Vec<String>,
}

fn instructions(language: Language, stem: &str) -> Instructions {
    let mut errors = Vec::new();
    let title = words(language, &format!("{stem}-title"), None, &[], &mut errors);
    let lines = (1..)
        .map(|i| format!("{stem}-{i}"))
        .take_while(|id| has_message(Language::En, id))
        .map(|id| words(language, &id, None, &[], &mut errors))
        .collect();
    Instructions { title, lines }
}

/// The rule card for children: how to draw a program that HPL reads (`print-rule-card-…`).
pub fn rule_card(language: Language) -> Instructions {
    instructions(language, "print-rule-card")
}

/// How to put a map's pages together (`print-assembly-…`), for the adult who prints it.
pub fn assembly_sheet(language: Language) -> Instructions {
    instructions(language, "print-assembly")
}

/// A page's short number: "Page 2/3" (row 2, column 3).
pub fn page_number(language: Language, row: usize, column: usize) -> String {
    words(
        language,
        "print-page",
        None,
        &[("row", Arg::from(row)), ("column", Arg::from(column))],
        &mut Vec::new(),
    )
}

/// A tiled page's label: "Swiss towns: page 2 of 6, row 1, column 2 – print at 100 %, cut
/// along the marks".
pub fn page_label(
    language: Language,
    title: &str,
    page: usize,
    total: usize,
    row: usize,
    column: usize,
) -> String {
    words(
        language,
        "print-page-label",
        None,
        &[
            ("title", Arg::from(title)),
            ("page", Arg::from(page)),
            ("total", Arg::from(total)),
            ("row", Arg::from(row)),
            ("column", Arg::from(column)),
        ],
        &mut Vec::new(),
    )
}

/// The words of a run's picture on `map` (`print-legend-…`, `print-energy`, the places'
/// names).
pub fn run_legend(language: Language, map: &Map) -> RunLegend {
    let say = |id: &str| words(language, id, None, &[], &mut Vec::new());
    RunLegend {
        places: map
            .locations
            .iter()
            .map(|l| {
                (
                    l.name.clone(),
                    crate::place_name(language, &map.name, &l.name),
                )
            })
            .collect(),
        start: say("print-legend-start"),
        end: say("print-legend-end"),
        path: say("print-legend-path"),
        step: say("print-legend-step"),
        left_map: say("print-legend-left-map"),
        out_of_energy: say("print-legend-out-of-energy"),
        energy: say("print-energy"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_run_legend_is_in_every_language() {
        let map = Map::builtin("justhink").unwrap();
        let en = run_legend(Language::En, &map);
        assert_eq!(en.start, "start");
        assert_eq!(en.places["st_gallen"], "St. Gallen");
        assert_eq!(run_legend(Language::It, &map).places["geneve"], "Ginevra");
        for language in Language::ALL {
            let legend = run_legend(language, &map);
            for words in [&legend.start, &legend.end, &legend.left_map, &legend.energy] {
                assert!(!words.is_empty() && !words.starts_with("print-"), "{words}");
            }
            if language != Language::En {
                assert_ne!(legend.left_map, en.left_map, "{language}");
            }
        }
    }

    #[test]
    fn cards_and_sheets_have_their_lines_in_every_language() {
        for language in Language::ALL {
            let card = rule_card(language);
            assert!((5..=7).contains(&card.lines.len()), "{language}: {card:?}");
            assert!(
                card.lines.iter().all(|l| l.chars().count() <= 70),
                "{card:?}"
            );
            let sheet = assembly_sheet(language);
            assert_eq!(sheet.lines.len(), 5, "{language}: {sheet:?}");
        }
        assert_eq!(page_number(Language::De, 2, 3), "Seite 2/3");
        assert_eq!(
            page_label(Language::En, "Swiss towns", 2, 6, 1, 2),
            "Swiss towns: page 2 of 6, row 1, column 2 – print at 100\u{a0}%, cut along the marks"
        );
        assert_eq!(
            page_label(Language::Fr, "La route", 1, 2, 1, 1),
            "La route\u{a0}: page 1 sur 2, rangée 1, colonne 1 – imprimer à 100\u{a0}%, découper le long des repères"
        );
    }
}
