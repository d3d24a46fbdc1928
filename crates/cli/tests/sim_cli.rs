//! `hpl run` and `hpl stop` as a user runs them, against the real Aseba playground: a program
//! runs to its end; Ctrl-C, `hpl stop` and a killed `hpl` all leave the robot's motors at 0.
//!
//! `#[ignore]`d like the robot crate's simulator tests; `scripts/sim/run-tests.sh` runs them
//! inside a private network namespace with `HPL_SIM=1`.

#![cfg(target_os = "linux")]

use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use hpl_core::{Program, RobotProfile};
use hpl_robot_testkit::helpers::{self, off_ideal, time_until_still, wait_until_moved};
use hpl_robot_testkit::{Playground, Pose, World};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use serde_json::Value;

fn simulator() -> Playground {
    if std::env::var("HPL_SIM").as_deref() != Ok("1") {
        panic!(
            "the simulator tests need the Aseba playground inside a private network namespace: \
             run `bash scripts/sim/run-tests.sh` (it sets HPL_SIM=1)"
        );
    }
    Playground::start(&World::default())
        .unwrap_or_else(|e| panic!("cannot start the simulator: {e}"))
}

/// A simulator whose world is a playground map: its size, its ground texture, its start.
fn simulator_on_map(name: &str) -> (Playground, hpl_playground::Map) {
    if std::env::var("HPL_SIM").as_deref() != Ok("1") {
        panic!("run `bash scripts/sim/run-tests.sh` (it sets HPL_SIM=1)");
    }
    let map = hpl_playground::Map::builtin(name).unwrap();
    let world = helpers::world(
        map.width(),
        map.height(),
        map.start_pose(),
        Some(hpl_playground::world::texture_png(&map).unwrap()),
    );
    let sim =
        Playground::start(&world).unwrap_or_else(|e| panic!("cannot start the simulator: {e}"));
    (sim, map)
}

fn robot(sim: &Playground) -> String {
    sim.address().to_string()
}

fn hpl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args(args)
        .output()
        .expect("run hpl")
}

