//! The robot commands: `hpl run`, `hpl robot list`, `hpl robot identify`, `hpl stop`,
//! `hpl calibrate`, `hpl export-aesl`. How a robot is named and reached, claimed and stopped
//! on a signal is in [`crate::robots`].
//!
//! Exit codes of `hpl run`: 0 when the program ran to its end, 1 on an error (a busy robot
//! included), 2 when the photo has symbols the model is unsure of (redraw them, or pass
//! `--accept-unsure`), 3 when the robot ran out of energy, 4 when the robot stopped itself
//! because the host went silent, 7 when another client stopped it (`hpl stop`), 130 when it
//! was stopped with Ctrl-C, SIGTERM or SIGHUP. With `--task`, a run that ends (finished or out
//! of energy) gives 0 when the task is passed and the robot did what the check predicts, 6
//! when not. Without a robot (the simulator,
//! [`crate::playground`]): 0, 3, 5 when the robot left the map or ended between places, 6 when
//! a task is not passed.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use hpl_core::motion;
use hpl_robot::runner::{Outcome, Progress, RunOptions, StepRunner, request_stop};
use hpl_robot::{NodeAddress, Roster};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

use crate::args::{LangArg, ModeArg, ModelArg, ProfileArg, RobotArg, TimeoutArg, help};
use crate::playground::{self, SimRequest};
use crate::program::{PhotoOptions, ProgramArgs, UNSURE};
use crate::robots::{self, Chosen};
use hpl_app::robot_check;

/// Talk to Thymio IIs (or the Aseba playground's simulated ones)
#[derive(Args)]
pub struct RobotArgs {
    #[command(subcommand)]
    command: RobotCommand,
}

#[derive(Subcommand)]
enum RobotCommand {
    List(RobotListArgs),
    Identify(IdentifyArgs),
}

impl RobotArgs {
    /// Runs the `hpl robot` subcommand.
    pub fn run(self) -> Result<ExitCode> {
        match self.command {
            RobotCommand::List(list) => list.run(),
            RobotCommand::Identify(identify) => identify.run(),
        }
    }
}

/// List every robot found: each node behind each address, with its name, firmware and
/// whether a run holds it. Only reads: a run under way is not disturbed
#[derive(Args)]
struct RobotListArgs {
    /// Where to look: tcp:HOST:PORT, serial:PATH or a robot's name (repeatable); default:
    /// every serial port (/dev/ttyACM*), every robot of the robots file and tcp:127.0.0.1:33334
    #[arg(long, value_name = "ADDR")]
    robot: Vec<String>,
    /// One JSON array of robots instead of text
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    timeout: TimeoutArg,
}

impl RobotListArgs {
    fn run(self) -> Result<ExitCode> {
        let roster = robots::roster()?;
        let timeout = self.timeout.duration()?;
        let scanning = self.robot.is_empty();
        let targets: Vec<NodeAddress> = if scanning {
            robots::every_address(&roster)
        } else {
            self.robot
                .iter()
                .map(|t| robots::choose(&roster, t, None).map(|c| c.address))
                .collect::<Result<_>>()?
        };
        let mut found = Vec::new();
        let mut failed = false;
        for target in &targets {
            let ids = match robots::nodes_behind(&target.link, timeout) {
                Ok(ids) if ids.is_empty() => {
                    note!("{}: nothing answers", target.link);
                    failed |= !scanning;
                    continue;
                }
                Ok(ids) => ids,
                Err(e) if scanning => {
                    if !matches!(e, hpl_robot::Error::Connect { .. }) {
                        note!("{}: {e}", target.link);
                    }
                    continue;
                }
                Err(e) => {
                    note!("no robot answers at {}: {e}", target.link);
                    failed = true;
                    continue;
                }
            };
            for id in ids
                .into_iter()
                .filter(|id| target.node.is_none_or(|n| n == *id))
            {
                match describe(&roster, &target.link, id, timeout) {
                    Ok(entry) => found.push(entry),
                    Err(e) => {
                        note!("{}#{id}: {e:#}", target.link);
                        failed = true;
                    }
                }
            }
        }
        if self.json {
            out!("{}", serde_json::Value::Array(found))?;
        } else if found.is_empty() {
            note!("no robot found (plug one in, start the playground, or give --robot ADDR)");
        } else {
            for r in &found {
                let busy = match r["holder"].as_str() {
                    Some(h) => format!("busy: {h}"),
                    None => "free".to_owned(),
                };
                let firmware = r["firmware"]
                    .as_i64()
                    .map_or_else(String::new, |f| format!("\tfirmware {f}"));
                out!(
                    "{}\tnode {}\t{}\tprotocol {}{firmware}\t{busy}",
                    r["address"].as_str().unwrap_or_default(),
                    r["node"],
                    r["name"].as_str().unwrap_or_default(),
                    r["protocol"],
                )?;
            }
        }
        Ok(if failed {
            ExitCode::FAILURE
        } else {
            ExitCode::SUCCESS
        })
    }
}

