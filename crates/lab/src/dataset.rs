//! Data sets on disk.
//!
//! * Glyph folders: `DIR/<symbol id>/*.png|jpg`, one symbol per image — what `hpl synth glyphs`
//!   writes and what a teacher collects. Missing classes are allowed; a sub-folder whose name is
//!   not a symbol id is reported, not guessed at.
//! * Page folders: `DIR/*.json` ground truth ([`hpl_core::GroundTruth`]) next to the photos they
//!   describe — what `hpl synth sheets` writes.
//!
//! Loading a glyph folder runs the *same* preprocessing as photos (binarisation, stroke grouping)
//! and describes each glyph once, in parallel; a file that cannot be used is listed with its reason
//! and the rest are kept.

use crate::LabError;
use hpl_core::{GroundTruth, Symbol};
use hpl_features::GlyphFeatures;
use hpl_reader::GlyphViews;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// One labelled, described glyph.
#[derive(Debug, Clone)]
pub struct GlyphSample {
    /// Where it came from.
    pub path: PathBuf,
    /// Its label (the folder name).
    pub symbol: Symbol,
    /// Its features.
    pub features: GlyphFeatures,
    /// The features of its left–right mirror image (see [`hpl_reader::GlyphViews`]).
    pub mirrored: GlyphFeatures,
}

/// A loaded glyph folder.
#[derive(Debug, Default)]
pub struct GlyphSet {
    /// The usable glyphs, sorted by path.
    pub samples: Vec<GlyphSample>,
    /// Files that could not be used, with the reason.
    pub failures: Vec<(PathBuf, String)>,
    /// Sub-folders whose names are not symbol ids (skipped).
    pub unknown_folders: Vec<PathBuf>,
}

fn is_image(path: &Path) -> bool {
    matches!(
        path.extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref(),
        Some("png" | "jpg" | "jpeg")
    )
}

fn read_dir_sorted(dir: &Path) -> Result<Vec<PathBuf>, LabError> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| LabError::io(dir, e))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    Ok(entries)
}

/// The labelled image files of a glyph folder, and its sub-folders that are not symbol ids.
#[derive(Debug, Default)]
pub struct GlyphFiles {
    /// Image files with the label of their folder, sorted by path.
    pub files: Vec<(PathBuf, Symbol)>,
    /// Sub-folders whose names are not symbol ids.
    pub unknown_folders: Vec<PathBuf>,
}

/// Lists the labelled image files of a glyph folder.
pub fn list_glyph_files(dir: &Path) -> Result<GlyphFiles, LabError> {
    if !dir.is_dir() {
        return Err(LabError::Dataset {
            path: dir.to_path_buf(),
            reason: "not a folder".into(),
        });
    }
    let mut files = Vec::new();
    let mut unknown = Vec::new();
    for sub in read_dir_sorted(dir)? {
        if !sub.is_dir() {
            continue;
        }
        let name = sub.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let Ok(symbol) = name.parse::<Symbol>() else {
            unknown.push(sub);
            continue;
        };
        for file in read_dir_sorted(&sub)? {
            if file.is_file() && is_image(&file) {
                files.push((file, symbol));
            }
        }
    }
    Ok(GlyphFiles {
        files,
        unknown_folders: unknown,
    })
}

/// Decodes, binarises and describes one glyph image, as drawn and mirrored.
pub fn describe_glyph_file(path: &Path) -> Result<GlyphViews, LabError> {
    let bytes = std::fs::read(path).map_err(|e| LabError::io(path, e))?;
    let options = hpl_vision::LoadOptions::default();
    let photo = hpl_vision::load_photo(&bytes, &options)?;
    let mask = hpl_vision::glyph_mask_in_crop(&photo.rgb, None)?;
    Ok(GlyphViews::of_mask(&mask)?)
}

/// Loads and describes every glyph of a folder; `progress(done, total)` is called as files finish.
pub fn load_glyphs(
    dir: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<GlyphSet, LabError> {
    let GlyphFiles {
        files,
        unknown_folders,
    } = list_glyph_files(dir)?;
    if files.is_empty() {
        return Err(LabError::Dataset {
            path: dir.to_path_buf(),
            reason: "no images found: expected one sub-folder per symbol id \
                     (up, down, forward_right, forward_left, rotate_right, rotate_left) holding .png or .jpg files"
                .into(),
        });
    }
    let total = files.len();
    let done = AtomicUsize::new(0);
    let results: Vec<_> = files
        .into_par_iter()
        .map(|(path, symbol)| {
            let result = describe_glyph_file(&path);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            (path, symbol, result)
        })
        .collect();
    let mut set = GlyphSet {
        unknown_folders,
        ..GlyphSet::default()
    };
    for (path, symbol, result) in results {
        match result {
            Ok(views) => set.samples.push(GlyphSample {
                path,
                symbol,
                features: views.direct,
                mirrored: views.mirrored,
            }),
            Err(e) => set.failures.push((path, e.to_string())),
        }
    }
    Ok(set)
}

/// A photo with its ground truth.
#[derive(Debug, Clone)]
pub struct PageSample {
    /// The photo file.
    pub image: PathBuf,
    /// What it shows.
    pub truth: GroundTruth,
}

/// Whether a folder holds ground-truth pages (`*.json`) rather than glyph sub-folders.
pub fn is_page_folder(dir: &Path) -> bool {
    read_dir_sorted(dir)
        .map(|entries| {
            entries
                .iter()
                .any(|p| p.is_file() && p.extension().is_some_and(|e| e == "json"))
        })
        .unwrap_or(false)
}

/// Loads the ground truth of a page folder.
pub fn load_pages(dir: &Path) -> Result<Vec<PageSample>, LabError> {
    let mut pages = Vec::new();
    for path in read_dir_sorted(dir)? {
        if !(path.is_file() && path.extension().is_some_and(|e| e == "json")) {
            continue;
        }
        let text = std::fs::read_to_string(&path).map_err(|e| LabError::io(&path, e))?;
        let truth: GroundTruth = serde_json::from_str(&text).map_err(|e| LabError::Dataset {
            path: path.clone(),
            reason: format!("not a ground-truth file: {e}"),
        })?;
        let image = dir.join(&truth.image);
        pages.push(PageSample { image, truth });
    }
    if pages.is_empty() {
        return Err(LabError::Dataset {
            path: dir.to_path_buf(),
            reason: "no ground-truth .json files found".into(),
        });
    }
    Ok(pages)
}
