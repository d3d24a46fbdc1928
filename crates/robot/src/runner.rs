//! The host side of a run: upload the step program, send a table, start it, feed the watchdog,
//! follow its progress, and make sure the motors end at zero whatever happens.
//!
//! [`StepRunner::upload`] puts the step program ([`hpl_step_program`]) on the robot once;
//! [`StepRunner::run`] can then execute any number of step tables (calibration runs several).
//! During a run the host, every [`RunOptions::poll_every`]:
//! - writes the watchdog back to [`RunOptions::watchdog_ticks`] (a host that stops doing so,
//!   because it crashed, was killed or lost the link, leaves a robot that stops by itself
//!   `watchdog_ticks` ticks after the last feed: 0.6 s by default, long enough for a laptop to
//!   stall for half a second without stopping the robot, short enough that a killed host leaves
//!   it running for well under a second);
//! - reads the program's header (state, step, energy, clock) and reports it to the caller;
//! - reads the wheel speeds the robot measures (`motor.*.speed`), kept per step for the
//!   robot's own estimate of where it went ([`RunReport::estimated_end`]);
//! - checks the caller's cancel flag (set by Ctrl-C in the CLI), and on it writes `state =
//!   Stopped` and zeroes the motors.
//!
//! Every error path zeroes the motors best-effort before returning the error.
//!
//! [`running_program`] tells, by reading only, whether a run of the step program is under way
//! on a node (this host's or another's): a run that finds one refuses to start, `hpl robot
//! list` calls the robot busy, and [`request_stop`] asks it to stop the way its own host would,
//! so that the host reports the run as stopped by another client rather than losing it.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use hpl_core::{EnergyRule, Segment};

use crate::claim::Claim;
use crate::error::{Error, Result};
use crate::node::Node;
pub use hpl_step_program::{Edge, RobotState};
use hpl_step_program::{
    HEADER_WORDS, Layout, MAX_EDGES, offset, rule_words, start_header, table_words,
};

/// How long the robot's clock may stand still during a run before the host gives up.
const STALLED_AFTER: Duration = Duration::from_secs(1);

/// How a run is driven.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunOptions {
    /// The energy rule the robot applies.
    pub rule: EnergyRule,
    /// Ticks of host silence after which the robot stops itself (0 turns the watchdog off).
    pub watchdog_ticks: i16,
    /// How often the host feeds the watchdog and reads the progress.
    pub poll_every: Duration,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            rule: EnergyRule::default(),
            watchdog_ticks: 60,
            poll_every: Duration::from_millis(100),
        }
    }
}

/// What the robot reported at one poll.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// The program's state.
    pub state: RobotState,
    /// Segments started so far (1 while the first runs).
    pub step: u16,
    /// Segments in the table.
    pub steps: u16,
    /// Energy left.
    pub energy: i16,
    /// Ticks since the start (wraps after 327 s).
    pub clock: u16,
    /// Ticks left of the current segment.
    pub ticks_left: i16,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Every segment was executed.
    Finished,
    /// The energy ran out; the robot stopped.
    OutOfEnergy,
    /// The robot stopped itself because the watchdog was not fed in time.
    HostLost,
    /// The caller cancelled the run; the robot was stopped.
    Cancelled,
    /// Another client stopped the run (`hpl stop`, or the web app's stop).
    StoppedElsewhere,
}

impl Outcome {
    /// Whether the program ran to its end.
    pub fn finished(self) -> bool {
        self == Outcome::Finished
    }

    /// A few words for people.
    pub fn describe(self) -> &'static str {
        match self {
            Outcome::Finished => "finished",
            Outcome::OutOfEnergy => "out of energy",
            Outcome::HostLost => "stopped by its watchdog (the host went silent)",
            Outcome::Cancelled => "stopped on request",
            Outcome::StoppedElsewhere => "stopped by another client (hpl stop)",
        }
    }
}