/// One robot of `hpl robot list`, read without writing anything.
fn describe(
    roster: &Roster,
    link: &hpl_robot::RobotAddress,
    id: u16,
    timeout: Duration,
) -> Result<serde_json::Value> {
    let address = NodeAddress::new(link.clone(), Some(id));
    let mut node = hpl_robot::Node::connect_to(&address, timeout)?;
    let d = node.description();
    let (node_name, protocol) = (d.name().to_owned(), d.protocol_version());
    let firmware = match d.variable("_fwversion") {
        Some(_) => node.get_variable("_fwversion")?.first().copied(),
        None => None,
    };
    let holder = robots::holder(&mut node)?;
    let robot = roster.at(&address).map(|r| r.name.clone());
    Ok(json!({
        "address": address.to_string(),
        "node": id,
        "name": robot.clone().unwrap_or_else(|| node_name.clone()),
        "robot": robot,
        "node_name": node_name,
        "port": link.to_string(),
        "protocol": protocol,
        "firmware": firmware,
        "busy": holder.is_some(),
        "holder": holder,
    }))
}

/// Light a robot up in purple and play a sound, to see which one an address leads to
#[derive(Args)]
struct IdentifyArgs {
    /// The robot: ADDR, ADDR#N or a robot's name
    #[arg(value_name = "ADDR")]
    robot: String,
    /// The node behind ADDR, when it leads to several robots
    #[arg(long, value_name = "N")]
    node: Option<u16>,
    #[command(flatten)]
    timeout: TimeoutArg,
}

impl IdentifyArgs {
    fn run(self) -> Result<ExitCode> {
        let roster = robots::roster()?;
        let chosen = robots::choose(&roster, &self.robot, self.node)?;
        let mut node = robots::connect(&chosen, &self.timeout)?;
        let _claim = robots::claim(&mut node, "hpl robot identify")?;
        let lit = hpl_robot::runner::identify(&mut node)
            .map_err(|e| robots::after_failure(&mut node, "cannot light the robot up", e))?;
        let address = node.address().map_or_else(String::new, |a| a.to_string());
        out!(
            "{address}: lit up purple and played a sound{}",
            chosen
                .name
                .as_ref()
                .map_or_else(String::new, |n| format!(" (robot {n})"))
        )?;
        std::thread::sleep(lit);
        node.close()
            .map_err(|e| flat("could not confirm the robot is left stopped", e))?;
        Ok(ExitCode::SUCCESS)
    }
}

