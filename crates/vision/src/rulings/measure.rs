//! Measures along a line `y·c − x·s = rho` of a binary plane: which columns meet ink, how much
//! of the line is covered, where to start walking it, and the ink run across it at a pixel.

use super::Line;
use crate::plane::Plane;

/// Largest gap bridged when measuring a line's covered length. Wider gaps would join dashed
/// grid lines, but also join a row of aligned arrow strokes into a false line that cuts them.
const MAX_GAP: usize = 20;

/// Ink along the line: the number of columns where ink lies within ±1 px of it, in the best
/// stretch whose gaps are at most [`MAX_GAP`] px (faint rulings binarise with holes; a column
/// of aligned arrow shafts has gaps of a row spacing). Columns are counted, not the stretch's
/// extent: on squared paper a line at *any* angle meets a crossing grid line every few
/// millimetres, so its extent spans the sheet while only a tenth of its columns hold ink, and
/// such phantom lines would cut through the arrows.
pub(super) fn covered_length(ink: &Plane<u8>, line: Line) -> usize {
    let (mut best, mut hits, mut last) = (0usize, 0usize, None::<usize>);
    for_each_column(ink, line, |x, hit| {
        if hit {
            hits = match last {
                Some(l) if x - l <= MAX_GAP => hits + 1,
                _ => 1,
            };
            best = best.max(hits);
            last = Some(x);
        }
    });
    best
}

/// An x where the line is covered by ink (the start of walking it): the middle of the covered
/// columns.
pub(super) fn best_anchor(ink: &Plane<u8>, line: Line) -> usize {
    let mut hits: Vec<usize> = Vec::new();
    for_each_column(ink, line, |x, hit| {
        if hit {
            hits.push(x);
        }
    });
    hits.get(hits.len() / 2).copied().unwrap_or(ink.width() / 2)
}

/// The columns of a walk along a line from `x_mid` to the picture's edge: `x_mid`, `x_mid + 1`,
/// … for `dir = 1`; `x_mid − 1`, `x_mid − 2`, … for `dir = −1` (nothing when `x_mid` is off the
/// picture).
pub(super) fn outwards(x_mid: usize, w: usize, dir: i64) -> impl Iterator<Item = usize> {
    let (right, left) = if x_mid <= w {
        (x_mid..w, 0..x_mid)
    } else {
        (0..0, 0..0)
    };
    let rightwards = if dir == 1 { right } else { 0..0 };
    let leftwards = if dir == 1 { 0..0 } else { left };
    rightwards.chain(leftwards.rev())
}

/// The thin vertical runs of ink in column `x` that start within ±3 px of the height `yf` (rows
/// `yc − 3 ..= yc + 3` inside the picture, `yc` being `yf` rounded as [`round_to_i64`] does),
/// top to bottom: their first and last rows. A run is thin when it spans fewer than
/// `max_thickness` rows past its first; a thicker one (a stroke along the column) is skipped.
///
/// A thin run ends on paper or on the picture's border, so clearing one does not change the
/// runs after it. There are at most four: each starts at least two rows below the one before.
pub(super) fn thin_runs_near(
    ink: &Plane<u8>,
    x: usize,
    yf: f32,
    max_thickness: usize,
) -> impl Iterator<Item = (usize, usize)> + '_ {
    let yc = round_to_i64(yf);
    let last = (yc + 3).min(ink.height() as i64 - 1);
    let mut y = (yc - 3).max(0);
    std::iter::from_fn(move || {
        while y <= last {
            let yu = y as usize;
            if ink[(x, yu)] == 0 {
                y += 1;
                continue;
            }
            let (top, bot) = run_extent(ink, x, yu, max_thickness);
            y = bot as i64 + 1;
            if bot - top < max_thickness {
                return Some((top, bot));
            }
        }
        None
    })
}

/// Vertical run of ink through `(x, y)`, explored up to `limit + 1` pixels each way: its top
/// and bottom rows.
fn run_extent(ink: &Plane<u8>, x: usize, y: usize, limit: usize) -> (usize, usize) {
    let h = ink.height();
    let mut top = y;
    while top > 0 && ink[(x, top - 1)] != 0 && y - top <= limit {
        top -= 1;
    }
    let mut bot = y;
    while bot + 1 < h && ink[(x, bot + 1)] != 0 && bot - top <= limit {
        bot += 1;
    }
    (top, bot)
}

