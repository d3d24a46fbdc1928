//! End-to-end tests on synthetic arrows: direction, thickness, edge cases.

use hpl_core::Symbol;
use hpl_features::{
    ClassCentroids, FEATURE_COUNT, FeatureError, describe, feature_names, feature_vector,
};
use image::{GrayImage, Luma, imageops};
use imageproc::drawing::draw_filled_circle_mut;
use proptest::prelude::*;
use std::f32::consts::PI;

/// Tiny deterministic generator (no rand dependency needed).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
    fn range(&mut self, a: f32, b: f32) -> f32 {
        a + (b - a) * self.next()
    }
}

/// Draws a polyline with a round brush of radius `r`.
fn stroke(img: &mut GrayImage, pts: &[(f32, f32)], r: f32) {
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let n = (len * 2.0).ceil().max(1.0) as usize;
        for i in 0..=n {
            let t = i as f32 / n as f32;
            let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            draw_filled_circle_mut(
                img,
                (x.round() as i32, y.round() as i32),
                r.round() as i32,
                Luma([255]),
            );
        }
    }
}

/// Draws a V head at `tip` pointing along direction `dir` (radians, image coordinates).
fn head(img: &mut GrayImage, tip: (f32, f32), dir: f32, size: f32, r: f32, detached: bool) {
    let back = dir + PI;
    let gap = if detached { 2.5 * r + 4.0 } else { 0.0 };
    let tip = (tip.0 + gap * dir.cos(), tip.1 + gap * dir.sin());
    for s in [-0.5f32, 0.5] {
        let a = back + s;
        stroke(
            img,
            &[tip, (tip.0 + size * a.cos(), tip.1 + size * a.sin())],
            r,
        );
    }
}

struct Style {
    r: f32,
    slant: f32,
    head: f32,
    detached: bool,
}

fn style(rng: &mut Lcg) -> Style {
    Style {
        r: rng.range(1.0, 5.0),
        slant: rng.range(-0.25, 0.25),
        head: rng.range(25.0, 45.0),
        detached: rng.next() < 0.3,
    }
}

fn up(s: &Style) -> GrayImage {
    let mut img = GrayImage::new(200, 260);
    let (bx, by) = (100.0, 230.0);
    let dir = -PI / 2.0 + s.slant;
    let tip = (bx + 190.0 * dir.cos(), by + 190.0 * dir.sin());
    stroke(&mut img, &[(bx, by), tip], s.r);
    head(&mut img, tip, dir, s.head, s.r, s.detached);
    img
}

fn forward_right(s: &Style) -> GrayImage {
    let mut img = GrayImage::new(240, 240);
    let (r0, cx) = (90.0, 200.0);
    // Shaft up from the bottom, then a quarter arc turning right around (cx, cy - ...).
    let mut pts = vec![(cx - r0, 225.0)];
    let centre = (cx, 130.0);
    for i in 0..=30 {
        let a = PI + (i as f32 / 30.0) * (PI / 2.0) * (1.0 + s.slant * 0.5);
        pts.push((centre.0 + r0 * a.cos(), centre.1 + r0 * a.sin()));
    }
    stroke(&mut img, &pts, s.r);
    let n = pts.len();
    let (a, b) = (pts[n - 2], pts[n - 1]);
    head(
        &mut img,
        b,
        (b.1 - a.1).atan2(b.0 - a.0),
        s.head,
        s.r,
        s.detached,
    );
    img
}

fn rotate(s: &Style, rng: &mut Lcg, clockwise: bool) -> GrayImage {
    let mut img = GrayImage::new(240, 240);
    let (rx, ry) = (rng.range(70.0, 90.0), rng.range(60.0, 90.0));
    let start = rng.range(0.0, 2.0 * PI);
    let span = rng.range(270.0, 330.0).to_radians();
    // In image coordinates (y down) increasing angle is clockwise on screen.
    let sign = if clockwise { 1.0 } else { -1.0 };
    let pts: Vec<(f32, f32)> = (0..=60)
        .map(|i| {
            let a = start + sign * span * i as f32 / 60.0;
            (120.0 + rx * a.cos(), 120.0 + ry * a.sin())
        })
        .collect();
    stroke(&mut img, &pts, s.r);
    let (a, b) = (pts[59], pts[60]);
    head(
        &mut img,
        b,
        (b.1 - a.1).atan2(b.0 - a.0),
        s.head * 0.8,
        s.r,
        s.detached,
    );
    img
}

