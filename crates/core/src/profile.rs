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

use serde::{Deserialize, Serialize};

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
        }
    }
}

impl RobotProfile {
    /// Wheel speed in cm/s for `units` of motor target.
    pub fn cm_per_s(&self, units: f64) -> f64 {
        units * self.mm_per_s_per_unit / 10.0
    }

    /// Seconds in `ticks` motor ticks.
    pub fn seconds(&self, ticks: u32) -> f64 {
        f64::from(ticks) / self.tick_hz
    }

    /// Checks that the profile describes a robot that can move: every length, speed and rate
    /// positive and finite, the cruise speed within the Thymio's ±500.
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
        Ok(())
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
    }
}
