//! Every sentence HPL says to children and teachers, in English, French, German and Italian.
//!
//! The words live in one Fluent catalogue, `locales/<code>/hpl.ftl` per [`Language`],
//! embedded in the binary and parsed once into thread-safe bundles (placeables are not
//! wrapped in Unicode isolation marks). The command line and the classroom app take their
//! sentences from here, so both say the same thing in the same words.
//!
//! - [`Language`]: `en`, `fr`, `de`, `it`, read from tags such as `fr-CH` or `de_CH.UTF-8`, a
//!   locale ([`Language::from_env`]) or an `Accept-Language` header.
//! - Feedback from [`hpl_playground::Outcome`] and [`hpl_playground::Unmet`]:
//!   [`for_child`] and [`task_feedback_for_child`] write a [`ChildFeedback`] (a headline and
//!   short sentences in words a nine-year-old reads: no energy figures, units or degrees,
//!   numbers only for steps and arrow counts, and a [`Gauge`] of the energy against the best
//!   way's); [`for_teacher`] and [`task_feedback_for_teacher`] write a [`TeacherFeedback`]
//!   with the figures (energy, best, difference and percent, the step, the pose in cm and
//!   degrees). How much more energy is said in three words ([`Amount`]: up to 10 % "a little
//!   more", up to 30 % "more", above "much more").
//! - Names: [`place_name`] and [`place_at`] (Swiss towns by their names in each language,
//!   the line map's places as words, grid cells as "A1", other ids tidied), [`map_title`],
//!   [`map_description`], [`arrow_name`].
//! - Tasks: [`task_title`], [`task_text`], [`task_teacher`] for the tasks of
//!   `hpl_playground::tasks`.
//! - Printing: [`rule_card`], [`assembly_sheet`], [`page_number`], [`page_label`], and any
//!   message by its id with [`message`] (never fails: English, then the id, stand in for a
//!   missing message) or [`try_message`] (strict).
//! - Figures: [`format_integer`] and [`format_decimal`] (no-break space between thousands from
//!   10 000, the language's decimal separator).
//!
//! # Message ids
//!
//! Ids are stable: code outside this crate may use them with [`message`].
//!
//! | ids | what | variables |
//! |---|---|---|
//! | `headline-well-done`, `headline-not-yet` | the child's headline | |
//! | `run-…` | a run, for the child | `$place`, `$target` (an "at" phrase), `$step` ("4 (↑)"), `$amount` (`little`, `more`, `much`), `$gauge` |
//! | `unmet-…` | a task's clause not met, for the child | `$arrows`, `$used`, `$allowed`, `$amount` |
//! | `teacher-…` | the teacher's view | figures as formatted text |
//! | `list-or` | "↑, ↺ or ↻" | `$rest`, `$last` |
//! | `arrow-<symbol id>` | an arrow in words: `arrow-rotate_left` | |
//! | `place-<map>-<location>` | a place's name; its attribute `.at` is the phrase "at" it | |
//! | `place-cell`, `place-any` | a grid cell, any other place | `$cell`, `$name` |
//! | `map-<map>-title`, `map-<map>-description` | a shipped map | |
//! | `task-<id>-title`, `task-<id>-text`, `task-<id>-teacher` | a task | `$max_steps`, `$budget` |
//! | `web-…` | the classroom app's pages: the group's (for children) and the teacher's | `$name`, `$place`, `$count`, `$step`, `$steps`, `$stars` |
//!
//! Printed materials and the picture of a run:
//!
//! | id | English |
//! |---|---|
//! | `print-legend-start` | start |
//! | `print-legend-end` | end |
//! | `print-legend-left-map` | the robot left the map here |
//! | `print-legend-out-of-energy` | the energy ran out here |
//! | `print-legend-path` | path |
//! | `print-legend-step` | step |
//! | `print-energy` | energy |
//! | `print-start` | Start |
//! | `print-goal` | Goal |
//! | `print-budget` | Budget |
//! | `print-name` | Name |
//! | `print-cut-along-marks` | Cut along the marks |
//! | `print-page` (`$row`, `$column`) | Page 1/2 |
//! | `print-page-label` (`$title`, `$page`, `$total`, `$row`, `$column`) | Swiss towns: page 2 of 6, row 1, column 2 – print at 100 %, cut along the marks |
//! | `print-assembly-title`, `print-assembly-1` … `-5` | Putting the map together; print at 100 %, cut, lay out, tape, lay flat |
//! | `print-rule-card-title`, `print-rule-card-1` … `-7` | How to draw your program; one arrow a card, a clear head, a dark pen, a finger's gap, left to right then top to bottom, only the six arrows, photo from above |
//! | `print-blank-cards-caption` | Cards: draw one arrow on each card, then cut them out. |
//! | `print-sheet-template-caption` | Program sheet: draw your arrows in the boxes, left to right, row by row. |

#![deny(missing_docs)]

mod catalogue;
mod feedback;
mod format;
mod language;
mod places;
mod print;
mod tasks;

pub use catalogue::{Arg, WordsError, has_message, message, parse_errors, source, try_message};
pub use feedback::{
    Amount, ChildFeedback, Context, Gauge, TeacherFeedback, for_child, for_teacher, percent_above,
    start_for_teacher, task_feedback_for_child, task_feedback_for_teacher,
};
pub use format::{format_decimal, format_integer};
pub use language::{Language, UnknownLanguage};
pub use places::{arrow_name, map_description, map_title, place_at, place_name};
pub use print::{Instructions, assembly_sheet, page_label, page_number, rule_card, run_legend};
pub use tasks::{task_teacher, task_text, task_title};

#[cfg(test)]
mod tests;
