//! A program run in the simulator, and with a target what the child and the teacher read about
//! it: `hpl sim`, `hpl run` without a robot, and the classroom's "try it on the map".

use hpl_core::{EnergyRule, Program, RobotProfile, motion::Pose};
use hpl_playground::map::Map;
use hpl_playground::outcome::Outcome;
use hpl_playground::planner::Planner;
use hpl_playground::sim::{SimResult, Simulator};
use hpl_words::{ChildFeedback, Context as Words, Language, TeacherFeedback};
use serde::Serialize;

use crate::AppError;

/// Where a simulated run goes.
#[derive(Debug, Clone, Copy)]
pub struct SimRequest<'a> {
    /// The map.
    pub map: &'a Map,
    /// The start pose.
    pub from: Pose,
    /// A location the program should reach.
    pub to: Option<&'a str>,
    /// The language of the words.
    pub language: Language,
}

/// A simulated run and its words: the object `hpl sim --json` prints.
///
/// The run's fields (`pose`, `energy_used`, `energy_left`, `visited`, `reached`, `verdict`,
/// `target`, `ticks`, `steps`, `start`) come first; with a target, or when the run stopped
/// early, also `outcome`, `language`, `child` and `teacher`.
#[derive(Debug, Clone, Serialize)]
pub struct SimReport {
    /// The run.
    #[serde(flatten)]
    pub result: SimResult,
    /// How it ended, as the feedback sees it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outcome: Option<Outcome>,
    /// The language of `child` and `teacher`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub language: Option<&'static str>,
    /// What the child reads.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub child: Option<ChildFeedback>,
    /// What the teacher reads.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub teacher: Option<TeacherFeedback>,
}

/// Runs `program` as `request` says, through `profile` and `rule`.
///
/// With a target the run is compared with the least-energy way there (the planner's
/// feedback); without one, a run that stopped early (out of energy, off the map) still says
/// why, in words.
///
/// # Errors
/// [`AppError::Sim`] when the profile or rule do not validate, the target is not on the map or
/// the start is off the sheet; [`AppError::Plan`] when the best way cannot be searched.
pub fn simulate(
    program: &Program,
    profile: &RobotProfile,
    rule: &EnergyRule,
    request: &SimRequest<'_>,
) -> Result<SimReport, AppError> {
    let map = request.map;
    let sim = Simulator::new(map, profile, rule)?;
    let result = sim.run(&program.symbols, request.from, request.to)?;
    let outcome = match request.to {
        Some(to) => Some((
            Planner::new(sim)
                .feedback(&program.symbols, request.from, to)?
                .outcome,
            to,
        )),
        None => Outcome::stopped(&result).map(|outcome| (outcome, "")),
    };
    let Some((outcome, to)) = outcome else {
        return Ok(SimReport {
            result,
            outcome: None,
            language: None,
            child: None,
            teacher: None,
        });
    };
    let words = Words::new(&map.name, to)
        .with_program(&program.symbols)
        .with_pose(result.pose);
    let language = request.language;
    let child = hpl_words::for_child(language, &outcome, &words);
    let teacher = hpl_words::for_teacher(language, &outcome, &words);
    Ok(SimReport {
        result,
        outcome: Some(outcome),
        language: Some(language.code()),
        child: Some(child),
        teacher: Some(teacher),
    })
}