fn spawn_run(sim: &Playground, program: &str) -> Child {
    Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args([
            "run",
            "--program",
            program,
            "--robot",
            &robot(sim),
            "--json",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn hpl run")
}

fn pose(sim: &Playground) -> Pose {
    sim.pose().unwrap_or_else(|e| panic!("pose: {e}"))
}

fn motors(sim: &Playground) -> (i16, i16) {
    let mut node = hpl_robot::Node::connect(&sim.address(), Duration::from_secs(5)).unwrap();
    let l = node.get_variable("motor.left.target").unwrap()[0];
    let r = node.get_variable("motor.right.target").unwrap()[0];
    (l, r)
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn hpl_run_drives_the_program_and_reports_it() {
    let sim = simulator();
    let start = pose(&sim);
    let text = "up rotate_left up forward_right";
    let o = hpl(&["run", "--program", text, "--robot", &robot(&sim), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["outcome"], "finished");
    assert_eq!(v["steps_done"], 4);
    assert!(v["energy_used"].as_i64().unwrap() > 0);
    let program: Program = text.parse().unwrap();
    let (off, _) = off_ideal(
        start,
        &program.symbols,
        &RobotProfile::default(),
        pose(&sim),
    );
    println!("hpl run `{text}`: {off:.2} cm from the ideal end pose; {v}");
    assert!(off < 1.5, "{off} cm");
    assert_eq!(motors(&sim), (0, 0));
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn ctrl_c_stops_the_robot_and_exits_130() {
    let sim = simulator();
    let child = spawn_run(&sim, "up up up up up");
    wait_until_moved(&sim, 0, 3.0);
    let sent = Instant::now();
    kill(Pid::from_raw(child.id() as i32), Signal::SIGINT).unwrap();
    let stopped = time_until_still(&sim, 0, sent);
    let o = child.wait_with_output().unwrap();
    println!(
        "Ctrl-C: the robot stopped {:.0} ms after SIGINT; hpl exited with {:?}",
        stopped.as_secs_f64() * 1000.0,
        o.status.code()
    );
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["outcome"], "cancelled");
    assert!(stopped < Duration::from_millis(300), "{stopped:?}");
    assert_eq!(motors(&sim), (0, 0));
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn hpl_stop_from_another_terminal_stops_a_running_program() {
    let sim = simulator();
    let child = spawn_run(&sim, "up up up up up");
    wait_until_moved(&sim, 0, 3.0);
    let sent = Instant::now();
    let o = hpl(&["stop", "--robot", &robot(&sim)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stopped = time_until_still(&sim, 0, sent);
    let run = child.wait_with_output().unwrap();
    println!(
        "hpl stop: the robot stopped {:.0} ms after `hpl stop` started; hpl run exited with {:?}: {}",
        stopped.as_secs_f64() * 1000.0,
        run.status.code(),
        String::from_utf8_lossy(&run.stderr).trim()
    );
    assert!(stopped < Duration::from_millis(1000), "{stopped:?}");
    // The run did not finish: it says who stopped it, with its own exit code.
    assert_eq!(
        run.status.code(),
        Some(7),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(String::from_utf8_lossy(&run.stderr).contains("another client stopped the robot"));
    assert_eq!(motors(&sim), (0, 0));
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn a_killed_host_leaves_a_robot_that_stops_within_a_second() {
    let sim = simulator();
    let mut child = spawn_run(&sim, "up up up up up");
    wait_until_moved(&sim, 0, 3.0);
    let killed = Instant::now();
    // SIGKILL: no handler runs, the link just drops.
    child.kill().unwrap();
    child.wait().unwrap();
    let stopped = time_until_still(&sim, 0, killed);
    println!(
        "link loss (hpl killed): the robot stopped {:.0} ms after the kill",
        stopped.as_secs_f64() * 1000.0
    );
    assert!(stopped < Duration::from_secs(1), "{stopped:?}");
    assert_eq!(motors(&sim), (0, 0));
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn the_simulator_predicts_the_playground_on_a_map() {
    // The least-energy route from Geneva to Luzern crosses the grey short cut and the towns.
    let (sim, map) = simulator_on_map("justhink");
    let text = "up up forward_left up rotate_right rotate_right down";
    let predicted = hpl(&["sim", "--map", "justhink", "--program", text, "--json"]);
    assert!(
        predicted.status.success(),
        "{}",
        String::from_utf8_lossy(&predicted.stderr)
    );
    let predicted: Value = serde_json::from_slice(&predicted.stdout).unwrap();
    let o = hpl(&["run", "--program", text, "--robot", &robot(&sim), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let measured: Value = serde_json::from_slice(&o.stdout).unwrap();
    let got = pose(&sim);
    let (px, py) = (
        predicted["pose"]["x"].as_f64().unwrap(),
        predicted["pose"]["y"].as_f64().unwrap(),
    );
    let heading = (got.angle.to_degrees() - predicted["pose"]["theta_deg"].as_f64().unwrap())
        .rem_euclid(360.0);
    let heading = heading.min(360.0 - heading);
    let off = (got.x - px).hypot(got.y - py);
    let e_pred = predicted["energy_used"].as_f64().unwrap();
    let e_meas = measured["energy_used"].as_f64().unwrap();
    let gap = (e_meas - e_pred) / e_pred * 100.0;
    println!(
        "map {}: `{text}`: playground pose ({:.2}, {:.2}, {:.1}°) vs predicted ({px:.2}, {py:.2}): \
         {off:.2} cm, {heading:.2}° apart; energy playground {e_meas} vs predicted {e_pred} ({gap:+.1} %)",
        map.name,
        got.x,
        got.y,
        got.angle.to_degrees()
    );
    assert!(off < 1.5, "{off} cm");
    assert!(heading < 3.0, "{heading}°");
    assert!(gap.abs() < 5.0, "energy gap {gap} %");
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn hpl_calibrate_writes_a_profile_that_hpl_run_uses() {
    use hpl_calibration::Strip;
    if std::env::var("HPL_SIM").as_deref() != Ok("1") {
        panic!("run `bash scripts/sim/run-tests.sh` (it sets HPL_SIM=1)");
    }
    const MARGIN_CM: f64 = 5.0;
    let strip = Strip::default();
    let (width, height) = strip.ground_size_cm(MARGIN_CM);
    let (x, y) = strip.ground_start_cm(MARGIN_CM);
    let world = World {
        width,
        height,
        robot: Pose { x, y, angle: 0.0 },
        more_robots: Vec::new(),
        ground_png: Some(strip.ground_png(10.0, MARGIN_CM).unwrap()),
    };
    let sim = Playground::start(&world).unwrap_or_else(|e| panic!("cannot start: {e}"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("profile.json");
    let o = hpl(&[
        "calibrate",
        "--robot",
        &robot(&sim),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let profile: RobotProfile =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let speed_off = (profile.mm_per_s_per_unit / 0.332 - 1.0) * 100.0;
    let base_off = (profile.wheel_base_cm / 9.4 - 1.0) * 100.0;
    println!(
        "hpl calibrate: {:.4} mm/s per unit ({speed_off:+.2} % from 0.332), wheel base {:.3} cm \
         ({base_off:+.2} % from 9.4)",
        profile.mm_per_s_per_unit, profile.wheel_base_cm
    );
    assert!(speed_off.abs() < 2.0 && base_off.abs() < 2.0);
    assert_eq!(motors(&sim), (0, 0));
    // hpl run drives the robot with the measured profile.
    let o = hpl(&[
        "run",
        "--program",
        "up",
        "--profile",
        out.to_str().unwrap(),
        "--robot",
        &robot(&sim),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["outcome"], "finished");
}
