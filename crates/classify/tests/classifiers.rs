//! Shared synthetic benchmark for all seven classifiers (needs the `fit` feature).
#![cfg(feature = "fit")]

use hpl_classify::{
    ClassifierKind, ClassifyError, ConfusionMatrix, FittedClassifier, Params, fit, stratified_split,
};
use hpl_core::SYMBOL_COUNT;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random_range(1e-12..1.0);
    let u2: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Gaussian blobs in `dim` dimensions, one per listed class, centred at 6·e_class.
fn blobs(
    classes: &[usize],
    per_class: usize,
    dim: usize,
    seed: u64,
) -> (Vec<Vec<f64>>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for _ in 0..per_class {
        for &c in classes {
            let mut row: Vec<f64> = (0..dim).map(|_| normal(&mut rng)).collect();
            row[c] += 6.0;
            x.push(row);
            y.push(c);
        }
    }
    (x, y)
}

/// Three concentric rings in 2-D (radii 1, 2, 3): not linearly separable.
fn rings(per_class: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for _ in 0..per_class {
        for c in 0..3 {
            let r = (c + 1) as f64 + 0.12 * normal(&mut rng);
            let t: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            x.push(vec![r * t.cos(), r * t.sin()]);
            y.push(c);
        }
    }
    (x, y)
}

fn accuracy(kind: ClassifierKind, x: &[Vec<f64>], y: &[usize], seed: u64) -> f64 {
    let (train, test) = stratified_split(y, 0.67, seed);
    let xt: Vec<Vec<f64>> = train.iter().map(|&i| x[i].clone()).collect();
    let yt: Vec<usize> = train.iter().map(|&i| y[i]).collect();
    let model = fit(kind, &xt, &yt, seed).unwrap();
    let mut cm = ConfusionMatrix::new();
    let xs: Vec<Vec<f64>> = test.iter().map(|&i| x[i].clone()).collect();
    for (p, &i) in model.predict_batch(&xs).iter().zip(&test) {
        let s: f64 = p.iter().sum();
        assert!(
            (s - 1.0).abs() < 1e-9 && p.iter().all(|v| v.is_finite() && *v >= 0.0),
            "{kind}: {p:?}"
        );
        let pred = (0..SYMBOL_COUNT).fold(0, |b, c| if p[c] > p[b] { c } else { b });
        assert_eq!(pred, model.predict(&x[i]));
        cm.add(y[i], pred);
    }
    cm.accuracy()
}

#[test]
fn blobs_every_classifier_above_95_percent() {
    let (x, y) = blobs(&[0, 1, 2, 3, 4, 5], 60, 10, 1);
    for kind in ClassifierKind::ALL {
        let acc = accuracy(kind, &x, &y, 3);
        assert!(acc > 0.95, "{kind}: accuracy {acc}");
    }
}

#[test]
fn rings_nonlinear_methods_succeed() {
    let (x, y) = rings(80, 2);
    for kind in [
        ClassifierKind::DecisionTree,
        ClassifierKind::RandomForest,
        ClassifierKind::Knn,
        ClassifierKind::Svm,
        ClassifierKind::Mlp,
        ClassifierKind::AdaBoost,
    ] {
        let acc = accuracy(kind, &x, &y, 5);
        assert!(acc > 0.9, "{kind}: accuracy {acc}");
    }
}

#[test]
fn missing_classes_get_zero_probability() {
    let present = [0, 2, 3, 5];
    let (x, y) = blobs(&present, 25, 8, 4);
    let (xq, _) = blobs(&[0, 1, 2, 3, 4, 5], 3, 8, 99);
    for kind in ClassifierKind::ALL {
        let m = fit(kind, &x, &y, 1).unwrap();
        for q in &xq {
            let p = m.predict_proba(q);
            assert_eq!(p[1], 0.0, "{kind}");
            assert_eq!(p[4], 0.0, "{kind}");
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            assert!(present.contains(&m.predict(q)), "{kind}");
        }
    }
}

#[test]
fn probabilities_are_not_one_hot_for_soft_methods() {
    let (x, y) = blobs(&[0, 1, 2, 3, 4, 5], 30, 10, 8);
    // Points along the segment between the centres of classes 0 and 1: somewhere on it the
    // probability must pass smoothly through uncertainty, not jump from one one-hot to another.
    let segment: Vec<Vec<f64>> = (0..=40)
        .map(|i| {
            let t = i as f64 / 40.0;
            let mut q = vec![0.0; 10];
            q[0] = 6.0 * (1.0 - t);
            q[1] = 6.0 * t;
            q
        })
        .collect();
    for kind in [
        ClassifierKind::RandomForest,
        ClassifierKind::Mlp,
        ClassifierKind::Knn,
        ClassifierKind::Svm,
        ClassifierKind::AdaBoost,
        ClassifierKind::NaiveBayes,
    ] {
        let m = fit(kind, &x, &y, 2).unwrap();
        let least = segment
            .iter()
            .map(|q| m.predict_proba(q).iter().cloned().fold(0.0, f64::max))
            .fold(1.0, f64::min);
        assert!(
            least < 0.9,
            "{kind}: most uncertain point still has max probability {least}"
        );
    }
}

/// Stores a classifier as arrays and rebuilds it.
fn stored(m: &FittedClassifier) -> (Params, FittedClassifier) {
    let mut p = Params::new();
    m.put_params(&mut p, "c.");
    let written = p.clone();
    let back = FittedClassifier::take_params(m.kind(), m.n_features(), &mut p, "c.").unwrap();
    assert!(p.is_empty(), "{}: arrays left over", m.kind());
    (written, back)
}

