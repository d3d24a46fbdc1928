//! Feedback, outcome by outcome and clause by clause, in every language, with the catalogue's
//! errors collected (the public functions drop them).

use hpl_core::Symbol;
use hpl_playground::outcome::{Outcome, Unmet};
use hpl_playground::{Map, PoseDeg};

use crate::catalogue::WordsError;
use crate::feedback::{child, teacher};
use crate::places::place;
use crate::tasks::task_words;
use crate::*;

/// A number for each variant: a new variant stops this from compiling until the samples
/// below cover it.
fn outcome_kind(o: &Outcome) -> usize {
    match o {
        Outcome::ReachedBest { .. } => 0,
        Outcome::ReachedMore { .. } => 1,
        Outcome::Reached { .. } => 2,
        Outcome::LeftMap { .. } => 3,
        Outcome::OutOfEnergy { .. } => 4,
        Outcome::WrongPlace { .. } => 5,
    }
}

fn unmet_kind(u: &Unmet) -> usize {
    match u {
        Unmet::MustUse { .. } => 0,
        Unmet::TooManyArrows { .. } => 1,
        Unmet::OverBudget { .. } => 2,
        Unmet::FarFromBest { .. } => 3,
    }
}

/// Every outcome, with the large energy figures of real runs (which must not reach a child).
fn outcomes(target: &str, elsewhere: &str) -> Vec<Outcome> {
    vec![
        Outcome::ReachedBest { energy: 4900 },
        Outcome::ReachedMore {
            energy: 5138,
            best: 4900,
            first_costly_step: Some(3),
        },
        Outcome::ReachedMore {
            energy: 13_200,
            best: 11_500,
            first_costly_step: None,
        },
        Outcome::ReachedMore {
            energy: 10_021,
            best: 4012,
            first_costly_step: Some(12),
        },
        Outcome::Reached { energy: 5138 },
        Outcome::LeftMap { step: 4 },
        Outcome::OutOfEnergy { step: 17 },
        Outcome::WrongPlace {
            stopped_at: Some(elsewhere.to_string()),
            target: target.to_string(),
        },
        Outcome::WrongPlace {
            stopped_at: None,
            target: target.to_string(),
        },
    ]
}

fn unmets() -> Vec<Unmet> {
    vec![
        Unmet::MustUse {
            symbols: vec![Symbol::RotateLeft, Symbol::RotateRight],
        },
        Unmet::MustUse {
            symbols: vec![Symbol::ForwardLeft],
        },
        Unmet::MustUse {
            symbols: vec![Symbol::Up, Symbol::RotateLeft, Symbol::RotateRight],
        },
        Unmet::TooManyArrows {
            used: 5,
            allowed: 3,
        },
        Unmet::TooManyArrows {
            used: 2,
            allowed: 1,
        },
        Unmet::OverBudget {
            energy: 13_200,
            budget: 12_500,
        },
        Unmet::OverBudget {
            energy: 15_800,
            budget: 12_500,
        },
        Unmet::OverBudget {
            energy: 25_000,
            budget: 12_500,
        },
        Unmet::FarFromBest {
            energy: 5138,
            best: 4900,
            percent: 3.0,
        },
    ]
}

/// (map, target, another place) on each shipped map, and on a map the catalogue does not
/// know.
const PLACES: [(&str, &str, &str); 4] = [
    ("line", "well", "mill"),
    ("grid", "e4", "c3"),
    ("justhink", "st_gallen", "zurich"),
    ("playground", "old_mill", "a7"),
];

const PROGRAM: [Symbol; 5] = [
    Symbol::Up,
    Symbol::Up,
    Symbol::ForwardRight,
    Symbol::RotateLeft,
    Symbol::Down,
];

/// Panics unless `text` is fit for a child: something said, nothing left of Fluent, no figure
/// above 30 (energy, percent), no units, no degrees.
fn assert_for_a_child(text: &str) {
    assert!(!text.trim().is_empty());
    assert!(!text.contains('{') && !text.contains('}'), "{text}");
    let mut number = String::new();
    for c in text.chars().chain(std::iter::once(' ')) {
        if c.is_ascii_digit() {
            number.push(c);
        } else if !number.is_empty() {
            let n: u64 = number.parse().unwrap();
            assert!(n <= 30, "a figure ({n}) for a child: {text}");
            number.clear();
        }
    }
    for unit in ["cm", "°", "%", "energy 5"] {
        assert!(!text.contains(unit), "`{unit}` for a child: {text}");
    }
}

fn no_errors(errors: &[WordsError], what: &str) {
    assert!(errors.is_empty(), "{what}: {errors:?}");
}

