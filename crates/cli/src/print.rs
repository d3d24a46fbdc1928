//! `hpl print`: the class's printed materials as PDF (or PNG pages), in the children's
//! language: the map (a poster, or A4/A3 tiles with an assembly sheet), task cards and the
//! teacher's sheet, blank arrow cards, the program sheet and the rule card.
//!
//! The drawings come from hpl-print and hpl-playground; every word on them comes from
//! hpl-words, filled in here (the drawing crates know no language).

use crate::args::LangArg;
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use hpl_core::Symbol;
use hpl_playground::Map;
use hpl_playground::print::{AnswerRow, TaskCardWords, answer_key, task_card, thumbnail_ground};
use hpl_playground::render::{self, Layout, MapStyle, Paper};
use hpl_playground::tasks::{self, Task};
use hpl_print::cards::{self, RuleWords};
use hpl_print::drawing::Drawing;
use hpl_print::{TileWords, Tiling};
use hpl_words::{Arg, Language, message};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The output formats accepted, by extension.
const FORMATS: &str = ".pdf (one document) or .png (one image per page)";
/// Resolution of PNG pages when `--dpi` is not given.
const DEFAULT_DPI: &str = "150";

/// Print the class's materials: a map, task cards, arrow cards, a program sheet, rules
#[derive(Args)]
pub struct PrintArgs {
    #[command(subcommand)]
    what: PrintWhat,
}

#[derive(Subcommand)]
enum PrintWhat {
    /// A map at true scale: one poster page, or A4/A3 tiles with an assembly sheet
    Map(PrintMapArgs),
    /// One card per task (story, small map, rules), two to an A4 page, then the teacher's sheet
    Tasks(CommonArgs),
    /// Blank arrow cards to cut out, nine to an A4 page
    Cards(CommonArgs),
    /// The program sheet: rows to draw the arrows in, in reading order
    Sheet(CommonArgs),
    /// The rule card for children: how to draw a program HPL reads
    Rules(CommonArgs),
}

#[derive(Args)]
struct CommonArgs {
    /// The file to write: OUT.pdf, or OUT.png for one PNG per page
    out: std::path::PathBuf,
    #[command(flatten)]
    lang: LangArg,
    /// Resolution of PNG pages (a PDF is vector and has none)
    #[arg(long, default_value = DEFAULT_DPI)]
    dpi: f64,
}

#[derive(Args)]
struct PrintMapArgs {
    /// A shipped map's name or a TOML file
    map: String,
    #[command(flatten)]
    common: CommonArgs,
    /// a4 or a3 (tiles with an assembly sheet), or poster (one page of the map's size)
    #[arg(long, default_value = "a4")]
    paper: String,
    /// Dark ground as a fine hatch that the ground sensors still read as dark
    #[arg(long)]
    ink_saver: bool,
}

impl PrintArgs {
    /// Runs the subcommand.
    pub fn run(self) -> Result<ExitCode> {
        match self.what {
            PrintWhat::Map(a) => {
                let lang = a.common.lang.language();
                let m = Map::resolve(&a.map).map_err(|e| anyhow!("{e}"))?;
                let layout = layout(&a.paper)?;
                print_map(&m, layout, a.ink_saver, lang, &a.common.out, a.common.dpi)
            }
            PrintWhat::Tasks(a) => {
                let lang = a.lang.language();
                let pages = task_pages(lang)?;
                write_pages(&a.out, &pages, "task cards and the teacher's sheet", a.dpi)
            }
            PrintWhat::Cards(a) => {
                let lang = a.lang.language();
                let header = message(lang, "print-blank-cards-caption", &[]);
                let page = cards::card_page(&header).map_err(|e| anyhow!("{e}"))?;
                write_pages(&a.out, &[page], "blank arrow cards", a.dpi)
            }
            PrintWhat::Sheet(a) => {
                let lang = a.lang.language();
                let header = message(lang, "print-sheet-template-caption", &[]);
                let page = cards::sheet_page(&header).map_err(|e| anyhow!("{e}"))?;
                write_pages(&a.out, &[page], "the program sheet", a.dpi)
            }
            PrintWhat::Rules(a) => {
                let lang = a.lang.language();
                let card = Arc::new(rule_card(lang)?);
                let page = cards::two_up(&card, Some(&card)).map_err(|e| anyhow!("{e}"))?;
                write_pages(
                    &a.out,
                    &[page],
                    "two rule cards (cut along the middle)",
                    a.dpi,
                )
            }
        }?;
        Ok(ExitCode::SUCCESS)
    }
}