/// Stop robots: stop the program of each and write 0 to both motor targets, then confirm.
/// A run under way is told it was stopped. Never refused: it ignores who holds a robot
#[derive(Args)]
pub struct StopArgs {
    /// The robots to stop: ADDR, ADDR#N or a robot's name
    #[arg(value_name = "ADDR")]
    robots: Vec<String>,
    /// Another robot to stop (as ADDR; repeatable)
    #[arg(long = "robot", value_name = "ADDR")]
    more: Vec<String>,
    /// Stop every robot found behind the addresses given, or, with none, every robot found
    /// (serial ports, the robots file, tcp:127.0.0.1:33334)
    #[arg(long)]
    all: bool,
    #[command(flatten)]
    timeout: TimeoutArg,
}

impl StopArgs {
    /// Stops the robots named (or all): for each node, asks a step-program run to stop, stops
    /// whatever program runs (Aseba Stop), writes 0 to both motor targets and reads them back.
    pub fn run(self) -> Result<ExitCode> {
        let roster = robots::roster()?;
        let timeout = self.timeout.duration()?;
        let given: Vec<&String> = self.robots.iter().chain(&self.more).collect();
        if given.is_empty() && !self.all {
            bail!(
                "name the robot to stop (ADDR, ADDR#N or a robot's name, also as --robot ADDR), or give --all"
            );
        }
        let scanning = given.is_empty();
        let targets: Vec<Chosen> = if scanning {
            robots::every_address(&roster)
                .into_iter()
                .map(|address| Chosen {
                    given: address.to_string(),
                    address,
                    name: None,
                    profile_path: None,
                })
                .collect()
        } else {
            given
                .iter()
                .map(|t| robots::choose(&roster, t, None))
                .collect::<Result<_>>()?
        };
        // Every address is asked for its nodes at once, then every node is stopped at once,
        // so that a class's robots stop together rather than one after another.
        let all = self.all;
        let found: Vec<Result<Vec<u16>, String>> = std::thread::scope(|scope| {
            let asks: Vec<_> = targets
                .iter()
                .map(|target| scope.spawn(move || nodes_to_stop(target, all, scanning, timeout)))
                .collect();
            asks.into_iter()
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err("the search failed".to_owned()))
                })
                .collect()
        });
        let mut failures = Vec::new();
        let mut nodes = Vec::new();
        for (target, ids) in targets.iter().zip(found) {
            match ids {
                Ok(ids) if ids.is_empty() => nodes.push(target.address.clone()),
                Ok(ids) => nodes.extend(
                    ids.into_iter()
                        .map(|id| NodeAddress::new(target.address.link.clone(), Some(id))),
                ),
                Err(e) if e.is_empty() => {} // a scanned address where nothing listens
                Err(e) => failures.push(e),
            }
        }
        let results: Vec<Result<(NodeAddress, bool)>> = std::thread::scope(|scope| {
            let stops: Vec<_> = nodes
                .iter()
                .map(|address| scope.spawn(move || stop_one(address, timeout)))
                .collect();
            stops
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|_| bail!("the stop failed")))
                .collect()
        });
        let mut stopped = 0;
        for (address, result) in nodes.iter().zip(results) {
            match result {
                Ok((address, run_told)) => {
                    stopped += 1;
                    let run = if run_told {
                        " (a run was under way: it is told it was stopped)"
                    } else {
                        ""
                    };
                    out!(
                        "{address}: program stopped, motors at 0 (motor.left.target = motor.right.target = 0){run}"
                    )?;
                }
                Err(e) => failures.push(format!("{address}: {e:#}")),
            }
        }
        if scanning && stopped == 0 && failures.is_empty() {
            failures.push("no robot found to stop".to_owned());
        }
        if failures.is_empty() {
            return Ok(ExitCode::SUCCESS);
        }
        let all = failures.join("\n");
        Err(anyhow::anyhow!("{all}"))
    }
}

