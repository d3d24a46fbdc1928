//! The step program, written once: a step table executed by the robot itself, timed by its
//! 100 Hz `motor` event, with the energy rule, the LEDs and a ground-edge log.
//!
//! Host sleeps drift (the playground runs slower than wall time, a busy laptop or a radio link
//! is worse), so the host never times a motion: the robot does. On every `motor` tick while it
//! runs, the robot
//!
//! 1. counts the current segment down and starts the next one when it is over (both motor
//!    targets in the same tick), stopping when the table ends ([`drive`]);
//! 2. accounts for energy exactly as [`hpl_core::EnergyMeter`] does (the same integer
//!    arithmetic, constants from [`hpl_core::EnergyRule`]) from the motor targets and
//!    `prox.ground.delta`, and stops at zero;
//! 3. logs the tick of every light/dark edge under each ground sensor, with hysteresis, which
//!    `hpl calibrate` turns into speed and turn rate;
//! 4. shows the energy on the circle LEDs (eighths) and the top LED (green, yellow, red)
//!    ([`show_energy`]).
//!
//! Stopping always writes 0 to both motor targets (Aseba's Stop does not).
//!
//! The program comes in two forms, built from the same blocks:
//! - **hosted** (uploaded by `hpl-robot`'s runner, assembled by [`crate::assemble()`]): it idles
//!   after `init` until the host writes a table and sets `state` to running; a host watchdog
//!   ([`watchdog`]) stops the robot when the host stops writing it back, and a host asks for a
//!   stop by writing `state = Stopped`, which the robot carries out on every tick, so that one
//!   message is enough even if the link dies right after it;
//! - **standalone** ([`standalone`], written as Aseba source for the `.aesl` export): the table
//!   and the rule are initialised variables, the program starts at once, the centre button
//!   stops it and the forward button starts it again; there is no host and no watchdog.
//!
//! The two differ only where a host is involved; `eval`'s tests run both on the same steps
//! and compare them word by word, tick by tick.

use hpl_core::{EnergyRule, Segment};

use crate::host::offset::*;
use crate::host::{MAX_EDGES, RobotState, rule_words, table_words};
use crate::tree::{
    Declaration, Expr, Handler, Place, Program, STOP_MOTORS, Stmt, Sub, abs, either, element, set,
    var, when,
};

/// The program's variables in the order of their offsets, with their names in the source. A
/// variable's size is the distance to the next one; the step table (`steps`, last) is as long
/// as the program makes it.
pub const VARIABLES: [(&str, u16); 27] = [
    ("state", STATE),
    ("current_step", STEP),
    ("ticks_left", REMAINING),
    ("energy", ENERGY),
    ("carry", CARRY),
    ("clock", CLOCK),
    ("watchdog", WATCHDOG),
    ("n_steps", N_STEPS),
    ("speed_left", LEFT),
    ("speed_right", RIGHT),
    ("ground_white", WHITE),
    ("ground_range", RANGE),
    ("dark_extra", DARK_EXTRA),
    ("cost_per_energy", COST_PER_ENERGY),
    ("energy_eighth", EIGHTH),
    ("green_above", GREEN_ABOVE),
    ("yellow_above", YELLOW_ABOVE),
    ("dark_below", DARK_BELOW),
    ("light_above", LIGHT_ABOVE),
    ("watchdog_on", WATCHDOG_ON),
    ("scratch", TMP),
    ("top_light", TOP),
    ("ring_lights", CIRCLE),
    ("on_dark", DARK),
    ("n_edges", N_EDGES),
    ("edges", EDGES),
    ("steps", TABLE),
];

/// The name, first offset and size of the variable holding `offset` (`None` as size for the
/// step table, whose size the program decides).
pub fn variable(offset: u16) -> (&'static str, u16, Option<u16>) {
    let i = VARIABLES
        .iter()
        .rposition(|&(_, o)| o <= offset)
        .expect("offsets start at 0");
    let (name, start) = VARIABLES[i];
    let size = VARIABLES.get(i + 1).map(|&(_, next)| next - start);
    (name, start, size)
}

/// The left motor's target.
pub const MOTOR_LEFT: Place = Place::Node("motor.left.target", None);
/// The right motor's target.
pub const MOTOR_RIGHT: Place = Place::Node("motor.right.target", None);
/// The ground sensors' readings, `prox.ground.delta[sensor]`.
fn ground(sensor: u16) -> Expr {
    Expr::Get(Place::Node("prox.ground.delta", Some(sensor)))
}

