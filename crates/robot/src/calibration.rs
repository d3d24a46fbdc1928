//! `hpl calibrate`: measuring one robot's speed and turn rate on a printed strip.
//!
//! Thymios differ from robot to robot (wheel wear, tyres, motor constants, the floor), and the
//! playground's Thymio differs from all of them. [`calibrate`] measures the two numbers of a
//! [`RobotProfile`] that carry those differences, `mm_per_s_per_unit` and the effective
//! `wheel_base_cm`, with nothing but the robot's own ground sensors and a sheet of paper.
//!
//! ```no_run
//! use std::sync::atomic::AtomicBool;
//! use std::time::Duration;
//! use hpl_robot::calibration::{calibrate, CalibrationOptions, Strip};
//! use hpl_robot::{Node, RobotAddress};
//!
//! let strip = Strip::default();
//! std::fs::write("strip.png", strip.render_png(300.0)?)?; // print at 100 %, A3 landscape
//! let address: RobotAddress = "tcp:127.0.0.1:33334".parse()?;
//! let mut node = Node::connect(&address, Duration::from_secs(5))?;
//! let options = CalibrationOptions::default(); // prior: the default profile
//! let cancel = AtomicBool::new(false);
//! let calibration = calibrate(&mut node, &strip, &options, &cancel, |m| eprintln!("{m}"))?;
//! println!("{calibration}");
//! let profile = calibration.apply(&options.prior);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The strip
//!
//! [`Strip`] is the one definition of the paper: [`Strip::render_png`] prints it,
//! [`Strip::ground_png`] makes the simulator's ground texture from the same drawing, and the
//! fits read the bar positions from the same fields. The default strip is 40 × 18 cm and fits an
//! A3 landscape page at 100 % (printers keep about 5 mm of margin, so a full 42 cm would not
//! print). In strip coordinates `x` runs along the robot's path from the start line and `y` to
//! the robot's left:
//!
//! ```text
//!  y  -9       0 start line      10                              28.1    31  x
//!   9 +--------|-----------------------------------------------------------+
//!     |       ###  turn mark      HPL CALIBRATION STRIP, PRINT AT 100 % ... |
//!   5 |       ###                 #  #   ##   ##   #   #   #               |
//!   0 | - - ---->- - - - - - - - -#- #- -##- -##- -#- -#- -#- - - - - - - |
//!  -5 |                           #  #   ##   ##   #   #   #               |
//!     |                          [10 cm scale bar]  PUT THE WHEEL AXLE ...  |
//!  -9 +--------|-----------------------------------------------------------+
//! ```
//!
//! - **Speed bars**: 7 black bars, 10 cm tall, between x = 10 and 28.1 cm. The ground sensors
//!   are 7.2 cm ahead of the wheel axle ([`GROUND_SENSOR_AHEAD_CM`]), so they start 2.8 cm before
//!   the first bar: a run-up in which a real robot reaches its speed. The bars are 1.0 to 1.6 cm
//!   wide with 1.4 to 1.6 cm gaps, **irregular on purpose**: the robot sees an edge only at the
//!   end of a time step (the playground moves it in 30 ms physics steps, 2 mm at speed 200; a
//!   real Thymio reads its ground sensors at 10 Hz, 6.6 mm), and with regular bars every edge
//!   falls at the same phase of that step, so the quantisation errors do not average out but
//!   add up to a bias (0.4 % on the playground at 200 with 1.4 cm bars every 2.8 cm, up to 2 % at
//!   other speeds). Irregular edges spread the phases, which halves the worst case.
//! - **Turn mark**: a 1.5 × 2.9 cm black mark to the robot's left of the start point, centred on
//!   the circle that the ground sensors describe when the robot spins on the spot (radius
//!   7.29 cm, [`sensor_circle_radius_cm`]). Everything else on and near that circle is white, and
//!   the first bar lies 2.7 cm beyond it, so a spinning robot sees the mark once per turn and
//!   nothing else.
//! - **Guides and labels**: a thin grey start line (with black ticks at its ends), a dashed grey
//!   centre line, a black arrow inside the disc that the sensors never visit, the label ("PRINT
//!   AT 100 %", the strip's size) and a 10 cm scale bar so that a teacher can check that the
//!   printer did not scale the page (a uniformly scaled strip would bias the speed by the same
//!   factor, which no measurement on the robot can detect). Black ink only appears where no
//!   sensor passes; the grey lines are 0.5 mm thin, far below what a ground sensor's footprint
//!   (about 1 cm) sees as dark. Both are tested on the rendered image.
//!
//! # The measurement: six step-table runs
//!
//! The robot starts with its wheel axle on the start line, facing along the strip, and executes
//! six tables (by default) with [`StepRunner`], each timed by the robot's own 100 Hz clock and each returning
//! the log of ground-sensor edges (light → dark and dark → light, per sensor, with the tick): the
//! host never times anything.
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
//!    the error. On the playground at 200 the four passes measured 0.3343, 0.3315, 0.3315 and
//!    0.3343 mm/s per unit: single passes 0.7 % off, their mean 0.27 % (`tests/sim_calibrate.rs`;
//!    in the unit tests' model of the playground the mean of four is within 0.1 %). A real robot
//!    samples its sensors at a random phase anyway, and the short slow step is harmless there.
//! 4. **Spin left** (counter-clockwise) at `∓S` for [`CalibrationOptions::spin_turns`] turns
//!    (planned from the measured speed and the prior wheel base), then
//! 5. **spin right** as long: the robot ends about where and how it started. Measuring both
//!    directions averages out a robot that turns one way faster than the other, and separate
//!    runs give each direction the whole 32-entry edge log.
//!
//! # The fits
//!
//! **Speed.** Each pass is a least-squares line `t = a[sensor][kind] + m · x` through the edges,
//! `x` being the bar edge (leading edge for light → dark when driving forward, and so on) and `t`
//! the tick: one slope, and one intercept per sensor and edge kind, so that neither the sensors'
//! exact position, nor the thresholds' hysteresis (which moves light → dark and dark → light
//! edges apart), nor the start-up delay bias the slope. The difference between the two sensors'
//! intercepts gives the robot's heading on the strip (the sensors are 2.3 cm apart), so a robot
//! placed a few degrees off is corrected by `1 / cos(heading)`; more than [`MAX_HEADING_DEG`] off
//! is an error. The first forward pass's intercepts also tell where the axle started: more
//! than [`MAX_START_OFFSET_CM`] off the line is an error, because the spin needs it there.
//! Forward edges are matched to bars by order (the sensors start on white before the first bar);
//! backward edges by position, predicted from the forward fit, because the backward pass may
//! start anywhere, even on a bar. A worst residual of more than about a centimetre means that
//! the edges do not match the strip (a dark spot, a missed bar) and is an error, not a silently
//! bad number. `mm_per_s_per_unit` is the mean of all passes, forward and backward, which is also
//! the wheel speed during a spin (one wheel forward, one backward).
//!
//! **Turn rate.** While the robot spins, each sensor crosses the mark once per turn, so the
//! interval between two consecutive edges of the same kind on the same sensor is one turn,
//! whatever the mark's and the sensors' exact geometry and thresholds. Intervals more than 10 %
//! off their median (a missed edge) are dropped, edges in the first [`SETTLE_TICKS`] of a spin
//! (while the wheels reverse) are ignored, and each direction's turn time is the mean of its
//! intervals: with four series (two sensors, two edge kinds) at different phases, good to about
//! 0.1 % (0.4047 °/s per unit measured on the playground, which is its reference value).
//! The effective wheel base follows from the turn rate and the measured wheel speed:
//! `wheel_base = 2 · v / ω`, which is exactly what [`hpl_core::motion`] needs to turn 45°.
//!
//! **Safety.** The runs go through [`StepRunner::run`], which leaves the motors at 0 on every
//! path (success, error, cancel). During calibration the energy rule keeps only its white and
//! black readings (the edge thresholds): black costs no extra and energy drains slowly, so that
//! a long spin never runs out.

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};

