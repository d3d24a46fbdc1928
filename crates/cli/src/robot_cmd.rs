//! The robot commands: `hpl run`, `hpl robot list`, `hpl stop`, `hpl export-aesl`.
//!
//! Exit codes of `hpl run`: 0 when the program ran to its end, 1 on an error, 2 when the photo
//! has symbols the model is unsure of (redraw them, or pass `--accept-unsure`), 3 when the robot
//! ran out of energy, 4 when the robot stopped itself because the host went silent, 130 when it
//! was stopped with Ctrl-C. Without a robot (the simulator, [`crate::playground_cmd`]): 0, 3,
//! 5 when the robot left the map or ended between places, 6 when a task is not passed.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use hpl_core::{EnergyRule, LayoutMode, Program, RobotProfile, motion};
use hpl_reader::{Model, Reader};
use hpl_robot::runner::{Outcome, Progress, RunOptions, StepRunner};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

/// Where `asebaswitch` (in front of the playground or a robot) listens by default.
pub const DEFAULT_ROBOT: &str = "tcp:127.0.0.1:33334";

/// Where a program comes from: a photo, or program text.
pub struct ProgramSource<'a> {
    /// A photo to read.
    pub photo: Option<&'a Path>,
    /// Program text (`up up rotate_left`, or arrows).
    pub text: Option<&'a str>,
    /// The model for the photo.
    pub model: Option<&'a Path>,
    /// The photo's layout.
    pub mode: Option<LayoutMode>,
    /// Run even when some symbols are unsure.
    pub accept_unsure: bool,
    /// Draw what was read on the photo and save it here.
    pub overlay: Option<&'a Path>,
}

/// What `hpl run` was asked.
pub struct RunRequest<'a> {
    /// The program.
    pub source: ProgramSource<'a>,
    /// `tcp:HOST:PORT` or `serial:PATH`; `None` predicts the run instead.
    pub robot: Option<&'a str>,
    /// A robot profile file (JSON, as `hpl calibrate` writes).
    pub profile: Option<&'a Path>,
    /// A task: without a robot, check the program against it in the simulator.
    pub task: Option<&'a str>,
    /// Without a robot: the simulated run.
    pub sim: crate::playground_cmd::SimRequest<'a>,
    /// One JSON object at the end instead of text.
    pub json: bool,
    /// Seconds to wait for the robot's answers.
    pub timeout: f64,
}

/// Why a program could not be obtained (exit code 2 for unsure symbols).
enum Obtained {
    Program(Program),
    Unsure,
}

fn obtain_program(source: &ProgramSource<'_>) -> Result<Obtained> {
    match (source.photo, source.text) {
        (Some(_), Some(_)) => bail!("give a photo or --program, not both"),
        (None, None) => {
            bail!("give a photo of the program, or the program as --program \"up up rotate_left\"")
        }
        (None, Some(text)) => {
            let program = Program::parse(text).map_err(|e| anyhow::anyhow!("--program: {e}"))?;
            if program.is_empty() {
                bail!("--program is empty: write the symbols, e.g. \"up up rotate_left\"");
            }
            Ok(Obtained::Program(program))
        }
        (Some(photo), None) => {
            let reader = Reader::new(Model::load_or_shipped(source.model)?);
            let reading = reader
                .read_file(photo, source.mode)
                .map_err(|e| anyhow::anyhow!("{}: {e}", photo.display()))?;
            let program = reading.program();
            eprintln!("{}: {}", photo.display(), program.to_arrows());
            if let Some(out) = source.overlay {
                hpl_reader::overlay::draw(&reading)
                    .save(out)
                    .with_context(|| format!("could not write overlay {}", out.display()))?;
                eprintln!("{}: what was read, drawn on the photo", out.display());
            }
            let unsure = reading.unsure_positions();
            for &i in &unsure {
                let s = &reading.symbols[i];
                eprintln!(
                    "symbol {} looks like {} {} but is only {:.0}% sure: ask the child to redraw it",
                    i + 1,
                    s.class.arrow(),
                    s.class.id(),
                    s.confidence * 100.0
                );
            }
            if !unsure.is_empty() && !source.accept_unsure {
                eprintln!(
                    "hpl: not running a program with unsure symbols (pass --accept-unsure to run it anyway)"
                );
                return Ok(Obtained::Unsure);
            }
            Ok(Obtained::Program(program))
        }
    }
}

/// Loads a robot profile file, or the default profile.
pub fn load_profile(path: Option<&Path>) -> Result<RobotProfile> {
    let profile = match path {
        None => RobotProfile::default(),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read the profile {}", p.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("{} is not a robot profile (JSON)", p.display()))?
        }
    };
    profile
        .validate()
        .map_err(|e| anyhow::anyhow!("robot profile: {e}"))?;
    Ok(profile)
}