/// The end of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// How it ended.
    pub outcome: Outcome,
    /// The last progress read.
    pub last: Progress,
    /// Energy used.
    pub energy_used: i32,
    /// The light/dark edges seen under the ground sensors, in order.
    pub edges: Vec<Edge>,
    /// Wall time from start to end.
    pub wall: Duration,
    /// The wheel speeds the robot measured during each segment, `(left, right)` in motor
    /// units, averaged over the polls that fell well inside it; `None` for a segment no poll
    /// measured (too short, not reached, or a robot without `motor.*.speed`).
    pub wheel_speeds: Vec<Option<(f64, f64)>>,
}

/// Polls that fall within this many ticks of a segment's start or end are not used for its
/// measured speed: the wheels are still changing speed there.
const SPEED_SETTLE_TICKS: i16 = 5;

impl RunReport {
    /// The robot's own estimate of where the run took it from `start` (odometry): each
    /// segment done, with the wheel speeds the robot measured during it (the commanded ones
    /// where it measured none), for as many ticks as it ran.
    pub fn estimated_end(
        &self,
        start: hpl_core::motion::Pose,
        segments: &[Segment],
        profile: &hpl_core::RobotProfile,
    ) -> hpl_core::motion::Pose {
        let current = usize::from(self.last.step);
        let mut pose = start;
        for (i, segment) in segments.iter().enumerate().take(current) {
            let ticks = if i + 1 == current && !self.outcome.finished() {
                let left = self.last.ticks_left.clamp(0, segment.ticks as i16) as u16;
                segment.ticks - left
            } else {
                segment.ticks
            };
            let (left, right) = self
                .wheel_speeds
                .get(i)
                .copied()
                .flatten()
                .unwrap_or((f64::from(segment.left), f64::from(segment.right)));
            let measured = Segment {
                left: left.round() as i16,
                right: right.round() as i16,
                ticks,
            };
            pose = hpl_core::motion::advance(pose, measured, profile);
        }
        pose
    }
}

/// Sums of the measured wheel speeds per segment.
#[derive(Debug, Default, Clone)]
struct SpeedLog {
    sums: Vec<(f64, f64, u32)>,
}

impl SpeedLog {
    fn new(n: usize) -> SpeedLog {
        SpeedLog {
            sums: vec![(0.0, 0.0, 0); n],
        }
    }

    /// Keeps `(left, right)` for the segment running at `p`, unless the poll is close to the
    /// segment's start or end.
    fn record(&mut self, p: &Progress, segments: &[Segment], left: i16, right: i16) {
        let Some(i) = usize::from(p.step).checked_sub(1) else {
            return;
        };
        let (Some(segment), Some(sum)) = (segments.get(i), self.sums.get_mut(i)) else {
            return;
        };
        let elapsed = segment.ticks as i32 - i32::from(p.ticks_left);
        if p.state == RobotState::Running
            && elapsed >= i32::from(SPEED_SETTLE_TICKS)
            && p.ticks_left >= SPEED_SETTLE_TICKS
        {
            sum.0 += f64::from(left);
            sum.1 += f64::from(right);
            sum.2 += 1;
        }
    }

    fn means(&self) -> Vec<Option<(f64, f64)>> {
        self.sums
            .iter()
            .map(|&(l, r, n)| (n > 0).then(|| (l / f64::from(n), r / f64::from(n))))
            .collect()
    }
}

/// The step program, uploaded and running on one node.
#[derive(Debug, Clone)]
pub struct StepRunner {
    layout: Layout,
    options: RunOptions,
}

impl StepRunner {
    /// Assembles the step program for the node, uploads it and runs it (it then idles, motors
    /// at 0, until a table is sent).
    ///
    /// # Errors
    /// [`Error::InvalidRun`] for an energy rule that does not fit the robot's arithmetic,
    /// [`Error::StepProgram`] when the node lacks what the program needs, and the node's
    /// errors (after which the motors are zeroed).
    pub fn upload(node: &mut Node, options: RunOptions) -> Result<StepRunner> {
        options.rule.validate().map_err(Error::InvalidRun)?;
        let (words, layout) = hpl_step_program::assemble(node.description())?;
        node.upload_bytecode(&words)?;
        node.run()?;
        Ok(StepRunner { layout, options })
    }

