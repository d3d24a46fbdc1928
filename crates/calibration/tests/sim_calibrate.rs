//! `hpl calibrate` against the real Aseba playground: the calibration strip as the ground
//! texture (the same drawing as the printed one, [`Strip::ground_png`]), the robot at the
//! strip's start, the whole measurement through [`hpl_calibration::calibrate`].
//!
//! The playground's own figures (shared/reference/aseba/README.md, measured from the
//! ground-truth pose): 0.331–0.332 mm/s per motor unit, 0.4045–0.4047 °/s per unit when
//! spinning, a wheel base of 9.4 cm. The calibration sees nothing but its ground-sensor edges;
//! it must land within 2 % of those.
//!
//! Like `tests/sim.rs`, these are `#[ignore]`d and run by `scripts/sim/run-tests.sh` inside a
//! private network namespace. Measured figures are printed (`--nocapture`).

#![cfg(target_os = "linux")]

use hpl_calibration::{Calibration, CalibrationError, CalibrationOptions, Pass, Strip};
use hpl_core::RobotProfile;
use hpl_robot_testkit::{Pose, World};

use hpl_robot_testkit::helpers::{self, assert_stopped, connect, launch, never};

/// White ground around the strip, so that the arena's walls stay clear of the robot.
const MARGIN_CM: f64 = 10.0;
/// Texture resolution: 0.5 mm pixels, well below the sensors' 1 cm footprint.
const PX_PER_CM: f64 = 20.0;

/// The playground's wheel speed per motor unit (16.6 cm/s at 500).
const SIM_MM_PER_S_PER_UNIT: f64 = 0.332;
/// The playground's spin rate per motor unit (40.47 °/s at ±100, 80.91 °/s at ±200).
const SIM_DEG_PER_S_PER_UNIT: f64 = 0.4047;
/// Enki's Thymio: 9.4 cm between the wheels.
const SIM_WHEEL_BASE_CM: f64 = 9.4;

/// A world whose ground is the strip, with the robot `ahead_cm` past the start line, `left_cm`
/// left of the centre line, turned `heading_deg` counter-clockwise.
fn strip_world(strip: &Strip, ahead_cm: f64, left_cm: f64, heading_deg: f64) -> World {
    let (width, height) = strip.ground_size_cm(MARGIN_CM);
    let (x, y) = strip.ground_start_cm(MARGIN_CM);
    World {
        width,
        height,
        robot: Pose {
            x: x + ahead_cm,
            y: y + left_cm,
            angle: heading_deg.to_radians(),
        },
        more_robots: Vec::new(),
        ground_png: Some(
            strip
                .ground_png(PX_PER_CM, MARGIN_CM)
                .unwrap_or_else(|e| panic!("ground texture: {e}")),
        ),
    }
}

fn percent_off(got: f64, want: f64) -> f64 {
    (got / want - 1.0) * 100.0
}

