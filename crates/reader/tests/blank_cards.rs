//! A card the layout finds but whose arrow does not come out (drawn too faint or too small) is
//! reported, so that the program's missing arrow is not silent.
use hpl_core::LayoutMode;
use hpl_reader::{Model, Reader};
use image::{Rgb, RgbImage};

/// A picture as a JPEG, the way a phone sends it.
fn jpeg(img: &RgbImage) -> Vec<u8> {
    let mut out = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 92)
        .encode_image(img)
        .expect("encoding into memory");
    out
}

#[test]
fn a_card_whose_arrow_is_gone_is_named_and_the_rest_are_read() {
    let reader = Reader::new(Model::shipped().unwrap());
    let (mut img, truth) =
        hpl_synth::render_page_by(hpl_synth::Hand::First, SEED, Some(LayoutMode::Cards));
    let before = reader.read_bytes(&jpeg(&img), None).unwrap();
    assert_eq!(
        before.program(),
        truth.program(),
        "the page reads right as drawn"
    );
    assert!(before.blank_cards.is_empty(), "{:?}", before.blank_cards);
    // The second card's arrow rubbed out: its box, and a margin, painted in the paper just
    // outside it.
    let gone = truth.symbols[1].bbox;
    let m = 6;
    let paper = *img.get_pixel(gone.x0.saturating_sub(m + 2), gone.y0.saturating_sub(m + 2));
    for y in gone.y0.saturating_sub(m)..(gone.y1 + m).min(img.height()) {
        for x in gone.x0.saturating_sub(m)..(gone.x1 + m).min(img.width()) {
            img.put_pixel(x, y, Rgb(paper.0));
        }
    }
    let after = reader.read_bytes(&jpeg(&img), None).unwrap();
    let mut rest = truth.program().symbols;
    rest.remove(1);
    assert_eq!(after.program().symbols, rest);
    assert_eq!(after.blank_cards.len(), 1, "{:?}", after.blank_cards);
    let (cx, cy) = gone.center();
    let card = after.blank_cards[0];
    assert!(
        (card.x0 as f64) < cx
            && cx < card.x1 as f64
            && (card.y0 as f64) < cy
            && cy < card.y1 as f64,
        "{card:?} holds the rubbed-out arrow at ({cx}, {cy})"
    );
}

/// A page of six cards on a dark table, pencil on plain paper, that reads right.
const SEED: u64 = 5;
