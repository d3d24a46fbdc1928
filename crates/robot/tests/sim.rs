//! Tests against the real Aseba playground (a simulated Thymio II), through `asebaswitch`.
//!
//! They are `#[ignore]`d, so a plain `cargo test` lists them as ignored instead of running
//! them: the playground listens on `0.0.0.0` and must only run inside a private network
//! namespace. `scripts/sim/run-tests.sh` builds them outside, then runs them with `--ignored`
//! inside such a namespace with `HPL_SIM=1`. Run with `--ignored` anywhere else, they fail
//! with a message saying so (and `Playground::start` refuses to start outside a private
//! namespace in any case).
//!
//! Each test starts its own playground (about 0.5 s), so the tests do not depend on each other's
//! robot. Motions are timed on the robot, with a bytecode program that counts the 100 Hz
//! `motor` event, because simulated time runs at about 0.986 of wall time. Measured figures are
//! printed (run with `--nocapture`, as the script does).

#![cfg(target_os = "linux")]

use std::time::{Duration, Instant};

use hpl_robot::{Node, NodeDescription};
use hpl_robot_testkit::worked_example::{COUNT, DONE, WORKED_EXAMPLE};
use hpl_robot_testkit::{Playground, Pose, World};
use hpl_step_program::bytecode::{Assembler, BinaryOp, Instruction::*};

use hpl_robot_testkit::helpers::{connect, launch, playground_pose};

/// Speed 1 on a playground Thymio is 0.332 mm/s (`shared/reference/aseba/README.md`).
const CM_PER_S_PER_UNIT: f64 = 0.0332;

/// `onevent motor: ticks = ticks + 1`, plus, when `speed` is given,
/// `motor.left.target = speed; motor.right.target = speed` on every tick. `ticks` is the first
/// user variable. Everything comes from the description.
fn program(d: &NodeDescription, speed: Option<i16>) -> (Vec<u16>, u16) {
    let ticks = d.user_variables_start();
    let motor = d.local_event("motor").expect("a motor event");
    let mut asm = Assembler::new();
    asm.event(motor).unwrap();
    asm.extend([
        Load(ticks),
        SmallImmediate(1),
        Binary(BinaryOp::Add),
        Store(ticks),
    ]);
    if let Some(speed) = speed {
        for name in ["motor.left.target", "motor.right.target"] {
            let (address, _) = d.variable(name).unwrap();
            asm.set(address, speed);
        }
    }
    asm.push(Stop);
    let program = asm
        .assemble_for(d)
        .unwrap_or_else(|e| panic!("cannot assemble: {e}"));
    // Table of one event, code from word 3; the when-flag walk starts at 4N+3 = 7, an
    // instruction boundary in both versions, so no padding (BYTECODE.md gotcha 1).
    assert_eq!(program.padding(), 0);
    assert_eq!(program.event_address(motor), Some(3));
    (program.into_words(), ticks)
}

fn ticks(node: &mut Node, at: u16) -> i16 {
    node.read_memory(at, 1).unwrap()[0]
}

