//! What the tests against the playground share: starting it (only where
//! `scripts/sim/run-tests.sh` allows), connecting to it, ground-truth poses as
//! [`motion::Pose`]s, worlds with a ground texture, where a program ends by the ideal geometry,
//! the energy the rule predicts on white ground, and the check that the robot is left stopped.

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use hpl_core::{EnergyMeter, EnergyRule, RobotProfile, Segment, Symbol, motion};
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
    motion_pose(playground_pose(sim))
}

/// The playground's pose as a [`motion::Pose`].
pub fn motion_pose(p: playground::Pose) -> motion::Pose {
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
        more_robots: Vec::new(),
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

/// How far the ideal path of a program keeps from the world's walls in [`ideal_end`]: more than
/// the robot's reach from its centre, so that no wall touches it on the way.
pub const WALL_CLEARANCE_CM: f64 = 15.0;

/// Where `symbols` end by the ideal geometry from the robot's start in `world`, after checking
/// that the whole ideal path keeps [`WALL_CLEARANCE_CM`] from the walls.
pub fn ideal_end(world: &World, symbols: &[Symbol], profile: &RobotProfile) -> motion::Pose {
    let path = motion::ideal_path(motion_pose(world.robot), symbols, profile);
    let inside = |v: f64, size: f64| (WALL_CLEARANCE_CM..size - WALL_CLEARANCE_CM).contains(&v);
    for p in &path {
        assert!(
            inside(p.x, world.width) && inside(p.y, world.height),
            "the ideal path comes within {WALL_CLEARANCE_CM} cm of a wall: {p:?}"
        );
    }
    *path.last().expect("the ideal path begins at the start")
}

/// How far `got` is from where `symbols` end by the ideal geometry from `start`: cm, and the
/// heading error in degrees (0..=180).
pub fn off_ideal(
    start: playground::Pose,
    symbols: &[Symbol],
    profile: &RobotProfile,
    got: playground::Pose,
) -> (f64, f64) {
    let want = *motion::ideal_path(motion_pose(start), symbols, profile)
        .last()
        .expect("the ideal path begins at the start");
    let got = motion_pose(got);
    (got.distance(&want), got.heading_error_deg(&want).abs())
}

/// Robot `i`'s ground-truth pose; panics if the playground does not answer.
pub fn pose_of(sim: &Playground, i: usize) -> playground::Pose {
    sim.pose_of(i)
        .unwrap_or_else(|e| panic!("pose of robot {i}: {e}"))
}

/// Waits (at most 15 s) until robot `i` has moved `cm` from where it is now.
pub fn wait_until_moved(sim: &Playground, i: usize, cm: f64) {
    let start = pose_of(sim, i);
    let deadline = Instant::now() + Duration::from_secs(15);
    while pose_of(sim, i).distance(&start) < cm {
        assert!(Instant::now() < deadline, "robot {i} never moved");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// How long after `since` each robot of `robots` last moved, polling them together until all
/// have been still for 300 ms (at most 8 s).
pub fn times_until_still(sim: &Playground, robots: &[usize], since: Instant) -> Vec<Duration> {
    let mut last: Vec<playground::Pose> = robots.iter().map(|&i| pose_of(sim, i)).collect();
    let mut moved = vec![Instant::now(); robots.len()];
    let deadline = Instant::now() + Duration::from_secs(8);
    while moved
        .iter()
        .any(|t| t.elapsed() < Duration::from_millis(300))
    {
        assert!(Instant::now() < deadline, "a robot keeps moving");
        std::thread::sleep(Duration::from_millis(10));
        for (k, &i) in robots.iter().enumerate() {
            let p = pose_of(sim, i);
            if p.distance(&last[k]) > 0.002 || (p.angle - last[k].angle).abs() > 1e-4 {
                moved[k] = Instant::now();
            }
            last[k] = p;
        }
    }
    moved
        .iter()
        .map(|t| t.saturating_duration_since(since))
        .collect()
}

/// [`times_until_still`] for robot `i` alone.
pub fn time_until_still(sim: &Playground, i: usize, since: Instant) -> Duration {
    times_until_still(sim, &[i], since)[0]
}

/// A pose as `(x, y, θ°)`, for the figures the tests print.
pub fn pose_text(p: &motion::Pose) -> String {
    format!("({:.2}, {:.2}, {:.1}°)", p.x, p.y, p.theta_deg())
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

/// Asserts that `used`, the energy a run on white ground used, is within 2 % of what `predicted`
/// says (the playground's white reads close to the rule's `white`, not exactly it).
pub fn assert_energy_as_predicted(used: i32, predicted: &EnergyMeter) {
    let predicted = f64::from(predicted.used());
    assert!(
        (f64::from(used) - predicted).abs() <= predicted * 0.02,
        "energy used {used} vs predicted {predicted}"
    );
}

/// Asserts that both motor targets are 0 and that the robot moves less than 0.5 mm over the
/// next 0.3 s.
pub fn assert_stopped(node: &mut Node, sim: &Playground) {
    assert_eq!(node.get_variable("motor.left.target").unwrap(), [0]);
    assert_eq!(node.get_variable("motor.right.target").unwrap(), [0]);
    let a = playground_pose(sim);
    std::thread::sleep(Duration::from_millis(300));
    let b = playground_pose(sim);
    assert!(a.distance(&b) < 0.05, "still moving: {a:?} → {b:?}");
}