/// The nodes of `target` to stop: the one it names, or every one with `all`; none for the
/// only one behind it (found when it is connected). An error is the sentence to report, empty
/// for a scanned address where nothing listens.
fn nodes_to_stop(
    target: &Chosen,
    all: bool,
    scanning: bool,
    timeout: Duration,
) -> Result<Vec<u16>, String> {
    if let Some(id) = target.address.node {
        return Ok(vec![id]);
    }
    if !all {
        // The only node behind the link: found as the node is connected (one discovery).
        return Ok(Vec::new());
    }
    let link = &target.address.link;
    match robots::nodes_behind(link, timeout) {
        Ok(ids) if ids.is_empty() => Err(format!("{link}: nothing answers")),
        Ok(ids) => Ok(ids),
        Err(hpl_robot::Error::Connect { .. }) if scanning => Err(String::new()),
        Err(e) => Err(format!("no robot answers at {link}: {e}")),
    }
}

/// Stops one node; returns its address and whether a step-program run was under way on it.
fn stop_one(address: &NodeAddress, timeout: Duration) -> Result<(NodeAddress, bool)> {
    let mut node = hpl_robot::Node::connect_to(address, timeout).map_err(|e| match e {
        hpl_robot::Error::SeveralNodes { .. } => anyhow::anyhow!("{e}, or give --all"),
        e => anyhow::anyhow!("no robot answers at {address}: {e}"),
    })?;
    // Best-effort: a robot that cannot hold the step program has no run to tell.
    let run_told = request_stop(&mut node).unwrap_or(false);
    let stopped = node.address().unwrap_or_else(|| address.clone());
    node.stop()
        .map_err(|e| flat("could not stop the robot", e))?;
    node.close()
        .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
    Ok((stopped, run_told))
}

/// Run a program on a Thymio II: from a photo, or from --program text. Without --robot,
/// predict where it would go
#[derive(Args)]
#[command(
    mut_arg(
        "robot",
        help("The robot: tcp:HOST:PORT or serial:PATH (e.g. serial:/dev/ttyACM0)")
    ),
    mut_arg(
        "profile",
        help("Robot profile (JSON, as written by `hpl calibrate`); default: the simulator's")
    ),
    mut_arg("model", help("Model file for the photo (default: the shipped model)"))
)]
pub struct RunArgs {
    #[command(flatten)]
    source: ProgramArgs,
    #[command(flatten)]
    robot: RobotArg,
    #[command(flatten)]
    profile: ProfileArg,
    #[command(flatten)]
    model: ModelArg,
    #[command(flatten)]
    mode: ModeArg,
    /// Run even if some symbols of the photo are unsure
    #[arg(long)]
    accept_unsure: bool,
    /// Draw what was read on the photo and save it here
    #[arg(long, value_name = "OUT.png", requires = "photo")]
    overlay: Option<PathBuf>,
    /// A task (see `hpl tasks list`): run from its start and give its verdict (on a robot: the
    /// robot must agree with the check's prediction)
    #[arg(long, value_name = "T")]
    task: Option<String>,
    /// Without --robot: the map to simulate on (a shipped map's name or a TOML file)
    #[arg(long, value_name = "MAP", default_value = playground::DEFAULT_MAP)]
    map: String,
    /// Without --robot: start on this location of the map (default: the map's start)
    #[arg(long, value_name = "LOC")]
    from: Option<String>,
    /// Without --robot: the location the program should reach (says how far from the best)
    #[arg(long, value_name = "LOC")]
    to: Option<String>,
    /// Without --robot: draw the map and the robot's path here
    #[arg(long, value_name = "OUT.png")]
    render: Option<PathBuf>,
    #[command(flatten)]
    lang: LangArg,
    /// One JSON object at the end instead of text
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    timeout: TimeoutArg,
}

