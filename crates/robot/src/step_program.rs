//! The on-robot program: a step table executed by the robot itself, timed by its 100 Hz
//! `motor` event, with the energy rule, the LEDs, a host watchdog and a ground-edge log.
//!
//! Host sleeps drift (the playground runs at 0.986 of wall time, a busy laptop or a radio link
//! is worse), so the host never times a motion. It uploads this program once, writes the step
//! table ([`Segment`]s from [`hpl_core::motion`]) and the energy rule's constants into the
//! program's variables, and sets `state` to running. From then on the robot:
//!
//! 1. on every `motor` tick while running, counts the current segment down and starts the next
//!    one when it is over (both motor targets in the same tick), stopping when the table ends;
//! 2. accounts for energy exactly as [`hpl_core::EnergyMeter`] does (same integer arithmetic,
//!    constants from [`EnergyRule`]) from the motor targets and `prox.ground.delta`, and stops at
//!    zero;
//! 3. shows the energy on the circle LEDs (eighths) and the top LED (green, yellow, red);
//! 4. counts a watchdog down: the host writes it back to its full value every 100 ms, and if it
//!    reaches zero (the host or the link is gone) the robot stops by itself;
//! 5. logs the tick of every light/dark edge under each ground sensor (with hysteresis), which
//!    `hpl calibrate` turns into speed and turn rate.
//!
//! Stopping always writes 0 to both motor targets (Aseba's Stop does not). A host asks for a
//! stop by writing `state = Stopped`; the robot then zeroes the motors itself on every tick
//! while in that state, so that one message is enough even if the link dies right after it. Every handler runs
//! well under the playground's 1000-instruction budget (about 200 instructions per tick).
//!
//! The variables live in user memory, at fixed offsets from the first user variable
//! ([`Layout`]); addresses, native ids and the `motor` event id all come from the node's
//! description. The same layout and logic are written as Aseba source by [`crate::aesl`].

use hpl_aseba::NodeDescription;
use hpl_core::{EnergyRule, Segment};

use crate::bytecode::{AsmError, Assembler, BinaryOp, Instruction::*, Label, UnaryOp};

/// What the program is doing, as held in its `state` variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(i16)]
pub enum RobotState {
    /// Loaded, waiting for a step table.
    Idle = 0,
    /// Executing the table.
    Running = 1,
    /// Finished the table.
    Done = 2,
    /// Stopped because the energy ran out.
    OutOfEnergy = 3,
    /// Stopped because the host stopped feeding the watchdog.
    HostLost = 4,
    /// Stopped by the host.
    Stopped = 5,
}

impl RobotState {
    /// The state for a value of the `state` variable.
    pub fn from_value(v: i16) -> Option<RobotState> {
        Some(match v {
            0 => RobotState::Idle,
            1 => RobotState::Running,
            2 => RobotState::Done,
            3 => RobotState::OutOfEnergy,
            4 => RobotState::HostLost,
            5 => RobotState::Stopped,
            _ => return None,
        })
    }
}

/// Offsets of the program's variables from the first user variable.
pub mod offset {
    /// [`RobotState`](super::RobotState) as a number.
    pub const STATE: u16 = 0;
    /// How many segments have been started (1 = the first is running).
    pub const STEP: u16 = 1;
    /// Ticks left in the current segment.
    pub const REMAINING: u16 = 2;
    /// Energy left.
    pub const ENERGY: u16 = 3;
    /// Cost not yet taken from the energy.
    pub const CARRY: u16 = 4;
    /// Ticks since the start.
    pub const CLOCK: u16 = 5;
    /// Ticks until the robot stops unless the host feeds it.
    pub const WATCHDOG: u16 = 6;
    /// Number of segments in the table.
    pub const N_STEPS: u16 = 7;
    /// The current left motor target.
    pub const LEFT: u16 = 8;
    /// The current right motor target.
    pub const RIGHT: u16 = 9;
    /// Energy rule: ground reading on white.
    pub const WHITE: u16 = 10;
    /// Energy rule: white − black.
    pub const RANGE: u16 = 11;
    /// Energy rule: extra cost on black.
    pub const DARK_EXTRA: u16 = 12;
    /// Energy rule: cost per unit of energy.
    pub const COST_PER_ENERGY: u16 = 13;
    /// An eighth of the capacity (circle LEDs).
    pub const EIGHTH: u16 = 14;
    /// Top LED green above this energy.
    pub const GREEN_ABOVE: u16 = 15;
    /// Top LED yellow above this energy.
    pub const YELLOW_ABOVE: u16 = 16;
    /// Edge log: a sensor becomes dark below this reading.
    pub const DARK_BELOW: u16 = 17;
    /// Edge log: a sensor becomes light above this reading.
    pub const LIGHT_ABOVE: u16 = 18;
    /// 1 when the watchdog is on (a host drives the program), 0 when not (an exported program).
    pub const WATCHDOG_ON: u16 = 19;
    /// Scratch words.
    pub const TMP: u16 = 20;
    /// `leds.top` arguments (3 words).
    pub const TOP: u16 = 24;
    /// `leds.circle` arguments (8 words).
    pub const CIRCLE: u16 = 27;
    /// Whether each ground sensor is on dark ground (2 words).
    pub const DARK: u16 = 35;
    /// Number of logged edges.
    pub const N_EDGES: u16 = 37;
    /// The edge log: `(clock, kind)` pairs, [`MAX_EDGES`](super::MAX_EDGES) of them.
    pub const EDGES: u16 = 38;
    /// The step table: `(left, right, ticks)` triples.
    pub const TABLE: u16 = 38 + 2 * super::MAX_EDGES;
}

