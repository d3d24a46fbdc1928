//! Scaffolded tasks: what a child is asked to do on a map, and the check of a program.
//!
//! The tasks ship in `tasks/tasks.toml` (embedded), in teaching order: sequencing on the straight
//! road, turns and arcs on the grid, then cost, budgets and optimisation on the Swiss map, as in
//! the study and in JUSThink. Each has a text for the child, a note for the teacher, its map,
//! start, target and success rule, and whether it suits a sheet, cards or either.
//!
//! A success rule is a conjunction: the program must reach the target (it ends within the
//! simulator's visit radius of it, energy left) and satisfy every optional clause given
//! (`must_use`, `max_steps`, `budget`, `best_within_percent`). The check runs the program in the
//! simulator and asks the planner for the least energy from the same start, with the same rule
//! for the map's edge ([`crate::map::Map::holds_body`]); it gives the run's [`Outcome`], the
//! clauses not met ([`Unmet`]) and whether the task asks about energy at all, so that the words
//! for a child who was only asked to arrive do not talk about the best way.
//!
//! Every task carries the teacher's answer key (`answer`), a program that passes it.

use hpl_core::{EnergyRule, Pose, Program, RobotProfile, Symbol};
use serde::{Deserialize, Serialize};

use crate::map::{Map, MapError, StartPose};
use crate::outcome::{Outcome, Unmet};
use crate::planner::{PlanError, Planner};
use crate::sim::Verdict;

const TASKS_TOML: &str = include_str!("../tasks/tasks.toml");

/// Which way of writing the program a task suits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Format {
    /// One sheet of arrows.
    Sheet,
    /// A row of cards, one arrow each.
    Cards,
    /// Either.
    Either,
}

/// One task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// Identifier, e.g. `first-steps`.
    pub id: String,
    /// Short title.
    pub title: String,
    /// The map's name (a shipped map).
    pub map: String,
    /// The start location.
    pub from: String,
    /// The heading at the start, degrees counter-clockwise from +x.
    pub heading_deg: f64,
    /// The target location.
    pub to: String,
    /// At least one of these symbols must appear.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub must_use: Vec<Symbol>,
    /// At most this many symbols.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<usize>,
    /// At most this much energy.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<i32>,
    /// Energy at most this many percent above the least possible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_within_percent: Option<f64>,
    /// Sheet, cards or either.
    pub format: Format,
    /// What the child reads.
    pub text: String,
    /// The teacher's note.
    pub teacher: String,
    /// The teacher's answer key: a program that passes, as text (`"forward_left up"`).
    pub answer: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TaskFile {
    tasks: Vec<Task>,
}

/// What can go wrong with tasks.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TaskError {
    /// No task has this id.
    #[error("no task `{id}`: the tasks are {known}")]
    Unknown {
        /// The id asked for.
        id: String,
        /// The ids there are.
        known: String,
    },
    /// The task's map or a location is wrong.
    #[error("task `{id}`: {source}")]
    Map {
        /// The task.
        id: String,
        /// What is wrong.
        #[source]
        source: MapError,
    },
    /// Planning or simulating failed.
    #[error("task `{id}`: {source}")]
    Plan {
        /// The task.
        id: String,
        /// What failed.
        #[source]
        source: PlanError,
    },
    /// The embedded task file does not parse (a bug caught by the tests).
    #[error("the task list is invalid: {0}")]
    Invalid(String),
}

/// All tasks, in teaching order.
///
/// # Errors
/// [`TaskError::Invalid`] if the embedded file is broken (the tests make sure it is not).
pub fn all() -> Result<Vec<Task>, TaskError> {
    let file: TaskFile =
        toml::from_str(TASKS_TOML).map_err(|e| TaskError::Invalid(e.to_string()))?;
    for t in &file.tasks {
        t.answer_program()?;
    }
    Ok(file.tasks)
}

/// The task with this id.
///
/// # Errors
/// [`TaskError::Unknown`], or [`TaskError::Invalid`] as [`all`].
pub fn find(id: &str) -> Result<Task, TaskError> {
    let tasks = all()?;
    let known = tasks
        .iter()
        .map(|t| t.id.as_str())
        .collect::<Vec<_>>()
        .join(", ");
    tasks
        .into_iter()
        .find(|t| t.id == id)
        .ok_or_else(|| TaskError::Unknown {
            id: id.to_string(),
            known,
        })
}

/// The result of checking a program against a task.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskCheck {
    /// The task's id.
    pub task: String,
    /// Whether every part of the success rule holds.
    pub passed: bool,
    /// How the run ended.
    pub verdict: Verdict,
    /// Energy used.
    pub energy_used: i32,
    /// The least energy possible from the start to the target.
    pub best_energy: Option<i32>,
    /// Number of symbols.
    pub steps: usize,
    /// How the run ended.
    pub outcome: Outcome,
    /// The clauses of the success rule the program does not meet (besides reaching the
    /// target, which `outcome` says).
    pub unmet: Vec<Unmet>,
    /// Whether the task asks about energy (a `budget` or `best_within_percent`): only then is
    /// the child told how far the program is from the best.
    pub about_energy: bool,
    /// Where the run started (the task's start).
    pub start: StartPose,
}

