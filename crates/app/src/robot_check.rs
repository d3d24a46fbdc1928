//! Checking a run on a robot: where the program should have taken the robot (the prediction,
//! on the task's map when a task is given) against the robot's own estimate (odometry from the
//! wheel speeds it measured), and the task's verdict, which the robot's run confirms or not.

use hpl_core::{EnergyRule, Program, RobotProfile, Segment, motion};
use hpl_playground::sim::{SimResult, Simulator, Verdict};
use hpl_playground::tasks::{self, TaskCheck};
use hpl_robot::runner::{Outcome, RunReport};
use serde_json::{Value, json};

use crate::AppError;

/// How far the robot's estimate of its end may be from the predicted end: a fifth of a
/// default step (11 cm), and 5°. A calibrated robot ends within 0.5 cm and 0.6° in the
/// playground.
pub const ESTIMATE_TOLERANCE_CM: f64 = 2.2;

/// The heading part of [`ESTIMATE_TOLERANCE_CM`].
pub const ESTIMATE_TOLERANCE_DEG: f64 = 5.0;

/// How much the robot's energy may differ from the prediction (the simulator predicts the
/// playground's within 2 % on a calibrated profile).
pub const ENERGY_TOLERANCE: f64 = 0.02;

/// What the program should do on the robot.
pub struct Prediction {
    /// Where the robot starts: the task's start, or the origin of the robot's own frame.
    pub start: motion::Pose,
    /// Where it should end.
    pub end: motion::Pose,
    /// With a task: the simulated run and the task's check of it.
    pub task: Option<(SimResult, TaskCheck)>,
    /// With a task: its map's name and its target.
    pub map_and_target: Option<(String, String)>,
}

/// The prediction for `program`: on the task's map from its start, or from the origin.
///
/// # Errors
/// [`AppError::Task`] for an unknown task or a broken map; [`AppError::Sim`] when the profile
/// or rule do not validate.
pub fn predict(
    task: Option<&str>,
    program: &Program,
    segments: &[Segment],
    profile: &RobotProfile,
    rule: &EnergyRule,
) -> Result<Prediction, AppError> {
    let Some(id) = task else {
        let start = motion::Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        };
        let end = motion::predicted_path(start, segments, profile)
            .last()
            .copied()
            .unwrap_or(start);
        return Ok(Prediction {
            start,
            end,
            task: None,
            map_and_target: None,
        });
    };
    let t = tasks::find(id)?;
    let check = t.check(&program.symbols, profile, rule)?;
    let map = t.load_map()?;
    let start = t.start(&map)?;
    let run = Simulator::new(&map, profile, rule)?.run(&program.symbols, start, Some(&t.to))?;
    let end = motion::Pose::new_deg(run.pose.x, run.pose.y, run.pose.theta_deg);
    Ok(Prediction {
        start,
        end,
        task: Some((run, check)),
        map_and_target: Some((t.map.clone(), t.to.clone())),
    })
}

/// The robot's run against the prediction.
pub struct Comparison {
    /// The robot's own estimate of where it ended.
    pub estimated_end: motion::Pose,
    /// Its distance from the predicted end, cm.
    pub off_cm: f64,
    /// Its heading error from the predicted end, degrees.
    pub off_deg: f64,
    /// Whether the robot did what was predicted.
    pub agrees: bool,
    /// Where it did not, in figures (for the teacher).
    pub differences: Vec<String>,
}

/// Compares the robot's `report` with `prediction`. Only a run that ended by itself is
/// compared: one that finished, or with a task (whose prediction knows the energy) one that
/// ran out of energy; a run stopped early differs from no prediction.
pub fn compare(
    prediction: &Prediction,
    report: &RunReport,
    segments: &[Segment],
    profile: &RobotProfile,
) -> Comparison {
    let estimated_end = report.estimated_end(prediction.start, segments, profile);
    let off_cm = estimated_end.distance(&prediction.end);
    let off_deg = estimated_end.heading_error_deg(&prediction.end).abs();
    let mut differences = Vec::new();
    let predicted_verdict = prediction.task.as_ref().map(|(run, _)| run.verdict);
    let ended_by_itself = report.outcome.finished()
        || (report.outcome == Outcome::OutOfEnergy && prediction.task.is_some());
    if !ended_by_itself {
        return Comparison {
            estimated_end,
            off_cm,
            off_deg,
            agrees: true,
            differences,
        };
    }
    let same_ending = matches!(
        (report.outcome, predicted_verdict),
        (Outcome::Finished, None)
            | (
                Outcome::Finished,
                Some(Verdict::ReachedTarget | Verdict::FinishedElsewhere)
            )
            | (Outcome::OutOfEnergy, Some(Verdict::OutOfEnergy))
    );
    if !same_ending {
        differences.push(format!(
            "the robot's run ended {}, the prediction {}",
            report.outcome.describe(),
            predicted_verdict.map_or("finished", Verdict::id)
        ));
    }
    if same_ending && (off_cm > ESTIMATE_TOLERANCE_CM || off_deg > ESTIMATE_TOLERANCE_DEG) {
        differences.push(format!(
            "the robot's estimate of its end (from the wheel speeds it measured) is {off_cm:.1} cm / {off_deg:.1}° from the predicted end (more than {ESTIMATE_TOLERANCE_CM} cm / {ESTIMATE_TOLERANCE_DEG}°)"
        ));
    }
    if let Some((run, _)) = &prediction.task {
        let predicted = f64::from(run.energy_used);
        let used = f64::from(report.energy_used);
        if same_ending && (used - predicted).abs() > predicted * ENERGY_TOLERANCE + 1.0 {
            differences.push(format!(
                "the robot used {} energy, {:+.1} % from the {} predicted (more than {:.0} %)",
                report.energy_used,
                (used - predicted) / predicted.max(1.0) * 100.0,
                run.energy_used,
                ENERGY_TOLERANCE * 100.0
            ));
        }
    }
    Comparison {
        estimated_end,
        off_cm,
        off_deg,
        agrees: differences.is_empty(),
        differences,
    }
}

/// The comparison in JSON, the fields `hpl run --robot --json` and the classroom's attempts
/// share: `start`, `predicted_end`, `estimated_end` (poses), `estimate_off_cm`,
/// `estimate_off_deg`, `as_predicted` and `differences`.
pub fn comparison_json(
    prediction: &Prediction,
    compared: &Comparison,
) -> serde_json::Map<String, Value> {
    let value = json!({
        "start": pose_json(&prediction.start),
        "predicted_end": pose_json(&prediction.end),
        "estimated_end": pose_json(&compared.estimated_end),
        "estimate_off_cm": compared.off_cm,
        "estimate_off_deg": compared.off_deg,
        "as_predicted": compared.agrees,
        "differences": compared.differences,
    });
    match value {
        Value::Object(map) => map,
        _ => unreachable!("a JSON object"),
    }
}

/// A pose in JSON: `{"x", "y", "theta_deg"}`.
pub fn pose_json(p: &motion::Pose) -> Value {
    json!({"x": p.x, "y": p.y, "theta_deg": p.theta_deg()})
}