/// `log_edge`: appends `(clock, kind)` to the edge log while it has room; `kind` is
/// `2 · sensor`, plus 1 for light → dark.
pub const LOG_EDGE: &str = "log_edge";

/// The motor targets take the current speeds.
pub fn apply_speeds() -> Vec<Stmt> {
    vec![set(MOTOR_LEFT, var(LEFT)), set(MOTOR_RIGHT, var(RIGHT))]
}

/// The LED natives, called with the LED variables.
fn show_lights() -> [Stmt; 2] {
    [
        Stmt::Native {
            name: "leds.top",
            args: (0..3).map(|i| Place::Var(TOP + i)).collect(),
        },
        Stmt::Native {
            name: "leds.circle",
            args: (0..8).map(|i| Place::Var(CIRCLE + i)).collect(),
        },
    ]
}

/// The edge log's subroutine ([`LOG_EDGE`]); its argument travels in `scratch[1]`.
pub fn log_edge() -> Sub {
    Sub {
        name: LOG_EDGE,
        about: "Adds (clock, scratch[1]) to the edge log while it has room.",
        arg: Some(Place::Var(TMP + 1)),
        body: vec![when(
            var(N_EDGES).lt(MAX_EDGES as i16),
            vec![
                Stmt::SetElement {
                    array: EDGES,
                    index: var(N_EDGES) * 2,
                    value: var(CLOCK),
                },
                Stmt::SetElement {
                    array: EDGES,
                    index: var(N_EDGES) * 2 + 1,
                    value: Expr::Arg,
                },
                set(N_EDGES, var(N_EDGES) + 1),
            ],
        )],
    }
}

/// One tick of driving, the same in both forms: the step table, the energy, the edge log. A
/// [`Stmt::Halt`] ends it when the table or the energy runs out.
pub fn drive() -> Vec<Stmt> {
    let mut next_step = vec![
        when(
            var(STEP).ge(var(N_STEPS)),
            vec![Stmt::Halt(RobotState::Done)],
        ),
        set(TMP, var(STEP) * 3),
    ];
    for (k, dest) in [LEFT, RIGHT, REMAINING].into_iter().enumerate() {
        next_step.push(set(dest, element(TABLE, var(TMP) + k as i16)));
    }
    next_step.push(set(STEP, var(STEP) + 1));
    next_step.extend(apply_speeds());

    let mut code = vec![
        Stmt::Note("When the current step is over, start the next one, or finish after the last."),
        when(var(REMAINING).le(0), next_step),
        set(REMAINING, var(REMAINING) + -1),
        set(CLOCK, var(CLOCK) + 1),
        Stmt::Note("How dark is the ground under the robot, in sixteenths (0 white ... 16 black)?"),
        set(
            TMP,
            (var(WHITE) - (ground(0) + ground(1)) / 2) * 16 / var(RANGE),
        ),
        when(var(TMP).lt(0), vec![set(TMP, 0)]),
        when(var(TMP).gt(16), vec![set(TMP, 16)]),
        Stmt::Note(
            "The cost of this tick: the wheels' travel times 16 on white, more on dark ground.",
        ),
        Stmt::Note("Every cost_per_energy of cost takes one unit of energy."),
        set(
            CARRY,
            (abs(var(LEFT)) + abs(var(RIGHT))) / 16
                * (Expr::Const(16) + var(DARK_EXTRA) * var(TMP))
                + var(CARRY),
        ),
        set(ENERGY, var(ENERGY) - var(CARRY) / var(COST_PER_ENERGY)),
        set(CARRY, var(CARRY) % var(COST_PER_ENERGY)),
        when(
            var(ENERGY).le(0),
            vec![set(ENERGY, 0), Stmt::Halt(RobotState::OutOfEnergy)],
        ),
        Stmt::Note("Log the light/dark edges under each ground sensor."),
    ];
    // Hysteresis: a sensor becomes dark below `dark_below` and light again above `light_above`.
    for sensor in 0..2u16 {
        let log = |kind: u16| Stmt::Call {
            sub: LOG_EDGE,
            arg: Some(Expr::Const(kind as i16)),
        };
        code.push(either(
            var(DARK + sensor).eq(0),
            vec![when(
                ground(sensor).lt(var(DARK_BELOW)),
                vec![set(DARK + sensor, 1), log(2 * sensor + 1)],
            )],
            vec![when(
                ground(sensor).gt(var(LIGHT_ABOVE)),
                vec![set(DARK + sensor, 0), log(2 * sensor)],
            )],
        ));
    }
    code
}

