//! The measurement: six step-table runs on the robot.
//!
//! The robot starts with its wheel axle on the start line, facing along the strip, and executes
//! six tables (by default) with [`StepRunner`], each timed by the robot's own 100 Hz clock and
//! each returning the log of ground-sensor edges (light → dark and dark → light, per sensor,
//! with the tick): the host never times anything.
//!
//! 1. **Forward** at `S` (the cruise speed by default) over the bars, for a duration planned
//!    from the prior profile so that even a robot 25 % faster than the prior stops on the paper
//!    ([`FASTEST_VS_PRIOR`]); a slower one sees fewer bars, which works from 3 bars on (at the
//!    prior speed the sensors pass 6 bars; a robot 20 % slower sees 5).
//! 2. **Back** at `−S` for exactly as many ticks, which brings the robot back to the start line
//!    whatever its speed (as long as it runs backward as fast as forward), so that the spin is
//!    centred where the turn mark expects it. This is a second speed measurement.
//! 3. Forward and back **again** ([`CalibrationOptions::drive_rounds`], 2 by default). The
//!    playground moves a robot that starts at rest by whole physics steps, so the places where
//!    it can notice an edge lie on a grid anchored at the start of the pass, and passes from the
//!    same place would all make the same quantisation error. Every pass after the first
//!    therefore begins with one physics step at ½, ¾ or ½ of the speed, which puts the grid at
//!    ½, ¼ and ¾ of a step: the four passes sample four phases and their mean cancels most of
//!    the error. A real robot samples its sensors at a random phase anyway, and the short slow
//!    step is harmless there.
//! 4. **Spin left** (counter-clockwise) at `∓S` for [`CalibrationOptions::spin_turns`] turns
//!    (planned from the measured speed and the prior wheel base), then
//! 5. **spin right** as long: the robot ends about where and how it started. Measuring both
//!    directions averages out a robot that turns one way faster than the other, and separate
//!    runs give each direction the whole 32-entry edge log.
//!
//! What the edge logs say is worked out in [`crate::fit`].

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};

use hpl_core::{EnergyRule, RobotProfile, Segment};
use hpl_robot::Node;
use hpl_robot::runner::{Edge, Outcome, RunOptions, StepRunner};

use crate::CalibrationError;
use crate::fit::{Calibration, fit_backward, fit_forward, fit_turn};
use crate::strip::{GROUND_SENSOR_AHEAD_CM, Strip};

/// The forward run is planned so that a robot this many times faster than the prior profile
/// still stops with its sensors on the paper.
pub const FASTEST_VS_PRIOR: f64 = 1.25;

/// Where the sensors stop before the end of the paper, for a robot [`FASTEST_VS_PRIOR`] fast.
const END_MARGIN_CM: f64 = 0.5;

/// Energy rule cost per unit of energy during calibration: energy drains 16 times slower than by
/// default.
const CALIBRATION_COST_PER_ENERGY: i16 = 1024;

/// How to calibrate.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationOptions {
    /// What is known before: its speed and wheel base plan how long to drive and spin, its
    /// `tick_hz` and `tick_multiple` time the runs, and [`Calibration::apply`] is usually given
    /// it back. The default profile is the playground's.
    pub prior: RobotProfile,
    /// Motor target for the drives and spins: the speed the profile is measured at (usually the
    /// cruise speed, 200; slower is more precise on a real robot, which reads its ground
    /// sensors at 10 Hz).
    pub speed_units: i16,
    /// How many times to drive over the bars and back (1 to 4): each round is two passes, and
    /// the speed is their mean. Two rounds (the default) halve the quantisation error of one.
    pub drive_rounds: u32,
    /// Turns per spin direction (1.5 to 7). Three give about two timed turns per sensor and
    /// edge kind in each direction, with room for a robot turning 25 % slower than the prior.
    pub spin_turns: f64,
    /// How the runs are driven. Of the energy rule only `white` and `black` count (they set the
    /// edge thresholds); during calibration black costs no extra and energy drains slowly.
    pub run: RunOptions,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        let prior = RobotProfile::default();
        CalibrationOptions {
            speed_units: prior.cruise_speed_units as i16,
            prior,
            drive_rounds: 2,
            spin_turns: 3.0,
            run: RunOptions::default(),
        }
    }
}

