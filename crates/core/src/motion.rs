//! Motion primitives: what each symbol makes the wheels do, and where that takes the robot.
//!
//! This is the one definition of motion that both the robot (which executes [`Segment`]s as a
//! step table, timed by its own 100 Hz `motor` event) and the simulator use.
//!
//! - [`ideal_motion`] is the geometry children are taught (symbols.md): 11 cm straight, 45° on
//!   the spot, quarter circles of radius 11 cm ending 11 cm ahead and 11 cm to the side.
//! - [`segment_for`] turns a symbol into wheel speeds and a duration. The duration is a whole
//!   multiple of [`RobotProfile::tick_multiple`] ticks near what the cruise speed needs, and the
//!   speeds are then searched among integers so that the motion comes out as close as possible
//!   to the ideal one (a 45° turn at ±200 would need 55.6 ticks; 57 ticks at ±195 give 44.99°).
//!   Rounding speeds to integers is the robot's limit, not ours: the search keeps the error of
//!   every primitive under 0.3 mm and 0.1° on the default profile (tested).
//! - [`advance`] integrates differential-drive kinematics exactly over one segment, which is
//!   what the simulator predicts and what the robot tests compare the playground against.
//!
//! Poses are in centimetres and radians, counter-clockwise, 0 = +x, as in the Aseba playground.

use crate::profile::RobotProfile;
use crate::symbol::Symbol;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// The Thymio's largest motor target.
pub const MAX_MOTOR_UNITS: i32 = 500;

/// A robot pose: position in cm, heading in radians (counter-clockwise, 0 = +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// x in cm.
    pub x: f64,
    /// y in cm.
    pub y: f64,
    /// Heading in radians.
    pub theta: f64,
}

impl Pose {
    /// A pose from cm and degrees.
    pub fn new_deg(x: f64, y: f64, theta_deg: f64) -> Pose {
        Pose {
            x,
            y,
            theta: theta_deg.to_radians(),
        }
    }

    /// The heading in degrees, normalised to (−180, 180].
    pub fn theta_deg(&self) -> f64 {
        normalise_angle(self.theta).to_degrees()
    }

    /// Distance in cm between the two positions.
    pub fn distance(&self, other: &Pose) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }

    /// The smallest absolute heading difference, in degrees.
    pub fn heading_error_deg(&self, other: &Pose) -> f64 {
        normalise_angle(self.theta - other.theta).abs().to_degrees()
    }

    /// A point given in the robot's own frame (`ahead` cm forward, `left` cm to the left),
    /// in world coordinates.
    pub fn point_in_frame(&self, ahead: f64, left: f64) -> (f64, f64) {
        let (s, c) = self.theta.sin_cos();
        (self.x + ahead * c - left * s, self.y + ahead * s + left * c)
    }
}

/// An angle in radians, normalised to (−π, π].
pub fn normalise_angle(a: f64) -> f64 {
    let mut a = a.rem_euclid(2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    }
    a
}

/// One entry of a step table: both motor targets for a number of `motor` ticks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Segment {
    /// `motor.left.target`.
    pub left: i16,
    /// `motor.right.target`.
    pub right: i16,
    /// Duration in ticks of the 100 Hz `motor` event.
    pub ticks: u16,
}

/// The motion the symbol stands for, from `pose`, on a perfect robot.
pub fn ideal_motion(pose: Pose, symbol: Symbol, profile: &RobotProfile) -> Pose {
    let turn = profile.rotation_deg.to_radians();
    let r = profile.arc_radius_cm;
    let step = profile.step_cm;
    let moved = |ahead: f64, left: f64, dtheta: f64| {
        let (x, y) = pose.point_in_frame(ahead, left);
        Pose {
            x,
            y,
            theta: normalise_angle(pose.theta + dtheta),
        }
    };
    match symbol {
        Symbol::Up => moved(step, 0.0, 0.0),
        Symbol::Down => moved(-step, 0.0, 0.0),
        Symbol::RotateLeft => moved(0.0, 0.0, turn),
        Symbol::RotateRight => moved(0.0, 0.0, -turn),
        Symbol::ForwardLeft => moved(r, r, FRAC_PI_2),
        Symbol::ForwardRight => moved(r, -r, -FRAC_PI_2),
    }
}

