//! Measuring a model: confusion matrices on glyph folders, exact-sequence rate on page folders,
//! and the study's side-by-side comparison of the seven classifiers.
//!
//! On pages a read symbol is matched to a ground-truth symbol when their boxes overlap with an
//! intersection-over-union of at least [`MATCH_IOU`] (greedy, best overlap first); the confusion
//! matrix of a page folder counts matched symbols only, and missed or extra symbols are counted
//! separately. The headline figure for pages is the *exact-sequence rate*: the share of photos
//! whose whole program is read exactly, which is what a child experiences.

use crate::LabError;
use crate::dataset::{GlyphSample, PageSample};
use hpl_classify::{ClassifierKind, ConfusionMatrix};
use hpl_core::BBox;
use hpl_reader::{Model, ReadError, Reader};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Minimum box overlap for a read symbol to count as the ground-truth symbol it covers.
pub const MATCH_IOU: f64 = 0.5;

/// Confusion matrix of a model on labelled glyphs, and how many of them were flagged unsure.
pub fn evaluate_glyphs(model: &Model, samples: &[&GlyphSample]) -> GlyphEvaluation {
    let predictions: Vec<_> = samples
        .par_iter()
        .map(|s| {
            (
                s.symbol.index(),
                model.predict_views(&s.features, &s.mirrored),
            )
        })
        .collect();
    let calibration = crate::calibration::reliability(
        &predictions
            .iter()
            .map(|(truth, p)| (p.confidence, *truth == p.class.index()))
            .collect::<Vec<_>>(),
        crate::calibration::BINS,
    );
    let mut matrix = ConfusionMatrix::new();
    let mut unsure = 0;
    let mut unsure_wrong = 0;
    let mut wrong = 0;
    for (truth, p) in predictions {
        matrix.add(truth, p.class.index());
        let is_wrong = truth != p.class.index();
        wrong += is_wrong as usize;
        if p.unsure {
            unsure += 1;
            unsure_wrong += is_wrong as usize;
        }
    }
    GlyphEvaluation {
        matrix,
        unsure,
        wrong,
        unsure_wrong,
        calibration,
    }
}

/// Result of [`evaluate_glyphs`].
#[derive(Debug, Clone, Serialize)]
pub struct GlyphEvaluation {
    /// Rows true, columns predicted.
    pub matrix: ConfusionMatrix,
    /// Glyphs flagged unsure.
    pub unsure: usize,
    /// Glyphs misclassified.
    pub wrong: usize,
    /// Misclassified glyphs that were flagged unsure (the child would have been asked to redraw).
    pub unsure_wrong: usize,
    /// How far the confidence is from the share read right.
    pub calibration: crate::calibration::Reliability,
}

/// Result of [`evaluate_pages`].
#[derive(Debug, Clone, Default, Serialize)]
pub struct PageEvaluation {
    /// Photos evaluated.
    pub pages: usize,
    /// Photos whose program was read exactly.
    pub exact: usize,
    /// Photos where the number of symbols found was right.
    pub right_count: usize,
    /// Photos whose layout (sheet / cards) was detected right.
    pub right_mode: usize,
    /// Ground-truth symbols with no matching read symbol.
    pub missed: usize,
    /// Read symbols with no matching ground-truth symbol.
    pub extra: usize,
    /// Photos read wrong with no symbol flagged unsure, no card pointed at (one that gave no
    /// arrow, or one not found) and no warning that cards may be missing: the child would
    /// trust a wrong program.
    pub wrong_unflagged: usize,
    /// Photos read wrong with no symbol flagged unsure and no card pointed at, told
    /// only that the cards lay on a patterned table where some may have gone unfound
    /// (`Reading::busy_table`), not that they touch.
    pub wrong_told_by_table: usize,
    /// Photos read wrong with no symbol flagged unsure and no card pointed at, told
    /// that the cards lay pushed together (`Reading::cards_touch`), on a patterned table or
    /// not.
    pub wrong_told_by_touching: usize,
    /// Photos read exactly but with a symbol flagged unsure, a card pointed at (one that gave
    /// no arrow, or one not found), or told that cards may be missing: a needless "check this
    /// one".
    pub right_flagged: usize,
    /// Photos that could not be read at all, with the reason.
    pub failures: Vec<(String, String)>,
    /// Matched symbols, rows true, columns predicted.
    pub matrix: ConfusionMatrix,
    /// The matched symbols' confidence against the share read right.
    pub calibration: crate::calibration::Reliability,
}

impl PageEvaluation {
    /// Share of photos read exactly.
    pub fn exact_rate(&self) -> f64 {
        if self.pages == 0 {
            0.0
        } else {
            self.exact as f64 / self.pages as f64
        }
    }
}