use hpl_core::{EnergyRule, RobotProfile, Segment};

use crate::node::Node;
use crate::runner::{Outcome, RunOptions, StepRunner};
use crate::step_program::Edge;

/// How far ahead of the wheel axle the Thymio's ground sensors are, in cm (Enki's model,
/// `Thymio2.cpp`).
pub const GROUND_SENSOR_AHEAD_CM: f64 = 7.2;

/// How far to each side of the centre line the ground sensors are, in cm (sensor 0 is the left
/// one).
pub const GROUND_SENSOR_SIDE_CM: f64 = 1.15;

/// The radius of the circle the ground sensors describe when the robot spins on the spot, in cm.
pub fn sensor_circle_radius_cm() -> f64 {
    GROUND_SENSOR_AHEAD_CM.hypot(GROUND_SENSOR_SIDE_CM)
}

/// The forward run is planned so that a robot this many times faster than the prior profile
/// still stops with its sensors on the paper.
pub const FASTEST_VS_PRIOR: f64 = 1.25;

/// A pass must see at least this many bars.
pub const MIN_BARS: usize = 3;

/// The largest heading on the strip that is accepted, in degrees.
pub const MAX_HEADING_DEG: f64 = 12.0;

/// How far the wheel axle may start from the start line, in cm.
pub const MAX_START_OFFSET_CM: f64 = 1.2;

/// Edges in the first ticks of a spin are ignored while the wheels reverse.
pub const SETTLE_TICKS: u32 = 20;

/// Edges in a drive's first ticks reflect where the robot stood, not where it went (the program
/// starts each run with both sensors marked light, and a real Thymio reads its ground sensors
/// every 10 ticks): they are ignored.
const START_TICKS: u32 = 10;

/// Where the sensors stop before the end of the paper, for a robot [`FASTEST_VS_PRIOR`] fast.
const END_MARGIN_CM: f64 = 0.5;

/// Base tolerance of a speed fit's worst residual, in mm (plus the distance of one physics step).
const RESIDUAL_LIMIT_MM: f64 = 8.0;

/// Turn intervals further than this fraction from their median are dropped.
const INTERVAL_TOLERANCE: f64 = 0.10;

/// Energy rule cost per unit of energy during calibration: energy drains 16 times slower than by
/// default.
const CALIBRATION_COST_PER_ENERGY: i16 = 1024;

// ---------------------------------------------------------------------------------------------
// The strip
// ---------------------------------------------------------------------------------------------

/// The printable calibration strip: its size, the speed bars and the turn mark, in cm.
///
/// Coordinates: `x` along the path from the start line (where the robot's wheel axle starts),
/// `y` to the robot's left from the centre line. The robot starts at (0, 0) facing +x.
#[derive(Debug, Clone, PartialEq)]
pub struct Strip {
    /// Paper behind the start line.
    pub behind_cm: f64,
    /// Paper ahead of the start line.
    pub ahead_cm: f64,
    /// Height of the strip, across the path (centred on the path).
    pub height_cm: f64,
    /// The speed bars in the order the robot meets them: 3 to 8 (a pass logs 4 edges per bar
    /// and the log holds 32).
    pub bars: Vec<Bar>,
    /// Length of a bar across the path (centred on the path).
    pub bar_length_cm: f64,
    /// Width of the turn mark along the sensor circle (along x).
    pub turn_mark_width_cm: f64,
    /// Length of the turn mark across the sensor circle (along y), centred on the circle.
    pub turn_mark_length_cm: f64,
}

impl Default for Strip {
    fn default() -> Self {
        Strip {
            behind_cm: 9.0,
            ahead_cm: 31.0,
            height_cm: 18.0,
            bars: DEFAULT_BARS
                .iter()
                .map(|&(x_cm, width_cm)| Bar { x_cm, width_cm })
                .collect(),
            bar_length_cm: 10.0,
            turn_mark_width_cm: 1.5,
            turn_mark_length_cm: 2.9,
        }
    }
}

/// One speed bar across the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bar {
    /// Its leading edge (the one the robot meets first), in cm from the start line.
    pub x_cm: f64,
    /// Its width along the path, in cm.
    pub width_cm: f64,
}

/// The default bars: (leading edge, width) in cm. Irregular on purpose (see the module docs):
/// chosen by a search that minimised the worst speed error from time quantisation over step
/// lengths of 1.2 to 3 mm (the playground at speeds 120 to 300) and 3 to 9 mm (a real Thymio's
/// 10 Hz ground sensors), for robots that see the first 5 or 6 bars.
const DEFAULT_BARS: [(f64, f64); 7] = [
    (10.0, 1.1),
    (12.6, 1.3),
    (15.3, 1.5),
    (18.3, 1.6),
    (21.3, 1.3),
    (24.1, 1.0),
    (26.7, 1.4),
];

/// An axis-aligned rectangle in strip coordinates, half-open: `x0 ≤ x < x1`, `y0 ≤ y < y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rect {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Rect {
    fn contains(&self, x: f64, y: f64) -> bool {
        self.x0 <= x && x < self.x1 && self.y0 <= y && y < self.y1
    }
}

impl Strip {
    /// The strip's length along the path, in cm.
    pub fn length_cm(&self) -> f64 {
        self.behind_cm + self.ahead_cm
    }

    /// The leading and trailing edge (x, cm) of bar `i` (0-based).
    ///
    /// # Panics
    /// If there is no bar `i`.
    pub fn bar_edges_cm(&self, i: usize) -> (f64, f64) {
        let b = self.bars[i];
        (b.x_cm, b.x_cm + b.width_cm)
    }

