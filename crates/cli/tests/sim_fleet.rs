//! Several robots and several clients, as in a classroom, against the real Aseba playground:
//! two and three Thymios behind one `asebaswitch`, and two switches at once. `hpl robot list`
//! finds every robot and writes nothing, a run on node 2 moves only robot 2, a second run on a
//! busy robot is refused, `hpl stop --all` stops every robot and their runs say so, SIGTERM
//! and SIGHUP stop the motors, a foreign client reading variables during a run changes
//! nothing, and `hpl serve` killed mid-run leaves the robot to its watchdog. Ground-truth poses
//! come over D-Bus.
//!
//! `#[ignore]`d like the other simulator tests; `scripts/sim/run-tests.sh` runs them inside a
//! private network namespace with `HPL_SIM=1`.

#![cfg(target_os = "linux")]

use std::process::{Child, Command, Output, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use hpl_aseba::Message;
use hpl_core::{Program, RobotProfile};
use hpl_robot::{Link, Node, NodeAddress};
use hpl_robot_testkit::helpers::{
    self, pose_of, time_until_still, times_until_still, wait_until_moved,
};
use hpl_robot_testkit::{Playground, PlaygroundConfig, Pose, World};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use serde_json::Value;

const WAIT: Duration = Duration::from_secs(5);

/// A playground with robots at `starts` (nodes 1, 2, …) behind `switches` (empty: one switch
/// for all).
fn playground(starts: &[(f64, f64)], switches: Vec<Vec<usize>>) -> Playground {
    if std::env::var("HPL_SIM").as_deref() != Ok("1") {
        panic!("run `bash scripts/sim/run-tests.sh` (it sets HPL_SIM=1)");
    }
    let pose = |&(x, y): &(f64, f64)| Pose { x, y, angle: 0.0 };
    let world = World {
        width: 200.0,
        height: 40.0 + 40.0 * starts.len() as f64,
        robot: pose(&starts[0]),
        more_robots: starts[1..].iter().map(pose).collect(),
        ground_png: None,
    };
    Playground::start_with(&PlaygroundConfig {
        world,
        switches,
        ..PlaygroundConfig::default()
    })
    .unwrap_or_else(|e| panic!("cannot start the playground: {e}"))
}

/// Robots 40 cm apart, facing +x, with room for 70 cm of driving.
fn starts(n: usize) -> Vec<(f64, f64)> {
    (0..n).map(|i| (30.0, 40.0 + 40.0 * i as f64)).collect()
}

/// A folder of claims of its own, so that parallel test binaries never share one.
fn claims() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn hpl(claims: &tempfile::TempDir, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args(args)
        .env("HPL_CLAIMS_DIR", claims.path())
        .env("HPL_ROBOTS", claims.path().join("robots.toml"))
        .output()
        .expect("run hpl")
}

fn spawn_run(claims: &tempfile::TempDir, robot: &str, program: &str) -> Child {
    Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args(["run", "--program", program, "--robot", robot, "--json"])
        .env("HPL_CLAIMS_DIR", claims.path())
        .env("HPL_ROBOTS", claims.path().join("robots.toml"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn hpl run")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The motor targets of node `address`, read (a read-only handle writes nothing).
fn motors(address: &NodeAddress) -> (i16, i16) {
    let mut node = Node::connect_to(address, WAIT).unwrap();
    let l = node.get_variable("motor.left.target").unwrap()[0];
    let r = node.get_variable("motor.right.target").unwrap()[0];
    (l, r)
}

fn node_of(sim: &Playground, switch: usize, id: u16) -> NodeAddress {
    NodeAddress::new(sim.switch_address(switch), Some(id))
}

/// How far `got` is from where `program` ends by the ideal geometry from `start`: cm, degrees.
fn off_ideal(start: Pose, program: &str, got: Pose) -> (f64, f64) {
    let program: Program = program.parse().unwrap();
    helpers::off_ideal(start, &program.symbols, &RobotProfile::default(), got)
}

fn list(claims: &tempfile::TempDir, robots: &[String]) -> Vec<Value> {
    let mut args = vec!["robot", "list", "--json"];
    for r in robots {
        args.extend(["--robot", r.as_str()]);
    }
    let o = hpl(claims, &args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn two_robots_behind_one_switch_are_listed_and_driven_one_at_a_time() {
    let sim = playground(&starts(2), Vec::new());
    let claims = claims();
    let switch = sim.address().to_string();
    let found = list(&claims, std::slice::from_ref(&switch));
    println!("hpl robot list: {found:?}");
    let nodes: Vec<i64> = found.iter().map(|r| r["node"].as_i64().unwrap()).collect();
    assert_eq!(nodes, [1, 2]);
    for (r, id) in found.iter().zip([1, 2]) {
        assert_eq!(r["address"], format!("{switch}#{id}"));
        assert_eq!(r["name"], "thymio-II");
        assert_eq!(r["busy"], false);
    }

    // No node named: refused, listing them; nothing moves.
    let o = hpl(&claims, &["run", "--program", "up", "--robot", &switch]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("leads to 2 robots (nodes 1, 2)"),
        "{}",
        text(&o.stderr)
    );

    let before = [pose_of(&sim, 0), pose_of(&sim, 1)];
    let program = "up up";
    let o = hpl(
        &claims,
        &[
            "run",
            "--program",
            program,
            "--robot",
            &format!("{switch}#2"),
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["outcome"], "finished");
    assert_eq!(v["robot"], format!("{switch}#2"));
    let (cm, deg) = off_ideal(before[1], program, pose_of(&sim, 1));
    let other = pose_of(&sim, 0).distance(&before[0]);
    println!(
        "run on node 2: robot 2 ends {cm:.2} cm / {deg:.2}° from the ideal pose; robot 1 moved {other:.3} cm"
    );
    assert!(cm < 1.5 && deg < 3.0, "{cm} cm, {deg}°");
    assert!(other < 0.05, "robot 1 moved {other} cm");
    // `--node` names the node too.
    let o = hpl(
        &claims,
        &[
            "run",
            "--program",
            "down",
            "--robot",
            &switch,
            "--node",
            "1",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(pose_of(&sim, 0).distance(&before[0]) > 9.0);
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn a_class_names_its_robots_in_the_robots_file() {
    let sim = playground(&starts(2), Vec::new());
    let claims = claims();
    let switch = sim.address().to_string();
    std::fs::write(
        claims.path().join("robots.toml"),
        format!("[blue]\naddress = \"{switch}#2\"\n\n[red]\naddress = \"{switch}#1\"\n"),
    )
    .unwrap();
    // Without --robot: every serial port (none here), every robot of the file, the default
    // address (nothing listens there).
    let found = list(&claims, &[]);
    let names: Vec<&str> = found.iter().map(|r| r["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["red", "blue"], "{found:?}");
    assert_eq!(found[1]["address"], format!("{switch}#2"));
    assert_eq!(found[1]["node_name"], "thymio-II");

    // Identify: lights and a sound, no motion, and the playground survives it.
    let before = [pose_of(&sim, 0), pose_of(&sim, 1)];
    let o = hpl(&claims, &["robot", "identify", "blue"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("(robot blue)"),
        "{}",
        text(&o.stdout)
    );
    for (i, b) in before.iter().enumerate() {
        assert!(pose_of(&sim, i).distance(b) < 0.05, "robot {i} moved");
    }

    // A run by name, with the robot's own profile: blue's steps are 5.5 cm.
    let profile = RobotProfile {
        step_cm: 5.5,
        ..RobotProfile::default()
    };
    std::fs::create_dir_all(claims.path().join("profiles")).unwrap();
    std::fs::write(
        claims.path().join("profiles/blue.json"),
        serde_json::to_string(&profile).unwrap(),
    )
    .unwrap();
    let o = hpl(&claims, &["run", "--program", "up up", "--robot", "blue"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("using robot blue's profile"),
        "{}",
        text(&o.stderr)
    );
    let moved = pose_of(&sim, 1).distance(&before[1]);
    println!("hpl run --robot blue (5.5 cm steps): robot 2 moved {moved:.2} cm; robot 1 still");
    assert!((moved - 11.0).abs() < 1.0, "{moved} cm");
    assert!(pose_of(&sim, 0).distance(&before[0]) < 0.05);
    let o = hpl(&claims, &["run", "--program", "up", "--robot", "green"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("names only blue, red"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn a_lost_link_is_reported_as_it_is() {
    let mut sim = playground(&starts(1), Vec::new());
    let claims = claims();
    let robot = sim.address().to_string();
    let child = spawn_run(&claims, &robot, "up up up up up");
    wait_until_moved(&sim, 0, 2.0);
    let cut = Instant::now();
    sim.stop_switch(0);
    let stopped = time_until_still(&sim, 0, cut);
    let o = child.wait_with_output().unwrap();
    let err = text(&o.stderr);
    println!(
        "link cut: the robot stopped {:.0} ms later (watchdog); hpl said: {}",
        stopped.as_secs_f64() * 1000.0,
        err.trim()
    );
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("the link to the robot is lost"), "{err}");
    assert!(err.contains("its watchdog"), "{err}");
    assert!(!err.contains("motors were set to 0"), "{err}");
    assert!(stopped < Duration::from_secs(1), "{stopped:?}");
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn a_busy_robot_is_refused_and_listing_it_during_a_run_changes_nothing() {
    let sim = playground(&starts(1), Vec::new());
    let claims = claims();
    let robot = sim.address().to_string();
    let start = pose_of(&sim, 0);
    let program = "up up up up up";
    let child = spawn_run(&claims, &robot, program);
    wait_until_moved(&sim, 0, 2.0);

    // A second run from this computer: refused at once, naming the holder.
    let asked = Instant::now();
    let o = hpl(&claims, &["run", "--program", "up", "--robot", &robot]);
    let refused_after = asked.elapsed();
    let err = text(&o.stderr);
    println!(
        "second hpl run refused after {:.0} ms: {}",
        refused_after.as_secs_f64() * 1000.0,
        err.trim()
    );
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("is busy"), "{err}");
    assert!(
        err.contains(&format!("hpl run (process {})", child.id())),
        "{err}"
    );
    // A run from elsewhere (another claims folder stands for another computer): the robot
    // itself shows the run under way.
    let elsewhere = tempfile::tempdir().unwrap();
    let o = hpl(&elsewhere, &["run", "--program", "up", "--robot", &robot]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("a run is under way on it"), "{err}");

    // `hpl robot list` during the run, several times: it says busy and writes nothing.
    for _ in 0..3 {
        let found = list(&claims, std::slice::from_ref(&robot));
        assert_eq!(found.len(), 1);
        assert_eq!(found[0]["busy"], true, "{found:?}");
        assert!(found[0]["holder"].as_str().unwrap().contains("hpl run"));
    }
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["outcome"], "finished");
    assert_eq!(v["steps_done"], 5);
    let (cm, deg) = off_ideal(start, program, pose_of(&sim, 0));
    println!(
        "with 3 `hpl robot list` and 2 refused runs during it, the run ends {cm:.2} cm / {deg:.2}° from the ideal pose"
    );
    assert!(cm < 1.5 && deg < 3.0, "{cm} cm, {deg}°");
    // Free again once the run is over.
    assert_eq!(
        list(&claims, std::slice::from_ref(&robot))[0]["busy"],
        false
    );

    // A run whose process is killed holds nothing: once the robot's watchdog has stopped it,
    // the next run goes.
    sim.set_pose(Pose {
        x: 30.0,
        y: 40.0,
        angle: 0.0,
    })
    .unwrap();
    let mut child = spawn_run(&claims, &robot, program);
    wait_until_moved(&sim, 0, 2.0);
    child.kill().unwrap();
    child.wait().unwrap();
    let killed = Instant::now();
    time_until_still(&sim, 0, killed);
    let o = hpl(&claims, &["run", "--program", "up", "--robot", &robot]);
    println!(
        "after the owner was killed: the next run had ended {:.0} ms after the kill, exit {:?}",
        killed.elapsed().as_secs_f64() * 1000.0,
        o.status.code()
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn stop_all_stops_every_robot_behind_two_switches() {
    // Robots 1 and 2 behind the first switch, robot 3 behind the second.
    let sim = playground(&starts(3), vec![vec![0, 1], vec![2]]);
    let claims = claims();
    let (s1, s2) = (
        sim.switch_address(0).to_string(),
        sim.switch_address(1).to_string(),
    );
    let found = list(&claims, &[s1.clone(), s2.clone()]);
    let addresses: Vec<&str> = found
        .iter()
        .map(|r| r["address"].as_str().unwrap())
        .collect();
    assert_eq!(
        addresses,
        [format!("{s1}#1"), format!("{s1}#2"), format!("{s2}#3")]
    );

    let runs: Vec<Child> = [format!("{s1}#1"), format!("{s1}#2"), s2.clone()]
        .iter()
        .map(|r| spawn_run(&claims, r, "up up up up up"))
        .collect();
    for i in 0..3 {
        wait_until_moved(&sim, i, 2.0);
    }
    let sent = Instant::now();
    let stop = Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args(["stop", "--all", "--robot", &s1, "--robot", &s2])
        .env("HPL_CLAIMS_DIR", claims.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let still = times_until_still(&sim, &[0, 1, 2], sent);
    let o = stop.wait_with_output().unwrap();
    println!(
        "hpl stop --all: the robots stopped {:?} ms after it started",
        still.iter().map(|d| d.as_millis()).collect::<Vec<_>>()
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(text(&o.stdout).lines().count(), 3, "{}", text(&o.stdout));
    for d in &still {
        assert!(*d < Duration::from_millis(1000), "{still:?}");
    }
    for run in runs {
        let o = run.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(7), "{}", text(&o.stderr));
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["outcome"], "stopped_elsewhere");
        assert!(text(&o.stderr).contains("another client stopped the robot"));
    }
    for a in [
        node_of(&sim, 0, 1),
        node_of(&sim, 0, 2),
        node_of(&sim, 1, 3),
    ] {
        assert_eq!(motors(&a), (0, 0), "{a}");
    }
    // Without --all and without a node, several robots are refused.
    let o = hpl(&claims, &["stop", &s1]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("leads to 2 robots"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn sigterm_and_sighup_stop_the_motors() {
    let sim = playground(&starts(1), Vec::new());
    let claims = claims();
    let robot = sim.address().to_string();
    for signal in [Signal::SIGTERM, Signal::SIGHUP] {
        let child = spawn_run(&claims, &robot, "up up up up up");
        wait_until_moved(&sim, 0, 2.0);
        let sent = Instant::now();
        kill(Pid::from_raw(child.id() as i32), signal).unwrap();
        let stopped = time_until_still(&sim, 0, sent);
        let o = child.wait_with_output().unwrap();
        println!(
            "{signal:?}: the robot stopped {:.0} ms after it; hpl exited with {:?}",
            stopped.as_secs_f64() * 1000.0,
            o.status.code()
        );
        assert_eq!(o.status.code(), Some(130), "{}", text(&o.stderr));
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["outcome"], "cancelled");
        assert!(stopped < Duration::from_millis(300), "{stopped:?}");
        assert_eq!(motors(&node_of(&sim, 0, 1)), (0, 0));
        // Back where a next run has room.
        sim.set_pose(Pose {
            x: 30.0,
            y: 40.0,
            angle: 0.0,
        })
        .unwrap();
    }
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn a_foreign_client_reading_variables_changes_nothing() {
    let sim = playground(&starts(1), Vec::new());
    let claims = claims();
    let robot = sim.address().to_string();
    // Another client reads the motor targets and the step program's header as fast as it can
    // (its replies reach every client).
    let d = Node::connect(&sim.address(), WAIT).unwrap();
    let (motor, _) = d.variable("motor.left.target").unwrap();
    let header = d.description().user_variables_start();
    drop(d);
    let stop = Arc::new(AtomicBool::new(false));
    let reads = Arc::new(AtomicU64::new(0));
    let reader = {
        let (stop, reads, address) = (stop.clone(), reads.clone(), sim.address());
        std::thread::spawn(move || {
            let mut link = Link::open(&address, WAIT).unwrap();
            while !stop.load(Ordering::Relaxed) {
                for (start, length) in [(motor, 2), (header, 10)] {
                    link.send(&Message::GetVariables {
                        dest: 1,
                        start,
                        length,
                    })
                    .unwrap();
                    reads.fetch_add(1, Ordering::Relaxed);
                }
                while let Ok(Some(_)) = link.try_recv() {}
                std::thread::sleep(Duration::from_millis(5));
            }
        })
    };
    let start = pose_of(&sim, 0);
    let program = "up rotate_left up forward_right";
    let o = hpl(
        &claims,
        &["run", "--program", program, "--robot", &robot, "--json"],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let (cm, deg) = off_ideal(start, program, pose_of(&sim, 0));
    println!(
        "with a foreign client reading: the run ends {cm:.2} cm / {deg:.2}° from the ideal pose"
    );
    assert!(cm < 1.5 && deg < 3.0, "{cm} cm, {deg}°");
    // Ctrl-C while the foreign client reads: the stop is confirmed, never a stale reply.
    for _ in 0..3 {
        sim.set_pose(Pose {
            x: 30.0,
            y: 40.0,
            angle: 0.0,
        })
        .unwrap();
        let child = spawn_run(&claims, &robot, "up up up up up");
        wait_until_moved(&sim, 0, 2.0);
        kill(Pid::from_raw(child.id() as i32), Signal::SIGINT).unwrap();
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(130), "{}", text(&o.stderr));
        assert!(
            !text(&o.stderr).contains("read back"),
            "{}",
            text(&o.stderr)
        );
    }
    stop.store(true, Ordering::Relaxed);
    reader.join().unwrap();
    println!(
        "the foreign client sent {} reads during the runs",
        reads.load(Ordering::Relaxed)
    );
    assert!(reads.load(Ordering::Relaxed) > 500);
    assert_eq!(motors(&node_of(&sim, 0, 1)), (0, 0));
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn calibrate_ground_keeps_the_readings_in_the_named_robots_profile() {
    if std::env::var("HPL_SIM").as_deref() != Ok("1") {
        panic!("run `bash scripts/sim/run-tests.sh` (it sets HPL_SIM=1)");
    }
    // The patch strip printed faded, as by a weak printer: black comes out 25 % grey.
    let faded = |g: f64| 0.25 + 0.67 * g;
    let strip = hpl_calibration::PatchStrip::default();
    const MARGIN_CM: f64 = 5.0;
    let (width, height) = strip.ground_size_cm(MARGIN_CM);
    let (x, y) = strip.ground_start_cm(MARGIN_CM);
    let world = World {
        width,
        height,
        robot: Pose { x, y, angle: 0.0 },
        more_robots: Vec::new(),
        ground_png: Some(strip.ground_png(10.0, MARGIN_CM, faded).unwrap()),
    };
    let sim = Playground::start(&world).unwrap_or_else(|e| panic!("cannot start: {e}"));
    let claims = claims();
    std::fs::write(
        claims.path().join("robots.toml"),
        format!("[blue]\naddress = \"{}\"\n", sim.address()),
    )
    .unwrap();
    let o = hpl(&claims, &["calibrate", "--robot", "blue", "--ground"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("robot blue's profile"),
        "{}",
        text(&o.stdout)
    );
    let kept = claims.path().join("profiles/blue.json");
    let profile: RobotProfile =
        serde_json::from_str(&std::fs::read_to_string(&kept).unwrap()).unwrap();
    let mut worst: f64 = 0.0;
    for &(gray, reading) in &profile.ground.patches {
        let model = hpl_core::energy::ground_reading(faded(gray));
        worst = worst.max((reading - model).abs() / model * 100.0);
    }
    let rule = profile.energy_rule();
    println!(
        "hpl calibrate --ground: patches within {worst:.2} % of the sensor model on the faded print; rule white {} black {}",
        rule.white, rule.black
    );
    assert!(worst < 5.0, "{worst} %");
    assert!(rule.black > 150, "black reads {}", rule.black);
}

/// A playground for `task`'s map, the robot at the task's start; on plain white ground
/// instead of the map's when `white` (a robot put on the wrong sheet).
fn task_playground(task: &str, white: bool) -> Playground {
    if std::env::var("HPL_SIM").as_deref() != Ok("1") {
        panic!("run `bash scripts/sim/run-tests.sh` (it sets HPL_SIM=1)");
    }
    let t = hpl_playground::tasks::find(task).unwrap();
    let map = t.load_map().unwrap();
    let world = helpers::world(
        map.width(),
        map.height(),
        t.start(&map).unwrap(),
        (!white).then(|| hpl_playground::world::texture_png(&map).unwrap()),
    );
    Playground::start(&world).unwrap_or_else(|e| panic!("cannot start the playground: {e}"))
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn a_task_run_on_the_robot_gets_the_tasks_verdict() {
    let claims = claims();
    let program = "up up forward_left up";
    for white in [false, true] {
        let sim = task_playground("luzern-cheap", white);
        let robot = sim.address().to_string();
        let o = hpl(
            &claims,
            &[
                "run",
                "--task",
                "luzern-cheap",
                "--program",
                program,
                "--robot",
                &robot,
                "--json",
            ],
        );
        let v: Value = serde_json::from_slice(&o.stdout)
            .unwrap_or_else(|e| panic!("{e}: {}", text(&o.stderr)));
        let got = pose_of(&sim, 0);
        let predicted = &v["predicted_end"];
        let real_off = (got.x - predicted["x"].as_f64().unwrap())
            .hypot(got.y - predicted["y"].as_f64().unwrap());
        println!(
            "task on the robot ({}): exit {:?}, passed {}, energy {} vs {} predicted, estimate {:.2} cm / {:.2}° from the predicted end (the playground's pose {real_off:.2} cm), differences {}",
            if white {
                "on white ground"
            } else {
                "on the map"
            },
            o.status.code(),
            v["task"]["passed"],
            v["energy_used"],
            v["task"]["predicted_energy_used"],
            v["estimate_off_cm"].as_f64().unwrap(),
            v["estimate_off_deg"].as_f64().unwrap(),
            v["differences"]
        );
        assert_eq!(v["outcome"], "finished");
        assert_eq!(v["task"]["task"], "luzern-cheap");
        assert!(v["estimate_off_cm"].as_f64().unwrap() < 2.2);
        assert!(real_off < 1.5, "{real_off} cm");
        if white {
            // The robot reads white where the map is grey: it uses less energy than the
            // check predicts, so the verdict is not confirmed.
            assert_eq!(o.status.code(), Some(6), "{}", text(&o.stderr));
            assert_eq!(v["task"]["passed"], false);
            assert_eq!(v["task"]["confirmed_by_the_robot"], false);
            assert!(v["differences"][0].as_str().unwrap().contains("energy"));
            assert!(
                text(&o.stderr).contains("not confirmed"),
                "{}",
                text(&o.stderr)
            );
            assert!(v["task"].get("child").is_none(), "{v}");
        } else {
            assert!(o.status.success(), "{}", text(&o.stderr));
            assert_eq!(v["task"]["passed"], true);
            assert_eq!(v["task"]["confirmed_by_the_robot"], true);
            assert_eq!(v["as_predicted"], true);
            assert!(v["task"]["child"]["headline"].is_string(), "{v}");
        }
    }
}

/// One HTTP/1.1 request to `host`: the status and the body as JSON (`Null` when it is none).
fn http(
    host: &str,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: &[u8],
) -> (u16, Value) {
    use std::io::{Read, Write};
    let mut stream = std::net::TcpStream::connect(host).unwrap();
    let mut head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\nContent-Length: {}\r\n",
        body.len()
    );
    for (k, v) in headers {
        head.push_str(&format!("{k}: {v}\r\n"));
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes()).unwrap();
    stream.write_all(body).unwrap();
    let mut answer = Vec::new();
    stream.read_to_end(&mut answer).unwrap();
    let answer = text(&answer);
    let status = answer.split_whitespace().nth(1).unwrap().parse().unwrap();
    let body = answer.split_once("\r\n\r\n").map_or("", |(_, b)| b);
    (status, serde_json::from_str(body).unwrap_or(Value::Null))
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn a_server_killed_mid_run_leaves_the_robot_to_its_watchdog() {
    use std::io::{BufRead, BufReader};
    let sim = playground(&starts(1), Vec::new());
    let claims = claims();
    let data = tempfile::tempdir().unwrap();
    let robot = format!("{}#1", sim.address());
    let mut server = Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args([
            "serve",
            "--addr",
            "127.0.0.1:0",
            "--robot",
            &robot,
            "--data",
        ])
        .arg(data.path())
        .env("HPL_CLAIMS_DIR", claims.path())
        .env("HPL_ROBOTS", claims.path().join("robots.toml"))
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("hpl serve");
    let first = BufReader::new(server.stdout.take().unwrap())
        .lines()
        .next()
        .unwrap()
        .unwrap();
    let url = first
        .strip_prefix("teacher: http://")
        .expect("the teacher's link");
    let host = url.split('/').next().unwrap().to_owned();
    let token = url.split("token=").nth(1).unwrap().to_owned();
    let bearer = format!("Bearer {token}");
    let teacher = [("Authorization", bearer.as_str())];
    // The teacher adds a group and pairs the robot with it.
    let (status, _) = http(&host, "POST", "/teacher/groups", &teacher, b"");
    assert_eq!(status, 303);
    let (_, board) = http(&host, "GET", "/api/teacher/board", &teacher, b"");
    let group = &board["groups"][0];
    let (id, code) = (
        group["id"].as_i64().unwrap(),
        group["code"].as_str().unwrap().to_owned(),
    );
    let json = [
        ("Authorization", bearer.as_str()),
        ("Content-Type", "application/json"),
    ];
    let (status, _) = http(
        &host,
        "POST",
        &format!("/api/teacher/groups/{id}/robot"),
        &json,
        format!("{{\"robot\": \"{robot}\"}}").as_bytes(),
    );
    assert_eq!(status, 200);
    let start = Instant::now();
    while http(&host, "GET", "/api/teacher/board", &teacher, b"").1["robots"][0]["online"] != true {
        assert!(start.elapsed() < WAIT * 3, "the robot does not answer");
        std::thread::sleep(Duration::from_millis(100));
    }
    // The group photographs its sheet and keeps four arrows, all ↑.
    let photo = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/sheet.jpg"
    ))
    .unwrap();
    let mut body =
        b"--b\r\nContent-Disposition: form-data; name=\"photo\"; filename=\"a.jpg\"\r\n\r\n"
            .to_vec();
    body.extend(&photo);
    body.extend(b"\r\n--b--\r\n");
    let form = [("Content-Type", "multipart/form-data; boundary=b")];
    let (status, read) = http(
        &host,
        "POST",
        &format!("/api/groups/{code}/photos"),
        &form,
        &body,
    );
    assert_eq!(status, 200, "{read}");
    let attempt = read["attempt"].as_i64().unwrap();
    for position in 1..=8 {
        let symbol = if position <= 4 { "\"up\"" } else { "null" };
        let (status, _) = http(
            &host,
            "POST",
            &format!("/api/groups/{code}/attempts/{attempt}/corrections"),
            &[("Content-Type", "application/json")],
            format!("{{\"position\": {position}, \"symbol\": {symbol}}}").as_bytes(),
        );
        assert_eq!(status, 200);
    }
    let (status, _) = http(
        &host,
        "POST",
        &format!("/api/groups/{code}/attempts/{attempt}/run"),
        &[],
        b"",
    );
    assert_eq!(status, 202);
    wait_until_moved(&sim, 0, 3.0);
    // The laptop's server dies mid-run.
    let killed = Instant::now();
    kill(Pid::from_raw(server.id() as i32), Signal::SIGKILL).unwrap();
    server.wait().unwrap();
    let still = time_until_still(&sim, 0, killed);
    println!(
        "hpl serve killed mid-run: the robot still {} ms later (its watchdog)",
        still.as_millis()
    );
    assert!(
        still < Duration::from_millis(1500),
        "the robot drove on for {still:?}"
    );
}
