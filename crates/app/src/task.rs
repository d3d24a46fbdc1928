//! A program checked against a task: `hpl tasks check`, `hpl run --task` without a robot, and
//! the classroom's verdict.

use hpl_core::{EnergyRule, Program, RobotProfile};
use hpl_playground::map::Map;
use hpl_playground::outcome::{Outcome, Unmet};
use hpl_playground::sim::{SimResult, Simulator, Verdict};
use hpl_playground::tasks::{Task, TaskCheck};
use hpl_words::{ChildFeedback, Context as Words, Language, TeacherFeedback};
use serde::Serialize;

use crate::AppError;

/// A task's check, the run behind it on the task's map, and the words about it.
#[derive(Debug, Clone)]
pub struct TaskReport {
    /// The check's figures.
    pub check: TaskCheck,
    /// The run from the task's start.
    pub run: SimResult,
    /// The task's map.
    pub map: Map,
    /// The language of the words.
    pub language: Language,
    /// What the child reads.
    pub child: ChildFeedback,
    /// What the teacher reads.
    pub teacher: TeacherFeedback,
}

/// The object `hpl tasks check --json` prints. `reasons` and `message` keep their meaning:
/// what is missing, one sentence each, and the child's feedback as one paragraph.
#[derive(Debug, Serialize)]
pub struct TaskCheckJson<'a> {
    task: &'a str,
    passed: bool,
    verdict: Verdict,
    energy_used: i32,
    best_energy: Option<i32>,
    steps: usize,
    reasons: &'a [String],
    message: String,
    outcome: &'a Outcome,
    unmet: &'a [Unmet],
    about_energy: bool,
    start: &'a hpl_playground::StartPose,
    language: &'static str,
    child: &'a ChildFeedback,
    teacher: &'a TeacherFeedback,
}

impl TaskReport {
    /// The report as `hpl tasks check --json` prints it.
    pub fn json(&self) -> TaskCheckJson<'_> {
        let check = &self.check;
        TaskCheckJson {
            task: &check.task,
            passed: check.passed,
            verdict: check.verdict,
            energy_used: check.energy_used,
            best_energy: check.best_energy,
            steps: check.steps,
            reasons: &self.child.reasons,
            message: format!(
                "{} — {}",
                self.child.headline,
                self.child.sentences.join(" ")
            ),
            outcome: &check.outcome,
            unmet: &check.unmet,
            about_energy: check.about_energy,
            start: &check.start,
            language: self.language.code(),
            child: &self.child,
            teacher: &self.teacher,
        }
    }
}

/// Checks `program` against `task` and runs it from the task's start, in `language`.
///
/// # Errors
/// [`AppError::Task`] when the task's map or locations are broken or the run cannot be made;
/// [`AppError::Sim`] when the profile or rule do not validate.
pub fn check_task(
    task: &Task,
    program: &Program,
    profile: &RobotProfile,
    rule: &EnergyRule,
    language: Language,
) -> Result<TaskReport, AppError> {
    let check = task.check(&program.symbols, profile, rule)?;
    let map = task.load_map()?;
    let start = task.start(&map)?;
    let run = Simulator::new(&map, profile, rule)?.run(&program.symbols, start, Some(&task.to))?;
    let (child, teacher) = task_words(&check, &task.map, &task.to, program, run.pose, language);
    Ok(TaskReport {
        check,
        run,
        map,
        language,
        child,
        teacher,
    })
}

/// The child's and the teacher's words on a task's `check` on `map` towards `to`, the run
/// ending at `pose` (also for a run on a robot, whose pose comes from the robot).
pub fn task_words(
    check: &TaskCheck,
    map: &str,
    to: &str,
    program: &Program,
    pose: hpl_playground::PoseDeg,
    language: Language,
) -> (ChildFeedback, TeacherFeedback) {
    let words = Words::new(map, to)
        .with_program(&program.symbols)
        .about_energy(check.about_energy)
        .with_pose(pose);
    let child = hpl_words::task_feedback_for_child(
        language,
        &check.outcome,
        &check.unmet,
        check.passed,
        &words,
    );
    let teacher = hpl_words::task_feedback_for_teacher(
        language,
        &check.outcome,
        &check.unmet,
        check.passed,
        &words,
    );
    (child, teacher)
}