/// The energy on the LEDs, the same in both forms: the ring in eighths (rounded up), the top
/// light green above [`EnergyRule::green_above`], yellow above
/// [`EnergyRule::yellow_above`], red below.
pub fn show_energy() -> Vec<Stmt> {
    let mut code = vec![set(TMP, (var(ENERGY) + var(EIGHTH) - 1) / var(EIGHTH))];
    for i in 0..8u16 {
        code.push(either(
            var(TMP).gt(i as i16),
            vec![set(CIRCLE + i, 32)],
            vec![set(CIRCLE + i, 0)],
        ));
    }
    let top = |values: [i16; 3]| Stmt::Fill {
        array: TOP,
        values: values.to_vec(),
    };
    code.push(either(
        var(ENERGY).gt(var(GREEN_ABOVE)),
        vec![top([0, 32, 0])],
        vec![either(
            var(ENERGY).gt(var(YELLOW_ABOVE)),
            vec![top([32, 32, 0])],
            vec![top([32, 0, 0])],
        )],
    ));
    code.extend(show_lights());
    code
}

/// The hosted form's watchdog: while `watchdog_on`, the host writes `watchdog` back to its full
/// value at every poll; if it counts down to 0 the host or the link is gone, and the robot
/// stops itself.
pub fn watchdog() -> Vec<Stmt> {
    vec![when(
        var(WATCHDOG_ON).ne(0),
        vec![
            set(WATCHDOG, var(WATCHDOG) + -1),
            when(var(WATCHDOG).le(0), vec![Stmt::Halt(RobotState::HostLost)]),
        ],
    )]
}

/// The hosted form's stop: the speeds to 0, and the motor targets take them.
pub fn hosted_stop() -> Vec<Stmt> {
    let mut code = vec![set(LEFT, 0), set(RIGHT, 0)];
    code.extend(apply_speeds());
    code
}

/// The hosted form's `init`: motors off, idle, everything counted from zero, LEDs off.
pub fn hosted_init() -> Vec<Stmt> {
    let mut code = hosted_stop();
    for o in [
        STATE, STEP, REMAINING, ENERGY, CARRY, CLOCK, WATCHDOG, N_STEPS, N_EDGES, DARK,
    ] {
        code.push(set(o, 0));
    }
    code.push(set(DARK + 1, 0));
    code.push(Stmt::Fill {
        array: TOP,
        values: vec![0; 3],
    });
    code.push(Stmt::Fill {
        array: CIRCLE,
        values: vec![0; 8],
    });
    code.extend(show_lights());
    code
}

