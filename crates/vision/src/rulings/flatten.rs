//! Dividing the rulings out of a sheet's ink strength, as if they were part of the paper (see
//! the module docs of [`crate::rulings`]).

use super::hough::lines_found_on;
use super::measure::{best_anchor, outwards, thin_runs_near};
use super::{Line, Rulings};
use crate::filters::transpose::transpose;
use crate::plane::Plane;

/// Half-width, in pixels, of the band around a ruling's track that [`flatten_rulings`] corrects.
const FLATTEN_BAND: i64 = 3;

/// Length, in pixels, of the stretches along a ruling over which its darkness is measured;
/// each stretch uses the median of the [`FLATTEN_WINDOW`] stretches around it.
const FLATTEN_CHUNK: usize = 32;

/// Number of stretches (odd) in the window whose median is a ruling's local darkness: 224 px,
/// so a stroke lying along the ruling for less than 112 px does not count as ruling.
const FLATTEN_WINDOW: usize = 7;

/// Resolution, in bins per pixel, of a ruling's cross-profile in [`level_along`].
const PROFILE_BINS_PER_PX: f32 = 4.0;

/// Thickest run, in pixels, that the tracking of a line follows.
const TRACK_THICKNESS: usize = 7;

/// What [`flatten_rulings`] did.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Flattened {
    /// The lines it found on `detect` and divided out: the lines that
    /// [`super::remove_rulings_detected_on`] finds on the same map.
    pub rulings: Rulings,
    /// Whether any strength changed. When none did, a map made from the strength the same way
    /// as `detect` is `detect` again, and holds exactly these lines.
    pub changed: bool,
}

/// Divides the rulings out of an ink-strength map, as if they were part of the paper: for each
/// ruling found on `detect` (the same Hough search and coverage test as
/// [`super::remove_rulings_detected_on`]), the ruling's own strength `e` is measured along its
/// track, at each offset within ±[`FLATTEN_BAND`] px, as the median over 224 px stretches, and
/// every pixel of the band becomes `1 − (1 − s)/(1 − e)` (strengths as fractions): ink
/// *transmits* light, so a pencil stroke over a grid line darkens it by the stroke's own
/// factor, and dividing the line's factor out leaves the stroke's strength, while the line
/// alone becomes paper. A stroke keeps its contrast wherever it is, crossing a ruling or along
/// it.
pub(crate) fn flatten_rulings(
    strength: &mut Plane<u8>,
    detect: &Plane<u8>,
    span: (usize, usize),
    frac: f32,
) -> Flattened {
    // The lines of both families first (on the picture and on its transpose, one per thread;
    // the longer side, with its transpose, goes first: see `remove_rulings_detected_on`). On
    // plain paper there are none, and nothing else is worked out.
    let ((cols, detect_t), rows) = rayon::join(
        || {
            let detect_t = transpose(detect);
            (lines_found_on(&detect_t, span.1, frac), detect_t)
        },
        || lines_found_on(detect, span.0, frac),
    );
    let rulings = Rulings { rows, cols };
    if rulings.rows.is_empty() && rulings.cols.is_empty() {
        return Flattened {
            rulings,
            changed: false,
        };
    }
    let (rows, cols) = ruling_levels(strength, (detect, &detect_t), &rulings);
    let changed = divide_out(strength, rows.as_ref(), cols.as_ref());
    Flattened { rulings, changed }
}

/// The rulings' own strength per pixel, one map per family (`None` for a family without
/// lines), measured on `strength` along the lines tracked on `detect` and its transpose. The
/// two families are measured independently, one per thread.
fn ruling_levels(
    strength: &Plane<u8>,
    (detect, detect_t): (&Plane<u8>, &Plane<u8>),
    rulings: &Rulings,
) -> (Option<Plane<u8>>, Option<Plane<u8>>) {
    let (w, h) = strength.dimensions();
    let (cols, rows) = rayon::join(
        || {
            (!rulings.cols.is_empty()).then(|| {
                let mut level = Plane::new(h, w, 0u8);
                raise_levels(&transpose(strength), detect_t, &mut level, &rulings.cols);
                transpose(&level)
            })
        },
        || {
            (!rulings.rows.is_empty()).then(|| {
                let mut level = Plane::new(w, h, 0u8);
                raise_levels(strength, detect, &mut level, &rulings.rows);
                level
            })
        },
    );
    (rows, cols)
}

/// Divides the levels out of the strength, pixel by pixel; says whether any strength changed.
/// Where the families cross, the higher level is divided out: a grid is printed in one pass,
/// so a crossing is no darker than a line, and dividing both lines out there in turn would
/// erase the strokes' pixels on every crossing.
fn divide_out(
    strength: &mut Plane<u8>,
    rows: Option<&Plane<u8>>,
    cols: Option<&Plane<u8>>,
) -> bool {
    let mut changed = false;
    let mut divide = |s: &mut u8, e: u8| {
        if e > 0 {
            let keep = 255 - *s as u32; // light let through, of 255
            let through = (keep * 255 / (255 - (e as u32).min(254))).min(255);
            let flat = (255 - through) as u8;
            changed |= flat != *s;
            *s = flat;
        }
    };
    let strength = strength.as_mut_slice();
    match (rows, cols) {
        (Some(rows), Some(cols)) => {
            for ((s, &a), &b) in strength
                .iter_mut()
                .zip(rows.as_slice())
                .zip(cols.as_slice())
            {
                divide(s, a.max(b));
            }
        }
        (Some(level), None) | (None, Some(level)) => {
            for (s, &e) in strength.iter_mut().zip(level.as_slice()) {
                divide(s, e);
            }
        }
        (None, None) => {}
    }
    changed
}

