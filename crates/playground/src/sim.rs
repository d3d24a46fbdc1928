//! The simulator: a program on a map, tick by tick, as the robot runs it.
//!
//! Nothing here is a second definition of the robot. The wheel speeds and durations are
//! [`hpl_core::motion::segment_for`]'s step table, the motion is [`hpl_core::motion::advance`]
//! applied over one 100 Hz tick at a time, and the energy is [`hpl_core::EnergyMeter::tick`]
//! called with the segment's motor targets and the two ground readings, as the on-robot program
//! does every `motor` tick.
//!
//! Per tick, in the robot's order: the ground sensors read the ground under their positions
//! (7.2 cm ahead of the wheel axis, 1.15 cm to either side; [`SENSOR_AHEAD_CM`]) at the pose the
//! tick starts from, the meter charges the tick, then the robot moves for 10 ms. The ground is
//! the map's raster ([`crate::map::Ground`], 10 px/cm, nearest pixel: the playground's texture),
//! read through the profile's ground response ([`hpl_core::GroundResponse`], noise-free; the
//! default profile's is the playground's sensor model [`hpl_core::energy::ground_reading`]).
//! The energy rule is the caller's: give [`hpl_core::RobotProfile::energy_rule`] for the rule
//! the robot of that profile runs.
//!
//! Each primitive's tick-by-tick motion is integrated once, from the origin, when the simulator
//! is made, and then placed at the pose the primitive starts from (a rigid motion: the same
//! result up to rounding of the order of 1e-13 cm). This makes a primitive cost a few
//! microseconds, which the planner needs.
//!
//! The run stops early when part of the robot's body leaves the sheet ([`Verdict::LeftMap`],
//! checked after every tick with [`Map::holds_body`], the rule the planner prunes its moves with)
//! or when the meter reaches zero ([`Verdict::OutOfEnergy`]: the robot stops at zero, even on
//! the very last tick). A run whose start does not hold the body is refused
//! ([`SimError::StartOffSheet`]). Otherwise it ends after the last symbol, on a location
//! ([`Verdict::ReachedTarget`]) or not ([`Verdict::FinishedElsewhere`]). The robot is on a
//! location when its centre is within [`VISIT_RADIUS_CM`] (0.5 cm) of the location's centre at
//! the end of a symbol.
//!
//! Not modelled: wheel noise (±2.7 % in the playground), sensor noise, the playground's 30 ms
//! physics step (it moves the robot three ticks at a time; the robot here moves every tick), and
//! collisions.

use crate::map::{GROUND_PX_PER_CM, Ground, Map, PoseDeg, StartPose};
use hpl_core::motion::{self, Pose, Segment};
use hpl_core::{EnergyMeter, EnergyRule, RobotProfile, Symbol};
use serde::Serialize;

/// Ground sensors: distance ahead of the wheel axis, cm (Enki's Thymio model).
pub const SENSOR_AHEAD_CM: f64 = 7.2;
/// Ground sensors: distance to either side of the robot's axis, cm.
pub const SENSOR_SIDE_CM: f64 = 1.15;
/// The robot is on a location when its centre is this close to the location's centre, cm.
///
/// Small on purpose: the primitives' lattice has points near the 11 cm grid that are not on it
/// (two diagonal arcs move 31.1 cm, 1.9 cm short of three steps; five move 77.8 cm, 0.8 cm past
/// seven), and a radius of 2 cm would let the planner "reach" locations it misses. The simulated
/// primitives land within 0.3 mm of the ideal ones, so 0.5 cm leaves room for 15 of them.
/// [`Simulator::with_visit_radius`] sets another (a real robot needs more).
pub const VISIT_RADIUS_CM: f64 = 0.5;
/// A trajectory point is kept every this many ticks (the playground's 30 ms physics step).
pub const TRACE_EVERY_TICKS: u32 = 3;

