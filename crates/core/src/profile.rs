//! The robot profile: the geometry and speed that turn symbols into motion.
//!
//! Defaults follow `shared/reference/symbols.md` and the Aseba Playground calibration: 11 cm
//! steps (the spacing of map locations), 45° rotations, quarter-circle arcs of radius 11 cm,
//! 0.332 mm/s of wheel speed per motor unit and 9.4 cm between the wheels (Enki's Thymio model;
//! a spin at ±100 measured 40.47 °/s, and 2 · 0.0332 / 9.4 rad/s is 40.47 °/s). Real Thymios differ
//! from robot to robot, which is why these are data, not constants: `hpl calibrate` measures
//! `mm_per_s_per_unit` and the effective `wheel_base_cm` (from the turn rate) of one robot.
//!
//! Time on the robot is counted in ticks of the 100 Hz `motor` event. The playground advances
//! its physics once every three ticks (30 ms), so a motion of `n` ticks really lasts
//! `ceil(n / 3)` physics steps; [`RobotProfile::tick_multiple`] makes every motion a whole number
//! of physics steps. On a real robot, where every tick counts, rounding to 30 ms moves a step by
//! at most 1 mm, which the speed search in [`crate::motion`] then cancels.
//!
//! The profile also carries the robot's ground response ([`GroundResponse`]): what its ground
//! sensors read on reference patches printed by the map's printer. The simulator predicts the
//! readings on a map from it, and [`RobotProfile::energy_rule`] takes the energy rule's `white`
//! and `black` readings from it, so that prediction, verdict and the robot's LEDs agree. The
//! default is the playground's sensor model, which gives the rule's 938 and 77.
//!
//! The profile also carries the robot's [`Body`] as seen from above, which decides when the
//! robot is still on a printed map: the simulator, the planner and the task check ask whether
//! the whole body lies on the sheet, not only the point between the wheels.

use crate::energy::EnergyRule;
use crate::ground::GroundResponse;
use crate::motion::Pose;
use serde::{Deserialize, Serialize};

/// The robot's outline seen from above, in its own frame (x ahead, y to the left, origin the
/// middle of the wheel axle): a front arc of radius [`Body::front_radius_cm`] around the origin,
/// cut by the two sides at y = ±[`Body::half_width_cm`], and a straight back at
/// x = −[`Body::back_cm`].
///
/// The defaults are Enki's Thymio II hull (the Aseba playground's): radius 8.0 cm, half width
/// 5.5 cm (the arc spans ±asin(5.5 / 8) ≈ ±43.4°), back corners at (−3.0, ±5.5) cm. The shape
/// is convex, so it lies inside a rectangle exactly when its extent along each axis does, and
/// that extent is reached on the arc or at one of four corners ([`Body::bounds`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Body {
    /// Radius of the front arc around the middle of the wheel axle, cm.
    pub front_radius_cm: f64,
    /// Half the width of the body (the sides' distance from the robot's axis), cm.
    pub half_width_cm: f64,
    /// Distance of the back edge behind the wheel axle, cm.
    pub back_cm: f64,
}

impl Default for Body {
    fn default() -> Self {
        Body {
            front_radius_cm: 8.0,
            half_width_cm: 5.5,
            back_cm: 3.0,
        }
    }
}

/// An axis-aligned box in world coordinates, cm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest x.
    pub min_x: f64,
    /// Smallest y.
    pub min_y: f64,
    /// Largest x.
    pub max_x: f64,
    /// Largest y.
    pub max_y: f64,
}

impl Body {
    /// The largest distance of any point of the body from the middle of the wheel axle, cm:
    /// a robot whose centre is at least this far from every edge of a sheet is on it in any
    /// heading.
    pub fn reach_cm(&self) -> f64 {
        self.front_radius_cm
            .max(self.back_cm.hypot(self.half_width_cm))
    }

    /// x of the points where the front arc meets the sides, cm (ahead of the axle).
    fn shoulder_cm(&self) -> f64 {
        (self.front_radius_cm.powi(2) - self.half_width_cm.powi(2))
            .max(0.0)
            .sqrt()
    }