/// Reads every page and compares with its ground truth.
pub fn evaluate_pages(
    reader: &Reader,
    pages: &[PageSample],
    progress: &(dyn Fn(usize) + Sync),
) -> PageEvaluation {
    let done = std::sync::atomic::AtomicUsize::new(0);
    let outcomes: Vec<_> = pages
        .par_iter()
        .map(|page| {
            let r = reader.read_file(&page.image, None);
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            (page, r)
        })
        .collect();
    let mut eval = PageEvaluation {
        pages: pages.len(),
        ..PageEvaluation::default()
    };
    let mut confidences = Vec::new();
    for (page, outcome) in outcomes {
        let truth = &page.truth;
        let reading = match outcome {
            Ok(r) => r,
            Err(ReadError::NoArrows(_)) => {
                eval.missed += truth.symbols.len();
                if truth.symbols.is_empty() {
                    eval.exact += 1;
                    eval.right_count += 1;
                }
                continue;
            }
            Err(e) => {
                eval.missed += truth.symbols.len();
                eval.failures
                    .push((page.image.display().to_string(), e.to_string()));
                continue;
            }
        };
        eval.right_mode += (reading.mode == truth.mode) as usize;
        let exact = reading.program() == truth.program();
        // A card that gave no arrow, or one not found, points at a place to check, as an
        // unsure symbol does.
        let pointed_at = reading.symbols.iter().any(|s| s.unsure)
            || !reading.blank_cards.is_empty()
            || !reading.unfound_cards.is_empty();
        let flagged = pointed_at || reading.busy_table || reading.cards_touch;
        eval.exact += exact as usize;
        eval.wrong_unflagged += (!exact && !flagged) as usize;
        eval.wrong_told_by_table +=
            (!exact && !pointed_at && reading.busy_table && !reading.cards_touch) as usize;
        eval.wrong_told_by_touching += (!exact && !pointed_at && reading.cards_touch) as usize;
        eval.right_flagged += (exact && flagged) as usize;
        eval.right_count += (reading.symbols.len() == truth.symbols.len()) as usize;
        let truth_boxes: Vec<BBox> = truth.symbols.iter().map(|s| s.bbox).collect();
        let read_boxes: Vec<BBox> = reading.symbols.iter().map(|s| s.bbox).collect();
        let mut truth_used = vec![false; truth.symbols.len()];
        let mut read_used = vec![false; reading.symbols.len()];
        for (ti, ri) in BBox::match_pairs(&truth_boxes, &read_boxes, MATCH_IOU) {
            truth_used[ti] = true;
            read_used[ri] = true;
            eval.matrix.add(
                truth.symbols[ti].class.index(),
                reading.symbols[ri].class.index(),
            );
            confidences.push((
                reading.symbols[ri].confidence,
                truth.symbols[ti].class == reading.symbols[ri].class,
            ));
        }
        eval.missed += truth_used.iter().filter(|u| !**u).count();
        eval.extra += read_used.iter().filter(|u| !**u).count();
    }
    eval.calibration = crate::calibration::reliability(&confidences, crate::calibration::BINS);
    eval
}

/// One classifier's line of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct ComparisonRow {
    /// Which classifier: a [`ClassifierKind`] name, `cnn` or `forest+cnn`.
    pub classifier: String,
    /// Test-split confusion matrix.
    pub matrix: ConfusionMatrix,
    /// Wall-clock seconds the fit took on this machine (informative, not a benchmark).
    pub fit_seconds: f64,
}

/// Fits all seven classifiers on a seeded stratified 60/40 split and evaluates each on the 40 %;
/// with `cnn_epochs > 0` also the glyph network, alone (`cnn`) and averaged with the forest
/// (`forest+cnn`, the shipped model's recipe). `progress` gets the name of each fit as it starts.
pub fn compare(
    samples: &[GlyphSample],
    seed: u64,
    cnn_epochs: usize,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<ComparisonRow>, LabError> {
    let labels: Vec<usize> = samples.iter().map(|s| s.symbol.index()).collect();
    let (train_idx, test_idx) = hpl_classify::stratified_split(&labels, 0.6, seed);
    let train: Vec<&GlyphSample> = train_idx.iter().map(|&i| &samples[i]).collect();
    let test: Vec<&GlyphSample> = test_idx.iter().map(|&i| &samples[i]).collect();
    let mut rows = Vec::new();
    let mut forest = None;
    for kind in ClassifierKind::ALL {
        progress(kind.name());
        let start = Instant::now();
        let model = crate::training::train(&train, kind, seed)?;
        let fit_seconds = start.elapsed().as_secs_f64();
        let matrix = evaluate_glyphs(&model, &test).matrix;
        rows.push(ComparisonRow {
            classifier: kind.name().to_string(),
            matrix,
            fit_seconds,
        });
        if kind == ClassifierKind::RandomForest {
            forest = Some((model, fit_seconds));
        }
    }
    if cnn_epochs > 0 {
        progress("cnn");
        let start = Instant::now();
        let params = hpl_classify::cnn::CnnParams {
            epochs: cnn_epochs,
            seed,
        };
        let cnn = crate::training::train_cnn(&train, params, &|_, _| {})?;
        let fit_seconds = start.elapsed().as_secs_f64();
        let mut alone = ConfusionMatrix::new();
        for s in &test {
            let p = cnn.predict_proba(&s.features.pixels);
            let best = (0..p.len()).fold(0, |b, k| if p[k] > p[b] { k } else { b });
            alone.add(s.symbol.index(), best);
        }
        rows.push(ComparisonRow {
            classifier: "cnn".into(),
            matrix: alone,
            fit_seconds,
        });
        let (forest, forest_seconds) = forest.expect("the forest is one of the seven");
        let both = forest.with_cnn(cnn);
        rows.push(ComparisonRow {
            classifier: both.describe_kind(),
            matrix: evaluate_glyphs(&both, &test).matrix,
            fit_seconds: forest_seconds + fit_seconds,
        });
    }
    Ok(rows)
}
