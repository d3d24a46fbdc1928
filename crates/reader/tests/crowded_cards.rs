//! Cards pushed together on a small table — edge to edge, or one lying over the next — are one
//! bright region for the layout. Each card's arrow is still read, and the seams where the
//! cards meet are not read as ink. The photos are generated as `hpl synth sheets --mode cards
//! --spacing crowded` writes them (tuning sets, seeds 8 and 9). A reading of cards pushed
//! together says so (`cards_touch`), and one of cards lying apart does not.
use hpl_core::LayoutMode;
use hpl_reader::{Model, Reader};
use hpl_synth::{CardSpacing, Hand};

/// What a page's reading is checked on: the program read, the program drawn, and whether the
/// reading says that cards touch.
struct Read {
    read: Vec<String>,
    drawn: Vec<String>,
    cards_touch: bool,
}

/// Reads page `index` of the set of `hand`, `set_seed`, `mode` and `spacing`, encoded as the
/// set's file is.
fn read_page(
    hand: Hand,
    set_seed: u64,
    index: usize,
    mode: Option<LayoutMode>,
    spacing: CardSpacing,
) -> Read {
    let seed = hpl_synth::page_seed(set_seed, index);
    let (img, truth) = hpl_synth::render_page_spaced(hand, seed, mode, spacing);
    assert_eq!(truth.mode, LayoutMode::Cards, "page {index}");
    assert_eq!(
        truth.tags.iter().any(|t| t == "cards:crowded"),
        spacing == CardSpacing::Crowded,
        "{:?}",
        truth.tags
    );
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, hpl_synth::page_quality(seed))
        .encode_image(&img)
        .expect("encoding into memory");
    let reader = Reader::new(Model::shipped().unwrap());
    let reading = reader.read_bytes(&jpeg, None).unwrap();
    let ids = |symbols: Vec<hpl_core::Symbol>| symbols.iter().map(|s| s.id().to_string()).collect();
    Read {
        read: ids(reading.program().symbols),
        drawn: ids(truth.program().symbols),
        cards_touch: reading.cards_touch,
    }
}

/// Reads page `index` of the crowded set of `hand` and `set_seed`.
fn read_crowded(hand: Hand, set_seed: u64, index: usize) -> Read {
    read_page(
        hand,
        set_seed,
        index,
        Some(LayoutMode::Cards),
        CardSpacing::Crowded,
    )
}

#[test]
fn cards_pushed_into_one_region_each_give_their_arrow() {
    // Rows of cards edge to edge and overlapping, several to a region: each region used to
    // give one arrow, its largest, and these photos were wrong with nothing flagged.
    for index in [3, 15, 59] {
        let page = read_crowded(Hand::First, 8, index);
        assert_eq!(page.read, page.drawn, "page {index}");
        assert!(
            page.cards_touch,
            "page {index}: the reading says the cards touch"
        );
    }
}

#[test]
fn the_seams_between_pushed_cards_do_not_join_their_arrows() {
    // A region of cards whose meeting edges binarise as lines that joined the arrows into
    // one mark; with the seams taken out each arrow stands alone.
    for index in [42, 56] {
        let page = read_crowded(Hand::Second, 9, index);
        assert_eq!(page.read, page.drawn, "page {index}");
        assert!(
            page.cards_touch,
            "page {index}: the reading says the cards touch"
        );
    }
}

#[test]
fn cards_the_layout_sees_pushed_together_are_told_to_lie_apart() {
    // Rows of cards pushed together into one bright region several cards large, which the
    // layout does not take for a card (seed 8, pages 34 and 57), or into a card region much
    // larger than the others that gives one arrow (seed 8, pages 20 and 48; seed 9, page 13):
    // arrows go unread, so the reading says that the cards touch.
    for (hand, set_seed, index) in [
        (Hand::First, 8, 34),
        (Hand::First, 8, 57),
        (Hand::First, 8, 20),
        (Hand::First, 8, 48),
        (Hand::Second, 9, 13),
    ] {
        let page = read_crowded(hand, set_seed, index);
        assert!(page.cards_touch, "seed {set_seed}, page {index}");
    }
}

#[test]
fn cards_lying_apart_do_not_say_they_touch() {
    // Card photos of the second hand's tuning set (seed 35), cards a finger's width apart or
    // more.
    for index in [3, 5, 13, 17, 18, 19] {
        let page = read_page(Hand::Second, 35, index, None, CardSpacing::Apart);
        assert!(!page.cards_touch, "page {index}");
    }
}