    /// The smallest axis-aligned box holding the body at `pose`.
    ///
    /// Along a world axis the body reaches farthest either at one of its four corners (the two
    /// shoulders, where the arc meets the sides, and the two back corners) or, when that axis
    /// lies within the arc's span as the robot faces, on the arc itself, at the front radius.
    /// The axis lies within the span when the cosine of its angle to the heading is at least
    /// the cosine of the span's half angle, `shoulder / radius`.
    pub fn bounds(&self, pose: &Pose) -> Bounds {
        let (s, c) = pose.theta.sin_cos();
        self.bounds_at(pose.x, pose.y, s, c)
    }

    /// [`Body::bounds`] at (`x`, `y`) facing the heading whose sine and cosine are `s` and
    /// `c`, for callers that have them at hand (the simulator, tick by tick).
    pub fn bounds_at(&self, x: f64, y: f64, s: f64, c: f64) -> Bounds {
        let (r, hw, e, b) = (
            self.front_radius_cm,
            self.half_width_cm,
            self.shoulder_cm(),
            self.back_cm,
        );
        let cos_span = e / r;
        let corners = [(e, hw), (e, -hw), (-b, hw), (-b, -hw)];
        let (mut min_x, mut max_x, mut min_y, mut max_y) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for (ax, ay) in corners {
            let (dx, dy) = (ax * c - ay * s, ax * s + ay * c);
            min_x = min_x.min(dx);
            max_x = max_x.max(dx);
            min_y = min_y.min(dy);
            max_y = max_y.max(dy);
        }
        if c >= cos_span {
            max_x = max_x.max(r);
        }
        if -c >= cos_span {
            min_x = min_x.min(-r);
        }
        if s >= cos_span {
            max_y = max_y.max(r);
        }
        if -s >= cos_span {
            min_y = min_y.min(-r);
        }
        Bounds {
            min_x: x + min_x,
            min_y: y + min_y,
            max_x: x + max_x,
            max_y: y + max_y,
        }
    }

    /// Checks that the body is a real outline around the wheel axle.
    ///
    /// # Errors
    /// A sentence naming the first field that is out of range.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("body.front_radius_cm", self.front_radius_cm),
            ("body.half_width_cm", self.half_width_cm),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive number, not {v}"));
            }
        }
        if self.half_width_cm > self.front_radius_cm {
            return Err(format!(
                "body.half_width_cm ({}) must not exceed body.front_radius_cm ({})",
                self.half_width_cm, self.front_radius_cm
            ));
        }
        if !(self.back_cm.is_finite() && self.back_cm >= 0.0) {
            return Err(format!(
                "body.back_cm must be a number of at least 0, not {}",
                self.back_cm
            ));
        }
        Ok(())
    }
}

/// Geometry and speed of one robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RobotProfile {
    /// Length of one `up`/`down` step in centimetres.
    pub step_cm: f64,
    /// Angle of one `rotate_*` in degrees.
    pub rotation_deg: f64,
    /// Radius of the `forward_*` quarter arcs in centimetres.
    pub arc_radius_cm: f64,
    /// Distance between the wheels' contact points in centimetres (the effective value, as the
    /// turn rate reveals it).
    pub wheel_base_cm: f64,
    /// Wheel speed in mm/s for one motor unit (`motor.*.target`).
    pub mm_per_s_per_unit: f64,
    /// Motor target used when driving (the faster wheel's speed).
    pub cruise_speed_units: i32,
    /// Frequency of the robot's `motor` event, in Hz.
    pub tick_hz: f64,
    /// Every motion lasts a multiple of this many ticks (3: the playground's 30 ms physics step).
    pub tick_multiple: u32,
    /// The outline seen from above (Enki's Thymio II hull unless given).
    pub body: Body,
    /// The ground sensors' readings on the printed greys (the playground's model unless
    /// given; `hpl calibrate` measures them on the patch strip).
    pub ground: GroundResponse,
}

impl Default for RobotProfile {
    fn default() -> Self {
        RobotProfile {
            step_cm: 11.0,
            rotation_deg: 45.0,
            arc_radius_cm: 11.0,
            wheel_base_cm: 9.4,
            mm_per_s_per_unit: 0.332,
            cruise_speed_units: 200,
            tick_hz: 100.0,
            tick_multiple: 3,
            body: Body::default(),
            ground: GroundResponse::default(),
        }
    }
}