    /// The closest two edges of one kind (leading or trailing) come, in cm: how far off a
    /// predicted edge may be and still be matched to the right bar.
    fn min_same_kind_spacing_cm(&self) -> f64 {
        (1..self.bars.len())
            .flat_map(|i| {
                let (l0, t0) = self.bar_edges_cm(i - 1);
                let (l1, t1) = self.bar_edges_cm(i);
                [l1 - l0, t1 - t0]
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn bar_rect(&self, i: usize) -> Rect {
        let (x0, x1) = self.bar_edges_cm(i);
        Rect {
            x0,
            x1,
            y0: -self.bar_length_cm / 2.0,
            y1: self.bar_length_cm / 2.0,
        }
    }

    fn turn_mark_rect(&self) -> Rect {
        let r = sensor_circle_radius_cm();
        Rect {
            x0: -self.turn_mark_width_cm / 2.0,
            x1: self.turn_mark_width_cm / 2.0,
            y0: r - self.turn_mark_length_cm / 2.0,
            y1: r + self.turn_mark_length_cm / 2.0,
        }
    }

    fn paper_rect(&self) -> Rect {
        Rect {
            x0: -self.behind_cm,
            x1: self.ahead_cm,
            y0: -self.height_cm / 2.0,
            y1: self.height_cm / 2.0,
        }
    }

    /// Whether the strip is black at (x, y) cm: on a speed bar or on the turn mark. The printed
    /// labels and guides are not part of this: they lie where no sensor passes, or are too thin
    /// and light to be seen (tested). Off the paper this is `false`.
    pub fn is_dark(&self, x: f64, y: f64) -> bool {
        self.turn_mark_rect().contains(x, y)
            || (0..self.bars.len()).any(|i| self.bar_rect(i).contains(x, y))
    }

    /// Checks that the strip can work: positive sizes, 3 to 8 bars that fit the paper and stay
    /// clear of the sensor circle, room for a run-up, a turn mark on the paper.
    ///
    /// # Errors
    /// A sentence saying what does not fit.
    pub fn validate(&self) -> Result<(), String> {
        let sizes = [
            ("behind_cm", self.behind_cm),
            ("ahead_cm", self.ahead_cm),
            ("height_cm", self.height_cm),
            ("bar_length_cm", self.bar_length_cm),
            ("turn_mark_width_cm", self.turn_mark_width_cm),
            ("turn_mark_length_cm", self.turn_mark_length_cm),
        ];
        for (name, v) in sizes {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive number, not {v}"));
            }
        }
        if !(MIN_BARS..=8).contains(&self.bars.len()) {
            return Err(format!(
                "there must be {MIN_BARS} to 8 bars (the edge log holds 32 edges, 4 per bar), not {}",
                self.bars.len()
            ));
        }
        // A ground sensor reads a spot about 1 cm across: narrower bars or gaps read grey.
        for (i, b) in self.bars.iter().enumerate() {
            if !(b.x_cm.is_finite() && b.width_cm.is_finite() && b.width_cm >= 0.8) {
                return Err(format!("bar {i} must be at least 0.8 cm wide"));
            }
            if i > 0 && b.x_cm - self.bar_edges_cm(i - 1).1 < 0.8 {
                return Err(format!(
                    "bar {i} must start at least 0.8 cm after the end of bar {}",
                    i - 1
                ));
            }
        }
        let first_bar_cm = self.bars[0].x_cm;
        let r = sensor_circle_radius_cm();
        if first_bar_cm < GROUND_SENSOR_AHEAD_CM + 1.5 {
            return Err(format!(
                "the first bar must start at least 1.5 cm ahead of the sensors' start, at {} cm or more",
                GROUND_SENSOR_AHEAD_CM + 1.5
            ));
        }
        if first_bar_cm < r + MAX_START_OFFSET_CM + 0.3 {
            return Err(format!(
                "the first bar must be clear of the spin circle: start it at {:.1} cm or more",
                r + MAX_START_OFFSET_CM + 0.3
            ));
        }
        let (_, last) = self.bar_edges_cm(self.bars.len() - 1);
        if last > self.ahead_cm - 1.0 {
            return Err(format!(
                "the last bar ends at {last} cm, less than 1 cm before the end of the paper ({} cm)",
                self.ahead_cm
            ));
        }
        if self.bar_length_cm / 2.0 < GROUND_SENSOR_SIDE_CM + 2.0
            || self.bar_length_cm > self.height_cm
        {
            return Err(format!(
                "bar_length_cm must be within {:.1}..={}",
                2.0 * (GROUND_SENSOR_SIDE_CM + 2.0),
                self.height_cm
            ));
        }
        if self.behind_cm < r + 1.0 || self.height_cm / 2.0 < r + 1.0 {
            return Err(format!(
                "the paper must reach {:.1} cm behind and beside the start point (the spin circle and a margin)",
                r + 1.0
            ));
        }
        let mark = self.turn_mark_rect();
        if mark.y1 > self.height_cm / 2.0 - 0.1 || mark.y0 < self.bar_length_cm / 2.0 {
            return Err("the turn mark must lie on the paper, beside the bars' band".into());
        }
        if self.turn_mark_length_cm < 2.0 || self.turn_mark_width_cm < 0.8 {
            return Err("the turn mark must be at least 0.8 cm wide and 2 cm long".into());
        }
        Ok(())
    }

    /// The printable strip as a PNG at `dpi` (300 for a printer), true to scale: the image is
    /// exactly the strip's size at that resolution and says so in its `pHYs` chunk, so that
    /// "print at 100 %" gives a strip of the stated size.
    ///
    /// # Errors
    /// [`CalibrationError::Invalid`] for a strip that does not [`validate`](Self::validate) or a
    /// `dpi` outside 30..=1200.
    pub fn render_png(&self, dpi: f64) -> Result<Vec<u8>, CalibrationError> {
        self.validate().map_err(CalibrationError::Invalid)?;
        if !(30.0..=1200.0).contains(&dpi) {
            return Err(CalibrationError::Invalid(format!(
                "dpi must be within 30..=1200, not {dpi}"
            )));
        }
        let ppc = dpi / 2.54;
        let paper = self.paper_rect();
        let mut canvas = Canvas::new(paper, ppc, ppc);
        self.draw(&mut canvas, true);
        Ok(canvas.into_png(ppc))
    }

    /// The strip as a ground texture for the Aseba playground: the same drawing without the
    /// labels, on white ground `margin_cm` wide all around (so that the arena's walls stay clear
    /// of the robot), at `px_per_cm` (about 20 for the simulator's sensors). The image covers
    /// [`ground_size_cm`](Self::ground_size_cm); the robot starts at
    /// [`ground_start_cm`](Self::ground_start_cm) facing +x. Row 0 is the top (the largest y),
    /// as the playground expects.
    ///
    /// # Errors
    /// [`CalibrationError::Invalid`] for a strip that does not validate, a negative margin or a
    /// resolution outside 2..=100 px/cm.
    pub fn ground_png(&self, px_per_cm: f64, margin_cm: f64) -> Result<Vec<u8>, CalibrationError> {
        self.validate().map_err(CalibrationError::Invalid)?;
        if !(2.0..=100.0).contains(&px_per_cm) || !(0.0..=500.0).contains(&margin_cm) {
            return Err(CalibrationError::Invalid(format!(
                "ground texture: px_per_cm must be within 2..=100 and margin_cm within 0..=500, not {px_per_cm} and {margin_cm}"
            )));
        }
        let p = self.paper_rect();
        let area = Rect {
            x0: p.x0 - margin_cm,
            x1: p.x1 + margin_cm,
            y0: p.y0 - margin_cm,
            y1: p.y1 + margin_cm,
        };
        // Whole pixels that cover the area exactly (pixels a hair off square).
        let w = ((area.x1 - area.x0) * px_per_cm).round().max(1.0);
        let h = ((area.y1 - area.y0) * px_per_cm).round().max(1.0);
        let mut canvas = Canvas::new(area, w / (area.x1 - area.x0), h / (area.y1 - area.y0));
        self.draw(&mut canvas, false);
        Ok(canvas.into_png(px_per_cm))
    }

    /// Width and height in cm of [`ground_png`](Self::ground_png)'s image with this margin.
    pub fn ground_size_cm(&self, margin_cm: f64) -> (f64, f64) {
        (
            self.length_cm() + 2.0 * margin_cm,
            self.height_cm + 2.0 * margin_cm,
        )
    }

    /// Where the robot starts in [`ground_png`](Self::ground_png)'s image, in cm from its
    /// bottom-left corner (y up, as in the playground), facing +x.
    pub fn ground_start_cm(&self, margin_cm: f64) -> (f64, f64) {
        (self.behind_cm + margin_cm, self.height_cm / 2.0 + margin_cm)
    }

    /// Draws the strip; `labels` adds the text, the arrow and the scale bar.
    fn draw(&self, c: &mut Canvas, labels: bool) {
        const GUIDE: u8 = 150;
        const LINE: f64 = 0.05;
        let p = self.paper_rect();
        let r = sensor_circle_radius_cm();
        // Outline of the paper, to cut along and to measure.
        c.fill(
            Rect {
                x1: p.x0 + LINE,
                ..p
            },
            GUIDE,
        );
        c.fill(
            Rect {
                x0: p.x1 - LINE,
                ..p
            },
            GUIDE,
        );
        c.fill(
            Rect {
                y1: p.y0 + LINE,
                ..p
            },
            GUIDE,
        );
        c.fill(
            Rect {
                y0: p.y1 - LINE,
                ..p
            },
            GUIDE,
        );
        // Start line, thin grey across the strip; black ticks at its ends, beyond the spin circle.
        c.fill(
            Rect {
                x0: -LINE / 2.0,
                x1: LINE / 2.0,
                ..p
            },
            GUIDE,
        );
        let tick = (p.y1 - (r + 1.3)).clamp(0.0, 0.5);
        for (y0, y1) in [(p.y1 - tick, p.y1), (p.y0, p.y0 + tick)] {
            c.fill(
                Rect {
                    x0: -0.1,
                    x1: 0.1,
                    y0,
                    y1,
                },
                0,
            );
        }
        // Dashed centre line.
        let mut x = p.x0 + 0.5;
        while x < p.x1 - 0.5 {
            c.fill(
                Rect {
                    x0: x,
                    x1: (x + 0.6).min(p.x1 - 0.5),
                    y0: -LINE / 2.0,
                    y1: LINE / 2.0,
                },
                GUIDE,
            );
            x += 1.0;
        }
        // What the sensors see.
        c.fill(self.turn_mark_rect(), 0);
        for i in 0..self.bars.len() {
            c.fill(self.bar_rect(i), 0);
        }
        if labels {
            self.draw_labels(c);
        }
    }

    fn draw_labels(&self, c: &mut Canvas) {
        let p = self.paper_rect();
        // The arrow, inside the disc the sensors never visit (radius < 5 cm around the start).
        c.fill(
            Rect {
                x0: -3.5,
                x1: 2.2,
                y0: -0.2,
                y1: 0.2,
            },
            0,
        );
        c.fill_where(
            Rect {
                x0: 2.0,
                x1: 4.2,
                y0: -1.1,
                y1: 1.1,
            },
            |x, y| y.abs() <= (4.2 - x) * 0.5,
            0,
        );
        c.text(-3.5, -0.8, 0.07, "START");
        // Text and the scale bar, above and below the bars' band, clear of the spin circle.
        let left = self.bars[0].x_cm - 1.0;
        let big = 0.08;
        let small = 0.05;
        let mut y = p.y1 - 0.35;
        c.text(left, y, big, "HPL CALIBRATION STRIP");
        y -= 7.0 * big + 0.3;
        c.text(
            left,
            y,
            small,
            &format!(
                "PRINT AT 100 % (NO FIT TO PAGE): THIS STRIP IS {} X {} CM.",
                cm(self.length_cm()),
                cm(self.height_cm)
            ),
        );
        y -= 7.0 * small + 0.25;
        c.text(
            left,
            y,
            small,
            "CHECK WITH A RULER THAT THE SCALE BAR BELOW IS 10 CM LONG.",
        );
        // Scale bar: 10 cm, a tick every centimetre.
        let top = -self.bar_length_cm / 2.0 - 0.6;
        c.fill(
            Rect {
                x0: left,
                x1: left + 10.0,
                y0: top - 0.15,
                y1: top,
            },
            0,
        );
        for i in 0..=10 {
            let x = left + f64::from(i);
            let long = if i % 5 == 0 { 0.45 } else { 0.3 };
            c.fill(
                Rect {
                    x0: x - 0.02,
                    x1: x + 0.02,
                    y0: top - long,
                    y1: top,
                },
                0,
            );
        }
        c.text(left + 10.4, top + 0.05, small, "10 CM");
        let mut y = top - 0.75;
        c.text(
            left,
            y,
            small,
            "PUT THE ROBOT'S WHEEL AXLE ON THE START LINE (LEFT), CENTRED,",
        );
        y -= 7.0 * small + 0.25;
        c.text(
            left,
            y,
            small,
            "FACING THE ARROW. KEEP THE BLACK MARKS UNCOVERED, THE PAPER FLAT.",
        );
    }
}

/// A length in cm for a label: "40", or "40.5".
fn cm(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

/// A grey image over an area of strip coordinates; a pixel is painted when its centre lies in
/// the shape (the same half-open test as [`Strip::is_dark`]).
struct Canvas {
    img: image::GrayImage,
    area: Rect,
    ppc_x: f64,
    ppc_y: f64,
}

impl Canvas {
    fn new(area: Rect, ppc_x: f64, ppc_y: f64) -> Canvas {
        let w = ((area.x1 - area.x0) * ppc_x).round().max(1.0) as u32;
        let h = ((area.y1 - area.y0) * ppc_y).round().max(1.0) as u32;
        Canvas {
            img: image::GrayImage::from_pixel(w, h, image::Luma([255])),
            area,
            ppc_x,
            ppc_y,
        }
    }

    /// The strip coordinates of the centre of pixel (column, row).
    fn centre(&self, col: u32, row: u32) -> (f64, f64) {
        (
            self.area.x0 + (f64::from(col) + 0.5) / self.ppc_x,
            self.area.y1 - (f64::from(row) + 0.5) / self.ppc_y,
        )
    }

    fn fill(&mut self, rect: Rect, value: u8) {
        self.fill_where(rect, |_, _| true, value);
    }

    /// Paints the pixels whose centre lies in `rect` and satisfies `inside`.
    fn fill_where(&mut self, rect: Rect, inside: impl Fn(f64, f64) -> bool, value: u8) {
        let (w, h) = self.img.dimensions();
        let col = |x: f64| ((x - self.area.x0) * self.ppc_x).floor();
        let row = |y: f64| ((self.area.y1 - y) * self.ppc_y).floor();
        let c0 = (col(rect.x0) - 1.0).clamp(0.0, f64::from(w)) as u32;
        let c1 = (col(rect.x1) + 2.0).clamp(0.0, f64::from(w)) as u32;
        let r0 = (row(rect.y1) - 1.0).clamp(0.0, f64::from(h)) as u32;
        let r1 = (row(rect.y0) + 2.0).clamp(0.0, f64::from(h)) as u32;
        for r in r0..r1 {
            for c in c0..c1 {
                let (x, y) = self.centre(c, r);
                if rect.contains(x, y) && inside(x, y) {
                    self.img.put_pixel(c, r, image::Luma([value]));
                }
            }
        }
    }

    /// Black text in the 5 × 7 font, `px` cm per font pixel, the top-left corner at (x, y).
    fn text(&mut self, x: f64, y: f64, px: f64, text: &str) {
        for (i, ch) in text.chars().enumerate() {
            let rows = glyph(ch);
            let gx = x + (6 * i) as f64 * px;
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) != 0 {
                        let x0 = gx + f64::from(col) * px;
                        let y1 = y - r as f64 * px;
                        self.fill(
                            Rect {
                                x0,
                                x1: x0 + px,
                                y0: y1 - px,
                                y1,
                            },
                            0,
                        );
                    }
                }
            }
        }
    }