impl RunArgs {
    /// Runs the program on the robot, or without `--robot` in the simulator.
    pub fn run(self) -> Result<ExitCode> {
        // clap waives `requires = "photo"` once --program (which conflicts with it) is given.
        if self.overlay.is_some() && self.source.photo.is_none() {
            bail!("--overlay draws what was read on a photo: give a photo instead of --program");
        }
        let photo_options = PhotoOptions {
            model: &self.model,
            mode: self.mode.layout(),
            accept_unsure: self.accept_unsure,
            overlay: self.overlay.as_deref(),
        };
        let Some(program) = self.source.obtain(&photo_options)? else {
            return Ok(ExitCode::from(UNSURE));
        };
        let profile = self.profile.load()?;
        let rule = profile.energy_rule();
        let Some(robot) = &self.robot.robot else {
            if !self.json {
                let map = match &self.task {
                    Some(t) => format!("of the task {t:?}"),
                    None => format!("{:?}", self.map),
                };
                note!(
                    "no --robot given: simulating the run on the map {map} (connect a robot with --robot tcp:HOST:PORT or serial:PATH)"
                );
            }
            if let Some(task) = &self.task {
                return playground::check_task(
                    task,
                    &program,
                    &profile,
                    &rule,
                    self.render.as_deref(),
                    self.lang.language(),
                    self.json,
                );
            }
            let request = SimRequest {
                map: &self.map,
                from: self.from.as_deref(),
                heading_deg: None,
                to: self.to.as_deref(),
                render: self.render.as_deref(),
                language: self.lang.language(),
                json: self.json,
            };
            return playground::simulate(&program, &profile, &rule, &request);
        };
        let roster = robots::roster()?;
        let chosen = robots::choose(&roster, robot, self.robot.node)?;
        let profile = robots::profile(&self.profile, &chosen)?;
        let rule = profile.energy_rule();
        let segments = motion::segments(&program.symbols, &profile);
        let language = self.lang.language();
        let prediction =
            robot_check::predict(self.task.as_deref(), &program, &segments, &profile, &rule)?;
        if let (Some((_, check)), Some((map, _))) = (&prediction.task, &prediction.map_and_target) {
            note!(
                "put the robot on the task's start: {}",
                hpl_words::start_for_teacher(language, map, &check.start)
            );
        }

        // Ctrl-C, SIGTERM and SIGHUP set the flag; the run loop sees it within a few
        // milliseconds, writes 0 to the motors, and returns.
        let cancel = robots::cancel_on_signals()?;
        let mut node = robots::connect(&chosen, &self.timeout)?;
        let _claim = robots::claim(&mut node, "hpl run")?;
        let robot = node
            .address()
            .map_or_else(|| robot.clone(), |a| a.to_string());
        let runner = StepRunner::upload(
            &mut node,
            RunOptions {
                rule: rule.clone(),
                ..RunOptions::default()
            },
        )
        .map_err(|e| {
            robots::after_failure(&mut node, "cannot load the program onto the robot", e)
        })?;

        let bar = if self.json {
            ProgressBar::hidden()
        } else {
            let bar = ProgressBar::new(program.len() as u64);
            bar.set_style(
                ProgressStyle::with_template("{prefix} [{bar:30}] step {pos}/{len}  {msg}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            bar.set_prefix("running");
            bar
        };
        let show = |p: &Progress| {
            let step = usize::from(p.step);
            bar.set_position(step.saturating_sub(1) as u64);
            let symbol = step
                .checked_sub(1)
                .and_then(|i| program.symbols.get(i))
                .map(|s| format!("{} {}", s.arrow(), s.id()))
                .unwrap_or_default();
            bar.set_message(format!(
                "{symbol:<18} energy {:>5}/{}",
                p.energy, rule.capacity
            ));
        };
        let report = runner.run(&mut node, &segments, &cancel, show);
        bar.finish_and_clear();
        let report = report.map_err(|e| robots::after_failure(&mut node, "the run failed", e))?;
        node.close()
            .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
        let done = if report.outcome.finished() {
            usize::from(report.last.step)
        } else {
            usize::from(report.last.step).saturating_sub(1)
        };
        let compared = robot_check::compare(&prediction, &report, &segments, &profile);
        let judged = report.outcome.finished() || report.outcome == Outcome::OutOfEnergy;
        let task = prediction
            .task
            .as_ref()
            .zip(prediction.map_and_target.as_ref())
            .filter(|_| judged)
            .map(|((run, check), (map, to))| {
                let (child, teacher) =
                    hpl_app::task_words(check, map, to, &program, run.pose, language);
                (check, child, teacher, map)
            });
        let passed = task
            .as_ref()
            .map(|(check, ..)| check.passed && compared.agrees);
        if self.json {
            let mut v = json!({
                "program": program.symbols.iter().map(|s| s.id()).collect::<Vec<_>>(),
                "robot": robot,
                "outcome": outcome_id(report.outcome),
                "steps": program.len(),
                "steps_done": done,
                "energy_used": report.energy_used,
                "energy_left": report.last.energy,
                "seconds": report.wall.as_secs_f64(),
            });
            if let serde_json::Value::Object(fields) = &mut v {
                fields.extend(robot_check::comparison_json(&prediction, &compared));
            }
            if let Some((check, child, teacher, _)) = &task {
                v["task"] = json!({
                    "task": check.task,
                    "passed": passed,
                    "verdict": check.verdict,
                    "predicted_energy_used": check.energy_used,
                    "best_energy": check.best_energy,
                    "outcome": check.outcome,
                    "unmet": check.unmet,
                    "confirmed_by_the_robot": compared.agrees,
                    "start": check.start,
                    "language": language.code(),
                });
                // The check's words hold only when the robot did what the check predicts.
                if compared.agrees {
                    v["task"]["child"] = json!(child);
                    v["task"]["teacher"] = json!(teacher);
                }
            }
            out!("{v}")?;
        } else {
            out!(
                "{}: {} of {} steps done, energy used {} of {} ({} left), {:.1} s",
                report.outcome.describe(),
                done,
                program.len(),
                report.energy_used,
                rule.capacity,
                report.last.energy,
                report.wall.as_secs_f64()
            )?;
            if judged {
                out!(
                    "the robot's own estimate (from the wheel speeds it measured) ends {:.1} cm / {:.1}° from the predicted end",
                    compared.off_cm,
                    compared.off_deg
                )?;
            }
            if let Some((check, child, teacher, map)) = task.as_ref().filter(|_| compared.agrees) {
                let start = hpl_words::start_for_teacher(language, map, &check.start);
                playground::print_feedback(child, teacher, Some(&start))?;
            }
        }
        for difference in &compared.differences {
            note!("hpl: warning: {difference}");
        }
        if task.is_some() && !compared.agrees {
            note!(
                "hpl: the robot did not do what the task's check predicts, so its verdict is not confirmed: calibrate the robot (hpl calibrate), put it on the start, and run again"
            );
        }
        match report.outcome {
            Outcome::Cancelled => note!("hpl: stopped: the robot's motors are at 0"),
            Outcome::StoppedElsewhere => {
                note!("hpl: another client stopped the robot (hpl stop); its motors are at 0")
            }
            _ => {}
        }
        Ok(match passed {
            Some(true) => ExitCode::SUCCESS,
            Some(false) => ExitCode::from(6),
            None => outcome_code(report.outcome),
        })
    }
}

/// The exit code for a run's outcome.
fn outcome_code(outcome: Outcome) -> ExitCode {
    ExitCode::from(match outcome {
        Outcome::Finished => 0,
        Outcome::OutOfEnergy => 3,
        Outcome::HostLost => 4,
        Outcome::StoppedElsewhere => 7,
        Outcome::Cancelled => 130,
    })
}

/// The outcome's name in `hpl run --json`.
fn outcome_id(outcome: Outcome) -> &'static str {
    match outcome {
        Outcome::Finished => "finished",
        Outcome::OutOfEnergy => "out_of_energy",
        Outcome::HostLost => "host_lost",
        Outcome::Cancelled => "cancelled",
        Outcome::StoppedElsewhere => "stopped_elsewhere",
    }
}

/// Write a program as an Aseba Studio file (.aesl) that runs on the robot by itself
#[derive(Args)]
#[command(
    mut_arg("program", help("The program as text, e.g. \"up up rotate_left\"")),
    mut_arg("model", help("Model file for the photo (default: the shipped model)"))
)]
pub struct ExportAeslArgs {
    #[command(flatten)]
    source: ProgramArgs,
    /// Where to write the .aesl file
    #[arg(long, value_name = "FILE.aesl")]
    out: PathBuf,
    #[command(flatten)]
    profile: ProfileArg,
    #[command(flatten)]
    model: ModelArg,
    #[command(flatten)]
    mode: ModeArg,
    /// Export even if some symbols of the photo are unsure
    #[arg(long)]
    accept_unsure: bool,
}

