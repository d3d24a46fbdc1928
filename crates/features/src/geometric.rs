//! Geometric shape features: circularity, convexity, inertia, rotated rectangle, enclosing
//! circle, moments, Hu invariants, topology — and the direction-bearing ones.
//!
//! All are measured on the redrawn glyph (thickness-normalised, see [`crate::normalise`]); the
//! area/perimeter ones use its joined outer contour, i.e. the glyph "filled in" (the area inside
//! a ↻ loop counts), which is what circularity and convexity are about. Choices:
//!
//! * **Perimeter**: the pixel contour is first simplified (Douglas–Peucker, ε = 1 px, see
//!   [`simplify_closed`]): an 8-connected chain overestimates the length of curves by ~5 %, which
//!   would put a disc's circularity near 0.9 instead of 1. The polygon area is taken from the
//!   same polygon, so a square gives exactly π/4.
//! * **Convexity**: `solidity` = filled area / hull area, `ink_solidity` = ink pixels / hull area
//!   (grown by half a pixel), `hull_perimeter_ratio` = hull perimeter / contour perimeter.
//! * **Inertia**: eigenvalue ratio λmin/λmax of the second central moments and the principal-axis
//!   angle as `cos 2θ, sin 2θ` (continuous, no wrap-around at ±90°).
//! * **Rotated rectangle** (`imageproc::geometry::min_area_rect`): short/long side ratio, the long
//!   side's angle as `cos 2α, sin 2α`, filled area / rectangle area.
//! * **Minimum enclosing circle** (Welzl-style incremental algorithm on the hull,
//!   [`min_enclosing_circle`]): filled area / circle area, and the ink centroid's offset from the
//!   circle centre in radii — a direction vector (the head of an arrow pulls the centroid).
//! * **Bounding box**: aspect ratio `w / (w + h)` of the input ink (before any resampling, in
//!   `(0, 1)`), fill ratio, centroid offset in the box (`−0.5..0.5`, direction-bearing).
//! * **Topology**: components, holes (inner borders enclosing ≥ 4 canvas px²), Euler number, and
//!   the skeleton's end points and junctions (crossing number 1 resp. ≥ 3), all capped and
//!   divided by their cap (5, 5, 4, 10, 10) so that one spurious skeleton spur does not outweigh
//!   the continuous features in distance-based classifiers.
//! * **Moments** ([`crate::moments`]): normalised central moments `eta_pq` for `2 ≤ p+q ≤ 3` —
//!   the third-order ones (skewness) change sign under mirroring or a half turn and carry
//!   direction; Hu's 7 invariants compressed as `sign(h)·|h|^{1/d}` (d = polynomial degree) with
//!   Hu7's sign kept; and the real and imaginary parts of three complex-moment invariants whose
//!   imaginary parts flip sign under mirroring (`moments::chiral_invariants`).

use crate::moments::{Moments, chiral_invariants};
use crate::normalise::{Canonical, crossing_number, finite, perimeter, signed_area, signed_root};
use imageproc::contours::{BorderType, find_contours};
use imageproc::geometry::{convex_hull, min_area_rect};
use imageproc::point::Point;

/// Names of the geometric features, in the order `features` returns them.
pub const NAMES: [&str; 43] = [
    "circularity",
    "solidity",
    "ink_solidity",
    "hull_perimeter_ratio",
    "inertia_ratio",
    "orientation_cos2",
    "orientation_sin2",
    "rect_side_ratio",
    "rect_angle_cos2",
    "rect_angle_sin2",
    "rect_fill",
    "circle_fill",
    "circle_offset_x",
    "circle_offset_y",
    "aspect_ratio",
    "fill_ratio",
    "centroid_x",
    "centroid_y",
    "components",
    "holes",
    "euler_number",
    "skeleton_ends",
    "skeleton_junctions",
    "eta20",
    "eta11",
    "eta02",
    "eta30",
    "eta21",
    "eta12",
    "eta03",
    "hu1",
    "hu2",
    "hu3",
    "hu4",
    "hu5",
    "hu6",
    "hu7",
    "chiral_c20c12_re",
    "chiral_c20c12_im",
    "chiral_c30c12_re",
    "chiral_c30c12_im",
    "chiral_c31c12_re",
    "chiral_c31c12_im",
];

/// Number of geometric features.
pub const GEOMETRIC_LEN: usize = NAMES.len();