/// Prints the calibration next to the playground's figures and checks it within 2 %.
fn check(c: &Calibration, what: &str) {
    let speed = percent_off(c.mm_per_s_per_unit, SIM_MM_PER_S_PER_UNIT);
    let turn = percent_off(c.deg_per_s_per_unit, SIM_DEG_PER_S_PER_UNIT);
    let base = percent_off(c.wheel_base_cm, SIM_WHEEL_BASE_CM);
    println!(
        "{what}:\n{c}\n=> {:.4} mm/s per unit ({speed:+.2} % from {SIM_MM_PER_S_PER_UNIT}), \
         {:.4} °/s per unit ({turn:+.2} % from {SIM_DEG_PER_S_PER_UNIT}), wheel base {:.3} cm \
         ({base:+.2} % from {SIM_WHEEL_BASE_CM}); {} edges used",
        c.mm_per_s_per_unit,
        c.deg_per_s_per_unit,
        c.wheel_base_cm,
        c.edges_used()
    );
    assert!(speed.abs() < 2.0, "speed {speed:+.2} % off");
    assert!(turn.abs() < 2.0, "turn rate {turn:+.2} % off");
    assert!(base.abs() < 2.0, "wheel base {base:+.2} % off");
    let profile = c.apply(&RobotProfile::default());
    profile.validate().unwrap();
    assert_eq!(profile.mm_per_s_per_unit, c.mm_per_s_per_unit);
    assert_eq!(profile.wheel_base_cm, c.wheel_base_cm);
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn calibration_on_the_strip_measures_the_playgrounds_speed_and_turn_rate() {
    let strip = Strip::default();
    let world = strip_world(&strip, 0.0, 0.0, 0.0);
    let start = world.robot;
    let sim = launch(&world);
    let mut node = connect(&sim);
    let options = CalibrationOptions::default();
    let c = hpl_calibration::calibrate(&mut node, &strip, &options, &never(), |m| {
        println!("  calibrate: {m}")
    })
    .unwrap_or_else(|e| panic!("calibration failed: {e}"));
    check(&c, "robot on the start line");
    assert_eq!(c.passes.len(), 4);
    assert!(c.passes.iter().all(|p| p.bars >= 5), "{c}");
    assert!(c.passes[0].start_cm.abs() < 0.5, "{c}");
    assert!(c.passes[0].heading_deg.abs() < 1.5, "{c}");
    let (l, r) = (c.left.as_ref().unwrap(), c.right.as_ref().unwrap());
    assert!(l.intervals >= 4 && r.intervals >= 4, "{c}");
    assert_stopped(&mut node, &sim);
    // Forward and back twice, then a spin each way: the robot ends near where it started.
    let end = sim.pose().unwrap();
    println!(
        "ended at ({:.2}, {:.2}, {:.1}°), {:.2} cm from the start",
        end.x,
        end.y,
        end.angle.to_degrees(),
        end.distance(&start)
    );
    assert!(end.distance(&start) < 1.5, "{end:?}");
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn a_robot_placed_a_little_off_still_calibrates() {
    // 5 mm ahead of the line, 6 mm right of the centre, turned 3° left; one round, shorter spins.
    let strip = Strip::default();
    let world = strip_world(&strip, 0.5, -0.6, 3.0);
    let sim = launch(&world);
    let mut node = connect(&sim);
    let options = CalibrationOptions {
        drive_rounds: 1,
        spin_turns: 2.5,
        ..CalibrationOptions::default()
    };
    let c = hpl_calibration::calibrate(&mut node, &strip, &options, &never(), |_| {})
        .unwrap_or_else(|e| panic!("calibration failed: {e}"));
    check(&c, "robot placed 5 mm ahead, 6 mm right, 3° left");
    let forward = &c.passes[0];
    assert!((forward.heading_deg - 3.0).abs() < 1.5, "{c}");
    assert!((forward.start_cm - 0.5).abs() < 0.5, "{c}");
    assert_stopped(&mut node, &sim);
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn a_robot_beside_the_strip_is_told_so_and_left_stopped() {
    // 7.5 cm left of the centre line: the sensors pass above the bars.
    let strip = Strip::default();
    let sim = launch(&strip_world(&strip, 0.0, 7.5, 0.0));
    let mut node = connect(&sim);
    let err = hpl_calibration::calibrate(
        &mut node,
        &strip,
        &CalibrationOptions::default(),
        &never(),
        |_| {},
    )
    .unwrap_err();
    println!("robot beside the strip: {err}");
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
    assert_stopped(&mut node, &sim);
}

/// A weak printer: grey level `g` (1 white, 0 black) comes out as `0.25 + 0.67 g`, so black
/// prints as 25 % grey and white paper reads as 92 %.
fn faded(g: f64) -> f64 {
    0.25 + 0.67 * g
}

/// A map with bands of four greys across the robot's way, 10 cm each, from x = 22 cm.
const BANDS_MAP: &str = r#"
name = "bands"
title = "Grey bands"
size_cm = [88.0, 33.0]

[start]
location = "home"
heading_deg = 0.0

[[locations]]
name = "home"
x = 11.0
y = 16.5

[[locations]]
name = "end"
x = 66.0
y = 16.5

[[paths]]
from = "home"
to = "end"
darkness = 0.0

[[decorations]]
shape = "rect"
x = 22.0
y = 8.0
w = 10.0
h = 17.0
darkness = 0.5

[[decorations]]
shape = "rect"
x = 32.0
y = 8.0
w = 10.0
h = 17.0
darkness = 1.0

[[decorations]]
shape = "rect"
x = 42.0
y = 8.0
w = 10.0
h = 17.0
darkness = 0.75

[[decorations]]
shape = "rect"
x = 52.0
y = 8.0
w = 10.0
h = 17.0
darkness = 0.25
"#;

/// The mean of `n` readings of both ground sensors, 40 ms apart (fresh noise each physics
/// step), after letting the sensors settle.
fn mean_ground(node: &mut hpl_robot::Node, n: usize) -> f64 {
    std::thread::sleep(std::time::Duration::from_millis(150));
    let mut sum = 0.0;
    for _ in 0..n {
        let v = node.get_variable("prox.ground.delta").unwrap();
        sum += (f64::from(v[0]) + f64::from(v[1])) / 2.0;
        std::thread::sleep(std::time::Duration::from_millis(40));
    }
    sum / n as f64
}

/// A PNG with `print` applied to every pixel's grey level.
fn printed(png: &[u8], print: impl Fn(f64) -> f64) -> Vec<u8> {
    let mut img = image::load_from_memory(png).unwrap().to_luma8();
    for p in img.pixels_mut() {
        p.0[0] = (print(f64::from(p.0[0]) / 255.0) * 255.0).round() as u8;
    }
    let mut out = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .unwrap();
    out
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn ground_calibration_on_a_faded_print_predicts_the_energy_used() {
    use hpl_calibration::{GroundOptions, PatchStrip, calibrate_ground};
    use hpl_core::energy::ground_reading;
    use hpl_core::{Program, motion};
    use hpl_playground::{Map, Simulator};
    use hpl_robot::runner::{Outcome, RunOptions, StepRunner};

    // 1. The patch strip, printed faded: what the calibration measures, against what the
    // playground reads with the robot placed on each patch.
    let strip = PatchStrip::default();
    let (width, height) = strip.ground_size_cm(MARGIN_CM);
    let (x, y) = strip.ground_start_cm(MARGIN_CM);
    let world = World {
        width,
        height,
        robot: Pose { x, y, angle: 0.0 },
        more_robots: Vec::new(),
        ground_png: Some(strip.ground_png(PX_PER_CM, MARGIN_CM, faded).unwrap()),
    };
    let sim = launch(&world);
    let mut node = connect(&sim);
    let options = CalibrationOptions::default();
    let ground = calibrate_ground(
        &mut node,
        &strip,
        &options,
        &GroundOptions::default(),
        &never(),
        |m| println!("  ground: {m}"),
    )
    .unwrap_or_else(|e| panic!("ground calibration failed: {e}"));
    println!("{ground}");
    assert_stopped(&mut node, &sim);
    for (i, p) in ground.patches.iter().enumerate() {
        let centre = x + strip.patch_centre_cm(i) - hpl_calibration::strip::GROUND_SENSOR_AHEAD_CM;
        sim.set_pose(Pose {
            x: centre,
            y,
            angle: 0.0,
        })
        .unwrap();
        let placed = mean_ground(&mut node, 40);
        let model = ground_reading(faded(p.gray));
        let off = percent_off(p.reading(), placed);
        println!(
            "patch {:.0} % grey (printed {:.0} %): calibrated {:.1}, placed on it {placed:.1} ({off:+.2} %), sensor model {model:.1}",
            (1.0 - p.gray) * 100.0,
            (1.0 - faded(p.gray)) * 100.0,
            p.reading()
        );
        assert!(off.abs() < 5.0, "patch {i}: {off:+.2} % off");
    }
    drop(node);
    drop(sim);

    // 2. A map printed as faded: the energy the robot uses, running the rule of each profile,
    // against what the simulator predicts with that profile.
    let calibrated = ground.apply(&RobotProfile::default());
    calibrated.validate().unwrap();
    let map = Map::from_toml_str(BANDS_MAP).unwrap();
    let start = map.start_pose();
    let texture = hpl_playground::world::texture_png(&map).unwrap();
    let world = helpers::world(
        map.width(),
        map.height(),
        start,
        Some(printed(&texture, faded)),
    );
    let sim = launch(&world);
    let mut node = connect(&sim);
    let program: Program = "up up up up up".parse().unwrap();
    let mut gaps = Vec::new();
    for (name, profile) in [
        ("default", RobotProfile::default()),
        ("calibrated", calibrated),
    ] {
        let rule = profile.energy_rule();
        let predicted = Simulator::new(&map, &profile, &rule)
            .unwrap()
            .run(&program.symbols, start, None)
            .unwrap()
            .energy_used;
        sim.set_pose(world.robot).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(100));
        let runner = StepRunner::upload(
            &mut node,
            RunOptions {
                rule: rule.clone(),
                ..RunOptions::default()
            },
        )
        .unwrap();
        let segments = motion::segments(&program.symbols, &profile);
        let report = runner.run(&mut node, &segments, &never(), |_| {}).unwrap();
        assert_eq!(report.outcome, Outcome::Finished, "{report:?}");
        let gap = percent_off(f64::from(predicted), f64::from(report.energy_used));
        println!(
            "{name} profile (white {}, black {}): `{program}` over the faded bands used {} on the robot, predicted {predicted} ({gap:+.2} %)",
            rule.white, rule.black, report.energy_used
        );
        gaps.push(gap);
    }
    assert!(
        gaps[1].abs() < 2.0,
        "calibrated prediction {:+.2} % off",
        gaps[1]
    );
    assert!(
        gaps[0].abs() > gaps[1].abs() + 2.0,
        "the default profile should miss by more: {gaps:?}"
    );
    assert_stopped(&mut node, &sim);
}