impl ExportAeslArgs {
    /// Writes the `.aesl` file.
    pub fn run(self) -> Result<ExitCode> {
        let photo_options = PhotoOptions {
            model: &self.model,
            mode: self.mode.layout(),
            accept_unsure: self.accept_unsure,
            overlay: None,
        };
        let Some(program) = self.source.obtain(&photo_options)? else {
            return Ok(ExitCode::from(UNSURE));
        };
        let profile = self.profile.load()?;
        let segments = motion::segments(&program.symbols, &profile);
        let text =
            hpl_step_program::aesl::export(&segments, &profile.energy_rule(), &program.to_string())
                .map_err(|e| anyhow::anyhow!("cannot export: {e}"))?;
        std::fs::write(&self.out, text)
            .with_context(|| format!("cannot write {}", self.out.display()))?;
        out!(
            "{}: {} ({} steps); open it in Aseba Studio, or load it with asebamassloader",
            self.out.display(),
            program.to_arrows(),
            program.len()
        )?;
        Ok(ExitCode::SUCCESS)
    }
}

/// Measure a robot's speed and turn rate on the printed calibration strip, or (--ground) its
/// ground sensors on the printed grey patches
#[derive(Args)]
#[command(mut_arg(
    "profile",
    help("The profile to start from (default: the simulator's)")
))]
pub struct CalibrateArgs {
    #[command(flatten)]
    robot: RobotArg,
    /// Write the strip to print (PNG, 300 dpi, true scale)
    #[arg(long, value_name = "STRIP.png")]
    print: Option<PathBuf>,
    /// Write the strip of grey patches to print (PNG, 300 dpi, true scale), for --ground
    #[arg(long, value_name = "PATCHES.png")]
    print_patches: Option<PathBuf>,
    /// Measure the ground sensors on the patch strip instead of speed and turn rate: the
    /// readings on white, the greys and black go into the profile, and with them the energy
    /// rule that predictions, verdicts and the robot's lights use
    #[arg(long)]
    ground: bool,
    /// Where to write the measured profile (JSON, for --profile); default for a robot named in
    /// the robots file: its own profile, which runs on it then use
    #[arg(long, value_name = "PROFILE.json")]
    out: Option<PathBuf>,
    #[command(flatten)]
    profile: ProfileArg,
    #[command(flatten)]
    timeout: TimeoutArg,
}