/// Why a simulation could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The robot profile is out of range.
    #[error("invalid robot profile: {0}")]
    Profile(String),
    /// The energy rule is out of range.
    #[error("invalid energy rule: {0}")]
    Rule(String),
    /// Part of the robot's body is off the sheet at the start.
    #[error(
        "the robot does not fit on map `{map}` at its start: at x {x:.1} cm, y {y:.1} cm, facing \
         {heading_deg:.0}°, part of its body is off the sheet; start farther from the edge or \
         facing another way"
    )]
    StartOffSheet {
        /// The map.
        map: String,
        /// x of the start, cm.
        x: f64,
        /// y of the start, cm.
        y: f64,
        /// Heading of the start, degrees.
        heading_deg: f64,
    },
    /// The target is not a location of the map.
    #[error("map `{map}` has no location `{name}`")]
    UnknownLocation {
        /// The map.
        map: String,
        /// The name asked for.
        name: String,
    },
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The program ran to its end on the target (without a target: on any location).
    ReachedTarget,
    /// The energy ran out before the program's end (the robot stopped).
    OutOfEnergy,
    /// Part of the robot's body left the sheet (the run stopped there).
    LeftMap,
    /// The program ran to its end, but not on the target.
    FinishedElsewhere,
}

impl Verdict {
    /// The identifier in JSON (`reached_target`, …).
    pub fn id(self) -> &'static str {
        match self {
            Verdict::ReachedTarget => "reached_target",
            Verdict::OutOfEnergy => "out_of_energy",
            Verdict::LeftMap => "left_map",
            Verdict::FinishedElsewhere => "finished_elsewhere",
        }
    }
}

/// One point of the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TracePoint {
    /// Ticks since the start.
    pub tick: u32,
    /// The pose after this tick.
    pub pose: Pose,
    /// Energy left after this tick.
    pub energy_left: i32,
}

/// What one symbol did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepRecord {
    /// The symbol.
    pub symbol: Symbol,
    /// Pose at its end (or where the run stopped).
    pub pose: PoseDeg,
    /// Energy it used.
    pub energy_used: i32,
    /// Energy left after it.
    pub energy_left: i32,
    /// The location the robot is on at its end.
    pub location: Option<String>,
    /// Whether it ran to its end.
    pub completed: bool,
}

/// The outcome of a run. Serialises to the `hpl sim --json` shape (plus `target`, `ticks` and
/// the per-symbol `steps`); the trajectory is left out of the JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimResult {
    /// Final pose.
    pub pose: PoseDeg,
    /// Energy used.
    pub energy_used: i32,
    /// Energy left.
    pub energy_left: i32,
    /// Locations the robot stood on at the end of a symbol, in order, repeats in a row merged
    /// (the start is not counted).
    pub visited: Vec<String>,
    /// The location the robot ends on, if it completed the program on one.
    pub reached: Option<String>,
    /// How it ended.
    pub verdict: Verdict,
    /// The target it was given.
    pub target: Option<String>,
    /// Ticks run.
    pub ticks: u32,
    /// Per symbol, as far as the run went.
    pub steps: Vec<StepRecord>,
    /// Where the run started.
    pub start: StartPose,
    /// Poses every [`TRACE_EVERY_TICKS`] ticks and at the end of every symbol, starting with
    /// the start pose (tick 0).
    #[serde(skip)]
    pub trajectory: Vec<TracePoint>,
}

impl SimResult {
    /// The trajectory's poses (for [`crate::render::preview_png`]).
    pub fn poses(&self) -> Vec<Pose> {
        self.trajectory.iter().map(|t| t.pose).collect()
    }
}

/// One tick of a primitive, in the frame of the primitive's start pose.
#[derive(Debug, Clone, Copy)]
struct Tick {
    /// The two sensors (left, right) at the tick's start pose.
    sensors: [(f64, f64); 2],
    /// The pose after the tick.
    after: Pose,
    /// Sine and cosine of that pose's heading.
    after_sin_cos: (f64, f64),
}

/// A primitive integrated once from the origin.
#[derive(Debug, Clone)]
struct Primitive {
    segment: Segment,
    ticks: Vec<Tick>,
    /// The farthest the wheel axle's middle gets from where the primitive starts, cm: a
    /// start at least the body's reach plus this from every edge keeps the body on the sheet
    /// through the whole move.
    span_cm: f64,
}