/// `--paper`: a4, a3 or poster.
pub fn layout(paper: &str) -> Result<Layout> {
    Ok(match paper.to_ascii_lowercase().as_str() {
        "a4" => Layout::Sheets(Paper::A4),
        "a3" => Layout::Sheets(Paper::A3),
        "poster" | "none" => Layout::Poster,
        other => bail!("--paper must be a4, a3 or poster, not {other:?}"),
    })
}

/// The words on a map's tiles and its assembly sheet.
pub fn tile_words(lang: Language) -> TileWords {
    let sheet = hpl_words::assembly_sheet(lang);
    TileWords {
        print_note: message(lang, "print-print-note", &[]),
        cut_note: message(lang, "print-cut-along-marks", &[]),
        assembly_title: sheet.title,
        assembly_steps: sheet.lines,
    }
}

/// How `map` is printed in `lang`: its places under their names in that language.
pub fn map_style(map: &Map, ink_saver: bool, lang: Language) -> MapStyle {
    MapStyle {
        ink_saver,
        labels: map
            .locations
            .iter()
            .map(|l| {
                (
                    l.name.clone(),
                    hpl_words::place_name(lang, &map.name, &l.name),
                )
            })
            .collect(),
        no_names: false,
    }
}

/// The map's title in `lang`, else its own.
fn map_title(map: &Map, lang: Language) -> String {
    hpl_words::map_title(lang, &map.name).unwrap_or_else(|| {
        if map.title.is_empty() {
            map.name.clone()
        } else {
            map.title.clone()
        }
    })
}

/// A progress bar on stderr that shows itself only once the work has taken a second (then
/// it ticks on its own, so that one long page shows that work goes on).
struct Progress {
    bar: ProgressBar,
    finished: Arc<AtomicBool>,
}

impl Progress {
    fn new(steps: u64, what: &str) -> Progress {
        let bar = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg} [{bar:30}] {pos}/{len} ({elapsed})")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar.set_message(what.to_string());
        let finished = Arc::new(AtomicBool::new(false));
        let (b, f) = (bar.clone(), finished.clone());
        std::thread::spawn(move || {
            let since = Instant::now();
            while since.elapsed() < Duration::from_secs(1) {
                if f.load(Ordering::Relaxed) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            if !f.load(Ordering::Relaxed) {
                b.set_draw_target(ProgressDrawTarget::stderr());
                b.enable_steady_tick(Duration::from_millis(200));
            }
        });
        Progress { bar, finished }
    }

    fn step(&mut self) {
        self.bar.inc(1);
    }

    /// Steps still to come: one per PNG page, one for a whole PDF.
    fn expect(&mut self, format: Format, pages: usize) {
        let more = if format == Format::Pdf { 1 } else { pages };
        self.bar.set_length(self.bar.position() + more as u64);
    }

    fn done(self) {
        self.finished.store(true, Ordering::Relaxed);
        self.bar.finish_and_clear();
    }
}

/// Prints `map` on `layout` to `out` (PDF or PNG pages), with progress on stderr when it
/// takes more than a second. `hpl map render --print` comes here too.
pub fn print_map(
    map: &Map,
    layout: Layout,
    ink_saver: bool,
    lang: Language,
    out: &Path,
    dpi: f64,
) -> Result<()> {
    let format = format_of(out)?;
    let style = map_style(map, ink_saver, lang);
    let words = tile_words(lang);
    let title = map_title(map, lang);
    let plain = Tiling::new(map.width(), map.height(), layout, &[]).map_err(|e| anyhow!("{e}"))?;
    let tiles = plain.pages() + usize::from(!plain.is_single());
    let mut progress = Progress::new(1 + tiles as u64, "printing");
    let print = render::print_map(map, layout, &style, &words).map_err(|e| anyhow!("{e}"))?;
    progress.step();
    let mut pages = print.pages;
    // The tiles' labels carry the map's title in the language.
    if title != map.name {
        pages = print
            .tiling
            .pages_of(&print.drawing, &title, &words)
            .map_err(|e| anyhow!("{e}"))?;
    }
    progress.expect(format, pages.len());
    let written = write_format(out, format, &pages, dpi, &mut progress)?;
    progress.done();
    let t = &print.tiling;
    let how = if t.is_single() {
        format!("one page of {:.1} × {:.1} cm", t.page_cm.0, t.page_cm.1)
    } else {
        let paper = match layout {
            Layout::Sheets(p) => p.name(),
            Layout::Poster => "poster",
        };
        format!(
            "{} {paper} pages: {} tiles ({} × {}) and the assembly sheet",
            pages.len(),
            t.pages(),
            t.columns.len(),
            t.rows.len()
        )
    };
    out!(
        "{}: {} ({} × {} cm) at true scale, {how}, {} bytes: print at 100 % (no \"fit to page\")",
        written,
        map.name,
        map.width(),
        map.height(),
        std::fs::metadata(out).map(|m| m.len()).unwrap_or(0)
    )
}

