//! Segmentation: ink components → glyphs (stroke grouping) and distractor rejection.
//!
//! * **Specks**: components under `10·u²` pixels (`u` = long side / 1600) are noise and dropped
//!   silently (they would flood the overlay).
//! * **Lines**: a component longer than 25 % of the sheet's extent and thinner than `5·u` px on
//!   average (area / length) is a ruling fragment, margin line or paper edge: rejected.
//! * **Giant marks**: a single component longer than `GIANT_FRAC` (35 %) of the sheet's extent
//!   is never a glyph (the table showing along the frame when the sheet fills it, a hand): it
//!   is rejected before grouping, because a mark that big reaches every arrow with its own gap
//!   and chains a whole page of arrows into one rejected group.
//! * **Grouping**: an arrow is often several strokes (a head that does not touch its shaft, a
//!   loop with a separate head). Groups are merged, repeatedly until stable, when the Euclidean
//!   gap between their boxes is at most `0.15 × max(size)` (+1 px), where size is the longer box
//!   side, capped at `0.2 ×` the typical glyph size once that is known. Children leave gaps of
//!   at least about 25 % of a glyph between arrows, so neighbours in a row stay apart, while a
//!   detached head (a few pixels away) or a head inside a loop (boxes overlap) joins its glyph.
//!   A group that grows too big to be a glyph (> 3.5·S, or a large share of the sheet) is
//!   chained up through a shadow's edge or grid remnants; its members are grouped again with
//!   the gap scaled by each piece's own size (`regroup_by_piece`), so the arrows it swallowed
//!   come back instead of being rejected with it.
//! * **Distractors** are judged against the typical glyph size `S`, the median of group sizes
//!   weighted by box area (so many specks, dots or title letters cannot define `S`), over
//!   the groups no flatter than 3:1 (a printed title or a glyph chained to a ruling remnant is
//!   wide and flat, and would set `S` so high that every arrow is rejected as too small):
//!   groups smaller than `0.35·S` (tiny marks, dots far from anything), larger than `3.5·S`
//!   (blobs, hands, shadows), more elongated than 12:1 (lines), or a printed title — a wide, low
//!   group (width ≥ 2.5 × height, height < 0.7·S) made of at least 3 separate marks, or a
//!   line of ≥ 3 small marks with aligned tops and bottoms (title letters grouped one by one)
//!   — and solid masses filling > 60 % of their box (smudges, blots) are rejected.
//! * **Broken strokes**: a faint pencil arrow binarises as its head and a few dashes of its
//!   shaft, each too small to be a glyph and too far apart for the gap rule, which scales by
//!   the pieces' own sizes. The small groups are joined once more across gaps of
//!   `FRAGMENT_GAP` (0.15) × `S`; a joined group is a glyph when it reaches `0.45·S`, holds at
//!   most 8 pieces, its largest piece that is not a thin dash (shorter side ≥ `0.08·S`) is at
//!   least `0.25·S` (a head), it lies no nearer than that gap to a glyph (pieces there are
//!   the glyph's own detached bits), it is not a word (the title rule) and it passes the tests
//!   above. Dashes smaller than a head (a sheet's shadowed edge, grid remnants) stay rejected,
//!   each piece on its own.

use crate::filters::components::{Component, Labels};
use crate::filters::runs::Run;
use crate::plane::Plane;
use hpl_core::BBox;
use image::GrayImage;

/// A group of components forming one glyph.
#[derive(Debug, Clone)]
pub(crate) struct Group {
    /// Union of the member boxes.
    pub bbox: BBox,
    /// Total ink pixels.
    pub area: u64,
    /// Labels (1-based) of the members.
    pub members: Vec<u32>,
}

fn size(b: &BBox) -> f64 {
    b.width().max(b.height()) as f64
}

fn gap(a: &BBox, b: &BBox) -> f64 {
    let (gx, gy) = a.gap(b);
    ((gx as f64).powi(2) + (gy as f64).powi(2)).sqrt()
}

/// Result of sheet segmentation.
pub(crate) struct Segmented {
    /// Accepted glyph groups (unordered).
    pub glyphs: Vec<Group>,
    /// Rejected boxes.
    pub rejected: Vec<BBox>,
}

/// Groups `groups` in place by proximity (see module docs). `k` is the gap factor.
pub(crate) fn merge_groups(mut groups: Vec<Group>, k: f64, cap: Option<f64>) -> Vec<Group> {
    loop {
        let mut merged = false;
        groups.sort_by_key(|g| g.bbox.x0);
        let mut i = 0;
        while i < groups.len() {
            let mut j = i + 1;
            while j < groups.len() {
                let (a, b) = (&groups[i].bbox, &groups[j].bbox);
                let mut thr = k * size(a).max(size(b)) + 1.0;
                if let Some(c) = cap {
                    thr = thr.min(c);
                }
                if b.x0 as f64 > a.x1 as f64 + thr {
                    // Sorted by x0: later groups start even further right — but the union may
                    // have grown, so keep scanning only within reach.
                    j += 1;
                    continue;
                }
                if gap(a, b) <= thr {
                    let g = groups.remove(j);
                    let gi = &mut groups[i];
                    gi.bbox = gi.bbox.union(&g.bbox);
                    gi.area += g.area;
                    gi.members.extend(g.members);
                    merged = true;
                    j = i + 1;
                } else {
                    j += 1;
                }
            }
            i += 1;
        }
        if !merged {
            return groups;
        }
    }
}