impl Primitive {
    fn new(symbol: Symbol, profile: &RobotProfile) -> Primitive {
        let segment = motion::segment_for(symbol, profile);
        let one = Segment {
            ticks: 1,
            ..segment
        };
        let mut pose = Pose::default();
        let ticks: Vec<Tick> = (0..segment.ticks)
            .map(|_| {
                let sensors = [
                    pose.point_in_frame(SENSOR_AHEAD_CM, SENSOR_SIDE_CM),
                    pose.point_in_frame(SENSOR_AHEAD_CM, -SENSOR_SIDE_CM),
                ];
                pose = motion::advance(pose, one, profile);
                Tick {
                    sensors,
                    after: pose,
                    after_sin_cos: pose.theta.sin_cos(),
                }
            })
            .collect();
        let span_cm = ticks
            .iter()
            .map(|t| t.after.x.hypot(t.after.y))
            .fold(0.0, f64::max);
        Primitive {
            segment,
            ticks,
            span_cm,
        }
    }
}

/// A rigid placement of the primitive's frame at a start pose.
#[derive(Clone, Copy)]
struct Frame {
    x: f64,
    y: f64,
    theta: f64,
    sin: f64,
    cos: f64,
}

impl Frame {
    fn new(p: Pose) -> Frame {
        let (sin, cos) = p.theta.sin_cos();
        Frame {
            x: p.x,
            y: p.y,
            theta: p.theta,
            sin,
            cos,
        }
    }

    #[inline]
    fn point(&self, (rx, ry): (f64, f64)) -> (f64, f64) {
        (
            self.x + rx * self.cos - ry * self.sin,
            self.y + rx * self.sin + ry * self.cos,
        )
    }

    fn pose(&self, rel: Pose) -> Pose {
        let (x, y) = self.point((rel.x, rel.y));
        Pose {
            x,
            y,
            theta: motion::normalise_angle(self.theta + rel.theta),
        }
    }
}

/// A map, its ground raster, a robot profile and an energy rule, ready to run programs.
#[derive(Debug, Clone)]
pub struct Simulator {
    map: Map,
    ground: Ground,
    profile: RobotProfile,
    rule: EnergyRule,
    primitives: Vec<Primitive>,
    visit_radius_cm: f64,
    /// The body's reach ([`hpl_core::Body::reach_cm`]), for the quick accept of every tick.
    reach_cm: f64,
}

impl Simulator {
    /// A simulator on `map`'s ground at [`GROUND_PX_PER_CM`].
    ///
    /// # Errors
    /// [`SimError::Profile`] or [`SimError::Rule`] when they do not validate.
    pub fn new(
        map: &Map,
        profile: &RobotProfile,
        rule: &EnergyRule,
    ) -> Result<Simulator, SimError> {
        Simulator::with_ground(map, Ground::new(map, GROUND_PX_PER_CM), profile, rule)
    }

    /// A simulator on a given ground raster (for instance a world texture read back), read
    /// through `profile`'s ground response ([`Ground::with_response`]).
    ///
    /// # Errors
    /// As [`Simulator::new`].
    pub fn with_ground(
        map: &Map,
        ground: Ground,
        profile: &RobotProfile,
        rule: &EnergyRule,
    ) -> Result<Simulator, SimError> {
        profile.validate().map_err(SimError::Profile)?;
        rule.validate().map_err(SimError::Rule)?;
        let primitives = Symbol::ALL
            .iter()
            .map(|&s| Primitive::new(s, profile))
            .collect();
        Ok(Simulator {
            map: map.clone(),
            ground: ground.with_response(&profile.ground),
            profile: profile.clone(),
            rule: rule.clone(),
            primitives,
            visit_radius_cm: VISIT_RADIUS_CM,
            reach_cm: profile.body.reach_cm(),
        })
    }

    /// Sets the radius within which the robot is on a location (default [`VISIT_RADIUS_CM`]).
    pub fn with_visit_radius(mut self, radius_cm: f64) -> Simulator {
        self.visit_radius_cm = radius_cm;
        self
    }

    /// The radius within which the robot is on a location, cm.
    pub fn visit_radius_cm(&self) -> f64 {
        self.visit_radius_cm
    }

    /// The map.
    pub fn map(&self) -> &Map {
        &self.map
    }

    /// The ground raster.
    pub fn ground(&self) -> &Ground {
        &self.ground
    }

    /// The robot profile.
    pub fn profile(&self) -> &RobotProfile {
        &self.profile
    }

    /// The energy rule.
    pub fn rule(&self) -> &EnergyRule {
        &self.rule
    }

