//! The ground measurement: a strip of grey patches and what the robot's ground sensors read on
//! each ([`calibrate_ground`]).
//!
//! The simulator predicts ground readings from the map's greys and the energy rule turns
//! readings into darkness between `white` and `black`. On a real print both depend on the
//! paper, the toner, the light and the robot: a weak printer's black reads far lighter than the
//! playground's 77. The robot therefore measures its readings on reference patches of known
//! grey levels, **printed by the printer that prints the maps**, and the profile predicts every
//! other grey from them ([`hpl_core::GroundResponse`]).
//!
//! **A separate patch strip, not patches on the speed strip**: the speed strip's sensor paths
//! must stay white apart from the bars and the turn mark (a grey under a path would cross the
//! edge thresholds and add edges the fits do not expect), and the speed strip already fills an
//! A3 page. The patch strip ([`PatchStrip`], 28.2 × 12 cm, A4 landscape) is a row of patches
//! along the robot's path, from white paper to black:
//!
//! ```text
//!  y       0 start line
//!   6 +----|--------------------------------------------+
//!     |    |    +-------+-------+-------+-------+-------+ |
//!   3 |    |    | white |  75 % |  50 % |  25 % | black | |
//!   0 | ---|--> |   ·   |   ·   |   ·   |   ·   |   ·   | |
//!  -3 |    |    +-------+-------+-------+-------+-------+ |
//!  -6 +----|--------------------------------------------+
//!     -1.5     5.2     9.2    13.2    17.2    21.2    25.2   26.7  x (cm)
//! ```
//!
//! Each patch is 4 cm along the path and 6 cm across: the ground sensors (7.2 cm ahead of the
//! wheel axle, 1.15 cm to either side) read a spot about 1 cm across, so the robot may stop up
//! to 1 cm off a patch's centre along the path, and 0.85 cm beside it, and still read only that
//! patch. The robot starts with its wheel axle on the start line, which puts its sensors on the
//! middle of the first patch; it then drives one patch length at a time (a one-segment step
//! table through [`StepRunner`], timed on the robot), stops, and reads `prox.ground.delta`
//! [`GroundOptions::reads`] times while standing still (the sensors' noise, ±10 in the
//! playground, averages out), both sensors.

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use hpl_core::ground::hundredths;
use hpl_core::{GroundResponse, RobotProfile, Segment};
use hpl_robot::Node;
use hpl_robot::runner::{Outcome, StepRunner};
use image::{GrayImage, Luma};

use crate::CalibrationError;
use crate::picture::{GUIDE, LINE_CM, Page, TEXT_CAPS_CM, TITLE_CAPS_CM, cm, shade_at};
use crate::protocol::CalibrationOptions;
use crate::strip::{GROUND_SENSOR_AHEAD_CM, GROUND_SENSOR_SIDE_CM, Rect};

/// A sensor whose readings span less than this over all patches reads the same everywhere: the
/// robot is not on the strip.
pub const MIN_SPAN: f64 = 40.0;

/// The printable strip of grey patches.
#[derive(Debug, Clone, PartialEq)]
pub struct PatchStrip {
    /// The patches' grey levels (1 white paper, 0 black) in the order the robot meets them:
    /// from white to black, the first 1 and the last 0.
    pub grays: Vec<f64>,
    /// Length of each patch along the path, cm.
    pub patch_length_cm: f64,
    /// Width of each patch across the path, cm.
    pub patch_width_cm: f64,
    /// Paper behind the start line, cm.
    pub behind_cm: f64,
    /// Paper beyond the last patch, cm.
    pub end_margin_cm: f64,
    /// Height of the paper, cm.
    pub height_cm: f64,
}

impl Default for PatchStrip {
    fn default() -> Self {
        let mut grays = hpl_core::ground::DEFAULT_PATCH_GRAYS.to_vec();
        grays.reverse();
        PatchStrip {
            grays,
            patch_length_cm: 4.0,
            patch_width_cm: 6.0,
            behind_cm: 1.5,
            end_margin_cm: 1.5,
            height_cm: 12.0,
        }
    }
}

impl PatchStrip {
    /// Where the middle of patch `i` lies along the path, cm from the start line.
    pub fn patch_centre_cm(&self, i: usize) -> f64 {
        GROUND_SENSOR_AHEAD_CM + self.patch_length_cm * i as f64
    }

    /// The paper ahead of the start line, cm.
    pub fn ahead_cm(&self) -> f64 {
        self.patch_centre_cm(self.grays.len().saturating_sub(1))
            + self.patch_length_cm / 2.0
            + self.end_margin_cm
    }