    /// The PNG, with a `pHYs` chunk saying `ppc` pixels per centimetre.
    fn into_png(self, ppc: f64) -> Vec<u8> {
        let ppm = (ppc * 100.0).round() as u32;
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, self.img.width(), self.img.height());
        encoder.set_color(png::ColorType::Grayscale);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_pixel_dims(Some(png::PixelDimensions {
            xppu: ppm,
            yppu: ppm,
            unit: png::Unit::Meter,
        }));
        let mut writer = encoder
            .write_header()
            .expect("encoding a PNG into memory does not fail");
        writer
            .write_image_data(self.img.as_raw())
            .and_then(|()| writer.finish())
            .expect("encoding a PNG into memory does not fail");
        out
    }
}

/// The 5 × 7 glyph of a character (rows top to bottom, bit 4 the leftmost column); lower case
/// prints as upper case, unknown characters as '?'.
fn glyph(ch: char) -> [u8; 7] {
    match ch.to_ascii_uppercase() {
        'A' => [0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'B' => [0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E],
        'C' => [0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E],
        'D' => [0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C],
        'E' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F],
        'F' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10],
        'G' => [0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F],
        'H' => [0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'I' => [0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'J' => [0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C],
        'K' => [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11],
        'L' => [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F],
        'M' => [0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11],
        'N' => [0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11],
        'O' => [0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'P' => [0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10],
        'Q' => [0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D],
        'R' => [0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11],
        'S' => [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E],
        'T' => [0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04],
        'U' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'V' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04],
        'W' => [0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A],
        'X' => [0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11],
        'Y' => [0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04],
        'Z' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F],
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        ' ' => [0; 7],
        '.' => [0, 0, 0, 0, 0, 0x0C, 0x0C],
        ',' => [0, 0, 0, 0, 0x0C, 0x04, 0x08],
        '%' => [0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03],
        '-' => [0, 0, 0, 0x1F, 0, 0, 0],
        ':' => [0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0],
        '/' => [0, 0x01, 0x02, 0x04, 0x08, 0x10, 0],
        '\'' => [0x0C, 0x04, 0x08, 0, 0, 0, 0],
        '(' => [0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02],
        ')' => [0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08],
        '+' => [0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0],
        '=' => [0, 0, 0x1F, 0, 0x1F, 0, 0],
        _ => [0x0E, 0x11, 0x01, 0x02, 0x04, 0, 0x04],
    }
}

