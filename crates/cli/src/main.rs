//! `hpl`: read photos of hand-drawn arrows into robot programs, and make, train and measure the
//! models that do it.

// The doc comments of the commands are clap's help text, where `<id>` is meant literally.
#![allow(rustdoc::invalid_html_tags)]

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand, ValueEnum};
use hpl_classify::ClassifierKind;
use hpl_core::LayoutMode;
use hpl_lab::{dataset, evaluation, plot, training};
use hpl_reader::{Model, ReadError, Reader, overlay};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod playground_cmd;
mod robot_cmd;
use robot_cmd::{DEFAULT_ROBOT, ProgramSource, RunRequest};

#[derive(Parser)]
#[command(
    name = "hpl",
    version,
    about = "HPL: handwritten arrow programs for the Thymio II robot"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModeArg {
    Auto,
    Sheet,
    Cards,
}

impl ModeArg {
    fn layout(self) -> Option<LayoutMode> {
        match self {
            ModeArg::Auto => None,
            ModeArg::Sheet => Some(LayoutMode::Sheet),
            ModeArg::Cards => Some(LayoutMode::Cards),
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum SynthKind {
    /// Labelled single-glyph crops: DIR/<id>/NNNNN.png
    Glyphs,
    /// Whole sheet and card photos with JSON ground truth
    Sheets,
}

#[derive(Clone, Copy, ValueEnum)]
enum HandArg {
    /// The first generator (`hpl_synth::strokes`)
    First,
    /// The second, independently written generator (`hpl_synth::second_hand`)
    Second,
    /// Both: in turn for glyph sets, a coin per glyph on pages
    Both,
}

impl HandArg {
    fn hand(self) -> hpl_synth::Hand {
        match self {
            HandArg::First => hpl_synth::Hand::First,
            HandArg::Second => hpl_synth::Hand::Second,
            HandArg::Both => hpl_synth::Hand::Both,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Read photos of arrows (a sheet or a row of cards) into programs
    Read {
        /// Photos (JPEG or PNG)
        #[arg(required = true)]
        photos: Vec<PathBuf>,
        /// One JSON object per photo instead of text
        #[arg(long)]
        json: bool,
        /// Draw what was read on the photo and save it here (with several photos, the photo's name is appended)
        #[arg(long, value_name = "OUT.png")]
        overlay: Option<PathBuf>,
        /// Model file (default: the shipped model)
        #[arg(long, value_name = "M")]
        model: Option<PathBuf>,
        /// Layout of the photo
        #[arg(long, value_enum, default_value = "auto")]
        mode: ModeArg,
    },
    /// Classify images that each hold one symbol
    Classify {
        /// Images (JPEG or PNG), one symbol each
        #[arg(required = true)]
        images: Vec<PathBuf>,
        /// JSON lines instead of tab-separated text
        #[arg(long)]
        json: bool,
        /// Model file (default: the shipped model)
        #[arg(long, value_name = "M")]
        model: Option<PathBuf>,
    },
    /// Generate synthetic children's handwriting
    Synth {
        /// What to generate
        #[arg(value_enum)]
        kind: SynthKind,
        /// Output folder
        #[arg(long)]
        out: PathBuf,
        /// Number of files (glyphs: spread evenly over the six symbols; sheets: photos)
        #[arg(long)]
        count: usize,
        /// Seed: the same seed gives the same files
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// For sheets: only sheets, only cards, or both (default)
        #[arg(long, value_enum, default_value = "auto")]
        mode: ModeArg,
        /// Which stroke generator draws the glyphs: the first, the second (written
        /// independently of the first), or both (in turn for glyphs, a coin per glyph on pages)
        #[arg(long, value_enum, default_value = "first")]
        hand: HandArg,
    },
    /// Train a model on a glyph folder (DATA/<id>/*.png)
    Train {
        /// Glyph folder
        data: PathBuf,
        /// Where to write the model
        #[arg(long)]
        out: PathBuf,
        /// Classifier: tree, svm, mlp, knn, forest, adaboost, bayes
        #[arg(long, default_value = "forest")]
        classifier: ClassifierKind,
        /// Seed of the fit
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Epochs of the glyph network averaged with the classifier (0: classifier alone)
        #[arg(long, default_value_t = hpl_classify::cnn::CNN_EPOCHS)]
        cnn_epochs: usize,
    },
    /// Save the arrows of photos as labelled training glyphs and pages, with the program each
    /// photo's author meant
    Collect {
        /// Photos (JPEG or PNG), all of the same program
        #[arg(required = true)]
        photos: Vec<PathBuf>,
        /// The program the photos show (ids or arrows, e.g. "up up rotate_left" or "↑ ↑ ↺")
        #[arg(long)]
        program: String,
        /// Folder to add to: OUT/glyphs (for `hpl train`) and OUT/pages (for `hpl eval`)
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Model file (default: the shipped model), to report the arrows it reads otherwise
        #[arg(long, value_name = "M")]
        model: Option<PathBuf>,
        /// Layout of the photos
        #[arg(long, value_enum, default_value = "auto")]
        mode: ModeArg,
    },
    /// Evaluate a model on a glyph folder or a folder of photos with JSON ground truth
    Eval {
        /// Glyph folder (DATA/<id>/*.png) or page folder (*.json + photos)
        data: PathBuf,
        /// Model file (default: the shipped model)
        #[arg(long, value_name = "M")]
        model: Option<PathBuf>,
        /// JSON instead of a table
        #[arg(long)]
        json: bool,
        /// Save a picture of the confusion matrix
        #[arg(long, value_name = "OUT.png")]
        plot: Option<PathBuf>,
    },
    /// Talk to a Thymio II (or the Aseba playground's simulated one)
    Robot {
        #[command(subcommand)]
        command: RobotCommand,
    },
    /// Run a program on a Thymio II: from a photo, or from --program text. Without --robot,
    /// predict where it would go
    Run {
        /// Photo of the program (or give --program)
        photo: Option<PathBuf>,
        /// The program as text, e.g. "up up rotate_left" or "↑ ↑ ↺"
        #[arg(long, value_name = "TEXT", conflicts_with = "photo")]
        program: Option<String>,
        /// The robot: tcp:HOST:PORT or serial:PATH (e.g. serial:/dev/ttyACM0)
        #[arg(long, value_name = "ADDR")]
        robot: Option<String>,
        /// Robot profile (JSON, as written by `hpl calibrate`); default: the simulator's
        #[arg(long, value_name = "FILE")]
        profile: Option<PathBuf>,
        /// Model file for the photo (default: the shipped model)
        #[arg(long, value_name = "M")]
        model: Option<PathBuf>,
        /// Layout of the photo
        #[arg(long, value_enum, default_value = "auto")]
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
        #[arg(long, value_name = "MAP", default_value = playground_cmd::DEFAULT_MAP)]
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
        /// One JSON object at the end instead of text
        #[arg(long)]
        json: bool,
        /// Seconds to wait for the robot's answers
        #[arg(long, default_value_t = 5.0, value_name = "S")]
        timeout: f64,
    },
    /// Simulate a program on a playground map: path, energy, places visited
    Sim {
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
        /// Robot profile (JSON, as written by `hpl calibrate`)
        #[arg(long, value_name = "FILE")]
        profile: Option<PathBuf>,
        /// JSON instead of text
        #[arg(long)]
        json: bool,
    },
    /// The best program from one place to another: least energy (default) or fewest steps
    Plan {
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
        /// Robot profile (JSON, as written by `hpl calibrate`)
        #[arg(long, value_name = "FILE")]
        profile: Option<PathBuf>,
        /// JSON instead of text
        #[arg(long)]
        json: bool,
    },
    /// The scaffolded tasks: list them, show one, check a program against one
    Tasks {
        #[command(subcommand)]
        command: TasksCommand,
    },
    /// Playground maps: list, show, print, and write as Aseba Playground worlds
    Map {
        #[command(subcommand)]
        command: MapCommand,
    },
    /// Write a program as an Aseba Studio file (.aesl) that runs on the robot by itself
    ExportAesl {
        /// Photo of the program (or give --program)
        photo: Option<PathBuf>,
        /// The program as text, e.g. "up up rotate_left"
        #[arg(long, value_name = "TEXT", conflicts_with = "photo")]
        program: Option<String>,
        /// Where to write the .aesl file
        #[arg(long, value_name = "FILE.aesl")]
        out: PathBuf,
        /// Robot profile (JSON, as written by `hpl calibrate`)
        #[arg(long, value_name = "FILE")]
        profile: Option<PathBuf>,
        /// Model file for the photo (default: the shipped model)
        #[arg(long, value_name = "M")]
        model: Option<PathBuf>,
        /// Layout of the photo
        #[arg(long, value_enum, default_value = "auto")]
        mode: ModeArg,
        /// Export even if some symbols of the photo are unsure
        #[arg(long)]
        accept_unsure: bool,
    },
    /// Measure a robot's speed and turn rate on the printed calibration strip
    Calibrate {
        /// The robot: tcp:HOST:PORT or serial:PATH
        #[arg(long, value_name = "ADDR")]
        robot: Option<String>,
        /// Write the strip to print (PNG, 300 dpi, true scale)
        #[arg(long, value_name = "STRIP.png")]
        print: Option<PathBuf>,
        /// Where to write the measured profile (JSON, for --profile)
        #[arg(long, value_name = "PROFILE.json")]
        out: Option<PathBuf>,
        /// The profile to start from (default: the simulator's)
        #[arg(long, value_name = "FILE")]
        profile: Option<PathBuf>,
        /// Seconds to wait for the robot's answers
        #[arg(long, default_value_t = 5.0, value_name = "S")]
        timeout: f64,
    },
    /// Stop a robot: stop its program and write 0 to both motor targets, then confirm
    Stop {
        /// The robot: tcp:HOST:PORT or serial:PATH
        #[arg(long, value_name = "ADDR")]
        robot: String,
        /// Seconds to wait for the robot's answers
        #[arg(long, default_value_t = 5.0, value_name = "S")]
        timeout: f64,
    },
    /// Compare all seven classifiers on a seeded 60/40 split of a glyph folder
    Compare {
        /// Glyph folder
        data: PathBuf,
        /// Seed of the split and the fits
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Epochs of the glyph network compared alone and averaged with the forest (0: skip)
        #[arg(long, default_value_t = hpl_classify::cnn::CNN_EPOCHS)]
        cnn_epochs: usize,
        /// JSON instead of a table
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum TasksCommand {
    /// The tasks in teaching order
    List {
        /// JSON instead of text
        #[arg(long)]
        json: bool,
    },
    /// A task's text, map, start, target, success rule and teacher's note
    Show {
        /// The task's id (see `hpl tasks list`)
        task: String,
        /// JSON instead of text
        #[arg(long)]
        json: bool,
    },
    /// Check a program (a photo, or --program) against a task in the simulator
    Check {
        /// The task's id
        task: String,
        /// Photo of the program (or give --program)
        photo: Option<PathBuf>,
        /// The program as text
        #[arg(long, value_name = "TEXT", conflicts_with = "photo")]
        program: Option<String>,
        /// Draw the map and the robot's path here
        #[arg(long, value_name = "OUT.png")]
        render: Option<PathBuf>,
        /// Model file for the photo (default: the shipped model)
        #[arg(long, value_name = "M")]
        model: Option<PathBuf>,
        /// Check even if some symbols of the photo are unsure
        #[arg(long)]
        accept_unsure: bool,
        /// JSON instead of text
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum MapCommand {
    /// The shipped maps
    List {
        /// A JSON array of names
        #[arg(long)]
        json: bool,
    },
    /// A map's size, places and start
    Show {
        /// A shipped map's name or a TOML file
        map: String,
        /// JSON instead of text
        #[arg(long)]
        json: bool,
    },
    /// Render a map: true scale for printing, or a preview
    Render {
        /// A shipped map's name or a TOML file
        map: String,
        /// A PNG at true scale (print it at 100 %)
        #[arg(long, value_name = "OUT.png")]
        print: Option<PathBuf>,
        /// A small preview PNG with the places named
        #[arg(long, value_name = "OUT.png")]
        preview: Option<PathBuf>,
        /// Resolution of --print
        #[arg(long, default_value_t = 300.0)]
        dpi: f64,
        /// Cut the print into pages: a4, a3, or none (one large image)
        #[arg(long, default_value = "a4")]
        paper: String,
    },
    /// Write an Aseba Playground world (DIR/NAME.playground and its ground texture)
    World {
        /// A shipped map's name or a TOML file
        map: String,
        /// Output folder
        dir: PathBuf,
    },
}

#[derive(Subcommand)]
enum RobotCommand {
    /// Connect and print the node's id, name and protocol version
    List {
        /// The robot: tcp:HOST:PORT or serial:PATH
        #[arg(long, value_name = "ADDR", default_value = DEFAULT_ROBOT)]
        robot: String,
        /// Seconds to wait for the robot's answers
        #[arg(long, default_value_t = 5.0, value_name = "S")]
        timeout: f64,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Read {
            photos,
            json,
            overlay,
            model,
            mode,
        } => read(
            &photos,
            json,
            overlay.as_deref(),
            model.as_deref(),
            mode.layout(),
        ),
        Command::Classify {
            images,
            json,
            model,
        } => classify(&images, json, model.as_deref()),
        Command::Collect {
            photos,
            program,
            out,
            model,
            mode,
        } => collect(&photos, &program, &out, model.as_deref(), mode.layout()),
        Command::Synth {
            kind,
            out,
            count,
            seed,
            mode,
            hand,
        } => synth(kind, &out, count, seed, mode.layout(), hand.hand()),
        Command::Train {
            data,
            out,
            classifier,
            seed,
            cnn_epochs,
        } => train(&data, &out, classifier, seed, cnn_epochs),
        Command::Eval {
            data,
            model,
            json,
            plot,
        } => eval(&data, model.as_deref(), json, plot.as_deref()),
        Command::Compare {
            data,
            seed,
            cnn_epochs,
            json,
        } => compare(&data, seed, cnn_epochs, json),
        Command::Robot {
            command: RobotCommand::List { robot, timeout },
        } => robot_cmd::robot_list(&robot, timeout),
        Command::Stop { robot, timeout } => robot_cmd::robot_stop(&robot, timeout),
        Command::Calibrate {
            robot,
            print,
            out,
            profile,
            timeout,
        } => robot_cmd::calibrate(
            robot.as_deref(),
            print.as_deref(),
            profile.as_deref(),
            out.as_deref(),
            timeout,
        ),
        Command::Run {
            photo,
            program,
            robot,
            profile,
            model,
            mode,
            accept_unsure,
            overlay,
            task,
            map,
            from,
            to,
            render,
            json,
            timeout,
        } => robot_cmd::run(&RunRequest {
            source: ProgramSource {
                photo: photo.as_deref(),
                text: program.as_deref(),
                model: model.as_deref(),
                mode: mode.layout(),
                accept_unsure,
                overlay: overlay.as_deref(),
            },
            robot: robot.as_deref(),
            profile: profile.as_deref(),
            task: task.as_deref(),
            sim: playground_cmd::SimRequest {
                map: &map,
                from: from.as_deref(),
                to: to.as_deref(),
                render: render.as_deref(),
                json,
            },
            json,
            timeout,
        }),
        Command::Sim {
            map,
            program,
            from,
            to,
            render,
            profile,
            json,
        } => (|| {
            let program = hpl_core::Program::parse(&program)
                .map_err(|e| anyhow::anyhow!("--program: {e}"))?;
            let profile = robot_cmd::load_profile(profile.as_deref())?;
            playground_cmd::simulate(
                &program,
                &profile,
                &hpl_core::EnergyRule::default(),
                &playground_cmd::SimRequest {
                    map: &map,
                    from: from.as_deref(),
                    to: to.as_deref(),
                    render: render.as_deref(),
                    json,
                },
            )
        })(),
        Command::Plan {
            map,
            from,
            to,
            fewest_steps,
            profile,
            json,
        } => robot_cmd::load_profile(profile.as_deref()).and_then(|profile| {
            playground_cmd::plan(
                &map,
                from.as_deref(),
                &to,
                fewest_steps,
                &profile,
                &hpl_core::EnergyRule::default(),
                json,
            )
        }),
        Command::Tasks { command } => match command {
            TasksCommand::List { json } => playground_cmd::tasks_list(json),
            TasksCommand::Show { task, json } => playground_cmd::tasks_show(&task, json),
            TasksCommand::Check {
                task,
                photo,
                program,
                render,
                model,
                accept_unsure,
                json,
            } => robot_cmd::task_check(
                &task,
                &ProgramSource {
                    photo: photo.as_deref(),
                    text: program.as_deref(),
                    model: model.as_deref(),
                    mode: None,
                    accept_unsure,
                    overlay: None,
                },
                render.as_deref(),
                json,
            ),
        },
        Command::Map { command } => match command {
            MapCommand::List { json } => playground_cmd::map_list(json),
            MapCommand::Show { map, json } => playground_cmd::map_show(&map, json),
            MapCommand::Render {
                map,
                print,
                preview,
                dpi,
                paper,
            } => {
                playground_cmd::map_render(&map, print.as_deref(), preview.as_deref(), dpi, &paper)
            }
            MapCommand::World { map, dir } => playground_cmd::map_world(&map, &dir),
        },
        Command::ExportAesl {
            photo,
            program,
            out,
            profile,
            model,
            mode,
            accept_unsure,
        } => robot_cmd::export_aesl(
            &ProgramSource {
                photo: photo.as_deref(),
                text: program.as_deref(),
                model: model.as_deref(),
                mode: mode.layout(),
                accept_unsure,
                overlay: None,
            },
            profile.as_deref(),
            &out,
        ),
    };
    match outcome {
        Ok(code) => code,
        Err(e) => {
            eprintln!("hpl: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn progress_bar(total: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} ({eta})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

fn overlay_path(base: &Path, photo: &Path, several: bool) -> PathBuf {
    if !several {
        return base.to_path_buf();
    }
    let stem = base
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("overlay");
    let photo_stem = photo
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("photo");
    base.with_file_name(format!("{stem}-{photo_stem}.png"))
}

fn read(
    photos: &[PathBuf],
    json: bool,
    overlay_out: Option<&Path>,
    model: Option<&Path>,
    mode: Option<LayoutMode>,
) -> Result<ExitCode> {
    let reader = Reader::new(Model::load_or_shipped(model)?);
    let mut failed = 0;
    for path in photos {
        match reader.read_file(path, mode) {
            Ok(reading) => {
                let unsure = reading.unsure_positions();
                if json {
                    let value = json!({
                        "path": path.display().to_string(),
                        "mode": reading.mode.id(),
                        "program": reading.symbols.iter().map(|s| s.class.id()).collect::<Vec<_>>(),
                        "symbols": reading.symbols,
                        "unsure": unsure,
                    });
                    println!("{value}");
                } else {
                    let words: Vec<String> = reading
                        .symbols
                        .iter()
                        .map(|s| format!("{}{}", s.class.id(), if s.unsure { "?" } else { "" }))
                        .collect();
                    println!("{}: {}", path.display(), words.join(" "));
                }
                for i in &unsure {
                    let s = &reading.symbols[*i];
                    eprintln!(
                        "{}: symbol {} looks like {} {} but only {:.0}% sure: ask the child to redraw it",
                        path.display(),
                        i + 1,
                        s.class.arrow(),
                        s.class.id(),
                        s.confidence * 100.0
                    );
                }
                if let Some(base) = overlay_out {
                    let out = overlay_path(base, path, photos.len() > 1);
                    overlay::draw(&reading)
                        .save(&out)
                        .with_context(|| format!("could not write overlay {}", out.display()))?;
                }
            }
            Err(e) => {
                failed += 1;
                if json {
                    println!(
                        "{}",
                        json!({"path": path.display().to_string(), "error": e.to_string()})
                    );
                }
                eprintln!("{}: {e}", path.display());
                // A page without arrows still gets its picture: the marks that were seen and
                // ignored show the child why.
                if let (ReadError::NoArrows(reading), Some(base)) = (&e, overlay_out) {
                    let out = overlay_path(base, path, photos.len() > 1);
                    overlay::draw(reading)
                        .save(&out)
                        .with_context(|| format!("could not write overlay {}", out.display()))?;
                }
            }
        }
    }
    Ok(if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

fn collect(
    photos: &[PathBuf],
    program: &str,
    out: &Path,
    model: Option<&Path>,
    mode: Option<LayoutMode>,
) -> Result<ExitCode> {
    let program = hpl_core::Program::parse(program).context("--program")?;
    if program.is_empty() {
        bail!("--program is empty: give the arrows the photos show, e.g. \"↑ ↑ ↻\"");
    }
    let reader = Reader::new(Model::load_or_shipped(model)?);
    let mut failed = 0;
    for path in photos {
        match hpl_lab::collect::collect(&reader, path, &program, mode, out) {
            Ok(collected) => {
                let read_otherwise = match collected.disagreements.as_slice() {
                    [] => String::new(),
                    misread => format!(
                        " (the model read otherwise: {})",
                        misread
                            .iter()
                            .map(|(i, s)| format!("symbol {} as {} {}", i + 1, s.arrow(), s.id()))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                };
                println!(
                    "{}: saved {} glyphs and the page {}{read_otherwise}",
                    path.display(),
                    collected.glyphs.len(),
                    collected.page.display()
                );
            }
            Err(e) => {
                failed += 1;
                eprintln!("{}: {e}", path.display());
            }
        }
    }
    Ok(if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

fn classify(images: &[PathBuf], json: bool, model: Option<&Path>) -> Result<ExitCode> {
    let model = Model::load_or_shipped(model)?;
    let mut failed = 0;
    for path in images {
        let outcome = (|| -> Result<_, ReadError> {
            let photo = hpl_vision::load_photo_file(path, &hpl_vision::LoadOptions::default())?;
            model.classify_image(&photo.rgb)
        })();
        match outcome {
            Ok(p) => {
                if json {
                    println!(
                        "{}",
                        json!({"path": path.display().to_string(), "class": p.class.id(),
                               "confidence": p.confidence, "unsure": p.unsure})
                    );
                } else {
                    println!("{}\t{}\t{:.3}", path.display(), p.class.id(), p.confidence);
                }
            }
            Err(e) => {
                failed += 1;
                if json {
                    println!(
                        "{}",
                        json!({"path": path.display().to_string(), "error": e.to_string()})
                    );
                }
                eprintln!("{}: {e}", path.display());
            }
        }
    }
    Ok(if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

fn synth(
    kind: SynthKind,
    out: &Path,
    count: usize,
    seed: u64,
    mode: Option<LayoutMode>,
    hand: hpl_synth::Hand,
) -> Result<ExitCode> {
    if count == 0 {
        bail!("--count must be at least 1");
    }
    std::fs::create_dir_all(out).with_context(|| format!("could not create {}", out.display()))?;
    let bar = progress_bar(count, "generating");
    let progress = |done: usize| bar.set_position(done as u64);
    match kind {
        SynthKind::Glyphs => hpl_synth::write_glyphs(out, count, seed, hand, &progress)?,
        SynthKind::Sheets => hpl_synth::write_pages(out, count, seed, mode, hand, &progress)?,
    }
    bar.finish_and_clear();
    eprintln!("wrote {count} files to {}", out.display());
    Ok(ExitCode::SUCCESS)
}

fn load_glyph_set(data: &Path) -> Result<dataset::GlyphSet> {
    let bar = progress_bar(0, "reading");
    let set = dataset::load_glyphs(data, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    for folder in &set.unknown_folders {
        eprintln!("warning: skipped {}: not a symbol id", folder.display());
    }
    const SHOWN: usize = 5;
    for (path, reason) in set.failures.iter().take(SHOWN) {
        eprintln!("warning: skipped {}: {reason}", path.display());
    }
    if set.failures.len() > SHOWN {
        eprintln!(
            "warning: skipped {} more files that could not be used ({} of {} in all)",
            set.failures.len() - SHOWN,
            set.failures.len(),
            set.failures.len() + set.samples.len()
        );
    }
    if set.samples.is_empty() {
        bail!("no usable glyphs in {}", data.display());
    }
    Ok(set)
}

fn train(
    data: &Path,
    out: &Path,
    kind: ClassifierKind,
    seed: u64,
    cnn_epochs: usize,
) -> Result<ExitCode> {
    let set = load_glyph_set(data)?;
    let samples: Vec<_> = set.samples.iter().collect();
    eprintln!("training {kind} on {} glyphs…", samples.len());
    let bar = progress_bar(cnn_epochs, "glyph network, epoch");
    let model = training::train_model(&samples, kind, seed, cnn_epochs, &|epoch, loss| {
        bar.set_message(format!("loss {loss:.3}"));
        bar.set_position(epoch as u64);
    })?;
    bar.finish_and_clear();
    model.save(out)?;
    let kind = model.describe_kind();
    let counts: Vec<String> = hpl_core::Symbol::ALL
        .iter()
        .zip(model.training.samples_per_class)
        .map(|(s, n)| format!("{}={n}", s.id()))
        .collect();
    eprintln!("wrote {} ({kind}; {})", out.display(), counts.join(", "));
    Ok(ExitCode::SUCCESS)
}

fn eval(
    data: &Path,
    model_path: Option<&Path>,
    json: bool,
    plot_out: Option<&Path>,
) -> Result<ExitCode> {
    let model = Model::load_or_shipped(model_path)?;
    let kind = model.describe_kind();
    let (matrix, title) = if dataset::is_page_folder(data) {
        let pages = dataset::load_pages(data)?;
        let reader = Reader::new(model);
        let bar = progress_bar(pages.len(), "reading");
        let result =
            evaluation::evaluate_pages(&reader, &pages, &|done| bar.set_position(done as u64));
        bar.finish_and_clear();
        if json {
            println!(
                "{}",
                json!({
                    "kind": "pages", "classifier": kind, "pages": result.pages,
                    "exact": result.exact, "exact_rate": result.exact_rate(),
                    "right_count": result.right_count, "right_mode": result.right_mode,
                    "missed": result.missed, "extra": result.extra,
                    "failures": result.failures, "matched_symbols": result.matrix.to_json(),
                })
            );
        } else {
            println!("{} photos, classifier {kind}", result.pages);
            println!(
                "exact program: {}/{} ({:.1}%)",
                result.exact,
                result.pages,
                result.exact_rate() * 100.0
            );
            println!(
                "right number of symbols: {}/{}; layout detected right: {}/{}",
                result.right_count, result.pages, result.right_mode, result.pages
            );
            println!("symbols missed: {}, extra: {}", result.missed, result.extra);
            for (path, reason) in &result.failures {
                println!("failed: {path}: {reason}");
            }
            println!("\nmatched symbols (rows true, columns predicted):");
            println!("{}", result.matrix.to_table());
        }
        let title = format!(
            "{kind} on {} photos: {:.1}% exact programs",
            result.pages,
            result.exact_rate() * 100.0
        );
        (result.matrix, title)
    } else {
        let set = load_glyph_set(data)?;
        let samples: Vec<_> = set.samples.iter().collect();
        let result = evaluation::evaluate_glyphs(&model, &samples);
        if json {
            println!(
                "{}",
                json!({
                    "kind": "glyphs", "classifier": kind,
                    "confusion": result.matrix.to_json(),
                    "unsure": result.unsure, "wrong": result.wrong, "wrong_and_unsure": result.unsure_wrong,
                    "skipped": set.failures.len(),
                })
            );
        } else {
            println!("{} glyphs, classifier {kind}", samples.len());
            println!("{}", result.matrix.to_table());
            println!(
                "flagged unsure: {} ({} of the {} mistakes)",
                result.unsure, result.unsure_wrong, result.wrong
            );
        }
        let title = format!("{kind} on {} glyphs", samples.len());
        (result.matrix, title)
    };
    if let Some(out) = plot_out {
        plot::confusion_matrix(&matrix, &title)
            .save(out)
            .with_context(|| format!("could not write {}", out.display()))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn compare(data: &Path, seed: u64, cnn_epochs: usize, json: bool) -> Result<ExitCode> {
    let set = load_glyph_set(data)?;
    let steps = ClassifierKind::ALL.len() + usize::from(cnn_epochs > 0);
    let bar = progress_bar(steps, "fitting");
    let rows = evaluation::compare(&set.samples, seed, cnn_epochs, &|name| {
        bar.set_message(name.to_string());
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    if json {
        let rows: Vec<_> = rows
            .iter()
            .map(|r| {
                json!({"classifier": r.classifier, "accuracy": r.matrix.accuracy(),
                       "macro_f1": r.matrix.macro_f1(), "fit_seconds": r.fit_seconds,
                       "confusion": r.matrix.to_json()})
            })
            .collect();
        println!("{}", serde_json::Value::Array(rows));
        return Ok(ExitCode::SUCCESS);
    }
    let symbols = hpl_core::Symbol::ALL;
    print!(
        "{:<10} {:>8} {:>8} {:>7}",
        "classifier", "accuracy", "macro-F1", "fit s"
    );
    for s in symbols {
        print!(" {:>6}", format!("F1 {}", s.arrow()));
    }
    println!();
    for r in &rows {
        print!(
            "{:<10} {:>7.1}% {:>8.3} {:>7.1}",
            r.classifier,
            r.matrix.accuracy() * 100.0,
            r.matrix.macro_f1(),
            r.fit_seconds
        );
        for s in symbols {
            match r.matrix.f1(s.index()) {
                Some(f) => print!(" {f:>6.3}"),
                None => print!(" {:>6}", "–"),
            }
        }
        println!();
    }
    Ok(ExitCode::SUCCESS)
}
