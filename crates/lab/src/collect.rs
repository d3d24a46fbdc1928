//! Collecting real drawings: a photo and the program its author meant become labelled training
//! glyphs and a labelled page.
//!
//! There is no data set of children's drawings, and a model trained on synthetic handwriting
//! reads real drawings worse than synthetic ones. The way out is the drawings of the classes
//! that use HPL, labelled by the teacher who knows what each child meant.
//!
//! [`collect`] reads a photo with the reader's one reading path (`Reader::read_bytes`, as
//! `hpl read` does) and, when it finds exactly as many glyphs as the program has symbols, writes
//! under `OUT`:
//!
//! * `OUT/glyphs/<symbol id>/<photo>_<k>.png` — each glyph's page mask (the ink the reader
//!   actually classifies: rulings divided out, card edges cut away, strokes grouped), black on
//!   white with a margin, filed under the symbol the *program* says, which `hpl train` reads;
//! * `OUT/pages/<photo>.<ext>` and `<photo>.json` — a copy of the photo with its ground truth
//!   (the program, and the boxes the reader found), which `hpl eval` and `page_report` read.
//!
//! Design choices:
//! - Labels come from the program, never from the model: the glyphs the model reads wrong are
//!   the ones worth training on, and [`Collected::disagreements`] lists them.
//! - A count mismatch (a glyph split in two, an arrow missed) makes the pairing of glyphs and
//!   symbols a guess, so nothing is written for that photo and the error says why.
//! - Nothing is overwritten: when any file a photo would write (a glyph, the photo's copy, its
//!   JSON) already exists, the photo's name gets `-2`, `-3`, …, and every file is created with
//!   "create new", never truncated. When a write fails half-way the files already written for
//!   that photo are removed, so a photo is saved whole or not at all.

use crate::LabError;
use hpl_core::{GroundTruth, LayoutMode, Program, Symbol, TruthSymbol};
use hpl_reader::Reader;
use std::io::Write;
use std::path::{Path, PathBuf};

/// What [`collect`] wrote for one photo.
#[derive(Debug, Clone)]
pub struct Collected {
    /// The glyph files, in program order.
    pub glyphs: Vec<PathBuf>,
    /// The page's JSON ground truth (the photo's copy lies beside it).
    pub page: PathBuf,
    /// Positions (0-based) where the model read another symbol than the program's, with what
    /// it read there.
    pub disagreements: Vec<(usize, Symbol)>,
}

/// Creates `path` (which must not exist yet) holding `bytes`.
fn write_new(path: &Path, bytes: &[u8]) -> Result<(), LabError> {
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .and_then(|mut f| f.write_all(bytes))
        .map_err(|e| LabError::io(path, e))
}

/// Reads the photo at `path`, pairs its glyphs with `program` in reading order and writes them
/// under `out` (see the module docs). `mode` is as for [`Reader::read_file`].
pub fn collect(
    reader: &Reader,
    path: &Path,
    program: &Program,
    mode: Option<LayoutMode>,
    out: &Path,
) -> Result<Collected, LabError> {
    let bytes = hpl_vision::read_photo_bytes(path, &reader.load_options)?;
    let reading = reader.read_bytes(&bytes, mode)?;
    if reading.symbols.len() != program.len() {
        return Err(LabError::ProgramMismatch {
            found: reading.symbols.len(),
            expected: program.len(),
        });
    }
    let pages = out.join("pages");
    let glyphs = out.join("glyphs");
    for dir in std::iter::once(pages.clone())
        .chain(hpl_core::Symbol::ALL.iter().map(|s| glyphs.join(s.id())))
    {
        std::fs::create_dir_all(&dir).map_err(|e| LabError::io(&dir, e))?;
    }
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("jpg");
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("photo");
    // Every file this photo writes, for a stem; the first stem none of whose files exists.
    let targets = |stem: &str| -> (Vec<PathBuf>, PathBuf, PathBuf) {
        let glyph_files = program
            .symbols
            .iter()
            .enumerate()
            .map(|(k, symbol)| glyphs.join(symbol.id()).join(format!("{stem}_{k:02}.png")))
            .collect();
        (
            glyph_files,
            pages.join(format!("{stem}.{extension}")),
            pages.join(format!("{stem}.json")),
        )
    };
    let free = |stem: &str| {
        let (g, image, json) = targets(stem);
        !g.iter().chain([&image, &json]).any(|p| p.exists())
    };
    let stem = std::iter::once(stem.to_string())
        .chain((2..).map(|k| format!("{stem}-{k}")))
        .find(|s| free(s))
        .unwrap_or_default();
    let (glyph_files, image_path, page_path) = targets(&stem);
    let truth = GroundTruth {
        image: format!("{stem}.{extension}"),
        mode: reading.mode,
        width: reading.photo.original_width,
        height: reading.photo.original_height,
        symbols: program
            .symbols
            .iter()
            .zip(&reading.symbols)
            .map(|(&class, found)| TruthSymbol {
                class,
                bbox: found.bbox,
            })
            .collect(),
        tags: vec!["collected".to_string()],
    };
    let text = serde_json::to_string_pretty(&truth)
        .map_err(|e| LabError::io(&page_path, std::io::Error::other(e)))?;
    let mut written: Vec<PathBuf> = Vec::new();
    let mut save_all = || -> Result<(), LabError> {
        for (file, symbol) in glyph_files.iter().zip(&reading.symbols) {
            let mut png = Vec::new();
            hpl_reader::mask_as_crop(&symbol.mask)
                .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
                .map_err(|e| LabError::ImageWrite {
                    path: file.clone(),
                    reason: e.to_string(),
                })?;
            write_new(file, &png)?;
            written.push(file.clone());
        }
        write_new(&image_path, &bytes)?;
        written.push(image_path.clone());
        write_new(&page_path, text.as_bytes())?;
        Ok(())
    };
    if let Err(e) = save_all() {
        for file in &written {
            let _ = std::fs::remove_file(file);
        }
        return Err(e);
    }
    let disagreements = program
        .symbols
        .iter()
        .zip(&reading.symbols)
        .enumerate()
        .filter(|(_, (truth, read))| **truth != read.class)
        .map(|(i, (_, read))| (i, read.class))
        .collect();
    Ok(Collected {
        glyphs: glyph_files,
        page: page_path,
        disagreements,
    })
}
