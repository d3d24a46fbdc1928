//! Feedback on a run or a task check, written from [`Outcome`] and [`Unmet`]: for the child in
//! words (no energy figures, no units, no degrees; numbers only for steps and arrow counts),
//! for the teacher with the figures.
//!
//! How much more energy than the best way is said in three words, by the share above the best
//! ([`Amount`]): up to [`Amount::LITTLE_MAX_PERCENT`] (10 %, the tasks' own bound for "close to
//! the best") "a little more", up to [`Amount::MORE_MAX_PERCENT`] (30 %: the grid's fewest
//! arrows over the dark squares, about 25 % above going round them) "more", above that "much
//! more". A [`Gauge`] of ten cells shows the same thing.

use std::fmt;

use hpl_core::Symbol;
use hpl_playground::PoseDeg;
use hpl_playground::outcome::{Outcome, Unmet};
use serde::Serialize;

use crate::Language;
use crate::catalogue::{Arg, WordsError, words};
use crate::format::{format_decimal, format_integer};
use crate::places::place;

/// What the words need beside the outcome: the map and target (to name places), the program
/// (to show a step's arrow), whether the task is about energy, and, for the teacher, where the
/// robot stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Context<'a> {
    /// The map's name, e.g. `justhink`.
    pub map: &'a str,
    /// The target's location id, e.g. `st_gallen`.
    pub target: &'a str,
    /// The program; a step is shown with its arrow ("4 (↑)") when it is in here.
    pub program: &'a [Symbol],
    /// Whether the child is told about the best energy (a task that is not about energy is
    /// not: "well done" is enough when the task only asks to arrive).
    pub about_energy: bool,
    /// Where the robot stopped, for the teacher's view only.
    pub pose: Option<PoseDeg>,
}

impl<'a> Context<'a> {
    /// A context on `map` towards `target`, about energy, with no program and no pose.
    pub fn new(map: &'a str, target: &'a str) -> Context<'a> {
        Context {
            map,
            target,
            program: &[],
            about_energy: true,
            pose: None,
        }
    }

    /// With the program, so that steps show their arrows.
    pub fn with_program(self, program: &'a [Symbol]) -> Context<'a> {
        Context { program, ..self }
    }

    /// Whether the child is told about the best energy.
    pub fn about_energy(self, about_energy: bool) -> Context<'a> {
        Context {
            about_energy,
            ..self
        }
    }

    /// With the robot's last pose, for the teacher.
    pub fn with_pose(self, pose: PoseDeg) -> Context<'a> {
        Context {
            pose: Some(pose),
            ..self
        }
    }

    /// "4 (↑)", or "4" when the program does not have that step.
    fn step(&self, step: usize) -> String {
        match step.checked_sub(1).and_then(|i| self.program.get(i)) {
            Some(symbol) => format!("{step} ({})", symbol.arrow()),
            None => step.to_string(),
        }
    }
}

/// How much more energy than a reference (the best way, or the budget), in words.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Amount {
    /// At most [`Amount::LITTLE_MAX_PERCENT`] more: "a little more".
    Little,
    /// At most [`Amount::MORE_MAX_PERCENT`] more: "more".
    More,
    /// Above that: "much more".
    Much,
}

impl Amount {
    /// The largest share above the reference, percent, that is "a little more".
    pub const LITTLE_MAX_PERCENT: f64 = 10.0;
    /// The largest share above the reference, percent, that is "more".
    pub const MORE_MAX_PERCENT: f64 = 30.0;

    /// The word for `percent` more.
    pub fn of_percent(percent: f64) -> Amount {
        if percent <= Amount::LITTLE_MAX_PERCENT {
            Amount::Little
        } else if percent <= Amount::MORE_MAX_PERCENT {
            Amount::More
        } else {
            Amount::Much
        }
    }

    /// The word for `energy` against `reference`.
    pub fn of(energy: i32, reference: i32) -> Amount {
        Amount::of_percent(percent_above(energy, reference))
    }

    /// The key the catalogue's selectors use (`$amount`).
    pub fn key(self) -> &'static str {
        match self {
            Amount::Little => "little",
            Amount::More => "more",
            Amount::Much => "much",
        }
    }
}

/// The share of `energy` above `reference`, percent (0 when not above; a reference below 1
/// counts as 1).
pub fn percent_above(energy: i32, reference: i32) -> f64 {
    let reference = f64::from(reference.max(1));
    ((f64::from(energy) - reference) / reference * 100.0).max(0.0)
}