/// Median of group sizes weighted by box area (big marks count more than specks or letters).
pub(crate) fn typical_size(groups: &[Group]) -> f64 {
    if groups.is_empty() {
        return 0.0;
    }
    let mut v: Vec<(f64, u64)> = groups
        .iter()
        .map(|g| (size(&g.bbox), g.bbox.area()))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: u64 = v.iter().map(|x| x.1).sum();
    let mut acc = 0;
    for (s, a) in &v {
        acc += a;
        if acc * 2 >= total {
            return *s;
        }
    }
    v[v.len() - 1].0
}

/// Share of the sheet's longer extent above which a group is never a glyph (children's
/// arrows on a sheet stay well below a third of it).
pub(crate) const GIANT_FRAC: f64 = 0.35;

/// [`typical_size`] over the groups that can be glyphs (size ≤ [`GIANT_FRAC`] of `span`): one
/// grid-sized or shadow-sized group must not set the typical size (it weighs by box area and
/// would get every real arrow rejected as too small). Falls back to all groups.
pub(crate) fn typical_size_bounded(groups: &[Group], span: f64) -> f64 {
    // Wide, flat groups (a printed title, a glyph chained to a ruling remnant) are not
    // glyph-shaped and must not set the size either: a glyph's box is rarely flatter than 3:1
    // (tall thin ↑ and ↓ are narrow, so they weigh little anyway).
    let kept: Vec<Group> = groups
        .iter()
        .filter(|g| {
            let (w, h) = (g.bbox.width() as f64, g.bbox.height() as f64);
            size(&g.bbox) <= GIANT_FRAC * span && w <= 3.0 * h
        })
        .cloned()
        .collect();
    if kept.is_empty() {
        typical_size(groups)
    } else {
        typical_size(&kept)
    }
}

/// Segments a sheet: components → groups → accepted glyphs and rejected distractors.
/// `on_outline` says which components hug the sheet's outline.
pub(crate) fn segment_sheet(
    labels: &Labels,
    unit: f64,
    extent: (u32, u32),
    gap_factor: f64,
    on_outline: &[bool],
) -> Segmented {
    let span = extent.0.max(extent.1) as f64;
    let (marks, mut rejected) = sort_marks(labels, unit, span, on_outline);
    let groups = group_marks(labels, marks, gap_factor, span);
    let (glyphs, distractors) = judge_groups(groups, span);
    rejected.extend(distractors);
    Segmented { glyphs, rejected }
}

/// The components that may be (part of) a glyph, each a group of its own, and the boxes of
/// those that are not: giant marks, lines, grid remnants and ink on the sheet's outline
/// (specks are dropped silently).
fn sort_marks(
    labels: &Labels,
    unit: f64,
    span: f64,
    on_outline: &[bool],
) -> (Vec<Group>, Vec<BBox>) {
    let speck = (10.0 * unit * unit).max(3.0);
    let mut rejected = Vec::new();
    let mut groups = Vec::new();
    let grid = grid_fragments(labels, unit);
    for (k, c) in labels.components.iter().enumerate() {
        if (c.area as f64) < speck {
            continue;
        }
        // One mark bigger than any glyph (the table along the frame, when the sheet fills it)
        // is set aside before grouping: its own size would make its gap reach every arrow.
        let giant = size(&c.bbox) > GIANT_FRAC * span;
        if giant || is_line(c, unit, span) || grid[k] || on_outline.get(k).copied().unwrap_or(false)
        {
            rejected.push(c.bbox);
            continue;
        }
        groups.push(Group {
            bbox: c.bbox,
            area: c.area as u64,
            members: vec![k as u32 + 1],
        });
    }
    (groups, rejected)
}

/// The marks grouped into glyphs by their gaps: merged, merged again with the gap capped by
/// the typical size, and the groups too big to be one glyph regrouped piece by piece.
fn group_marks(labels: &Labels, marks: Vec<Group>, gap_factor: f64, span: f64) -> Vec<Group> {
    let groups = merge_groups(marks, gap_factor, None);
    let s = typical_size_bounded(&groups, span);
    // Second pass with the cap (does nothing unless the first pass over-reached, which it
    // cannot undo; the cap matters for groups formed from now on).
    let groups = merge_groups(groups, gap_factor, Some(0.2 * s + 1.0));
    let s = typical_size_bounded(&groups, span);
    // A group too big to be one glyph is chained up through a shadow's edge or grid remnants:
    // its members are grouped again, each merge judged by the pieces' own sizes.
    let cap = 0.2 * s + 1.0;
    groups
        .into_iter()
        .flat_map(|g| {
            let sz = size(&g.bbox);
            if sz > 3.5 * s || sz > GIANT_FRAC * span {
                regroup_by_piece(labels, &g, gap_factor, cap)
            } else {
                vec![g]
            }
        })
        .collect()
}

