//! What the tests against the playground share: starting it (only where
//! `scripts/sim/run-tests.sh` allows), connecting to it, ground-truth poses as
//! [`motion::Pose`]s, worlds with a ground texture, and the energy the rule predicts on white
//! ground.

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use hpl_core::{EnergyMeter, EnergyRule, Segment, motion};
use hpl_robot::Node;

use crate::playground::{self, Playground, World};

/// How long a test waits for the robot's answers.
pub const TIMEOUT: Duration = Duration::from_secs(5);

/// Starts the playground on `world`; panics unless `HPL_SIM=1` (set by
/// `scripts/sim/run-tests.sh` inside a private network namespace).
pub fn launch(world: &World) -> Playground {
    if std::env::var("HPL_SIM").as_deref() != Ok("1") {
        panic!(
            "the simulator tests need the Aseba playground inside a private network namespace: \
             run `bash scripts/sim/run-tests.sh` (it sets HPL_SIM=1)"
        );
    }
    Playground::start(world).unwrap_or_else(|e| panic!("cannot start the playground: {e}"))
}

/// Connects to the playground's robot through its switch; panics with the playground's log.
pub fn connect(sim: &Playground) -> Node {
    Node::connect(&sim.address(), TIMEOUT).unwrap_or_else(|e| {
        panic!(
            "cannot connect to the playground: {e}\nplayground log:\n{}",
            sim.log("asebaplayground").unwrap_or_default()
        )
    })
}

/// The ground-truth pose as the playground gives it.
pub fn playground_pose(sim: &Playground) -> playground::Pose {
    sim.pose().unwrap_or_else(|e| panic!("pose: {e}"))
}

/// The ground-truth pose, as a [`motion::Pose`].
pub fn pose(sim: &Playground) -> motion::Pose {
    let p = playground_pose(sim);
    motion::Pose {
        x: p.x,
        y: p.y,
        theta: p.angle,
    }
}

/// A [`motion::Pose`] as the playground's pose.
pub fn sim_pose(p: motion::Pose) -> playground::Pose {
    playground::Pose {
        x: p.x,
        y: p.y,
        angle: p.theta,
    }
}

/// A world of `width × height` cm with the robot at `start`, on `ground_png` (white if `None`).
pub fn world(width: f64, height: f64, start: motion::Pose, ground_png: Option<Vec<u8>>) -> World {
    World {
        width,
        height,
        robot: sim_pose(start),
        ground_png,
    }
}

/// A PNG of `width_cm × height_cm` at 5 px/cm, black where `dark(x_cm, y_cm)` (y up).
pub fn ground(width_cm: u32, height_cm: u32, dark: impl Fn(f64, f64) -> bool) -> Vec<u8> {
    const PX: u32 = 5;
    let (w, h) = (width_cm * PX, height_cm * PX);
    let img = image::GrayImage::from_fn(w, h, |x, y| {
        let xc = (f64::from(x) + 0.5) / f64::from(PX);
        let yc = f64::from(height_cm) - (f64::from(y) + 0.5) / f64::from(PX);
        image::Luma([if dark(xc, yc) { 0 } else { 255 }])
    });
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("encoding a PNG into memory does not fail");
    png
}

/// A cancel flag that is never set.
pub fn never() -> AtomicBool {
    AtomicBool::new(false)
}

/// The energy the rule predicts for a whole table on white ground.
pub fn predicted_on_white(rule: &EnergyRule, segments: &[Segment]) -> EnergyMeter {
    let mut meter = EnergyMeter::new(rule.clone());
    for s in segments {
        for _ in 0..s.ticks {
            meter.tick(s.left, s.right, [rule.white, rule.white]);
        }
    }
    meter
}
