//! Preprocessing: flat-field the light, map ink (colour-aware), binarise, tidy.
//!
//! 1. **Background (paper) estimate** ([`strength`]). The image is cut into square blocks
//!    (`block` ≈ long side / 200, 8 px at 1600 px) and the per-channel *maximum* of each block
//!    is kept ([`blocks`]): ink and thin rulings are darker than paper, so a block maximum sees
//!    the paper as long as any paper shows in the block. A grey *closing* (max filter, then min
//!    filter, over `window` pixels: long side / 16 ≈ 100 px for photos, wider than any felt-tip
//!    stroke or filled head) removes blocks that are fully inked, and two 3×3 box means smooth
//!    the result: the classic "estimate the paper by a large max filter" flat-field, at 1/64 of
//!    the cost. The min filter keeps the steps of broad shadows, into which a plain max filter
//!    smears the lit paper (the shadow's edge then binarises as a huge blob).
//!
//!    Once a photo is known to show a *sheet*, the estimate is [`strength::Background::Median`]:
//!    the *lower* of the closing and a robust estimate — the upper quartile of each block (paper
//!    covers well over a quarter of a block even on squared paper, where the median lets grid
//!    lines binarise), then the median over the same window. The closing follows the brightest
//!    pixels, and JPEG rings a bright halo (chroma overshoot) around strong coloured strokes: on
//!    cream paper a row of blue felt-tip arrows lifts the background of its whole row, which then
//!    binarises as one black bar. The median alone fails at the edges of broad shadows (it
//!    follows whichever side fills most of the window); the lower of the two never makes paper
//!    look darker than the closing does. Cards keep the closing: near a small card's edge the
//!    window holds as much table as card.
//! 2. **Ink strength** at each pixel is `max over R,G,B of (bg_c − I_c) / bg_c`: darkness
//!    relative to the local paper in the channel where the ink is darkest. Grey pencil darkens
//!    all three channels a little; red felt-tip darkens G and B a lot; yellow darkens B. Dividing
//!    by the local background makes the measure independent of the light (shadowed paper has the
//!    same ratio as lit paper) and of a pastel card's colour.
//! 3. **Binarisation** by hysteresis on the strength ([`binarise`]): the paper's level and noise
//!    are measured from the histogram *of the region of interest only* (the sheet or the card
//!    interiors, from the layout: a whole-frame histogram is dominated by table texture, which
//!    pushes the thresholds to their caps and erases all pencil), median `m` and MAD `σ`;
//!    `low = max(16, m + 3.5σ)` and `high = max(34, m + 7σ, 1.6·low)`. Seeds need 7σ, so noise
//!    never seeds; growth through 3.5σ pixels only adds a pixel or two around strokes. Pixels
//!    above `high` seed strokes, which grow through pixels above `low` (8-connected): faint,
//!    grainy pencil survives because its darker grains seed the stroke and its lighter grains
//!    join it, while isolated JPEG noise and paper texture never reach `high`. The absolute
//!    floors (16/255 ≈ 6 %, 34/255 ≈ 13 % darker than the paper; faint pencil peaks at 40–75)
//!    are the global contrast floor that makes a blank page produce no ink at all.
//!
//!    On a sheet the thresholds are measured **tile by tile** ([`binarise::binarise_tiled`],
//!    4×4 tiles, blended bilinearly, never below the global ones): a broad shadow's edge or a
//!    grainy corner binarises as noise under global thresholds; measured locally, that tile gets
//!    its own, higher ones (letting clean tiles go *below* the global thresholds binarises the
//!    grid of squared paper). Then [`binarise::trim_halos`] cuts, mark by mark, pixels weaker
//!    than 20 % of the mark's own 90th-percentile strength (never above the seed threshold):
//!    JPEG ringing and blur around bold felt-tip glue neighbouring arrows into one blob.
//!
//!    Cards binarise the strength blurred over 3×3 (`filters::binomial`, weights that keep half
//!    of a 1 px line): pixel by pixel, paper grain and JPEG noise break faint pencil into specks.
//!    (Sheets do not: the blur leaves remnants of aliased rulings that join a glyph on ruled
//!    paper.)
//! 4. **Morphology**: a 3×3 closing fills pinholes and grain gaps in strokes and smooths edges;
//!    no opening (it would erase 1–2 px ballpoint lines) — specks are removed later by size,
//!    relative to the other marks on the page.

pub(crate) mod binarise;
pub(crate) mod blocks;
pub(crate) mod strength;