/// Connects to a robot, with a message that says what to do when none answers.
pub fn connect_robot(robot: &str, timeout: f64) -> Result<hpl_robot::Node> {
    let address: hpl_robot::RobotAddress = robot.parse().map_err(|e| flat("--robot", e))?;
    if !(timeout.is_finite() && timeout > 0.0 && timeout <= 3600.0) {
        bail!("--timeout must be a number of seconds in (0, 3600], not {timeout}");
    }
    let timeout = Duration::from_secs_f64(timeout);
    let default = if robot == DEFAULT_ROBOT {
        " (the default address; give another with --robot ADDR)"
    } else {
        ""
    };
    hpl_robot::Node::connect(&address, timeout)
        .map_err(|e| anyhow::anyhow!("no robot answers at {address}{default}: {e}"))
}

/// A robot error as one message: its `Display` already includes its source, so the `{:#}`
/// chain would say it twice.
pub fn flat(context: &str, e: hpl_robot::Error) -> anyhow::Error {
    anyhow::anyhow!("{context}: {e}")
}

/// `hpl robot list`.
pub fn robot_list(robot: &str, timeout: f64) -> Result<ExitCode> {
    let node = connect_robot(robot, timeout)?;
    let d = node.description();
    println!(
        "node {}\t{}\tprotocol {}\t{}",
        node.id(),
        d.name(),
        d.protocol_version(),
        node.link().peer()
    );
    node.close()
        .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
    Ok(ExitCode::SUCCESS)
}

/// `hpl stop`: stops whatever program runs on the robot (Aseba Stop), writes 0 to both motor
/// targets and reads them back.
pub fn robot_stop(robot: &str, timeout: f64) -> Result<ExitCode> {
    let mut node = connect_robot(robot, timeout)?;
    node.stop()
        .map_err(|e| flat("could not stop the robot", e))?;
    let id = node.id();
    node.close()
        .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
    println!(
        "node {id}: program stopped, motors at 0 (motor.left.target = motor.right.target = 0)"
    );
    Ok(ExitCode::SUCCESS)
}

/// The exit code for a run's outcome.
fn outcome_code(outcome: Outcome) -> ExitCode {
    ExitCode::from(match outcome {
        Outcome::Finished => 0,
        Outcome::OutOfEnergy => 3,
        Outcome::HostLost => 4,
        Outcome::Cancelled => 130,
    })
}

fn outcome_id(outcome: Outcome) -> &'static str {
    match outcome {
        Outcome::Finished => "finished",
        Outcome::OutOfEnergy => "out_of_energy",
        Outcome::HostLost => "host_lost",
        Outcome::Cancelled => "cancelled",
    }
}

/// `hpl run`.
pub fn run(request: &RunRequest<'_>) -> Result<ExitCode> {
    let program = match obtain_program(&request.source)? {
        Obtained::Program(p) => p,
        Obtained::Unsure => return Ok(ExitCode::from(2)),
    };
    let profile = load_profile(request.profile)?;
    let segments = motion::segments(&program.symbols, &profile);
    let rule = EnergyRule::default();
    let Some(robot) = request.robot else {
        if !request.json {
            let map = match request.task {
                Some(t) => format!("of the task {t:?}"),
                None => format!("{:?}", request.sim.map),
            };
            eprintln!(
                "no --robot given: simulating the run on the map {map} (connect a robot with --robot tcp:HOST:PORT or serial:PATH)"
            );
        }
        if let Some(task) = request.task {
            return crate::playground_cmd::tasks_check(
                task,
                &program,
                &profile,
                &rule,
                request.sim.render,
                request.json,
            );
        }
        return crate::playground_cmd::simulate(&program, &profile, &rule, &request.sim);
    };

    // Ctrl-C sets the flag; the run loop sees it within a few milliseconds, writes 0 to the
    // motors, and returns.
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let cancel = Arc::clone(&cancel);
        ctrlc::set_handler(move || cancel.store(true, Ordering::SeqCst))
            .context("cannot install the Ctrl-C handler")?;
    }
    let mut node = connect_robot(robot, request.timeout)?;
    let runner = StepRunner::upload(
        &mut node,
        RunOptions {
            rule: rule.clone(),
            ..RunOptions::default()
        },
    )
    .map_err(|e| flat("cannot load the program onto the robot", e))?;

    let bar = if request.json {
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
    let report = report.map_err(|e| flat("the run failed (the motors were set to 0)", e))?;
    node.close()
        .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
    let done = if report.outcome.finished() {
        usize::from(report.last.step)
    } else {
        usize::from(report.last.step).saturating_sub(1)
    };
    if request.json {
        println!(
            "{}",
            json!({
                "program": program.symbols.iter().map(|s| s.id()).collect::<Vec<_>>(),
                "robot": robot,
                "outcome": outcome_id(report.outcome),
                "steps": program.len(),
                "steps_done": done,
                "energy_used": report.energy_used,
                "energy_left": report.last.energy,
                "seconds": report.wall.as_secs_f64(),
            })
        );
    } else {
        println!(
            "{}: {} of {} steps done, energy used {} of {} ({} left), {:.1} s",
            report.outcome.describe(),
            done,
            program.len(),
            report.energy_used,
            rule.capacity,
            report.last.energy,
            report.wall.as_secs_f64()
        );
    }
    if report.outcome == Outcome::Cancelled {
        eprintln!("hpl: stopped: the robot's motors are at 0");
    }
    Ok(outcome_code(report.outcome))
}

