//! Exported `.aesl` programs against the real Aseba playground: the file is compiled and
//! loaded by Aseba's own `asebamassloader` (through the switch), runs with no host, and must
//! end where the ideal geometry says, with the energy the rule predicts, and where the uploaded
//! bytecode of the same steps ends in the same world; running out of energy stops it; and the
//! largest table fits the playground's 1000-instruction budget of the init event.
//!
//! These are `#[ignore]`d and run by `scripts/sim/run-tests.sh` inside a private network
//! namespace. Measured figures are printed (`--nocapture`).

#![cfg(target_os = "linux")]

use std::process::Command;
use std::time::{Duration, Instant};

use hpl_aseba::Message;
use hpl_core::{EnergyRule, Program, RobotProfile, Symbol, motion};
use hpl_robot::Node;
use hpl_robot::runner::{Outcome, RunOptions, StepRunner};
use hpl_robot_testkit::Playground;
use hpl_step_program::aesl;
use hpl_step_program::{MAX_STEPS, RobotState, offset, table_words};

use hpl_robot_testkit::helpers::{
    assert_energy_as_predicted, assert_stopped, connect, ground, ideal_end, launch, never, pose,
    pose_text, predicted_on_white, world,
};

/// The program of the exported runs: arcs and turns both ways, within a 180 cm square from
/// (60, 60).
const EIGHT_STEPS: &str =
    "up forward_left rotate_right up rotate_left forward_right down rotate_right";

/// Writes the `.aesl` file into the simulator's folder and loads it with Aseba's own
/// `asebamassloader`, through the switch. Returns the number of bytecode words it reports.
fn load(sim: &Playground, aesl_text: &str) -> usize {
    let file = sim.dir().join("exported.aesl");
    std::fs::write(&file, aesl_text).unwrap();
    let target = format!("tcp:127.0.0.1;{}", sim.switch_port());
    let out = Command::new("timeout")
        .arg("20")
        .arg("asebamassloader")
        .arg("--once")
        .arg(&file)
        .arg(&target)
        .output()
        .expect("cannot run asebamassloader");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let words = loaded_words(&stderr).unwrap_or_else(|| {
        panic!(
            "asebamassloader did not load the program ({}):\n{stderr}{}\n---- source:\n{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            numbered(aesl_text)
        )
    });
    assert!(
        out.status.success(),
        "asebamassloader: {}\n{stderr}",
        out.status
    );
    words
}

/// The word count in asebamassloader's "! N bytecodes loaded to target thymio-II, …".
fn loaded_words(stderr: &str) -> Option<usize> {
    let before = &stderr[..stderr.find(" bytecodes loaded")?];
    before.rsplit(' ').next()?.parse().ok()
}

/// The text with line numbers, to read a compiler error's line:column against.
fn numbered(text: &str) -> String {
    text.lines()
        .enumerate()
        .map(|(i, l)| format!("{:4} {l}\n", i + 1))
        .collect()
}

/// The VM's error reports among the messages that arrived (the switch forwards everything).
fn vm_errors(node: &mut Node, errors: &mut Vec<Message>) {
    while let Ok(Some(m)) = node.next_message(Duration::ZERO) {
        if matches!(
            m,
            Message::ArrayAccessOutOfBounds { .. }
                | Message::DivisionByZero { .. }
                | Message::EventExecutionKilled { .. }
                | Message::NodeSpecificError { .. }
        ) {
            errors.push(m);
        }
    }
}

