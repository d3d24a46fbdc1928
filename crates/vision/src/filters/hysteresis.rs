//! Hysteresis thresholding: pixels of strong evidence seed strokes, which grow through the
//! 8-connected pixels of weaker evidence.
//!
//! Design choices:
//! - A pixel is ink when a seed reaches it through growing pixels, 8-connected: that is, when
//!   its 8-connected piece of the seed-or-growing pixels holds a seed (the last seed on a path
//!   from any seed of the piece reaches it through growing pixels). The pieces are found on
//!   runs ([`crate::filters::runs`]), not flooded pixel by pixel: on a wooden table a third of
//!   the photo can pass the growing threshold before the sheet's mask clears it.
//! - Written by hand: imageproc's hysteresis lives inside its Canny detector, on gradients.

use crate::filters::runs::pieces;
use crate::plane::Plane;

/// Pixels `≥ high` seed, growing through 8-connected pixels `≥ low`: 1 = ink, 0 = paper.
pub(crate) fn hysteresis(s: &Plane<u8>, low: u8, high: u8) -> Plane<u8> {
    let inked = s.map(|&v| u8::from(v >= low || v >= high));
    let s = s.as_slice();
    hysteresis_by(&inked, |i| s[i] >= high)
}

/// Hysteresis with a per-pixel test: the pixels where `seed(i)` holds (`i` the index in raster
/// order) seed strokes, growing through the 8-connected non-zero pixels of `inked` (which holds
/// every seed too).
pub(crate) fn hysteresis_by(inked: &Plane<u8>, seed: impl Fn(usize) -> bool) -> Plane<u8> {
    let (w, h) = inked.dimensions();
    let mut out = Plane::new(w, h, 0u8);
    let pieces = pieces(inked);
    let mut seeded = vec![false; pieces.runs.len()];
    for (run, &first) in pieces.runs.iter().zip(&pieces.first) {
        if !seeded[first as usize] {
            let row = run.y as usize * w;
            seeded[first as usize] = (run.x0..run.x1).any(|x| seed(row + x as usize));
        }
    }
    for (run, &first) in pieces.runs.iter().zip(&pieces.first) {
        if seeded[first as usize] {
            out.row_mut(run.y as usize)[run.x0 as usize..run.x1 as usize].fill(1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::hysteresis;
    use crate::plane::Plane;
    use proptest::prelude::*;

    /// The definition: a flood fill from every seed through growing pixels, 8-connected.
    fn flood(s: &Plane<u8>, low: u8, high: u8) -> Plane<u8> {
        let (w, h) = s.dimensions();
        let mut out = Plane::new(w, h, 0u8);
        let mut stack = Vec::new();
        for y in 0..h {
            for x in 0..w {
                if out[(x, y)] != 0 || s[(x, y)] < high {
                    continue;
                }
                out[(x, y)] = 1;
                stack.push((x as i64, y as i64));
                while let Some((x, y)) = stack.pop() {
                    for (dx, dy) in (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (dx, dy))) {
                        let (nx, ny) = (x + dx, y + dy);
                        if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                            continue;
                        }
                        let at = (nx as usize, ny as usize);
                        if out[at] == 0 && s[at] >= low {
                            out[at] = 1;
                            stack.push((nx, ny));
                        }
                    }
                }
            }
        }
        out
    }

    proptest! {
        #[test]
        fn runs_give_what_a_flood_from_the_seeds_gives(
            w in 1usize..40, h in 1usize..30, low in 0u8..4, high in 0u8..6,
            s in proptest::collection::vec(0u8..6, 40 * 30)
        ) {
            // Values 0–5 against low 0–3 and high 0–5: dense, tangled pieces, seeds that do not
            // grow (high < low) included.
            let s = Plane::from_vec(w, h, s[..w * h].to_vec());
            prop_assert_eq!(hysteresis(&s, low, high), flood(&s, low, high));
        }
    }
}