/// Calls `visit(x, hit)` for each column `x` of the picture in order, `hit` saying whether ink
/// lies within ±1 px of the line there (rows `yc − 1 ..= yc + 1` inside the picture, `yc` the
/// line's height rounded as [`round_to_i64`] does).
///
/// The heights are worked out 64 columns at a time by [`line_heights`], in a loop that
/// vectorises (one by one, the division and the rounding are most of the time of measuring
/// lines).
pub(super) fn for_each_column(ink: &Plane<u8>, line: Line, mut visit: impl FnMut(usize, bool)) {
    let (w, h) = ink.dimensions();
    let px = ink.as_slice();
    let mut heights = [0i32; 64];
    for x0 in (0..w).step_by(64) {
        let heights = &mut heights[..64.min(w - x0)];
        line_heights(line, x0, h, heights);
        for (i, &yc) in heights.iter().enumerate() {
            let (x, yc) = (x0 + i, yc as i64);
            let hit = if yc >= 1 && yc + 1 < h as i64 {
                // All three rows inside (the usual case): one test of the three pixels.
                let at = (yc as usize - 1) * w + x;
                px[at] | px[at + w] | px[at + 2 * w] != 0
            } else {
                ((yc - 1).max(0)..=(yc + 1).min(h as i64 - 1)).any(|y| px[y as usize * w + x] != 0)
            };
            visit(x, hit);
        }
    }
}

/// The heights `round((rho + x · s) / c)` of a line at the columns `x0 ..` (one per slot of
/// `out`), rounded halves away from zero as [`round_to_i64`] does, for a picture `h` high.
/// Heights more than 4 px off the picture are given as 4 px off (their rows hold no ink
/// within ±1 px either way). Every step is a float operation that vectorises: the quotient is
/// the same float as `(rho + x as f32 * s) / c`; it is clamped, and then rounded through its
/// magnitude, with [`truncate_small`] and the fraction left (exact below 2²³). A NaN height
/// gives 0, as `round_to_i64` gives.
fn line_heights((s, c, rho): Line, x0: usize, h: usize, out: &mut [i32]) {
    let (lowest, highest) = (-4.0f32, h as f32 + 4.0);
    for (i, y) in out.iter_mut().enumerate() {
        let x = (x0 + i) as i32 as f32;
        let v = ((rho + x * s) / c).clamp(lowest, highest);
        let magnitude = v.abs();
        let whole = truncate_small(magnitude);
        let rounded = (whole + u32::from(magnitude - whole as f32 >= 0.5)) as i32;
        *y = if v < 0.0 { -rounded } else { rounded };
    }
}

/// `v.round() as i64` (halves away from zero) without the library call that `f32::round` is on
/// this target: truncated, then moved by one where the fraction is at least a half. Below 2²³
/// the fraction `v − trunc(v)` is exact, so the value is the same (a test checks it); larger
/// values, infinities and NaN go through `f32::round`.
#[inline(always)]
pub(super) fn round_to_i64(v: f32) -> i64 {
    if v.is_nan() || v.abs() >= 8_388_608.0 {
        return v.round() as i64;
    }
    let t = v as i64;
    let fraction = v - t as f32;
    t + i64::from(fraction >= 0.5) - i64::from(fraction <= -0.5)
}

