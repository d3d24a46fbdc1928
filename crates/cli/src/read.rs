//! `hpl read` (photos of arrows → programs) and `hpl classify` (images of one symbol →
//! symbols).

use std::collections::{HashMap, HashSet};
use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use hpl_reader::{ReadError, Reading, overlay};
use serde_json::json;

use crate::args::{ModeArg, ModelArg};
use crate::output::status_of;

/// Read photos of arrows (a sheet or a row of cards) into programs
#[derive(Args)]
pub struct ReadArgs {
    /// Photos (JPEG or PNG)
    #[arg(required = true)]
    photos: Vec<PathBuf>,
    /// One JSON object per photo instead of text
    #[arg(long)]
    json: bool,
    /// Draw what was read on the photo and save it here (with several photos, the photo's name
    /// is appended: OUT-NAME.png; photos of the same name also get their folder,
    /// OUT-FOLDER-NAME.png, or else a number, OUT-NAME-2.png)
    #[arg(long, value_name = "OUT.png")]
    overlay: Option<PathBuf>,
    #[command(flatten)]
    model: ModelArg,
    #[command(flatten)]
    mode: ModeArg,
}

impl ReadArgs {
    /// Prints each photo's program (exit 1 when any photo could not be read).
    pub fn run(self) -> Result<ExitCode> {
        let reader = self.model.reader()?;
        let overlays = self
            .overlay
            .as_deref()
            .map(|base| overlay_paths(base, &self.photos));
        let mut failed = 0;
        for (i, path) in self.photos.iter().enumerate() {
            let overlay = overlays.as_ref().map(|paths| paths[i].as_path());
            match reader.read_file(path, self.mode.layout()) {
                Ok(reading) => {
                    self.print_reading(path, &reading)?;
                    if let Some(out) = overlay {
                        save_overlay(&reading, out)?;
                    }
                }
                Err(e) => {
                    failed += 1;
                    report_failure(path, &e, self.json)?;
                    // A page without arrows still gets its picture: the marks that were seen and
                    // ignored show the child why.
                    if let (ReadError::NoArrows(reading), Some(out)) = (&e, overlay) {
                        save_overlay(reading, out)?;
                    }
                }
            }
        }
        Ok(status_of(failed))
    }

    /// The reading on stdout (a JSON object or `PATH: id id? id`), and on stderr which
    /// symbols to redraw.
    fn print_reading(&self, path: &Path, reading: &Reading) -> Result<()> {
        let unsure = reading.unsure_positions();
        if self.json {
            let report = hpl_app::ReadReport::new(path.display().to_string(), reading);
            out!("{}", report.to_json())?;
        } else {
            let words: Vec<String> = reading
                .symbols
                .iter()
                .map(|s| format!("{}{}", s.class.id(), if s.unsure { "?" } else { "" }))
                .collect();
            out!("{}: {}", path.display(), words.join(" "))?;
        }
        if reading.turned != hpl_reader::orientation::Turn::None {
            note!(
                "{}: the photo was sideways or upside down: read turned {}° clockwise",
                path.display(),
                reading.turned.degrees()
            );
        }
        if reading.busy_table {
            note!(
                "{}: the tablecloth's pattern can hide cards: check that every card was read, \
                 or put the cards on a plain table",
                path.display()
            );
        }
        if reading.cards_touch {
            note!(
                "{}: some cards touch or lie over each other, so arrows may be missing or \
                 misread: lay the cards a finger's width apart and take the photo again",
                path.display()
            );
        }
        for card in &reading.blank_cards {
            note!(
                "{}: the card around ({}, {}) gave no arrow: check that its arrow is drawn \
                 dark and big enough",
                path.display(),
                (card.x0 + card.x1) / 2,
                (card.y0 + card.y1) / 2
            );
        }
        for card in &reading.unfound_cards {
            note!(
                "{}: the card around ({}, {}) barely stands out from the table and was not \
                 found, so its arrow is missing; lay the cards on a plain table darker than \
                 them, out of shadows, and take the photo again",
                path.display(),
                (card.x0 + card.x1) / 2,
                (card.y0 + card.y1) / 2
            );
        }
        for &i in &unsure {
            let s = &reading.symbols[i];
            note!(
                "{}: symbol {} looks like {} {} but only {:.0}% sure: ask the child to redraw it",
                path.display(),
                i + 1,
                s.class.arrow(),
                s.class.id(),
                s.confidence * 100.0
            );
        }
        Ok(())
    }
}

/// A file that could not be read or classified: `{"path", "error"}` on stdout with `--json`,
/// and the message on stderr in any case (the other files are still read).
fn report_failure(path: &Path, error: &ReadError, json: bool) -> Result<()> {
    if json {
        out!(
            "{}",
            json!({"path": path.display().to_string(), "error": error.to_string()})
        )?;
    }
    note!("{}: {error}", path.display());
    Ok(())
}

fn save_overlay(reading: &Reading, out: &Path) -> Result<()> {
    overlay::draw(reading)
        .save(out)
        .with_context(|| format!("could not write overlay {}", out.display()))
}