#[test]
fn the_samples_cover_every_variant() {
    let mut outcome_seen = [false; 6];
    for o in outcomes("a", "b") {
        outcome_seen[outcome_kind(&o)] = true;
    }
    assert!(outcome_seen.iter().all(|&s| s), "{outcome_seen:?}");
    let mut unmet_seen = [false; 4];
    for u in unmets() {
        unmet_seen[unmet_kind(&u)] = true;
    }
    assert!(unmet_seen.iter().all(|&s| s), "{unmet_seen:?}");
}

#[test]
fn every_outcome_and_clause_reads_in_every_language() {
    for language in Language::ALL {
        for (map, target, elsewhere) in PLACES {
            for about_energy in [true, false] {
                for program in [&PROGRAM[..], &[]] {
                    let context = Context::new(map, target)
                        .with_program(program)
                        .about_energy(about_energy)
                        .with_pose(PoseDeg {
                            x: 55.04,
                            y: -3.0,
                            theta_deg: -135.1,
                        });
                    for outcome in outcomes(target, elsewhere) {
                        let what = format!("{language} {map} {outcome:?}");
                        let mut errors = Vec::new();
                        let c = child(language, &outcome, &[], true, &context, &mut errors);
                        no_errors(&errors, &what);
                        assert!(!c.sentences.is_empty() && c.sentences.len() <= 3, "{what}");
                        assert_for_a_child(&c.text());
                        let t = teacher(language, &outcome, &[], None, &context, &mut errors);
                        no_errors(&errors, &what);
                        assert!(t.lines.iter().all(|l| !l.is_empty() && !l.contains('{')));
                    }
                    let outcome = Outcome::ReachedBest { energy: 100 };
                    for clause in unmets() {
                        let what = format!("{language} {map} {clause:?}");
                        let mut errors = Vec::new();
                        let unmet = [clause];
                        let c = child(language, &outcome, &unmet, false, &context, &mut errors);
                        no_errors(&errors, &what);
                        assert_for_a_child(&c.text());
                        let t = teacher(
                            language,
                            &outcome,
                            &unmet,
                            Some(false),
                            &context,
                            &mut errors,
                        );
                        no_errors(&errors, &what);
                        assert!(t.lines.iter().all(|l| !l.is_empty() && !l.contains('{')));
                    }
                }
            }
        }
    }
}

fn sample_child(language: Language, outcome: &Outcome, about_energy: bool) -> ChildFeedback {
    let context = Context::new("justhink", "chur")
        .with_program(&PROGRAM)
        .about_energy(about_energy);
    for_child(language, outcome, &context)
}

#[test]
fn english_feedback_says_what_happened() {
    let en = Language::En;
    let best = sample_child(en, &Outcome::ReachedBest { energy: 4900 }, true);
    assert_eq!(
        best.text(),
        "Well done!\nThe robot arrived in Chur. Nobody can do it with less energy!"
    );
    let more = Outcome::ReachedMore {
        energy: 5138,
        best: 4900,
        first_costly_step: Some(3),
    };
    assert_eq!(
        sample_child(en, &more, true).text(),
        "Well done!\nThe robot arrived in Chur. It used a little more energy than the best way. \
         Look at step 3 (↱): a different arrow there saves energy.\n\
         ■■■■■■■■■□  ■ the best way · □ the extra energy you used"
    );
    let left = sample_child(en, &Outcome::LeftMap { step: 4 }, true);
    assert_eq!(left.headline, "Not yet");
    assert_eq!(
        left.sentences[0],
        "The robot drove off the map at step 4 (↺)."
    );
    let wrong = Outcome::WrongPlace {
        stopped_at: Some("zurich".into()),
        target: "chur".into(),
    };
    assert_eq!(
        sample_child(Language::Fr, &wrong, true).sentences,
        ["Le robot s'est arrêté à Zurich, pas à Coire."]
    );
    assert_eq!(
        sample_child(Language::De, &Outcome::OutOfEnergy { step: 2 }, true).sentences[0],
        "Dem Roboter ist bei Schritt 2 (↑) die Energie ausgegangen."
    );
}

#[test]
fn the_amount_of_energy_is_said_in_three_words() {
    let said = |language, energy| {
        let outcome = Outcome::ReachedMore {
            energy,
            best: 1000,
            first_costly_step: None,
        };
        sample_child(language, &outcome, true).sentences[1].clone()
    };
    assert_eq!(
        said(Language::En, 1100),
        "It used a little more energy than the best way."
    );
    assert_eq!(
        said(Language::En, 1300),
        "It used more energy than the best way."
    );
    assert_eq!(
        said(Language::En, 1301),
        "It used much more energy than the best way."
    );
    for language in Language::ALL {
        let words = [
            said(language, 1050),
            said(language, 1200),
            said(language, 2000),
        ];
        assert!(
            words[0] != words[1] && words[1] != words[2] && words[0] != words[2],
            "{language}: {words:?}"
        );
    }
    assert_eq!(Amount::of(1000, 1000), Amount::Little);
    assert_eq!(Amount::of(1101, 1000), Amount::More);
    assert_eq!(Amount::of(1301, 1000), Amount::Much);
}