// ---------------------------------------------------------------------------------------------
// Options, results, errors
// ---------------------------------------------------------------------------------------------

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
    fn cm_per_tick(&self, mm_per_s_per_unit: f64) -> f64 {
        f64::from(self.speed_units) * mm_per_s_per_unit / 10.0 / self.prior.tick_hz
    }

    /// `ticks` rounded to a whole number of `tick_multiple`, at least one.
    fn whole_ticks(&self, ticks: f64) -> Result<u16, CalibrationError> {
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

/// Which pass over the speed bars.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// Driving forward from the start line.
    Forward,
    /// Driving back to the start line.
    Backward,
}

impl fmt::Display for Pass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Pass::Forward => "forward",
            Pass::Backward => "backward",
        })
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

/// The speed measured on one pass over the bars.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SpeedFit {
    /// Which pass.
    pub pass: Pass,
    /// Which round (0 first).
    pub round: u32,
    /// Wheel speed in mm/s per motor unit.
    pub mm_per_s_per_unit: f64,
    /// The robot's heading relative to the strip, in degrees, counter-clockwise (from the delay
    /// between the two sensors; the speed is corrected for it).
    pub heading_deg: f64,
    /// Where the wheel axle was when the pass began, in cm along the strip from the start line.
    pub start_cm: f64,
    /// Bars seen.
    pub bars: usize,
    /// Edges used in the fit.
    pub edges: usize,
    /// Root mean square of the residuals, in mm along the strip.
    pub rms_residual_mm: f64,
    /// The largest residual, in mm.
    pub max_residual_mm: f64,
}

/// The turn time measured in one spin direction.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SpinFit {
    /// Turn rate in degrees per second.
    pub deg_per_s: f64,
    /// Ticks per full turn.
    pub ticks_per_turn: f64,
    /// Turns timed (intervals between repeated edges of one kind on one sensor).
    pub intervals: usize,
    /// Intervals dropped as more than 10 % off their median (missed or spurious edges).
    pub dropped: usize,
    /// Edges seen during the spin (after the first [`SETTLE_TICKS`]).
    pub edges: usize,
    /// Root mean square deviation of the intervals from their mean, in percent.
    pub spread_percent: f64,
}

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Calibration {
    /// The motor target it was measured at.
    pub speed_units: i16,
    /// Wheel speed in mm/s per motor unit: the mean of all passes, forward and backward.
    pub mm_per_s_per_unit: f64,
    /// How much the passes agree: the root mean square deviation of their speeds from the
    /// mean, in percent.
    pub speed_spread_percent: f64,
    /// Spin rate in degrees per second per motor unit (wheels at ±units): the mean of both
    /// directions.
    pub deg_per_s_per_unit: f64,
    /// The effective wheel base, `2 · v / ω`, in cm.
    pub wheel_base_cm: f64,
    /// The passes over the bars, in order: forward, backward, forward, ...
    pub passes: Vec<SpeedFit>,
    /// The counter-clockwise spin (`None` when it timed no turn; the other direction then
    /// stands alone).
    pub left: Option<SpinFit>,
    /// The clockwise spin.
    pub right: Option<SpinFit>,
}

impl Calibration {
    /// `profile` with the measured speed and wheel base (which together give the turn rate);
    /// everything else is kept.
    pub fn apply(&self, profile: &RobotProfile) -> RobotProfile {
        RobotProfile {
            mm_per_s_per_unit: self.mm_per_s_per_unit,
            wheel_base_cm: self.wheel_base_cm,
            ..profile.clone()
        }
    }

    /// Edges used by the speed fits and turns timed, all together.
    pub fn edges_used(&self) -> usize {
        self.passes.iter().map(|p| p.edges).sum::<usize>()
            + self.left.as_ref().map_or(0, |s| s.edges)
            + self.right.as_ref().map_or(0, |s| s.edges)
    }
}

impl fmt::Display for Calibration {
    /// A few lines for people.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "speed: {:.4} mm/s per motor unit at {} ({:.2} cm/s; passes agree within {:.2} % rms)",
            self.mm_per_s_per_unit,
            self.speed_units,
            self.mm_per_s_per_unit * f64::from(self.speed_units) / 10.0,
            self.speed_spread_percent
        )?;
        for p in &self.passes {
            writeln!(
                f,
                "  {} {}: {:.4} over {} bars ({} edges, residual {:.2} mm rms, {:.2} mm max), heading {:+.1}°, from {:+.2} cm",
                p.pass,
                p.round + 1,
                p.mm_per_s_per_unit,
                p.bars,
                p.edges,
                p.rms_residual_mm,
                p.max_residual_mm,
                p.heading_deg,
                p.start_cm
            )?;
        }
        writeln!(
            f,
            "turn rate: {:.4} °/s per motor unit ({:.2} °/s at ±{})",
            self.deg_per_s_per_unit,
            self.deg_per_s_per_unit * f64::from(self.speed_units),
            self.speed_units
        )?;
        for (name, s) in [("left", &self.left), ("right", &self.right)] {
            match s {
                Some(s) => writeln!(
                    f,
                    "  {name}: {:.2} °/s, {:.1} ticks per turn ({} turns timed, spread {:.2} %)",
                    s.deg_per_s, s.ticks_per_turn, s.intervals, s.spread_percent
                )?,
                None => writeln!(f, "  {name}: no turn timed")?,
            }
        }
        write!(f, "effective wheel base: {:.2} cm", self.wheel_base_cm)
    }
}

/// Why a calibration failed. The robot's motors are at 0 whatever the error.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrationError {
    /// Talking to the robot failed.
    #[error(transparent)]
    Robot(#[from] crate::Error),
    /// The options or the strip are not usable.
    #[error("invalid calibration settings: {0}")]
    Invalid(String),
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
    /// The measured values do not make a usable profile.
    #[error("the measurement gives an unusable profile: {0}")]
    Implausible(String),
}

// ---------------------------------------------------------------------------------------------
// The measurement
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// Fits
// ---------------------------------------------------------------------------------------------

fn clock(e: &Edge) -> u32 {
    u32::from(e.clock as u16)
}

/// One edge matched to a bar edge.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Obs {
    sensor: usize,
    to_dark: bool,
    /// Tick.
    t: f64,
    /// The bar edge's x, cm.
    x: f64,
}

/// `t = a[sensor][kind] + slope · x` by least squares.
#[derive(Debug, Clone, PartialEq)]
struct LineFit {
    /// Ticks per cm.
    slope: f64,
    /// Per sensor, per kind (`to_dark as usize`).
    intercept: [[Option<f64>; 2]; 2],
    /// Residuals in ticks, in the order of the observations.
    residuals: Vec<f64>,
}

/// One common slope, one intercept per (sensor, kind) group: the slope is the pooled
/// within-group regression. `None` when no group has two distinct positions.
fn fit_line(obs: &[Obs]) -> Option<LineFit> {
    let group = |o: &Obs| (o.sensor, usize::from(o.to_dark));
    let mut sums = [[(0.0f64, 0.0f64, 0usize); 2]; 2];
    for o in obs {
        let (s, k) = group(o);
        sums[s][k].0 += o.x;
        sums[s][k].1 += o.t;
        sums[s][k].2 += 1;
    }
    let mean = |s: usize, k: usize| {
        let (x, t, n) = sums[s][k];
        (x / n as f64, t / n as f64)
    };
    let (mut sxx, mut sxt) = (0.0, 0.0);
    for o in obs {
        let (s, k) = group(o);
        let (mx, mt) = mean(s, k);
        sxx += (o.x - mx) * (o.x - mx);
        sxt += (o.x - mx) * (o.t - mt);
    }
    if sxx < 1e-6 {
        return None;
    }
    let slope = sxt / sxx;
    let mut intercept = [[None; 2]; 2];
    for (s, row) in intercept.iter_mut().enumerate() {
        for (k, a) in row.iter_mut().enumerate() {
            if sums[s][k].2 > 0 {
                let (mx, mt) = mean(s, k);
                *a = Some(mt - slope * mx);
            }
        }
    }
    let residuals = obs
        .iter()
        .map(|o| {
            let (s, k) = group(o);
            o.t - intercept[s][k].unwrap_or(0.0) - slope * o.x
        })
        .collect();
    Some(LineFit {
        slope,
        intercept,
        residuals,
    })
}

