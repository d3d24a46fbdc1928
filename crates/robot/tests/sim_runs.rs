//! Step-table runs against the real Aseba playground: poses after multi-step programs, energy
//! on white and black ground, the LEDs, stopping on request, and the watchdog when the host goes
//! silent (calibration is in `sim_calibrate.rs`).
//!
//! Like `tests/sim.rs`, these are `#[ignore]`d and run by `scripts/sim/run-tests.sh` inside a
//! private network namespace. Measured figures are printed (`--nocapture`).

#![cfg(target_os = "linux")]

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use hpl_core::{EnergyRule, Program, RobotProfile, motion};
use hpl_robot::runner::{Outcome, RunOptions, StepRunner};
use hpl_step_program::offset;

use hpl_robot_testkit::helpers::{
    assert_energy_as_predicted, assert_stopped, connect, ground, ideal_end, launch, never, pose,
    pose_text, predicted_on_white, sim_pose, world,
};

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn ten_step_program_with_arcs_and_rotations_ends_within_tolerance() {
    let profile = RobotProfile::default();
    let program: Program =
        "up forward_left rotate_right up rotate_right forward_right down rotate_left up forward_right"
            .parse()
            .unwrap();
    assert_eq!(program.len(), 10);
    let the_world = world(180.0, 180.0, motion::Pose::new_deg(60.0, 60.0, 0.0), None);
    let want = ideal_end(&the_world, &program.symbols, &profile);
    let sim = launch(&the_world);
    let mut node = connect(&sim);
    let runner = StepRunner::upload(&mut node, RunOptions::default()).unwrap();
    let segments = motion::segments(&program.symbols, &profile);
    let mut polls = 0;
    let report = runner
        .run(&mut node, &segments, &never(), |_| polls += 1)
        .unwrap();
    assert_eq!(report.outcome, Outcome::Finished, "{report:?}");
    assert_eq!(report.last.step, 10);
    std::thread::sleep(Duration::from_millis(100));
    let got = pose(&sim);
    let dist = got.distance(&want);
    let heading = got.heading_error_deg(&want);
    let ticks: u32 = segments.iter().map(|s| u32::from(s.ticks)).sum();
    println!(
        "10-step program: ideal {}, reached {}: {dist:.2} cm, {heading:.2}° off; {ticks} ticks \
         on the robot, {:.2} s wall, {polls} polls",
        pose_text(&want),
        pose_text(&got),
        report.wall.as_secs_f64(),
    );
    assert!(dist < 1.5, "{dist} cm off");
    assert!(heading < 3.0, "{heading}° off");
    assert_stopped(&mut node, &sim);
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn dark_ground_costs_four_times_as_much_energy_and_the_leds_show_it() {
    let profile = RobotProfile::default();
    // Left half white, right half black.
    let png = ground(200, 60, |x, _| x >= 100.0);
    let start = motion::Pose::new_deg(20.0, 30.0, 0.0);
    let sim = launch(&world(200.0, 60.0, start, Some(png)));
    let mut node = connect(&sim);
    let options = RunOptions::default();
    let rule = options.rule.clone();
    let runner = StepRunner::upload(&mut node, options).unwrap();
    let program: Program = "up up".parse().unwrap();
    let segments = motion::segments(&program.symbols, &profile);

    let white = runner.run(&mut node, &segments, &never(), |_| {}).unwrap();
    assert_eq!(white.outcome, Outcome::Finished);
    // The robot's sensors (7.2 cm ahead) stay on white: 20 + 22 + 7.2 < 100.
    let meter = predicted_on_white(&rule, &segments);
    // The LED arguments the program passed to leds.top and leds.circle.
    let base = runner.layout().at(offset::TOP);
    let leds = node.read_memory(base, 11).unwrap();
    assert_eq!(
        leds[..3],
        rule.top_colour(rule.capacity as i32 - white.energy_used)
            .rgb()
    );
    assert_eq!(
        leds[3..],
        rule.circle_leds(rule.capacity as i32 - white.energy_used)
    );

    sim.set_pose(sim_pose(motion::Pose::new_deg(130.0, 30.0, 0.0)))
        .unwrap();
    std::thread::sleep(Duration::from_millis(200));
    let black = runner.run(&mut node, &segments, &never(), |_| {}).unwrap();
    assert_eq!(black.outcome, Outcome::Finished);
    let ratio = black.energy_used as f64 / white.energy_used as f64;
    println!(
        "energy for `up up`: white {} (the rule predicts {} for white readings), black {} \
         (×{ratio:.2}); LEDs after white: top {:?}, circle {:?}",
        white.energy_used,
        meter.used(),
        black.energy_used,
        &leds[..3],
        &leds[3..]
    );
    assert_energy_as_predicted(white.energy_used, &meter);
    assert!((3.6..=4.05).contains(&ratio), "black/white = {ratio}");
    let leds = node.read_memory(base, 11).unwrap();
    let left = rule.capacity as i32 - black.energy_used;
    assert_eq!(leds[..3], rule.top_colour(left).rgb());
    assert_eq!(leds[3..], rule.circle_leds(left));
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn running_out_of_energy_stops_the_robot_and_says_so() {
    let profile = RobotProfile::default();
    let png = ground(200, 60, |_, _| true);
    let start = motion::Pose::new_deg(30.0, 30.0, 0.0);
    let sim = launch(&world(200.0, 60.0, start, Some(png)));
    let mut node = connect(&sim);
    let rule = EnergyRule {
        capacity: 5000,
        ..EnergyRule::default()
    };
    let runner = StepRunner::upload(
        &mut node,
        RunOptions {
            rule,
            ..RunOptions::default()
        },
    )
    .unwrap();
    let segments = motion::segments(&"up up up".parse::<Program>().unwrap().symbols, &profile);
    let report = runner.run(&mut node, &segments, &never(), |_| {}).unwrap();
    assert_eq!(report.outcome, Outcome::OutOfEnergy, "{report:?}");
    assert_eq!(report.last.energy, 0);
    let at_stop = pose(&sim);
    std::thread::sleep(Duration::from_millis(500));
    let later = pose(&sim);
    // About 4100 per black step: out of energy during the second step, about 13.4 cm along.
    let travelled = at_stop.distance(&start);
    println!(
        "out of energy after {travelled:.2} cm on black (step {} of 3); then moved {:.3} cm in 0.5 s",
        report.last.step,
        later.distance(&at_stop)
    );
    assert_eq!(report.last.step, 2);
    assert!((11.0..16.0).contains(&travelled), "{travelled}");
    assert!(later.distance(&at_stop) < 0.05);
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn cancelling_mid_motion_stops_the_motors_at_once() {
    let profile = RobotProfile::default();
    let start = motion::Pose::new_deg(30.0, 60.0, 0.0);
    let sim = launch(&world(200.0, 120.0, start, None));
    let mut node = connect(&sim);
    let runner = StepRunner::upload(&mut node, RunOptions::default()).unwrap();
    let segments = motion::segments(&[hpl_core::Symbol::Up; 8], &profile);
    let cancel = AtomicBool::new(false);
    let mut cancelled_at = None;
    let report = runner
        .run(&mut node, &segments, &cancel, |p| {
            if p.clock >= 150 && cancelled_at.is_none() {
                cancel.store(true, Ordering::SeqCst);
                cancelled_at = Some(Instant::now());
            }
        })
        .unwrap();
    let latency = cancelled_at.unwrap().elapsed();
    assert_eq!(report.outcome, Outcome::Cancelled);
    assert_eq!(node.get_variable("motor.left.target").unwrap(), [0]);
    let a = pose(&sim);
    std::thread::sleep(Duration::from_millis(500));
    let b = pose(&sim);
    println!(
        "cancel: motors confirmed at 0 {:.0} ms after the request; moved {:.3} cm in the next 0.5 s; \
         stopped {:.2} cm from the start",
        latency.as_secs_f64() * 1000.0,
        a.distance(&b),
        a.distance(&start)
    );
    assert!(a.distance(&b) < 0.05);
    assert!(report.last.step < 8);
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn a_silent_host_is_caught_by_the_watchdog_within_a_second() {
    let profile = RobotProfile::default();
    let start = motion::Pose::new_deg(30.0, 60.0, 0.0);
    let sim = launch(&world(200.0, 120.0, start, None));
    let mut node = connect(&sim);
    let runner = StepRunner::upload(&mut node, RunOptions::default()).unwrap();
    let segments = motion::segments(&[hpl_core::Symbol::Up; 8], &profile);
    // Start the run by hand (the header sets the watchdog), then go silent with the link open.
    let l = runner.layout().clone();
    node.write_memory(
        l.at(offset::TABLE),
        &hpl_step_program::table_words(&segments),
    )
    .unwrap();
    node.write_memory(
        l.at(offset::WHITE),
        &hpl_step_program::rule_words(&runner.options().rule, true),
    )
    .unwrap();
    node.write_memory(
        l.at(offset::STATE),
        &hpl_step_program::start_header(&runner.options().rule, 8, 60),
    )
    .unwrap();
    let silent_from = Instant::now();
    // Follow the pose until the robot has stopped.
    let mut last = pose(&sim);
    let mut moving_until = silent_from;
    while silent_from.elapsed() < Duration::from_secs(3) {
        std::thread::sleep(Duration::from_millis(20));
        let p = pose(&sim);
        if p.distance(&last) > 0.005 {
            moving_until = Instant::now();
        }
        last = p;
    }
    let stopped_after = moving_until - silent_from;
    let state = node.read_memory(l.at(offset::STATE), 1).unwrap()[0];
    println!(
        "silent host: the robot stopped {:.0} ms after the last message (watchdog 60 ticks), \
         {:.2} cm from the start",
        stopped_after.as_secs_f64() * 1000.0,
        last.distance(&start)
    );
    assert_eq!(
        state,
        hpl_step_program::RobotState::HostLost as i16,
        "state"
    );
    assert!(stopped_after < Duration::from_secs(1), "{stopped_after:?}");
    assert!(
        stopped_after > Duration::from_millis(450),
        "{stopped_after:?}"
    );
    assert_eq!(node.get_variable("motor.left.target").unwrap(), [0]);
}
