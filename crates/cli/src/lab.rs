//! The lab commands (`hpl-lab` and `hpl-synth` behind them): `hpl synth`, `hpl train`,
//! `hpl collect`, `hpl eval`, `hpl compare`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use hpl_classify::{ClassifierKind, ConfusionMatrix};
use hpl_core::Symbol;
use hpl_lab::{dataset, evaluation, plot, training};
use hpl_reader::Reader;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

use crate::args::{Mode, ModeArg, ModelArg, help};
use crate::output::status_of;

/// What `hpl synth` makes.
#[derive(Clone, Copy, ValueEnum)]
enum SynthKind {
    /// Labelled single-glyph crops: DIR/<id>/NNNNN.png
    Glyphs,
    /// Whole sheet and card photos with JSON ground truth
    Sheets,
}

/// The values of `--hand`.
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

/// Generate synthetic children's handwriting
#[derive(Args)]
pub struct SynthArgs {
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
    mode: Mode,
    /// Which stroke generator draws the glyphs: the first, the second (written
    /// independently of the first), or both (in turn for glyphs, a coin per glyph on pages)
    #[arg(long, value_enum, default_value = "first")]
    hand: HandArg,
    /// For photos of cards: cards lying apart, or crowded (touching, or one lying over the
    /// next, as on a small table)
    #[arg(long, value_enum, default_value = "apart")]
    spacing: SpacingArg,
}

/// How the cards of a photo of cards lie (`--spacing`).
#[derive(Clone, Copy, ValueEnum)]
enum SpacingArg {
    /// 5–30 mm apart
    Apart,
    /// Touching, or one lying over the next by up to 6 mm
    Crowded,
}

impl SpacingArg {
    fn spacing(self) -> hpl_synth::CardSpacing {
        match self {
            SpacingArg::Apart => hpl_synth::CardSpacing::Apart,
            SpacingArg::Crowded => hpl_synth::CardSpacing::Crowded,
        }
    }
}

impl SynthArgs {
    /// Writes the files, with a progress bar on stderr.
    pub fn run(self) -> Result<ExitCode> {
        let SynthArgs {
            kind,
            out,
            count,
            seed,
            mode,
            hand,
            spacing,
        } = self;
        if count == 0 {
            bail!("--count must be at least 1");
        }
        std::fs::create_dir_all(&out)
            .with_context(|| format!("could not create {}", out.display()))?;
        let bar = progress_bar(count, "generating");
        let progress = |done: usize| bar.set_position(done as u64);
        let (mode, hand) = (mode.layout(), hand.hand());
        match kind {
            SynthKind::Glyphs => hpl_synth::write_glyphs(&out, count, seed, hand, &progress)?,
            SynthKind::Sheets => {
                hpl_synth::write_pages(&out, count, seed, mode, hand, spacing.spacing(), &progress)?
            }
        }
        bar.finish_and_clear();
        note!("wrote {count} files to {}", out.display());
        Ok(ExitCode::SUCCESS)
    }
}

/// Train a model on a glyph folder (DATA/<id>/*.png)
#[derive(Args)]
pub struct TrainArgs {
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
    /// Glyph folder not trained on (best: another hand, `hpl synth glyphs --hand second`) on
    /// which the model's confidence is calibrated so that it means probability
    #[arg(long, value_name = "GLYPHS")]
    calibrate_on: Option<PathBuf>,
    /// Flag symbols read with a confidence below this as unsure (default: 0.9 for a model
    /// calibrated with --calibrate-on, 0.6 otherwise)
    #[arg(long, value_name = "P")]
    unsure_below: Option<f64>,
}