/// The groups that are glyphs, and the boxes of the distractors, judged against the typical
/// glyph size (see the module docs).
fn judge_groups(groups: Vec<Group>, span: f64) -> (Vec<Group>, Vec<BBox>) {
    let s = typical_size_bounded(&groups, span);
    let text = text_line_members(&groups, s);
    let mut glyphs = Vec::new();
    let mut rejected = Vec::new();
    let mut small = Vec::new();
    for (gi, g) in groups.into_iter().enumerate() {
        let sz = size(&g.bbox);
        let title = text[gi] || is_word(&g.bbox, g.members.len(), s);
        if title {
            rejected.push(g.bbox);
        } else if sz < 0.35 * s {
            small.push(g);
        } else if is_glyph_shaped(&g, s, span) {
            glyphs.push(g);
        } else {
            rejected.push(g.bbox);
        }
    }
    // Pieces too small to be a glyph may be one glyph broken up (a faint pencil shaft
    // binarised in dashes below its head): joined across gaps scaled by the typical size, not
    // by the pieces' own small sizes, they are a glyph when they make one of glyph size around
    // a piece as big as a head. A sheet's shadowed edge breaks into dashes too, but into
    // pieces smaller than a head. Pieces within that gap of a glyph are its detached bits,
    // not a glyph of their own, and a row of small pieces is a word.
    let pieces: Vec<BBox> = small.iter().map(|g| g.bbox).collect();
    let reach = FRAGMENT_GAP * s + 1.0;
    // A gap factor of infinity leaves the cap alone as the gap.
    let joined = merge_groups(small, f64::INFINITY, Some(reach));
    let accepted: Vec<BBox> = glyphs.iter().map(|g| g.bbox).collect();
    for g in joined {
        let inside: Vec<BBox> = pieces
            .iter()
            .filter(|p| g.bbox.intersection_area(p) == p.area())
            .copied()
            .collect();
        // The largest piece that is not a thin dash, by its longer side.
        let largest = inside
            .iter()
            .filter(|p| p.width().min(p.height()) as f64 >= FRAGMENT_PIECE_WIDTH * s)
            .map(size)
            .fold(0.0, f64::max);
        let word = is_word(&g.bbox, inside.len(), s);
        let beside_a_glyph = accepted.iter().any(|a| gap(a, &g.bbox) <= reach);
        if size(&g.bbox) >= FRAGMENT_MIN * s
            && largest >= FRAGMENT_PIECE * s
            && inside.len() <= FRAGMENT_MAX_PIECES
            && !word
            && !beside_a_glyph
            && is_glyph_shaped(&g, s, span)
        {
            glyphs.push(g);
        } else {
            rejected.extend(inside);
        }
    }
    (glyphs, rejected)
}

/// Whether a group of `marks` separate marks in box `b` is a word of a title: wide, low (under
/// `0.7·s`) and made of at least 3 marks (see the module docs).
fn is_word(b: &BBox, marks: usize, s: f64) -> bool {
    let (w, h) = (b.width() as f64, b.height() as f64);
    w >= 2.5 * h && h < 0.7 * s && marks >= 3
}

/// Gap, in typical glyph sizes, across which small pieces are joined (see [`judge_groups`]).
const FRAGMENT_GAP: f64 = 0.15;

/// Size, in typical glyph sizes, that joined pieces must reach to be a glyph.
const FRAGMENT_MIN: f64 = 0.45;

/// Least size, in typical glyph sizes, that the largest joined piece that is not a thin dash
/// must reach (an arrow's head, or a stretch of its stroke).
const FRAGMENT_PIECE: f64 = 0.25;

/// Shorter side, in typical glyph sizes, below which a piece is a dash (of a stroke, or of a
/// sheet's edge) and cannot be the largest piece.
const FRAGMENT_PIECE_WIDTH: f64 = 0.08;

/// Most pieces joined into one glyph.
const FRAGMENT_MAX_PIECES: usize = 8;

/// Whether a group of size at least `0.35·s` passes the other distractor tests (see the module
/// docs): not too big, not a line, not solid, not a giant. The title tests are the caller's.
fn is_glyph_shaped(g: &Group, s: f64, span: f64) -> bool {
    let sz = size(&g.bbox);
    let (w, h) = (g.bbox.width() as f64, g.bbox.height() as f64);
    let elongated = w.max(h) / w.min(h).max(1.0) > ELONGATED_RATIO || w > FLAT_RATIO * h;
    // A smudge or blot: a solid mass (strokes of an arrow fill far less of their box).
    let solid = g.area as f64 > 0.6 * g.bbox.area() as f64 && sz > 0.2 * s;
    // A group spanning a large share of the sheet is never a glyph (grid or ruling remnants
    // chained together, a shadow's edge, a hand).
    let giant = sz > GIANT_FRAC * span;
    !(sz > 3.5 * s || elongated || solid || giant)
}

/// Groups the members of `g` again, merging two groups when their gap is at most `k` times the
/// larger of their largest *pieces* (+1 px, at most `cap`). [`merge_groups`] scales the gap by
/// the union's size, which grows with every merge: one chain (a shadow's edge binarised in
/// dashes) can then pull a whole page into one group.
fn regroup_by_piece(labels: &Labels, g: &Group, k: f64, cap: f64) -> Vec<Group> {
    let mut parts: Vec<(Group, f64)> = g
        .members
        .iter()
        .map(|&m| {
            let c = &labels.components[m as usize - 1];
            let group = Group {
                bbox: c.bbox,
                area: c.area as u64,
                members: vec![m],
            };
            (group, size(&c.bbox))
        })
        .collect();
    loop {
        let mut merged = false;
        let mut i = 0;
        while i < parts.len() {
            let mut j = i + 1;
            while j < parts.len() {
                let thr = (k * parts[i].1.max(parts[j].1) + 1.0).min(cap);
                if gap(&parts[i].0.bbox, &parts[j].0.bbox) <= thr {
                    let (other, piece) = parts.remove(j);
                    let (gi, pi) = &mut parts[i];
                    gi.bbox = gi.bbox.union(&other.bbox);
                    gi.area += other.area;
                    gi.members.extend(other.members);
                    *pi = pi.max(piece);
                    merged = true;
                } else {
                    j += 1;
                }
            }
            i += 1;
        }
        if !merged {
            return parts.into_iter().map(|(g, _)| g).collect();
        }
    }
}

