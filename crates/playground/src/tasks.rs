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
//! simulator and asks the planner for the least energy from the same start, so a child is told
//! "you are 300 away from the best" even when the task only asks to arrive.

use hpl_core::{EnergyRule, Pose, RobotProfile, Symbol};
use serde::{Deserialize, Serialize};

use crate::map::{Map, MapError};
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
    /// What is missing, one sentence each (empty when passed).
    pub reasons: Vec<String>,
    /// Feedback for the child.
    pub message: String,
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
        let mut reasons = Vec::new();
        if feedback.verdict != Verdict::ReachedTarget {
            reasons.push(match feedback.verdict {
                Verdict::OutOfEnergy => "the robot ran out of energy".to_string(),
                Verdict::LeftMap => "the robot left the map".to_string(),
                _ => format!("the robot did not end on {}", self.to),
            });
        }
        if !self.must_use.is_empty() && !program.iter().any(|s| self.must_use.contains(s)) {
            let names: Vec<&str> = self.must_use.iter().map(|s| s.id()).collect();
            reasons.push(format!("the program must use {}", names.join(" or ")));
        }
        if let Some(n) = self.max_steps
            && program.len() > n
        {
            reasons.push(format!(
                "the program has {} arrows; at most {n} are allowed",
                program.len()
            ));
        }
        if let Some(b) = self.budget
            && feedback.energy > b
        {
            reasons.push(format!(
                "it used {} energy; the budget is {b}",
                feedback.energy
            ));
        }
        if let (Some(p), Some(best)) = (self.best_within_percent, feedback.best_energy) {
            let allowed = f64::from(best) * (1.0 + p / 100.0);
            if f64::from(feedback.energy) > allowed {
                reasons.push(format!(
                    "it used {} energy; the best way uses {best}, and at most {} % more is allowed",
                    feedback.energy, p
                ));
            }
        }
        let passed = reasons.is_empty();
        let message = if passed {
            format!("Well done! {}", feedback.message)
        } else {
            format!("Not yet: {}. {}", reasons.join("; "), feedback.message)
        };
        Ok(TaskCheck {
            task: self.id.clone(),
            passed,
            verdict: feedback.verdict,
            energy_used: feedback.energy,
            best_energy: feedback.best_energy,
            steps: program.len(),
            reasons,
            message,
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
