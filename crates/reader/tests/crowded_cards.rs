//! Cards pushed together on a small table — edge to edge, or one lying over the next — are one
//! bright region for the layout. Each card's arrow is still read, and the seams where the
//! cards meet are not read as ink. The photos are generated as `hpl synth sheets --mode cards
//! --spacing crowded` writes them (tuning sets, seeds 8 and 9).
use hpl_core::LayoutMode;
use hpl_reader::{Model, Reader};
use hpl_synth::{CardSpacing, Hand};

/// Reads page `index` of the crowded set of `hand` and `set_seed`, encoded as the set's file is.
fn read_crowded(hand: Hand, set_seed: u64, index: usize) -> (Vec<String>, Vec<String>) {
    let seed = hpl_synth::page_seed(set_seed, index);
    let (img, truth) =
        hpl_synth::render_page_spaced(hand, seed, Some(LayoutMode::Cards), CardSpacing::Crowded);
    assert!(
        truth.tags.iter().any(|t| t == "cards:crowded"),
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
    (ids(reading.program().symbols), ids(truth.program().symbols))
}

#[test]
fn cards_pushed_into_one_region_each_give_their_arrow() {
    // Rows of cards edge to edge and overlapping, several to a region: each region used to
    // give one arrow, its largest, and these photos were wrong with nothing flagged.
    for index in [3, 15, 59] {
        let (read, drawn) = read_crowded(Hand::First, 8, index);
        assert_eq!(read, drawn, "page {index}");
    }
}

#[test]
fn the_seams_between_pushed_cards_do_not_join_their_arrows() {
    // A region of cards whose meeting edges binarise as lines that joined the arrows into
    // one mark; with the seams taken out each arrow stands alone.
    for index in [42, 56] {
        let (read, drawn) = read_crowded(Hand::Second, 9, index);
        assert_eq!(read, drawn, "page {index}");
    }
}