/// Raises `level` to the strength (measured on `strength`) of each of the horizontal-family
/// `lines` found on `detect`, over the band around its track.
fn raise_levels(strength: &Plane<u8>, detect: &Plane<u8>, level: &mut Plane<u8>, lines: &[Line]) {
    for &line in lines {
        let track = track_line(detect, line);
        level_along(strength, level, &track);
    }
}

/// The height of a line's centre at each column (`None` off the picture), walking outwards from
/// its best-covered point and following the thin ink near the prediction by up to ±5 px, as
/// the binary removal does.
fn track_line(ink: &Plane<u8>, line: Line) -> Vec<Option<f32>> {
    let (w, h) = ink.dimensions();
    let (s, c, rho) = line;
    let predict = |x: usize| (rho + x as f32 * s) / c;
    let mut track = vec![None; w];
    let x_mid = best_anchor(ink, line);
    let start_drift = start_drift(ink, x_mid, &predict);
    for dir in [1i64, -1] {
        let mut drift = start_drift;
        for xu in outwards(x_mid, w, dir) {
            let yf = predict(xu) + drift;
            if yf < 0.0 || yf > (h - 1) as f32 {
                continue;
            }
            track[xu] = Some(yf);
            if let Some(centre) = centre_near(ink, xu, yf) {
                drift = (drift + 0.3 * (centre - yf)).clamp(-5.0, 5.0);
            }
        }
    }
    track
}

/// The drift at the start of [`track_line`]'s walks, settled first over the 32 columns after
/// `x_mid`, so that both walks start on the line (otherwise each walk's first columns are off
/// by up to the offset step, and their pixels fall in the paper's bins of the profile).
fn start_drift(ink: &Plane<u8>, x_mid: usize, predict: &impl Fn(usize) -> f32) -> f32 {
    let mut drift = 0f32;
    for _ in 0..2 {
        for x in x_mid..(x_mid + 32).min(ink.width()) {
            if let Some(centre) = centre_near(ink, x, predict(x) + drift) {
                drift = (drift + 0.3 * (centre - predict(x) - drift)).clamp(-5.0, 5.0);
            }
        }
    }
    drift
}

/// The centre of the thin run nearest to height `yf` in column `x`, within 2 px of it (a mean
/// over all runs within ±3 px would let a stroke running beside the line pull the track off
/// it).
fn centre_near(ink: &Plane<u8>, x: usize, yf: f32) -> Option<f32> {
    let mut best: Option<f32> = None;
    for (top, bot) in thin_runs_near(ink, x, yf, TRACK_THICKNESS) {
        let centre = (top + bot) as f32 / 2.0;
        if (centre - yf).abs() <= 2.0 && best.is_none_or(|b| (centre - yf).abs() < (b - yf).abs()) {
            best = Some(centre);
        }
    }
    best
}

/// The cross-profile of a ruling's band: pixels by their sub-pixel distance `t = y − centre`
/// from the track, in quarter-pixel bins (a slightly sloped line's rows meet it at every phase,
/// and a profile by whole-pixel offsets mixes line and paper samples).
struct Profile<'a> {
    track: &'a [Option<f32>],
    height: usize,
    reach: f32,
    bins: usize,
}

impl Profile<'_> {
    /// The band's pixels of column `x`, with their bins.
    fn band(&self, x: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let yf = self.track[x];
        let (lo, hi) = match yf {
            Some(yf) => (
                ((yf - self.reach).ceil().max(0.0)) as usize,
                ((yf + self.reach).floor().min((self.height - 1) as f32)) as usize,
            ),
            None => (1, 0),
        };
        (lo..=hi).map(move |y| {
            (
                y,
                self.bin_of(y as f32 - yf.unwrap_or(0.0)).min(self.bins - 1),
            )
        })
    }

    fn bin_of(&self, t: f32) -> usize {
        ((t + self.reach) * PROFILE_BINS_PER_PX).round() as usize
    }
}

