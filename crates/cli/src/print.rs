//! `hpl print`: the class's printed materials as PDF (or PNG pages), in the children's
//! language: the map (a poster, or A4/A3 tiles with an assembly sheet), task cards and the
//! teacher's sheet, blank arrow cards, the program sheet and the rule card.
//!
//! The drawings come from hpl-print and hpl-playground; every word on them comes from
//! hpl-words, filled in here (the drawing crates know no language).

use crate::args::LangArg;
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use hpl_playground::Map;
use hpl_playground::render::{self, Layout, Paper};
use hpl_print::Tiling;
use hpl_print::drawing::Drawing;
use hpl_words::Language;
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
                let pages = hpl_app::print::task_pages(lang).map_err(|e| anyhow!("{e}"))?;
                write_pages(&a.out, &pages, "task cards and the teacher's sheet", a.dpi)
            }
            PrintWhat::Cards(a) => {
                let lang = a.lang.language();
                let page = hpl_app::print::blank_cards(lang).map_err(|e| anyhow!("{e}"))?;
                write_pages(&a.out, &[page], "blank arrow cards", a.dpi)
            }
            PrintWhat::Sheet(a) => {
                let lang = a.lang.language();
                let page = hpl_app::print::program_sheet(lang).map_err(|e| anyhow!("{e}"))?;
                write_pages(&a.out, &[page], "the program sheet", a.dpi)
            }
            PrintWhat::Rules(a) => {
                let lang = a.lang.language();
                let page = hpl_app::print::rule_page(lang).map_err(|e| anyhow!("{e}"))?;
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
    let plain = Tiling::new(map.width(), map.height(), layout, &[]).map_err(|e| anyhow!("{e}"))?;
    let tiles = plain.pages() + usize::from(!plain.is_single());
    let mut progress = Progress::new(1 + tiles as u64, "printing");
    let (pages, tiling) =
        hpl_app::print::map_print(map, layout, ink_saver, lang).map_err(|e| anyhow!("{e}"))?;
    progress.step();
    progress.expect(format, pages.len());
    let written = write_format(out, format, &pages, dpi, &mut progress)?;
    progress.done();
    let t = &tiling;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_language_s_names_stay_whole_on_every_paper() {
        for name in Map::builtin_names() {
            let map = Map::builtin(name).unwrap();
            for lang in Language::ALL {
                let style = hpl_app::print::map_style(&map, false, lang);
                for layout in [Layout::Sheets(Paper::A4), Layout::Sheets(Paper::A3)] {
                    let print =
                        render::print_map(&map, layout, &style, &hpl_app::print::tile_words(lang))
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