#[test]
fn the_costly_step_is_named_only_when_there_is_one() {
    for language in Language::ALL {
        let with = |step| {
            let outcome = Outcome::ReachedMore {
                energy: 1200,
                best: 1000,
                first_costly_step: step,
            };
            sample_child(language, &outcome, true)
        };
        let named = with(Some(5));
        let unnamed = with(None);
        assert_eq!(named.sentences.len(), 3, "{named:?}");
        assert!(named.sentences[2].contains("5 (↓)"), "{named:?}");
        assert_eq!(unnamed.sentences.len(), 2, "{unnamed:?}");
        assert_eq!(named.sentences[..2], unnamed.sentences[..]);
    }
}

#[test]
fn a_task_not_about_energy_says_nothing_of_the_best_way() {
    for language in Language::ALL {
        let plain = sample_child(language, &Outcome::Reached { energy: 5138 }, true);
        for outcome in [
            Outcome::ReachedBest { energy: 4900 },
            Outcome::ReachedMore {
                energy: 9000,
                best: 4900,
                first_costly_step: Some(2),
            },
        ] {
            let quiet = sample_child(language, &outcome, false);
            assert_eq!(quiet.sentences, plain.sentences, "{language} {outcome:?}");
            assert_eq!(quiet.gauge, None);
            assert_eq!(quiet.gauge_line, None);
            let told = sample_child(language, &outcome, true);
            assert!(told.sentences.len() > plain.sentences.len());
            let teacher = for_teacher(
                language,
                &outcome,
                &Context::new("justhink", "chur").about_energy(false),
            );
            // The teacher keeps the figures and is told that the child does not get them.
            assert!(teacher.lines[0].contains("4900"), "{teacher:?}");
            assert_eq!(
                teacher.lines.last().unwrap(),
                &try_message(language, "teacher-not-about-energy", &[]).unwrap()
            );
        }
    }
}

#[test]
fn a_task_check_puts_the_clauses_after_the_run() {
    let context = Context::new("grid", "a3").with_program(&PROGRAM);
    let unmet = [
        Unmet::MustUse {
            symbols: vec![Symbol::RotateLeft, Symbol::RotateRight],
        },
        Unmet::TooManyArrows {
            used: 5,
            allowed: 3,
        },
    ];
    let outcome = Outcome::Reached { energy: 3000 };
    let c = task_feedback_for_child(Language::En, &outcome, &unmet, false, &context);
    assert_eq!(
        c.text(),
        "Not yet\nThe robot arrived on square A3. Use at least one ↺ or ↻. \
         Use at most 3 arrows: you used 5."
    );
    let c = task_feedback_for_child(Language::It, &outcome, &[], true, &context);
    assert_eq!(c.text(), "Bravo!\nIl robot è arrivato sulla casella A3.");
    let t = task_feedback_for_teacher(Language::En, &outcome, &unmet, false, &context);
    assert_eq!(
        t.lines,
        [
            "Task not passed.",
            "The robot arrived on square A3 using 3000 energy. No least-energy figure: the \
             planner found no way within its search bound.",
            "Rule not met: the program must use ↺ (turn left) or ↻ (turn right).",
            "Rule not met: 5 arrows, at most 3 allowed.",
        ]
    );
}

#[test]
fn the_teacher_keeps_the_figures() {
    let context = Context::new("justhink", "st_gallen")
        .with_program(&PROGRAM)
        .with_pose(PoseDeg {
            x: 55.04,
            y: 12.26,
            theta_deg: -135.1,
        });
    let outcome = Outcome::ReachedMore {
        energy: 13_200,
        best: 11_500,
        first_costly_step: Some(3),
    };
    let unmet = [
        Unmet::OverBudget {
            energy: 13_200,
            budget: 12_500,
        },
        Unmet::FarFromBest {
            energy: 13_200,
            best: 11_500,
            percent: 3.0,
        },
    ];
    let t = task_feedback_for_teacher(Language::En, &outcome, &unmet, false, &context);
    let nb = '\u{a0}';
    assert_eq!(
        t.lines,
        [
            "Task not passed.".to_string(),
            format!(
                "The robot arrived in St. Gallen using 13{nb}200 energy; the best way uses \
                 11{nb}500: 1700 more (+14.8{nb}%)."
            ),
            "First costly step: 3 (↱) (a cheaper choice existed there).".to_string(),
            "Last pose: x 55 cm, y 12.3 cm, heading \u{2212}135°.".to_string(),
            format!("Rule not met: 13{nb}200 energy, 700 over the budget of 12{nb}500."),
            format!(
                "Rule not met: 13{nb}200 energy is 14.8{nb}% above the best (11{nb}500); at \
                 most 3{nb}% is allowed."
            ),
        ]
    );
    let de = task_feedback_for_teacher(Language::De, &outcome, &unmet, false, &context);
    assert!(de.lines[1].contains(&format!("+14,8{nb}%")), "{de:?}");
    assert!(de.lines[3].contains("y 12,3 cm"), "{de:?}");
    let en = for_teacher(Language::En, &Outcome::LeftMap { step: 4 }, &context);
    assert!(en.lines[0].contains("step 4 (↺)"), "{en:?}");
    assert!(!en.passed);
}