/// Per component of `labels`, whether most of its pixels lie outside `inner` (a pixel mask of
/// the region shrunk by a margin): ink hugging a sheet's or card's outline is its edge, or the
/// table showing at it, not a glyph.
pub(crate) fn on_outline(labels: &Labels, inner: &Plane<u8>) -> Vec<bool> {
    outline_by(labels, |run| {
        let pixels = &inner.row(run.y as usize)[run.x0 as usize..run.x1 as usize];
        pixels.iter().filter(|&&m| m != 0).count() as u64
    })
}

/// [`on_outline`] with the region given in blocks of `block` px (`inner_blocks`): the same as
/// with the pixel mask that repeats each block's value over its pixels, without making that
/// mask.
pub(crate) fn on_outline_blocks(
    labels: &Labels,
    inner_blocks: &Plane<u8>,
    block: usize,
) -> Vec<bool> {
    outline_by(labels, |run| {
        let blocks = inner_blocks.row(run.y as usize / block);
        (run.x0 as usize..run.x1 as usize)
            .filter(|&x| blocks[x / block] != 0)
            .count() as u64
    })
}

/// Whether each component has fewer than half its pixels inside, `inside(run)` counting a
/// run's. Only the ink's runs are visited, not the whole label picture.
fn outline_by(labels: &Labels, inside: impl Fn(&Run) -> u64) -> Vec<bool> {
    let mut count = vec![0u64; labels.components.len() + 1];
    for (run, &l) in labels.runs.iter().zip(&labels.run_labels) {
        count[l as usize] += inside(run);
    }
    labels
        .components
        .iter()
        .enumerate()
        .map(|(k, c)| 2 * count[k + 1] < c.area as u64)
        .collect()
}

/// Remnants of a grid or rulings that the Hough removal missed (lines binarised in pieces under
/// uneven light, a slightly bent sheet): components made almost only of thin axis-aligned line
/// pixels — pixels whose run along one axis is long (≥ `10·u`) and across it thin (≤ `3·u + 1`).
/// Straight dashes (one thin box side) and crosses / grid corners (both directions) qualify.
/// Only when a page has many of them (≥ [`GRID_MIN_FRAGMENTS`], and a third of its sizeable
/// components, see [`GRID_MIN_SHARE_INV`]): a single straight shaft drawn
/// with a ruler must survive on a plain sheet.
fn grid_fragments(labels: &Labels, unit: f64) -> Vec<bool> {
    let n = labels.components.len();
    if labels.labels.width() == 0 || n == 0 {
        return vec![false; n];
    }
    let long = (10.0 * unit).max(6.0) as u16;
    let thin = (3.0 * unit + 1.0).max(2.0) as u16;
    let (hl, vl) = line_pixel_counts(labels, long, thin);
    let thin_side = 4.0 * unit + 2.0;
    let cand: Vec<bool> = labels
        .components
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let a = c.area.max(1) as f64;
            let frac = (hl[k] + vl[k]) as f64 / a;
            let b = c.bbox;
            let straight = (b.width().min(b.height()) as f64) <= thin_side;
            let cross = hl[k] as f64 >= 0.2 * a && vl[k] as f64 >= 0.2 * a;
            frac >= 0.85 && (straight || cross)
        })
        .collect();
    // Components big enough to be a fragment at all: the denominator of the share.
    let sizeable = labels
        .components
        .iter()
        .filter(|c| c.bbox.width().max(c.bbox.height()) >= long as u32)
        .count();
    let count = cand.iter().filter(|&&c| c).count();
    if count < GRID_MIN_FRAGMENTS || count * GRID_MIN_SHARE_INV < sizeable {
        return vec![false; n];
    }
    cand
}

/// Per component, its pixels on a horizontal line (run along the row ≥ `long`, across it ≤
/// `thin`) and on a vertical one.
///
/// A run of inked pixels along a row or a column never leaves its component (4-neighbours are
/// 8-neighbours), so each component is measured inside its own box, on a copy of its pixels:
/// no picture-sized run maps, and no column-wise walk over the whole label picture.
fn line_pixel_counts(labels: &Labels, long: u16, thin: u16) -> (Vec<u32>, Vec<u32>) {
    let n = labels.components.len();
    let mut hl = vec![0u32; n];
    let mut vl = vec![0u32; n];
    for (k, c) in labels.components.iter().enumerate() {
        let b = c.bbox;
        let label = k as u32 + 1;
        let (x0, x1) = (b.x0 as usize, b.x1 as usize);
        let mut mine = Vec::with_capacity((x1 - x0) * b.height() as usize);
        for y in b.y0 as usize..b.y1 as usize {
            mine.extend(labels.labels.row(y)[x0..x1].iter().map(|&l| l == label));
        }
        let mine = Plane::from_vec(x1 - x0, b.height() as usize, mine);
        let hrun = run_lengths(&mine, true);
        let vrun = run_lengths(&mine, false);
        for ((&mine, &h), &v) in mine
            .as_slice()
            .iter()
            .zip(hrun.as_slice())
            .zip(vrun.as_slice())
        {
            if !mine {
                continue;
            }
            if h >= long && v <= thin {
                hl[k] += 1;
            } else if v >= long && h <= thin {
                vl[k] += 1;
            }
        }
    }
    (hl, vl)
}

