//! The class's own handwriting as training data: every glyph of an attempt that ran (its
//! reading confirmed by running it) or that a child corrected, written as a labelled glyph
//! folder, `OUT/<symbol id>/class-<attempt>-<position>.png`, the layout `hpl train` reads and
//! `hpl synth glyphs` writes, so that the two can be put in one folder and trained on together.
//! Each glyph is written as a crop looks (ink black on white, with a margin,
//! [`hpl_reader::mask_as_crop`]), as `hpl collect` writes them: the stored mask is white ink on
//! black, which `hpl train` would read inside out. Glyphs marked "not an arrow" are left out; a
//! file already there is kept.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::store::{Store, StoreError};

/// What an export wrote.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Exported {
    /// Glyphs written, by symbol id.
    pub written: BTreeMap<String, usize>,
    /// Of those, corrected by a child.
    pub corrected: usize,
    /// Glyphs already in the folder, left as they were.
    pub kept: usize,
}

/// The stored mask (a PNG) as a glyph crop (a PNG).
fn glyph_crop(mask_png: &[u8]) -> Result<Vec<u8>, std::io::Error> {
    let mask = image::load_from_memory_with_format(mask_png, image::ImageFormat::Png)
        .map_err(std::io::Error::other)?
        .to_luma8();
    let mut png = std::io::Cursor::new(Vec::new());
    hpl_reader::mask_as_crop(&mask)
        .write_to(&mut png, image::ImageFormat::Png)
        .map_err(std::io::Error::other)?;
    Ok(png.into_inner())
}

/// Writes the glyphs every class of `store` labelled into `out`.
///
/// # Errors
/// The store's errors, and [`StoreError::Io`] when a file cannot be written.
pub fn glyphs(store: &Store, out: &Path) -> Result<Exported, StoreError> {
    let mut exported = Exported::default();
    for class in store.classes()? {
        for glyph in store.labelled_glyphs(class.id)? {
            let dir = out.join(&glyph.label);
            std::fs::create_dir_all(&dir).map_err(|error| StoreError::Io {
                path: dir.clone(),
                error,
            })?;
            let path: PathBuf =
                dir.join(format!("class-{}-{}.png", glyph.attempt_id, glyph.position));
            if path.exists() {
                exported.kept += 1;
                continue;
            }
            let crop = glyph_crop(&glyph.mask_png).map_err(|error| StoreError::Io {
                path: path.clone(),
                error,
            })?;
            std::fs::write(&path, crop).map_err(|error| StoreError::Io { path, error })?;
            *exported.written.entry(glyph.label.clone()).or_default() += 1;
            exported.corrected += usize::from(glyph.corrected);
        }
    }
    Ok(exported)
}