/// A circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre x.
    pub cx: f64,
    /// Centre y.
    pub cy: f64,
    /// Radius.
    pub r: f64,
}

impl Circle {
    fn contains(&self, p: (f64, f64)) -> bool {
        ((p.0 - self.cx).powi(2) + (p.1 - self.cy).powi(2)).sqrt() <= self.r * (1.0 + 1e-12) + 1e-9
    }

    fn two(a: (f64, f64), b: (f64, f64)) -> Circle {
        let (cx, cy) = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
        Circle {
            cx,
            cy,
            r: ((a.0 - cx).powi(2) + (a.1 - cy).powi(2)).sqrt(),
        }
    }

    /// Circumcircle; for (nearly) collinear points the circle on the farthest pair.
    fn three(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> Circle {
        let (bx, by, cx, cy) = (b.0 - a.0, b.1 - a.1, c.0 - a.0, c.1 - a.1);
        let d = 2.0 * (bx * cy - by * cx);
        let scale = (bx * bx + by * by).max(cx * cx + cy * cy);
        if d.abs() <= 1e-12 * scale.max(1e-300) {
            let cands = [Circle::two(a, b), Circle::two(a, c), Circle::two(b, c)];
            return cands
                .into_iter()
                .fold(cands[0], |m, k| if k.r > m.r { k } else { m });
        }
        let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
        let ux = (cy * b2 - by * c2) / d;
        let uy = (bx * c2 - cx * b2) / d;
        Circle {
            cx: a.0 + ux,
            cy: a.1 + uy,
            r: (ux * ux + uy * uy).sqrt(),
        }
    }
}

/// Smallest circle enclosing all points (incremental Welzl algorithm; exact, `O(n)` expected for
/// points in random order, `O(n³)` worst case — callers pass hull vertices, a few dozen).
/// `None` for no points.
pub fn min_enclosing_circle(points: &[(f64, f64)]) -> Option<Circle> {
    let p = points;
    let mut c = Circle {
        cx: p.first()?.0,
        cy: p.first()?.1,
        r: 0.0,
    };
    for i in 1..p.len() {
        if c.contains(p[i]) {
            continue;
        }
        c = Circle {
            cx: p[i].0,
            cy: p[i].1,
            r: 0.0,
        };
        for j in 0..i {
            if c.contains(p[j]) {
                continue;
            }
            c = Circle::two(p[i], p[j]);
            for k in 0..j {
                if !c.contains(p[k]) {
                    c = Circle::three(p[i], p[j], p[k]);
                }
            }
        }
    }
    Some(c)
}

/// Douglas–Peucker simplification of a closed curve with tolerance `eps`.
pub fn simplify_closed(pts: &[(f64, f64)], eps: f64) -> Vec<(f64, f64)> {
    if pts.len() < 4 {
        return pts.to_vec();
    }
    // Split at the point farthest from the first one, simplify both open halves.
    let far = (1..pts.len())
        .max_by(|&a, &b| {
            let da = (pts[a].0 - pts[0].0).powi(2) + (pts[a].1 - pts[0].1).powi(2);
            let db = (pts[b].0 - pts[0].0).powi(2) + (pts[b].1 - pts[0].1).powi(2);
            da.partial_cmp(&db).unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(1);
    let mut first = simplify_open(&pts[..=far], eps);
    let mut second: Vec<(f64, f64)> = pts[far..].to_vec();
    second.push(pts[0]);
    let second = simplify_open(&second, eps);
    first.pop();
    first.extend_from_slice(&second[..second.len() - 1]);
    first
}

fn simplify_open(pts: &[(f64, f64)], eps: f64) -> Vec<(f64, f64)> {
    if pts.len() < 3 {
        return pts.to_vec();
    }
    let (a, b) = (pts[0], pts[pts.len() - 1]);
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = (dx * dx + dy * dy).sqrt();
    let dist = |p: (f64, f64)| {
        if len < 1e-12 {
            ((p.0 - a.0).powi(2) + (p.1 - a.1).powi(2)).sqrt()
        } else {
            ((p.0 - a.0) * dy - (p.1 - a.1) * dx).abs() / len
        }
    };
    let (mut idx, mut dmax) = (0, 0.0);
    for (i, &p) in pts.iter().enumerate().take(pts.len() - 1).skip(1) {
        let d = dist(p);
        if d > dmax {
            idx = i;
            dmax = d;
        }
    }
    if dmax > eps {
        let mut left = simplify_open(&pts[..=idx], eps);
        let right = simplify_open(&pts[idx..], eps);
        left.pop();
        left.extend(right);
        left
    } else {
        vec![a, b]
    }
}

/// Circularity `4π·A / P²` of a closed contour (1 for a disc, π/4 for a square), measured on its
/// Douglas–Peucker simplification; 0 for degenerate contours.
pub fn circularity(contour: &[(f64, f64)]) -> f64 {
    let poly = simplify_closed(contour, 1.0);
    let (a, p) = (signed_area(&poly).abs(), perimeter(&poly));
    if p <= 0.0 {
        return 0.0;
    }
    finite(4.0 * std::f64::consts::PI * a / (p * p)).min(1.5)
}

/// Convex hull of points as `f64` pairs.
fn hull(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let ip: Vec<Point<i64>> = points
        .iter()
        .map(|&(x, y)| Point::new(x.round() as i64, y.round() as i64))
        .collect();
    convex_hull(ip)
        .into_iter()
        .map(|p| (p.x as f64, p.y as f64))
        .collect()
}

/// The geometric features (see the module docs) of a normalised glyph whose joined outer contour
/// is `contour`.
pub(crate) fn features(g: &Canonical, contour: &[(f64, f64)]) -> Vec<f64> {
    let glyph = &g.redrawn;
    let pixels = glyph.pixels();
    let ink = pixels.len() as f64;
    let m = Moments::from_pixels(pixels.iter().map(|&(x, y)| (x as f64, y as f64)));
    let mut out = Vec::with_capacity(GEOMETRIC_LEN);

    // Contour, hull.
    let poly = simplify_closed(contour, 1.0);
    let filled = signed_area(&poly).abs().max(ink.min(1.0));
    let per = perimeter(&poly);
    let ink_f: Vec<(f64, f64)> = pixels.iter().map(|&(x, y)| (x as f64, y as f64)).collect();
    let hull_pts = hull(if contour.len() >= 3 { contour } else { &ink_f });
    let hull_area = signed_area(&hull_pts).abs();
    let hull_per = perimeter(&hull_pts);
    out.push(circularity(contour));
    out.push(ratio(filled, hull_area, 1.0).min(1.0));
    out.push(ratio(ink, hull_area + hull_per / 2.0 + 1.0, 1.0).min(1.0));
    out.push(ratio(hull_per, per, 1.0).min(1.5));

    // Inertia.
    let (mu20, mu02, mu11) = (m.mu[2][0], m.mu[0][2], m.mu[1][1]);
    let tr = mu20 + mu02;
    let disc = ((mu20 - mu02).powi(2) + 4.0 * mu11 * mu11).sqrt();
    let (l1, l2) = ((tr + disc) / 2.0, (tr - disc) / 2.0);
    out.push(ratio(l2.max(0.0), l1, 1.0));
    let theta2 = (2.0 * mu11).atan2(mu20 - mu02);
    let strength = ratio(disc, tr, 0.0); // 0 for isotropic shapes, where the angle is noise
    out.push(finite(theta2.cos() * strength));
    out.push(finite(theta2.sin() * strength));

    // Rotated rectangle.
    let hp: Vec<Point<i32>> = hull_pts
        .iter()
        .map(|&(x, y)| Point::new(x as i32, y as i32))
        .collect();
    if hp.is_empty() {
        out.extend([1.0, 0.0, 0.0, 1.0]);
    } else {
        let r = min_area_rect(&hp);
        let side = |a: Point<i32>, b: Point<i32>| {
            (((a.x - b.x).pow(2) + (a.y - b.y).pow(2)) as f64).sqrt()
        };
        let (s1, s2) = (side(r[0], r[1]), side(r[1], r[2]));
        let (long, short, (a, b)) = if s1 >= s2 {
            (s1, s2, (r[0], r[1]))
        } else {
            (s2, s1, (r[1], r[2]))
        };
        out.push(ratio(short + 1.0, long + 1.0, 1.0));
        let ang = 2.0 * ((b.y - a.y) as f64).atan2((b.x - a.x) as f64);
        let elong = 1.0 - ratio(short + 1.0, long + 1.0, 1.0);
        out.push(finite(ang.cos() * elong));
        out.push(finite(ang.sin() * elong));
        out.push(ratio(filled, (long + 1.0) * (short + 1.0), 1.0).min(1.0));
    }

    // Enclosing circle.
    match min_enclosing_circle(if hull_pts.is_empty() {
        &ink_f
    } else {
        &hull_pts
    }) {
        Some(c) => {
            let r = c.r + 0.5;
            out.push(ratio(filled, std::f64::consts::PI * r * r, 1.0).min(1.0));
            out.push(finite((m.cx - c.cx) / r));
            out.push(finite((m.cy - c.cy) / r));
        }
        None => out.extend([1.0, 0.0, 0.0]),
    }

    // Bounding box.
    out.push(ratio(g.crop_w as f64, (g.crop_w + g.crop_h) as f64, 0.5));
    let (bx0, by0, bx1, by1) = glyph.bbox().unwrap_or((0, 0, 1, 1));
    let (bw, bh) = ((bx1 - bx0) as f64, (by1 - by0) as f64);
    out.push(ratio(ink, bw * bh, 1.0));
    out.push(finite((m.cx + 0.5 - bx0 as f64) / bw - 0.5));
    out.push(finite((m.cy + 0.5 - by0 as f64) / bh - 0.5));

    // Topology.
    let components = glyph
        .components()
        .iter()
        .filter(|c| c.len() >= 4)
        .count()
        .max(1);
    let holes = find_contours::<i32>(&glyph.to_gray())
        .iter()
        .filter(|c| c.border_type == BorderType::Hole)
        .filter(|c| {
            let pts: Vec<(f64, f64)> = c.points.iter().map(|p| (p.x as f64, p.y as f64)).collect();
            signed_area(&pts).abs() >= 4.0
        })
        .count();
    // Counts are scaled to [0, 1] (resp. [-1, 1]) so that one spurious skeleton branch does not
    // outweigh the continuous features in distance-based classifiers.
    out.push(components.min(5) as f64 / 5.0);
    out.push(holes.min(5) as f64 / 5.0);
    out.push((components as f64 - holes as f64).clamp(-4.0, 4.0) / 4.0);
    let (mut ends, mut junctions) = (0usize, 0usize);
    for (x, y) in g.skeleton.pixels() {
        match crossing_number(&g.skeleton.neighbours(x as i64, y as i64)) {
            1 => ends += 1,
            n if n >= 3 => junctions += 1,
            _ => {}
        }
    }
    out.push(ends.min(10) as f64 / 10.0);
    out.push(junctions.min(10) as f64 / 10.0);

    // Moments.
    for (p, q) in [(2, 0), (1, 1), (0, 2), (3, 0), (2, 1), (1, 2), (0, 3)] {
        out.push(finite(m.eta(p, q)));
    }
    let hu = m.hu();
    for (h, d) in hu.iter().zip([1, 2, 2, 2, 4, 3, 4]) {
        out.push(signed_root(*h, d));
    }
    for (re, im) in chiral_invariants(&m) {
        out.push(finite(re));
        out.push(finite(im));
    }
    debug_assert_eq!(out.len(), GEOMETRIC_LEN);
    out.into_iter().map(finite).collect()
}

/// `a / b`, or `default` when `b` is not positive or the result is not finite.
fn ratio(a: f64, b: f64, default: f64) -> f64 {
    if b > 0.0 {
        let v = a / b;
        if v.is_finite() { v } else { default }
    } else {
        default
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::normalise::{Bitmap, outer_contour};
    use image::{GrayImage, Luma};
    use proptest::prelude::*;

    fn bitmap(img: &GrayImage) -> Bitmap {
        let mut b = Bitmap::new(img.width() as usize, img.height() as usize);
        for (x, y, p) in img.enumerate_pixels() {
            b.set(x as usize, y as usize, p[0] > 127);
        }
        b
    }

    #[test]
    fn circularity_of_disc_and_square() {
        let mut disc = GrayImage::new(100, 100);
        imageproc::drawing::draw_filled_circle_mut(&mut disc, (50, 50), 35, Luma([255]));
        let c = circularity(&outer_contour(&bitmap(&disc)));
        assert!((c - 1.0).abs() < 0.1, "disc {c}");
        let mut sq = GrayImage::new(100, 100);
        imageproc::drawing::draw_filled_rect_mut(
            &mut sq,
            imageproc::rect::Rect::at(20, 20).of_size(50, 50),
            Luma([255]),
        );
        let s = circularity(&outer_contour(&bitmap(&sq)));
        assert!((s - std::f64::consts::FRAC_PI_4).abs() < 0.05, "square {s}");
        // A thin bar is far from round.
        let mut bar = GrayImage::new(100, 100);
        imageproc::drawing::draw_filled_rect_mut(
            &mut bar,
            imageproc::rect::Rect::at(10, 45).of_size(80, 6),
            Luma([255]),
        );
        assert!(circularity(&outer_contour(&bitmap(&bar))) < 0.3);
    }

    #[test]
    fn enclosing_circle_of_known_sets() {
        assert!(min_enclosing_circle(&[]).is_none());
        let c = min_enclosing_circle(&[(3.0, 4.0)]).unwrap();
        assert_eq!((c.cx, c.cy, c.r), (3.0, 4.0, 0.0));
        let c = min_enclosing_circle(&[(0.0, 0.0), (4.0, 0.0)]).unwrap();
        assert!((c.cx - 2.0).abs() < 1e-12 && c.cy.abs() < 1e-12 && (c.r - 2.0).abs() < 1e-12);
        // Square corners plus inner points: centre, half-diagonal radius.
        let c = min_enclosing_circle(&[
            (0.0, 0.0),
            (1.0, 1.0),
            (2.0, 0.0),
            (0.5, 1.5),
            (2.0, 2.0),
            (0.0, 2.0),
        ])
        .unwrap();
        assert!(
            (c.cx - 1.0).abs() < 1e-9
                && (c.cy - 1.0).abs() < 1e-9
                && (c.r - 2f64.sqrt()).abs() < 1e-9
        );
        // Equilateral triangle: circumradius side/√3.
        let c = min_enclosing_circle(&[(0.0, 0.0), (6.0, 0.0), (3.0, 27f64.sqrt())]).unwrap();
        assert!((c.r - 6.0 / 3f64.sqrt()).abs() < 1e-9);
        // Obtuse triangle: the longest side is a diameter.
        let c = min_enclosing_circle(&[(0.0, 0.0), (10.0, 0.0), (5.0, 1.0)]).unwrap();
        assert!((c.r - 5.0).abs() < 1e-9 && (c.cx - 5.0).abs() < 1e-9);
        // Collinear points.
        let c = min_enclosing_circle(&[(0.0, 0.0), (1.0, 1.0), (3.0, 3.0), (2.0, 2.0)]).unwrap();
        assert!((c.r - 18f64.sqrt() / 2.0).abs() < 1e-9);
    }

    fn brute_force_circle(p: &[(f64, f64)]) -> f64 {
        let mut best = f64::INFINITY;
        let covers = |c: &Circle| p.iter().all(|&q| c.contains(q));
        for i in 0..p.len() {
            for j in i..p.len() {
                let c = Circle::two(p[i], p[j]);
                if covers(&c) {
                    best = best.min(c.r);
                }
                for k in j + 1..p.len() {
                    let c = Circle::three(p[i], p[j], p[k]);
                    if covers(&c) {
                        best = best.min(c.r);
                    }
                }
            }
        }
        best
    }

    proptest! {
        #[test]
        fn enclosing_circle_matches_brute_force(pts in proptest::collection::vec((-50i32..50, -50i32..50), 1..12)) {
            let p: Vec<(f64, f64)> = pts.iter().map(|&(x, y)| (x as f64, y as f64)).collect();
            let c = min_enclosing_circle(&p).unwrap();
            for &q in &p {
                prop_assert!(((q.0 - c.cx).powi(2) + (q.1 - c.cy).powi(2)).sqrt() <= c.r + 1e-6);
            }
            let b = brute_force_circle(&p);
            prop_assert!((c.r - b).abs() <= 1e-6 * (1.0 + b), "{} vs {}", c.r, b);
        }
    }

    #[test]
    fn simplification_keeps_square_corners() {
        let mut pts = Vec::new();
        for i in 0..10 {
            pts.push((i as f64, 0.0));
        }
        for i in 0..10 {
            pts.push((10.0, i as f64));
        }
        for i in 0..10 {
            pts.push((10.0 - i as f64, 10.0));
        }
        for i in 0..10 {
            pts.push((0.0, 10.0 - i as f64));
        }
        let s = simplify_closed(&pts, 1.0);
        assert_eq!(s.len(), 4);
        assert!((signed_area(&s).abs() - 100.0).abs() < 1e-9);
    }
}
