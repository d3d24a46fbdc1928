//! `hpl`: read photos of hand-drawn arrows into robot programs, and make, train and measure the
//! models that do it.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand, ValueEnum};
use hpl_classify::ClassifierKind;
use hpl_core::LayoutMode;
use hpl_reader::{Model, ReadError, Reader, dataset, evaluation, overlay, plot, training};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
    /// Stop a robot: write 0 to both motor targets and confirm (stops a running program that
    /// keeps setting them)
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

/// Where `asebaswitch` (in front of the playground or a robot) listens by default.
const DEFAULT_ROBOT: &str = "tcp:127.0.0.1:33334";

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
        Command::Synth {
            kind,
            out,
            count,
            seed,
            mode,
        } => synth(kind, &out, count, seed, mode.layout()),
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
        } => robot_list(&robot, timeout),
        Command::Stop { robot, timeout } => robot_stop(&robot, timeout),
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
) -> Result<ExitCode> {
    if count == 0 {
        bail!("--count must be at least 1");
    }
    std::fs::create_dir_all(out).with_context(|| format!("could not create {}", out.display()))?;
    let bar = progress_bar(count, "generating");
    let progress = |done: usize| bar.set_position(done as u64);
    match kind {
        SynthKind::Glyphs => hpl_synth::write_glyphs(out, count, seed, &progress)?,
        SynthKind::Sheets => hpl_synth::write_pages(out, count, seed, mode, &progress)?,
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
    let mut model = training::train(&samples, kind, seed)?;
    if cnn_epochs > 0 {
        let bar = progress_bar(cnn_epochs, "glyph network, epoch");
        let cnn = training::train_cnn(
            &samples,
            hpl_classify::cnn::CnnParams {
                epochs: cnn_epochs,
                seed,
            },
            &|epoch, loss| {
                bar.set_message(format!("loss {loss:.3}"));
                bar.set_position(epoch as u64);
            },
        )?;
        bar.finish_and_clear();
        model = model.with_cnn(cnn);
    }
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

fn connect_robot(robot: &str, timeout: f64) -> Result<hpl_robot::Node> {
    let address: hpl_robot::RobotAddress = robot.parse().map_err(|e| flat("--robot", e))?;
    if !(timeout.is_finite() && timeout > 0.0 && timeout <= 3600.0) {
        bail!("--timeout must be a number of seconds in (0, 3600], not {timeout}");
    }
    let timeout = std::time::Duration::from_secs_f64(timeout);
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

fn robot_list(robot: &str, timeout: f64) -> Result<ExitCode> {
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

fn robot_stop(robot: &str, timeout: f64) -> Result<ExitCode> {
    let mut node = connect_robot(robot, timeout)?;
    match node.stop_motors() {
        Ok(()) => {}
        Err(hpl_robot::Error::MotorsNotStopped { left, right }) => {
            eprintln!(
                "hpl: the motor targets read back {left}, {right}: a running program sets them; stopping it"
            );
            node.stop()
                .map_err(|e| flat("could not stop the robot's program", e))?;
        }
        Err(e) => return Err(flat("could not stop the robot's motors", e)),
    }
    let id = node.id();
    node.close()
        .map_err(|e| flat("could not confirm the robot's motors are stopped", e))?;
    println!("node {id}: motors stopped (motor.left.target = motor.right.target = 0)");
    Ok(ExitCode::SUCCESS)
}