/// Asserts that the robot does not move over `wait`, and returns how far it went.
fn assert_still(sim: &Playground, wait: Duration) -> f64 {
    let before = playground_pose(sim);
    std::thread::sleep(wait);
    let after = playground_pose(sim);
    let moved = before.distance(&after);
    let turned = (after.angle - before.angle).abs();
    assert!(
        moved < 0.01 && turned < 1e-3,
        "the robot still moves: {before:?} → {after:?} in {wait:?}"
    );
    moved
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn connects_and_reads_the_description() {
    let t = Instant::now();
    let mut sim = launch(&World::default());
    let started = t.elapsed();
    let mut node = connect(&sim);
    let connected = t.elapsed();
    let d = node.description().clone();
    eprintln!(
        "simulator up in {started:.2?}, node {} ({}) described in {:.2?}: {} variables, {} local events, {} natives",
        node.id(),
        d.name(),
        connected - started,
        d.variables().len(),
        d.local_events().len(),
        d.natives().len()
    );
    assert_eq!(d.name(), "thymio-II");
    assert_eq!(d.protocol_version(), 5);
    assert_eq!(node.id(), 1, "nodeId in the world file");
    assert!(d.variable("motor.left.target").is_some());
    assert!(d.variable("motor.right.target").is_some());
    // README / BYTECODE.md: user variables from 74, 1534 words of bytecode, 586 of variables.
    assert_eq!(d.user_variables_start(), 74);
    assert_eq!(d.bytecode_size(), 1534);
    assert_eq!(d.variables_size(), 586);
    assert_eq!(d.local_event("motor"), Some(0xFFF0));

    assert_eq!(node.get_variable("motor.left.target").unwrap(), [0]);
    assert_eq!(node.get_variable("_productId").unwrap(), [8]);
    // A white ground reads about 938 (884 sigmoid + 60 + noise).
    let ground = node.get_variable("prox.ground.reflected").unwrap();
    eprintln!("ground sensors on white: {ground:?}");
    assert!(ground.iter().all(|v| *v > 800), "{ground:?}");

    let start = playground_pose(&sim);
    eprintln!("start pose {start:?}");
    let expected = sim.world().robot;
    assert!(start.distance(&expected) < 0.01 && start.angle.abs() < 1e-6);
    let moved = Pose {
        x: 50.5,
        y: 70.25,
        angle: 0.5,
    };
    sim.set_pose(moved).unwrap();
    let got = playground_pose(&sim);
    assert!(
        got.distance(&moved) < 1e-6 && (got.angle - 0.5).abs() < 1e-6,
        "{got:?}"
    );
    node.close().unwrap();
    sim.check_running().unwrap();
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn drives_forward_for_one_second_then_stops() {
    let mut sim = launch(&World::default());
    let mut node = connect(&sim);
    let (words, at) = program(node.description(), None);
    let state = node.upload_bytecode(&words).unwrap();
    assert!(state.flags.step_by_step());
    node.run().unwrap();

    let p0 = playground_pose(&sim);
    let t0 = ticks(&mut node, at);
    let wall = Instant::now();
    node.set_motors(200, 200).unwrap();
    let mut polls = 0;
    // The last tick count read before the motors are zeroed: the robot's driving time.
    let driven = loop {
        let n = ticks(&mut node, at).wrapping_sub(t0);
        if n >= 100 {
            break n;
        }
        polls += 1;
        assert!(wall.elapsed() < Duration::from_secs(5), "no motor ticks");
        std::thread::sleep(Duration::from_millis(5));
    };
    node.stop_motors().unwrap();
    let wall = wall.elapsed();
    let p1 = playground_pose(&sim);
    let still = assert_still(&sim, Duration::from_millis(500));
    assert_eq!(node.get_variable("motor.left.speed").unwrap(), [0]);
    assert_eq!(node.get_variable("motor.right.speed").unwrap(), [0]);

    let dx = p1.x - p0.x;
    let dy = p1.y - p0.y;
    let robot_s = f64::from(driven) / 100.0;
    let expected = 200.0 * CM_PER_S_PER_UNIT * robot_s;
    eprintln!(
        "forward at 200: dx = {dx:.3} cm, dy = {dy:.3} cm, heading {:.3}°, in {driven} ticks \
         ({robot_s:.2} s robot time, {wall:.2?} wall, {polls} polls); expected ≈ {expected:.2} cm; \
         moved {still:.4} cm in the 0.5 s after stop_motors",
        p1.angle.to_degrees()
    );
    assert!((5.0..8.5).contains(&dx), "dx = {dx} cm");
    assert!(
        (dx - expected).abs() < 1.0,
        "dx = {dx} cm, expected {expected}"
    );
    assert!(dy.abs() < 0.5, "dy = {dy} cm");
    // Both wheels start and stop on the same step (one SetVariables for both targets), so the
    // heading changes only by the wheels' noise.
    assert!(p1.angle.abs() < 0.01, "heading {} rad", p1.angle);
    node.stop().unwrap();
    node.close().unwrap();
    sim.check_running().unwrap();
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn dropping_a_node_mid_motion_stops_the_robot() {
    let mut sim = launch(&World::default());

    // 1. Motors set by the host.
    let p0 = playground_pose(&sim);
    let mut node = connect(&sim);
    node.set_motors(200, 200).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let t = Instant::now();
    drop(node);
    let dropped_in = t.elapsed();
    let mut node = connect(&sim);
    assert_eq!(node.get_variable("motor.left.target").unwrap(), [0]);
    assert_eq!(node.get_variable("motor.right.target").unwrap(), [0]);
    let p1 = playground_pose(&sim);
    assert!(p1.x - p0.x > 0.5, "it drove: {p0:?} → {p1:?}");
    assert_still(&sim, Duration::from_millis(500));
    eprintln!(
        "host-set motors: drove {:.2} cm, drop took {dropped_in:.2?}, then still",
        p1.x - p0.x
    );

    // 2. Motors set by a running program on every tick: drop must stop the program first.
    let (words, at) = program(node.description(), Some(200));
    node.upload_bytecode(&words).unwrap();
    node.run().unwrap();
    let wall = Instant::now();
    while playground_pose(&sim).x - p1.x < 1.0 {
        assert!(
            wall.elapsed() < Duration::from_secs(5),
            "the program did not drive"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let t = Instant::now();
    drop(node);
    let dropped_in = t.elapsed();
    let mut node = connect(&sim);
    assert_eq!(node.get_variable("motor.left.target").unwrap(), [0]);
    assert_eq!(node.get_variable("motor.right.target").unwrap(), [0]);
    let frozen = ticks(&mut node, at);
    let p2 = playground_pose(&sim);
    assert_still(&sim, Duration::from_millis(500));
    assert_eq!(ticks(&mut node, at), frozen, "the program was stopped");
    eprintln!(
        "program-set motors: drove {:.2} cm, drop took {dropped_in:.2?}, then still (ticks frozen at {frozen})",
        p2.x - p1.x
    );
    node.close().unwrap();
    sim.check_running().unwrap();
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn uploaded_program_counts_robot_time_until_stopped() {
    let mut sim = launch(&World::default());
    let mut node = connect(&sim);
    let (words, at) = program(node.description(), None);
    node.write_memory(at, &[0]).unwrap();
    let state = node.upload_bytecode(&words).unwrap();
    assert!(state.flags.step_by_step(), "{state:?}");
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(ticks(&mut node, at), 0, "no events before Run");

    let state = node.run().unwrap();
    assert!(!state.flags.step_by_step(), "{state:?}");
    let a = ticks(&mut node, at);
    let wall = Instant::now();
    std::thread::sleep(Duration::from_secs(1));
    let b = ticks(&mut node, at);
    let wall = wall.elapsed();
    let rate = f64::from(b - a) / wall.as_secs_f64();
    eprintln!("motor events: {} in {wall:.2?} wall = {rate:.1} Hz", b - a);
    assert!((80.0..120.0).contains(&rate), "{rate} Hz");

    let stopped = node.stop().unwrap();
    let c = ticks(&mut node, at);
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(ticks(&mut node, at), c, "stopped: {stopped:?}");
    // Stop leaves the VM in step-by-step mode, where local events are not run.
    let state = node.execution_state().unwrap();
    eprintln!("after Stop: {stopped:?}, then {state:?}");
    assert!(
        stopped.flags.step_by_step() && state.flags.step_by_step(),
        "{state:?}"
    );
    assert_eq!(node.get_variable("motor.left.target").unwrap(), [0]);
    node.close().unwrap();
    sim.check_running().unwrap();
}

/// BYTECODE.md section 10 (test A), the words the assembler is checked to reproduce
/// (hpl-step-program's bytecode tests): init sets `count = 166`, `done = 0` and both motor
/// targets to 200; each `motor` tick counts down, and at 0 zeroes the motors, sets `done = 1` and
/// turns the top LEDs green. The words hold the playground Thymio's addresses and ids, checked
/// here against its description.
#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn worked_example_drives_166_ticks() {
    let mut sim = launch(&World::default());
    let mut node = connect(&sim);
    let d = node.description();
    assert_eq!(d.user_variables_start(), COUNT);
    assert_eq!(d.variable("motor.left.target"), Some((57, 1)));
    assert_eq!(d.variable("motor.right.target"), Some((58, 1)));
    assert_eq!(d.native("leds.top"), Some(35));
    assert_eq!(d.variables_size() - 3, 583);
    assert_eq!(d.local_event("motor"), Some(0xFFF0));
    let p0 = playground_pose(&sim);
    node.upload_bytecode(&WORKED_EXAMPLE).unwrap();
    let wall = Instant::now();
    let state = node.run().unwrap();
    eprintln!("after Run: {state:?}");
    while node.read_memory(DONE, 1).unwrap() != [1] {
        assert!(wall.elapsed() < Duration::from_secs(5), "done never set");
        std::thread::sleep(Duration::from_millis(10));
    }
    let wall = wall.elapsed();
    assert_eq!(node.read_memory(COUNT, 1).unwrap(), [0]);
    assert_eq!(node.get_variable("motor.left.target").unwrap(), [0]);
    assert_eq!(node.get_variable("motor.right.target").unwrap(), [0]);
    assert_still(&sim, Duration::from_millis(300));
    let p1 = playground_pose(&sim);
    let dx = p1.x - p0.x;
    eprintln!(
        "worked example: dx = {dx:.3} cm, dy = {:.3} cm in {wall:.2?} wall (BYTECODE.md: 11.14–11.16 cm)",
        p1.y - p0.y
    );
    // 166 ticks at 200 = ceil(166/3) world steps of 30 ms = 11.155 cm (gotcha 9).
    assert!((dx - 11.155).abs() < 0.3, "dx = {dx} cm");
    assert!((p1.y - p0.y).abs() < 0.3);
    node.stop().unwrap();
    node.close().unwrap();
    sim.check_running().unwrap();
}
