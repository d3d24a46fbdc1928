//! Collecting real drawings: a photo and the program its author meant become labelled training
//! glyphs and a labelled page.
//!
//! There is no data set of children's drawings, and a model trained on synthetic handwriting
//! reads real drawings much worse than synthetic ones (README, *Measured*). The way out is the
//! drawings of the classes that use HPL, labelled by the teacher who knows what each child meant.
//! [`collect`] reads a photo as `hpl read` does and, when it finds exactly as many glyphs as the
//! program has symbols, writes under `OUT`:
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
//! - Nothing is overwritten: a name already taken gets `-2`, `-3`, … The glyph files are
//!   written before the page, so an interrupted run leaves no page whose glyphs are missing.
use crate::{ReadError, Reader};
use hpl_core::{GroundTruth, LayoutMode, Program, TruthSymbol};
use image::{GrayImage, Luma};
use std::path::{Path, PathBuf};

/// What [`collect`] wrote for one photo.
#[derive(Debug, Clone)]
pub struct Collected {
    /// The glyph files, in program order.
    pub glyphs: Vec<PathBuf>,
    /// The page's JSON ground truth (the photo's copy lies beside it).
    pub page: PathBuf,
    /// Positions (0-based) where the model read another symbol than the program's.
    pub disagreements: Vec<usize>,
}

/// The mask inverted (ink black) inside a white margin of a fifth of its long side, the way a
/// glyph crop looks.
pub fn mask_as_crop(mask: &GrayImage) -> GrayImage {
    let margin = (mask.width().max(mask.height()) / 5).max(4);
    let mut out = GrayImage::from_pixel(
        mask.width() + 2 * margin,
        mask.height() + 2 * margin,
        Luma([255]),
    );
    for (x, y, p) in mask.enumerate_pixels() {
        if p[0] > 127 {
            out.put_pixel(x + margin, y + margin, Luma([0]));
        }
    }
    out
}

/// A file stem not yet used in `pages` (no `<stem>.json` there and no glyph of that stem).
fn free_stem(pages: &Path, glyphs: &Path, stem: &str) -> String {
    let taken = |s: &str| {
        pages.join(format!("{s}.json")).exists()
            || hpl_core::Symbol::ALL
                .iter()
                .any(|sym| glyphs.join(sym.id()).join(format!("{s}_00.png")).exists())
    };
    if !taken(stem) {
        return stem.to_string();
    }
    (2..)
        .map(|k| format!("{stem}-{k}"))
        .find(|s| !taken(s))
        .expect("some suffix is free")
}

/// Reads the photo at `path`, pairs its glyphs with `program` in reading order and writes them
/// under `out` (see the module docs). `mode` is as for [`Reader::read_file`].
pub fn collect(
    reader: &Reader,
    path: &Path,
    program: &Program,
    mode: Option<LayoutMode>,
    out: &Path,
) -> Result<Collected, ReadError> {
    let bytes = std::fs::read(path).map_err(|e| ReadError::io(path, e))?;
    let photo = hpl_vision::load_photo(&bytes, &reader.load_options)?;
    let page = hpl_vision::analyse(&photo, mode)?;
    let masks: Vec<GrayImage> = page.glyphs.iter().map(|g| g.mask.clone()).collect();
    let reading = reader.read_analysed(photo, page)?;
    if reading.symbols.len() != program.len() {
        return Err(ReadError::ProgramMismatch {
            found: reading.symbols.len(),
            expected: program.len(),
        });
    }
    let pages = out.join("pages");
    let glyphs = out.join("glyphs");
    for dir in std::iter::once(pages.clone())
        .chain(hpl_core::Symbol::ALL.iter().map(|s| glyphs.join(s.id())))
    {
        std::fs::create_dir_all(&dir).map_err(|e| ReadError::io(&dir, e))?;
    }
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("photo");
    let stem = free_stem(&pages, &glyphs, stem);
    let mut written = Vec::new();
    for (k, (symbol, mask)) in program.symbols.iter().zip(&masks).enumerate() {
        let file = glyphs.join(symbol.id()).join(format!("{stem}_{k:02}.png"));
        mask_as_crop(mask)
            .save(&file)
            .map_err(|e| ReadError::ImageWrite {
                path: file.clone(),
                reason: e.to_string(),
            })?;
        written.push(file);
    }
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("jpg");
    let image_name = format!("{stem}.{extension}");
    let image_path = pages.join(&image_name);
    std::fs::write(&image_path, &bytes).map_err(|e| ReadError::io(&image_path, e))?;
    let truth = GroundTruth {
        image: image_name,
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
    let page_path = pages.join(format!("{stem}.json"));
    let text = serde_json::to_string_pretty(&truth).expect("ground truth serialises");
    std::fs::write(&page_path, text).map_err(|e| ReadError::io(&page_path, e))?;
    let disagreements = program
        .symbols
        .iter()
        .zip(&reading.symbols)
        .enumerate()
        .filter(|(_, (truth, read))| **truth != read.class)
        .map(|(i, _)| i)
        .collect();
    Ok(Collected {
        glyphs: written,
        page: page_path,
        disagreements,
    })
}
