//! The tasks' words: `task-<id>-title`, `task-<id>-text` (for the child) and
//! `task-<id>-teacher` (the teacher's note), for every task of `hpl_playground::tasks`.
//!
//! Figures that a task's rule fixes (`$max_steps`, `$budget`) come from `tasks.toml` itself, so
//! that the words cannot drift from the check.

use std::sync::OnceLock;

use hpl_playground::tasks::{self, Task};

use crate::Language;
use crate::catalogue::{Arg, WordsError, has_message, words};
use crate::format::format_integer;

fn shipped() -> &'static [Task] {
    static TASKS: OnceLock<Vec<Task>> = OnceLock::new();
    // A broken task file is caught by hpl-playground's tests; the words then go without args.
    TASKS.get_or_init(|| tasks::all().unwrap_or_default())
}

/// The task's title for the child ("Premiers pas"); `None` for an id the catalogue does not
/// have.
pub fn task_title(language: Language, id: &str) -> Option<String> {
    task_words(language, id, "title", &mut Vec::new())
}

/// The task's text for the child ("Fais-le rouler jusqu'au puits."); `None` for an id the
/// catalogue does not have.
pub fn task_text(language: Language, id: &str) -> Option<String> {
    task_words(language, id, "text", &mut Vec::new())
}

/// The task's note for the teacher; `None` for an id the catalogue does not have.
pub fn task_teacher(language: Language, id: &str) -> Option<String> {
    task_words(language, id, "teacher", &mut Vec::new())
}

pub(crate) fn task_words(
    language: Language,
    id: &str,
    part: &str,
    errors: &mut Vec<WordsError>,
) -> Option<String> {
    let message = format!("task-{id}-{part}");
    if !has_message(Language::En, &message) {
        return None;
    }
    let mut args: Vec<(&str, Arg)> = Vec::new();
    if let Some(task) = shipped().iter().find(|t| t.id == id) {
        if let Some(n) = task.max_steps {
            args.push(("max_steps", Arg::from(n)));
        }
        if let Some(b) = task.budget {
            args.push(("budget", Arg::Text(format_integer(language, i64::from(b)))));
        }
    }
    Some(words(language, &message, None, &args, errors))
}
