//! The class's robots, one driver each: simulated demo robots, and Thymios reached through
//! `hpl-robot` (USB, a wireless dongle, or `tcp:` behind `asebaswitch`).
//!
//! Each robot has its own driver (a tokio task for a demo robot, a thread for a Thymio, whose
//! driver is blocking), fed by a queue of commands, so that six robots drive at once without
//! waiting for each other. Stop does not queue: it sets the robot's cancel flag, which the
//! run loop sees within milliseconds (a Thymio's motors are then set to 0 and read back), so
//! Stop and STOP ALL always go through, even while a driver is busy. A Thymio's claim (one
//! program per robot, `hpl_robot::claim`) is taken for each run, so `hpl run` and the server
//! never drive the same robot at once. While idle, a Thymio driver looks every few seconds
//! whether the robot answers, so a link that drops shows on the pages and a robot that comes
//! back is used again. A server killed mid-run leaves the robot to its watchdog, which stops
//! the motors within 0.6 s.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::Duration;

use hpl_core::{EnergyRule, Program, RobotProfile};
use hpl_playground::tasks::Task;
use hpl_robot::NodeAddress;
use hpl_words::Language;
use serde::Serialize;
use serde_json::json;

use crate::events::{Event, Events};
use crate::lock;
use crate::store::Store;

/// How long a demo robot takes over one step by default.
pub const DEMO_STEP: Duration = Duration::from_millis(700);

/// How often an idle Thymio driver looks whether its robot answers.
const HEALTH_EVERY: Duration = Duration::from_secs(3);

/// How long a Thymio may take to answer when it is reached.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(3);

/// A robot's kind.
#[derive(Debug, Clone, PartialEq)]
pub enum RobotKind {
    /// A simulated robot of a demo class.
    Demo,
    /// A Thymio at an address, with its profile.
    Thymio {
        /// Where it is.
        address: NodeAddress,
        /// Its profile (its own from the robots file, else the default).
        profile: Box<RobotProfile>,
    },
}

/// What the pages show of a robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotStatus {
    /// Its key: `demo:N`, or its address `ADDR#N`.
    pub key: String,
    /// What the class calls it: its name in the robots file, else the key.
    pub label: String,
    /// `demo` or `thymio`.
    pub kind: &'static str,
    /// Whether it answered when last asked.
    pub online: bool,
    /// The attempt it is running.
    pub running: Option<i64>,
    /// Why it is offline or the last run failed, in words.
    pub problem: Option<String>,
}

/// A run to drive.
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// The attempt.
    pub attempt: i64,
    /// Its group.
    pub group: i64,
    /// The program.
    pub program: Program,
    /// The task it is for.
    pub task: Task,
    /// The group's language, for the verdict's words.
    pub language: Language,
}

/// Why a run was not started.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FleetError {
    /// No robot has this key.
    #[error("there is no robot {0}")]
    Unknown(String),
    /// The robot is running another attempt.
    #[error("the robot is busy with another run")]
    Busy,
    /// The robot does not answer.
    #[error("the robot does not answer")]
    Offline,
}

enum Command {
    Run(Box<RunRequest>),
    Identify,
}

struct Robot {
    kind: RobotKind,
    status: Mutex<RobotStatus>,
    cancel: Arc<AtomicBool>,
    commands: Mutex<Option<Sender>>,
}

enum Sender {
    Demo(tokio::sync::mpsc::UnboundedSender<Command>),
    Thymio(mpsc::Sender<Command>),
}

impl Sender {
    fn send(&self, command: Command) -> bool {
        match self {
            Sender::Demo(s) => s.send(command).is_ok(),
            Sender::Thymio(s) => s.send(command).is_ok(),
        }
    }
}

/// What every driver needs: where results go and who hears of them.
#[derive(Clone)]
struct Shared {
    store: Arc<Store>,
    events: Events,
    demo_step: Duration,
}

/// The robots and their drivers.
pub struct Fleet {
    robots: BTreeMap<String, Arc<Robot>>,
    shared: Shared,
}

impl std::fmt::Debug for Fleet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fleet")
            .field("robots", &self.robots.keys().collect::<Vec<_>>())
            .finish()
    }
}

/// A robot to drive: its key, its label, its kind.
#[derive(Debug, Clone)]
pub struct RobotSpec {
    /// Its key (see [`RobotStatus::key`]).
    pub key: String,
    /// What the class calls it.
    pub label: String,
    /// What it is.
    pub kind: RobotKind,
}

impl RobotSpec {
    /// The demo robot number `n` (from 1).
    pub fn demo(n: usize) -> RobotSpec {
        RobotSpec {
            key: format!("demo:{n}"),
            label: format!("demo {n}"),
            kind: RobotKind::Demo,
        }
    }
}