    /// The strip's length along the path, cm.
    pub fn length_cm(&self) -> f64 {
        self.behind_cm + self.ahead_cm()
    }

    fn patch_rect(&self, i: usize) -> Rect {
        let c = self.patch_centre_cm(i);
        Rect {
            x0: c - self.patch_length_cm / 2.0,
            x1: c + self.patch_length_cm / 2.0,
            y0: -self.patch_width_cm / 2.0,
            y1: self.patch_width_cm / 2.0,
        }
    }

    fn paper_rect(&self) -> Rect {
        Rect {
            x0: -self.behind_cm,
            x1: self.ahead_cm(),
            y0: -self.height_cm / 2.0,
            y1: self.height_cm / 2.0,
        }
    }

    /// The grey level printed at (x, y) cm (1 off every patch: the paper).
    pub fn gray_at(&self, x: f64, y: f64) -> f64 {
        (0..self.grays.len())
            .find(|&i| self.patch_rect(i).contains(x, y))
            .map_or(1.0, |i| self.grays[i])
    }

    /// Checks that the strip can work: 2 to 8 patches from white (1) to black (0), darker one
    /// after the other, large enough for a sensor's spot, on the paper.
    ///
    /// # Errors
    /// A sentence saying what does not fit.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.grays.len();
        if !(2..=8).contains(&n) {
            return Err(format!("there must be 2 to 8 patches, not {n}"));
        }
        if self.grays[0] != 1.0 || self.grays[n - 1] != 0.0 {
            return Err("the patches must run from white (grey 1) to black (grey 0)".into());
        }
        if self.grays.windows(2).any(|w| w[1] >= w[0] || w[1].is_nan()) {
            return Err("each patch must be darker than the one before".into());
        }
        if !(self.patch_length_cm >= 3.0 && self.patch_length_cm <= 10.0) {
            return Err(format!(
                "patch_length_cm must be within 3..=10 (a sensor reads a spot 1 cm across), not {}",
                self.patch_length_cm
            ));
        }
        if !(self.patch_width_cm >= 2.0 * (GROUND_SENSOR_SIDE_CM + 1.5)
            && self.patch_width_cm + 2.0 <= self.height_cm)
        {
            return Err(format!(
                "patch_width_cm must be within {:.1}..={} (both sensors and a margin; 1 cm of paper beside)",
                2.0 * (GROUND_SENSOR_SIDE_CM + 1.5),
                self.height_cm - 2.0
            ));
        }
        if !(self.behind_cm >= 0.5
            && self.end_margin_cm >= 0.5
            && self.height_cm.is_finite()
            && self.length_cm() <= 100.0)
        {
            return Err(
                "the paper needs at least 0.5 cm behind the start line and after the last patch"
                    .into(),
            );
        }
        Ok(())
    }

    /// The marks both pictures share: the paper's outline, the start line, the patches.
    fn marks(&self) -> Vec<(Rect, u8)> {
        let p = self.paper_rect();
        let mut marks = vec![
            (
                Rect {
                    x1: p.x0 + LINE_CM,
                    ..p
                },
                GUIDE,
            ),
            (
                Rect {
                    x0: p.x1 - LINE_CM,
                    ..p
                },
                GUIDE,
            ),
            (
                Rect {
                    y1: p.y0 + LINE_CM,
                    ..p
                },
                GUIDE,
            ),
            (
                Rect {
                    y0: p.y1 - LINE_CM,
                    ..p
                },
                GUIDE,
            ),
            (
                Rect {
                    x0: -LINE_CM / 2.0,
                    x1: LINE_CM / 2.0,
                    ..p
                },
                GUIDE,
            ),
        ];
        for (i, &g) in self.grays.iter().enumerate() {
            marks.push((self.patch_rect(i), shade(g)));
        }
        marks
    }

    /// The printable strip as a PNG at `dpi`, true to scale, with the patches' grey levels and
    /// instructions written above and below them (where no sensor passes).
    ///
    /// # Errors
    /// [`CalibrationError::Invalid`] for a strip that does not validate or a `dpi` outside
    /// 30..=1200; [`CalibrationError::Print`] for a picture too large.
    pub fn render_png(&self, dpi: f64) -> Result<Vec<u8>, CalibrationError> {
        self.validate().map_err(CalibrationError::Invalid)?;
        if !(30.0..=1200.0).contains(&dpi) {
            return Err(CalibrationError::Invalid(format!(
                "dpi must be within 30..=1200, not {dpi}"
            )));
        }
        let paper = self.paper_rect();
        let canvas =
            hpl_print::Canvas::at_dpi(paper.x1 - paper.x0, paper.y1 - paper.y0, dpi, Luma([255]))?;
        let mut page = Page { canvas, paper };
        for (rect, s) in self.marks() {
            page.fill(rect, s);
        }
        let left = self.patch_rect(0).x0;
        let mut y = paper.y1 - 0.35;
        page.text(left, y, TITLE_CAPS_CM, "HPL GROUND PATCHES");
        y -= TITLE_CAPS_CM + 0.25;
        page.text(
            left,
            y,
            TEXT_CAPS_CM,
            &format!(
                "PRINT AT 100 % ON THE PRINTER AND PAPER OF THE MAPS: {} × {} CM.",
                cm(self.length_cm()),
                cm(self.height_cm)
            ),
        );
        for (i, &g) in self.grays.iter().enumerate() {
            let r = self.patch_rect(i);
            page.text(
                r.x0 + 0.3,
                r.y0 - 0.3,
                TEXT_CAPS_CM,
                &format!("{:.0} %", (1.0 - g) * 100.0),
            );
        }
        page.text(
            left,
            paper.y0 + 0.35 + TEXT_CAPS_CM,
            TEXT_CAPS_CM,
            "WHEEL AXLE ON THE START LINE (LEFT), CENTRED, FACING THE PATCHES.",
        );
        Ok(page.canvas.to_png()?)
    }

    /// The strip as a playground ground texture on white ground `margin_cm` wide all round, at
    /// `px_per_cm`; row 0 is the top. `print` maps each grey level (1 white) to the grey the
    /// printer puts on the paper: the identity for a perfect printer, a faded one in tests.
    /// The robot starts at [`ground_start_cm`](Self::ground_start_cm) facing +x.
    ///
    /// # Errors
    /// As [`crate::Strip::ground_png`].
    pub fn ground_png(
        &self,
        px_per_cm: f64,
        margin_cm: f64,
        print: impl Fn(f64) -> f64,
    ) -> Result<Vec<u8>, CalibrationError> {
        self.validate().map_err(CalibrationError::Invalid)?;
        if !(2.0..=100.0).contains(&px_per_cm) || !(0.0..=500.0).contains(&margin_cm) {
            return Err(CalibrationError::Invalid(format!(
                "ground texture: px_per_cm must be within 2..=100 and margin_cm within 0..=500, not {px_per_cm} and {margin_cm}"
            )));
        }
        let p = self.paper_rect();
        let (x0, y1) = (p.x0 - margin_cm, p.y1 + margin_cm);
        let (width_cm, height_cm) = self.ground_size_cm(margin_cm);
        hpl_print::check_size(width_cm, height_cm, px_per_cm)?;
        let w = (width_cm * px_per_cm).round().max(1.0);
        let h = (height_cm * px_per_cm).round().max(1.0);
        let marks = self.marks();
        let texture = GrayImage::from_fn(w as u32, h as u32, |col, row| {
            let x = x0 + (f64::from(col) + 0.5) * width_cm / w;
            let y = y1 - (f64::from(row) + 0.5) * height_cm / h;
            let g = f64::from(shade_at(&marks, x, y)) / 255.0;
            Luma([shade(print(g))])
        });
        Ok(hpl_print::png::encode(&texture, Some(px_per_cm * 2.54))?)
    }

    /// Width and height in cm of [`ground_png`](Self::ground_png)'s image.
    pub fn ground_size_cm(&self, margin_cm: f64) -> (f64, f64) {
        (
            self.length_cm() + 2.0 * margin_cm,
            self.height_cm + 2.0 * margin_cm,
        )
    }

    /// Where the robot starts in [`ground_png`](Self::ground_png)'s image, cm from its
    /// bottom-left corner, facing +x.
    pub fn ground_start_cm(&self, margin_cm: f64) -> (f64, f64) {
        (self.behind_cm + margin_cm, self.height_cm / 2.0 + margin_cm)
    }
}