impl RobotProfile {
    /// Wheel speed in cm/s for `units` of motor target.
    pub fn cm_per_s(&self, units: f64) -> f64 {
        units * self.mm_per_s_per_unit / 10.0
    }

    /// The energy rule for this robot: the default constants, with `white` and `black` the
    /// readings of its ground response on white paper and on black ([`EnergyRule::for_profile`]).
    pub fn energy_rule(&self) -> EnergyRule {
        EnergyRule::default().with_ground(&self.ground)
    }

    /// Seconds in `ticks` motor ticks.
    pub fn seconds(&self, ticks: u32) -> f64 {
        f64::from(ticks) / self.tick_hz
    }

    /// Checks that the profile describes a robot that can move: every length, speed and rate
    /// positive and finite, the cruise speed within the Thymio's ±500, a body
    /// ([`Body::validate`]) and a ground response ([`GroundResponse::validate`]).
    ///
    /// # Errors
    /// A sentence naming the first field that is out of range.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("step_cm", self.step_cm),
            ("rotation_deg", self.rotation_deg),
            ("arc_radius_cm", self.arc_radius_cm),
            ("wheel_base_cm", self.wheel_base_cm),
            ("mm_per_s_per_unit", self.mm_per_s_per_unit),
            ("tick_hz", self.tick_hz),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive number, not {v}"));
            }
        }
        if !(20..=500).contains(&self.cruise_speed_units) {
            return Err(format!(
                "cruise_speed_units must be within 20..=500, not {}",
                self.cruise_speed_units
            ));
        }
        if self.arc_radius_cm <= self.wheel_base_cm / 2.0 {
            return Err(format!(
                "arc_radius_cm ({}) must be larger than half the wheel base ({})",
                self.arc_radius_cm,
                self.wheel_base_cm / 2.0
            ));
        }
        if !(1..=10).contains(&self.tick_multiple) {
            return Err(format!(
                "tick_multiple must be within 1..=10, not {}",
                self.tick_multiple
            ));
        }
        self.body.validate()?;
        self.ground.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips_through_json() {
        let p = RobotProfile::default();
        p.validate().unwrap();
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<RobotProfile>(&json).unwrap(), p);
        // Missing fields take the defaults, so a calibration file can hold just two numbers.
        let partial: RobotProfile = serde_json::from_str(r#"{"mm_per_s_per_unit": 0.3}"#).unwrap();
        assert_eq!(partial.mm_per_s_per_unit, 0.3);
        assert_eq!(partial.step_cm, 11.0);
    }

    #[test]
    fn validation_names_the_bad_field() {
        let p = RobotProfile {
            wheel_base_cm: -1.0,
            ..RobotProfile::default()
        };
        assert!(p.validate().unwrap_err().contains("wheel_base_cm"));
        let p = RobotProfile {
            cruise_speed_units: 900,
            ..RobotProfile::default()
        };
        assert!(p.validate().unwrap_err().contains("cruise_speed_units"));
        for body in [
            Body {
                half_width_cm: 9.0,
                ..Body::default()
            },
            Body {
                back_cm: -1.0,
                ..Body::default()
            },
            Body {
                front_radius_cm: f64::NAN,
                ..Body::default()
            },
        ] {
            let p = RobotProfile {
                body,
                ..RobotProfile::default()
            };
            assert!(p.validate().unwrap_err().contains("body."), "{p:?}");
        }
    }

    #[test]
    fn a_profile_without_a_body_gets_the_thymio_hull() {
        let old: RobotProfile =
            serde_json::from_str(r#"{"mm_per_s_per_unit": 0.3, "wheel_base_cm": 9.1}"#).unwrap();
        assert_eq!(old.body, Body::default());
        let part: RobotProfile = serde_json::from_str(r#"{"body": {"back_cm": 4.0}}"#).unwrap();
        assert_eq!(part.body.back_cm, 4.0);
        assert_eq!(part.body.front_radius_cm, 8.0);
        assert!(serde_json::from_str::<RobotProfile>(r#"{"body": {"radius": 4.0}}"#).is_err());
    }

    #[test]
    fn a_profile_without_ground_readings_gets_the_playground_model() {
        // A profile file as `hpl calibrate --out` wrote it before it measured the ground.
        let old: RobotProfile = serde_json::from_str(
            r#"{"step_cm": 11.0, "rotation_deg": 45.0, "arc_radius_cm": 11.0,
                "wheel_base_cm": 9.3, "mm_per_s_per_unit": 0.31, "cruise_speed_units": 200,
                "tick_hz": 100.0, "tick_multiple": 3,
                "body": {"front_radius_cm": 8.0, "half_width_cm": 5.5, "back_cm": 3.0}}"#,
        )
        .unwrap();
        old.validate().unwrap();
        assert_eq!(old.ground, GroundResponse::default());
        assert_eq!(old.energy_rule(), EnergyRule::default());
        // Measured patches travel through JSON and set the rule's readings.
        let measured = RobotProfile {
            ground: GroundResponse {
                patches: vec![(0.0, 195.0), (0.5, 760.0), (1.0, 931.6)],
            },
            ..old
        };
        let json = serde_json::to_string(&measured).unwrap();
        let back: RobotProfile = serde_json::from_str(&json).unwrap();
        assert_eq!(back, measured);
        assert_eq!(
            (back.energy_rule().white, back.energy_rule().black),
            (932, 195)
        );
        let bad = RobotProfile {
            ground: GroundResponse {
                patches: vec![(0.0, 500.0), (1.0, 300.0)],
            },
            ..RobotProfile::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .contains("rise from black to white")
        );
    }

    /// Points spread over the outline: the front arc and the three straight edges.
    fn outline(body: &Body) -> Vec<(f64, f64)> {
        let e = (body.front_radius_cm.powi(2) - body.half_width_cm.powi(2)).sqrt();
        let span = (body.half_width_cm / body.front_radius_cm).asin();
        let n = 2000;
        let mut pts = Vec::new();
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let a = -span + 2.0 * span * t;
            pts.push((
                body.front_radius_cm * a.cos(),
                body.front_radius_cm * a.sin(),
            ));
            let x = -body.back_cm + (e + body.back_cm) * t;
            pts.push((x, body.half_width_cm));
            pts.push((x, -body.half_width_cm));
            pts.push((
                -body.back_cm,
                -body.half_width_cm + 2.0 * body.half_width_cm * t,
            ));
        }
        pts
    }

    #[test]
    fn bounds_are_the_outline_s_extent_in_every_heading() {
        let body = Body::default();
        assert_eq!(body.reach_cm(), 8.0);
        let pts = outline(&body);
        for k in 0..720 {
            let pose = Pose::new_deg(20.0, -7.0, f64::from(k) * 0.5 - 180.0);
            let b = body.bounds(&pose);
            let (mut lo_x, mut hi_x, mut lo_y, mut hi_y) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for &(ax, ay) in &pts {
                let (x, y) = pose.point_in_frame(ax, ay);
                lo_x = lo_x.min(x);
                hi_x = hi_x.max(x);
                lo_y = lo_y.min(y);
                hi_y = hi_y.max(y);
            }
            // The sampled outline lies inside the box and reaches its sides (to the sampling's
            // resolution along the arc).
            let tol = 1e-4;
            assert!(
                lo_x >= b.min_x - 1e-9 && lo_x - b.min_x < tol,
                "{pose:?} {b:?} {lo_x}"
            );
            assert!(
                hi_x <= b.max_x + 1e-9 && b.max_x - hi_x < tol,
                "{pose:?} {b:?} {hi_x}"
            );
            assert!(
                lo_y >= b.min_y - 1e-9 && lo_y - b.min_y < tol,
                "{pose:?} {b:?} {lo_y}"
            );
            assert!(
                hi_y <= b.max_y + 1e-9 && b.max_y - hi_y < tol,
                "{pose:?} {b:?} {hi_y}"
            );
        }
        // Facing +x: 8 cm ahead, 3 cm behind, 5.5 cm to either side.
        let b = body.bounds(&Pose::default());
        assert_eq!((b.min_x, b.max_x, b.min_y, b.max_y), (-3.0, 8.0, -5.5, 5.5));
    }
}