/// What the backward pass needs of the forward one.
#[derive(Debug, Clone, PartialEq)]
struct PassModel {
    /// Ticks per cm.
    slope: f64,
    /// Per sensor: the tick at which it was at x = 0 (the mean over edge kinds).
    sensor_intercept: [f64; 2],
}

impl PassModel {
    /// Where `sensor` was at tick `t`.
    fn x_at(&self, sensor: usize, t: f64) -> f64 {
        (t - self.sensor_intercept[sensor]) / self.slope
    }
}

/// Speed, heading, start and residual checks of one pass's matched edges.
fn fit_pass(
    pass: Pass,
    round: u32,
    obs: &[Obs],
    bars: usize,
    strip: &Strip,
    options: &CalibrationOptions,
) -> Result<(SpeedFit, PassModel), CalibrationError> {
    if bars < MIN_BARS {
        return Err(CalibrationError::TooFewBars {
            pass,
            seen: bars,
            of: strip.bars.len(),
        });
    }
    let not_fit = |detail: String| CalibrationError::EdgesDoNotFit { pass, detail };
    let line = fit_line(obs).ok_or_else(|| not_fit("no two edges of one kind".into()))?;
    if (line.slope > 0.0) != (pass == Pass::Forward) || !line.slope.is_finite() {
        return Err(not_fit("the robot went the wrong way".into()));
    }
    let cm_per_tick = 1.0 / line.slope.abs();
    // The heading: a[0] − a[1] = 2 · side · sin(heading) · slope, per edge kind.
    let diffs: Vec<f64> = (0..2)
        .filter_map(|k| Some(line.intercept[0][k]? - line.intercept[1][k]?))
        .collect();
    let sin = if diffs.is_empty() {
        0.0
    } else {
        diffs.iter().sum::<f64>() / diffs.len() as f64 / (2.0 * GROUND_SENSOR_SIDE_CM * line.slope)
    };
    let heading = sin.clamp(-1.0, 1.0).asin();
    if heading.abs() > MAX_HEADING_DEG.to_radians() || sin.abs() > 1.0 {
        return Err(CalibrationError::Crooked {
            heading_deg: heading.to_degrees(),
        });
    }
    let speed_cm_per_tick = cm_per_tick / heading.cos();
    let mm_per_s_per_unit =
        speed_cm_per_tick * 10.0 * options.prior.tick_hz / f64::from(options.speed_units);
    // Where the axle was at tick 0, from each group's intercept.
    let mut starts = Vec::new();
    let mut sensor_intercept = [None, None];
    for (s, (intercepts, mean)) in line
        .intercept
        .iter()
        .zip(sensor_intercept.iter_mut())
        .enumerate()
    {
        let side = if s == 0 {
            GROUND_SENSOR_SIDE_CM
        } else {
            -GROUND_SENSOR_SIDE_CM
        };
        let present: Vec<f64> = intercepts.iter().flatten().copied().collect();
        for a in &present {
            starts.push(
                -a / line.slope - GROUND_SENSOR_AHEAD_CM * heading.cos() + side * heading.sin(),
            );
        }
        if !present.is_empty() {
            *mean = Some(present.iter().sum::<f64>() / present.len() as f64);
        }
    }
    let start_cm = starts.iter().sum::<f64>() / starts.len() as f64;
    let fallback = sensor_intercept[0].or(sensor_intercept[1]).unwrap_or(0.0);
    let model = PassModel {
        slope: line.slope,
        sensor_intercept: sensor_intercept.map(|a| a.unwrap_or(fallback)),
    };
    let mm: Vec<f64> = line
        .residuals
        .iter()
        .map(|r| r * cm_per_tick * 10.0)
        .collect();
    let max_residual_mm = mm.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let rms_residual_mm = (mm.iter().map(|r| r * r).sum::<f64>() / mm.len() as f64).sqrt();
    let limit = RESIDUAL_LIMIT_MM + cm_per_tick * 10.0 * f64::from(options.prior.tick_multiple);
    if max_residual_mm > limit {
        return Err(not_fit(format!(
            "an edge lies {max_residual_mm:.1} mm from where its bar should be"
        )));
    }
    Ok((
        SpeedFit {
            pass,
            round,
            mm_per_s_per_unit,
            heading_deg: heading.to_degrees(),
            start_cm,
            bars,
            edges: obs.len(),
            rms_residual_mm,
            max_residual_mm,
        },
        model,
    ))
}

/// The forward pass: each sensor starts on white before the first bar, so its edges alternate
/// light → dark, dark → light, and the k-th pair is bar k.
fn fit_forward(
    strip: &Strip,
    edges: &[Edge],
    options: &CalibrationOptions,
    round: u32,
) -> Result<(SpeedFit, PassModel), CalibrationError> {
    let pass = Pass::Forward;
    let mut obs = Vec::new();
    let mut bars = 0;
    for sensor in 0..2u8 {
        let mine: Vec<&Edge> = edges.iter().filter(|e| e.sensor == sensor).collect();
        if mine.iter().any(|e| e.to_dark && clock(e) <= START_TICKS) {
            return Err(CalibrationError::StartedOnBar);
        }
        let (mut bar, mut expect_dark) = (0, true);
        for e in mine.into_iter().filter(|e| clock(e) > START_TICKS) {
            if bar >= strip.bars.len() {
                break; // beyond the last bar (the end of the paper, say)
            }
            if e.to_dark != expect_dark {
                return Err(CalibrationError::EdgesDoNotFit {
                    pass,
                    detail: format!(
                        "sensor {sensor} saw two {} edges in a row",
                        if e.to_dark {
                            "light-to-dark"
                        } else {
                            "dark-to-light"
                        }
                    ),
                });
            }
            let (lead, trail) = strip.bar_edges_cm(bar);
            obs.push(Obs {
                sensor: usize::from(sensor),
                to_dark: e.to_dark,
                t: f64::from(clock(e)),
                x: if e.to_dark { lead } else { trail },
            });
            if e.to_dark {
                bars = bars.max(bar + 1);
            } else {
                bar += 1;
            }
            expect_dark = !expect_dark;
        }
    }
    let (fit, model) = fit_pass(pass, round, &obs, bars, strip, options)?;
    // Only where the user put it: later rounds start where the robot came back to.
    if round == 0 && fit.start_cm.abs() > MAX_START_OFFSET_CM {
        return Err(CalibrationError::Misplaced {
            ahead_cm: fit.start_cm,
        });
    }
    Ok((fit, model))
}

/// The backward pass: it starts where the forward one ended (maybe on a bar), so each edge is
/// matched to the nearest bar edge of its kind at the position the forward fit predicts.
fn fit_backward(
    strip: &Strip,
    edges: &[Edge],
    forward: &PassModel,
    forward_ticks: u16,
    options: &CalibrationOptions,
    round: u32,
) -> Result<SpeedFit, CalibrationError> {
    let cm_per_tick = 1.0 / forward.slope;
    let tolerance = strip.min_same_kind_spacing_cm() / 3.0;
    // Best match per (sensor, kind, bar): (distance, observation).
    let mut best: Vec<((usize, bool, usize), f64, Obs)> = Vec::new();
    for e in edges.iter().filter(|e| clock(e) > START_TICKS) {
        let sensor = usize::from(e.sensor.min(1));
        let end = forward.x_at(sensor, f64::from(forward_ticks));
        let predicted = end - cm_per_tick * f64::from(clock(e));
        // Driving backward, light → dark happens at a bar's trailing edge.
        let Some((bar, x, distance)) = (0..strip.bars.len())
            .map(|i| {
                let (lead, trail) = strip.bar_edges_cm(i);
                let x = if e.to_dark { trail } else { lead };
                (i, x, (x - predicted).abs())
            })
            .min_by(|a, b| a.2.total_cmp(&b.2))
        else {
            continue;
        };
        if distance > tolerance {
            continue;
        }
        let key = (sensor, e.to_dark, bar);
        let o = Obs {
            sensor,
            to_dark: e.to_dark,
            t: f64::from(clock(e)),
            x,
        };
        match best.iter_mut().find(|(k, _, _)| *k == key) {
            Some(slot) if distance < slot.1 => *slot = (key, distance, o),
            Some(_) => {}
            None => best.push((key, distance, o)),
        }
    }
    let obs: Vec<Obs> = best.iter().map(|(_, _, o)| *o).collect();
    let mut seen: Vec<usize> = best.iter().map(|((_, _, bar), _, _)| *bar).collect();
    seen.sort_unstable();
    seen.dedup();
    fit_pass(Pass::Backward, round, &obs, seen.len(), strip, options).map(|(fit, _)| fit)
}

