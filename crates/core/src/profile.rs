//! The robot profile: the geometry and speed that turn symbols into motion.
//!
//! Defaults follow `shared/reference/symbols.md` and the Aseba Playground calibration: 11 cm
//! steps (the spacing of map locations), 45° rotations, quarter-circle arcs of radius 11 cm, and
//! 0.332 mm/s of wheel speed per motor unit. Real Thymios differ from robot to robot, which is why
//! these are data, not constants.

use serde::{Deserialize, Serialize};

/// Geometry and speed of one robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotProfile {
    /// Length of one `up`/`down` step in centimetres.
    pub step_cm: f64,
    /// Angle of one `rotate_*` in degrees.
    pub rotation_deg: f64,
    /// Radius of the `forward_*` quarter arcs in centimetres.
    pub arc_radius_cm: f64,
    /// Distance between the wheels' contact points in centimetres.
    pub wheel_base_cm: f64,
    /// Wheel speed in mm/s for one motor unit (`motor.*.target`).
    pub mm_per_s_per_unit: f64,
    /// Motor target used when driving.
    pub cruise_speed_units: i32,
}

impl Default for RobotProfile {
    fn default() -> Self {
        RobotProfile {
            step_cm: 11.0,
            rotation_deg: 45.0,
            arc_radius_cm: 11.0,
            wheel_base_cm: 9.35,
            mm_per_s_per_unit: 0.332,
            cruise_speed_units: 200,
        }
    }
}