/// `hpl tasks check`.
pub fn task_check(
    task: &str,
    source: &ProgramSource<'_>,
    render: Option<&Path>,
    json: bool,
) -> Result<ExitCode> {
    let program = match obtain_program(source)? {
        Obtained::Program(p) => p,
        Obtained::Unsure => return Ok(ExitCode::from(2)),
    };
    crate::playground_cmd::tasks_check(
        task,
        &program,
        &RobotProfile::default(),
        &EnergyRule::default(),
        render,
        json,
    )
}

/// `hpl export-aesl`.
pub fn export_aesl(
    source: &ProgramSource<'_>,
    profile: Option<&Path>,
    out: &PathBuf,
) -> Result<ExitCode> {
    let program = match obtain_program(source)? {
        Obtained::Program(p) => p,
        Obtained::Unsure => return Ok(ExitCode::from(2)),
    };
    let profile = load_profile(profile)?;
    let segments = motion::segments(&program.symbols, &profile);
    let text =
        hpl_step_program::aesl::export(&segments, &EnergyRule::default(), &program.to_string())
            .map_err(|e| anyhow::anyhow!("cannot export: {e}"))?;
    std::fs::write(out, text).with_context(|| format!("cannot write {}", out.display()))?;
    println!(
        "{}: {} ({} steps); open it in Aseba Studio, or load it with asebamassloader",
        out.display(),
        program.to_arrows(),
        program.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// `hpl calibrate`: print the strip (`--print`), or measure a robot on it and write its profile.
pub fn calibrate(
    robot: Option<&str>,
    print: Option<&Path>,
    prior: Option<&Path>,
    out: Option<&Path>,
    timeout: f64,
) -> Result<ExitCode> {
    use hpl_calibration::{CalibrationOptions, Strip};
    let strip = Strip::default();
    if let Some(path) = print {
        let png = strip
            .render_png(300.0)
            .map_err(|e| anyhow::anyhow!("cannot draw the strip: {e}"))?;
        std::fs::write(path, png).with_context(|| format!("cannot write {}", path.display()))?;
        println!(
            "{}: the calibration strip, {:.0} cm long at 300 dpi: print it at 100 % (A3 landscape), check the 10 cm scale bar with a ruler",
            path.display(),
            strip.length_cm()
        );
    }
    let Some(robot) = robot else {
        if print.is_none() {
            bail!(
                "give --robot ADDR to measure a robot on the strip (print the strip with --print strip.png)"
            );
        }
        return Ok(ExitCode::SUCCESS);
    };
    let Some(out) = out else {
        bail!("give --out PROFILE.json: where to write the measured profile");
    };
    let prior = load_profile(prior)?;
    let options = CalibrationOptions {
        speed_units: prior.cruise_speed_units as i16,
        prior: prior.clone(),
        ..CalibrationOptions::default()
    };
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let cancel = Arc::clone(&cancel);
        ctrlc::set_handler(move || cancel.store(true, Ordering::SeqCst))
            .context("cannot install the Ctrl-C handler")?;
    }
    let mut node = connect_robot(robot, timeout)?;
    eprintln!(
        "put the robot on the strip: wheel axle on the start line, facing along the arrow; it drives forward and back and spins on the spot"
    );
    let calibration =
        hpl_calibration::calibrate(&mut node, &strip, &options, &cancel, |m| eprintln!("  {m}"))
            .map_err(|e| anyhow::anyhow!("calibration failed (the motors are at 0): {e}"))?;
    node.close()
        .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
    println!("{calibration}");
    let profile = calibration.apply(&prior);
    std::fs::write(out, serde_json::to_string_pretty(&profile)? + "\n")
        .with_context(|| format!("cannot write {}", out.display()))?;
    println!(
        "{}: this robot's profile; use it with hpl run --profile {}",
        out.display(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