/// The intervals between consecutive edges of one kind on one sensor, after the settling time.
fn turn_intervals(edges: &[Edge]) -> (Vec<f64>, usize) {
    let settled: Vec<&Edge> = edges.iter().filter(|e| clock(e) > SETTLE_TICKS).collect();
    let mut intervals = Vec::new();
    for sensor in 0..2u8 {
        for to_dark in [false, true] {
            let mut ticks: Vec<u32> = settled
                .iter()
                .filter(|e| e.sensor == sensor && e.to_dark == to_dark)
                .map(|e| clock(e))
                .collect();
            ticks.sort_unstable();
            intervals.extend(ticks.windows(2).map(|w| f64::from(w[1] - w[0])));
        }
    }
    (intervals, settled.len())
}

/// One direction's turn time: the mean of the intervals within 10 % of their median.
fn fit_spin(
    edges: &[Edge],
    direction: &'static str,
    tick_hz: f64,
) -> Result<Option<SpinFit>, CalibrationError> {
    let (mut intervals, seen) = turn_intervals(edges);
    if intervals.is_empty() {
        return Ok(None);
    }
    intervals.sort_by(f64::total_cmp);
    let median = intervals[intervals.len() / 2];
    let kept: Vec<f64> = intervals
        .iter()
        .copied()
        .filter(|i| (i - median).abs() <= INTERVAL_TOLERANCE * median)
        .collect();
    if (kept.len() as f64) < 0.7 * intervals.len() as f64 {
        return Err(CalibrationError::SpinIrregular {
            direction,
            kept: kept.len(),
            of: intervals.len(),
        });
    }
    let period = kept.iter().sum::<f64>() / kept.len() as f64;
    let spread = (kept.iter().map(|i| (i - period).powi(2)).sum::<f64>() / kept.len() as f64)
        .sqrt()
        / period
        * 100.0;
    Ok(Some(SpinFit {
        deg_per_s: 360.0 * tick_hz / period,
        ticks_per_turn: period,
        intervals: kept.len(),
        dropped: intervals.len() - kept.len(),
        edges: seen,
        spread_percent: spread,
    }))
}

/// Both directions, and their mean turn rate in degrees per second.
fn fit_turn(
    left: &[Edge],
    right: &[Edge],
    tick_hz: f64,
) -> Result<(Option<SpinFit>, Option<SpinFit>, f64), CalibrationError> {
    let l = fit_spin(left, "left", tick_hz)?;
    let r = fit_spin(right, "right", tick_hz)?;
    let timed: Vec<&SpinFit> = l.iter().chain(r.iter()).collect();
    let intervals: usize = timed.iter().map(|s| s.intervals).sum();
    if intervals < 2 {
        return Err(CalibrationError::TooFewTurns {
            intervals,
            edges: turn_intervals(left).1 + turn_intervals(right).1,
        });
    }
    let rate = timed.iter().map(|s| s.deg_per_s).sum::<f64>() / timed.len() as f64;
    Ok((l, r, rate))
}

#[cfg(test)]
mod tests {
    use super::*;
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
    fn the_default_strip_is_valid_and_fits_a3_landscape() {
        let s = Strip::default();
        s.validate().unwrap();
        assert!(s.length_cm() <= 41.0 && s.height_cm <= 28.7);
        // The bars clear the spin circle with the start tolerance, and the mark is on it.
        let r = sensor_circle_radius_cm();
        assert!((r - 7.291).abs() < 1e-3);
        assert!(s.is_dark(0.0, r) && s.is_dark(0.7, r - 1.4) && !s.is_dark(0.0, -r));
        assert!(s.is_dark(10.0, 0.0) && s.is_dark(11.0, 4.9) && !s.is_dark(11.1, 0.0));
        assert!(!s.is_dark(9.99, 0.0) && !s.is_dark(12.0, 0.0) && s.is_dark(26.8, -1.0));
        assert!(!s.is_dark(28.2, 0.0) && !s.is_dark(29.6, 0.0));
        // Nothing dark on the circle apart from the mark, with 1.2 cm of placement error.
        for k in 0..3600 {
            let a = f64::from(k).to_radians() / 10.0;
            for dr in [-1.0, 0.0, 1.0] {
                for (cx, cy) in [(0.0, 0.0), (1.2, 0.0), (-1.2, 0.0), (0.0, 0.8), (0.0, -0.8)] {
                    let (x, y) = (cx + (r + dr) * a.cos(), cy + (r + dr) * a.sin());
                    if s.is_dark(x, y) {
                        assert!(x.abs() < 1.0 && y > 5.0, "dark at {x}, {y}");
                    }
                }
            }
        }
    }

    #[test]
    fn bad_strips_are_refused_with_a_reason() {
        let mut too_many = Strip::default();
        too_many.bars.push(Bar {
            x_cm: 29.5,
            width_cm: 0.9,
        });
        too_many.bars.push(Bar {
            x_cm: 29.95,
            width_cm: 0.05,
        });
        assert!(too_many.validate().unwrap_err().contains("3 to 8 bars"));
        too_many.bars.pop();
        assert!(
            too_many
                .validate()
                .unwrap_err()
                .contains("less than 1 cm before the end")
        );
        let mut too_close = Strip::default();
        too_close.bars[0].x_cm = 8.0;
        assert!(too_close.validate().is_err());
        let mut overlapping = Strip::default();
        overlapping.bars[1].x_cm -= 0.8;
        assert!(overlapping.validate().unwrap_err().contains("0.8 cm after"));
        let mut too_long = Strip::default();
        too_long.bars[6].x_cm = 29.0;
        assert!(too_long.validate().unwrap_err().contains("last bar"));
        assert!(matches!(
            too_long.render_png(300.0),
            Err(CalibrationError::Invalid(_))
        ));
        assert!(Strip::default().render_png(5.0).is_err());
    }

    fn decode(png: &[u8]) -> image::GrayImage {
        image::load_from_memory(png).unwrap().to_luma8()
    }

    #[test]
    fn the_printed_strip_is_true_to_scale_and_says_so() {
        let s = Strip::default();
        let png = s.render_png(150.0).unwrap();
        let img = decode(&png);
        let ppc: f64 = 150.0 / 2.54;
        assert_eq!(img.width(), (40.0 * ppc).round() as u32);
        assert_eq!(img.height(), (18.0 * ppc).round() as u32);
        // pHYs: 5906 px/m on both axes, unit metre (the decoder above checked the CRCs).
        let at = png.windows(4).position(|w| w == b"pHYs").unwrap();
        assert_eq!(
            u32::from_be_bytes(png[at + 4..at + 8].try_into().unwrap()),
            5906
        );
        assert_eq!(
            u32::from_be_bytes(png[at + 8..at + 12].try_into().unwrap()),
            5906
        );
        assert_eq!(png[at + 12], 1);
        // The 10 cm scale bar is 10 cm of pixels: find its row and measure it.
        let px = |x: f64, y: f64| {
            let c = ((x + s.behind_cm) * ppc) as u32;
            let r = ((s.height_cm / 2.0 - y) * ppc) as u32;
            img.get_pixel(c, r).0[0]
        };
        let y = -s.bar_length_cm / 2.0 - 0.67;
        let row: Vec<bool> = (0..img.width())
            .map(|c| img.get_pixel(c, ((s.height_cm / 2.0 - y) * ppc) as u32).0[0] < 128)
            .collect();
        let first = row.iter().position(|&d| d).unwrap();
        let run = row[first..].iter().take_while(|&&d| d).count();
        let length_cm = run as f64 / ppc;
        assert!((length_cm - 10.04).abs() < 0.05, "{length_cm}");
        // A bar, the mark, the white between bars, a grey guide.
        assert_eq!(px(10.7, 0.0), 0);
        assert_eq!(px(0.0, 7.3), 0);
        assert_eq!(px(12.0, 2.0), 255);
        assert_eq!(px(0.0, -3.0), 150);
    }

