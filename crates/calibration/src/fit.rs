//! The fits: what the edge logs of the runs say about the robot. Pure functions of the edges,
//! the strip and the options.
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
//! intervals, from four series (two sensors, two edge kinds) at different phases.
//! The effective wheel base follows from the turn rate and the measured wheel speed:
//! `wheel_base = 2 · v / ω`, which is exactly what [`hpl_core::motion`] needs to turn 45°.

use std::fmt;

use hpl_core::RobotProfile;
use hpl_robot::runner::Edge;

use crate::CalibrationError;
use crate::patches::GroundCalibration;
use crate::protocol::CalibrationOptions;
use crate::strip::{
    GROUND_SENSOR_AHEAD_CM, GROUND_SENSOR_SIDE_CM, MAX_START_OFFSET_CM, MIN_BARS, Strip,
};

/// The largest heading on the strip that is accepted, in degrees.
pub const MAX_HEADING_DEG: f64 = 12.0;

/// Edges in the first ticks of a spin are ignored while the wheels reverse.
pub const SETTLE_TICKS: u32 = 20;

/// Edges in a drive's first ticks reflect where the robot stood, not where it went (the program
/// starts each run with both sensors marked light, and a real Thymio reads its ground sensors
/// every 10 ticks): they are ignored.
const START_TICKS: u32 = 10;

/// Base tolerance of a speed fit's worst residual, in mm (plus the distance of one physics step).
const RESIDUAL_LIMIT_MM: f64 = 8.0;

/// Turn intervals further than this fraction from their median are dropped.
const INTERVAL_TOLERANCE: f64 = 0.10;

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
    /// The readings on the patch strip, when the ground was measured too
    /// ([`crate::calibrate_ground`]).
    pub ground: Option<GroundCalibration>,
}

impl Calibration {
    /// `profile` with the measured speed and wheel base (which together give the turn rate)
    /// and, when measured, the ground readings; everything else is kept.
    pub fn apply(&self, profile: &RobotProfile) -> RobotProfile {
        let profile = RobotProfile {
            mm_per_s_per_unit: self.mm_per_s_per_unit,
            wheel_base_cm: self.wheel_base_cm,
            ..profile.clone()
        };
        match &self.ground {
            Some(g) => g.apply(&profile),
            None => profile,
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
        write!(f, "effective wheel base: {:.2} cm", self.wheel_base_cm)?;
        if let Some(g) = &self.ground {
            write!(f, "\n{}", g.to_string().trim_end())?;
        }
        Ok(())
    }
}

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
pub(crate) struct PassModel {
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
pub(crate) fn fit_forward(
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
pub(crate) fn fit_backward(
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
pub(crate) fn fit_turn(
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
}