impl Fleet {
    /// Starts a driver for each robot (on the current tokio runtime). Demo robots step every
    /// `demo_step`.
    pub fn start(
        specs: Vec<RobotSpec>,
        store: Arc<Store>,
        events: Events,
        demo_step: Duration,
    ) -> Fleet {
        let shared = Shared {
            store,
            events,
            demo_step,
        };
        let mut robots = BTreeMap::new();
        for spec in specs {
            let demo = spec.kind == RobotKind::Demo;
            let robot = Arc::new(Robot {
                status: Mutex::new(RobotStatus {
                    key: spec.key.clone(),
                    label: spec.label.clone(),
                    kind: if demo { "demo" } else { "thymio" },
                    online: demo,
                    running: None,
                    problem: None,
                }),
                kind: spec.kind,
                cancel: Arc::new(AtomicBool::new(false)),
                commands: Mutex::new(None),
            });
            let sender = if demo {
                let (tx, rx) = tokio::sync::mpsc::unbounded_channel();
                tokio::spawn(demo_driver(Arc::clone(&robot), rx, shared.clone()));
                Sender::Demo(tx)
            } else {
                let (tx, rx) = mpsc::channel();
                let robot_for_thread = Arc::clone(&robot);
                let shared = shared.clone();
                std::thread::Builder::new()
                    .name(format!("robot {}", spec.key))
                    .spawn(move || thymio_driver(robot_for_thread, rx, shared))
                    .expect("a thread for the robot's driver");
                Sender::Thymio(tx)
            };
            *lock(&robot.commands) = Some(sender);
            robots.insert(spec.key, robot);
        }
        Fleet { robots, shared }
    }

    /// Every robot's status, by key.
    pub fn statuses(&self) -> Vec<RobotStatus> {
        self.robots
            .values()
            .map(|r| lock(&r.status).clone())
            .collect()
    }

    /// One robot's status.
    pub fn status(&self, key: &str) -> Option<RobotStatus> {
        self.robots.get(key).map(|r| lock(&r.status).clone())
    }

    /// Starts `request` on the robot `key`: the attempt is marked running, the driver drives
    /// it and records how it ended.
    ///
    /// # Errors
    /// [`FleetError`] when the robot is unknown, busy or offline.
    pub fn run(&self, key: &str, request: RunRequest) -> Result<(), FleetError> {
        let robot = self
            .robots
            .get(key)
            .ok_or_else(|| FleetError::Unknown(key.to_owned()))?;
        {
            let mut status = lock(&robot.status);
            if status.running.is_some() {
                return Err(FleetError::Busy);
            }
            if !status.online {
                return Err(FleetError::Offline);
            }
            status.running = Some(request.attempt);
        }
        robot.cancel.store(false, Ordering::SeqCst);
        if let Err(e) = self.shared.store.start_run(request.attempt, key) {
            lock(&robot.status).running = None;
            log(&format!("could not record the start of a run: {e}"));
            return Err(FleetError::Offline);
        }
        let sent = lock(&robot.commands)
            .as_ref()
            .is_some_and(|s| s.send(Command::Run(Box::new(request.clone()))));
        if !sent {
            lock(&robot.status).running = None;
            finish(&self.shared, &request, "failed", None);
            return Err(FleetError::Offline);
        }
        Ok(())
    }

    /// Stops the robot `key` at once (nothing when it is not running). Whether it was running.
    pub fn stop(&self, key: &str) -> bool {
        let Some(robot) = self.robots.get(key) else {
            return false;
        };
        robot.cancel.store(true, Ordering::SeqCst);
        lock(&robot.status).running.is_some()
    }

    /// Stops every robot at once. How many were running.
    pub fn stop_all(&self) -> usize {
        self.robots.keys().filter(|key| self.stop(key)).count()
    }

    /// Makes the robot `key` light up and beep, so the teacher knows which it is (a demo robot
    /// has nothing to light).
    ///
    /// # Errors
    /// [`FleetError`] when it is unknown or running.
    pub fn identify(&self, key: &str) -> Result<(), FleetError> {
        let robot = self
            .robots
            .get(key)
            .ok_or_else(|| FleetError::Unknown(key.to_owned()))?;
        if lock(&robot.status).running.is_some() {
            return Err(FleetError::Busy);
        }
        if let Some(sender) = lock(&robot.commands).as_ref() {
            sender.send(Command::Identify);
        }
        Ok(())
    }