/// Where one segment takes the robot from `pose`: exact differential-drive kinematics with
/// constant wheel speeds for `ticks / tick_hz` seconds.
pub fn advance(pose: Pose, segment: Segment, profile: &RobotProfile) -> Pose {
    let t = profile.seconds(u32::from(segment.ticks));
    let vl = profile.cm_per_s(f64::from(segment.left));
    let vr = profile.cm_per_s(f64::from(segment.right));
    let v = (vl + vr) / 2.0;
    let omega = (vr - vl) / profile.wheel_base_cm;
    let dtheta = omega * t;
    let (x, y) = if dtheta.abs() < 1e-9 {
        pose.point_in_frame(v * t, 0.0)
    } else {
        // Arc of radius v / omega around the centre to the robot's left.
        let radius = v / omega;
        pose.point_in_frame(radius * dtheta.sin(), radius * (1.0 - dtheta.cos()))
    };
    Pose {
        x,
        y,
        theta: normalise_angle(pose.theta + dtheta),
    }
}

/// How far a reached pose is from the wanted one, in one number: cm of position plus the
/// heading error weighted by the step length (1° ≈ 0.19 cm on the default profile).
fn pose_cost(got: &Pose, want: &Pose, profile: &RobotProfile) -> f64 {
    got.distance(want) + got.heading_error_deg(want).to_radians() * profile.step_cm
}

/// The wheel speeds and duration that carry out `symbol` on this robot.
///
/// The profile is assumed valid ([`RobotProfile::validate`]).
pub fn segment_for(symbol: Symbol, profile: &RobotProfile) -> Segment {
    let origin = Pose::default();
    let want = ideal_motion(origin, symbol, profile);
    let cruise = f64::from(profile.cruise_speed_units);
    let b = profile.wheel_base_cm;
    // Wheel paths (left, right) in cm of the ideal motion.
    let (left_cm, right_cm) = match symbol {
        Symbol::Up => (profile.step_cm, profile.step_cm),
        Symbol::Down => (-profile.step_cm, -profile.step_cm),
        Symbol::RotateLeft | Symbol::RotateRight => {
            let wheel = profile.rotation_deg.to_radians() * b / 2.0;
            if symbol == Symbol::RotateLeft {
                (-wheel, wheel)
            } else {
                (wheel, -wheel)
            }
        }
        Symbol::ForwardLeft | Symbol::ForwardRight => {
            let outer = FRAC_PI_2 * (profile.arc_radius_cm + b / 2.0);
            let inner = FRAC_PI_2 * (profile.arc_radius_cm - b / 2.0);
            if symbol == Symbol::ForwardLeft {
                (inner, outer)
            } else {
                (outer, inner)
            }
        }
    };
    let fastest_cm = left_cm.abs().max(right_cm.abs());
    let nominal_ticks = fastest_cm / profile.cm_per_s(cruise) * profile.tick_hz;
    let m = f64::from(profile.tick_multiple);
    let centre = (nominal_ticks / m).round().max(1.0);
    let mut best: Option<(f64, Segment)> = None;
    // Durations within about ±12 % of the nominal one, whole physics steps only.
    let spread = (centre * 0.12).ceil().max(1.0) as i64;
    for k in -spread..=spread {
        let steps = centre + k as f64;
        if steps < 1.0 {
            continue;
        }
        let ticks = steps * m;
        if ticks > f64::from(u16::MAX) {
            continue;
        }
        let seconds = ticks / profile.tick_hz;
        let exact_left = left_cm / seconds / profile.cm_per_s(1.0);
        let exact_right = right_cm / seconds / profile.cm_per_s(1.0);
        for dl in [-1.0, 0.0, 1.0] {
            for dr in [-1.0, 0.0, 1.0] {
                let l = exact_left.round() + dl;
                let r = exact_right.round() + dr;
                if l.abs() > f64::from(MAX_MOTOR_UNITS) || r.abs() > f64::from(MAX_MOTOR_UNITS) {
                    continue;
                }
                let segment = Segment {
                    left: l as i16,
                    right: r as i16,
                    ticks: ticks as u16,
                };
                // The pose error, plus 0.01 mm per tick away from the cruise-speed duration, so
                // that of two nearly exact choices the one nearer the cruise speed wins.
                let cost = pose_cost(&advance(origin, segment, profile), &want, profile)
                    + 0.001 * (ticks - nominal_ticks).abs();
                let better = match &best {
                    None => true,
                    Some((c, _)) => cost < *c,
                };
                if better {
                    best = Some((cost, segment));
                }
            }
        }
    }
    best.map(|(_, s)| s).unwrap_or(Segment {
        left: 0,
        right: 0,
        ticks: 0,
    })
}