fn sample(class: Symbol, rng: &mut Lcg) -> GrayImage {
    let s = style(rng);
    match class {
        Symbol::Up => up(&s),
        Symbol::Down => imageops::flip_vertical(&up(&s)),
        Symbol::ForwardRight => forward_right(&s),
        Symbol::ForwardLeft => imageops::flip_horizontal(&forward_right(&s)),
        Symbol::RotateRight => rotate(&s, rng, true),
        Symbol::RotateLeft => rotate(&s, rng, false),
    }
}

fn index_of(name: &str) -> usize {
    feature_names()
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no feature {name}"))
}

fn vector(img: &GrayImage, c: &ClassCentroids) -> Vec<f64> {
    feature_vector(&describe(img).unwrap(), c)
}

/// The Euclidean distance between two feature vectors.
fn distance(x: &[f64], y: &[f64]) -> f64 {
    x.iter()
        .zip(y)
        .map(|(p, q)| (p - q).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn names_and_length_agree() {
    let names = feature_names();
    assert_eq!(names.len(), FEATURE_COUNT);
    let mut sorted = names.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), FEATURE_COUNT, "duplicate names");
    for n in [
        "fourier_mag_p3",
        "hellinger_x_up",
        "circularity",
        "hu7",
        "grid_r0_c0",
    ] {
        index_of(n);
    }
}