/// How many edges the log holds.
pub const MAX_EDGES: u16 = 32;

/// The most segments a table holds.
pub const MAX_STEPS: u16 = 128;

/// The number of header words the host writes to start a run (`STATE..=RIGHT`).
pub const HEADER_WORDS: u16 = 10;

/// One light/dark transition under a ground sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    /// The tick (of the program's clock) at which it was seen.
    pub clock: i16,
    /// 0 = left sensor, 1 = right sensor.
    pub sensor: u8,
    /// `true` for light → dark, `false` for dark → light.
    pub to_dark: bool,
}

impl Edge {
    /// Decodes a `(clock, kind)` pair of the log.
    pub fn from_pair(clock: i16, kind: i16) -> Edge {
        Edge {
            clock,
            sensor: ((kind >> 1) & 1) as u8,
            to_dark: kind & 1 == 1,
        }
    }
}

/// Why a step program cannot be built for a node.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum StepProgramError {
    /// The node lacks something the program needs.
    #[error("the node {node:?} has no {what} named {name:?}")]
    Missing {
        /// The node's name.
        node: String,
        /// "variable", "native function" or "local event".
        what: &'static str,
        /// The name looked for.
        name: String,
    },
    /// The node's user memory is too small for the program's variables.
    #[error("the node has {have} words of user memory; the step program needs {need}")]
    MemoryTooSmall {
        /// Words available.
        have: u16,
        /// Words needed.
        need: u16,
    },
    /// The assembler refused the program.
    #[error("cannot assemble the step program: {0}")]
    Assembly(#[from] AsmError),
}

/// The addresses the program uses on one node.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// Address of the first program variable (the node's first user variable).
    pub base: u16,
    /// How many segments fit the table on this node.
    pub max_steps: u16,
    /// `motor.left.target`.
    pub motor_left: u16,
    /// `motor.right.target`.
    pub motor_right: u16,
    /// `prox.ground.delta` (2 words).
    pub ground: u16,
}

impl Layout {
    /// The layout on the node of this description.
    ///
    /// # Errors
    /// [`StepProgramError::Missing`] when a needed variable is absent,
    /// [`StepProgramError::MemoryTooSmall`] when not even a short table fits.
    pub fn for_node(d: &NodeDescription) -> Result<Layout, StepProgramError> {
        let var = |name: &str| {
            d.variable(name).ok_or_else(|| StepProgramError::Missing {
                node: d.name().to_owned(),
                what: "variable",
                name: name.to_owned(),
            })
        };
        let (motor_left, _) = var("motor.left.target")?;
        let (motor_right, _) = var("motor.right.target")?;
        let (ground, size) = var("prox.ground.delta")?;
        if size < 2 {
            return Err(StepProgramError::Missing {
                node: d.name().to_owned(),
                what: "variable",
                name: "prox.ground.delta[2]".into(),
            });
        }
        let base = d.user_variables_start();
        let have = d.variables_size().saturating_sub(base);
        let fits = have.saturating_sub(offset::TABLE) / 3;
        if fits < 16 {
            return Err(StepProgramError::MemoryTooSmall {
                have,
                need: offset::TABLE + 16 * 3,
            });
        }
        Ok(Layout {
            base,
            max_steps: fits.min(MAX_STEPS),
            motor_left,
            motor_right,
            ground,
        })
    }