    /// The step-table entry of a symbol.
    pub fn segment(&self, symbol: Symbol) -> Segment {
        self.primitives[symbol.index()].segment
    }

    /// The name of the location the centre `pose` stands on.
    pub fn location_at(&self, pose: &Pose) -> Option<&str> {
        self.map
            .location_near(pose.x, pose.y, self.visit_radius_cm)
            .map(|l| l.name.as_str())
    }

    /// Whether the robot's whole body is on the sheet at `pose` ([`Map::holds_body`]).
    pub fn holds_body(&self, pose: &Pose) -> bool {
        self.map.holds_body(pose, &self.profile)
    }

    /// Where a run from `start` starts, as outputs state it.
    pub fn start_of(&self, start: &Pose) -> StartPose {
        StartPose {
            location: self.location_at(start).map(str::to_string),
            x: start.x,
            y: start.y,
            heading_deg: start.theta_deg(),
        }
    }

    /// Refuses a start whose body is off the sheet.
    ///
    /// # Errors
    /// [`SimError::StartOffSheet`].
    pub fn check_start(&self, start: &Pose) -> Result<(), SimError> {
        if self.holds_body(start) {
            Ok(())
        } else {
            Err(SimError::StartOffSheet {
                map: self.map.name.clone(),
                x: start.x,
                y: start.y,
                heading_deg: start.theta_deg(),
            })
        }
    }

    /// Whether the body is on the sheet after tick `t` of a primitive driven in `frame`: the
    /// same answer as [`Simulator::holds_body`] of `frame.pose(t.after)`, with the pose's
    /// heading worked out only when the centre is near an edge.
    #[inline]
    fn holds_after(&self, frame: &Frame, t: &Tick) -> bool {
        let (x, y) = frame.point((t.after.x, t.after.y));
        if self.map.clear_of_edges(x, y, self.reach_cm) {
            return true;
        }
        // The heading after the tick, by angle addition: no trigonometry per tick.
        let (ts, tc) = t.after_sin_cos;
        let (s, c) = (
            frame.sin * tc + frame.cos * ts,
            frame.cos * tc - frame.sin * ts,
        );
        let b = self.profile.body.bounds_at(x, y, s, c);
        b.min_x >= 0.0
            && b.min_y >= 0.0
            && b.max_x <= self.map.width()
            && b.max_y <= self.map.height()
    }

    /// What the two ground sensors read at tick `t` of a primitive driven in `frame`.
    #[inline]
    fn readings(&self, frame: &Frame, t: &Tick) -> [i16; 2] {
        t.sensors.map(|sensor| {
            let (x, y) = frame.point(sensor);
            self.ground.reading_at(x, y)
        })
    }

    /// One symbol from `start`, as the planner moves: the end pose and the energy rule's raw
    /// cost (the sum of [`EnergyRule::tick_cost`], before division by `cost_per_energy`), or
    /// `None` when the body leaves the sheet during the move, after any of its ticks (the
    /// tick at which [`Simulator::run`] stops with [`Verdict::LeftMap`]). The energy capacity
    /// is not applied here.
    pub fn drive_raw(&self, start: Pose, symbol: Symbol) -> Option<(Pose, i64)> {
        let prim = &self.primitives[symbol.index()];
        let frame = Frame::new(start);
        let (l, r) = (prim.segment.left, prim.segment.right);
        let mut raw = 0i64;
        // Far from every edge the body cannot leave the sheet during the move: no tick to check.
        let clear = self
            .map
            .clear_of_edges(start.x, start.y, self.reach_cm + prim.span_cm);
        for t in &prim.ticks {
            raw += i64::from(self.rule.tick_cost(l, r, self.readings(&frame, t)));
            if !clear && !self.holds_after(&frame, t) {
                return None;
            }
        }
        let end = prim.ticks.last().map_or(start, |t| frame.pose(t.after));
        Some((end, raw))
    }