impl TrainArgs {
    /// Fits and saves the model; says on stderr what it is and what it learnt from.
    pub fn run(self) -> Result<ExitCode> {
        let unsure_below = self.unsure_below.unwrap_or(if self.calibrate_on.is_some() {
            hpl_reader::CALIBRATED_UNSURE_BELOW
        } else {
            hpl_reader::DEFAULT_UNSURE_BELOW
        });
        if !(0.0..=1.0).contains(&unsure_below) {
            bail!("--unsure-below must be a probability, between 0 and 1");
        }
        let set = load_glyph_set(&self.data)?;
        let held_out = self
            .calibrate_on
            .as_deref()
            .map(load_glyph_set)
            .transpose()?;
        let samples: Vec<_> = set.samples.iter().collect();
        let kind = self.classifier;
        note!("training {kind} on {} glyphs…", samples.len());
        let bar = progress_bar(self.cnn_epochs, "glyph network, epoch");
        let mut model = training::train_model(
            &samples,
            kind,
            self.seed,
            self.cnn_epochs,
            &|epoch, loss| {
                bar.set_message(format!("loss {loss:.3}"));
                bar.set_position(epoch as u64);
            },
        )?;
        bar.finish_and_clear();
        model.unsure_below = unsure_below;
        if let Some(held_out) = &held_out {
            let glyphs: Vec<_> = held_out.samples.iter().collect();
            let c = hpl_lab::calibration::calibrate_model(&mut model, &glyphs);
            note!(
                "calibrated on {} glyphs: temperature {:.3}, calibration error {:.3} → {:.3}",
                glyphs.len(),
                c.temperature,
                c.before.ece,
                c.after.ece
            );
        }
        model.save(&self.out)?;
        let counts: Vec<String> = Symbol::ALL
            .iter()
            .zip(model.training.samples_per_class)
            .map(|(s, n)| format!("{}={n}", s.id()))
            .collect();
        note!(
            "wrote {} ({}; {}; unsure below {})",
            self.out.display(),
            model.describe_kind(),
            counts.join(", "),
            model.unsure_below
        );
        Ok(ExitCode::SUCCESS)
    }
}

/// Save the arrows of photos as labelled training glyphs and pages, with the program each
/// photo's author meant
#[derive(Args)]
#[command(
    mut_arg(
        "model",
        help("Model file (default: the shipped model), to report the arrows it reads otherwise")
    ),
    mut_arg("mode", help("Layout of the photos"))
)]
pub struct CollectArgs {
    /// Photos (JPEG or PNG), all of the same program
    #[arg(required = true)]
    photos: Vec<PathBuf>,
    /// The program the photos show (ids or arrows, e.g. "up up rotate_left" or "↑ ↑ ↺")
    #[arg(long)]
    program: String,
    /// Folder to add to: OUT/glyphs (for `hpl train`) and OUT/pages (for `hpl eval`)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    #[command(flatten)]
    model: ModelArg,
    #[command(flatten)]
    mode: ModeArg,
}