/// Follows the pose until the robot has left `from` and then stayed still for 0.6 s (it may
/// already have done both while `asebamassloader` was finishing), at most `bound` after
/// `start`; returns the final pose and the time from `start` to the end of the motion (to
/// 0.1 s).
fn wait_until_still(
    sim: &Playground,
    node: &mut Node,
    errors: &mut Vec<Message>,
    from: motion::Pose,
    (start, bound): (Instant, Duration),
) -> (motion::Pose, Duration) {
    let mut last = pose(sim);
    let mut moved = last.distance(&from) > 0.05 || last.heading_error_deg(&from) > 0.5;
    let mut still_since: Option<Instant> = None;
    let mut moving_until = start;
    loop {
        std::thread::sleep(Duration::from_millis(100));
        vm_errors(node, errors);
        let p = pose(sim);
        let changed = p.distance(&last) > 0.002 || p.heading_error_deg(&last) > 0.01;
        if changed {
            moved = true;
            still_since = None;
            moving_until = Instant::now();
        } else if moved {
            let since = *still_since.get_or_insert_with(Instant::now);
            if since.elapsed() >= Duration::from_millis(600) {
                return (p, moving_until - start);
            }
        }
        assert!(
            start.elapsed() < bound,
            "the robot did not stop within {bound:?} (moved: {moved}); at {p:?}"
        );
        last = p;
    }
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn an_exported_program_drives_by_itself_to_the_ideal_pose_with_the_predicted_energy() {
    let profile = RobotProfile::default();
    let program: Program = EIGHT_STEPS.parse().unwrap();
    assert_eq!(program.len(), 8);
    let start = motion::Pose::new_deg(60.0, 60.0, 0.0);
    let the_world = world(180.0, 180.0, start, None);
    let want = ideal_end(&the_world, &program.symbols, &profile);
    let segments = motion::segments(&program.symbols, &profile);
    let rule = EnergyRule::default();
    let file = aesl::export(&segments, &rule, &program.to_string()).unwrap();

    let sim = launch(&the_world);
    // Connected first, to hear every VM error report of the run.
    let mut node = connect(&sim);
    let base = node.description().user_variables_start();
    let mut errors = Vec::new();
    let t0 = Instant::now();
    let words = load(&sim, &file);
    let ticks: u32 = segments.iter().map(|s| u32::from(s.ticks)).sum();
    let bound = Duration::from_secs_f64(f64::from(ticks) / 100.0 / 0.9 + 20.0);
    let (got, moving) = wait_until_still(&sim, &mut node, &mut errors, start, (t0, bound));

    let vars = node.read_memory(base, offset::TABLE).unwrap();
    let at = |o: u16| vars[usize::from(o)];
    let dist = got.distance(&want);
    let heading = got.heading_error_deg(&want);
    let meter = predicted_on_white(&rule, &segments);
    let used = i32::from(rule.capacity) - i32::from(at(offset::ENERGY));
    println!(
        "exported 8-step program ({words} bytecode words): ideal {}, reached {}: {dist:.2} cm, \
         {heading:.2}° off; stopped {:.1} s wall after the upload began ({ticks} ticks on the \
         robot); energy used {used}, the rule predicts {} on white; robot clock {}",
        pose_text(&want),
        pose_text(&got),
        moving.as_secs_f64(),
        meter.used(),
        at(offset::CLOCK),
    );
    assert!(errors.is_empty(), "VM errors: {errors:?}");
    assert_eq!(at(offset::STATE), RobotState::Done as i16, "state");
    assert_eq!(at(offset::STEP), 8);
    assert_eq!(at(offset::N_STEPS), 8);
    assert_eq!(i32::from(at(offset::CLOCK)), ticks as i32);
    assert!(dist < 1.5, "{dist} cm off");
    assert!(heading < 3.0, "{heading}° off");
    assert_energy_as_predicted(used, &meter);
    // The LEDs the program last showed, and the robot stopped.
    let energy = i32::from(at(offset::ENERGY));
    let top = usize::from(offset::TOP);
    let circle = usize::from(offset::CIRCLE);
    assert_eq!(vars[top..top + 3], rule.top_colour(energy).rgb());
    assert_eq!(vars[circle..circle + 8], rule.circle_leds(energy));
    assert_stopped(&mut node, &sim);
}

/// The two renderings of the step program on the same steps in the same world: the uploaded
/// bytecode, driven by the runner, and the exported file, compiled by Aseba's own compiler and
/// running by itself. They tick the same table on the robot's clock and account energy from
/// the same targets and readings; what differs is only where in the playground's 30 ms physics
/// step each one starts.
#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn the_exported_file_and_the_uploaded_bytecode_end_at_the_same_pose_and_energy() {
    let profile = RobotProfile::default();
    let program: Program = EIGHT_STEPS.parse().unwrap();
    let start = motion::Pose::new_deg(60.0, 60.0, 0.0);
    let segments = motion::segments(&program.symbols, &profile);
    let ticks: u32 = segments.iter().map(|s| u32::from(s.ticks)).sum();
    let options = RunOptions::default();
    let rule = options.rule.clone();
    let the_world = || world(180.0, 180.0, start, None);

    // The bytecode, uploaded and driven by the host.
    let (uploaded, uploaded_energy) = {
        let sim = launch(&the_world());
        let mut node = connect(&sim);
        let runner = StepRunner::upload(&mut node, options).unwrap();
        let report = runner.run(&mut node, &segments, &never(), |_| {}).unwrap();
        assert_eq!(report.outcome, Outcome::Finished, "{report:?}");
        assert_eq!(u32::from(report.last.clock), ticks);
        std::thread::sleep(Duration::from_millis(300));
        (pose(&sim), report.last.energy)
    };

    // The exported file, loaded by asebamassloader, in a fresh playground.
    let file = aesl::export(&segments, &rule, &program.to_string()).unwrap();
    let sim = launch(&the_world());
    let mut node = connect(&sim);
    let base = node.description().user_variables_start();
    let mut errors = Vec::new();
    let t0 = Instant::now();
    load(&sim, &file);
    let bound = Duration::from_secs_f64(f64::from(ticks) / 100.0 / 0.9 + 20.0);
    let (exported, _) = wait_until_still(&sim, &mut node, &mut errors, start, (t0, bound));
    let vars = node.read_memory(base, offset::TABLE).unwrap();
    let at = |o: u16| vars[usize::from(o)];
    assert!(errors.is_empty(), "VM errors: {errors:?}");
    assert_eq!(at(offset::STATE), RobotState::Done as i16);
    assert_eq!(i32::from(at(offset::CLOCK)), ticks as i32);

    let dist = exported.distance(&uploaded);
    let heading = exported.heading_error_deg(&uploaded);
    let exported_energy = at(offset::ENERGY);
    println!(
        "the same 8 steps uploaded and exported: uploaded ended at ({:.2}, {:.2}, {:.2}°) with \
         energy {uploaded_energy}, exported at ({:.2}, {:.2}, {:.2}°) with energy \
         {exported_energy}: {dist:.3} cm and {heading:.3}° apart, energy {} apart",
        uploaded.x,
        uploaded.y,
        uploaded.theta_deg(),
        exported.x,
        exported.y,
        exported.theta_deg(),
        (i32::from(uploaded_energy) - i32::from(exported_energy)).abs(),
    );
    // A start up to two ticks apart within a physics step moves each segment's end by at most
    // one step: a few millimetres and a few tenths of a degree over 8 segments.
    assert!(dist < 1.0, "{dist} cm apart");
    assert!(heading < 1.5, "{heading}° apart");
    let used = i32::from(rule.capacity) - i32::from(uploaded_energy);
    assert!(
        (i32::from(uploaded_energy) - i32::from(exported_energy)).abs() <= used / 100,
        "energy {uploaded_energy} uploaded, {exported_energy} exported"
    );
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn an_exported_program_stops_when_the_energy_runs_out() {
    let profile = RobotProfile::default();
    let png = ground(200, 60, |_, _| true);
    let start = motion::Pose::new_deg(30.0, 30.0, 0.0);
    let segments = motion::segments(&[Symbol::Up; 3], &profile);
    let rule = EnergyRule {
        capacity: 2000,
        ..EnergyRule::default()
    };
    let file = aesl::export(&segments, &rule, "up up up").unwrap();
    let sim = launch(&world(200.0, 60.0, start, Some(png)));
    let mut node = connect(&sim);
    let base = node.description().user_variables_start();
    let mut errors = Vec::new();
    let t0 = Instant::now();
    load(&sim, &file);
    let within = (t0, Duration::from_secs(25));
    let (got, _) = wait_until_still(&sim, &mut node, &mut errors, start, within);
    let vars = node.read_memory(base, offset::TABLE).unwrap();
    let at = |o: u16| vars[usize::from(o)];
    let travelled = got.distance(&start);
    // On black, 201 × 2 / 16 = 25 travel × (16 + 3 × 15 or 16) ≈ 1525..1600 cost per tick at
    // 64 per unit: about 24 to 25 units of energy per tick, so 80 to 84 ticks.
    println!(
        "exported program on black ground: out of energy after {} ticks, {travelled:.2} cm from \
         the start, state {}",
        at(offset::CLOCK),
        at(offset::STATE)
    );
    assert!(errors.is_empty(), "VM errors: {errors:?}");
    assert_eq!(at(offset::STATE), RobotState::OutOfEnergy as i16);
    assert_eq!(at(offset::ENERGY), 0);
    assert_eq!(at(offset::STEP), 1);
    assert!(
        (78..=86).contains(&at(offset::CLOCK)),
        "{}",
        at(offset::CLOCK)
    );
    assert!((4.5..6.5).contains(&travelled), "{travelled}");
    let top = usize::from(offset::TOP);
    assert_eq!(vars[top..top + 11], [32, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]);
    assert_stopped(&mut node, &sim);
}

#[test]
#[ignore = "needs the Aseba playground in a private network namespace: run scripts/sim/run-tests.sh"]
fn the_largest_exported_table_fits_the_init_budget() {
    let profile = RobotProfile::default();
    let cycle = [
        Symbol::Up,
        Symbol::RotateLeft,
        Symbol::ForwardRight,
        Symbol::Down,
        Symbol::RotateRight,
        Symbol::ForwardLeft,
    ];
    let symbols: Vec<Symbol> = cycle
        .iter()
        .cycle()
        .take(usize::from(MAX_STEPS))
        .copied()
        .collect();
    let program = Program::new(symbols);
    let segments = motion::segments(&program.symbols, &profile);
    let file = aesl::export(&segments, &EnergyRule::default(), &program.to_string()).unwrap();
    let start = motion::Pose::new_deg(100.0, 100.0, 0.0);
    let sim = launch(&world(200.0, 200.0, start, None));
    let mut node = connect(&sim);
    let base = node.description().user_variables_start();
    let mut errors = Vec::new();
    let words = load(&sim, &file);
    std::thread::sleep(Duration::from_millis(300));
    vm_errors(&mut node, &mut errors);
    let header = node.read_memory(base, offset::TABLE).unwrap();
    let table = node
        .read_memory(base + offset::TABLE, 3 * MAX_STEPS)
        .unwrap();
    println!(
        "128-step export: {words} bytecode words of {}; then: state {}, step {}, clock {}",
        node.description().bytecode_size(),
        header[usize::from(offset::STATE)],
        header[usize::from(offset::STEP)],
        header[usize::from(offset::CLOCK)],
    );
    assert!(errors.is_empty(), "VM errors: {errors:?}");
    // Init ran to its end: the whole table is there and the program is driving.
    assert_eq!(table, table_words(&segments));
    assert_eq!(header[usize::from(offset::N_STEPS)], 128);
    assert_eq!(
        header[usize::from(offset::STATE)],
        RobotState::Running as i16
    );
    // asebamassloader takes a second or two to exit after the upload: a few steps are done.
    assert!((1..=8).contains(&header[usize::from(offset::STEP)]));
    assert!(header[usize::from(offset::CLOCK)] > 30);
    assert!(pose(&sim).distance(&start) > 0.5);
}