/// A grey level (1 white) as an 8-bit shade.
fn shade(gray: f64) -> u8 {
    (gray.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// How the ground is measured.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundOptions {
    /// Readings per patch and sensor (at least 1); their mean is the patch's reading.
    pub reads: u32,
    /// Time between two readings: more than the sensor's update period (the playground's
    /// 30 ms physics step; a real Thymio's 10 Hz), so that each brings fresh noise.
    pub read_every: Duration,
    /// How long to wait after the robot stops before the first reading.
    pub settle: Duration,
    /// Motor target for the drives from patch to patch (slow: it only has to stop right).
    pub speed_units: i16,
}

impl Default for GroundOptions {
    fn default() -> Self {
        GroundOptions {
            reads: 12,
            read_every: Duration::from_millis(110),
            settle: Duration::from_millis(200),
            speed_units: 100,
        }
    }
}

/// What the ground sensors read on one patch, standing still.
#[derive(Debug, Clone, PartialEq)]
pub struct PatchReading {
    /// The patch's grey level (1 white).
    pub gray: f64,
    /// Mean reading of the left and the right ground sensor.
    pub sensors: [f64; 2],
    /// Standard deviation of one reading, over both sensors.
    pub noise: f64,
}

impl PatchReading {
    /// The mean of both sensors (the energy rule's ground).
    pub fn reading(&self) -> f64 {
        (self.sensors[0] + self.sensors[1]) / 2.0
    }
}

/// The ground readings of one robot on the patch strip.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundCalibration {
    /// One entry per patch, in the strip's order (white to black).
    pub patches: Vec<PatchReading>,
}

