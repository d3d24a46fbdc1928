//! What the host and the on-robot program share: where the program's variables are
//! ([`offset`], [`Layout`]), what its `state` means ([`RobotState`]), the words the host writes
//! to start a run ([`rule_words`], [`start_header`], [`table_words`]) and the format of the
//! ground-edge log ([`Edge`]).
//!
//! The variables live in user memory, at fixed offsets from the node's first user variable, in
//! the order of [`offset`]; the uploaded program and the exported `.aesl` program both keep
//! that order, so a host reads either one the same way.

use hpl_aseba::NodeDescription;
use hpl_core::{EnergyRule, Segment};

use crate::bytecode::AsmError;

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
