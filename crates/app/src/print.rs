//! The class's printed materials with their words: the map's tiles and assembly sheet, the
//! task cards and the teacher's sheet, the blank arrow cards, the program sheet and the rule
//! card, as drawings in a language. `hpl print` writes them to files; the classroom app's
//! print centre sends them as PDF. The drawings come from hpl-print and hpl-playground, every
//! word from hpl-words (the drawing crates know no language).

use std::sync::Arc;

use hpl_core::Symbol;
use hpl_playground::Map;
use hpl_playground::print::{AnswerRow, TaskCardWords, answer_key, task_card, thumbnail_ground};
use hpl_playground::render::{self, Layout, MapStyle};
use hpl_playground::tasks::{self, Task};
use hpl_print::cards::{self, RuleWords};
use hpl_print::drawing::Drawing;
use hpl_print::{TileWords, Tiling};
use hpl_words::{Arg, Language, message};

use crate::AppError;

/// The words on a map's tiles and its assembly sheet.
pub fn tile_words(lang: Language) -> TileWords {
    let sheet = hpl_words::assembly_sheet(lang);
    TileWords {
        print_note: message(lang, "print-print-note", &[]),
        cut_note: message(lang, "print-cut-along-marks", &[]),
        assembly_title: sheet.title,
        assembly_steps: sheet.lines,
    }
}

/// How `map` is printed in `lang`: its places under their names in that language.
pub fn map_style(map: &Map, ink_saver: bool, lang: Language) -> MapStyle {
    MapStyle {
        ink_saver,
        labels: map
            .locations
            .iter()
            .map(|l| {
                (
                    l.name.clone(),
                    hpl_words::place_name(lang, &map.name, &l.name),
                )
            })
            .collect(),
        no_names: false,
    }
}

/// The map's title in `lang`, else its own.
pub fn map_title(map: &Map, lang: Language) -> String {
    hpl_words::map_title(lang, &map.name).unwrap_or_else(|| {
        if map.title.is_empty() {
            map.name.clone()
        } else {
            map.title.clone()
        }
    })
}

/// The rule card in `lang`.
pub fn rule_card(lang: Language) -> Result<Drawing, AppError> {
    let words = hpl_words::rule_card(lang);
    let rule = RuleWords {
        title: words.title,
        arrows: Symbol::ALL
            .iter()
            .map(|&s| (s.arrow(), hpl_words::arrow_name(lang, s)))
            .collect(),
        rules: words.lines,
        gap_label: message(lang, "print-gap-label", &[]),
    };
    Ok(cards::rule_card(&rule)?)
}

/// The answer key of `task` as arrows, for the teacher's sheet.
fn answer_of(task: &Task) -> Result<String, AppError> {
    let answer = task.answer_program()?;
    Ok(answer.to_arrows())
}

/// The words of `task`'s card.
fn card_words(lang: Language, number: usize, task: &Task, map: &Map) -> TaskCardWords {
    let place = |loc: &str| hpl_words::place_name(lang, &map.name, loc);
    let mut rules = Vec::new();
    if !task.must_use.is_empty() {
        let arrows: Vec<String> = task
            .must_use
            .iter()
            .map(|&s| format!("{} {}", s.arrow(), hpl_words::arrow_name(lang, s)))
            .collect();
        rules.push(message(
            lang,
            "print-rule-must-use",
            &[("arrows", Arg::from(arrows.join(", ").as_str()))],
        ));
    }
    if let Some(n) = task.max_steps {
        rules.push(message(
            lang,
            "print-rule-max-steps",
            &[("max_steps", Arg::from(n))],
        ));
    }
    if let Some(b) = task.budget {
        rules.push(message(
            lang,
            "print-rule-budget",
            &[(
                "budget",
                Arg::from(hpl_words::format_integer(lang, i64::from(b)).as_str()),
            )],
        ));
    }
    if task.best_within_percent.is_some() {
        rules.push(message(lang, "print-rule-best", &[]));
    }
    TaskCardWords {
        number: message(lang, "print-task-number", &[("number", Arg::from(number))]),
        title: hpl_words::task_title(lang, &task.id).unwrap_or_else(|| task.title.clone()),
        story: hpl_words::task_text(lang, &task.id).unwrap_or_else(|| task.text.clone()),
        start: message(
            lang,
            "print-start-at",
            &[("place", Arg::from(place(&task.from).as_str()))],
        ),
        goal: message(
            lang,
            "print-goal-at",
            &[("place", Arg::from(place(&task.to).as_str()))],
        ),
        rules,
        write_on: message(lang, "print-write-on", &[]),
        start_name: message(lang, "print-start", &[]),
        goal_name: message(lang, "print-goal", &[]),
    }
}