impl GroundCalibration {
    /// The profile's ground response: `(gray, mean of both sensors)` by increasing grey, to
    /// hundredths.
    pub fn response(&self) -> GroundResponse {
        let mut patches: Vec<(f64, f64)> = self
            .patches
            .iter()
            .map(|p| (p.gray, hundredths(p.reading())))
            .collect();
        patches.sort_by(|a, b| a.0.total_cmp(&b.0));
        GroundResponse { patches }
    }

    /// `profile` with these ground readings; everything else is kept.
    pub fn apply(&self, profile: &RobotProfile) -> RobotProfile {
        RobotProfile {
            ground: self.response(),
            ..profile.clone()
        }
    }
}

impl fmt::Display for GroundCalibration {
    /// One line per patch.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "ground readings (standing still):")?;
        for p in &self.patches {
            writeln!(
                f,
                "  {:>3.0} % grey: {:.1} (left {:.1}, right {:.1}, noise ±{:.1})",
                (1.0 - p.gray) * 100.0,
                p.reading(),
                p.sensors[0],
                p.sensors[1],
                p.noise
            )?;
        }
        Ok(())
    }
}

/// The patch readings from the raw samples: `samples[i][s]` holds sensor `s`'s readings on
/// patch `i` of `strip`. Checks that each sensor sees the patches (its readings span at least
/// [`MIN_SPAN`]) and that the readings fall from white to black.
///
/// # Errors
/// [`CalibrationError::GroundFlat`] for a sensor that reads the same everywhere,
/// [`CalibrationError::GroundNotMonotone`] for a patch that reads lighter than a lighter one,
/// [`CalibrationError::Invalid`] for samples that do not match the strip.
pub fn fit_ground(
    strip: &PatchStrip,
    samples: &[[Vec<i16>; 2]],
) -> Result<GroundCalibration, CalibrationError> {
    if samples.len() != strip.grays.len() || samples.iter().flatten().any(Vec::is_empty) {
        return Err(CalibrationError::Invalid(format!(
            "{} patches need readings of both sensors on each, got {} patches",
            strip.grays.len(),
            samples.len()
        )));
    }
    let mean = |v: &[i16]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
    let patches: Vec<PatchReading> = samples
        .iter()
        .zip(&strip.grays)
        .map(|(s, &gray)| {
            let sensors = [mean(&s[0]), mean(&s[1])];
            let (sq, n) = s
                .iter()
                .zip(sensors)
                .flat_map(|(v, m)| v.iter().map(move |&x| (f64::from(x) - m).powi(2)))
                .fold((0.0, 0usize), |(a, n), d| (a + d, n + 1));
            PatchReading {
                gray,
                sensors,
                noise: (sq / n as f64).sqrt(),
            }
        })
        .collect();
    for (s, name) in [(0, "left"), (1, "right")] {
        let (lo, hi) = patches.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            (lo.min(p.sensors[s]), hi.max(p.sensors[s]))
        });
        if hi - lo < MIN_SPAN {
            return Err(CalibrationError::GroundFlat {
                sensor: name,
                reading: (lo + hi) / 2.0,
            });
        }
    }
    for w in patches.windows(2) {
        if w[1].reading() >= w[0].reading() {
            return Err(CalibrationError::GroundNotMonotone {
                gray: w[1].gray,
                reading: w[1].reading(),
                lighter_gray: w[0].gray,
                lighter_reading: w[0].reading(),
            });
        }
    }
    let calibration = GroundCalibration { patches };
    calibration
        .response()
        .validate()
        .map_err(CalibrationError::Implausible)?;
    Ok(calibration)
}