#[test]
fn deterministic_and_stored_exactly() {
    let (x, y) = blobs(&[0, 1, 2, 3, 4, 5], 15, 6, 11);
    let (xq, _) = blobs(&[0, 1, 2, 3, 4, 5], 4, 6, 12);
    for kind in ClassifierKind::ALL {
        let a = fit(kind, &x, &y, 42).unwrap();
        let b = fit(kind, &x, &y, 42).unwrap();
        assert_eq!(a.kind(), kind);
        let (_, c) = stored(&a);
        assert_eq!(c.kind(), kind);
        assert_eq!(c.classes_present(), a.classes_present());
        for q in &xq {
            let pa = a.predict_proba(q);
            assert_eq!(pa, b.predict_proba(q), "{kind} not deterministic");
            assert_eq!(pa, c.predict_proba(q), "{kind} changed by storing");
        }
    }
}

#[test]
fn stored_classifiers_of_another_kind_or_width_are_refused() {
    let (x, y) = blobs(&[0, 1, 2], 10, 4, 3);
    for kind in ClassifierKind::ALL {
        let (written, _) = stored(&fit(kind, &x, &y, 1).unwrap());
        // Trees hold no per-feature arrays: only a split on a missing feature shows a width.
        let per_feature = !matches!(
            kind,
            ClassifierKind::DecisionTree | ClassifierKind::RandomForest | ClassifierKind::AdaBoost
        );
        let mut p = written.clone();
        let wider = FittedClassifier::take_params(kind, 5, &mut p, "c.");
        assert_eq!(wider.is_err(), per_feature, "{kind} read for 5 features");
        for other in ClassifierKind::ALL.into_iter().filter(|&o| o != kind) {
            let mut p = written.clone();
            let read = FittedClassifier::take_params(other, 4, &mut p, "c.");
            assert!(
                read.is_err() || !p.is_empty(),
                "{kind}'s arrays read whole as {other}"
            );
        }
    }
}

#[test]
fn error_cases() {
    let k = ClassifierKind::DecisionTree;
    assert!(matches!(
        fit(k, &[], &[], 0),
        Err(ClassifyError::EmptyTrainingSet)
    ));
    let ragged = vec![vec![0.0, 1.0], vec![1.0]];
    assert!(matches!(
        fit(k, &ragged, &[0, 1], 0),
        Err(ClassifyError::RaggedFeatures {
            row: 1,
            expected: 2,
            found: 1
        })
    ));
    let nan = vec![vec![0.0, 1.0], vec![1.0, f64::NAN]];
    assert!(matches!(
        fit(k, &nan, &[0, 1], 0),
        Err(ClassifyError::NonFinite { row: 1, column: 1 })
    ));
    let inf = vec![vec![f64::INFINITY, 1.0], vec![1.0, 0.0]];
    assert!(matches!(
        fit(k, &inf, &[0, 1], 0),
        Err(ClassifyError::NonFinite { row: 0, column: 0 })
    ));
    let ok = vec![vec![0.0], vec![1.0]];
    assert!(matches!(
        fit(k, &ok, &[0], 0),
        Err(ClassifyError::LengthMismatch { .. })
    ));
    assert!(matches!(
        fit(k, &ok, &[0, 6], 0),
        Err(ClassifyError::InvalidLabel { row: 1, label: 6 })
    ));
    assert!(matches!(
        fit(k, &ok, &[2, 2], 0),
        Err(ClassifyError::OneClass(2))
    ));
    assert!(matches!(
        fit(k, &[vec![], vec![]], &[0, 1], 0),
        Err(ClassifyError::NoFeatures)
    ));
}

/// Fit times on 5000 × 130 blob-like data; run with
/// `cargo test --release -p hpl-classify -- --ignored --nocapture`. Not asserted.
#[test]
#[ignore]
fn timing_5000_by_130() {
    let (mut x, y) = blobs(&[0, 1, 2, 3, 4, 5], 834, 130, 5);
    x.truncate(5000);
    let y = &y[..5000];
    // Make it harder than separated blobs: shrink the signal.
    for row in x.iter_mut() {
        for v in row.iter_mut().take(6) {
            *v *= 0.5;
        }
    }
    let (train, test) = stratified_split(y, 0.8, 1);
    let xt: Vec<Vec<f64>> = train.iter().map(|&i| x[i].clone()).collect();
    let yt: Vec<usize> = train.iter().map(|&i| y[i]).collect();
    let xs: Vec<Vec<f64>> = test.iter().map(|&i| x[i].clone()).collect();
    for kind in ClassifierKind::ALL {
        let t = std::time::Instant::now();
        let m = fit(kind, &xt, &yt, 1).unwrap();
        let fit_s = t.elapsed().as_secs_f64();
        let t = std::time::Instant::now();
        let p = m.predict_batch(&xs);
        let pred_s = t.elapsed().as_secs_f64();
        let mut cm = ConfusionMatrix::new();
        for (pi, &i) in p.iter().zip(&test) {
            cm.add(
                y[i],
                (0..SYMBOL_COUNT).fold(0, |b, c| if pi[c] > pi[b] { c } else { b }),
            );
        }
        let (written, _) = stored(&m);
        let bytes: usize = written
            .iter()
            .map(|(_, a)| a.values.len() * a.values.element_size())
            .sum();
        println!(
            "{kind:>8}: fit {fit_s:7.2} s, predict {} rows {pred_s:6.3} s, accuracy {:.3}, stored {:.2} MB",
            xs.len(),
            cm.accuracy(),
            bytes as f64 / 1e6
        );
    }
}