/// Where the overlay of each photo goes: `base` itself for one photo. For several,
/// `BASE-NAME.png` beside `base`, NAME the photo's file name without its extension; photos whose
/// names collide keep as many of their folders as tell them apart (`BASE-FOLDER-NAME.png`), and a
/// name still taken (the same photo twice, `a.jpg` and `a.png`) gets `-2`, `-3`, … in the order of
/// the photos. No two photos get the same path.
fn overlay_paths(base: &Path, photos: &[PathBuf]) -> Vec<PathBuf> {
    if photos.len() == 1 {
        return vec![base.to_path_buf()];
    }
    let base_stem = base
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("overlay");
    // Each photo's name parts, nearest first: its file stem, then its folders outwards.
    let parts: Vec<Vec<String>> = photos.iter().map(|p| name_parts(p)).collect();
    let name = |i: usize, depth: usize| {
        let mut used: Vec<&str> = parts[i][..depth].iter().map(String::as_str).collect();
        used.reverse();
        used.join("-")
    };
    // Names collide: those that can take in one more folder do, until none collide or none can.
    let mut depth: Vec<usize> = parts.iter().map(|p| p.len().min(1)).collect();
    loop {
        let names: Vec<String> = (0..photos.len()).map(|i| name(i, depth[i])).collect();
        let mut count: HashMap<&str, usize> = HashMap::new();
        for n in &names {
            *count.entry(n.as_str()).or_default() += 1;
        }
        let mut grew = false;
        for i in 0..photos.len() {
            if count[names[i].as_str()] > 1 && depth[i] < parts[i].len() {
                depth[i] += 1;
                grew = true;
            }
        }
        if !grew {
            break;
        }
    }
    let mut taken = HashSet::new();
    (0..photos.len())
        .map(|i| {
            let wanted = format!("{base_stem}-{}", name(i, depth[i]));
            let mut file = wanted.clone();
            let mut n = 1;
            while !taken.insert(file.clone()) {
                n += 1;
                file = format!("{wanted}-{n}");
            }
            base.with_file_name(format!("{file}.png"))
        })
        .collect()
}

/// A photo's file stem, then the names of its folders from the nearest out (`.`, `..` and the
/// root left out).
fn name_parts(photo: &Path) -> Vec<String> {
    let stem = photo
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "photo".to_string());
    let folders = photo
        .parent()
        .into_iter()
        .flat_map(|p| p.components().rev())
        .filter_map(|c| match c {
            Component::Normal(name) => Some(name.to_string_lossy().into_owned()),
            _ => None,
        });
    std::iter::once(stem).chain(folders).collect()
}

/// Classify images that each hold one symbol
#[derive(Args)]
pub struct ClassifyArgs {
    /// Images (JPEG or PNG), one symbol each
    #[arg(required = true)]
    images: Vec<PathBuf>,
    /// JSON lines instead of tab-separated text
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    model: ModelArg,
}

impl ClassifyArgs {
    /// Prints each image's symbol and confidence (exit 1 when any image could not be used).
    pub fn run(self) -> Result<ExitCode> {
        let model = self.model.load()?;
        let mut failed = 0;
        for path in &self.images {
            match model.classify_file(path) {
                Ok(p) => {
                    if self.json {
                        out!(
                            "{}",
                            json!({"path": path.display().to_string(), "class": p.class.id(),
                                   "confidence": p.confidence, "unsure": p.unsure})
                        )?;
                    } else {
                        out!("{}\t{}\t{:.3}", path.display(), p.class.id(), p.confidence)?;
                    }
                }
                Err(e) => {
                    failed += 1;
                    report_failure(path, &e, self.json)?;
                }
            }
        }
        Ok(status_of(failed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(photos: &[&str]) -> Vec<String> {
        let photos: Vec<PathBuf> = photos.iter().map(PathBuf::from).collect();
        overlay_paths(Path::new("out/check.png"), &photos)
            .iter()
            .map(|p| p.display().to_string())
            .collect()
    }

    #[test]
    fn one_photo_gets_the_path_as_given() {
        assert_eq!(names(&["a/IMG_1.jpg"]), ["out/check.png"]);
    }

    #[test]
    fn distinct_names_get_the_photo_name_alone() {
        assert_eq!(
            names(&["a/IMG_1.jpg", "b/IMG_2.jpg", "IMG_3.png"]),
            [
                "out/check-IMG_1.png",
                "out/check-IMG_2.png",
                "out/check-IMG_3.png"
            ]
        );
    }

    #[test]
    fn same_names_in_different_folders_keep_the_folders_that_differ() {
        assert_eq!(
            names(&[
                "class1/IMG_1.jpg",
                "class2/IMG_1.jpg",
                "IMG_2.jpg",
                "/home/t/a/x/IMG_3.jpg",
                "../b/x/IMG_3.jpg",
                "IMG_1.jpg",
            ]),
            [
                "out/check-class1-IMG_1.png",
                "out/check-class2-IMG_1.png",
                "out/check-IMG_2.png",
                "out/check-a-x-IMG_3.png",
                "out/check-b-x-IMG_3.png",
                "out/check-IMG_1.png",
            ]
        );
    }

    #[test]
    fn names_no_folder_tells_apart_are_numbered() {
        assert_eq!(
            names(&["a/p.jpg", "a/p.png", "a/p.jpg", "p-2.jpg", "b/p.jpg"]),
            [
                "out/check-a-p.png",
                "out/check-a-p-2.png",
                "out/check-a-p-3.png",
                "out/check-p-2.png",
                "out/check-b-p.png",
            ]
        );
    }
}