/// `v as usize` for `0 ≤ v < 2²³`, in operations that vectorise (`as` saturates, one value
/// at a time): `v + 2²³` is `v` rounded to the nearest integer, shifted into the exponent's
/// range where the float's low bits are that integer; it is then moved down by one where the
/// rounding went up. Values outside the range give 0, which the Hough offsets never are (a
/// test compares it with `as`).
#[inline(always)]
pub(super) fn truncate_small(v: f32) -> u32 {
    const SHIFT: f32 = 8_388_608.0; // 2²³
    let shifted = v + SHIFT;
    let nearest = shifted.to_bits().wrapping_sub(SHIFT.to_bits());
    let rounded_up = u32::from(shifted - SHIFT > v);
    let inside = u32::from((0.0..SHIFT).contains(&v));
    nearest.wrapping_sub(rounded_up) * inside
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// [`round_to_i64`] is `round() as i64` on every `f32` near the halves and on a spread of
    /// all the others (infinities and NaN included).
    #[test]
    fn rounding_is_the_library_rounding() {
        let check = |v: f32| assert_eq!(round_to_i64(v), v.round() as i64, "{v}");
        for bits in (0..=u32::MAX).step_by(997) {
            check(f32::from_bits(bits));
        }
        for i in -70_000i32..70_000 {
            let half = i as f32 + 0.5;
            for v in [
                half,
                f32::from_bits(half.to_bits() - 1),
                f32::from_bits(half.to_bits() + 1),
            ] {
                check(v);
            }
            check(i as f32);
        }
        for v in [
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            8_388_608.0,
            -8_388_607.5,
            0.49999997,
        ] {
            check(v);
        }
    }

    /// [`truncate_small`] is `as usize` on every `f32` below 2²³ near the integers and on a
    /// spread of all the others; negative values and NaN give 0 as `as` does.
    #[test]
    fn small_truncation_is_the_cast() {
        let check = |v: f32| {
            let want = if (0.0..8_388_608.0).contains(&v) {
                v as usize
            } else {
                0
            };
            assert_eq!(truncate_small(v) as usize, want, "{v}");
        };
        for bits in (0..=u32::MAX).step_by(997) {
            check(f32::from_bits(bits));
        }
        for i in 0..70_000u32 {
            let v = i as f32;
            check(v);
            check(f32::from_bits(v.to_bits() + 1));
            if i > 0 {
                check(f32::from_bits(v.to_bits() - 1));
            }
            check(v + 0.5);
        }
        for v in [
            -0.0,
            -0.4,
            -1.0,
            f32::NAN,
            f32::NEG_INFINITY,
            8_388_607.5,
            8_388_607.0,
        ] {
            check(v);
        }
    }

    proptest! {
        /// A line's heights and column hits, 64 columns at a time, are those worked out column
        /// by column (`round_to_i64` of the quotient, then the rows within ±1 px inside the
        /// picture), for lines anywhere on, near and far off the picture.
        #[test]
        fn column_hits_match_the_column_by_column_test(
            w in 1usize..150, h in 1usize..30, density in 0u8..=255,
            data in proptest::collection::vec(any::<u8>(), 150 * 30),
            angle in -0.27f32..0.27, rho in -60.0f32..60.0,
        ) {
            let ink = Plane::from_vec(
                w,
                h,
                data[..w * h].iter().map(|&v| u8::from(v < density / 4)).collect(),
            );
            let line = (angle.sin(), angle.cos(), rho);
            let mut heights = vec![0i32; w];
            line_heights(line, 0, h, &mut heights);
            let mut hits = Vec::new();
            for_each_column(&ink, line, |x, hit| hits.push((x, hit)));
            prop_assert_eq!(hits.len(), w);
            for x in 0..w {
                let yc = round_to_i64((rho + x as f32 * line.0) / line.1);
                prop_assert_eq!(heights[x] as i64, yc.clamp(-4, h as i64 + 4), "x {}", x);
                let hit = ((yc - 1).max(0)..=(yc + 1).min(h as i64 - 1))
                    .any(|y| ink[(x, y as usize)] != 0);
                prop_assert_eq!(hits[x], (x, hit));
            }
        }
    }

    #[test]
    fn walks_go_outwards_from_the_middle_to_each_edge() {
        let walk = |x_mid, w, dir| outwards(x_mid, w, dir).collect::<Vec<usize>>();
        assert_eq!(walk(3, 5, 1), [3, 4]);
        assert_eq!(walk(3, 5, -1), [2, 1, 0]);
        assert!(walk(5, 5, 1).is_empty());
        assert_eq!(walk(5, 5, -1), [4, 3, 2, 1, 0]);
        assert!(walk(0, 5, -1).is_empty());
        assert!(walk(7, 5, 1).is_empty());
        assert!(walk(7, 5, -1).is_empty());
    }

    #[test]
    fn crossings_of_perpendicular_lines_do_not_cover_a_line() {
        // Squared paper: vertical lines 2 px wide every 18 px. A horizontal line through them
        // meets ink in 2 of every 18 columns; its covered length is that count, not the
        // 400 px its crossings span.
        let (w, h) = (400, 100);
        let mut ink = Plane::from_fn(w, h, |x, _| u8::from(x % 18 < 2));
        let len = covered_length(&ink, (0.0, 1.0, 50.0));
        assert_eq!(len, (0..w).filter(|x| x % 18 < 2).count());
        // A real ruling with holes (2 px missing every 10) counts its inked columns.
        for x in (0..w).filter(|x| x % 10 >= 2) {
            ink[(x, 20)] = 1;
        }
        assert_eq!(
            covered_length(&ink, (0.0, 1.0, 20.0)),
            (0..w).filter(|x| x % 10 >= 2 || x % 18 < 2).count()
        );
    }
}