/// The best way against the child's, as a bar of [`Gauge::CELLS`] cells: the whole bar is the
/// energy the child's program used, the filled cells (■) the share the best way needs, the
/// empty ones (□) what the program used on top. 0 % more fills all ten, 10 % more nine, 50 %
/// more seven, 100 % more five; any extra leaves at least one cell empty and a best way above
/// zero fills at least one. The numbers are here for a web page to draw its own bar.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gauge {
    /// Cells in the bar.
    pub cells: usize,
    /// Filled cells: the best way's share.
    pub best_cells: usize,
    /// The best way's energy over the program's, 0..=1.
    pub best_share: f64,
    /// The program's energy above the best, percent.
    pub percent_more: f64,
    /// The same in words.
    pub amount: Amount,
}

impl Gauge {
    /// Cells in every gauge.
    pub const CELLS: usize = 10;

    /// The gauge of a program that used `energy` where the best way uses `best`.
    pub fn new(energy: i32, best: i32) -> Gauge {
        let best_share = if energy <= best || energy <= 0 {
            1.0
        } else {
            (f64::from(best.max(0)) / f64::from(energy)).clamp(0.0, 1.0)
        };
        let best_cells = if energy <= best {
            Gauge::CELLS
        } else {
            let least = usize::from(best > 0);
            ((best_share * Gauge::CELLS as f64).round() as usize).clamp(least, Gauge::CELLS - 1)
        };
        Gauge {
            cells: Gauge::CELLS,
            best_cells,
            best_share,
            percent_more: percent_above(energy, best),
            amount: Amount::of(energy, best),
        }
    }

    /// The bar as text: "■■■■■■■□□□".
    pub fn text(&self) -> String {
        let filled = self.best_cells.min(self.cells);
        "■".repeat(filled) + &"□".repeat(self.cells - filled)
    }
}

/// What the child reads: a headline and a few short sentences, and a gauge when the energy is
/// compared with the best way.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChildFeedback {
    /// Whether it is a success (the task passed, or the robot arrived).
    pub passed: bool,
    /// "Well done!" or "Not yet".
    pub headline: String,
    /// The sentences, in order.
    pub sentences: Vec<String>,
    /// The energy against the best way's, when the child is told about it.
    pub gauge: Option<Gauge>,
    /// The gauge with its legend, for a terminal: "■■■■■■■□□□  ■ the best way · □ …".
    pub gauge_line: Option<String>,
}

impl ChildFeedback {
    /// The whole feedback as lines of text: the headline, the sentences, the gauge line.
    pub fn text(&self) -> String {
        let mut lines = vec![self.headline.clone(), self.sentences.join(" ")];
        lines.extend(self.gauge_line.clone());
        lines.join("\n")
    }
}

impl fmt::Display for ChildFeedback {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text())
    }
}

/// What the teacher reads: one line each, with the figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TeacherFeedback {
    /// Whether it is a success (the task passed, or the robot arrived).
    pub passed: bool,
    /// The lines, in order.
    pub lines: Vec<String>,
}

impl TeacherFeedback {
    /// The lines joined with newlines.
    pub fn text(&self) -> String {
        self.lines.join("\n")
    }
}

impl fmt::Display for TeacherFeedback {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text())
    }
}

fn reached(outcome: &Outcome) -> bool {
    matches!(
        outcome,
        Outcome::ReachedBest { .. } | Outcome::ReachedMore { .. } | Outcome::Reached { .. }
    )
}

/// The child's feedback on a run with no task: a success when the robot arrived.
pub fn for_child(language: Language, outcome: &Outcome, context: &Context) -> ChildFeedback {
    child(
        language,
        outcome,
        &[],
        reached(outcome),
        context,
        &mut Vec::new(),
    )
}

/// The child's feedback on a task check: the headline by `passed`, what the run did, then one
/// sentence for each clause of the task not met.
pub fn task_feedback_for_child(
    language: Language,
    outcome: &Outcome,
    unmet: &[Unmet],
    passed: bool,
    context: &Context,
) -> ChildFeedback {
    child(language, outcome, unmet, passed, context, &mut Vec::new())
}

/// The teacher's view of a run with no task.
pub fn for_teacher(language: Language, outcome: &Outcome, context: &Context) -> TeacherFeedback {
    teacher(language, outcome, &[], None, context, &mut Vec::new())
}