#[test]
fn edge_cases_never_panic() {
    assert_eq!(
        describe(&GrayImage::new(0, 0)).unwrap_err(),
        FeatureError::Empty
    );
    assert_eq!(
        describe(&GrayImage::new(20, 20)).unwrap_err(),
        FeatureError::Empty
    );
    let c = ClassCentroids::fit(std::iter::empty());
    let cases = [
        GrayImage::from_pixel(1, 1, Luma([255])),
        GrayImage::from_pixel(1, 57, Luma([255])),
        GrayImage::from_pixel(91, 1, Luma([200])),
        GrayImage::from_pixel(40, 30, Luma([255])),
        GrayImage::from_fn(17, 13, |x, y| {
            Luma([if (x + y) % 2 == 0 { 255 } else { 0 }])
        }),
        GrayImage::from_fn(50, 50, |x, y| {
            Luma([if x == 3 && y == 40 || x == 45 && y == 2 {
                255
            } else {
                0
            }])
        }),
    ];
    for img in &cases {
        let v = vector(img, &c);
        assert_eq!(v.len(), FEATURE_COUNT);
        assert!(v.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn huge_mask_is_bounded() {
    let mut img = GrayImage::new(3000, 3000);
    stroke(
        &mut img,
        &[(100.0, 2900.0), (1500.0, 100.0), (2900.0, 2900.0)],
        20.0,
    );
    let t = std::time::Instant::now();
    let v = vector(&img, &ClassCentroids::fit(std::iter::empty()));
    assert!(v.iter().all(|x| x.is_finite()));
    assert!(t.elapsed().as_secs_f64() < 3.0, "{:?}", t.elapsed());
    let full = GrayImage::from_pixel(3000, 3000, Luma([255]));
    assert!(describe(&full).is_ok());
}

#[test]
fn scale_changes_little() {
    let mut rng = Lcg(7);
    let s = style(&mut rng);
    let big = rotate(&s, &mut Lcg(3), true);
    let small = imageops::resize(&big, 80, 80, imageops::FilterType::Triangle);
    let c = ClassCentroids::fit(std::iter::empty());
    let (a, b) = (vector(&big, &c), vector(&small, &c));
    let m = vector(&imageops::flip_horizontal(&big), &c);
    assert!(
        distance(&a, &b) < 0.5 * distance(&a, &m),
        "scale {} mirror {}",
        distance(&a, &b),
        distance(&a, &m)
    );
}

#[test]
fn dilating_by_two_pixels_changes_features_little() {
    let c = ClassCentroids::fit(std::iter::empty());
    let mut rng = Lcg(11);
    for class in Symbol::ALL {
        let img = sample(class, &mut rng);
        let fat = imageproc::morphology::dilate(&img, imageproc::distance_transform::Norm::L2, 2);
        let (a, b) = (vector(&img, &c), vector(&fat, &c));
        // The confusable partner: the half turn of ↑/↓, the mirror image of the others.
        let partner = match class {
            Symbol::Up | Symbol::Down => imageops::rotate180(&img),
            _ => imageops::flip_horizontal(&img),
        };
        // The thicker glyph stays nearer its own class than its partner's: in raw feature
        // space a 2 px dilation does move ↓ by more than the (small) distance between ↓ and
        // its half turn (0.92 vs 0.73, measured), so the check is on which side it lands.
        let p = vector(&partner, &c);
        assert!(
            distance(&b, &a) < distance(&b, &p),
            "{class}: dilated glyph {} from itself, {} from its partner",
            distance(&b, &a),
            distance(&b, &p)
        );
        let circ = index_of("circularity");
        assert!(
            (a[circ] - b[circ]).abs() < 0.1,
            "{class}: circularity {} vs {}",
            a[circ],
            b[circ]
        );
    }
}

#[test]
fn half_turn_and_mirror_flip_the_direction_features() {
    let c = ClassCentroids::fit(std::iter::empty());
    let s = Style {
        r: 3.0,
        slant: 0.0,
        head: 35.0,
        detached: false,
    };
    let a = vector(&up(&s), &c);
    let down = vector(&imageops::flip_vertical(&up(&s)), &c);
    // Skewness along y and the centroid offset change sign; the head moves from top to bottom.
    for n in ["eta03", "centroid_y", "circle_offset_y"] {
        let i = index_of(n);
        assert!(
            a[i] * down[i] < 0.0 && a[i].abs() > 1e-3,
            "{n}: {} vs {}",
            a[i],
            down[i]
        );
    }
    // The head puts more ink in the top quarter of ↑ and the bottom quarter of ↓.
    let quarter = |v: &[f64], bins: std::ops::Range<usize>| -> f64 {
        bins.map(|k| v[index_of(&format!("hist_y_{k}"))]).sum()
    };
    assert!(
        quarter(&a, 0..4) > quarter(&a, 12..16) && quarter(&down, 0..4) < quarter(&down, 12..16)
    );
    // Orientation-bearing Fourier products turn with the glyph: a half turn negates them.
    let o = index_of("fourier_orient_im1");
    assert!(
        a[o].abs() > 0.02 && a[o] * down[o] < 0.0,
        "{} vs {}",
        a[o],
        down[o]
    );

    // Mirror of a rotation arrow: the chirality features change sign.
    let rr = rotate(&s, &mut Lcg(5), true);
    let (x, m) = (vector(&rr, &c), vector(&imageops::flip_horizontal(&rr), &c));
    let chiral: Vec<usize> = feature_names()
        .iter()
        .enumerate()
        .filter(|(_, n)| n.contains("chiral") && n.contains("im") || *n == "hu7")
        .map(|(i, _)| i)
        .collect();
    let mut flipped = 0;
    for &i in &chiral {
        if x[i].abs() > 1e-3 && x[i] * m[i] < 0.0 {
            flipped += 1;
        }
    }
    assert!(
        flipped * 10 >= chiral.len() * 8,
        "only {flipped} of {} chirality features flip",
        chiral.len()
    );
}

/// Nearest class mean on z-scored features, trained and tested on independent samples.
fn nearest_centroid_accuracy(
    classes: &[Symbol],
    features: &dyn Fn(&str) -> bool,
    seed: u64,
) -> f64 {
    let names = feature_names();
    let keep: Vec<usize> = (0..names.len()).filter(|&i| features(&names[i])).collect();
    let mut rng = Lcg(seed);
    let mut make = |n: usize| -> Vec<(Symbol, GrayImage)> {
        (0..n)
            .flat_map(|_| classes.iter().map(|&c| (c, c)))
            .map(|(c, _)| (c, sample(c, &mut rng)))
            .collect()
    };
    let train = make(24);
    let test = make(24);
    let train_f: Vec<_> = train
        .iter()
        .map(|(c, img)| (*c, describe(img).unwrap()))
        .collect();
    let centroids = ClassCentroids::fit(train_f.iter().map(|(c, f)| (&f.histograms, *c)));
    let project = |f: &hpl_features::GlyphFeatures| -> Vec<f64> {
        let v = feature_vector(f, &centroids);
        keep.iter().map(|&i| v[i]).collect()
    };
    let xs: Vec<(Symbol, Vec<f64>)> = train_f.iter().map(|(c, f)| (*c, project(f))).collect();
    let dim = keep.len();
    let mean: Vec<f64> = (0..dim)
        .map(|j| xs.iter().map(|x| x.1[j]).sum::<f64>() / xs.len() as f64)
        .collect();
    let sd: Vec<f64> = (0..dim)
        .map(|j| {
            (xs.iter().map(|x| (x.1[j] - mean[j]).powi(2)).sum::<f64>() / xs.len() as f64)
                .sqrt()
                .max(1e-6)
        })
        .collect();
    let z = |v: &[f64]| -> Vec<f64> { (0..dim).map(|j| (v[j] - mean[j]) / sd[j]).collect() };
    let class_means: Vec<(Symbol, Vec<f64>)> = classes
        .iter()
        .map(|&c| {
            let rows: Vec<Vec<f64>> = xs.iter().filter(|x| x.0 == c).map(|x| z(&x.1)).collect();
            (
                c,
                (0..dim)
                    .map(|j| rows.iter().map(|r| r[j]).sum::<f64>() / rows.len() as f64)
                    .collect(),
            )
        })
        .collect();
    let mut correct = 0;
    for (c, img) in &test {
        let v = z(&project(&describe(img).unwrap()));
        let best = class_means
            .iter()
            .min_by(|a, b| {
                let da: f64 = a.1.iter().zip(&v).map(|(p, q)| (p - q).powi(2)).sum();
                let db: f64 = b.1.iter().zip(&v).map(|(p, q)| (p - q).powi(2)).sum();
                da.partial_cmp(&db).unwrap()
            })
            .unwrap();
        if best.0 == *c {
            correct += 1;
        }
    }
    correct as f64 / test.len() as f64
}

#[test]
fn rotate_right_and_left_are_separated_by_chirality_alone() {
    // Rotation-invariant, mirror-chiral features only: the start angle is random.
    let acc = nearest_centroid_accuracy(
        &[Symbol::RotateRight, Symbol::RotateLeft],
        &|n| n.contains("chiral") && n.contains("im") || n == "hu7",
        1,
    );
    assert!(acc >= 0.9, "chirality-only accuracy {acc}");
}

#[test]
fn straight_and_arc_arrows_are_separated_by_the_full_vector() {
    // Nearest centroid weighs all dimensions equally, so for ↻/↺ (whose rotation-dependent
    // features are pure noise under a random start angle) it is no test of the vector; those are
    // covered by the chirality-only test above. A trained classifier weighs features.
    let classes = [
        Symbol::Up,
        Symbol::Down,
        Symbol::ForwardRight,
        Symbol::ForwardLeft,
    ];
    let acc = nearest_centroid_accuracy(&classes, &|_| true, 2);
    assert!(acc >= 0.9, "accuracy {acc}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_masks_give_finite_fixed_length_vectors(
        bits in proptest::collection::vec(any::<bool>(), 1..400),
        w in 1u32..30,
    ) {
        let h = (bits.len() as u32).div_ceil(w);
        let img = GrayImage::from_fn(w, h, |x, y| {
            let i = (y * w + x) as usize;
            Luma([if bits.get(i).copied().unwrap_or(false) { 255 } else { 0 }])
        });
        match describe(&img) {
            Err(FeatureError::Empty) => prop_assert!(!bits.iter().any(|&b| b)),
            Err(e) => prop_assert!(false, "unexpected {e}"),
            Ok(f) => {
                let hist_sum: f64 = f.histograms.x.iter().sum();
                prop_assert!((hist_sum - 1.0).abs() < 1e-9);
                let c = ClassCentroids::fit([(&f.histograms, Symbol::Up)]);
                let v = feature_vector(&f, &c);
                prop_assert_eq!(v.len(), FEATURE_COUNT);
                prop_assert!(v.iter().all(|x| x.is_finite()));
            }
        }
    }
}
