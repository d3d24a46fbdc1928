//! The calibration strip's geometry: the paper, the speed bars, the turn mark, and where the
//! robot's ground sensors pass.
//!
//! [`Strip`] is the one definition of the paper: [`Strip::render_png`] ([`crate::picture`])
//! prints it, [`Strip::ground_png`] makes the simulator's ground texture from the same drawing,
//! and the fits read the bar positions from the same fields. The default strip is 40 × 18 cm
//! and fits an A3 landscape page at 100 % (printers keep about 5 mm of margin, so a full 42 cm
//! would not print). In strip coordinates `x` runs along the robot's path from the start line
//! and `y` to the robot's left:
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
//!   add up to a bias. Irregular edges spread the phases.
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

/// A pass must see at least this many bars.
pub const MIN_BARS: usize = 3;

/// How far the wheel axle may start from the start line, in cm.
pub const MAX_START_OFFSET_CM: f64 = 1.2;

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
/// they keep the worst speed error from time quantisation small over step lengths of 1.2 to
/// 3 mm (the playground at speeds 120 to 300) and 3 to 9 mm (a real Thymio's 10 Hz ground
/// sensors), for robots that see the first 5 or 6 bars.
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
pub(crate) struct Rect {
    pub(crate) x0: f64,
    pub(crate) x1: f64,
    pub(crate) y0: f64,
    pub(crate) y1: f64,
}

impl Rect {
    pub(crate) fn contains(&self, x: f64, y: f64) -> bool {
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
    pub(crate) fn min_same_kind_spacing_cm(&self) -> f64 {
        (1..self.bars.len())
            .flat_map(|i| {
                let (l0, t0) = self.bar_edges_cm(i - 1);
                let (l1, t1) = self.bar_edges_cm(i);
                [l1 - l0, t1 - t0]
            })
            .fold(f64::INFINITY, f64::min)
    }

    pub(crate) fn bar_rect(&self, i: usize) -> Rect {
        let (x0, x1) = self.bar_edges_cm(i);
        Rect {
            x0,
            x1,
            y0: -self.bar_length_cm / 2.0,
            y1: self.bar_length_cm / 2.0,
        }
    }

    pub(crate) fn turn_mark_rect(&self) -> Rect {
        let r = sensor_circle_radius_cm();
        Rect {
            x0: -self.turn_mark_width_cm / 2.0,
            x1: self.turn_mark_width_cm / 2.0,
            y0: r - self.turn_mark_length_cm / 2.0,
            y1: r + self.turn_mark_length_cm / 2.0,
        }
    }

    pub(crate) fn paper_rect(&self) -> Rect {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CalibrationError;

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
        // 10 m of strip at 100 px/cm is more than a picture may be.
        let too_large = Strip {
            ahead_cm: 1000.0,
            ..Strip::default()
        };
        assert!(matches!(
            too_large.ground_png(100.0, 0.0),
            Err(CalibrationError::Print(_))
        ));
    }
}