/// The step table for a sequence of symbols.
pub fn segments(symbols: &[Symbol], profile: &RobotProfile) -> Vec<Segment> {
    symbols.iter().map(|&s| segment_for(s, profile)).collect()
}

/// The poses after each symbol, ideal geometry, starting at `start`.
pub fn ideal_path(start: Pose, symbols: &[Symbol], profile: &RobotProfile) -> Vec<Pose> {
    symbols
        .iter()
        .scan(start, |pose, &s| {
            *pose = ideal_motion(*pose, s, profile);
            Some(*pose)
        })
        .collect()
}

/// The poses after each segment, by the kinematics of [`advance`], starting at `start`.
pub fn predicted_path(start: Pose, segments: &[Segment], profile: &RobotProfile) -> Vec<Pose> {
    segments
        .iter()
        .scan(start, |pose, &s| {
            *pose = advance(*pose, s, profile);
            Some(*pose)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn ideal_motions_follow_symbols_md() {
        let p = RobotProfile::default();
        let o = Pose::default();
        let up = ideal_motion(o, Symbol::Up, &p);
        assert!(close(up.x, 11.0, 1e-9) && close(up.y, 0.0, 1e-9));
        let down = ideal_motion(o, Symbol::Down, &p);
        assert!(close(down.x, -11.0, 1e-9) && close(down.theta, 0.0, 1e-9));
        // Arc right: 11 ahead, 11 to the right (−y when facing +x), facing right (−90°).
        let fr = ideal_motion(o, Symbol::ForwardRight, &p);
        assert!(close(fr.x, 11.0, 1e-9) && close(fr.y, -11.0, 1e-9));
        assert!(close(fr.theta_deg(), -90.0, 1e-9));
        let fl = ideal_motion(o, Symbol::ForwardLeft, &p);
        assert!(close(fl.y, 11.0, 1e-9) && close(fl.theta_deg(), 90.0, 1e-9));
        assert!(close(
            ideal_motion(o, Symbol::RotateRight, &p).theta_deg(),
            -45.0,
            1e-9
        ));
        assert!(close(
            ideal_motion(o, Symbol::RotateLeft, &p).theta_deg(),
            45.0,
            1e-9
        ));
        // Facing +y, up goes +y.
        let north = Pose::new_deg(0.0, 0.0, 90.0);
        let up = ideal_motion(north, Symbol::Up, &p);
        assert!(close(up.x, 0.0, 1e-9) && close(up.y, 11.0, 1e-9));
    }

    #[test]
    fn every_primitive_lands_within_a_third_of_a_millimetre() {
        let p = RobotProfile::default();
        for s in Symbol::ALL {
            let seg = segment_for(s, &p);
            assert_eq!(u32::from(seg.ticks) % p.tick_multiple, 0, "{s:?} {seg:?}");
            let got = advance(Pose::default(), seg, &p);
            let want = ideal_motion(Pose::default(), s, &p);
            assert!(got.distance(&want) < 0.03, "{s:?} {seg:?} {got:?} {want:?}");
            assert!(got.heading_error_deg(&want) < 0.1, "{s:?} {seg:?} {got:?}");
            // The faster wheel stays near the cruise speed.
            let fastest = seg.left.abs().max(seg.right.abs());
            assert!((170..=230).contains(&fastest), "{s:?} {seg:?}");
        }
    }

    #[test]
    fn primitives_mirror_each_other() {
        let p = RobotProfile::default();
        let fr = segment_for(Symbol::ForwardRight, &p);
        let fl = segment_for(Symbol::ForwardLeft, &p);
        assert_eq!((fr.left, fr.right, fr.ticks), (fl.right, fl.left, fl.ticks));
        let rr = segment_for(Symbol::RotateRight, &p);
        let rl = segment_for(Symbol::RotateLeft, &p);
        assert_eq!(
            (rr.left, rr.right, rr.ticks),
            (-rl.left, -rl.right, rl.ticks)
        );
        let up = segment_for(Symbol::Up, &p);
        let down = segment_for(Symbol::Down, &p);
        assert_eq!((up.left, up.ticks), (-down.left, down.ticks));
        // Right turns are clockwise: the left wheel drives forward.
        assert!(rr.left > 0 && rr.right < 0);
    }

    #[test]
    fn a_slower_robot_gets_longer_or_faster_segments() {
        let fast = RobotProfile::default();
        let slow = RobotProfile {
            mm_per_s_per_unit: 0.25,
            ..RobotProfile::default()
        };
        let a = segment_for(Symbol::Up, &fast);
        let b = segment_for(Symbol::Up, &slow);
        assert!(f64::from(b.ticks) * f64::from(b.left) > f64::from(a.ticks) * f64::from(a.left));
        let got = advance(Pose::default(), b, &slow);
        assert!(close(got.x, 11.0, 0.03));
    }

    #[test]
    fn advance_matches_step_by_step_integration() {
        let p = RobotProfile::default();
        let seg = Segment {
            left: 120,
            right: 230,
            ticks: 150,
        };
        let exact = advance(Pose::new_deg(3.0, -2.0, 30.0), seg, &p);
        // Euler integration in 10 000 small steps.
        let (mut x, mut y, mut th) = (3.0f64, -2.0f64, 30f64.to_radians());
        let n = 10_000;
        let dt = p.seconds(150) / n as f64;
        let (vl, vr) = (p.cm_per_s(120.0), p.cm_per_s(230.0));
        for _ in 0..n {
            let v = (vl + vr) / 2.0;
            let w = (vr - vl) / p.wheel_base_cm;
            x += v * (th + w * dt / 2.0).cos() * dt;
            y += v * (th + w * dt / 2.0).sin() * dt;
            th += w * dt;
        }
        assert!(
            close(exact.x, x, 1e-4) && close(exact.y, y, 1e-4),
            "{exact:?}"
        );
        assert!(close(exact.theta, normalise_angle(th), 1e-9));
    }

    #[test]
    fn paths_compose() {
        let p = RobotProfile::default();
        let program = [
            Symbol::Up,
            Symbol::ForwardRight,
            Symbol::RotateLeft,
            Symbol::RotateLeft,
            Symbol::Down,
        ];
        let ideal = ideal_path(Pose::default(), &program, &p);
        let predicted = predicted_path(Pose::default(), &segments(&program, &p), &p);
        assert_eq!(ideal.len(), 5);
        for (a, b) in ideal.iter().zip(&predicted) {
            assert!(
                a.distance(b) < 0.1 && a.heading_error_deg(b) < 0.3,
                "{a:?} {b:?}"
            );
        }
        let end = ideal[4];
        // up (11,0) → arc right (22,−11) facing −90° → two left turns face 0° → down (11,−11).
        assert!(close(end.x, 11.0, 1e-9) && close(end.y, -11.0, 1e-9));
        assert!(close(end.theta_deg(), 0.0, 1e-9));
    }
}
