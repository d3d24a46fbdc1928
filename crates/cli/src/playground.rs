//! The playground commands: `hpl sim`, `hpl plan`, `hpl tasks list|show|check`,
//! `hpl map list|show|render|world`, and the simulated run behind `hpl run` when no robot is
//! given.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, anyhow, bail};
use clap::{ArgGroup, Args, Subcommand};
use hpl_core::{EnergyRule, Program, RobotProfile, motion::Pose};
use hpl_playground::map::Map;
use hpl_playground::planner::{Objective, Planner};
use hpl_playground::run_picture;
use hpl_playground::sim::{SimResult, Verdict};
use hpl_playground::tasks::{self, Format};
use hpl_playground::{render, world};
use hpl_words::{ChildFeedback, Language, TeacherFeedback};
use serde_json::json;

use crate::args::{LangArg, ModelArg, ProfileArg, help};
use crate::program::{PhotoOptions, ProgramArgs, UNSURE};

/// The map `hpl run` uses when none is given.
pub const DEFAULT_MAP: &str = "justhink";

/// Simulate a program on a playground map: path, energy, places visited
#[derive(Args)]
#[command(group(ArgGroup::new("place").required(true).args(["map", "task"])))]
pub struct SimArgs {
    /// The map (a shipped map's name, see `hpl map list`, or a TOML file)
    #[arg(long, value_name = "MAP")]
    map: Option<String>,
    /// Run on a task's map from its start, towards its target (see `hpl tasks list`)
    #[arg(long, value_name = "T", conflicts_with_all = ["from", "heading"])]
    task: Option<String>,
    /// The program, e.g. "up up rotate_left"
    #[arg(long, value_name = "TEXT")]
    program: String,
    /// Start on this location (default: the map's start)
    #[arg(long, value_name = "LOC")]
    from: Option<String>,
    /// Start facing this way, degrees counter-clockwise from +x (default: the map's start
    /// heading)
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    heading: Option<f64>,
    /// The location the program should reach (says how far from the best; with --task, the
    /// task's target unless given)
    #[arg(long, value_name = "LOC")]
    to: Option<String>,
    /// Draw the map and the robot's path here
    #[arg(long, value_name = "OUT.png")]
    render: Option<PathBuf>,
    #[command(flatten)]
    profile: ProfileArg,
    #[command(flatten)]
    lang: LangArg,
    /// JSON instead of text
    #[arg(long)]
    json: bool,
}

impl SimArgs {
    /// Prints the simulated run.
    pub fn run(self) -> Result<ExitCode> {
        let program = Program::parse(&self.program).map_err(|e| anyhow!("--program: {e}"))?;
        let profile = self.profile.load()?;
        let place = Place::of(
            self.task.as_deref(),
            self.map.as_deref(),
            self.from.as_deref(),
            self.heading,
            self.to.as_deref(),
        )?;
        let request = SimRequest {
            map: &place.map,
            from: place.from.as_deref(),
            heading_deg: place.heading_deg,
            to: place.to.as_deref(),
            render: self.render.as_deref(),
            language: self.lang.language(),
            json: self.json,
        };
        simulate(&program, &profile, &profile.energy_rule(), &request)
    }
}