/// The teacher's view of a task check: passed or not, what the run did with its figures, the
/// last pose when given, and each clause not met with its figures.
pub fn task_feedback_for_teacher(
    language: Language,
    outcome: &Outcome,
    unmet: &[Unmet],
    passed: bool,
    context: &Context,
) -> TeacherFeedback {
    teacher(
        language,
        outcome,
        unmet,
        Some(passed),
        context,
        &mut Vec::new(),
    )
}

/// "↑, ↺ or ↻" in `language`.
fn list_or(language: Language, items: &[String], errors: &mut Vec<WordsError>) -> String {
    match items.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => words(
            language,
            "list-or",
            None,
            &[
                ("rest", Arg::Text(rest.join(", "))),
                ("last", Arg::Text(last.clone())),
            ],
            errors,
        ),
    }
}

pub(crate) fn child(
    language: Language,
    outcome: &Outcome,
    unmet: &[Unmet],
    passed: bool,
    context: &Context,
    errors: &mut Vec<WordsError>,
) -> ChildFeedback {
    let at = |location: &str, errors: &mut Vec<WordsError>| {
        Arg::Text(place(language, context.map, location, Some("at"), errors))
    };
    let mut sentences = Vec::new();
    let mut gauge = None;
    let mut say = |id: &str, args: &[(&str, Arg)], errors: &mut Vec<WordsError>| {
        sentences.push(words(language, id, None, args, errors));
    };
    match outcome {
        Outcome::ReachedBest { .. } => {
            say(
                "run-reached",
                &[("place", at(context.target, errors))],
                errors,
            );
            if context.about_energy {
                say("run-reached-best", &[], errors);
            }
        }
        Outcome::ReachedMore {
            energy,
            best,
            first_costly_step,
        } => {
            say(
                "run-reached",
                &[("place", at(context.target, errors))],
                errors,
            );
            if context.about_energy {
                let g = Gauge::new(*energy, *best);
                say(
                    "run-reached-more",
                    &[("amount", Arg::from(g.amount.key()))],
                    errors,
                );
                if let Some(step) = first_costly_step {
                    say(
                        "run-costly-step",
                        &[("step", Arg::Text(context.step(*step)))],
                        errors,
                    );
                }
                gauge = Some(g);
            }
        }
        Outcome::Reached { .. } => {
            say(
                "run-reached",
                &[("place", at(context.target, errors))],
                errors,
            );
        }
        Outcome::LeftMap { step } => {
            say(
                "run-left-map",
                &[("step", Arg::Text(context.step(*step)))],
                errors,
            );
            say("run-left-map-hint", &[], errors);
        }
        Outcome::OutOfEnergy { step } => {
            say(
                "run-out-of-energy",
                &[("step", Arg::Text(context.step(*step)))],
                errors,
            );
            say("run-out-of-energy-hint", &[], errors);
        }
        Outcome::WrongPlace { stopped_at, target } => match stopped_at {
            Some(place) => say(
                "run-wrong-place",
                &[("place", at(place, errors)), ("target", at(target, errors))],
                errors,
            ),
            None => say(
                "run-wrong-place-between",
                &[("target", at(target, errors))],
                errors,
            ),
        },
    }
    for clause in unmet {
        match clause {
            Unmet::MustUse { symbols } => {
                let items: Vec<String> = symbols.iter().map(|s| s.arrow().to_string()).collect();
                let arrows = list_or(language, &items, errors);
                say("unmet-must-use", &[("arrows", Arg::Text(arrows))], errors);
            }
            Unmet::TooManyArrows { used, allowed } => say(
                "unmet-too-many-arrows",
                &[("used", Arg::from(*used)), ("allowed", Arg::from(*allowed))],
                errors,
            ),
            Unmet::OverBudget { energy, budget } => say(
                "unmet-over-budget",
                &[("amount", Arg::from(Amount::of(*energy, *budget).key()))],
                errors,
            ),
            Unmet::FarFromBest { .. } => say("unmet-far-from-best", &[], errors),
        }
    }
    let gauge_line = gauge.map(|g| {
        words(
            language,
            "run-gauge",
            None,
            &[("gauge", Arg::Text(g.text()))],
            errors,
        )
    });
    let headline = if passed {
        "headline-well-done"
    } else {
        "headline-not-yet"
    };
    ChildFeedback {
        passed,
        headline: words(language, headline, None, &[], errors),
        sentences,
        gauge,
        gauge_line,
    }
}

