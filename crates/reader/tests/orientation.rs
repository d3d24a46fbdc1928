//! Photos taken sideways or upside down with no EXIF tag: read turned back when the marks say
//! which way up they are, refused with a reason when they only say that the photo is sideways.
use hpl_core::{LayoutMode, Program};
use hpl_reader::orientation::Turn;
use hpl_reader::{Model, ReadError, Reader};
use image::RgbImage;

/// A synthetic page (first hand) and its program.
fn page(seed: u64, mode: LayoutMode) -> (RgbImage, Program) {
    let (img, truth) = hpl_synth::render_page_by(hpl_synth::Hand::First, seed, Some(mode));
    (img, truth.program())
}

/// `img` turned by `turn` as a JPEG without EXIF, the way a phone that did not know its way up
/// sends it.
fn turned_jpeg(img: &RgbImage, turn: Turn) -> Vec<u8> {
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90)
        .encode_image(&turn.apply(img))
        .expect("encoding into memory");
    jpeg
}

#[test]
fn a_page_turned_any_way_is_read_turned_back_with_boxes_on_the_photo_as_sent() {
    // Twenty symbols of all six kinds, ↱ and ↰ among them: only one way up makes them symbols.
    let (img, program) = page(1, LayoutMode::Sheet);
    let reader = Reader::new(Model::shipped().unwrap());
    let upright = reader
        .read_bytes(&turned_jpeg(&img, Turn::None), None)
        .unwrap();
    assert_eq!(upright.program(), program);
    assert_eq!(upright.turned, Turn::None);
    let (w, h) = img.dimensions();
    for turn in [Turn::Right, Turn::Half, Turn::Left] {
        let reading = reader.read_bytes(&turned_jpeg(&img, turn), None).unwrap();
        assert_eq!(reading.program(), program, "turned {turn:?}");
        // Read turned back: the turn that undoes the photo's.
        assert_eq!(
            (reading.turned.quarters() + turn.quarters()) % 4,
            0,
            "turned {turn:?}, read turned {:?}",
            reading.turned
        );
        // The boxes are on the photo as it was sent: turned back with it, they are the
        // upright reading's boxes (to a few pixels: the photo was encoded again).
        for (s, u) in reading.symbols.iter().zip(&upright.symbols) {
            let back = turn.unturn_box(s.bbox, w, h);
            let (a, b) = (back.center(), u.bbox.center());
            assert!(
                (a.0 - b.0).abs() < 6.0 && (a.1 - b.1).abs() < 6.0,
                "turned {turn:?}: {back:?} vs {:?}",
                u.bbox
            );
        }
        // The masks are upright, as training glyphs are.
        assert_eq!(
            reading.symbols[0].mask.dimensions(),
            upright.symbols[0].mask.dimensions()
        );
    }
}

#[test]
fn a_phone_size_photo_turned_is_read_turned_back_after_its_first_look() {
    // 4032×3024, as a phone takes it: read first at a quarter of its size (`Reader::first_look`),
    // and here that first look is final whatever its doubt: it is checked for its way up like
    // any other reading.
    let (img, truth) = hpl_synth::render_page_sized(1, Some(LayoutMode::Sheet), 4032, 3024);
    let mut reader = Reader::new(Model::shipped().unwrap());
    reader.look_again_below = 0.0;
    let upright = reader
        .read_bytes(&turned_jpeg(&img, Turn::None), None)
        .unwrap();
    assert_eq!(upright.program(), truth.program());
    let reading = reader
        .read_bytes(&turned_jpeg(&img, Turn::Right), None)
        .unwrap();
    assert_eq!(
        reading.photo.rgb.dimensions(),
        (756, 1008),
        "read at the first look's size"
    );
    assert_eq!(reading.turned, Turn::Left);
    assert_eq!(reading.program(), truth.program());
}

#[test]
fn a_sideways_page_that_does_not_say_which_way_is_refused_with_a_reason() {
    // ↑ ↓ ↺ on cards: turned a quarter either way they read as well (↑ and ↓ swap, ↺ stays),
    // so nothing tells left from right.
    let (img, program) = page(27, LayoutMode::Cards);
    assert!(program.symbols.iter().all(|s| !matches!(
        s,
        hpl_core::Symbol::ForwardRight | hpl_core::Symbol::ForwardLeft
    )));
    let reader = Reader::new(Model::shipped().unwrap());
    let err = reader
        .read_bytes(&turned_jpeg(&img, Turn::Right), None)
        .unwrap_err();
    assert!(matches!(err, ReadError::Sideways), "{err}");
    assert!(err.to_string().contains("sideways"), "{err}");
    // Without the check, it is read as it is: a wrong program, every symbol in doubt or not.
    let unchecked = Reader {
        check_orientation: false,
        ..reader
    };
    let reading = unchecked
        .read_bytes(&turned_jpeg(&img, Turn::Right), None)
        .unwrap();
    assert_ne!(reading.program(), program);
}