impl Task {
    /// The task's map.
    ///
    /// # Errors
    /// [`TaskError::Map`] when the map is unknown.
    pub fn load_map(&self) -> Result<Map, TaskError> {
        Map::builtin(&self.map).map_err(|source| TaskError::Map {
            id: self.id.clone(),
            source,
        })
    }

    /// The answer key as a program.
    ///
    /// # Errors
    /// [`TaskError::Invalid`] when it does not parse (the tests make sure it does).
    pub fn answer_program(&self) -> Result<Program, TaskError> {
        Program::parse(&self.answer)
            .map_err(|e| TaskError::Invalid(format!("task `{}`: answer: {e}", self.id)))
    }

    /// Whether the task asks about energy: a budget or a share above the best.
    pub fn about_energy(&self) -> bool {
        self.budget.is_some() || self.best_within_percent.is_some()
    }

    /// The start pose on its map.
    ///
    /// # Errors
    /// [`TaskError::Map`] when the start location is not on the map.
    pub fn start(&self, map: &Map) -> Result<Pose, TaskError> {
        let p = map.pose_at(&self.from).map_err(|source| TaskError::Map {
            id: self.id.clone(),
            source,
        })?;
        Ok(Pose {
            theta: self.heading_deg.to_radians(),
            ..p
        })
    }

    /// The success rule in words.
    pub fn rule_text(&self) -> String {
        let mut parts = vec![format!("reach {}", self.to)];
        if !self.must_use.is_empty() {
            let names: Vec<String> = self
                .must_use
                .iter()
                .map(|s| format!("{} {}", s.arrow(), s.id()))
                .collect();
            parts.push(format!("use {}", names.join(" or ")));
        }
        if let Some(n) = self.max_steps {
            parts.push(format!("with at most {n} arrows"));
        }
        if let Some(b) = self.budget {
            parts.push(format!("with at most {b} energy"));
        }
        if let Some(p) = self.best_within_percent {
            parts.push(format!("within {p} % of the least energy"));
        }
        parts.join(", ")
    }

    /// Runs `program` in the simulator and checks it against the task.
    ///
    /// # Errors
    /// [`TaskError::Map`] or [`TaskError::Plan`] when the task itself is broken.
    pub fn check(
        &self,
        program: &[Symbol],
        profile: &RobotProfile,
        rule: &EnergyRule,
    ) -> Result<TaskCheck, TaskError> {
        let map = self.load_map()?;
        let start = self.start(&map)?;
        let planner = Planner::from_map(&map, profile, rule).map_err(|source| TaskError::Plan {
            id: self.id.clone(),
            source,
        })?;
        let feedback = planner
            .feedback(program, start, &self.to)
            .map_err(|source| TaskError::Plan {
                id: self.id.clone(),
                source,
            })?;
        let energy = feedback.energy;
        let mut unmet = Vec::new();
        if !self.must_use.is_empty() && !program.iter().any(|s| self.must_use.contains(s)) {
            unmet.push(Unmet::MustUse {
                symbols: self.must_use.clone(),
            });
        }
        if let Some(n) = self.max_steps
            && program.len() > n
        {
            unmet.push(Unmet::TooManyArrows {
                used: program.len(),
                allowed: n,
            });
        }
        if let Some(b) = self.budget
            && energy > b
        {
            unmet.push(Unmet::OverBudget { energy, budget: b });
        }
        let reached = feedback.verdict == Verdict::ReachedTarget;
        if let (Some(p), Some(best), true) =
            (self.best_within_percent, feedback.best_energy, reached)
        {
            let allowed = f64::from(best) * (1.0 + p / 100.0);
            if f64::from(energy) > allowed {
                unmet.push(Unmet::FarFromBest {
                    energy,
                    best,
                    percent: p,
                });
            }
        }
        let outcome = feedback.outcome;
        let passed = reached && unmet.is_empty();
        let about_energy = self.about_energy();
        Ok(TaskCheck {
            task: self.id.clone(),
            passed,
            verdict: feedback.verdict,
            energy_used: energy,
            best_energy: feedback.best_energy,
            steps: program.len(),
            outcome,
            unmet,
            about_energy,
            start: planner.simulator().start_of(&start),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_least_ten_tasks_with_unique_ids_on_real_maps() {
        let tasks = all().unwrap();
        assert!(tasks.len() >= 10, "{}", tasks.len());
        let mut ids: Vec<&str> = tasks.iter().map(|t| t.id.as_str()).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), tasks.len());
        for t in &tasks {
            let map = t.load_map().unwrap();
            t.start(&map).unwrap();
            assert!(map.location(&t.to).is_some(), "{}: {}", t.id, t.to);
            assert!(!t.text.is_empty() && !t.teacher.is_empty());
        }
        assert!(matches!(find("nope"), Err(TaskError::Unknown { .. })));
        assert!(
            find("nope")
                .unwrap_err()
                .to_string()
                .contains("first-steps")
        );
    }

    #[test]
    fn rule_text_names_every_clause() {
        let t = find("st-gallen-budget").unwrap();
        assert_eq!(t.rule_text(), "reach st_gallen, with at most 12500 energy");
        let t = find("turn-on-the-spot").unwrap();
        assert!(t.rule_text().contains("↺ rotate_left or ↻ rotate_right"));
    }
}