    /// Where the sensors can pass (the drive's band, the spin ring), the print is black exactly
    /// where `is_dark` says, and no darker than light grey elsewhere: no label can fool them.
    #[test]
    fn labels_and_guides_stay_out_of_the_sensors_way() {
        let s = Strip::default();
        let ppc: f64 = 100.0 / 2.54;
        let img = decode(&s.render_png(100.0).unwrap());
        let r = sensor_circle_radius_cm();
        let mut checked = 0;
        for (c, row, px) in img.enumerate_pixels() {
            let x = (f64::from(c) + 0.5) / ppc - s.behind_cm;
            let y = s.height_cm / 2.0 - (f64::from(row) + 0.5) / ppc;
            let d = x.hypot(y);
            let on_drive = x > 5.0 && y.abs() < GROUND_SENSOR_SIDE_CM + 2.5;
            let on_ring = (d - r).abs() < 1.25;
            if on_drive || on_ring {
                checked += 1;
                let v = px.0[0];
                if s.is_dark(x, y) {
                    assert_eq!(v, 0, "({x:.2}, {y:.2})");
                } else {
                    assert!(v >= 150, "({x:.2}, {y:.2}) is {v}");
                }
            }
        }
        assert!(checked > 100_000);
    }

    #[test]
    fn the_ground_texture_is_the_strip_on_a_margin() {
        let s = Strip::default();
        let img = decode(&s.ground_png(10.0, 10.0).unwrap());
        assert_eq!((img.width(), img.height()), (600, 380));
        assert_eq!(s.ground_size_cm(10.0), (60.0, 38.0));
        let (sx, sy) = s.ground_start_cm(10.0);
        assert_eq!((sx, sy), (19.0, 19.0));
        // The first bar, 10.7 cm ahead of the start, in image rows counted from the top.
        let at = |x: f64, y: f64| {
            img.get_pixel((x * 10.0) as u32, ((38.0 - y) * 10.0) as u32)
                .0[0]
        };
        assert_eq!(at(sx + 10.7, sy), 0);
        assert_eq!(
            at(sx, sy + 7.29),
            0,
            "the turn mark is to the robot's left (up)"
        );
        assert_eq!(
            at(sx + 12.0, sy + 7.0),
            255,
            "no labels on the ground texture"
        );
        assert_eq!(at(3.0, 3.0), 255);
    }

    #[test]
    fn the_line_fit_recovers_an_exact_line_with_group_offsets() {
        let mut obs = Vec::new();
        for i in 0..6 {
            for (sensor, to_dark, a) in [(0, true, 3.0), (0, false, 5.0), (1, true, -2.0)] {
                let x = 10.0 + 2.8 * f64::from(i) + if to_dark { 0.0 } else { 1.4 };
                obs.push(Obs {
                    sensor,
                    to_dark,
                    t: a + 15.0 * x,
                    x,
                });
            }
        }
        let f = fit_line(&obs).unwrap();
        assert!((f.slope - 15.0).abs() < 1e-9);
        assert!((f.intercept[0][1].unwrap() - 3.0).abs() < 1e-9);
        assert!((f.intercept[0][0].unwrap() - 5.0).abs() < 1e-9);
        assert!((f.intercept[1][1].unwrap() + 2.0).abs() < 1e-9);
        assert_eq!(f.intercept[1][0], None);
        assert!(f.residuals.iter().all(|r| r.abs() < 1e-9));
        assert!(fit_line(&obs[..1]).is_none());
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
    fn the_turn_period_is_recovered_from_synthetic_edges() {
        // Edges every 443.3 ticks on each sensor and kind, quantised to 3-tick physics steps.
        let period = 443.3;
        let mut edges = Vec::new();
        for (sensor, to_dark, offset) in [
            (0, true, 90.0),
            (0, false, 104.0),
            (1, true, 112.0),
            (1, false, 126.0),
        ] {
            for k in 0..3 {
                let t = offset + period * f64::from(k);
                edges.push(Edge {
                    clock: ((t / 3.0).ceil() * 3.0 + 1.0) as i16,
                    sensor,
                    to_dark,
                });
            }
        }
        edges.sort_by_key(|e| e.clock);
        let fit = fit_spin(&edges, "left", 100.0).unwrap().unwrap();
        assert_eq!(fit.intervals, 8);
        assert!((fit.ticks_per_turn / period - 1.0).abs() < 0.005, "{fit:?}");
        assert!((fit.deg_per_s - 36000.0 / period).abs() / (36000.0 / period) < 0.005);
        // One missed edge makes a double interval, which is dropped.
        let missing: Vec<Edge> = edges
            .iter()
            .copied()
            .filter(|e| !(e.sensor == 0 && e.to_dark && e.clock > 400 && e.clock < 800))
            .collect();
        let fit = fit_spin(&missing, "left", 100.0).unwrap().unwrap();
        assert_eq!((fit.intervals, fit.dropped), (6, 1));
        assert!((fit.ticks_per_turn / period - 1.0).abs() < 0.005);
        // No repeated edge at all: no turn timed, and too few turns overall.
        let err = fit_turn(&edges[..4], &[], 100.0).unwrap_err();
        assert!(
            matches!(err, CalibrationError::TooFewTurns { intervals: 0, .. }),
            "{err}"
        );
    }

    #[test]
    fn irregular_spins_are_refused() {
        // Two crossings per turn at uneven spacing: intervals alternate 150 and 300.
        let mut edges = Vec::new();
        let mut t = 30i16;
        for k in 0..8 {
            edges.push(Edge {
                clock: t,
                sensor: 0,
                to_dark: true,
            });
            t += if k % 2 == 0 { 150 } else { 300 };
        }
        let err = fit_spin(&edges, "left", 100.0).unwrap_err();
        assert!(err.to_string().contains("only"), "{err}");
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
    fn edges_that_do_not_match_the_bars_are_an_error() {
        // A dark spot between the second and third bars: every later edge is matched to the
        // bar before its own, and the fit's worst residual gives it away.
        let options = CalibrationOptions::default();
        let strip = Strip::default();
        let v = options.cm_per_tick(0.332);
        let mut marks: Vec<(f64, f64)> = (0..6).map(|i| strip.bar_edges_cm(i)).collect();
        marks.push((14.3, 14.7));
        let mut edges = Vec::new();
        for (lead, trail) in marks {
            for (x, to_dark) in [(lead, true), (trail, false)] {
                for sensor in 0..2 {
                    edges.push(Edge {
                        clock: ((x - 7.2) / v).round() as i16,
                        sensor,
                        to_dark,
                    });
                }
            }
        }
        edges.sort_by_key(|e| e.clock);
        let err = fit_forward(&strip, &edges, &options, 0).unwrap_err();
        assert!(
            matches!(
                err,
                CalibrationError::EdgesDoNotFit {
                    pass: Pass::Forward,
                    ..
                }
            ),
            "{err}"
        );
        // Two light-to-dark edges in a row.
        let mut bad = edges.clone();
        bad.retain(|e| !(e.sensor == 0 && !e.to_dark && e.clock < 100));
        let err = fit_forward(&strip, &bad, &options, 0).unwrap_err();
        assert!(err.to_string().contains("in a row"), "{err}");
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