    /// The absolute address of a program variable.
    pub fn at(&self, offset: u16) -> u16 {
        self.base + offset
    }
}

/// The values the host writes before a run: the rule's constants and the edge thresholds
/// (`WHITE..=WATCHDOG_ON`).
pub fn rule_words(rule: &EnergyRule, watchdog_on: bool) -> Vec<i16> {
    let range = rule.range();
    // Hysteresis for the edge log: dark below 3/8 of the range above black, light above 5/8.
    let dark_below = i32::from(rule.black) + range * 3 / 8;
    let light_above = i32::from(rule.black) + range * 5 / 8;
    [
        i32::from(rule.white),
        range,
        i32::from(rule.dark_extra),
        i32::from(rule.cost_per_energy),
        rule.capacity_eighth(),
        rule.green_above(),
        rule.yellow_above(),
        dark_below,
        light_above,
        i32::from(watchdog_on),
    ]
    .into_iter()
    .map(|v| v as i16) // validated rules keep all of these within i16
    .collect()
}

/// The header that starts a run (`STATE..=RIGHT`).
pub fn start_header(rule: &EnergyRule, n_steps: u16, watchdog_ticks: i16) -> Vec<i16> {
    let mut h = vec![0i16; usize::from(HEADER_WORDS)];
    h[usize::from(offset::STATE)] = RobotState::Running as i16;
    h[usize::from(offset::ENERGY)] = rule.capacity;
    h[usize::from(offset::WATCHDOG)] = watchdog_ticks;
    h[usize::from(offset::N_STEPS)] = n_steps as i16;
    h
}

/// The table as words: `(left, right, ticks)` per segment.
pub fn table_words(segments: &[Segment]) -> Vec<i16> {
    segments
        .iter()
        .flat_map(|s| [s.left, s.right, s.ticks.min(i16::MAX as u16) as i16])
        .collect()
}

/// A little structured-assembly helper: the step program is written with `if`s on variables.
struct Writer<'a> {
    asm: Assembler,
    l: &'a Layout,
}

impl Writer<'_> {
    fn var(&self, offset: u16) -> u16 {
        self.l.at(offset)
    }
    fn load(&mut self, offset: u16) {
        let a = self.var(offset);
        self.asm.push(Load(a));
    }
    fn store(&mut self, offset: u16) {
        let a = self.var(offset);
        self.asm.push(Store(a));
    }
    fn set(&mut self, offset: u16, v: i16) {
        let a = self.var(offset);
        self.asm.set(a, v);
    }
    /// `var[offset] = var[offset] + delta`.
    fn add(&mut self, offset: u16, delta: i16) {
        self.load(offset);
        self.asm.constant(delta).push(Binary(BinaryOp::Add));
        self.store(offset);
    }
    /// Branches to `target` unless the two values on the stack satisfy `op`.
    fn unless(&mut self, op: BinaryOp, target: Label) {
        self.asm.push(Branch {
            op,
            when: false,
            target,
        });
    }
    fn bind(&mut self, label: Label) -> Result<(), AsmError> {
        self.asm.bind(label)?;
        Ok(())
    }
    fn motors_from_current(&mut self) {
        self.load(offset::LEFT);
        self.asm.push(Store(self.l.motor_left));
        self.load(offset::RIGHT);
        self.asm.push(Store(self.l.motor_right));
    }
    fn zero_motors(&mut self) {
        self.set(offset::LEFT, 0);
        self.set(offset::RIGHT, 0);
        self.motors_from_current();
    }
}

