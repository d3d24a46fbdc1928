//! The robot commands: `hpl run`, `hpl robot list`, `hpl stop`, `hpl calibrate`,
//! `hpl export-aesl`.
//!
//! Exit codes of `hpl run`: 0 when the program ran to its end, 1 on an error, 2 when the photo
//! has symbols the model is unsure of (redraw them, or pass `--accept-unsure`), 3 when the robot
//! ran out of energy, 4 when the robot stopped itself because the host went silent, 130 when it
//! was stopped with Ctrl-C. Without a robot (the simulator, [`crate::playground`]): 0, 3,
//! 5 when the robot left the map or ended between places, 6 when a task is not passed.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use hpl_core::motion;
use hpl_robot::runner::{Outcome, Progress, RunOptions, StepRunner};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

use crate::args::{LangArg, ModeArg, ModelArg, ProfileArg, RobotArg, TimeoutArg, help};
use crate::playground::{self, SimRequest};
use crate::program::{PhotoOptions, ProgramArgs, UNSURE};

/// Where `asebaswitch` (in front of the playground or a robot) listens by default.
const DEFAULT_ROBOT: &str = "tcp:127.0.0.1:33334";

/// Talk to a Thymio II (or the Aseba playground's simulated one)
#[derive(Args)]
pub struct RobotArgs {
    #[command(subcommand)]
    command: RobotCommand,
}

#[derive(Subcommand)]
enum RobotCommand {
    List(RobotListArgs),
}

impl RobotArgs {
    /// Runs the `hpl robot` subcommand.
    pub fn run(self) -> Result<ExitCode> {
        match self.command {
            RobotCommand::List(list) => list.run(),
        }
    }
}

/// Connect and print the node's id, name and protocol version
#[derive(Args)]
struct RobotListArgs {
    /// The robot: tcp:HOST:PORT or serial:PATH
    #[arg(long, value_name = "ADDR", default_value = DEFAULT_ROBOT)]
    robot: String,
    #[command(flatten)]
    timeout: TimeoutArg,
}

impl RobotListArgs {
    fn run(self) -> Result<ExitCode> {
        let node = connect(&self.robot, &self.timeout)?;
        let d = node.description();
        out!(
            "node {}\t{}\tprotocol {}\t{}",
            node.id(),
            d.name(),
            d.protocol_version(),
            node.link().peer()
        )?;
        node.close()
            .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
        Ok(ExitCode::SUCCESS)
    }
}

/// Stop a robot: stop its program and write 0 to both motor targets, then confirm
#[derive(Args)]
pub struct StopArgs {
    /// The robot: tcp:HOST:PORT or serial:PATH
    #[arg(long, value_name = "ADDR")]
    robot: String,
    #[command(flatten)]
    timeout: TimeoutArg,
}

impl StopArgs {
    /// Stops whatever program runs on the robot (Aseba Stop), writes 0 to both motor targets
    /// and reads them back.
    pub fn run(self) -> Result<ExitCode> {
        let mut node = connect(&self.robot, &self.timeout)?;
        node.stop()
            .map_err(|e| flat("could not stop the robot", e))?;
        let id = node.id();
        node.close()
            .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
        out!(
            "node {id}: program stopped, motors at 0 (motor.left.target = motor.right.target = 0)"
        )?;
        Ok(ExitCode::SUCCESS)
    }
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
    /// A task (see `hpl tasks list`): without --robot, run on its map and check the program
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
        let segments = motion::segments(&program.symbols, &profile);

        // Ctrl-C sets the flag; the run loop sees it within a few milliseconds, writes 0 to the
        // motors, and returns.
        let cancel = cancel_on_ctrl_c()?;
        let mut node = connect(robot, &self.timeout)?;
        let runner = StepRunner::upload(
            &mut node,
            RunOptions {
                rule: rule.clone(),
                ..RunOptions::default()
            },
        )
        .map_err(|e| flat("cannot load the program onto the robot", e))?;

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
        let report = report.map_err(|e| flat("the run failed (the motors were set to 0)", e))?;
        node.close()
            .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
        let done = if report.outcome.finished() {
            usize::from(report.last.step)
        } else {
            usize::from(report.last.step).saturating_sub(1)
        };
        if self.json {
            out!(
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
            )?;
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
        }
        if report.outcome == Outcome::Cancelled {
            note!("hpl: stopped: the robot's motors are at 0");
        }
        Ok(outcome_code(report.outcome))
    }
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

/// The outcome's name in `hpl run --json`.
fn outcome_id(outcome: Outcome) -> &'static str {
    match outcome {
        Outcome::Finished => "finished",
        Outcome::OutOfEnergy => "out_of_energy",
        Outcome::HostLost => "host_lost",
        Outcome::Cancelled => "cancelled",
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

/// Measure a robot's speed and turn rate on the printed calibration strip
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
    /// Where to write the measured profile (JSON, for --profile)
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
        let Some(robot) = &self.robot.robot else {
            if self.print.is_none() {
                bail!(
                    "give --robot ADDR to measure a robot on the strip (print the strip with --print strip.png)"
                );
            }
            return Ok(ExitCode::SUCCESS);
        };
        let Some(out) = &self.out else {
            bail!("give --out PROFILE.json: where to write the measured profile");
        };
        let prior = self.profile.load()?;
        let options = CalibrationOptions {
            speed_units: prior.cruise_speed_units as i16,
            prior: prior.clone(),
            ..CalibrationOptions::default()
        };
        let cancel = cancel_on_ctrl_c()?;
        let mut node = connect(robot, &self.timeout)?;
        note!(
            "put the robot on the strip: wheel axle on the start line, facing along the arrow; it drives forward and back and spins on the spot"
        );
        let calibration =
            hpl_calibration::calibrate(&mut node, &strip, &options, &cancel, |m| note!("  {m}"))
                .map_err(|e| anyhow::anyhow!("calibration failed (the motors are at 0): {e}"))?;
        node.close()
            .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
        out!("{calibration}")?;
        let profile = calibration.apply(&prior);
        std::fs::write(out, serde_json::to_string_pretty(&profile)? + "\n")
            .with_context(|| format!("cannot write {}", out.display()))?;
        out!(
            "{}: this robot's profile; use it with hpl run --profile {}",
            out.display(),
            out.display()
        )?;
        Ok(ExitCode::SUCCESS)
    }
}

/// A flag that Ctrl-C sets, for a robot's run loop to stop on.
fn cancel_on_ctrl_c() -> Result<Arc<AtomicBool>> {
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&cancel);
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .context("cannot install the Ctrl-C handler")?;
    Ok(cancel)
}

/// Connects to a robot, with a message that says what to do when none answers.
fn connect(robot: &str, timeout: &TimeoutArg) -> Result<hpl_robot::Node> {
    let address: hpl_robot::RobotAddress = robot.parse().map_err(|e| flat("--robot", e))?;
    let timeout = timeout.duration()?;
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
fn flat(context: &str, e: hpl_robot::Error) -> anyhow::Error {
    anyhow::anyhow!("{context}: {e}")
}