    /// Runs `program` from `start`. With a `target`, [`Verdict::ReachedTarget`] means ending on
    /// it; without one, on any location.
    ///
    /// # Errors
    /// [`SimError::UnknownLocation`] when the target is not on the map,
    /// [`SimError::StartOffSheet`] when the body is off the sheet at the start.
    pub fn run(
        &self,
        program: &[Symbol],
        start: Pose,
        target: Option<&str>,
    ) -> Result<SimResult, SimError> {
        if let Some(t) = target
            && self.map.location(t).is_none()
        {
            return Err(SimError::UnknownLocation {
                map: self.map.name.clone(),
                name: t.to_string(),
            });
        }
        self.check_start(&start)?;
        let mut meter = EnergyMeter::new(self.rule.clone());
        let mut pose = start;
        let mut tick = 0u32;
        let mut trajectory = vec![TracePoint {
            tick,
            pose,
            energy_left: meter.energy(),
        }];
        let mut steps = Vec::with_capacity(program.len());
        let mut visited: Vec<String> = Vec::new();
        let mut stopped: Option<Verdict> = None;
        for &symbol in program {
            let prim = &self.primitives[symbol.index()];
            let frame = Frame::new(pose);
            let (l, r) = (prim.segment.left, prim.segment.right);
            let before = meter.used();
            for t in &prim.ticks {
                meter.tick(l, r, self.readings(&frame, t));
                tick += 1;
                if meter.is_empty() {
                    // The robot zeroes its motors in the tick that empties the meter, before
                    // the physics moves it: this tick does not move the robot.
                    stopped = Some(Verdict::OutOfEnergy);
                    break;
                }
                pose = frame.pose(t.after);
                if tick.is_multiple_of(TRACE_EVERY_TICKS) {
                    trajectory.push(TracePoint {
                        tick,
                        pose,
                        energy_left: meter.energy(),
                    });
                }
                if !self.holds_after(&frame, t) {
                    stopped = Some(Verdict::LeftMap);
                    break;
                }
            }
            if trajectory.last().is_some_and(|p| p.tick != tick) {
                trajectory.push(TracePoint {
                    tick,
                    pose,
                    energy_left: meter.energy(),
                });
            }
            let location = if stopped.is_none() {
                self.location_at(&pose).map(str::to_string)
            } else {
                None
            };
            if let Some(loc) = &location
                && visited.last() != Some(loc)
            {
                visited.push(loc.clone());
            }
            steps.push(StepRecord {
                symbol,
                pose: pose.into(),
                energy_used: meter.used() - before,
                energy_left: meter.energy(),
                location,
                completed: stopped.is_none(),
            });
            if stopped.is_some() {
                break;
            }
        }
        let reached = match stopped {
            Some(_) => None,
            None => self.location_at(&pose).map(str::to_string),
        };
        let verdict = stopped.unwrap_or(match (&reached, target) {
            (Some(r), Some(t)) if r == t => Verdict::ReachedTarget,
            (Some(_), None) => Verdict::ReachedTarget,
            _ => Verdict::FinishedElsewhere,
        });
        Ok(SimResult {
            pose: pose.into(),
            energy_used: meter.used(),
            energy_left: meter.energy(),
            visited,
            reached,
            verdict,
            target: target.map(str::to_string),
            ticks: tick,
            steps,
            start: self.start_of(&start),
            trajectory,
        })
    }
}

/// Runs `program` on `map` from `start` (no target: ending on any location counts as reached).
/// Builds a [`Simulator`] each call; keep one to run many programs.
///
/// # Errors
/// As [`Simulator::new`] and [`Simulator::run`].
pub fn simulate(
    map: &Map,
    program: &[Symbol],
    start: Pose,
    profile: &RobotProfile,
    rule: &EnergyRule,
) -> Result<SimResult, SimError> {
    Simulator::new(map, profile, rule)?.run(program, start, None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_cost_matches_the_meter() {
        let map = Map::builtin("justhink").unwrap();
        let sim = Simulator::new(&map, &RobotProfile::default(), &EnergyRule::default()).unwrap();
        let program = [
            Symbol::Up,
            Symbol::ForwardLeft,
            Symbol::RotateRight,
            Symbol::Up,
            Symbol::Down,
        ];
        let start = map.start_pose();
        let res = sim.run(&program, start, None).unwrap();
        let mut pose = start;
        let mut raw = 0;
        for &s in &program {
            let (p, r) = sim.drive_raw(pose, s).unwrap();
            pose = p;
            raw += r;
        }
        assert_eq!(res.energy_used as i64, raw / 64);
        assert!(pose.distance(&res.pose.into()) < 1e-9);
    }
}