/// The output's format, from its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Pdf,
    Png,
}

fn format_of(out: &Path) -> Result<Format> {
    match out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("pdf") => Ok(Format::Pdf),
        Some("png") => Ok(Format::Png),
        Some(other) => bail!(
            "{}: cannot print as .{other}: name the file {FORMATS}",
            out.display()
        ),
        None => bail!("{}: name the file {FORMATS}", out.display()),
    }
}

/// Writes `pages` to `out` as PDF, or as PNGs `OUT-1.png` … (one page: `OUT.png` itself);
/// returns what was written, for the report.
fn write_format(
    out: &Path,
    format: Format,
    pages: &[Drawing],
    dpi: f64,
    progress: &mut Progress,
) -> Result<String> {
    match format {
        Format::Pdf => {
            let pdf = hpl_print::pdf::write(pages);
            progress.step();
            write_file(out, &pdf)?;
            let n = pages.len();
            Ok(format!(
                "{} ({n} page{})",
                out.display(),
                if n == 1 { "" } else { "s" }
            ))
        }
        Format::Png if pages.len() == 1 => {
            write_file(
                out,
                &render::page_png(&pages[0], dpi).map_err(|e| anyhow!("{e}"))?,
            )?;
            progress.step();
            Ok(format!("{} (1 page, {dpi} dpi)", out.display()))
        }
        Format::Png => {
            let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("page");
            for (i, page) in pages.iter().enumerate() {
                let path = out.with_file_name(format!("{stem}-{}.png", i + 1));
                let png = render::page_png(page, dpi).map_err(|e| anyhow!("{e}"))?;
                write_file(&path, &png)?;
                progress.step();
            }
            Ok(format!(
                "{stem}-1.png … {stem}-{}.png ({} pages, {dpi} dpi)",
                pages.len(),
                pages.len()
            ))
        }
    }
}