impl CalibrationOptions {
    /// Checks the options.
    ///
    /// # Errors
    /// A sentence naming what is out of range.
    pub fn validate(&self) -> Result<(), String> {
        self.prior.validate()?;
        if !(20..=500).contains(&self.speed_units) {
            return Err(format!(
                "speed_units must be within 20..=500, not {}",
                self.speed_units
            ));
        }
        if !(1..=4).contains(&self.drive_rounds) {
            return Err(format!(
                "drive_rounds must be within 1..=4, not {}",
                self.drive_rounds
            ));
        }
        if !(1.5..=7.0).contains(&self.spin_turns) {
            return Err(format!(
                "spin_turns must be within 1.5..=7, not {}",
                self.spin_turns
            ));
        }
        self.run_options().rule.validate()
    }

    /// The run options used during calibration: the caller's, with an energy rule that keeps
    /// only the white and black readings.
    pub fn run_options(&self) -> RunOptions {
        RunOptions {
            rule: EnergyRule {
                dark_extra: 0,
                cost_per_energy: CALIBRATION_COST_PER_ENERGY,
                ..self.run.rule.clone()
            },
            ..self.run.clone()
        }
    }

    /// Wheel travel in cm per tick at the speed, for a robot of `mm_per_s_per_unit`.
    pub(crate) fn cm_per_tick(&self, mm_per_s_per_unit: f64) -> f64 {
        f64::from(self.speed_units) * mm_per_s_per_unit / 10.0 / self.prior.tick_hz
    }

    /// `ticks` rounded to a whole number of `tick_multiple`, at least one.
    pub(crate) fn whole_ticks(&self, ticks: f64) -> Result<u16, CalibrationError> {
        let m = f64::from(self.prior.tick_multiple);
        let t = ((ticks / m).round().max(1.0)) * m;
        if !(t.is_finite() && t <= f64::from(i16::MAX)) {
            return Err(CalibrationError::Invalid(format!(
                "a run of {t:.0} ticks is too long for the robot's table (speed too low?)"
            )));
        }
        Ok(t as u16)
    }
}

/// The runs of a calibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Forward over the bars.
    Forward,
    /// Back to the start line.
    Back,
    /// Spinning counter-clockwise over the turn mark.
    SpinLeft,
    /// Spinning clockwise over the turn mark.
    SpinRight,
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Stage::Forward => "the drive over the bars",
            Stage::Back => "the drive back to the start line",
            Stage::SpinLeft => "the spin to the left",
            Stage::SpinRight => "the spin to the right",
        })
    }
}

/// Calibrates the robot on `node`: uploads the step program, drives over the strip's bars and
/// back, spins both ways over the turn mark, and fits speed and turn rate. `progress` gets a
/// sentence at each stage and after each measurement. The robot's motors are at 0 when this
/// returns, whatever the outcome; `cancel` (Ctrl-C in the CLI) stops the robot at once.
///
/// The robot must stand with its wheel axle on the start line, centred, facing along the strip.
/// At 200 it takes about 4 × 3 s of driving and 2 × 13 s of spinning.
///
/// # Errors
/// [`CalibrationError`]: the robot's errors, cancellation, and every way the edges can fail to
/// match the strip, each with a sentence saying what to check.
pub fn calibrate(
    node: &mut Node,
    strip: &Strip,
    options: &CalibrationOptions,
    cancel: &AtomicBool,
    mut progress: impl FnMut(&str),
) -> Result<Calibration, CalibrationError> {
    options.validate().map_err(CalibrationError::Invalid)?;
    strip.validate().map_err(CalibrationError::Invalid)?;
    let runner = StepRunner::upload(node, options.run_options())?;
    let mut robot = OnRobot {
        node,
        runner,
        cancel,
    };
    measure(&mut robot, strip, options, &mut progress)
}

/// Something that executes a step table and returns its edge log: the robot, or a model of it
/// in the unit tests.
trait Executor {
    fn execute(
        &mut self,
        stage: Stage,
        segments: &[Segment],
    ) -> Result<Vec<Edge>, CalibrationError>;
}