/// Assembles the step program for a node.
///
/// # Errors
/// [`StepProgramError`] when the node lacks a variable, the `motor` event or the LED natives,
/// or when the program does not fit.
pub fn assemble(d: &NodeDescription) -> Result<(Vec<u16>, Layout), StepProgramError> {
    let layout = Layout::for_node(d)?;
    let missing = |what: &'static str, name: &str| StepProgramError::Missing {
        node: d.name().to_owned(),
        what,
        name: name.to_owned(),
    };
    let motor = d
        .local_event("motor")
        .ok_or_else(|| missing("local event", "motor"))?;
    let leds_top = d
        .native("leds.top")
        .ok_or_else(|| missing("native function", "leds.top"))?;
    let leds_circle = d
        .native("leds.circle")
        .ok_or_else(|| missing("native function", "leds.circle"))?;

    let mut w = Writer {
        asm: Assembler::new(),
        l: &layout,
    };
    let show_leds = w.asm.label();

    // init: motors off, idle, LEDs off.
    w.asm.event(crate::bytecode::INIT_EVENT)?;
    w.zero_motors();
    for o in [
        offset::STATE,
        offset::STEP,
        offset::REMAINING,
        offset::ENERGY,
        offset::CARRY,
        offset::CLOCK,
        offset::WATCHDOG,
        offset::N_STEPS,
        offset::N_EDGES,
        offset::DARK,
        offset::DARK + 1,
    ] {
        w.set(o, 0);
    }
    for i in 0..3 {
        w.set(offset::TOP + i, 0);
    }
    for i in 0..8 {
        w.set(offset::CIRCLE + i, 0);
    }
    w.asm.call_native(
        leds_top,
        &[],
        &[
            layout.at(offset::TOP),
            layout.at(offset::TOP + 1),
            layout.at(offset::TOP + 2),
        ],
    );
    let circle: Vec<u16> = (0..8).map(|i| layout.at(offset::CIRCLE + i)).collect();
    w.asm.call_native(leds_circle, &[], &circle);
    w.asm.push(Stop);

    // onevent motor
    w.asm.event(motor)?;
    let halt = w.asm.label();
    let end = w.asm.label();
    // if state == STOPPED: halt (the host's stop request is carried out by the robot itself,
    // on every tick, so that it holds even if the host's next message is lost);
    // else if state != RUNNING: return
    let not_stopped = w.asm.label();
    w.load(offset::STATE);
    w.asm.constant(RobotState::Stopped as i16);
    w.unless(BinaryOp::Eq, not_stopped);
    w.asm.push(Jump(halt));
    w.bind(not_stopped)?;
    w.load(offset::STATE);
    w.asm.constant(RobotState::Running as i16);
    w.unless(BinaryOp::Eq, end);

    // Watchdog.
    let fed = w.asm.label();
    w.load(offset::WATCHDOG_ON);
    w.asm.constant(0);
    w.unless(BinaryOp::Ne, fed);
    w.add(offset::WATCHDOG, -1);
    w.load(offset::WATCHDOG);
    w.asm.constant(0);
    w.unless(BinaryOp::Le, fed);
    w.set(offset::STATE, RobotState::HostLost as i16);
    w.asm.push(Jump(halt));
    w.bind(fed)?;

    // Next segment when the current one is over.
    let in_segment = w.asm.label();
    w.load(offset::REMAINING);
    w.asm.constant(0);
    w.unless(BinaryOp::Le, in_segment);
    {
        let more = w.asm.label();
        w.load(offset::STEP);
        w.load(offset::N_STEPS);
        w.unless(BinaryOp::Ge, more);
        w.set(offset::STATE, RobotState::Done as i16);
        w.asm.push(Jump(halt));
        w.bind(more)?;
        // tmp = step * 3
        w.load(offset::STEP);
        w.asm.constant(3).push(Binary(BinaryOp::Mul));
        w.store(offset::TMP);
        let table = layout.at(offset::TABLE);
        let size = layout.max_steps * 3;
        for (k, dest) in [offset::LEFT, offset::RIGHT, offset::REMAINING]
            .into_iter()
            .enumerate()
        {
            w.load(offset::TMP);
            w.asm
                .constant(k as i16)
                .push(Binary(BinaryOp::Add))
                .push(LoadIndirect { base: table, size });
            w.store(dest);
        }
        w.add(offset::STEP, 1);
        w.motors_from_current();
    }
    w.bind(in_segment)?;
    w.add(offset::REMAINING, -1);
    w.add(offset::CLOCK, 1);

    // Energy: d = clamp((white - (g0 + g1) / 2) * 16 / range, 0, 16)
    w.load(offset::WHITE);
    w.asm.push(Load(layout.ground));
    w.asm.push(Load(layout.ground + 1));
    w.asm.push(Binary(BinaryOp::Add));
    w.asm.constant(2).push(Binary(BinaryOp::Div));
    w.asm.push(Binary(BinaryOp::Sub));
    w.asm.constant(16).push(Binary(BinaryOp::Mul));
    w.load(offset::RANGE);
    w.asm.push(Binary(BinaryOp::Div));
    w.store(offset::TMP);
    clamp(&mut w, offset::TMP, 0, 16)?;
    // tmp+1 = (abs(left) + abs(right)) / 16
    w.load(offset::LEFT);
    w.asm.push(Unary(UnaryOp::Abs));
    w.load(offset::RIGHT);
    w.asm.push(Unary(UnaryOp::Abs));
    w.asm.push(Binary(BinaryOp::Add));
    w.asm.constant(16).push(Binary(BinaryOp::Div));
    // carry = carry + travel * (16 + extra * d)
    w.asm.constant(16);
    w.load(offset::DARK_EXTRA);
    w.load(offset::TMP);
    w.asm.push(Binary(BinaryOp::Mul));
    w.asm.push(Binary(BinaryOp::Add));
    w.asm.push(Binary(BinaryOp::Mul));
    w.load(offset::CARRY);
    w.asm.push(Binary(BinaryOp::Add));
    w.store(offset::CARRY);
    // energy = energy - carry / cpe; carry = carry % cpe
    w.load(offset::ENERGY);
    w.load(offset::CARRY);
    w.load(offset::COST_PER_ENERGY);
    w.asm.push(Binary(BinaryOp::Div));
    w.asm.push(Binary(BinaryOp::Sub));
    w.store(offset::ENERGY);
    w.load(offset::CARRY);
    w.load(offset::COST_PER_ENERGY);
    w.asm.push(Binary(BinaryOp::Mod));
    w.store(offset::CARRY);
    let has_energy = w.asm.label();
    w.load(offset::ENERGY);
    w.asm.constant(0);
    w.unless(BinaryOp::Le, has_energy);
    w.set(offset::ENERGY, 0);
    w.set(offset::STATE, RobotState::OutOfEnergy as i16);
    w.asm.push(Jump(halt));
    w.bind(has_energy)?;

    // Edge log, one sensor at a time.
    for sensor in 0..2u16 {
        let dark = offset::DARK + sensor;
        let reading = layout.ground + sensor;
        let check_light = w.asm.label();
        let next = w.asm.label();
        // if dark == 0 and g < dark_below: dark = 1, log(2s + 1)
        w.load(dark);
        w.asm.constant(0);
        w.unless(BinaryOp::Eq, check_light);
        w.asm.push(Load(reading));
        w.load(offset::DARK_BELOW);
        w.unless(BinaryOp::Lt, next);
        w.set(dark, 1);
        log_edge(&mut w, (2 * sensor + 1) as i16)?;
        w.asm.push(Jump(next));
        // else if dark == 1 and g > light_above: dark = 0, log(2s)
        w.bind(check_light)?;
        w.asm.push(Load(reading));
        w.load(offset::LIGHT_ABOVE);
        w.unless(BinaryOp::Gt, next);
        w.set(dark, 0);
        log_edge(&mut w, (2 * sensor) as i16)?;
        w.bind(next)?;
    }
    w.asm.push(Jump(show_leds));

    // halt: motors off, then show the LEDs.
    w.bind(halt)?;
    w.zero_motors();

    // show_leds: circle = energy in eighths, top = green / yellow / red.
    w.bind(show_leds)?;
    // tmp = (energy + eighth - 1) / eighth
    w.load(offset::ENERGY);
    w.load(offset::EIGHTH);
    w.asm.push(Binary(BinaryOp::Add));
    w.asm.constant(1).push(Binary(BinaryOp::Sub));
    w.load(offset::EIGHTH);
    w.asm.push(Binary(BinaryOp::Div));
    w.store(offset::TMP);
    for i in 0..8u16 {
        let off = w.asm.label();
        let done = w.asm.label();
        w.load(offset::TMP);
        w.asm.constant(i as i16);
        w.unless(BinaryOp::Gt, off);
        w.set(offset::CIRCLE + i, 32);
        w.asm.push(Jump(done));
        w.bind(off)?;
        w.set(offset::CIRCLE + i, 0);
        w.bind(done)?;
    }
    let not_green = w.asm.label();
    let not_yellow = w.asm.label();
    let colour_set = w.asm.label();
    w.load(offset::ENERGY);
    w.load(offset::GREEN_ABOVE);
    w.unless(BinaryOp::Gt, not_green);
    set_top(&mut w, [0, 32, 0]);
    w.asm.push(Jump(colour_set));
    w.bind(not_green)?;
    w.load(offset::ENERGY);
    w.load(offset::YELLOW_ABOVE);
    w.unless(BinaryOp::Gt, not_yellow);
    set_top(&mut w, [32, 32, 0]);
    w.asm.push(Jump(colour_set));
    w.bind(not_yellow)?;
    set_top(&mut w, [32, 0, 0]);
    w.bind(colour_set)?;
    w.asm.call_native(
        leds_top,
        &[],
        &[
            layout.at(offset::TOP),
            layout.at(offset::TOP + 1),
            layout.at(offset::TOP + 2),
        ],
    );
    w.asm.call_native(leds_circle, &[], &circle);
    w.bind(end)?;
    w.asm.push(Stop);

    let program = w.asm.assemble_for(d)?;
    Ok((program.into_words(), layout))
}

