//! A card that barely stands out from the table (a grey card on a grey table in a shadow, a
//! yellow card on light wood) is not found by the layout, and its arrow is missing from the
//! program. The reading points at the place in the row where it lies (`unfound_cards`), so the
//! missing arrow is not silent. The photos are generated as `hpl synth sheets --seed 6` and
//! `--hand second --seed 35` write them (tuning sets).
use hpl_core::{BBox, GroundTruth, LayoutMode};
use hpl_reader::{Model, Reader, Reading};
use hpl_synth::{CardSpacing, Hand};

/// Reads page `index` of the set of `hand` and `set_seed` (both layouts), encoded as the set's
/// file is; the reading and what was drawn.
fn read_page(hand: Hand, set_seed: u64, index: usize) -> (Reading, GroundTruth) {
    let seed = hpl_synth::page_seed(set_seed, index);
    let (img, truth) = hpl_synth::render_page_spaced(hand, seed, None, CardSpacing::Apart);
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, hpl_synth::page_quality(seed))
        .encode_image(&img)
        .expect("encoding into memory");
    let reader = Reader::new(Model::shipped().unwrap());
    (reader.read_bytes(&jpeg, None).unwrap(), truth)
}

fn holds(place: &BBox, drawn: &BBox) -> bool {
    let (cx, cy) = drawn.center();
    (place.x0 as f64) < cx && cx < place.x1 as f64 && (place.y0 as f64) < cy && cy < place.y1 as f64
}

#[test]
fn a_card_the_layout_missed_is_pointed_at_where_its_arrow_lies() {
    // Seed 6, page 75: a grey card in the shadow on a grey table; page 116: a yellow card on
    // light wood.
    for index in [75, 116] {
        let (reading, truth) = read_page(Hand::First, 6, index);
        assert_eq!(truth.mode, LayoutMode::Cards, "page {index}");
        assert_eq!(reading.mode, LayoutMode::Cards, "page {index}");
        assert_eq!(
            reading.unfound_cards.len(),
            1,
            "page {index}: {:?}",
            reading.unfound_cards
        );
        let place = reading.unfound_cards[0];
        // The place holds a drawn arrow that no symbol read covers.
        let unread: Vec<&BBox> = truth
            .symbols
            .iter()
            .map(|s| &s.bbox)
            .filter(|d| !reading.symbols.iter().any(|s| s.bbox.iou(d) > 0.2))
            .collect();
        assert!(
            unread.iter().any(|d| holds(&place, d)),
            "page {index}: {place:?} holds none of the arrows not read: {unread:?}"
        );
    }
}

#[test]
fn cards_all_found_point_at_no_place() {
    // Second hand, seed 35: photos of cards lying apart, every card found.
    for index in [3, 5, 13, 17, 18, 19] {
        let (reading, truth) = read_page(Hand::Second, 35, index);
        assert_eq!(truth.mode, LayoutMode::Cards, "page {index}");
        assert_eq!(
            reading.symbols.len(),
            truth.symbols.len(),
            "page {index}: every card gives its arrow"
        );
        assert!(
            reading.unfound_cards.is_empty(),
            "page {index}: {:?}",
            reading.unfound_cards
        );
    }
}

#[test]
fn on_a_checked_tablecloth_no_place_is_pointed_at() {
    // Seed 6, page 158: two cards on red and white checks, whose edges are as straight as a
    // card's. The reading says that the table can hide cards instead.
    let (reading, _) = read_page(Hand::First, 6, 158);
    assert!(reading.busy_table);
    assert!(
        reading.unfound_cards.is_empty(),
        "{:?}",
        reading.unfound_cards
    );
}