impl CollectArgs {
    /// Files each photo's glyphs and page (exit 1 when any photo could not be collected).
    pub fn run(self) -> Result<ExitCode> {
        let program = hpl_core::Program::parse(&self.program).context("--program")?;
        if program.is_empty() {
            bail!("--program is empty: give the arrows the photos show, e.g. \"↑ ↑ ↻\"");
        }
        let reader = self.model.reader()?;
        let mut failed = 0;
        for path in &self.photos {
            match hpl_lab::collect::collect(&reader, path, &program, self.mode.layout(), &self.out)
            {
                Ok(collected) => {
                    let read_otherwise = match collected.disagreements.as_slice() {
                        [] => String::new(),
                        misread => format!(
                            " (the model read otherwise: {})",
                            misread
                                .iter()
                                .map(|(i, s)| {
                                    format!("symbol {} as {} {}", i + 1, s.arrow(), s.id())
                                })
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    };
                    out!(
                        "{}: saved {} glyphs and the page {}{read_otherwise}",
                        path.display(),
                        collected.glyphs.len(),
                        collected.page.display()
                    )?;
                }
                Err(e) => {
                    failed += 1;
                    note!("{}: {e}", path.display());
                }
            }
        }
        Ok(status_of(failed))
    }
}

/// Evaluate a model on a glyph folder or a folder of photos with JSON ground truth
#[derive(Args)]
pub struct EvalArgs {
    /// Glyph folder (DATA/<id>/*.png) or page folder (*.json + photos)
    data: PathBuf,
    #[command(flatten)]
    model: ModelArg,
    /// JSON instead of a table
    #[arg(long)]
    json: bool,
    /// Save a picture of the confusion matrix
    #[arg(long, value_name = "OUT.png")]
    plot: Option<PathBuf>,
}

impl EvalArgs {
    /// Prints the evaluation (a table or JSON) and draws the confusion matrix if asked.
    pub fn run(self) -> Result<ExitCode> {
        let (matrix, title) = if dataset::is_page_folder(&self.data) {
            self.eval_pages()?
        } else {
            self.eval_glyphs()?
        };
        if let Some(out) = &self.plot {
            plot::confusion_matrix(&matrix, &title)
                .save(out)
                .with_context(|| format!("could not write {}", out.display()))?;
        }
        Ok(ExitCode::SUCCESS)
    }

    /// Reads each photo of a page folder; the matrix of the matched symbols, and its title.
    fn eval_pages(&self) -> Result<(ConfusionMatrix, String)> {
        let model = self.model.load()?;
        let kind = model.describe_kind();
        let pages = dataset::load_pages(&self.data)?;
        let reader = Reader::new(model);
        let bar = progress_bar(pages.len(), "reading");
        let result =
            evaluation::evaluate_pages(&reader, &pages, &|done| bar.set_position(done as u64));
        bar.finish_and_clear();
        if self.json {
            out!(
                "{}",
                json!({
                    "kind": "pages", "classifier": kind, "pages": result.pages,
                    "exact": result.exact, "exact_rate": result.exact_rate(),
                    "right_count": result.right_count, "right_mode": result.right_mode,
                    "missed": result.missed, "extra": result.extra,
                    "wrong_unflagged": result.wrong_unflagged,
                    "wrong_told_by_table": result.wrong_told_by_table,
                    "wrong_told_by_touching": result.wrong_told_by_touching,
                    "right_flagged": result.right_flagged,
                    "failures": result.failures, "matched_symbols": result.matrix.to_json(),
                    "calibration": result.calibration,
                })
            )?;
        } else {
            out!("{} photos, classifier {kind}", result.pages)?;
            out!(
                "exact program: {}/{} ({:.1}%)",
                result.exact,
                result.pages,
                result.exact_rate() * 100.0
            )?;
            out!(
                "right number of symbols: {}/{}; layout detected right: {}/{}",
                result.right_count,
                result.pages,
                result.right_mode,
                result.pages
            )?;
            out!("symbols missed: {}, extra: {}", result.missed, result.extra)?;
            out!(
                "wrong with nothing flagged: {}/{} ({:.1}%), {} more told only that the \
                 tablecloth can hide cards, {} that cards touch; exact but flagged: {}/{}",
                result.wrong_unflagged,
                result.pages,
                result.wrong_unflagged as f64 / result.pages.max(1) as f64 * 100.0,
                result.wrong_told_by_table,
                result.wrong_told_by_touching,
                result.right_flagged,
                result.exact
            )?;
            for (path, reason) in &result.failures {
                out!("failed: {path}: {reason}")?;
            }
            out!("\nmatched symbols (rows true, columns predicted):")?;
            out!("{}", result.matrix.to_table())?;
            out!("\nthe matched symbols' confidence:")?;
            out!("{}", result.calibration.to_table())?;
        }
        let title = format!(
            "{kind} on {} photos: {:.1}% exact programs",
            result.pages,
            result.exact_rate() * 100.0
        );
        Ok((result.matrix, title))
    }