#[test]
fn the_gauge_shows_the_best_way_against_the_programs() {
    let cells = |percent_more: i32| Gauge::new(1000 + 10 * percent_more, 1000).text();
    assert_eq!(cells(0), "■■■■■■■■■■");
    assert_eq!(cells(10), "■■■■■■■■■□");
    assert_eq!(cells(50), "■■■■■■■□□□");
    assert_eq!(cells(100), "■■■■■□□□□□");
    // Any extra leaves a cell empty; a best way above zero keeps one filled.
    assert_eq!(cells(1), "■■■■■■■■■□");
    assert_eq!(cells(5000), "■□□□□□□□□□");
    let g = Gauge::new(1500, 1000);
    assert_eq!((g.cells, g.best_cells), (10, 7));
    assert!((g.best_share - 2.0 / 3.0).abs() < 1e-9);
    assert!((g.percent_more - 50.0).abs() < 1e-9);
    assert_eq!(g.amount, Amount::Much);
    assert_eq!(Gauge::new(900, 1000).text(), "■■■■■■■■■■");
}

#[test]
fn every_task_has_its_words_in_every_language() {
    let tasks = hpl_playground::tasks::all().unwrap();
    assert_eq!(tasks.len(), 12);
    for task in &tasks {
        for language in Language::ALL {
            for part in ["title", "text", "teacher"] {
                let what = format!("{language} {} {part}", task.id);
                let mut errors = Vec::new();
                let text = task_words(language, &task.id, part, &mut errors)
                    .unwrap_or_else(|| panic!("{what}: missing"));
                no_errors(&errors, &what);
                assert!(!text.is_empty() && !text.contains('{'), "{what}");
                if part != "teacher" {
                    // The budget is the task's own figure; every other number is small.
                    let budget = task.budget.map(|b| format_integer(language, i64::from(b)));
                    let rest = budget.map_or(text.clone(), |b| text.replace(&b, ""));
                    assert_for_a_child(&rest);
                }
            }
        }
        // The English says what tasks.toml says, with the towns' English names.
        assert_eq!(
            task_title(Language::En, &task.id).unwrap(),
            task.title.replace("Luzern", "Lucerne")
        );
    }
    assert_eq!(task_title(Language::Fr, "no-such-task"), None);
    assert_eq!(
        task_text(Language::De, "zigzag").unwrap(),
        "Erreiche das Feld C3 mit höchstens 3 Pfeilen."
    );
    assert_eq!(
        task_text(Language::En, "st-gallen-budget").unwrap(),
        "Reach St. Gallen with at most 12\u{a0}500 units of energy."
    );
    assert!(
        task_teacher(Language::It, "backwards")
            .unwrap()
            .contains("↓ ↓")
    );
}

#[test]
fn every_place_of_every_shipped_map_has_a_name() {
    for name in Map::builtin_names() {
        let map = Map::builtin(name).unwrap();
        for language in Language::ALL {
            let what = format!("{language} {name}");
            assert!(map_title(language, name).is_some(), "{what}");
            assert!(map_description(language, name).is_some(), "{what}");
            for location in &map.locations {
                let mut errors = Vec::new();
                let named = place(language, name, &location.name, None, &mut errors);
                let at = place(language, name, &location.name, Some("at"), &mut errors);
                no_errors(&errors, &what);
                // A name of its own (the grid's cells are named by rule), not a tidied id.
                let id = format!("place-{name}-{}", location.name);
                let own = crate::catalogue::has_message(language, &id);
                assert!(
                    own || name == "grid",
                    "{what}: {} has no name",
                    location.name
                );
                assert!(!named.is_empty() && !named.contains('_'), "{what}: {named}");
                assert_ne!(named, at, "{what}");
            }
        }
    }
}

#[test]
fn every_arrow_has_a_name_in_every_language() {
    for language in Language::ALL {
        let mut names: Vec<String> = Symbol::ALL
            .iter()
            .map(|s| try_message(language, &format!("arrow-{}", s.id()), &[]).unwrap())
            .collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 6, "{language}: {names:?}");
    }
}
