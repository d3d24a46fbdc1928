//! The playground commands: `hpl sim`, `hpl plan`, `hpl tasks list|show|check`,
//! `hpl map list|show|render|world`, and the simulated run behind `hpl run` when no robot is
//! given.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use hpl_core::{EnergyRule, Program, RobotProfile, motion::Pose};
use hpl_playground::map::Map;
use hpl_playground::planner::{Objective, Planner};
use hpl_playground::sim::{SimResult, Simulator, Verdict};
use hpl_playground::tasks::{self, Format};
use hpl_playground::{render, world};
use serde_json::json;

use crate::args::{ModelArg, ProfileArg, help};
use crate::program::{PhotoOptions, ProgramArgs, UNSURE};

/// The map `hpl run` uses when none is given.
pub const DEFAULT_MAP: &str = "justhink";

/// Simulate a program on a playground map: path, energy, places visited
#[derive(Args)]
pub struct SimArgs {
    /// The map (a shipped map's name, see `hpl map list`, or a TOML file)
    #[arg(long, value_name = "MAP")]
    map: String,
    /// The program, e.g. "up up rotate_left"
    #[arg(long, value_name = "TEXT")]
    program: String,
    /// Start on this location (default: the map's start)
    #[arg(long, value_name = "LOC")]
    from: Option<String>,
    /// The location the program should reach (says how far from the best)
    #[arg(long, value_name = "LOC")]
    to: Option<String>,
    /// Draw the map and the robot's path here
    #[arg(long, value_name = "OUT.png")]
    render: Option<PathBuf>,
    #[command(flatten)]
    profile: ProfileArg,
    /// JSON instead of text
    #[arg(long)]
    json: bool,
}

impl SimArgs {
    /// Prints the simulated run.
    pub fn run(self) -> Result<ExitCode> {
        let program = Program::parse(&self.program).map_err(|e| anyhow!("--program: {e}"))?;
        let profile = self.profile.load()?;
        let request = SimRequest {
            map: &self.map,
            from: self.from.as_deref(),
            to: self.to.as_deref(),
            render: self.render.as_deref(),
            json: self.json,
        };
        simulate(&program, &profile, &EnergyRule::default(), &request)
    }
}

/// The best program from one place to another: least energy (default) or fewest steps
#[derive(Args)]
pub struct PlanArgs {
    /// The map
    #[arg(long, value_name = "MAP")]
    map: String,
    /// Start location (default: the map's start)
    #[arg(long, value_name = "LOC")]
    from: Option<String>,
    /// Target location
    #[arg(long, value_name = "LOC")]
    to: String,
    /// Fewest symbols instead of least energy
    #[arg(long)]
    fewest_steps: bool,
    #[command(flatten)]
    profile: ProfileArg,
    /// JSON instead of text
    #[arg(long)]
    json: bool,
}