    /// The variables' layout on this node.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The options.
    pub fn options(&self) -> &RunOptions {
        &self.options
    }

    /// Executes a step table to its end (or until the energy runs out, the watchdog fires or
    /// `cancel` is set), calling `progress` at every poll. The motors are at 0 when this returns,
    /// on success and on error (best-effort).
    ///
    /// # Errors
    /// [`Error::InvalidRun`] for a table longer than the node holds or with speeds beyond ±500,
    /// [`Error::ProgramLost`] when the program's state reads back as something it never sets
    /// (another client replaced it), and the node's errors.
    pub fn run(
        &self,
        node: &mut Node,
        segments: &[Segment],
        cancel: &AtomicBool,
        mut progress: impl FnMut(&Progress),
    ) -> Result<RunReport> {
        if segments.len() > usize::from(self.layout.max_steps) {
            return Err(Error::InvalidRun(format!(
                "{} steps; the robot holds at most {}",
                segments.len(),
                self.layout.max_steps
            )));
        }
        if let Some(s) = segments.iter().find(|s| s.ticks > i16::MAX as u16) {
            return Err(Error::InvalidRun(format!(
                "a step of {} ticks is longer than the robot counts ({} ticks, 327 s)",
                s.ticks,
                i16::MAX
            )));
        }
        if let Some(s) = segments
            .iter()
            .find(|s| s.left.abs() > crate::MAX_SPEED || s.right.abs() > crate::MAX_SPEED)
        {
            return Err(Error::InvalidRun(format!(
                "motor speeds {}, {} are beyond ±{}",
                s.left,
                s.right,
                crate::MAX_SPEED
            )));
        }
        let result = self.drive(node, segments, cancel, &mut progress);
        match result {
            Ok(report) => {
                node.stop_motors()?;
                Ok(report)
            }
            Err(e) => {
                // Best-effort: tell the program to stop, then zero the motors.
                let _ =
                    node.write_memory(self.layout.at(offset::STATE), &[RobotState::Stopped as i16]);
                let _ = node.stop_motors();
                Err(e)
            }
        }
    }