/// Gives each pixel of the mask `mine` the length of its run of set pixels along its row
/// (`along_rows`) or its column, 0 outside (lengths capped at `u16::MAX`).
fn run_lengths(mine: &Plane<bool>, along_rows: bool) -> Plane<u16> {
    let (bw, bh) = mine.dimensions();
    let mut out = Plane::new(bw, bh, 0u16);
    let (lines, len) = if along_rows { (bh, bw) } else { (bw, bh) };
    let at = |line: usize, k: usize| if along_rows { (k, line) } else { (line, k) };
    for line in 0..lines {
        let mut k = 0;
        while k < len {
            if !mine[at(line, k)] {
                k += 1;
                continue;
            }
            let k0 = k;
            while k < len && mine[at(line, k)] {
                k += 1;
            }
            let r = (k - k0).min(u16::MAX as usize) as u16;
            for kk in k0..k {
                out[at(line, kk)] = r;
            }
        }
    }
    out
}

/// Grid remnants are also at least a third of the page's sizeable components: a page of a
/// hundred arrows holds a dozen plain straight shafts (heads too small to leave the line test)
/// and is no grid.
const GRID_MIN_SHARE_INV: usize = 3;

/// A group longer than this many times its width is a stray line, not an arrow. A ↑ or ↓ with
/// a narrow head, or whose barbs binarise faintly, is long and thin (1 straight arrow in 100 is
/// beyond 9.5:1); a ruler-straight stray stroke is thinner still.
const ELONGATED_RATIO: f64 = 12.0;

/// A group wider than this many times its height is not an arrow either: none of the six is
/// drawn flat (↱ and ↰ stand on a shaft; the generator's flattest ↱ is 2.9:1), while the
/// marks that are — a sheet's edge against a white table, an underline, a word of a title —
/// are.
const FLAT_RATIO: f64 = 4.5;

/// See [`grid_fragments`].
const GRID_MIN_FRAGMENTS: usize = 12;

/// Largest slope of a title line ([`text_line_members`]): tan 10°, a sheet turned on the table.
const TITLE_SLOPE: f64 = 0.18;

/// Printed text: at least 3 small marks (height < 0.6·S, and either size < S or a whole word:
/// width ≥ 2.5 × height) of equal height (within 20 %) whose centres lie on a line of at most
/// 10° ([`TITLE_SLOPE`], to within 20 % of their height), each within 2.5 heights of the next —
/// letters or words of a title line (letters that blur into words make marks wider than S).
/// Hand-drawn arrows in a row neither share exact tops and bottoms nor are all that small.
fn text_line_members(groups: &[Group], s: f64) -> Vec<bool> {
    let n = groups.len();
    let small: Vec<bool> = groups
        .iter()
        .map(|g| {
            let (w, h) = (g.bbox.width() as f64, g.bbox.height() as f64);
            h < 0.6 * s && (size(&g.bbox) < s || w >= 2.5 * h)
        })
        .collect();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for i in 0..n {
        if !small[i] {
            continue;
        }
        for j in i + 1..n {
            if !small[j] {
                continue;
            }
            let (a, b) = (&groups[i].bbox, &groups[j].bbox);
            let hm = a.height().max(b.height()) as f64;
            let tol = (0.2 * hm).max(2.0);
            // Same height, and centres on a line of at most 10° (a sheet photographed turned
            // tilts its title line as a whole).
            let (ca, cb) = (a.center(), b.center());
            let aligned = (a.height() as f64 - b.height() as f64).abs() <= tol
                && (ca.1 - cb.1).abs() <= tol + TITLE_SLOPE * (ca.0 - cb.0).abs();
            if aligned && (a.gap(b).0 as f64) <= 2.5 * hm {
                let (ra, rb) = (root(&mut parent, i), root(&mut parent, j));
                parent[ra] = rb;
            }
        }
    }
    let mut count = vec![0usize; n];
    for i in 0..n {
        let r = root(&mut parent, i);
        count[r] += 1;
    }
    (0..n)
        .map(|i| small[i] && count[root(&mut parent, i)] >= 3)
        .collect()
}

fn is_line(c: &Component, unit: f64, span: f64) -> bool {
    let len = size(&c.bbox);
    len > 0.25 * span && (c.area as f64 / len) < 5.0 * unit
}