/// The ruling's strength along one track, raised into `level`: per stretch of
/// [`FLATTEN_CHUNK`] columns and per bin of its cross-profile, the median of the samples of the
/// [`FLATTEN_WINDOW`] stretches around it.
fn level_along(strength: &Plane<u8>, level: &mut Plane<u8>, track: &[Option<f32>]) {
    let (w, h) = strength.dimensions();
    let reach = FLATTEN_BAND as f32 + 0.5;
    let profile = Profile {
        track,
        height: h,
        reach,
        bins: (2.0 * reach * PROFILE_BINS_PER_PX) as usize + 1,
    };
    let nchunks = w.div_ceil(FLATTEN_CHUNK);
    // Samples per stretch and bin.
    let mut chunks: Vec<Vec<Vec<u8>>> = vec![vec![Vec::new(); profile.bins]; nchunks];
    for x in 0..w {
        for (y, b) in profile.band(x) {
            chunks[x / FLATTEN_CHUNK][b].push(strength[(x, y)]);
        }
    }
    let levels = stretch_levels(&chunks, profile.bins);
    for x in 0..w {
        let line = &levels[x / FLATTEN_CHUNK];
        for (y, b) in profile.band(x) {
            if let Some(e) = line[b] {
                let l = &mut level[(x, y)];
                *l = (*l).max(e);
            }
        }
    }
}

/// Per stretch and bin, the median of the samples of the [`FLATTEN_WINDOW`] stretches around
/// it (`None` without samples).
fn stretch_levels(chunks: &[Vec<Vec<u8>>], bins: usize) -> Vec<Vec<Option<u8>>> {
    let nchunks = chunks.len();
    let half = FLATTEN_WINDOW / 2;
    let mut samples: Vec<u8> = Vec::new();
    (0..nchunks)
        .map(|j| {
            (0..bins)
                .map(|b| {
                    samples.clear();
                    for chunk in &chunks[j.saturating_sub(half)..=(j + half).min(nchunks - 1)] {
                        samples.extend_from_slice(&chunk[b]);
                    }
                    if samples.is_empty() {
                        return None;
                    }
                    let mid = samples.len() / 2;
                    Some(*samples.select_nth_unstable(mid).1)
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Strength of ink of strength `a` over ink of strength `b` (transmissions multiply).
    fn over(a: u8, b: u8) -> u8 {
        (255 - (255 - a as u32) * (255 - b as u32) / 255) as u8
    }

    #[test]
    fn flattening_divides_a_grid_out_and_keeps_a_stroke_lying_along_it() {
        // Squared paper: 2 px grid lines of strength 60 every 18 px, both ways, with a little
        // grain, printed in one pass (a crossing is no darker than a line); a pencil stroke of
        // strength 70 lying along one horizontal line for 60 px, and one crossing the grid
        // vertically between two vertical lines.
        let (w, h) = (600, 400);
        let mut s = Plane::from_fn(w, h, |x, y| {
            let grain = ((x * 7 + y * 13) % 5) as u8;
            let on_grid = y % 18 < 2 || x % 18 < 2;
            if on_grid { 60 + grain } else { grain }
        });
        let along: Vec<(usize, usize)> = (200..260).flat_map(|x| [(x, 180), (x, 181)]).collect();
        let across: Vec<(usize, usize)> = (150..230).flat_map(|y| [(404, y), (405, y)]).collect();
        for &at in along.iter().chain(&across) {
            s[at] = over(s[at], 70);
        }
        let detect = s.map(|&v| u8::from(v > 30));
        let flattened = flatten_rulings(&mut s, &detect, (w, h), 0.25);
        // It says what it did: both families found (the lines the search on `detect` finds),
        // and the strength changed.
        assert!(flattened.changed);
        assert_eq!(
            flattened.rulings.rows,
            lines_found_on(&detect, w, 0.25),
            "rows"
        );
        assert_eq!(
            flattened.rulings.cols,
            lines_found_on(&transpose(&detect), h, 0.25),
            "columns"
        );
        let grid_left = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| y % 18 < 2 || x % 18 < 2)
            .filter(|&(x, y)| !((195..265).contains(&x) && (176..186).contains(&y)))
            .filter(|&(x, y)| !((399..410).contains(&x) && (145..235).contains(&y)))
            .map(|at| s[at])
            .max()
            .unwrap();
        assert!(grid_left < 16, "grid strength left: {grid_left}");
        for &at in along.iter().chain(&across) {
            assert!((55..=90).contains(&s[at]), "stroke pixel {at:?}: {}", s[at]);
        }
    }

    /// On plain paper (strokes, no rulings) nothing is found and nothing changes, so the
    /// sheet's second search may be skipped.
    #[test]
    fn flattening_plain_paper_changes_nothing() {
        let (w, h) = (300, 200);
        // Strokes covering a fifth of the page's width or height: less than a ruling's quarter.
        let mut s = Plane::from_fn(w, h, |x, y| ((y * w + x) * 7 % 5) as u8);
        for y in 80..120 {
            for x in [100, 101, 200, 201] {
                s[(x, y)] = 90;
            }
        }
        for x in 120..180 {
            s[(x, 100)] = 90;
        }
        let before = s.clone();
        let detect = s.map(|&v| u8::from(v > 30));
        let flattened = flatten_rulings(&mut s, &detect, (w, h), 0.25);
        assert_eq!(flattened.rulings, Rulings::default());
        assert!(!flattened.changed);
        assert_eq!(s, before);
    }
}
