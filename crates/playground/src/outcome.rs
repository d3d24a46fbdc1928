//! What a child's program did, as data: the one thing every piece of feedback is made from.
//!
//! The planner and the task check compute an [`Outcome`] (and, for a task, its [`Unmet`]
//! clauses); the words for children and the figures for teachers are written from it in each
//! language by the catalogue above this crate (`hpl-words`), so the command line and the web
//! app say the same thing and no sentence is put together here.

use crate::sim::{SimResult, Verdict};
use hpl_core::Symbol;
use serde::Serialize;

/// How a run ended, with what the feedback needs to say about it. Steps are counted from 1.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Outcome {
    /// The program ended on the target with the least energy possible (or within one unit of
    /// it: the primitives' sub-millimetre drift).
    ReachedBest {
        /// Energy used.
        energy: i32,
    },
    /// The program ended on the target, using more energy than the best way.
    ReachedMore {
        /// Energy used.
        energy: i32,
        /// The least energy possible from the same start.
        best: i32,
        /// The first step after which no least-energy way goes on: a cheaper choice existed at
        /// this step. `None` when no single step can be blamed (never guessed).
        first_costly_step: Option<usize>,
    },
    /// The program ended on the target and no least-energy figure applies (no way to the
    /// target was found within the search's bound).
    Reached {
        /// Energy used.
        energy: i32,
    },
    /// Part of the robot's body left the map during this step; the run stopped there.
    LeftMap {
        /// The step during which it left.
        step: usize,
    },
    /// The energy ran out during this step; the robot stopped there.
    OutOfEnergy {
        /// The step during which it ran out.
        step: usize,
    },
    /// The program ran to its end somewhere else than the target.
    WrongPlace {
        /// The place it ended on, if any (a location's name).
        stopped_at: Option<String>,
        /// The target.
        target: String,
    },
}

/// A clause of a task's success rule that the program does not meet.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Unmet {
    /// The program must use one of these symbols.
    MustUse {
        /// The symbols, at least one of which must appear.
        symbols: Vec<Symbol>,
    },
    /// The program has more arrows than allowed.
    TooManyArrows {
        /// Arrows in the program.
        used: usize,
        /// Arrows allowed.
        allowed: usize,
    },
    /// The program used more energy than the budget.
    OverBudget {
        /// Energy used.
        energy: i32,
        /// The budget.
        budget: i32,
    },
    /// The program used more than the allowed share above the least energy.
    FarFromBest {
        /// Energy used.
        energy: i32,
        /// The least energy possible.
        best: i32,
        /// The share above the best that is allowed, percent.
        percent: f64,
    },
}

impl Outcome {
    /// How `run` ended when it stopped before its program's end: the body off the sheet, or
    /// the energy spent, at its last step. `None` for a run that went to its end (where it
    /// ended counts only against a target: [`crate::planner::Planner::feedback`]).
    pub fn stopped(run: &SimResult) -> Option<Outcome> {
        let step = run.steps.len();
        match run.verdict {
            Verdict::LeftMap => Some(Outcome::LeftMap { step }),
            Verdict::OutOfEnergy => Some(Outcome::OutOfEnergy { step }),
            Verdict::ReachedTarget | Verdict::FinishedElsewhere => None,
        }
    }
}