/// The tight mask of a group (255 = ink of its members).
pub(crate) fn group_mask(labels: &Labels, g: &Group) -> GrayImage {
    let b = g.bbox;
    let mut set: Vec<u32> = g.members.clone();
    set.sort_unstable();
    let mut img = GrayImage::new(b.width(), b.height());
    for y in b.y0..b.y1 {
        let row = labels.labels.row(y as usize);
        for x in b.x0..b.x1 {
            let l = row[x as usize];
            if l != 0 && set.binary_search(&l).is_ok() {
                img.put_pixel(x - b.x0, y - b.y0, image::Luma([255]));
            }
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_title_turned_by_8_degrees_is_still_a_line_of_text() {
        // Five 30 × 20 words 10 px apart on a line rising 8°, and three small marks as far
        // apart at heights that no line of 10° joins: the words are text, the marks are not.
        let group = |x0: f64, y0: f64, w: f64, h: f64| Group {
            bbox: BBox::new(x0 as u32, y0 as u32, (x0 + w) as u32, (y0 + h) as u32),
            area: 100,
            members: vec![1],
        };
        let slope = 8f64.to_radians().tan();
        let mut groups: Vec<Group> = (0..5)
            .map(|k| {
                let x = 100.0 + 40.0 * k as f64;
                group(x, 300.0 - slope * x, 30.0, 20.0)
            })
            .collect();
        for (k, y) in [500.0, 540.0, 470.0].into_iter().enumerate() {
            groups.push(group(100.0 + 40.0 * k as f64, y, 30.0, 20.0));
        }
        let text = text_line_members(&groups, 100.0);
        assert_eq!(
            text,
            vec![true, true, true, true, true, false, false, false]
        );
        // Level words are text too, and so they stay.
        let level: Vec<Group> = (0..4)
            .map(|k| group(100.0 + 40.0 * k as f64, 50.0, 30.0, 20.0))
            .collect();
        assert!(text_line_members(&level, 100.0).iter().all(|&t| t));
        // Words whose letters ran together are wider than a glyph and still text.
        let words: Vec<Group> = [90.0, 86.0, 37.0, 76.0]
            .into_iter()
            .scan(100.0, |x, width| {
                let g = group(*x, 300.0 - slope * *x, width, 24.0);
                *x += width + 14.0;
                Some(g)
            })
            .collect();
        assert!(text_line_members(&words, 80.0).iter().all(|&t| t));
    }

    #[test]
    fn a_chain_of_dashes_does_not_swallow_two_glyphs() {
        // Two 40 px outlined squares with a chain of short dashes between them, 5 px from each
        // square and 8 px apart: merging by the union's size chains the whole row into one
        // page-wide group; regrouping by piece size gives the two glyphs back.
        let (w, h) = (320, 100);
        let mut ink = Plane::new(w, h, 0u8);
        let mut square = |x0: usize| {
            for t in 0..40 {
                for d in 0..3 {
                    ink[(x0 + t, 20 + d)] = 1;
                    ink[(x0 + t, 57 + d)] = 1;
                    ink[(x0 + d, 20 + t)] = 1;
                    ink[(x0 + 37 + d, 20 + t)] = 1;
                }
            }
        };
        square(20);
        square(260);
        let mut x = 65;
        while x + 12 <= 255 {
            for xx in x..x + 12 {
                for y in 39..42 {
                    ink[(xx, y)] = 1;
                }
            }
            x += 12 + 8;
        }
        let labels = crate::filters::components::label(&ink);
        let singles: Vec<Group> = labels
            .components
            .iter()
            .enumerate()
            .map(|(k, c)| Group {
                bbox: c.bbox,
                area: c.area as u64,
                members: vec![k as u32 + 1],
            })
            .collect();
        assert_eq!(
            merge_groups(singles, 0.15, None).len(),
            1,
            "the union rule chains the row"
        );
        let seg = segment_sheet(&labels, 1.0, (w as u32, h as u32), 0.15, &[]);
        let mut xs: Vec<u32> = seg.glyphs.iter().map(|g| g.bbox.x0).collect();
        xs.sort_unstable();
        assert_eq!(xs.len(), 2, "two glyphs, found at x {xs:?}");
        assert!(xs[0] <= 20 && xs[1] >= 240, "{xs:?}");
    }

    /// Three outlined 40 × 60 glyphs at x 40, 120 and 200, y 100: they set the typical size.
    fn outlined_glyphs(put: &mut impl FnMut(usize, usize)) {
        for x0 in [40, 120, 200] {
            for t in 0..40 {
                for d in 0..3 {
                    put(x0 + t, 100 + d);
                    put(x0 + t, 157 + d);
                }
            }
            for t in 0..60 {
                for d in 0..3 {
                    put(x0 + d, 100 + t);
                    put(x0 + 37 + d, 100 + t);
                }
            }
        }
    }

    #[test]
    fn a_head_over_a_dashed_shaft_is_one_glyph_and_even_dashes_are_not() {
        // Three outlined 40 × 60 glyphs set the typical size (60). Beside them an ↑ whose
        // shaft binarised in three 3 × 8 dashes 7 px apart below its 20 × 18 head: each piece
        // is too small to be a glyph and too far from the next for the pieces' own gap. Further
        // right, four hollow 10 × 14 dashes 6 px apart in a column, as a shadowed edge breaks up,
        // and a word.
        let (w, h) = (700, 300);
        let mut ink = Plane::new(w, h, 0u8);
        let mut put = |x: usize, y: usize| ink[(x, y)] = 1;
        outlined_glyphs(&mut put);
        // The head: a filled triangle, tip up, 20 wide at its base.
        let (ax, ay) = (340usize, 100usize);
        for t in 0..18 {
            let half = t * 10 / 18;
            for x in ax + 10 - half..=ax + 10 + half {
                put(x, ay + t);
            }
        }
        for k in 0..3 {
            for y in 0..8 {
                for d in 0..3 {
                    put(ax + 9 + d, ay + 18 + 7 + k * 15 + y);
                }
            }
        }
        for k in 0..4 {
            for y in 0..14 {
                for x in 0..10 {
                    if !(2..8).contains(&x) || !(2..12).contains(&y) {
                        put(500 + x, 100 + k * 20 + y);
                    }
                }
            }
        }
        // A handwritten word: three hollow letters 14 px wide, 12, 16 and 20 px tall, 6 px
        // apart.
        for (k, lh) in [12usize, 16, 20].into_iter().enumerate() {
            let x0 = 580 + k * 20;
            for y in 220 - lh..220 {
                for x in x0..x0 + 14 {
                    if !(x0 + 2..x0 + 12).contains(&x) || !(222 - lh..218).contains(&y) {
                        put(x, y);
                    }
                }
            }
        }
        let labels = crate::filters::components::label(&ink);
        let seg = segment_sheet(&labels, 1.0, (w as u32, h as u32), 0.15, &[]);
        let arrow = seg
            .glyphs
            .iter()
            .find(|g| g.bbox.x0 >= 300 && g.bbox.x1 < 400)
            .expect("the broken ↑ is a glyph");
        assert_eq!(arrow.members.len(), 4, "the head and its three dashes");
        assert_eq!((arrow.bbox.y0, arrow.bbox.y1), (100, 163));
        assert!(
            seg.glyphs.iter().all(|g| g.bbox.x0 < 450),
            "neither the even dashes nor the word is a glyph"
        );
        // Each dash and each letter is left out on its own.
        let left_out = |x0: u32, x1: u32| {
            seg.rejected
                .iter()
                .filter(|b| b.x0 >= x0 && b.x1 <= x1)
                .count()
        };
        assert_eq!(left_out(450, 560), 4);
        assert_eq!(left_out(560, 700), 3);
        assert_eq!(seg.glyphs.len(), 4);
    }

    #[test]
    fn joined_pieces_need_a_head_that_is_no_dash_and_few_pieces() {
        // The typical size is 60 again. At x 340, a 3 × 20 dash over three 10 × 3 dashes 7 px
        // apart: big enough together, but no piece is thicker than a dash. At x 500, a 20 × 18
        // head over nine 3 × 6 dashes 7 px apart: ten pieces, more than a broken stroke has.
        let (w, h) = (700, 300);
        let mut ink = Plane::new(w, h, 0u8);
        let mut put = |x: usize, y: usize| ink[(x, y)] = 1;
        outlined_glyphs(&mut put);
        for y in 100..120 {
            for x in 340..343 {
                put(x, y);
            }
        }
        for k in 0..3 {
            for y in 0..3 {
                for x in 336..346 {
                    put(x, 127 + k * 10 + y);
                }
            }
        }
        for t in 0..18 {
            let half = t * 10 / 18;
            for x in 510 - half..=510 + half {
                put(x, 100 + t);
            }
        }
        for k in 0..9 {
            for y in 0..6 {
                for x in 509..512 {
                    put(x, 125 + k * 13 + y);
                }
            }
        }
        let labels = crate::filters::components::label(&ink);
        let seg = segment_sheet(&labels, 1.0, (w as u32, h as u32), 0.15, &[]);
        let xs: Vec<u32> = seg.glyphs.iter().map(|g| g.bbox.x0).collect();
        assert_eq!(
            seg.glyphs.len(),
            3,
            "only the outlined glyphs, found at x {xs:?}"
        );
    }

    #[test]
    fn a_long_thin_down_arrow_is_kept_and_a_stray_line_is_not() {
        // Three outlined 40 × 60 glyphs set the typical size; beside them a ↓ 110 px long whose
        // narrow head makes its box 11:1 (children's narrow heads and faint barbs do that), and
        // a bare 3 px line as long, 37:1.
        let (w, h) = (600, 300);
        let mut ink = Plane::new(w, h, 0u8);
        let mut put = |x: usize, y: usize| ink[(x, y)] = 1;
        outlined_glyphs(&mut put);
        let (ax, ay) = (320usize, 80usize);
        for t in 0..110 {
            for d in 0..3 {
                put(ax + 4 + d, ay + t);
            }
        }
        // The head: two barbs from the tip back up and out, 5 px to each side.
        for t in 0..14 {
            let (dx, y) = (t * 5 / 14, ay + 109 - t);
            for d in 0..2 {
                put(ax + 4 - dx + d, y);
                put(ax + 6 + dx - d, y);
            }
        }
        for t in 0..110 {
            for d in 0..3 {
                put(450 + d, 80 + t);
            }
        }
        let labels = crate::filters::components::label(&ink);
        let seg = segment_sheet(&labels, 1.0, (w as u32, h as u32), 0.15, &[]);
        let arrow = seg
            .glyphs
            .iter()
            .find(|g| g.bbox.x0 >= 300 && g.bbox.x1 < 400);
        let arrow = arrow.expect("the thin ↓ is a glyph");
        assert!(arrow.bbox.height() as f64 / arrow.bbox.width() as f64 > 9.0);
        assert!(
            seg.glyphs.iter().all(|g| g.bbox.x0 < 440),
            "the line is not a glyph"
        );
        assert!(seg.rejected.iter().any(|b| b.x0 >= 440));
        assert_eq!(seg.glyphs.len(), 4);
    }

    #[test]
    fn the_table_along_the_frame_does_not_swallow_the_arrows() {
        // A sheet that fills the frame leaves the table as thick bands along its edges. A band is
        // far bigger than any glyph, so its own gap would reach the arrows and chain all of them
        // into one group the size of the page, rejected whole.
        let (w, h) = (600, 400);
        let mut ink = Plane::from_fn(w, h, |x, y| u8::from(x < 14 || y >= h - 14));
        for x0 in [34, 114, 194] {
            for t in 0..40 {
                for d in 0..3 {
                    ink[(x0 + t, 300 + d)] = 1;
                    ink[(x0 + t, 357 + d)] = 1;
                }
            }
            for t in 0..60 {
                for d in 0..3 {
                    ink[(x0 + d, 300 + t)] = 1;
                    ink[(x0 + 37 + d, 300 + t)] = 1;
                }
            }
        }
        let labels = crate::filters::components::label(&ink);
        let seg = segment_sheet(&labels, 1.0, (w as u32, h as u32), 0.15, &[]);
        let mut xs: Vec<u32> = seg.glyphs.iter().map(|g| g.bbox.x0).collect();
        xs.sort_unstable();
        assert_eq!(xs, vec![34, 114, 194]);
    }

    proptest::proptest! {
        /// Whether a component hugs the outline comes out the same from the block map as from
        /// the pixel mask that repeats it, and the pixel mask's count over runs is the count
        /// over the label picture.
        #[test]
        fn outline_by_blocks_matches_the_pixel_mask(
            w in 1usize..40, h in 1usize..40, block in 1usize..6,
            bits in proptest::collection::vec(proptest::prelude::any::<bool>(), 40 * 40),
            blocks in proptest::collection::vec(proptest::prelude::any::<bool>(), 40 * 40),
        ) {
            let ink = Plane::from_fn(w, h, |x, y| u8::from(bits[y * w + x]));
            let (bw, bh) = (w.div_ceil(block), h.div_ceil(block));
            let inner_blocks = Plane::from_fn(bw, bh, |x, y| u8::from(blocks[y * bw + x]));
            let inner = Plane::from_fn(w, h, |x, y| inner_blocks[(x / block, y / block)]);
            let labels = crate::filters::components::label(&ink);
            let mut inside = vec![0u64; labels.components.len() + 1];
            for (&l, &m) in labels.labels.as_slice().iter().zip(inner.as_slice()) {
                if l != 0 && m != 0 {
                    inside[l as usize] += 1;
                }
            }
            let want: Vec<bool> = labels
                .components
                .iter()
                .enumerate()
                .map(|(k, c)| 2 * inside[k + 1] < c.area as u64)
                .collect();
            proptest::prop_assert_eq!(&super::on_outline(&labels, &inner), &want);
            proptest::prop_assert_eq!(
                &super::on_outline_blocks(&labels, &inner_blocks, block),
                &want
            );
        }

        /// Counting line pixels component by component inside their boxes gives what runs over
        /// the whole picture give.
        #[test]
        fn line_pixels_by_component_match_the_picture_wide_count(
            w in 1usize..40, h in 1usize..40,
            bits in proptest::collection::vec(proptest::prelude::any::<bool>(), 40 * 40),
            long in 2u16..8, thin in 1u16..4,
        ) {
            let ink = Plane::from_fn(w, h, |x, y| u8::from(bits[y * w + x]));
            let labels = crate::filters::components::label(&ink);
            let lab = labels.labels.as_slice();
            let run = |horizontal: bool| {
                let mut out = vec![0u16; w * h];
                let (lines, len) = if horizontal { (h, w) } else { (w, h) };
                let at = |line: usize, k: usize| if horizontal { line * w + k } else { k * w + line };
                for line in 0..lines {
                    let mut k = 0;
                    while k < len {
                        let k0 = k;
                        while k < len && lab[at(line, k)] != 0 {
                            k += 1;
                        }
                        for kk in k0..k {
                            out[at(line, kk)] = (k - k0) as u16;
                        }
                        k += usize::from(k == k0);
                    }
                }
                out
            };
            let (hrun, vrun) = (run(true), run(false));
            let n = labels.components.len();
            let (mut hl, mut vl) = (vec![0u32; n], vec![0u32; n]);
            for i in 0..w * h {
                if lab[i] == 0 {
                    continue;
                }
                let k = lab[i] as usize - 1;
                if hrun[i] >= long && vrun[i] <= thin {
                    hl[k] += 1;
                } else if vrun[i] >= long && hrun[i] <= thin {
                    vl[k] += 1;
                }
            }
            proptest::prop_assert_eq!(super::line_pixel_counts(&labels, long, thin), (hl, vl));
        }
    }

    fn g(x0: u32, y0: u32, x1: u32, y1: u32, area: u64) -> Group {
        Group {
            bbox: BBox::new(x0, y0, x1, y1),
            area,
            members: vec![x0 + 1],
        }
    }

    #[test]
    fn merges_detached_head_not_neighbours() {
        // Shaft, a detached head 5 px above it, and a neighbour arrow 30 px to the right.
        let groups = vec![
            g(45, 40, 55, 140, 1000),
            g(30, 10, 70, 35, 300),
            g(100, 10, 140, 140, 1300),
        ];
        let m = merge_groups(groups, 0.15, None);
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].bbox, BBox::new(30, 10, 70, 140));
    }
}