impl PlanArgs {
    /// Prints the best program (exit 5 when the target cannot be reached).
    pub fn run(self) -> Result<ExitCode> {
        let profile = self.profile.load()?;
        let rule = EnergyRule::default();
        let m = map(&self.map)?;
        let from = start(&m, self.from.as_deref())?;
        let objective = if self.fewest_steps {
            Objective::FewestSteps
        } else {
            Objective::LeastEnergy
        };
        let to = &self.to;
        let planner = Planner::from_map(&m, &profile, &rule).map_err(|e| anyhow!("{e}"))?;
        let Some(best) = planner
            .plan(from, to, objective)
            .map_err(|e| anyhow!("{e}"))?
        else {
            if self.json {
                out!(
                    "{}",
                    json!({"program": null, "energy": null, "steps": null, "target": to})
                )?;
            }
            note!(
                "hpl: {to} cannot be reached on {} with the energy the robot has",
                m.name
            );
            return Ok(ExitCode::from(5));
        };
        if self.json {
            out!("{}", serde_json::to_string(&best)?)?;
        } else {
            out!(
                "{}  ({} steps, energy {} of {})",
                best.program.to_arrows(),
                best.steps,
                best.energy,
                rule.capacity
            )?;
            out!("{}", best.program)?;
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// The scaffolded tasks: list them, show one, check a program against one
#[derive(Args)]
pub struct TasksArgs {
    #[command(subcommand)]
    command: TasksCommand,
}

#[derive(Subcommand)]
enum TasksCommand {
    List(TasksListArgs),
    Show(TasksShowArgs),
    Check(TasksCheckArgs),
}

impl TasksArgs {
    /// Runs the `hpl tasks` subcommand.
    pub fn run(self) -> Result<ExitCode> {
        match self.command {
            TasksCommand::List(list) => list.run(),
            TasksCommand::Show(show) => show.run(),
            TasksCommand::Check(check) => check.run(),
        }
    }
}

/// The tasks in teaching order
#[derive(Args)]
struct TasksListArgs {
    /// JSON instead of text
    #[arg(long)]
    json: bool,
}

impl TasksListArgs {
    fn run(self) -> Result<ExitCode> {
        let tasks = tasks::all().map_err(|e| anyhow!("{e}"))?;
        if self.json {
            out!("{}", serde_json::to_string(&tasks)?)?;
        } else {
            for (i, t) in tasks.iter().enumerate() {
                out!("{:>2}. {:<18} {:<9} {}", i + 1, t.id, t.map, t.title)?;
            }
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// A task's text, map, start, target, success rule and teacher's note
#[derive(Args)]
struct TasksShowArgs {
    /// The task's id (see `hpl tasks list`)
    task: String,
    /// JSON instead of text
    #[arg(long)]
    json: bool,
}

impl TasksShowArgs {
    fn run(self) -> Result<ExitCode> {
        let t = tasks::find(&self.task).map_err(|e| anyhow!("{e}"))?;
        if self.json {
            out!("{}", serde_json::to_string(&t)?)?;
            return Ok(ExitCode::SUCCESS);
        }
        out!("{} — {}", t.id, t.title)?;
        out!("For the child: {}", t.text)?;
        out!(
            "Map {}, from {} facing {}°, success: {}.",
            t.map,
            t.from,
            t.heading_deg,
            t.rule_text()
        )?;
        let format = match t.format {
            Format::Sheet => "one sheet",
            Format::Cards => "cards",
            Format::Either => "a sheet or cards",
        };
        out!("Write it on {format}.")?;
        out!("For the teacher: {}", t.teacher)?;
        Ok(ExitCode::SUCCESS)
    }
}

/// Check a program (a photo, or --program) against a task in the simulator
#[derive(Args)]
#[command(
    mut_arg("program", help("The program as text")),
    mut_arg("model", help("Model file for the photo (default: the shipped model)"))
)]
struct TasksCheckArgs {
    /// The task's id
    task: String,
    #[command(flatten)]
    source: ProgramArgs,
    /// Draw the map and the robot's path here
    #[arg(long, value_name = "OUT.png")]
    render: Option<PathBuf>,
    #[command(flatten)]
    model: ModelArg,
    /// Check even if some symbols of the photo are unsure
    #[arg(long)]
    accept_unsure: bool,
    /// JSON instead of text
    #[arg(long)]
    json: bool,
}

impl TasksCheckArgs {
    fn run(self) -> Result<ExitCode> {
        let photo_options = PhotoOptions {
            model: &self.model,
            mode: None,
            accept_unsure: self.accept_unsure,
            overlay: None,
        };
        let Some(program) = self.source.obtain(&photo_options)? else {
            return Ok(ExitCode::from(UNSURE));
        };
        check_task(
            &self.task,
            &program,
            &RobotProfile::default(),
            &EnergyRule::default(),
            self.render.as_deref(),
            self.json,
        )
    }
}

/// Playground maps: list, show, print, and write as Aseba Playground worlds
#[derive(Args)]
pub struct MapArgs {
    #[command(subcommand)]
    command: MapCommand,
}

#[derive(Subcommand)]
enum MapCommand {
    List(MapListArgs),
    Show(MapShowArgs),
    Render(MapRenderArgs),
    World(MapWorldArgs),
}

impl MapArgs {
    /// Runs the `hpl map` subcommand.
    pub fn run(self) -> Result<ExitCode> {
        match self.command {
            MapCommand::List(list) => list.run(),
            MapCommand::Show(show) => show.run(),
            MapCommand::Render(render) => render.run(),
            MapCommand::World(world) => world.run(),
        }
    }
}

/// The shipped maps
#[derive(Args)]
struct MapListArgs {
    /// A JSON array of names
    #[arg(long)]
    json: bool,
}

impl MapListArgs {
    fn run(self) -> Result<ExitCode> {
        let names = Map::builtin_names();
        if self.json {
            out!("{}", serde_json::to_string(&names)?)?;
            return Ok(ExitCode::SUCCESS);
        }
        for name in names {
            let m = map(name)?;
            out!(
                "{name:<10} {:>3.0} × {:>3.0} cm  {:>2} places  {}",
                m.width(),
                m.height(),
                m.locations.len(),
                m.title
            )?;
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// A map's size, places and start
#[derive(Args)]
struct MapShowArgs {
    /// A shipped map's name or a TOML file
    map: String,
    /// JSON instead of text
    #[arg(long)]
    json: bool,
}

impl MapShowArgs {
    fn run(self) -> Result<ExitCode> {
        let m = map(&self.map)?;
        if self.json {
            out!("{}", serde_json::to_string(&m.summary())?)?;
            return Ok(ExitCode::SUCCESS);
        }
        out!(
            "{} ({}): {} × {} cm",
            m.name,
            m.title,
            m.width(),
            m.height()
        )?;
        let s = m.start_pose();
        out!(
            "start: x {:.1} cm, y {:.1} cm, facing {:.0}°",
            s.x,
            s.y,
            s.theta_deg()
        )?;
        for l in &m.locations {
            out!("  {:<12} x {:>5.1} cm, y {:>5.1} cm", l.name, l.x, l.y)?;
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// Render a map: true scale for printing, or a preview
#[derive(Args)]
struct MapRenderArgs {
    /// A shipped map's name or a TOML file
    map: String,
    /// The true-scale print: OUT.pdf (vector pages) or OUT.png (one PNG per page)
    #[arg(long, value_name = "OUT.pdf")]
    print: Option<PathBuf>,
    /// A small preview PNG with the places named
    #[arg(long, value_name = "OUT.png")]
    preview: Option<PathBuf>,
    /// Resolution of PNG pages of --print
    #[arg(long, default_value_t = 300.0)]
    dpi: f64,
    /// a4 or a3 (tiles with an assembly sheet), or poster (one page; `none` says the same)
    #[arg(long, default_value = "a4")]
    paper: String,
    /// Dark ground as a fine hatch that the ground sensors still read as dark
    #[arg(long)]
    ink_saver: bool,
    /// Language of the names and notes: en, fr, de or it (default: the locale's, else English)
    #[arg(long)]
    lang: Option<String>,
}

impl MapRenderArgs {
    /// `--print OUT.pdf|OUT.png` at true scale (see `hpl print map`), `--preview OUT.png`.
    fn run(self) -> Result<ExitCode> {
        let m = map(&self.map)?;
        if self.print.is_none() && self.preview.is_none() {
            bail!("say what to render: --print OUT.pdf (true scale) or --preview OUT.png");
        }
        let layout = crate::print::layout(&self.paper)?;
        let lang = crate::print::language(self.lang.as_deref())?;
        if let Some(out) = &self.print {
            crate::print::print_map(&m, layout, self.ink_saver, lang, out, self.dpi)?;
        }
        if let Some(out) = &self.preview {
            let png = render::preview_png(&m, &[]).map_err(|e| anyhow!("{e}"))?;
            write_file(out, &png)?;
            out!("{}: preview of {}", out.display(), m.name)?;
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// Write an Aseba Playground world (DIR/NAME.playground and its ground texture)
#[derive(Args)]
struct MapWorldArgs {
    /// A shipped map's name or a TOML file
    map: String,
    /// Output folder
    dir: PathBuf,
}

impl MapWorldArgs {
    fn run(self) -> Result<ExitCode> {
        let m = map(&self.map)?;
        std::fs::create_dir_all(&self.dir)
            .with_context(|| format!("cannot create {}", self.dir.display()))?;
        let files = world::playground(&m, &self.dir).map_err(|e| anyhow!("{e}"))?;
        out!(
            "{} and {}: open with asebaplayground",
            files.playground.display(),
            files.texture.display()
        )?;
        Ok(ExitCode::SUCCESS)
    }
}

fn map(spec: &str) -> Result<Map> {
    Map::resolve(spec).map_err(|e| anyhow!("{e}"))
}

fn start(map: &Map, from: Option<&str>) -> Result<Pose> {
    match from {
        None => Ok(map.start_pose()),
        Some(loc) => map.pose_at(loc).map_err(|e| anyhow!("--from: {e}")),
    }
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// The exit code of a simulated run: 0 when it completed (and reached the target, if any).
fn verdict_code(result: &SimResult) -> ExitCode {
    match result.verdict {
        Verdict::ReachedTarget => ExitCode::SUCCESS,
        Verdict::FinishedElsewhere if result.target.is_none() => ExitCode::SUCCESS,
        Verdict::OutOfEnergy => ExitCode::from(3),
        _ => ExitCode::from(5),
    }
}

/// Where a simulated run goes and what it prints.
pub struct SimRequest<'a> {
    /// Map name or TOML path.
    pub map: &'a str,
    /// Start location (default: the map's start).
    pub from: Option<&'a str>,
    /// A location the program should reach.
    pub to: Option<&'a str>,
    /// Write a preview with the trajectory here.
    pub render: Option<&'a Path>,
    /// JSON instead of text.
    pub json: bool,
}

/// `hpl sim`, and `hpl run` without a robot: the run step by step and its verdict.
pub fn simulate(
    program: &Program,
    profile: &RobotProfile,
    rule: &EnergyRule,
    request: &SimRequest<'_>,
) -> Result<ExitCode> {
    let m = map(request.map)?;
    let from = start(&m, request.from)?;
    let sim = Simulator::new(&m, profile, rule).map_err(|e| anyhow!("{e}"))?;
    let result = sim
        .run(&program.symbols, from, request.to)
        .map_err(|e| anyhow!("{e}"))?;
    if let Some(out) = request.render {
        let png = render::preview_png(&m, &result.poses()).map_err(|e| anyhow!("{e}"))?;
        write_file(out, &png)?;
        if !request.json {
            note!("{}: the map with the robot's path", out.display());
        }
    }
    if request.json {
        out!("{}", serde_json::to_string(&result)?)?;
        return Ok(verdict_code(&result));
    }
    out!("{} on {} ({}):", program.to_arrows(), m.name, m.title)?;
    for (i, step) in result.steps.iter().enumerate() {
        let symbol = program.symbols[i];
        out!(
            "{:>3}. {} {:<14} → x {:6.1} cm, y {:6.1} cm, facing {:6.1}°, energy used {:>5}{}",
            i + 1,
            symbol.arrow(),
            symbol.id(),
            step.pose.x,
            step.pose.y,
            step.pose.theta_deg,
            step.energy_used,
            step.location
                .as_deref()
                .map(|l| format!("  at {l}"))
                .unwrap_or_default()
        )?;
    }
    let verdict = match result.verdict {
        Verdict::ReachedTarget => {
            format!("reached {}", result.reached.as_deref().unwrap_or_default())
        }
        Verdict::FinishedElsewhere => match &result.reached {
            Some(l) => format!("finished at {l}"),
            None => "finished between places".to_string(),
        },
        Verdict::OutOfEnergy => "out of energy".to_string(),
        Verdict::LeftMap => "left the map".to_string(),
    };
    out!(
        "{verdict}: energy used {} of {} ({} left)",
        result.energy_used,
        rule.capacity,
        result.energy_left
    )?;
    if let Some(to) = request.to {
        let feedback = Planner::new(sim)
            .feedback(&program.symbols, from, to)
            .map_err(|e| anyhow!("{e}"))?;
        out!("{}", feedback.message)?;
    }
    Ok(verdict_code(&result))
}

/// `hpl tasks check`, and `hpl run --task` without a robot: the run on the task's map, then
/// the verdict. Exit 0 when the task is passed, 6 when not.
pub fn check_task(
    id: &str,
    program: &Program,
    profile: &RobotProfile,
    rule: &EnergyRule,
    render: Option<&Path>,
    json: bool,
) -> Result<ExitCode> {
    let t = tasks::find(id).map_err(|e| anyhow!("{e}"))?;
    let check = t
        .check(&program.symbols, profile, rule)
        .map_err(|e| anyhow!("{e}"))?;
    if let Some(out) = render {
        let m = t.load_map().map_err(|e| anyhow!("{e}"))?;
        let start = t.start(&m).map_err(|e| anyhow!("{e}"))?;
        let run = Simulator::new(&m, profile, rule)
            .and_then(|s| s.run(&program.symbols, start, Some(&t.to)))
            .map_err(|e| anyhow!("{e}"))?;
        let png = render::preview_png(&m, &run.poses()).map_err(|e| anyhow!("{e}"))?;
        write_file(out, &png)?;
    }
    if json {
        out!("{}", serde_json::to_string(&check)?)?;
    } else {
        out!("{}: {}", t.title, program.to_arrows())?;
        out!(
            "{} — energy used {}{}",
            if check.passed { "passed" } else { "not yet" },
            check.energy_used,
            check
                .best_energy
                .map(|b| format!(" (the best possible: {b})"))
                .unwrap_or_default()
        )?;
        out!("{}", check.message)?;
    }
    Ok(if check.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(6)
    })
}