fn set_top(w: &mut Writer<'_>, rgb: [i16; 3]) {
    for (i, v) in rgb.into_iter().enumerate() {
        w.set(offset::TOP + i as u16, v);
    }
}

/// `var = clamp(var, lo, hi)`.
fn clamp(w: &mut Writer<'_>, var: u16, lo: i16, hi: i16) -> Result<(), AsmError> {
    let not_low = w.asm.label();
    let not_high = w.asm.label();
    w.load(var);
    w.asm.constant(lo);
    w.unless(BinaryOp::Lt, not_low);
    w.set(var, lo);
    w.bind(not_low)?;
    w.load(var);
    w.asm.constant(hi);
    w.unless(BinaryOp::Gt, not_high);
    w.set(var, hi);
    w.bind(not_high)?;
    Ok(())
}

/// Appends `(clock, kind)` to the edge log if it has room.
fn log_edge(w: &mut Writer<'_>, kind: i16) -> Result<(), AsmError> {
    let full = w.asm.label();
    let edges = w.l.at(offset::EDGES);
    let size = MAX_EDGES * 2;
    w.load(offset::N_EDGES);
    w.asm.constant(MAX_EDGES as i16);
    w.unless(BinaryOp::Lt, full);
    // edges[2n] = clock (value first, then the index: BYTECODE.md gotcha 4)
    w.load(offset::CLOCK);
    w.load(offset::N_EDGES);
    w.asm.constant(2).push(Binary(BinaryOp::Mul));
    w.asm.push(StoreIndirect { base: edges, size });
    // edges[2n + 1] = kind
    w.asm.constant(kind);
    w.load(offset::N_EDGES);
    w.asm.constant(2).push(Binary(BinaryOp::Mul));
    w.asm.constant(1).push(Binary(BinaryOp::Add));
    w.asm.push(StoreIndirect { base: edges, size });
    w.add(offset::N_EDGES, 1);
    w.bind(full)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use hpl_core::{EnergyMeter, RobotProfile, Symbol, motion};

    fn playground() -> NodeDescription {
        crate::test_support::playground_description()
    }

    /// The step program's bytecode on the playground Thymio, with the words the host writes
    /// for a fixed program (rule, header, table), against `tests/golden/step-program.txt` at
    /// the top of the workspace (`BLESS=1` writes it anew).
    #[test]
    fn golden_step_program() {
        let d = playground();
        let (words, layout) = assemble(&d).unwrap();
        let profile = RobotProfile::default();
        let program = hpl_core::Program::parse(
            "up forward_right rotate_left down forward_left rotate_right up up",
        )
        .unwrap();
        let segments = motion::segments(&program.symbols, &profile);
        let rule = EnergyRule::default();
        let hex = |ws: &mut dyn Iterator<Item = u16>| {
            let ws: Vec<String> = ws.map(|w| format!("{w:04x}")).collect();
            ws.chunks(16)
                .map(|c| c.join(" "))
                .collect::<Vec<_>>()
                .join("\n")
        };
        let text = format!(
            "layout {layout:?}\nbytecode {} words\n{}\nrule words\n{}\nstart header\n{}\ntable\n{}\n",
            words.len(),
            hex(&mut words.iter().copied()),
            hex(&mut rule_words(&rule, true).into_iter().map(|w| w as u16)),
            hex(&mut start_header(&rule, segments.len() as u16, 60)
                .into_iter()
                .map(|w| w as u16)),
            hex(&mut table_words(&segments).into_iter().map(|w| w as u16)),
        );
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/golden/step-program.txt");
        if std::env::var_os("BLESS").is_some_and(|v| v == "1") {
            std::fs::write(&path, &text).unwrap();
        } else {
            let golden = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e} (BLESS=1 makes it)", path.display()));
            assert_eq!(
                text, golden,
                "the step program differs from its golden file"
            );
        }
    }

    #[test]
    fn the_program_fits_the_playground_thymio() {
        let d = playground();
        let (words, layout) = assemble(&d).unwrap();
        assert_eq!(layout.base, 74);
        assert_eq!(layout.max_steps, MAX_STEPS);
        assert!(
            words.len() < usize::from(d.bytecode_size()),
            "{}",
            words.len()
        );
        assert!(
            layout.at(offset::TABLE) + layout.max_steps * 3 <= d.variables_size(),
            "table overruns memory"
        );
    }

    #[test]
    fn rule_words_match_the_layout() {
        let rule = EnergyRule::default();
        let w = rule_words(&rule, true);
        assert_eq!(
            w.len(),
            usize::from(offset::WATCHDOG_ON - offset::WHITE + 1)
        );
        assert_eq!(w[0], 938);
        assert_eq!(w[1], 861);
        assert_eq!(w[usize::from(offset::WATCHDOG_ON - offset::WHITE)], 1);
        let h = start_header(&rule, 7, 80);
        assert_eq!(h.len(), usize::from(HEADER_WORDS));
        assert_eq!(h[0], RobotState::Running as i16);
        assert_eq!(h[usize::from(offset::ENERGY)], 16_000);
        assert_eq!(h[usize::from(offset::N_STEPS)], 7);
    }

    /// Runs the assembled motor handler in the reference VM interpreter of the test support,
    /// tick by tick, against the Rust energy meter: both must agree exactly.
    #[test]
    fn the_bytecode_agrees_with_the_energy_meter_and_the_table() {
        let d = playground();
        let (words, layout) = assemble(&d).unwrap();
        let profile = RobotProfile::default();
        let program = [Symbol::Up, Symbol::RotateLeft, Symbol::ForwardRight];
        let segments = motion::segments(&program, &profile);
        let rule = EnergyRule::default();
        let mut vm = crate::test_support::Vm::new(&d, &words);
        vm.run_event(crate::bytecode::INIT_EVENT);
        vm.write(layout.at(offset::TABLE), &table_words(&segments));
        vm.write(layout.at(offset::WHITE), &rule_words(&rule, true));
        vm.write(
            layout.at(offset::STATE),
            &start_header(&rule, segments.len() as u16, 80),
        );
        let mut meter = EnergyMeter::new(rule.clone());
        let motor = d.local_event("motor").unwrap();
        let total: u32 = segments.iter().map(|s| u32::from(s.ticks)).sum();
        let mut ground = [938i16, 938];
        for tick in 0..total {
            // Cross a black band in the middle of the run (ticks 100..160, logged at clocks 101 and
            // 161 because the clock counts from 1).
            ground = if (100..160).contains(&tick) {
                [80, 600]
            } else {
                [930, 940]
            };
            vm.write(layout.ground, &ground);
            vm.write(layout.at(offset::WATCHDOG), &[80]);
            vm.run_event(motor);
            let seg = segments[usize::from(vm.read(layout.at(offset::STEP))[0] as u16) - 1];
            assert_eq!(
                (
                    vm.read(layout.motor_left)[0],
                    vm.read(layout.motor_right)[0]
                ),
                (seg.left, seg.right),
                "tick {tick}"
            );
            meter.tick(seg.left, seg.right, ground);
            assert_eq!(
                i32::from(vm.read(layout.at(offset::ENERGY))[0]),
                meter.energy(),
                "tick {tick}"
            );
        }
        // One more tick ends the table: done, motors off.
        vm.write(layout.ground, &ground);
        vm.run_event(motor);
        assert_eq!(
            vm.read(layout.at(offset::STATE))[0],
            RobotState::Done as i16
        );
        assert_eq!(vm.read(layout.motor_left)[0], 0);
        assert_eq!(vm.read(layout.motor_right)[0], 0);
        assert_eq!(vm.read(layout.at(offset::CLOCK))[0] as u32, total);
        // The black band was logged: left sensor dark at 100, light at 160; right never.
        let n = vm.read(layout.at(offset::N_EDGES))[0];
        let log = vm.read(layout.at(offset::EDGES));
        let edges: Vec<Edge> = (0..n as usize)
            .map(|i| Edge::from_pair(log[2 * i], log[2 * i + 1]))
            .collect();
        assert_eq!(
            edges,
            [
                Edge {
                    clock: 101,
                    sensor: 0,
                    to_dark: true
                },
                Edge {
                    clock: 161,
                    sensor: 0,
                    to_dark: false
                }
            ]
        );
        // The LEDs were shown with the energy left.
        let energy = meter.energy();
        assert_eq!(
            vm.read(layout.at(offset::CIRCLE))[..8],
            rule.circle_leds(energy)
        );
        assert_eq!(
            vm.read(layout.at(offset::TOP))[..3],
            rule.top_colour(energy).rgb()
        );
    }

    /// A reference VM running the step program on the playground Thymio, started on `segments`
    /// with `rule` and a watchdog of `watchdog` ticks (0: off), on white ground.
    struct Started {
        vm: crate::test_support::Vm,
        layout: Layout,
        motor: u16,
    }

    fn started(segments: &[Segment], rule: &EnergyRule, watchdog: i16) -> Started {
        let d = playground();
        let (words, layout) = assemble(&d).unwrap();
        let mut vm = crate::test_support::Vm::new(&d, &words);
        vm.run_event(crate::bytecode::INIT_EVENT);
        vm.write(layout.at(offset::TABLE), &table_words(segments));
        vm.write(layout.at(offset::WHITE), &rule_words(rule, watchdog > 0));
        vm.write(
            layout.at(offset::STATE),
            &start_header(rule, segments.len() as u16, watchdog),
        );
        vm.write(layout.ground, &[938, 938]);
        let motor = d.local_event("motor").unwrap();
        Started { vm, layout, motor }
    }

    #[test]
    fn the_watchdog_stops_the_motors_when_not_fed() {
        let segments = motion::segments(&[Symbol::Up; 3], &RobotProfile::default());
        let Started {
            mut vm,
            layout,
            motor,
        } = started(&segments, &EnergyRule::default(), 50);
        for _ in 0..49 {
            vm.run_event(motor);
        }
        assert_eq!(vm.read(layout.motor_left)[0], segments[0].left);
        vm.run_event(motor);
        assert_eq!(
            vm.read(layout.at(offset::STATE))[0],
            RobotState::HostLost as i16
        );
        assert_eq!(vm.read(layout.motor_left)[0], 0);
        assert_eq!(vm.read(layout.motor_right)[0], 0);
    }

    #[test]
    fn a_stop_request_zeroes_the_motors_on_every_tick() {
        let segments = motion::segments(&[Symbol::Up; 3], &RobotProfile::default());
        let Started {
            mut vm,
            layout,
            motor,
        } = started(&segments, &EnergyRule::default(), 60);
        for _ in 0..10 {
            vm.run_event(motor);
        }
        assert_eq!(vm.read(layout.motor_left)[0], segments[0].left);
        // The host's one message: state = stopped. Even if something sets the motors again
        // (or the host's own zeroing never arrives), the next tick zeroes them.
        vm.write(layout.at(offset::STATE), &[RobotState::Stopped as i16]);
        for _ in 0..3 {
            vm.write(layout.motor_left, &[150, 150]);
            vm.run_event(motor);
            assert_eq!(vm.read(layout.motor_left)[..2], [0, 0]);
        }
        assert_eq!(
            vm.read(layout.at(offset::STATE))[0],
            RobotState::Stopped as i16
        );
    }

    #[test]
    fn running_out_of_energy_stops_the_robot() {
        let segments = motion::segments(&[Symbol::Up; 20], &RobotProfile::default());
        let rule = EnergyRule {
            capacity: 2000,
            ..EnergyRule::default()
        };
        let Started {
            mut vm,
            layout,
            motor,
        } = started(&segments, &rule, 0);
        vm.write(layout.ground, &[77, 77]);
        let mut ticks = 0;
        while vm.read(layout.at(offset::STATE))[0] == RobotState::Running as i16 {
            vm.run_event(motor);
            ticks += 1;
            assert!(ticks < 10_000);
        }
        assert_eq!(
            vm.read(layout.at(offset::STATE))[0],
            RobotState::OutOfEnergy as i16
        );
        assert_eq!(vm.read(layout.at(offset::ENERGY))[0], 0);
        assert_eq!(vm.read(layout.motor_left)[0], 0);
        // 2000 energy at 1600 cost (25 travel × 64) per tick and 64 per unit: 25 per tick.
        assert_eq!(ticks, 80);
        assert_eq!(vm.read(layout.at(offset::CIRCLE))[..8], [0; 8]);
        assert_eq!(vm.read(layout.at(offset::TOP))[..3], [32, 0, 0]);
    }
}