    fn drive(
        &self,
        node: &mut Node,
        segments: &[Segment],
        cancel: &AtomicBool,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<RunReport> {
        let l = &self.layout;
        let rule = &self.options.rule;
        let n = segments.len() as u16; // checked against max_steps
        // Configuration first, the header (with state = running) last, in one message.
        node.write_memory(l.at(offset::STATE), &[RobotState::Idle as i16])?;
        if !segments.is_empty() {
            node.write_memory(l.at(offset::TABLE), &table_words(segments))?;
        }
        node.write_memory(
            l.at(offset::WHITE),
            &rule_words(rule, self.options.watchdog_ticks > 0),
        )?;
        node.write_memory(l.at(offset::N_EDGES), &[0])?;
        node.write_memory(l.at(offset::DARK), &[0, 0])?;
        if cancel.load(Ordering::SeqCst) {
            // Cancelled before the start (Ctrl-C during the upload): never start the robot.
            let last = self.read_progress(node, n)?;
            return Ok(RunReport {
                outcome: Outcome::Cancelled,
                last,
                energy_used: 0,
                edges: Vec::new(),
                wall: Duration::ZERO,
                wheel_speeds: vec![None; segments.len()],
            });
        }
        let started = Instant::now();
        node.write_memory(
            l.at(offset::STATE),
            &start_header(rule, n, self.options.watchdog_ticks.max(0)),
        )?;
        // A clock that stops while the state says running means the VM itself was stopped
        // (another client sent Stop, as `hpl stop` does).
        let mut clock_seen = (0u16, Instant::now());
        let speeds_at = measured_speeds_address(node);
        let mut speeds = SpeedLog::new(segments.len());
        let outcome = loop {
            if cancel.load(Ordering::SeqCst) {
                node.write_memory(l.at(offset::STATE), &[RobotState::Stopped as i16])?;
                node.stop_motors()?;
                break Outcome::Cancelled;
            }
            if self.options.watchdog_ticks > 0 {
                node.write_memory(l.at(offset::WATCHDOG), &[self.options.watchdog_ticks])?;
            }
            let p = self.read_progress(node, n)?;
            progress(&p);
            if let Some(at) = speeds_at {
                let lr = node.read_memory(at, 2)?;
                speeds.record(&p, segments, lr[0], lr[1]);
            }
            if p.clock != clock_seen.0 {
                clock_seen = (p.clock, Instant::now());
            } else if p.state == RobotState::Running && clock_seen.1.elapsed() > STALLED_AFTER {
                return Err(Error::ProgramLost(format!(
                    "its clock has not moved for {:.1} s: was it stopped by another client \
                     (hpl stop)?",
                    STALLED_AFTER.as_secs_f64()
                )));
            }
            match p.state {
                RobotState::Running => sleep_unless_cancelled(self.options.poll_every, cancel),
                RobotState::Done => break Outcome::Finished,
                RobotState::OutOfEnergy => break Outcome::OutOfEnergy,
                RobotState::HostLost => break Outcome::HostLost,
                RobotState::Stopped if cancel.load(Ordering::SeqCst) => break Outcome::Cancelled,
                RobotState::Stopped => break Outcome::StoppedElsewhere,
                RobotState::Idle => {
                    return Err(Error::ProgramLost(
                        "it went back to idle during the run (was it reset?)".into(),
                    ));
                }
            }
        };
        let last = self.read_progress(node, n)?;
        let log = node.read_memory(l.at(offset::N_EDGES), 1 + 2 * MAX_EDGES)?;
        let count = usize::from((log[0].max(0) as u16).min(MAX_EDGES));
        let edges = (0..count)
            .map(|i| Edge::from_pair(log[1 + 2 * i], log[2 + 2 * i]))
            .collect();
        Ok(RunReport {
            outcome,
            last,
            energy_used: i32::from(rule.capacity) - i32::from(last.energy),
            edges,
            wall: started.elapsed(),
            wheel_speeds: speeds.means(),
        })
    }

    fn read_progress(&self, node: &mut Node, steps: u16) -> Result<Progress> {
        let h = node.read_memory(self.layout.at(offset::STATE), HEADER_WORDS)?;
        let state = RobotState::from_value(h[usize::from(offset::STATE)]).ok_or_else(|| {
            Error::ProgramLost(format!(
                "its state variable reads {}",
                h[usize::from(offset::STATE)]
            ))
        })?;
        Ok(Progress {
            state,
            step: h[usize::from(offset::STEP)].max(0) as u16,
            steps,
            energy: h[usize::from(offset::ENERGY)],
            clock: h[usize::from(offset::CLOCK)] as u16,
            ticks_left: h[usize::from(offset::REMAINING)],
        })
    }
}

/// The address of `motor.left.speed`, when `motor.right.speed` follows it (as on a Thymio),
/// so that one read gives both.
fn measured_speeds_address(node: &Node) -> Option<u16> {
    let (l, _) = node.variable("motor.left.speed").ok()?;
    let (r, _) = node.variable("motor.right.speed").ok()?;
    (u32::from(r) == u32::from(l) + 1).then_some(l)
}

/// How long [`running_program`] waits between its two reads: long enough for several ticks of
/// the robot's 100 Hz clock.
const CLOCK_PROBE: Duration = Duration::from_millis(60);

/// The progress of the step program's run on `node`, if one is under way (from this host or
/// another): its header reads as running, with a consistent table, twice, and its clock moves
/// between the two reads. Only reads.
///
/// # Errors
/// The node's errors; [`Error::StepProgram`] when the node cannot hold the step program (then
/// nothing of it runs there either).
pub fn running_program(node: &mut Node) -> Result<Option<Progress>> {
    let Some(first) = running_header(node)? else {
        return Ok(None);
    };
    std::thread::sleep(CLOCK_PROBE);
    Ok(running_header(node)?
        .filter(|second| second.clock != first.clock && second.steps == first.steps))
}

/// The step program's header on `node`, if it reads as a run under way (state running, a
/// consistent table), from one read.
fn running_header(node: &mut Node) -> Result<Option<Progress>> {
    let layout = Layout::for_node(node.description())?;
    let h = node.read_memory(layout.at(offset::STATE), HEADER_WORDS)?;
    let word = |o: u16| h[usize::from(o)];
    let steps = word(offset::N_STEPS);
    let step = word(offset::STEP);
    let plausible = RobotState::from_value(word(offset::STATE)) == Some(RobotState::Running)
        && (1..=layout.max_steps as i16).contains(&steps)
        && (0..=steps).contains(&step);
    Ok(plausible.then(|| Progress {
        state: RobotState::Running,
        step: step as u16,
        steps: steps as u16,
        energy: word(offset::ENERGY),
        clock: word(offset::CLOCK) as u16,
        ticks_left: word(offset::REMAINING),
    }))
}

/// Takes the robot `node` for `doing` (`"hpl run"`, `"hpl serve"`): its claim among the
/// processes of this computer, then a look at the robot itself, where a run from another
/// computer or program would be under way.
///
/// # Errors
/// [`Error::Busy`] when another process holds the claim or a run is under way on the robot,
/// [`Error::Claim`] when the claims folder cannot be used, and the node's errors while reading
/// its state.
pub fn claim(node: &mut Node, doing: &str) -> Result<Claim> {
    let address = node.address().ok_or_else(|| Error::Busy {
        robot: format!("node {}", node.id()),
        holder: "its address is unknown, so it cannot be claimed".to_owned(),
    })?;
    let key = crate::claim::claim_key(&address.link, node.id());
    let claim = Claim::acquire(&key, doing)?;
    match running_program(node) {
        Ok(Some(p)) => Err(Error::Busy {
            robot: address.to_string(),
            holder: format!(
                "a run is under way on it (step {} of {}), from another computer or program",
                p.step, p.steps
            ),
        }),
        Ok(None) | Err(Error::StepProgram(_)) => Ok(claim),
        Err(e) => Err(e),
    }
}

/// Asks a run of the step program under way on `node` to stop, as its own host does on
/// Ctrl-C (`state = Stopped`: the robot zeroes its motors on its next tick, and the host sees
/// that another client stopped it). Returns whether a run was found. It is meant to come
/// right before stopping the node's program altogether ([`Node::stop`]), so one read of the
/// header decides, without waiting for the clock to move.
///
/// # Errors
/// As [`running_program`].
pub fn request_stop(node: &mut Node) -> Result<bool> {
    if running_header(node)?.is_none() {
        return Ok(false);
    }
    let layout = Layout::for_node(node.description())?;
    node.write_memory(layout.at(offset::STATE), &[RobotState::Stopped as i16])?;
    Ok(true)
}

/// Lights the robot up and plays a sound ([`hpl_step_program::identify`]): uploads the identify
/// program and runs it. Returns how long the lights stay on; closing the node afterwards stops
/// the program. The motors are not touched.
///
/// # Errors
/// [`Error::StepProgram`] when the node lacks the LEDs or the sound, and the node's errors.
pub fn identify(node: &mut Node) -> Result<Duration> {
    let words = hpl_step_program::identify::identify(node.description())?;
    node.upload_bytecode(&words)?;
    node.run()?;
    Ok(Duration::from_secs_f64(
        f64::from(hpl_step_program::identify::IDENTIFY_TICKS) / 100.0,
    ))
}

/// Sleeps for `total`, waking every 5 ms to return early when `cancel` is set.
fn sleep_unless_cancelled(total: Duration, cancel: &AtomicBool) {
    let until = Instant::now() + total;
    while !cancel.load(Ordering::SeqCst) {
        let left = until.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return;
        }
        std::thread::sleep(left.min(Duration::from_millis(5)));
    }
}
