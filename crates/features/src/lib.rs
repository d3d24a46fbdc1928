//! Glyph features for classic classifiers, after El-Hamamsy et al. (2021).
//!
//! [`describe`] turns one glyph's binary mask into [`GlyphFeatures`]; [`ClassCentroids`] holds
//! the per-class density-histogram centroids fitted on the training set; [`feature_vector`]
//! flattens both into the fixed-length vector ([`FEATURE_COUNT`] values, all finite, named by
//! [`feature_names`]) that classifiers consume.
//!
//! # Design
//!
//! The study's three groups are kept — Fourier descriptors of the contour ([`fourier`]),
//! Hellinger distances between density histograms and class centroids ([`histogram`]) and
//! geometric features ([`geometric`], with [`moments`]) — and a coarse density grid ([`grid`])
//! is added. Every glyph is first normalised for scale and stroke thickness ([`normalise`]: crop,
//! bounded-work resampling into a 64×64 canvas, thinning and redrawing with a fixed pen).
//!
//! **Direction is the meaning**: ↑/↓ differ by a half turn, ↱/↰ and ↻/↺ are mirror images, and
//! the study's recogniser confused ↻ with ↺ one time in four. So besides the classic invariant
//! descriptors the vector carries:
//!
//! * mirror-**chiral** rotation invariants — Hu7, the imaginary parts of complex-moment
//!   invariants, and the imaginary parts of Fourier products `c_{1+k}c_{1−k}/c_1²`. These flip
//!   sign between a glyph and its mirror image whatever the angle the loop was started at, which
//!   is what ↻ vs ↺ needs (the loops are mirror images; only the head breaks the symmetry);
//! * **orientation**-bearing features — third-order normalised moments, centroid offsets in the
//!   bounding box and enclosing circle, start-point-invariant but rotation-covariant Fourier
//!   products, the raw x/y density histograms and the 6×6 grid — for ↑ vs ↓ and ↱ vs ↰.
//!
//! A gap-aligned angular profile ([`angular`]) adds a rotation-invariant, mirror-chiral cue for
//! loops: whether the head comes before or after the gap when walking round clockwise.
//!
//! Vector layout: `fourier` (30) · `geometric` (43) · `grid` (36) · `angular` (74) · `hist_x`
//! (16) · `hist_y` (16) · `hellinger` (12) = 227 values.
//!
//! Besides the vector, [`GlyphFeatures::pixels`] keeps the normalised glyph as two 32×32
//! planes ([`pixels`]) for the convolutional network of `hpl_classify::cnn`, which sees the head
//! itself: averaged with the forest it tells ↻ from ↺ far better than the forest alone (figures
//! in docs/measurements.md).

#![deny(missing_docs)]

pub mod angular;
pub mod fourier;
pub mod geometric;
pub mod grid;
pub mod histogram;
pub mod moments;
pub mod normalise;
pub mod pixels;

use hpl_core::SYMBOL_COUNT;
use image::GrayImage;
use serde::{Deserialize, Serialize};

pub use histogram::{BINS, ClassCentroids, DensityHistograms, hellinger_distance};

/// Why a mask could not be described.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum FeatureError {
    /// The mask has no ink (no pixel above 127).
    #[error("the glyph mask contains no ink")]
    Empty,
}

/// All features of one glyph, by group.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GlyphFeatures {
    /// Fourier descriptors of the outer contour ([`fourier::names`]).
    pub fourier: Vec<f64>,
    /// Geometric and moment features ([`geometric::NAMES`]).
    pub geometric: Vec<f64>,
    /// x and y ink-density histograms ([`BINS`] bins each, each summing to 1).
    pub histograms: DensityHistograms,
    /// 6×6 ink-density grid ([`grid::names`]), summing to 1.
    pub grid: Vec<f64>,
    /// Gap-aligned angular ink profile ([`angular::names`]), for loop direction.
    pub angular: Vec<f64>,
    /// The normalised glyph as two small images ([`pixels`]), for the convolutional network.
    /// Not part of [`feature_vector`].
    #[serde(default)]
    pub pixels: Vec<f32>,
}

/// Length of [`feature_vector`].
pub const FEATURE_COUNT: usize = fourier::FOURIER_LEN
    + geometric::GEOMETRIC_LEN
    + grid::GRID_LEN
    + angular::ANGULAR_LEN
    + 2 * BINS
    + 2 * SYMBOL_COUNT;

/// Describes one glyph mask (any size; ink = pixels > 127; all ink is one glyph).
///
/// Work is bounded: masks larger than 512 px on the ink's long side are max-pooled first.
pub fn describe(mask: &GrayImage) -> Result<GlyphFeatures, FeatureError> {
    let g = normalise::canonical(mask).ok_or(FeatureError::Empty)?;
    let joined = normalise::join_components(&g.redrawn);
    let contour = normalise::outer_contour(&joined);
    Ok(GlyphFeatures {
        fourier: fourier::descriptors(&contour),
        geometric: geometric::features(&g, &contour),
        histograms: DensityHistograms::of(&g.redrawn),
        grid: grid::density(&g.redrawn),
        angular: angular::profile(&g.raw),
        pixels: pixels::image(&g),
    })
}

/// The full vector fed to classifiers: fixed length [`FEATURE_COUNT`], all finite.
///
/// Groups of the wrong length (e.g. deserialised from another version) are padded with zeros or
/// truncated, and non-finite values become 0, so the length and finiteness always hold.
pub fn feature_vector(f: &GlyphFeatures, centroids: &ClassCentroids) -> Vec<f64> {
    fn fixed(v: &[f64], n: usize) -> impl Iterator<Item = f64> + '_ {
        v.iter().copied().chain(std::iter::repeat(0.0)).take(n)
    }
    let hx = histogram::normalised(&histogram::rebin(&f.histograms.x, BINS));
    let hy = histogram::normalised(&histogram::rebin(&f.histograms.y, BINS));
    let v: Vec<f64> = fixed(&f.fourier, fourier::FOURIER_LEN)
        .chain(fixed(&f.geometric, geometric::GEOMETRIC_LEN))
        .chain(fixed(&f.grid, grid::GRID_LEN))
        .chain(fixed(&f.angular, angular::ANGULAR_LEN))
        .chain(hx)
        .chain(hy)
        .chain(fixed(&centroids.hellinger(&f.histograms), 2 * SYMBOL_COUNT))
        .map(normalise::finite)
        .collect();
    debug_assert_eq!(v.len(), FEATURE_COUNT);
    v
}

/// Names of the [`feature_vector`] values, in order (e.g. `fourier_mag_p3`, `circularity`,
/// `grid_r0_c5`, `hist_x_7`, `hellinger_x_up`).
pub fn feature_names() -> Vec<String> {
    let mut n = fourier::names();
    n.extend(geometric::NAMES.iter().map(|s| s.to_string()));
    n.extend(grid::names());
    n.extend(angular::names());
    n.extend((0..BINS).map(|i| format!("hist_x_{i}")));
    n.extend((0..BINS).map(|i| format!("hist_y_{i}")));
    n.extend(ClassCentroids::names());
    n
}