/// The standalone form of the program for `segments` and `rule`, as the `.aesl` export writes
/// it: the same variables at the same offsets (so a host reads `state`, `energy`, the LED
/// arguments and the edge log as for the hosted form), the table and the rule's constants as
/// initialised variables, no watchdog (`watchdog_on` is 0), and buttons instead of a host.
/// The table holds `3 · N` words for `N` steps (3 for none).
///
/// The caller checks the table and the rule first ([`crate::aesl::source`] does).
pub fn standalone(segments: &[Segment], rule: &EnergyRule) -> Program {
    let running = RobotState::Running as i16;
    let stop_motors = Sub {
        name: STOP_MOTORS,
        about: "Both wheels stop (the robot keeps its last speeds otherwise).",
        arg: None,
        body: vec![
            set(LEFT, 0),
            set(RIGHT, 0),
            set(MOTOR_LEFT, 0),
            set(MOTOR_RIGHT, 0),
        ],
    };
    let call = |sub: &'static str| Stmt::Call { sub, arg: None };
    let restart = Sub {
        name: "restart",
        about: "Back to the first step with full energy, and go.",
        arg: None,
        body: vec![
            set(STEP, 0),
            set(REMAINING, 0),
            set(ENERGY, rule.capacity),
            set(CARRY, 0),
            set(CLOCK, 0),
            set(N_EDGES, 0),
            Stmt::Fill {
                array: DARK,
                values: vec![0, 0],
            },
            call(STOP_MOTORS),
            set(STATE, running),
        ],
    };
    let button = |name: &'static str| Expr::Get(Place::Node(name, None)).eq(1);
    Program {
        declarations: declarations(segments, rule),
        init_about: "At the start: drive the program at once",
        init: vec![call("restart")],
        subs: vec![
            stop_motors,
            restart,
            log_edge(),
            Sub {
                name: "drive",
                about: "One tick of driving: the step table, the energy, the edge log.",
                arg: None,
                body: drive(),
            },
            Sub {
                name: "show_energy",
                about: "The energy on the lights: the ring in eighths, the top light green, yellow or red.",
                arg: None,
                body: show_energy(),
            },
        ],
        handlers: vec![
            Handler {
                event: "motor",
                about: "100 times a second, while driving.",
                body: vec![when(
                    var(STATE).eq(running),
                    vec![call("drive"), call("show_energy")],
                )],
            },
            Handler {
                event: "button.center",
                about: "The centre button stops the robot and shows the energy left.",
                body: vec![when(
                    button("button.center"),
                    vec![
                        set(STATE, RobotState::Stopped as i16),
                        call(STOP_MOTORS),
                        call("show_energy"),
                    ],
                )],
            },
            Handler {
                event: "button.forward",
                about: "The forward button starts the program again from the beginning.",
                body: vec![when(button("button.forward"), vec![call("restart")])],
            },
        ],
    }
}

/// The standalone form's variables: what each holds, and the starting values of the step
/// table, its length and the rule's constants.
fn declarations(segments: &[Segment], rule: &EnergyRule) -> Vec<Declaration> {
    let words = rule_words(rule, false);
    let state = format!(
        "{} driving, {} finished, {} out of energy, {} stopped by the centre button",
        RobotState::Running as i16,
        RobotState::Done as i16,
        RobotState::OutOfEnergy as i16,
        RobotState::Stopped as i16
    );
    let about = |offset: u16| -> String {
        match offset {
            STATE => &state,
            STEP => "steps started so far (1 = the first is driving)",
            REMAINING => "ticks left in the current step",
            ENERGY => "energy left",
            CARRY => "cost not yet taken from the energy",
            CLOCK => "ticks since the start",
            WATCHDOG => "unused: no computer watches this program",
            N_STEPS => "steps in the table below",
            LEFT => "the current left wheel speed",
            RIGHT => "the current right wheel speed",
            WHITE => "energy rule: ground sensor reading on white",
            RANGE => "energy rule: reading on white minus reading on black",
            DARK_EXTRA => "energy rule: black costs 1 + dark_extra times as much as white",
            COST_PER_ENERGY => "energy rule: cost units per unit of energy",
            EIGHTH => "an eighth of the full energy: one light of the ring",
            GREEN_ABOVE => "the top light is green above this energy",
            YELLOW_ABOVE => "yellow above this one, red at or below it",
            DARK_BELOW => "edge log: a ground sensor is on dark ground below this reading",
            LIGHT_ABOVE => "edge log: and on light ground again above this one",
            WATCHDOG_ON => "0: no watchdog",
            TMP => "working space",
            TOP => "the top light's red, green, blue (0 to 32)",
            CIRCLE => "the eight lights of the ring (0 or 32)",
            DARK => "1 while the left / right ground sensor is on dark ground",
            N_EDGES => "light/dark edges logged so far",
            EDGES => "edge log: (clock, kind) pairs; kind = 2 * sensor, + 1 when it became dark",
            _ => "the steps: left wheel speed, right wheel speed, duration in ticks",
        }
        .to_owned()
    };
    let mut table = table_words(segments);
    if table.is_empty() {
        table = vec![0; 3];
    }
    VARIABLES
        .iter()
        .map(|&(_, offset)| {
            let (_, _, size) = variable(offset);
            let init = match offset {
                WATCHDOG => vec![0],
                N_STEPS => vec![segments.len() as i16],
                WHITE..=WATCHDOG_ON => vec![words[usize::from(offset - WHITE)]],
                TABLE => table.clone(),
                _ => Vec::new(),
            };
            Declaration {
                offset,
                size: size.unwrap_or(table.len() as u16),
                init,
                about: about(offset),
            }
        })
        .collect()
}