/// Every task's card, two to an A4 page, then the teacher's sheet.
pub fn task_pages(lang: Language) -> Result<Vec<Drawing>, AppError> {
    let all = tasks::all()?;
    let mut grounds: Vec<(String, Map, Arc<Drawing>)> = Vec::new();
    let mut cards_made = Vec::new();
    let mut rows = Vec::new();
    for (i, task) in all.iter().enumerate() {
        if !grounds.iter().any(|g| g.0 == task.map) {
            let map = task.load_map()?;
            let ground = thumbnail_ground(&map)?;
            grounds.push((task.map.clone(), map, ground));
        }
        let (_, map, ground) = grounds
            .iter()
            .find(|g| g.0 == task.map)
            .expect("the task's map was loaded above");
        let start = task.start(map)?;
        let goal = map.location(&task.to).map(|l| (l.x, l.y)).ok_or_else(|| {
            AppError::Printing(format!(
                "task {}: no place {:?} on {}",
                task.id, task.to, map.name
            ))
        })?;
        let words = card_words(lang, i + 1, task, map);
        let card = task_card(map, ground, start, goal, &words)?;
        cards_made.push(Arc::new(card));
        let place = |loc: &str| hpl_words::place_name(lang, &map.name, loc);
        rows.push(AnswerRow {
            number: (i + 1).to_string(),
            title: words.title.clone(),
            route: message(
                lang,
                "print-task-route",
                &[
                    ("map", Arg::from(map_title(map, lang).as_str())),
                    ("from", Arg::from(place(&task.from).as_str())),
                    ("to", Arg::from(place(&task.to).as_str())),
                ],
            ),
            program: answer_of(task)?,
            cost: words.rules.join("; "),
            note: hpl_words::task_teacher(lang, &task.id).unwrap_or_else(|| task.teacher.clone()),
        });
    }
    let mut pages = Vec::new();
    for pair in cards_made.chunks(2) {
        pages.push(cards::two_up(&pair[0], pair.get(1))?);
    }
    let headings = [
        message(lang, "print-key-number", &[]),
        message(lang, "print-key-task", &[]),
        message(lang, "print-key-program", &[]),
        message(lang, "print-key-rules", &[]),
    ];
    let key = answer_key(
        &message(lang, "print-teacher-title", &[]),
        [&headings[0], &headings[1], &headings[2], &headings[3]],
        &rows,
    )?;
    pages.extend(key);
    Ok(pages)
}

/// A map at true scale on `layout`, its places named in `lang`: the pages (the tiles,
/// labelled with the map's title in that language, then the assembly sheet; or one poster
/// page) and their tiling.
///
/// # Errors
/// [`AppError::Print`] for a map too large to draw or a page that cannot be laid out.
pub fn map_print(
    map: &Map,
    layout: Layout,
    ink_saver: bool,
    lang: Language,
) -> Result<(Vec<Drawing>, Tiling), AppError> {
    let style = map_style(map, ink_saver, lang);
    let words = tile_words(lang);
    let title = map_title(map, lang);
    let print = render::print_map(map, layout, &style, &words)?;
    let pages = if title == map.name {
        print.pages
    } else {
        print.tiling.pages_of(&print.drawing, &title, &words)?
    };
    Ok((pages, print.tiling))
}

/// The blank arrow cards, nine to an A4 page, with their caption in `lang`.
///
/// # Errors
/// [`AppError::Print`] when the page cannot be drawn.
pub fn blank_cards(lang: Language) -> Result<Drawing, AppError> {
    Ok(cards::card_page(&message(
        lang,
        "print-blank-cards-caption",
        &[],
    ))?)
}

/// The program sheet, with its caption in `lang`.
///
/// # Errors
/// [`AppError::Print`] when the page cannot be drawn.
pub fn program_sheet(lang: Language) -> Result<Drawing, AppError> {
    Ok(cards::sheet_page(&message(
        lang,
        "print-sheet-template-caption",
        &[],
    ))?)
}

/// Two rule cards on an A4 page (cut along the middle).
///
/// # Errors
/// [`AppError::Print`] when the page cannot be drawn.
pub fn rule_page(lang: Language) -> Result<Drawing, AppError> {
    let card = Arc::new(rule_card(lang)?);
    Ok(cards::two_up(&card, Some(&card))?)
}