/// Measures the ground readings of the robot on `node` on the patch strip: it must stand with
/// its wheel axle on the start line, facing the patches. The drives are planned with
/// `options.prior`'s speed (give the measured one when the speed is calibrated first) and run
/// with `options.run`; the motors are at 0 when this returns, whatever the outcome.
///
/// # Errors
/// [`CalibrationError`]: the robot's errors, cancellation, and [`fit_ground`]'s.
pub fn calibrate_ground(
    node: &mut Node,
    strip: &PatchStrip,
    options: &CalibrationOptions,
    ground: &GroundOptions,
    cancel: &AtomicBool,
    mut progress: impl FnMut(&str),
) -> Result<GroundCalibration, CalibrationError> {
    strip.validate().map_err(CalibrationError::Invalid)?;
    options.validate().map_err(CalibrationError::Invalid)?;
    if ground.reads == 0 || !(20..=500).contains(&ground.speed_units) {
        return Err(CalibrationError::Invalid(
            "ground: reads must be at least 1 and speed_units within 20..=500".into(),
        ));
    }
    let cm_per_tick = f64::from(ground.speed_units) * options.prior.mm_per_s_per_unit
        / 10.0
        / options.prior.tick_hz;
    let ticks = options.whole_ticks(strip.patch_length_cm / cm_per_tick)?;
    let runner = StepRunner::upload(node, options.run_options())?;
    let mut samples = Vec::new();
    for (i, &gray) in strip.grays.iter().enumerate() {
        if i > 0 {
            if cancel.load(Ordering::SeqCst) {
                return Err(CalibrationError::Cancelled);
            }
            let table = [Segment {
                left: ground.speed_units,
                right: ground.speed_units,
                ticks,
            }];
            let report = runner.run(node, &table, cancel, |_| {})?;
            match report.outcome {
                Outcome::Finished => {}
                Outcome::Cancelled => return Err(CalibrationError::Cancelled),
                outcome => {
                    return Err(CalibrationError::GroundRunEnded {
                        outcome: outcome.describe(),
                    });
                }
            }
        }
        std::thread::sleep(ground.settle);
        let mut reads = [Vec::new(), Vec::new()];
        for k in 0..ground.reads {
            if k > 0 {
                std::thread::sleep(ground.read_every);
            }
            let v = node.get_variable("prox.ground.delta")?;
            if v.len() < 2 {
                return Err(CalibrationError::Invalid(format!(
                    "prox.ground.delta has {} values, not 2",
                    v.len()
                )));
            }
            reads[0].push(v[0]);
            reads[1].push(v[1]);
        }
        let m = |v: &[i16]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
        progress(&format!(
            "{:.0} % grey: left {:.1}, right {:.1}",
            (1.0 - gray) * 100.0,
            m(&reads[0]),
            m(&reads[1])
        ));
        samples.push(reads);
    }
    fit_ground(strip, &samples)
}

#[cfg(test)]
mod tests {
    use super::*;
    use hpl_core::energy::ground_reading;

    /// Samples as a robot reads a strip printed by `print`, with a fixed ±6 spread.
    fn samples(strip: &PatchStrip, print: impl Fn(f64) -> f64) -> Vec<[Vec<i16>; 2]> {
        strip
            .grays
            .iter()
            .map(|&g| {
                let r = ground_reading(print(g));
                let v: Vec<i16> = [-6.0, 6.0, 0.0, 3.0, -3.0]
                    .iter()
                    .map(|d| (r + d).round() as i16)
                    .collect();
                [v.clone(), v]
            })
            .collect()
    }

