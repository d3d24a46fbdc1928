//! Why a calibration fails.

use crate::fit::Pass;
use crate::protocol::Stage;

/// Why a calibration failed. The robot's motors are at 0 whatever the error.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrationError {
    /// Talking to the robot failed.
    #[error(transparent)]
    Robot(#[from] hpl_robot::Error),
    /// The options or the strip are not usable.
    #[error("invalid calibration settings: {0}")]
    Invalid(String),
    /// The strip's picture could not be drawn.
    #[error(transparent)]
    Print(#[from] hpl_print::PrintError),
    /// The caller cancelled; the robot was stopped.
    #[error("calibration cancelled; the robot is stopped")]
    Cancelled,
    /// A run ended before its table did.
    #[error("{stage} ended early: the robot {outcome}")]
    RunEnded {
        /// Which run.
        stage: Stage,
        /// How it ended, in words.
        outcome: &'static str,
    },
    /// Too few bars were seen on a pass.
    #[error(
        "on the {pass} pass the robot saw {seen} {} of {of}: is it on the strip, facing along it, with its wheel axle on the start line?",
        if *seen == 1 { "bar" } else { "bars" }
    )]
    TooFewBars {
        /// Which pass.
        pass: Pass,
        /// Bars seen.
        seen: usize,
        /// Bars on the strip.
        of: usize,
    },
    /// A ground sensor was already on black when the robot set off.
    #[error(
        "the robot's ground sensors started on a black bar: put the wheel axle (not the front) on the start line"
    )]
    StartedOnBar,
    /// The wheel axle started too far from the start line.
    #[error(
        "the robot's wheel axle started {:.1} cm {} the start line: put it on the line and try again",
        ahead_cm.abs(),
        if *ahead_cm > 0.0 { "ahead of" } else { "behind" }
    )]
    Misplaced {
        /// How far ahead of the line (negative: behind), in cm.
        ahead_cm: f64,
    },
    /// The robot did not face along the strip.
    #[error(
        "the robot drove {:.0}° {} of the strip's direction: turn it to face along the strip",
        heading_deg.abs(),
        if *heading_deg > 0.0 { "left" } else { "right" }
    )]
    Crooked {
        /// Its heading, counter-clockwise, in degrees.
        heading_deg: f64,
    },
    /// The edges seen do not match the strip's bars.
    #[error(
        "on the {pass} pass the edges do not match the strip ({detail}): was it printed at 100 %, is it flat, did the robot drive straight?"
    )]
    EdgesDoNotFit {
        /// Which pass.
        pass: Pass,
        /// What did not match.
        detail: String,
    },
    /// Too few turns could be timed while spinning.
    #[error(
        "while spinning, the robot timed {intervals} turns from {edges} edges (at least 2 are needed): is its wheel axle on the start line, centred on the strip, and the turn mark uncovered?"
    )]
    TooFewTurns {
        /// Turns timed.
        intervals: usize,
        /// Edges seen while spinning.
        edges: usize,
    },
    /// The spin's edges came at irregular intervals.
    #[error(
        "while spinning {direction}, only {kept} of {of} turn times agreed with each other: did something else under the robot look dark, or did it slip?"
    )]
    SpinIrregular {
        /// "left" or "right".
        direction: &'static str,
        /// Intervals that agreed.
        kept: usize,
        /// Intervals measured.
        of: usize,
    },
    /// A ground sensor read the same on every patch of the patch strip.
    #[error(
        "the {sensor} ground sensor read about {reading:.0} on every patch: is the robot on the patch strip, centred, with its wheel axle on the start line?"
    )]
    GroundFlat {
        /// "left" or "right".
        sensor: &'static str,
        /// Its mean reading.
        reading: f64,
    },
    /// A patch read as light as (or lighter than) a lighter patch before it.
    #[error(
        "the {:.0} % grey patch read {reading:.0}, not less than the lighter {:.0} % patch before it ({lighter_reading:.0}): readings must fall from white to black; is the patch strip laid with white at the start line, flat, evenly lit, and printed at 100 %?",
        (1.0 - gray) * 100.0,
        (1.0 - lighter_gray) * 100.0
    )]
    GroundNotMonotone {
        /// The patch's grey level (1 white).
        gray: f64,
        /// Its reading (mean of both sensors).
        reading: f64,
        /// The grey level of the lighter patch before it.
        lighter_gray: f64,
        /// That patch's reading.
        lighter_reading: f64,
    },
    /// A drive from patch to patch ended before its table did.
    #[error("the drive to the next ground patch ended early: the robot {outcome}")]
    GroundRunEnded {
        /// How it ended, in words.
        outcome: &'static str,
    },
    /// The measured values do not make a usable profile.
    #[error("the measurement gives an unusable profile: {0}")]
    Implausible(String),
}