    /// Classifies each glyph of a glyph folder; the confusion matrix, and its title.
    fn eval_glyphs(&self) -> Result<(ConfusionMatrix, String)> {
        let model = self.model.load()?;
        let kind = model.describe_kind();
        let set = load_glyph_set(&self.data)?;
        let samples: Vec<_> = set.samples.iter().collect();
        let result = evaluation::evaluate_glyphs(&model, &samples);
        if self.json {
            out!(
                "{}",
                json!({
                    "kind": "glyphs", "classifier": kind,
                    "confusion": result.matrix.to_json(),
                    "unsure": result.unsure, "wrong": result.wrong, "wrong_and_unsure": result.unsure_wrong,
                    "calibration": result.calibration,
                    "skipped": set.failures.len(),
                })
            )?;
        } else {
            out!("{} glyphs, classifier {kind}", samples.len())?;
            out!("{}", result.matrix.to_table())?;
            out!(
                "flagged unsure: {} ({} of the {} mistakes)",
                result.unsure,
                result.unsure_wrong,
                result.wrong
            )?;
            out!("\nconfidence against the share read right:")?;
            out!("{}", result.calibration.to_table())?;
        }
        let title = format!("{kind} on {} glyphs", samples.len());
        Ok((result.matrix, title))
    }
}

/// Compare all seven classifiers on a seeded 60/40 split of a glyph folder
#[derive(Args)]
pub struct CompareArgs {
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
}

impl CompareArgs {
    /// Fits each classifier and prints its scores (a table or JSON).
    pub fn run(self) -> Result<ExitCode> {
        let set = load_glyph_set(&self.data)?;
        let steps = ClassifierKind::ALL.len() + usize::from(self.cnn_epochs > 0);
        let bar = progress_bar(steps, "fitting");
        let rows = evaluation::compare(&set.samples, self.seed, self.cnn_epochs, &|name| {
            bar.set_message(name.to_string());
            bar.inc(1);
        })?;
        bar.finish_and_clear();
        if self.json {
            let rows: Vec<_> = rows
                .iter()
                .map(|r| {
                    json!({"classifier": r.classifier, "accuracy": r.matrix.accuracy(),
                           "macro_f1": r.matrix.macro_f1(), "fit_seconds": r.fit_seconds,
                           "confusion": r.matrix.to_json()})
                })
                .collect();
            out!("{}", serde_json::Value::Array(rows))?;
            return Ok(ExitCode::SUCCESS);
        }
        let mut header = format!(
            "{:<10} {:>8} {:>8} {:>7}",
            "classifier", "accuracy", "macro-F1", "fit s"
        );
        for s in Symbol::ALL {
            header += &format!(" {:>6}", format!("F1 {}", s.arrow()));
        }
        out!("{header}")?;
        for r in &rows {
            let mut line = format!(
                "{:<10} {:>7.1}% {:>8.3} {:>7.1}",
                r.classifier,
                r.matrix.accuracy() * 100.0,
                r.matrix.macro_f1(),
                r.fit_seconds
            );
            for s in Symbol::ALL {
                line += &match r.matrix.f1(s.index()) {
                    Some(f) => format!(" {f:>6.3}"),
                    None => format!(" {:>6}", "–"),
                };
            }
            out!("{line}")?;
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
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

/// Loads a glyph folder, saying on stderr what was skipped; an error when nothing is usable.
fn load_glyph_set(data: &Path) -> Result<dataset::GlyphSet> {
    let bar = progress_bar(0, "reading");
    let set = dataset::load_glyphs(data, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    for folder in &set.unknown_folders {
        note!("warning: skipped {}: not a symbol id", folder.display());
    }
    const SHOWN: usize = 5;
    for (path, reason) in set.failures.iter().take(SHOWN) {
        note!("warning: skipped {}: {reason}", path.display());
    }
    if set.failures.len() > SHOWN {
        note!(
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