impl CalibrateArgs {
    /// Prints the strip (`--print`), or measures a robot on it and writes its profile.
    pub fn run(self) -> Result<ExitCode> {
        use hpl_calibration::{CalibrationOptions, Strip};
        let strip = Strip::default();
        if let Some(path) = &self.print {
            let png = strip
                .render_png(300.0)
                .map_err(|e| anyhow::anyhow!("cannot draw the strip: {e}"))?;
            std::fs::write(path, png)
                .with_context(|| format!("cannot write {}", path.display()))?;
            out!(
                "{}: the calibration strip, {:.0} cm long at 300 dpi: print it at 100 % (A3 landscape), check the 10 cm scale bar with a ruler",
                path.display(),
                strip.length_cm()
            )?;
        }
        if let Some(path) = &self.print_patches {
            let patches = hpl_calibration::PatchStrip::default();
            let png = patches
                .render_png(300.0)
                .map_err(|e| anyhow::anyhow!("cannot draw the patch strip: {e}"))?;
            std::fs::write(path, png)
                .with_context(|| format!("cannot write {}", path.display()))?;
            out!(
                "{}: the ground patch strip, {:.1} cm long at 300 dpi: print it at 100 % (A4 landscape) on the printer and paper of the class's maps",
                path.display(),
                patches.length_cm()
            )?;
        }
        let Some(robot) = &self.robot.robot else {
            if self.print.is_none() && self.print_patches.is_none() {
                bail!(
                    "give --robot ADDR to measure a robot on the strip (print the strip with --print strip.png, the ground patches with --print-patches patches.png)"
                );
            }
            return Ok(ExitCode::SUCCESS);
        };
        let roster = robots::roster()?;
        let chosen = robots::choose(&roster, robot, self.robot.node)?;
        let out = match (&self.out, &chosen.profile_path) {
            (Some(out), _) => out.clone(),
            (None, Some(kept)) => kept.clone(),
            (None, None) => bail!(
                "give --out PROFILE.json: where to write the measured profile (a robot named in the robots file keeps its own)"
            ),
        };
        let prior = robots::profile(&self.profile, &chosen)?;
        let options = CalibrationOptions {
            speed_units: prior.cruise_speed_units as i16,
            prior: prior.clone(),
            ..CalibrationOptions::default()
        };
        let cancel = robots::cancel_on_signals()?;
        let mut node = robots::connect(&chosen, &self.timeout)?;
        let _claim = robots::claim(&mut node, "hpl calibrate")?;
        if self.ground {
            note!(
                "put the robot on the patch strip: wheel axle on the start line, facing the patches; it stops on each patch and reads the ground"
            );
            let ground = hpl_calibration::calibrate_ground(
                &mut node,
                &hpl_calibration::PatchStrip::default(),
                &options,
                &hpl_calibration::GroundOptions::default(),
                &cancel,
                |m| note!("  {m}"),
            )
            .map_err(|e| anyhow::anyhow!("ground calibration failed (the motors are at 0): {e}"))?;
            node.close()
                .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
            out!("{ground}")?;
            return write_profile(&ground.apply(&prior), &out, &chosen, self.out.is_none());
        }
        note!(
            "put the robot on the strip: wheel axle on the start line, facing along the arrow; it drives forward and back and spins on the spot"
        );
        let calibration =
            hpl_calibration::calibrate(&mut node, &strip, &options, &cancel, |m| note!("  {m}"))
                .map_err(|e| anyhow::anyhow!("calibration failed (the motors are at 0): {e}"))?;
        node.close()
            .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
        out!("{calibration}")?;
        write_profile(
            &calibration.apply(&prior),
            &out,
            &chosen,
            self.out.is_none(),
        )
    }
}

/// Writes a measured profile to `out` (the robot's own when `kept`) and says how to use it.
fn write_profile(
    profile: &hpl_core::RobotProfile,
    out: &std::path::Path,
    chosen: &Chosen,
    kept: bool,
) -> Result<ExitCode> {
    if let Some(folder) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder)
            .with_context(|| format!("cannot create {}", folder.display()))?;
    }
    std::fs::write(out, serde_json::to_string_pretty(profile)? + "\n")
        .with_context(|| format!("cannot write {}", out.display()))?;
    match &chosen.name {
        Some(name) if kept => out!(
            "{}: robot {name}'s profile; hpl run --robot {name} uses it",
            out.display()
        )?,
        _ => out!(
            "{}: this robot's profile; use it with hpl run --profile {}",
            out.display(),
            out.display()
        )?,
    }
    Ok(ExitCode::SUCCESS)
}

/// A robot error as one message: its `Display` already includes its source, so the `{:#}`
/// chain would say it twice.
fn flat(context: &str, e: hpl_robot::Error) -> anyhow::Error {
    anyhow::anyhow!("{context}: {e}")
}