struct OnRobot<'a> {
    node: &'a mut Node,
    runner: StepRunner,
    cancel: &'a AtomicBool,
}

impl Executor for OnRobot<'_> {
    fn execute(
        &mut self,
        stage: Stage,
        segments: &[Segment],
    ) -> Result<Vec<Edge>, CalibrationError> {
        if self.cancel.load(Ordering::SeqCst) {
            return Err(CalibrationError::Cancelled);
        }
        let report = self.runner.run(self.node, segments, self.cancel, |_| {})?;
        match report.outcome {
            Outcome::Finished => Ok(report.edges),
            Outcome::Cancelled => Err(CalibrationError::Cancelled),
            outcome => Err(CalibrationError::RunEnded {
                stage,
                outcome: outcome.describe(),
            }),
        }
    }
}

/// The runs and the fits, on any executor.
fn measure(
    robot: &mut impl Executor,
    strip: &Strip,
    options: &CalibrationOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<Calibration, CalibrationError> {
    let s = options.speed_units;
    // Forward: far enough for the prior robot, not off the paper for a fast one.
    let travel = (strip.ahead_cm - END_MARGIN_CM - GROUND_SENSOR_AHEAD_CM) / FASTEST_VS_PRIOR;
    let drive_ticks =
        options.whole_ticks(travel / options.cm_per_tick(options.prior.mm_per_s_per_unit))?;
    let seconds = |ticks: u16| f64::from(ticks) / options.prior.tick_hz;
    let mut passes = Vec::new();
    for round in 0..options.drive_rounds {
        progress(&format!(
            "driving over the bars at {s} ({:.1} s; round {} of {})",
            seconds(drive_ticks),
            round + 1,
            options.drive_rounds
        ));
        let table = pass_table(options, 2 * round as usize, drive_ticks);
        let edges = robot.execute(Stage::Forward, &table)?;
        let (forward, model) = fit_forward(strip, &edges, options, round)?;
        progress(&format!(
            "forward: {:.4} mm/s per unit ({} bars, heading {:+.1}°)",
            forward.mm_per_s_per_unit, forward.bars, forward.heading_deg
        ));
        passes.push(forward);
        let forward_ticks = table.iter().map(|t| t.ticks).sum();
        progress("driving back to the start line");
        let table = pass_table(options, 2 * round as usize + 1, drive_ticks);
        let edges = robot.execute(Stage::Back, &table)?;
        let backward = fit_backward(strip, &edges, &model, forward_ticks, options, round)?;
        progress(&format!(
            "backward: {:.4} mm/s per unit ({} bars)",
            backward.mm_per_s_per_unit, backward.bars
        ));
        passes.push(backward);
    }
    let speeds: Vec<f64> = passes.iter().map(|p| p.mm_per_s_per_unit).collect();
    let mm_per_s_per_unit = speeds.iter().sum::<f64>() / speeds.len() as f64;
    let speed_spread_percent = (speeds
        .iter()
        .map(|v| (v - mm_per_s_per_unit).powi(2))
        .sum::<f64>()
        / speeds.len() as f64)
        .sqrt()
        / mm_per_s_per_unit
        * 100.0;

    // Spins: planned from the measured speed and the prior wheel base.
    let omega = 2.0 * options.cm_per_tick(mm_per_s_per_unit) / options.prior.wheel_base_cm;
    let spin_ticks = options.whole_ticks(options.spin_turns * std::f64::consts::TAU / omega)?;
    let mut spins = Vec::new();
    for (stage, left, name) in [
        (Stage::SpinLeft, -s, "left"),
        (Stage::SpinRight, s, "right"),
    ] {
        progress(&format!(
            "spinning {name} over the turn mark ({} turns, {:.1} s)",
            options.spin_turns,
            seconds(spin_ticks)
        ));
        spins.push(robot.execute(
            stage,
            &[Segment {
                left,
                right: -left,
                ticks: spin_ticks,
            }],
        )?);
    }
    let (left, right, deg_per_s) = fit_turn(&spins[0], &spins[1], options.prior.tick_hz)?;

    let wheel_cm_per_s = f64::from(s) * mm_per_s_per_unit / 10.0;
    let calibration = Calibration {
        speed_units: s,
        mm_per_s_per_unit,
        deg_per_s_per_unit: deg_per_s / f64::from(s),
        wheel_base_cm: 2.0 * wheel_cm_per_s / deg_per_s.to_radians(),
        speed_spread_percent,
        passes,
        left,
        right,
        ground: None,
    };
    calibration
        .apply(&options.prior)
        .validate()
        .map_err(CalibrationError::Implausible)?;
    progress(&format!(
        "turn rate: {:.4} °/s per unit; effective wheel base {:.2} cm",
        calibration.deg_per_s_per_unit, calibration.wheel_base_cm
    ));
    Ok(calibration)
}

/// Where pass `p` (0, 1, 2, ...: forward, back, forward, ...) puts the robot's position grid,
/// as a fraction of one physics step: the van der Corput sequence 0, ½, ¼, ¾, ⅛, ...
fn grid_offset(p: usize) -> f64 {
    let (mut p, mut base, mut offset) = (p, 0.5, 0.0);
    while p > 0 {
        if p & 1 == 1 {
            offset += base;
        }
        p >>= 1;
        base /= 2.0;
    }
    offset
}

/// The table of pass `p`: one physics step at a fraction of the speed that moves the robot's
/// position grid to [`grid_offset`]`(p)`, then `ticks` at the speed (forward for even `p`).
///
/// The playground moves the robot once per physics step, from rest, so the positions at which
/// it can see an edge lie on a grid anchored where the pass starts, and every pass from the same
/// place would make the same quantisation error. A first step at `f · S` shifts the grid by `f`
/// of a step; the passes then sample different phases and their mean cancels most of the error.
/// (A real robot reads its sensors on its own 10 Hz timer, at a random phase anyway; there the
/// short first step is harmless.)
fn pass_table(options: &CalibrationOptions, p: usize, ticks: u16) -> Vec<Segment> {
    let forward = p.is_multiple_of(2);
    let before = if p == 0 { 0.0 } else { grid_offset(p - 1) };
    // Forward steps move the grid forward, backward steps backward.
    let shift = if forward {
        grid_offset(p) - before
    } else {
        before - grid_offset(p)
    };
    let fraction = shift.rem_euclid(1.0);
    let s = if forward {
        options.speed_units
    } else {
        -options.speed_units
    };
    let mut table = Vec::new();
    let prefix = (f64::from(s) * fraction).round() as i16;
    if prefix != 0 {
        table.push(Segment {
            left: prefix,
            right: prefix,
            ticks: options.prior.tick_multiple as u16,
        });
    }
    table.push(Segment {
        left: s,
        right: s,
        ticks,
    });
    table
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::Pass;
    use crate::strip::GROUND_SENSOR_SIDE_CM;
    use hpl_core::energy::ground_reading;
    use hpl_core::motion::{self, Pose};

    /// A model of the playground's Thymio on the strip: exact kinematics with the true speed
    /// and wheel base, ±2.7 % wheel noise per physics step, physics every 3 ticks, Enki's
    /// ground sensor (a 9 × 9 Gaussian footprint over ±1 cm, sd 0.4 cm, and its sigmoid), and
    /// the step program's edge log (hysteresis thresholds, 32 entries, sensors marked light at
    /// the start of each run).
    struct Model {
        strip: Strip,
        truth: RobotProfile,
        pose: Pose,
        /// Ticks into the current physics step.
        phase: u32,
        rng: u64,
        noise: f64,
        thresholds: (f64, f64),
        runs: usize,
        cancel_after: Option<usize>,
    }

    impl Model {
        fn new(truth: RobotProfile, start: Pose) -> Model {
            let rule = CalibrationOptions::default().run_options().rule;
            let range = f64::from(rule.range());
            Model {
                strip: Strip::default(),
                truth,
                pose: start,
                phase: 1,
                rng: 0x9E37_79B9_7F4A_7C15,
                noise: 0.027,
                thresholds: (
                    f64::from(rule.black) + (range * 3.0 / 8.0).trunc(),
                    f64::from(rule.black) + (range * 5.0 / 8.0).trunc(),
                ),
                runs: 0,
                cancel_after: None,
            }
        }

        fn uniform(&mut self) -> f64 {
            // xorshift64*
            self.rng ^= self.rng >> 12;
            self.rng ^= self.rng << 25;
            self.rng ^= self.rng >> 27;
            let v = self.rng.wrapping_mul(0x2545_F491_4F6C_DD1D);
            (v >> 11) as f64 / (1u64 << 53) as f64
        }

        fn reading(&self, sensor: usize) -> f64 {
            let side = if sensor == 0 {
                GROUND_SENSOR_SIDE_CM
            } else {
                -GROUND_SENSOR_SIDE_CM
            };
            let (sx, sy) = self.pose.point_in_frame(GROUND_SENSOR_AHEAD_CM, side);
            let (mut v, mut sum) = (0.0, 0.0);
            for i in 0..9 {
                for j in 0..9 {
                    let (dx, dy) = (f64::from(i - 4) / 4.0, f64::from(j - 4) / 4.0);
                    let w = (-(dx * dx + dy * dy) / (2.0 * 0.4 * 0.4)).exp();
                    let gray = if self.strip.is_dark(sx + dx, sy + dy) {
                        0.0
                    } else {
                        1.0
                    };
                    v += w * gray;
                    sum += w;
                }
            }
            ground_reading(v / sum)
        }
    }

    impl Executor for Model {
        fn execute(
            &mut self,
            _stage: Stage,
            segments: &[Segment],
        ) -> Result<Vec<Edge>, CalibrationError> {
            if self.cancel_after == Some(self.runs) {
                return Err(CalibrationError::Cancelled);
            }
            self.runs += 1;
            let mut edges = Vec::new();
            let mut dark = [false, false];
            let mut readings = [self.reading(0), self.reading(1)];
            let mut clock = 0i16;
            for seg in segments {
                for _ in 0..seg.ticks {
                    clock += 1;
                    for s in 0..2 {
                        let g = readings[s];
                        let edge = if !dark[s] && g < self.thresholds.0 {
                            Some(true)
                        } else if dark[s] && g > self.thresholds.1 {
                            Some(false)
                        } else {
                            None
                        };
                        if let Some(to_dark) = edge {
                            dark[s] = to_dark;
                            if edges.len() < 32 {
                                edges.push(Edge {
                                    clock,
                                    sensor: s as u8,
                                    to_dark,
                                });
                            }
                        }
                    }
                    self.phase += 1;
                    if self.phase == 3 {
                        // The physics step, with the targets of the step's last tick.
                        self.phase = 0;
                        let mut noisy = |v: i16| {
                            let n = 1.0 + self.noise * (2.0 * self.uniform() - 1.0);
                            (f64::from(v) * n).round() as i16
                        };
                        let step = Segment {
                            left: noisy(seg.left),
                            right: noisy(seg.right),
                            ticks: 3,
                        };
                        self.pose = motion::advance(self.pose, step, &self.truth);
                        readings = [self.reading(0), self.reading(1)];
                    }
                }
            }
            // Time passes between runs: another phase.
            self.phase = (self.phase + 1) % 3;
            Ok(edges)
        }
    }

    fn truth(mm_per_s_per_unit: f64, wheel_base_cm: f64) -> RobotProfile {
        RobotProfile {
            mm_per_s_per_unit,
            wheel_base_cm,
            ..RobotProfile::default()
        }
    }

    fn deg_per_s_per_unit(p: &RobotProfile) -> f64 {
        (2.0 * p.mm_per_s_per_unit / 10.0 / p.wheel_base_cm).to_degrees()
    }

    fn run(model: &mut Model) -> Result<Calibration, CalibrationError> {
        let strip = model.strip.clone();
        let mut lines = Vec::new();
        let r = measure(model, &strip, &CalibrationOptions::default(), &mut |m| {
            lines.push(m.to_owned())
        });
        assert!(!lines.is_empty());
        r
    }

    #[test]
    fn calibration_recovers_speed_and_turn_rate_within_half_a_percent() {
        let cases = [
            (truth(0.332, 9.4), Pose::default(), 0.0),
            (truth(0.300, 9.0), Pose::new_deg(0.4, -0.6, 3.0), 0.027),
            (truth(0.370, 9.9), Pose::new_deg(-0.5, 0.5, -4.0), 0.027),
            (truth(0.290, 8.8), Pose::new_deg(0.0, 0.3, 1.5), 0.027),
        ];
        for (i, (t, start, noise)) in cases.into_iter().enumerate() {
            let mut m = Model::new(t.clone(), start);
            m.noise = noise;
            m.phase = i as u32 % 3;
            let c = run(&mut m).unwrap_or_else(|e| panic!("case {i}: {e}"));
            let speed = c.mm_per_s_per_unit / t.mm_per_s_per_unit - 1.0;
            let turn = c.deg_per_s_per_unit / deg_per_s_per_unit(&t) - 1.0;
            let base = c.wheel_base_cm / t.wheel_base_cm - 1.0;
            println!(
                "case {i}: speed {:+.3} %, turn {:+.3} %, wheel base {:+.3} %\n{c}",
                speed * 100.0,
                turn * 100.0,
                base * 100.0
            );
            assert!(
                speed.abs() < 0.005,
                "case {i}: speed off by {:.3} %",
                speed * 100.0
            );
            assert!(
                turn.abs() < 0.005,
                "case {i}: turn off by {:.3} %",
                turn * 100.0
            );
            assert!(
                base.abs() < 0.008,
                "case {i}: base off by {:.3} %",
                base * 100.0
            );
            assert_eq!(c.passes.len(), 4);
            let forward = &c.passes[0];
            assert!(
                (forward.heading_deg - start.theta_deg()).abs() < 1.5,
                "case {i}"
            );
            assert!((forward.start_cm - start.x).abs() < 0.4, "case {i}");
            assert!(c.passes.iter().all(|p| p.bars >= 5), "case {i}");
            let l = c.left.as_ref().unwrap();
            let r = c.right.as_ref().unwrap();
            assert!(
                l.intervals >= 6 && r.intervals >= 4,
                "case {i}: {l:?} {r:?}"
            );
            // Applying it gives the measured turn rate back through the motion model.
            let p = c.apply(&RobotProfile::default());
            p.validate().unwrap();
            assert!((deg_per_s_per_unit(&p) / c.deg_per_s_per_unit - 1.0).abs() < 1e-9);
            assert_eq!(p.step_cm, 11.0);
            // The robot ends about where it started: both spins cancel, the drives too.
            assert!(m.pose.distance(&start) < 1.0, "case {i}: {:?}", m.pose);
        }
    }

    #[test]
    fn a_robot_off_the_strip_sees_no_bars() {
        let mut m = Model::new(truth(0.332, 9.4), Pose::new_deg(0.0, 7.5, 0.0));
        let err = run(&mut m).unwrap_err();
        assert!(
            matches!(
                err,
                CalibrationError::TooFewBars {
                    pass: Pass::Forward,
                    seen: 0,
                    of: 7
                }
            ),
            "{err}"
        );
        assert!(
            err.to_string()
                .contains("saw 0 bars of 7: is it on the strip"),
            "{err}"
        );
    }

    #[test]
    fn a_very_slow_robot_sees_one_bar_and_is_told_so() {
        let mut m = Model::new(truth(0.085, 9.4), Pose::default());
        let err = run(&mut m).unwrap_err();
        assert!(err.to_string().contains("saw 1 bar of 7"), "{err}");
    }

    #[test]
    fn placement_errors_are_explained() {
        // On the first bar.
        let mut m = Model::new(truth(0.332, 9.4), Pose::new_deg(3.3, 0.0, 0.0));
        assert!(matches!(
            run(&mut m).unwrap_err(),
            CalibrationError::StartedOnBar
        ));
        // Two centimetres behind the line.
        let mut m = Model::new(truth(0.332, 9.4), Pose::new_deg(-2.0, 0.0, 0.0));
        let err = run(&mut m).unwrap_err();
        assert!(
            matches!(err, CalibrationError::Misplaced { ahead_cm } if (ahead_cm + 2.0).abs() < 0.4),
            "{err}"
        );
        assert!(
            err.to_string().contains("cm behind the start line"),
            "{err}"
        );
        // Turned 15° to the right (from 2 cm left of the centre line, to stay on the bars).
        let mut m = Model::new(truth(0.332, 9.4), Pose::new_deg(0.0, 2.0, -15.0));
        let err = run(&mut m).unwrap_err();
        assert!(
            matches!(err, CalibrationError::Crooked { heading_deg } if (heading_deg + 15.0).abs() < 2.0),
            "{err}"
        );
        assert!(err.to_string().contains("right of the strip"), "{err}");
        // 2.5 cm to the right of the centre line: the bars are seen, the turn mark is not.
        let mut m = Model::new(truth(0.332, 9.4), Pose::new_deg(0.0, -2.5, 0.0));
        let err = run(&mut m).unwrap_err();
        assert!(matches!(err, CalibrationError::TooFewTurns { .. }), "{err}");
    }

    #[test]
    fn cancelling_stops_between_runs() {
        let mut m = Model::new(truth(0.332, 9.4), Pose::default());
        m.cancel_after = Some(3);
        assert!(matches!(
            run(&mut m).unwrap_err(),
            CalibrationError::Cancelled
        ));
        assert_eq!(m.runs, 3);
    }

    #[test]
    fn passes_sample_four_phases_of_the_physics_step() {
        let o = CalibrationOptions::default();
        assert_eq!(
            (0..5).map(grid_offset).collect::<Vec<_>>(),
            [0.0, 0.5, 0.25, 0.75, 0.125]
        );
        let prefixes: Vec<Vec<Segment>> = (0..4).map(|p| pass_table(&o, p, 282)).collect();
        assert_eq!(prefixes[0].len(), 1);
        let speeds: Vec<i16> = prefixes[1..].iter().map(|t| t[0].left).collect();
        assert_eq!(speeds, [-100, 150, -100]);
        assert!(
            prefixes[1..]
                .iter()
                .all(|t| t[0].ticks == 3 && t[1].ticks == 282)
        );
        // Where each pass's grid lies, in steps: 0, ½, ¼ (= 1¼), ¾ (= ¾).
        let mut at = 0.0;
        for (p, t) in prefixes.iter().enumerate() {
            let moved: f64 = t
                .iter()
                .map(|s| f64::from(s.left) / 200.0 * f64::from(s.ticks) / 3.0)
                .sum();
            let grid = at
                + if t.len() == 2 {
                    f64::from(t[0].left) / 200.0
                } else {
                    0.0
                };
            assert!(
                (grid.rem_euclid(1.0) - grid_offset(p)).abs() < 1e-9,
                "pass {p}"
            );
            at += moved;
        }
        assert!(
            at.abs() < 1.0,
            "the robot ends within a step of the start: {at}"
        );
    }

    #[test]
    fn options_are_checked() {
        let mut o = CalibrationOptions::default();
        o.validate().unwrap();
        assert_eq!(o.run_options().rule.dark_extra, 0);
        assert_eq!(o.run_options().rule.white, 938);
        o.speed_units = 600;
        assert!(o.validate().unwrap_err().contains("speed_units"));
        o.speed_units = 200;
        o.drive_rounds = 0;
        assert!(o.validate().unwrap_err().contains("drive_rounds"));
        o.drive_rounds = 2;
        o.spin_turns = 0.5;
        assert!(o.validate().unwrap_err().contains("spin_turns"));
    }

    #[test]
    fn the_plan_fits_the_paper_for_robots_a_quarter_faster() {
        let s = Strip::default();
        let o = CalibrationOptions::default();
        let travel = (s.ahead_cm - END_MARGIN_CM - GROUND_SENSOR_AHEAD_CM) / FASTEST_VS_PRIOR;
        let ticks = o.whole_ticks(travel / o.cm_per_tick(0.332)).unwrap();
        assert_eq!(ticks % 3, 0);
        let end =
            |factor: f64| GROUND_SENSOR_AHEAD_CM + f64::from(ticks) * o.cm_per_tick(0.332 * factor);
        assert!(end(FASTEST_VS_PRIOR) < s.ahead_cm - 0.3);
        // The prior robot sees six bars, one 20 % slower five.
        assert!(end(1.0) > s.bar_edges_cm(5).1 && end(1.0) < s.bar_edges_cm(6).0);
        assert!(end(0.8) > s.bar_edges_cm(4).0);
    }
}