pub(crate) fn teacher(
    language: Language,
    outcome: &Outcome,
    unmet: &[Unmet],
    task_passed: Option<bool>,
    context: &Context,
    errors: &mut Vec<WordsError>,
) -> TeacherFeedback {
    let int = |n: i32| Arg::Text(format_integer(language, i64::from(n)));
    let pct = |p: f64| Arg::Text(format_decimal(language, p, 1));
    let at = |location: &str, errors: &mut Vec<WordsError>| {
        Arg::Text(place(language, context.map, location, Some("at"), errors))
    };
    let mut lines = Vec::new();
    let mut say = |id: &str, args: &[(&str, Arg)], errors: &mut Vec<WordsError>| {
        lines.push(words(language, id, None, args, errors));
    };
    if let Some(passed) = task_passed {
        let id = if passed {
            "teacher-passed"
        } else {
            "teacher-not-passed"
        };
        say(id, &[], errors);
    }
    match outcome {
        Outcome::ReachedBest { energy } => say(
            "teacher-reached-best",
            &[
                ("place", at(context.target, errors)),
                ("energy", int(*energy)),
            ],
            errors,
        ),
        Outcome::ReachedMore {
            energy,
            best,
            first_costly_step,
        } => {
            say(
                "teacher-reached-more",
                &[
                    ("place", at(context.target, errors)),
                    ("energy", int(*energy)),
                    ("best", int(*best)),
                    ("difference", int(energy - best)),
                    ("percent", pct(percent_above(*energy, *best))),
                ],
                errors,
            );
            if let Some(step) = first_costly_step {
                say(
                    "teacher-costly-step",
                    &[("step", Arg::Text(context.step(*step)))],
                    errors,
                );
            }
        }
        Outcome::Reached { energy } => say(
            "teacher-reached",
            &[
                ("place", at(context.target, errors)),
                ("energy", int(*energy)),
            ],
            errors,
        ),
        Outcome::LeftMap { step } => say(
            "teacher-left-map",
            &[("step", Arg::Text(context.step(*step)))],
            errors,
        ),
        Outcome::OutOfEnergy { step } => say(
            "teacher-out-of-energy",
            &[("step", Arg::Text(context.step(*step)))],
            errors,
        ),
        Outcome::WrongPlace { stopped_at, target } => match stopped_at {
            Some(place) => say(
                "teacher-wrong-place",
                &[("place", at(place, errors)), ("target", at(target, errors))],
                errors,
            ),
            None => say(
                "teacher-wrong-place-between",
                &[("target", at(target, errors))],
                errors,
            ),
        },
    }
    if !context.about_energy
        && matches!(
            outcome,
            Outcome::ReachedBest { .. } | Outcome::ReachedMore { .. }
        )
    {
        say("teacher-not-about-energy", &[], errors);
    }
    if let Some(pose) = context.pose {
        say(
            "teacher-pose",
            &[
                ("x", Arg::Text(format_decimal(language, pose.x, 1))),
                ("y", Arg::Text(format_decimal(language, pose.y, 1))),
                (
                    "heading",
                    Arg::Text(format_decimal(language, pose.theta_deg, 0)),
                ),
            ],
            errors,
        );
    }
    for clause in unmet {
        match clause {
            Unmet::MustUse { symbols } => {
                let items: Vec<String> = symbols
                    .iter()
                    .map(|s| {
                        let name = words(language, &format!("arrow-{}", s.id()), None, &[], errors);
                        format!("{} ({name})", s.arrow())
                    })
                    .collect();
                let arrows = list_or(language, &items, errors);
                say(
                    "teacher-unmet-must-use",
                    &[("arrows", Arg::Text(arrows))],
                    errors,
                );
            }
            Unmet::TooManyArrows { used, allowed } => say(
                "teacher-unmet-too-many-arrows",
                &[("used", Arg::from(*used)), ("allowed", Arg::from(*allowed))],
                errors,
            ),
            Unmet::OverBudget { energy, budget } => say(
                "teacher-unmet-over-budget",
                &[
                    ("energy", int(*energy)),
                    ("budget", int(*budget)),
                    ("difference", int(energy - budget)),
                ],
                errors,
            ),
            Unmet::FarFromBest {
                energy,
                best,
                percent,
            } => say(
                "teacher-unmet-far-from-best",
                &[
                    ("energy", int(*energy)),
                    ("best", int(*best)),
                    ("percent", pct(percent_above(*energy, *best))),
                    ("allowed", pct(*percent)),
                ],
                errors,
            ),
        }
    }
    TeacherFeedback {
        passed: task_passed.unwrap_or_else(|| reached(outcome)),
        lines,
    }
}