fn write_pages(out: &Path, pages: &[Drawing], what: &str, dpi: f64) -> Result<()> {
    let format = format_of(out)?;
    let mut progress = Progress::new(0, "printing");
    progress.expect(format, pages.len());
    let written = write_format(out, format, pages, dpi, &mut progress)?;
    progress.done();
    out!("{written}: {what}; print at 100 % (no \"fit to page\")")
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// The rule card in `lang`.
pub fn rule_card(lang: Language) -> Result<Drawing> {
    let words = hpl_words::rule_card(lang);
    let rule = RuleWords {
        title: words.title,
        arrows: Symbol::ALL
            .iter()
            .map(|&s| (s.arrow(), hpl_words::arrow_name(lang, s)))
            .collect(),
        rules: words.lines,
        gap_label: message(lang, "print-gap-label", &[]),
    };
    cards::rule_card(&rule).map_err(|e| anyhow!("{e}"))
}

/// The answer key of `task` as arrows, for the teacher's sheet.
fn answer_of(task: &Task) -> Result<String> {
    let answer = task.answer_program().map_err(|e| anyhow!("{e}"))?;
    Ok(answer.to_arrows())
}

/// The words of `task`'s card.
fn card_words(lang: Language, number: usize, task: &Task, map: &Map) -> TaskCardWords {
    let place = |loc: &str| hpl_words::place_name(lang, &map.name, loc);
    let mut rules = Vec::new();
    if !task.must_use.is_empty() {
        let arrows: Vec<String> = task
            .must_use
            .iter()
            .map(|&s| format!("{} {}", s.arrow(), hpl_words::arrow_name(lang, s)))
            .collect();
        rules.push(message(
            lang,
            "print-rule-must-use",
            &[("arrows", Arg::from(arrows.join(", ").as_str()))],
        ));
    }
    if let Some(n) = task.max_steps {
        rules.push(message(
            lang,
            "print-rule-max-steps",
            &[("max_steps", Arg::from(n))],
        ));
    }
    if let Some(b) = task.budget {
        rules.push(message(
            lang,
            "print-rule-budget",
            &[(
                "budget",
                Arg::from(hpl_words::format_integer(lang, i64::from(b)).as_str()),
            )],
        ));
    }
    if task.best_within_percent.is_some() {
        rules.push(message(lang, "print-rule-best", &[]));
    }
    TaskCardWords {
        number: message(lang, "print-task-number", &[("number", Arg::from(number))]),
        title: hpl_words::task_title(lang, &task.id).unwrap_or_else(|| task.title.clone()),
        story: hpl_words::task_text(lang, &task.id).unwrap_or_else(|| task.text.clone()),
        start: message(
            lang,
            "print-start-at",
            &[("place", Arg::from(place(&task.from).as_str()))],
        ),
        goal: message(
            lang,
            "print-goal-at",
            &[("place", Arg::from(place(&task.to).as_str()))],
        ),
        rules,
        write_on: message(lang, "print-write-on", &[]),
        start_name: message(lang, "print-start", &[]),
        goal_name: message(lang, "print-goal", &[]),
    }
}

/// Every task's card, two to an A4 page, then the teacher's sheet.
pub fn task_pages(lang: Language) -> Result<Vec<Drawing>> {
    let all = tasks::all().map_err(|e| anyhow!("{e}"))?;
    let mut grounds: Vec<(String, Map, Arc<Drawing>)> = Vec::new();
    let mut cards_made = Vec::new();
    let mut rows = Vec::new();
    for (i, task) in all.iter().enumerate() {
        if !grounds.iter().any(|g| g.0 == task.map) {
            let map = task.load_map().map_err(|e| anyhow!("{e}"))?;
            let ground = thumbnail_ground(&map).map_err(|e| anyhow!("{e}"))?;
            grounds.push((task.map.clone(), map, ground));
        }
        let (_, map, ground) = grounds
            .iter()
            .find(|g| g.0 == task.map)
            .context("the task's map")?;
        let start = task.start(map).map_err(|e| anyhow!("{e}"))?;
        let goal = map
            .location(&task.to)
            .map(|l| (l.x, l.y))
            .with_context(|| format!("task {}: no place {:?} on {}", task.id, task.to, map.name))?;
        let words = card_words(lang, i + 1, task, map);
        let card = task_card(map, ground, start, goal, &words)
            .map_err(|e| anyhow!("task {}: {e}", task.id))?;
        cards_made.push(Arc::new(card));
        let place = |loc: &str| hpl_words::place_name(lang, &map.name, loc);
        rows.push(AnswerRow {
            number: (i + 1).to_string(),
            title: words.title.clone(),
            route: message(
                lang,
                "print-task-route",
                &[
                    ("map", Arg::from(map_title(map, lang).as_str())),
                    ("from", Arg::from(place(&task.from).as_str())),
                    ("to", Arg::from(place(&task.to).as_str())),
                ],
            ),
            program: answer_of(task)?,
            cost: words.rules.join("; "),
            note: hpl_words::task_teacher(lang, &task.id).unwrap_or_else(|| task.teacher.clone()),
        });
    }
    let mut pages = Vec::new();
    for pair in cards_made.chunks(2) {
        pages.push(cards::two_up(&pair[0], pair.get(1)).map_err(|e| anyhow!("{e}"))?);
    }
    let headings = [
        message(lang, "print-key-number", &[]),
        message(lang, "print-key-task", &[]),
        message(lang, "print-key-program", &[]),
        message(lang, "print-key-rules", &[]),
    ];
    let key = answer_key(
        &message(lang, "print-teacher-title", &[]),
        [&headings[0], &headings[1], &headings[2], &headings[3]],
        &rows,
    )
    .map_err(|e| anyhow!("{e}"))?;
    pages.extend(key);
    Ok(pages)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_language_s_names_stay_whole_on_every_paper() {
        for name in Map::builtin_names() {
            let map = Map::builtin(name).unwrap();
            for lang in Language::ALL {
                let style = map_style(&map, false, lang);
                for layout in [Layout::Sheets(Paper::A4), Layout::Sheets(Paper::A3)] {
                    let print = render::print_map(&map, layout, &style, &tile_words(lang))
                        .unwrap_or_else(|e| panic!("{name} in {lang}: {e}"));
                    assert_eq!(print.names_cut(), Vec::<(String, String)>::new());
                    // The names printed are the language's.
                    for l in &map.locations {
                        let want = hpl_words::place_name(lang, &map.name, &l.name);
                        assert!(print.plates.iter().any(|p| p.text == want), "{want}");
                    }
                }
            }
        }
    }

    #[test]
    fn only_pdf_and_png_are_written() {
        assert_eq!(format_of(Path::new("a.PDF")).unwrap(), Format::Pdf);
        assert_eq!(format_of(Path::new("a.png")).unwrap(), Format::Png);
        for bad in ["a.svg", "a"] {
            let e = format_of(Path::new(bad)).unwrap_err().to_string();
            assert!(e.contains(".pdf") && e.contains(".png"), "{e}");
        }
        assert!(layout("a5").is_err());
        assert_eq!(layout("Poster").unwrap(), Layout::Poster);
    }
}