    /// Stops every robot and ends the drivers (the server is shutting down). Waits up to
    /// `grace` for running robots to confirm their stop.
    pub async fn shut_down(&self, grace: Duration) {
        self.stop_all();
        for robot in self.robots.values() {
            lock(&robot.commands).take();
        }
        let deadline = tokio::time::Instant::now() + grace;
        while self
            .robots
            .values()
            .any(|r| lock(&r.status).running.is_some())
            && tokio::time::Instant::now() < deadline
        {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }
}

fn log(line: &str) {
    eprintln!("hpl serve: {line}");
}

/// The verdict of `request` as the simulator sees it: `{"verdict": <hpl sim --json>, "task":
/// <hpl tasks check --json>}`, the energy used and whether the task passed.
fn simulated_verdict(
    request: &RunRequest,
    profile: &RobotProfile,
    rule: &EnergyRule,
) -> Result<(serde_json::Value, i64, bool, hpl_app::SimReport), String> {
    let task = &request.task;
    let report = hpl_app::check_task(task, &request.program, profile, rule, request.language)
        .map_err(|e| e.to_string())?;
    let start = task.start(&report.map).map_err(|e| e.to_string())?;
    let sim = hpl_app::simulate(
        &request.program,
        profile,
        rule,
        &hpl_app::SimRequest {
            map: &report.map,
            from: start,
            to: Some(&task.to),
            language: request.language,
        },
    )
    .map_err(|e| e.to_string())?;
    let value = json!({"verdict": &sim, "task": report.json()});
    Ok((
        value,
        i64::from(report.check.energy_used),
        report.check.passed,
        sim,
    ))
}

/// Records how `request` ended and tells the pages.
fn finish(
    shared: &Shared,
    request: &RunRequest,
    state: &str,
    verdict: Option<(serde_json::Value, i64, bool)>,
) {
    let (result, energy, passed) = match verdict {
        Some((value, energy, passed)) => (Some(value.to_string()), Some(energy), Some(passed)),
        None => (None, None, None),
    };
    if let Err(e) =
        shared
            .store
            .finish_run(request.attempt, state, result.as_deref(), energy, passed)
    {
        log(&format!(
            "could not record the end of attempt {}: {e}",
            request.attempt
        ));
    }
    shared.events.send(Event::Ended {
        group: request.group,
        attempt: request.attempt,
        state: state.to_owned(),
    });
}

async fn demo_driver(
    robot: Arc<Robot>,
    mut commands: tokio::sync::mpsc::UnboundedReceiver<Command>,
    shared: Shared,
) {
    while let Some(command) = commands.recv().await {
        let Command::Run(request) = command else {
            continue;
        };
        let profile = RobotProfile::default();
        let rule = profile.energy_rule();
        let for_sim = request.clone();
        let verdict = tokio::task::spawn_blocking(move || {
            simulated_verdict(&for_sim, &profile, &rule).map(|v| (v, rule.capacity))
        })
        .await;
        let (verdict, capacity) = match verdict {
            Ok(Ok(v)) => v,
            Ok(Err(e)) => {
                lock(&robot.status).problem = Some(e);
                lock(&robot.status).running = None;
                finish(&shared, &request, "failed", None);
                continue;
            }
            Err(_) => {
                lock(&robot.status).running = None;
                finish(&shared, &request, "failed", None);
                continue;
            }
        };
        let (value, energy, passed, sim) = verdict;
        let steps = request.program.len();
        shared.events.send(Event::Started {
            group: request.group,
            attempt: request.attempt,
            steps,
        });
        let mut energy_left = f64::from(capacity);
        let mut stopped = false;
        for (i, step) in sim.result.steps.iter().enumerate() {
            shared.events.send(Event::Step {
                group: request.group,
                attempt: request.attempt,
                step: i + 1,
                steps,
                energy: energy_left / f64::from(capacity.max(1)),
            });
            energy_left = f64::from(step.energy_left);
            // The step takes its time unless Stop comes.
            let started = tokio::time::Instant::now();
            while started.elapsed() < shared.demo_step {
                if robot.cancel.load(Ordering::SeqCst) {
                    stopped = true;
                    break;
                }
                tokio::time::sleep(Duration::from_millis(10).min(shared.demo_step)).await;
            }
            if stopped {
                break;
            }
        }
        lock(&robot.status).running = None;
        if stopped {
            finish(&shared, &request, "stopped", None);
        } else {
            finish(&shared, &request, "done", Some((value, energy, passed)));
        }
    }
}

fn set_online(robot: &Robot, shared: &Shared, online: bool, problem: Option<String>) {
    let changed = {
        let mut status = lock(&robot.status);
        let changed = status.online != online;
        status.online = online;
        status.problem = problem;
        changed
    };
    if changed {
        let key = lock(&robot.status).key.clone();
        let group = shared.store.paired_group(&key).ok().flatten();
        shared.events.send(Event::Robot {
            robot: key,
            online,
            group,
        });
    }
}

fn thymio_driver(robot: Arc<Robot>, commands: mpsc::Receiver<Command>, shared: Shared) {
    let RobotKind::Thymio { address, profile } = robot.kind.clone() else {
        return;
    };
    check_health(&robot, &shared, &address);
    loop {
        match commands.recv_timeout(HEALTH_EVERY) {
            Ok(Command::Run(request)) => {
                let outcome = drive(&robot, &shared, &address, &profile, &request);
                lock(&robot.status).running = None;
                match outcome {
                    Ok((state, verdict)) => {
                        set_online(&robot, &shared, true, None);
                        finish(&shared, &request, state, verdict);
                    }
                    Err((lost, message)) => {
                        log(&format!("{}: {message}", address));
                        set_online(&robot, &shared, !lost, Some(message));
                        finish(&shared, &request, "failed", None);
                    }
                }
            }
            Ok(Command::Identify) => {
                let result =
                    hpl_robot::Node::connect_to(&address, CONNECT_TIMEOUT).and_then(|mut node| {
                        let _claim = hpl_robot::runner::claim(&mut node, "hpl serve")?;
                        hpl_robot::runner::identify(&mut node)?;
                        node.close()
                    });
                if let Err(e) = result {
                    set_online(&robot, &shared, !e.is_link_lost(), Some(e.to_string()));
                }
            }
            Err(mpsc::RecvTimeoutError::Timeout) => check_health(&robot, &shared, &address),
            Err(mpsc::RecvTimeoutError::Disconnected) => return,
        }
    }
}

/// Whether the robot answers (a read-only look: nothing is written to it).
fn check_health(robot: &Robot, shared: &Shared, address: &NodeAddress) {
    match hpl_robot::Node::connect_to(address, CONNECT_TIMEOUT) {
        Ok(node) => {
            let _ = node.close();
            set_online(robot, shared, true, None);
        }
        Err(e) => set_online(robot, shared, false, Some(e.to_string())),
    }
}

type DriveResult = Result<(&'static str, Option<(serde_json::Value, i64, bool)>), (bool, String)>;

/// One run on a Thymio: connect, claim, upload, drive with progress, and the verdict. The
/// motors are at 0 on every path (the runner's promise); `Err((link lost, message))`.
fn drive(
    robot: &Robot,
    shared: &Shared,
    address: &NodeAddress,
    profile: &RobotProfile,
    request: &RunRequest,
) -> DriveResult {
    use hpl_app::robot_check;
    use hpl_robot::runner::{Outcome, RunOptions, StepRunner};
    let failed = |e: hpl_robot::Error| (e.is_link_lost(), e.to_string());
    let rule = profile.energy_rule();
    let mut node = hpl_robot::Node::connect_to(address, CONNECT_TIMEOUT).map_err(failed)?;
    let _claim = hpl_robot::runner::claim(&mut node, "hpl serve").map_err(failed)?;
    let runner = StepRunner::upload(
        &mut node,
        RunOptions {
            rule: rule.clone(),
            ..RunOptions::default()
        },
    )
    .map_err(failed)?;
    let segments = hpl_core::motion::segments(&request.program.symbols, profile);
    let steps = request.program.len();
    shared.events.send(Event::Started {
        group: request.group,
        attempt: request.attempt,
        steps,
    });
    let mut last_step = 0;
    let capacity = f64::from(rule.capacity.max(1));
    let report = runner.run(&mut node, &segments, &robot.cancel, |p| {
        let step = usize::from(p.step);
        if step != last_step && step >= 1 {
            last_step = step;
            shared.events.send(Event::Step {
                group: request.group,
                attempt: request.attempt,
                step,
                steps,
                energy: f64::from(p.energy) / capacity,
            });
        }
    });
    let report = report.map_err(failed)?;
    node.close().map_err(failed)?;
    match report.outcome {
        Outcome::Finished | Outcome::OutOfEnergy => {
            let verdict = simulated_verdict(request, profile, &rule).map_err(|e| (false, e))?;
            let (mut value, _, passed, _) = verdict;
            // The robot's odometry, energy and ending against the prediction, as `hpl run
            // --task --robot` checks them: a robot that did not do what was predicted (not
            // calibrated, not on the map) is told to the teacher.
            let prediction = robot_check::predict(
                Some(&request.task.id),
                &request.program,
                &segments,
                profile,
                &rule,
            )
            .map_err(|e| (false, e.to_string()))?;
            let compared = robot_check::compare(&prediction, &report, &segments, profile);
            let mut robot_json = robot_check::comparison_json(&prediction, &compared);
            robot_json.insert("energy_used".into(), json!(report.energy_used));
            robot_json.insert("outcome".into(), json!(report.outcome.describe()));
            robot_json.insert("seconds".into(), json!(report.wall.as_secs_f64()));
            value["robot"] = serde_json::Value::Object(robot_json);
            Ok(("done", Some((value, i64::from(report.energy_used), passed))))
        }
        Outcome::Cancelled | Outcome::StoppedElsewhere => Ok(("stopped", None)),
        Outcome::HostLost => Err((true, report.outcome.describe().to_owned())),
    }
}