    #[test]
    fn the_default_strip_fits_a4_landscape_and_each_patch_holds_the_sensors() {
        let s = PatchStrip::default();
        s.validate().unwrap();
        assert!(
            s.length_cm() <= 28.7 && s.height_cm <= 20.0,
            "{}",
            s.length_cm()
        );
        assert_eq!(s.grays, [1.0, 0.75, 0.5, 0.25, 0.0]);
        for (i, &g) in s.grays.iter().enumerate() {
            let c = s.patch_centre_cm(i);
            // Both sensors' 1 cm spots, 1 cm off along the path and 0.8 cm beside: one grey.
            for dx in [-1.0, 0.0, 1.0] {
                for dy in [-0.8, 0.0, 0.8] {
                    for side in [-1.0, 1.0] {
                        for (ex, ey) in [(0.0, 0.0), (0.99, 0.0), (-0.99, 0.0), (0.0, 0.99)] {
                            let (x, y) = (c + dx + ex, side * GROUND_SENSOR_SIDE_CM + dy + ey);
                            assert_eq!(s.gray_at(x, y), g, "patch {i} at {x}, {y}");
                        }
                    }
                }
            }
        }
        // The start line puts the sensors on the first patch's middle.
        assert_eq!(s.patch_centre_cm(0), GROUND_SENSOR_AHEAD_CM);
        let png = s.render_png(100.0).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_luma8();
        assert_eq!(img.width(), (s.length_cm() / 2.54 * 100.0).round() as u32);
        let tex = s.ground_png(10.0, 5.0, |g| g).unwrap();
        let tex = image::load_from_memory(&tex).unwrap().to_luma8();
        let (x, y) = s.ground_start_cm(5.0);
        let px = |xc: f64, yc: f64| {
            tex.get_pixel(
                (xc * 10.0) as u32,
                ((s.ground_size_cm(5.0).1 - yc) * 10.0) as u32,
            )
            .0[0]
        };
        assert_eq!(px(x + s.patch_centre_cm(2), y), 128);
        assert_eq!(px(x + s.patch_centre_cm(4), y + 1.0), 0);
        assert_eq!(px(x + s.patch_centre_cm(0), y), 255);
    }

    #[test]
    fn the_fit_recovers_the_patch_readings() {
        let s = PatchStrip::default();
        let faded = |g: f64| 0.25 + 0.67 * g;
        let c = fit_ground(&s, &samples(&s, faded)).unwrap();
        for p in &c.patches {
            let want = ground_reading(faded(p.gray));
            assert!((p.reading() - want).abs() < 0.6, "{p:?} vs {want}");
            assert!((p.noise - 4.24).abs() < 0.01, "{p:?}");
        }
        let profile = c.apply(&RobotProfile::default());
        profile.validate().unwrap();
        let rule = profile.energy_rule();
        assert_eq!(
            (rule.white, rule.black),
            (
                ground_reading(faded(1.0)).round() as i16,
                ground_reading(faded(0.0)).round() as i16
            )
        );
        assert_eq!(profile.ground.patches[0].0, 0.0);
        assert!(c.to_string().contains("100 % grey"), "{c}");
    }

    #[test]
    fn bad_readings_are_explained() {
        let s = PatchStrip::default();
        // One sensor beside the strip, on white paper all along.
        let mut off = samples(&s, |g| g);
        for p in &mut off {
            p[1] = vec![930, 940, 935];
        }
        let err = fit_ground(&s, &off).unwrap_err();
        assert!(
            matches!(
                err,
                CalibrationError::GroundFlat {
                    sensor: "right",
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().contains("on the patch strip"), "{err}");
        // Two patches swapped (the strip printed or laid the wrong way round).
        let mut swapped = samples(&s, |g| g);
        swapped.swap(1, 3);
        let err = fit_ground(&s, &swapped).unwrap_err();
        assert!(
            matches!(err, CalibrationError::GroundNotMonotone { gray, .. } if gray == 0.5),
            "{err}"
        );
        assert!(err.to_string().contains("lighter"), "{err}");
        assert!(matches!(
            fit_ground(&s, &samples(&s, |g| g)[..3]),
            Err(CalibrationError::Invalid(_))
        ));
    }

    #[test]
    fn bad_strips_are_refused() {
        let unordered = PatchStrip {
            grays: vec![1.0, 0.5, 0.6, 0.0],
            ..PatchStrip::default()
        };
        assert!(unordered.validate().unwrap_err().contains("darker"));
        let grey_start = PatchStrip {
            grays: vec![0.9, 0.0],
            ..PatchStrip::default()
        };
        assert!(grey_start.validate().unwrap_err().contains("white"));
        let narrow = PatchStrip {
            patch_width_cm: 3.0,
            ..PatchStrip::default()
        };
        assert!(narrow.validate().unwrap_err().contains("patch_width_cm"));
        let short = PatchStrip {
            patch_length_cm: 2.0,
            ..PatchStrip::default()
        };
        assert!(short.validate().unwrap_err().contains("patch_length_cm"));
        assert!(short.render_png(300.0).is_err());
    }
}