/// The best program from one place to another: least energy (default) or fewest steps
#[derive(Args)]
#[command(group(ArgGroup::new("place").required(true).args(["map", "task"])))]
pub struct PlanArgs {
    /// The map
    #[arg(long, value_name = "MAP")]
    map: Option<String>,
    /// Plan a task: from its start on its map to its target (see `hpl tasks list`)
    #[arg(long, value_name = "T", conflicts_with_all = ["from", "heading"])]
    task: Option<String>,
    /// Start location (default: the map's start)
    #[arg(long, value_name = "LOC")]
    from: Option<String>,
    /// Start facing this way, degrees counter-clockwise from +x (default: the map's start
    /// heading)
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    heading: Option<f64>,
    /// Target location (with --task, the task's target unless given)
    #[arg(long, value_name = "LOC", required_unless_present = "task")]
    to: Option<String>,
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
        let rule = profile.energy_rule();
        let place = Place::of(
            self.task.as_deref(),
            self.map.as_deref(),
            self.from.as_deref(),
            self.heading,
            self.to.as_deref(),
        )?;
        let m = map(&place.map)?;
        let from = start(&m, place.from.as_deref(), place.heading_deg)?;
        let objective = if self.fewest_steps {
            Objective::FewestSteps
        } else {
            Objective::LeastEnergy
        };
        let to = place.to.as_deref().context("say where to: --to LOC")?;
        let planner = Planner::from_map(&m, &profile, &rule).map_err(|e| anyhow!("{e}"))?;
        let origin = planner.simulator().start_of(&from);
        let Some(best) = planner
            .plan(from, to, objective)
            .map_err(|e| anyhow!("{e}"))?
        else {
            if self.json {
                out!(
                    "{}",
                    json!({"program": null, "energy": null, "steps": null, "target": to, "start": origin})
                )?;
            }
            note!(
                "hpl: {to} cannot be reached on {} {origin} with the energy the robot has",
                m.name
            );
            return Ok(ExitCode::from(5));
        };
        if self.json {
            out!("{}", serde_json::to_string(&best)?)?;
        } else {
            out!("{} {origin} to {to}:", m.name)?;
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

/// Where `hpl sim` and `hpl plan` start and go: from a task, or from `--map`, `--from`,
/// `--heading` and `--to` (clap makes sure that `--task` comes without the first three).
struct Place {
    map: String,
    from: Option<String>,
    heading_deg: Option<f64>,
    to: Option<String>,
}

impl Place {
    fn of(
        task: Option<&str>,
        map: Option<&str>,
        from: Option<&str>,
        heading_deg: Option<f64>,
        to: Option<&str>,
    ) -> Result<Place> {
        match task {
            Some(id) => {
                let t = tasks::find(id).map_err(|e| anyhow!("{e}"))?;
                Ok(Place {
                    map: t.map,
                    from: Some(t.from),
                    heading_deg: Some(t.heading_deg),
                    to: Some(to.map_or(t.to, str::to_string)),
                })
            }
            None => Ok(Place {
                map: map
                    .context("say which map: --map M or --task T")?
                    .to_string(),
                from: from.map(str::to_string),
                heading_deg,
                to: to.map(str::to_string),
            }),
        }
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
    #[command(flatten)]
    lang: LangArg,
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
            let language = self.lang.language();
            for (i, t) in tasks.iter().enumerate() {
                let title =
                    hpl_words::task_title(language, &t.id).unwrap_or_else(|| t.title.clone());
                out!("{:>2}. {:<18} {:<9} {title}", i + 1, t.id, t.map)?;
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
    #[command(flatten)]
    lang: LangArg,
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
        let language = self.lang.language();
        let title = hpl_words::task_title(language, &t.id).unwrap_or_else(|| t.title.clone());
        let text = hpl_words::task_text(language, &t.id).unwrap_or_else(|| t.text.clone());
        let teacher = hpl_words::task_teacher(language, &t.id).unwrap_or_else(|| t.teacher.clone());
        out!("{} — {title}", t.id)?;
        out!("For the child: {text}")?;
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
        out!("For the teacher: {teacher}")?;
        let answer = t.answer_program().map_err(|e| anyhow!("{e}"))?;
        out!("Answer key: {} ({answer})", answer.to_arrows())?;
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
    #[command(flatten)]
    profile: ProfileArg,
    #[command(flatten)]
    lang: LangArg,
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
        let profile = self.profile.load()?;
        check_task(
            &self.task,
            &program,
            &profile,
            &profile.energy_rule(),
            self.render.as_deref(),
            self.lang.language(),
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
    #[command(flatten)]
    lang: LangArg,
}

impl MapRenderArgs {
    /// `--print OUT.pdf|OUT.png` at true scale (see `hpl print map`), `--preview OUT.png`.
    fn run(self) -> Result<ExitCode> {
        let m = map(&self.map)?;
        if self.print.is_none() && self.preview.is_none() {
            bail!("say what to render: --print OUT.pdf (true scale) or --preview OUT.png");
        }
        let layout = crate::print::layout(&self.paper)?;
        let lang = self.lang.language();
        if let Some(out) = &self.print {
            crate::print::print_map(&m, layout, self.ink_saver, lang, out, self.dpi)?;
        }
        if let Some(out) = &self.preview {
            let png = render::preview_png(&m, &[], &hpl_words::run_legend(lang, &m).places)
                .map_err(|e| anyhow!("{e}"))?;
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

fn start(map: &Map, from: Option<&str>, heading_deg: Option<f64>) -> Result<Pose> {
    map.start_at(from, heading_deg).map_err(|e| match from {
        Some(_) => anyhow!("--from: {e}"),
        None => anyhow!("{e}"),
    })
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
    /// Start heading, degrees (default: the map's start heading).
    pub heading_deg: Option<f64>,
    /// A location the program should reach.
    pub to: Option<&'a str>,
    /// Write the run's picture here.
    pub render: Option<&'a Path>,
    /// The language of the feedback and the picture's legend.
    pub language: Language,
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
    let from = start(&m, request.from, request.heading_deg)?;
    let language = request.language;
    let report = hpl_app::simulate(
        program,
        profile,
        rule,
        &hpl_app::SimRequest {
            map: &m,
            from,
            to: request.to,
            language,
        },
    )
    .map_err(|e| anyhow!("{e}"))?;
    let result = &report.result;
    if let Some(out) = request.render {
        let legend = hpl_words::run_legend(language, &m);
        let png = run_picture::run_png(&m, result, rule, &legend).map_err(|e| anyhow!("{e}"))?;
        write_file(out, &png)?;
        if !request.json {
            note!("{}: the map with the robot's path", out.display());
        }
    }
    if request.json {
        out!("{}", serde_json::to_string(&report)?)?;
        return Ok(verdict_code(result));
    }
    out!(
        "{} on {} ({}), {}:",
        program.to_arrows(),
        m.name,
        m.title,
        result.start
    )?;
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
    if let (Some(child), Some(teacher)) = (&report.child, &report.teacher) {
        print_feedback(child, teacher, None)?;
    }
    Ok(verdict_code(result))
}

/// The child's feedback, then the teacher's lines (indented), after `start` when given.
pub fn print_feedback(
    child: &ChildFeedback,
    teacher: &TeacherFeedback,
    start: Option<&str>,
) -> Result<()> {
    out!("")?;
    out!("{}", child.text())?;
    out!("")?;
    for line in start
        .into_iter()
        .chain(teacher.lines.iter().map(String::as_str))
    {
        out!("  {line}")?;
    }
    Ok(())
}

/// `hpl tasks check`, and `hpl run --task` without a robot: the run on the task's map, then
/// the verdict. Exit 0 when the task is passed, 6 when not.
pub fn check_task(
    id: &str,
    program: &Program,
    profile: &RobotProfile,
    rule: &EnergyRule,
    render: Option<&Path>,
    language: Language,
    json: bool,
) -> Result<ExitCode> {
    let t = tasks::find(id).map_err(|e| anyhow!("{e}"))?;
    let report =
        hpl_app::check_task(&t, program, profile, rule, language).map_err(|e| anyhow!("{e}"))?;
    if let Some(out) = render {
        let legend = hpl_words::run_legend(language, &report.map);
        let png = run_picture::run_png(&report.map, &report.run, rule, &legend)
            .map_err(|e| anyhow!("{e}"))?;
        write_file(out, &png)?;
    }
    let check = &report.check;
    if json {
        out!("{}", serde_json::to_string(&report.json())?)?;
    } else {
        let title = hpl_words::task_title(language, &t.id).unwrap_or_else(|| t.title.clone());
        out!("{title} — {}", program.to_arrows())?;
        let start = hpl_words::start_for_teacher(language, &t.map, &check.start);
        print_feedback(&report.child, &report.teacher, Some(&start))?;
    }
    Ok(if check.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(6)
    })
}
