//! The first look: a large photo is read at a quarter of its size first, and again at the
//! default size only when the classifier doubts that reading (`Reader::first_look`,
//! `Reader::look_again_below`).
use hpl_core::LayoutMode;
use hpl_reader::{Model, ReadError, Reader};
use image::codecs::jpeg::JpegEncoder;
use std::sync::OnceLock;

/// A synthetic phone-size sheet (4032×3024 JPEG) and its program.
fn phone_photo() -> &'static (Vec<u8>, hpl_core::Program) {
    static PHOTO: OnceLock<(Vec<u8>, hpl_core::Program)> = OnceLock::new();
    PHOTO.get_or_init(|| {
        let (jpeg, truth) = hpl_synth::phone_jpeg(7, Some(LayoutMode::Sheet));
        (jpeg, truth.program())
    })
}

/// A reader that flags, and looks again at, every symbol below `threshold` (the model's
/// unsure threshold and the first look's rule alike).
fn reader_with_unsure_below(threshold: f64) -> Reader {
    let mut model = Model::shipped().expect("shipped model");
    model.unsure_below = threshold;
    let mut reader = Reader::new(model);
    reader.look_again_below = threshold;
    reader
}

#[test]
fn a_sure_first_look_is_the_reading() {
    let (jpeg, program) = phone_photo();
    // Nothing is unsure: the first look (1008×756) is kept.
    let reading = reader_with_unsure_below(0.0)
        .read_bytes(jpeg, None)
        .expect("read");
    assert_eq!(reading.photo.rgb.dimensions(), (1008, 756));
    assert_eq!(&reading.program(), program);
    // Boxes are still in the photo's own pixels.
    assert!(reading.symbols.iter().any(|s| s.bbox.x1 > 1600));
}

#[test]
fn an_unsure_first_look_is_read_again_at_the_default_size() {
    let (jpeg, program) = phone_photo();
    // Everything is unsure: the photo is read again at 1600×1200.
    let reading = reader_with_unsure_below(1.01)
        .read_bytes(jpeg, None)
        .expect("read");
    assert_eq!(reading.photo.rgb.dimensions(), (1600, 1200));
    assert_eq!(&reading.program(), program);
    assert!(reading.symbols.iter().all(|s| s.unsure));
}

#[test]
fn without_a_first_look_the_photo_is_read_once_at_the_default_size() {
    let (jpeg, _) = phone_photo();
    let mut reader = reader_with_unsure_below(0.0);
    reader.first_look = None;
    let reading = reader.read_bytes(jpeg, None).expect("read");
    assert_eq!(reading.photo.rgb.dimensions(), (1600, 1200));
}

#[test]
fn a_photo_already_at_working_size_has_one_look() {
    let (image, _) = hpl_synth::render_page_sized(3, Some(LayoutMode::Sheet), 1600, 1200);
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("encode");
    // Everything is unsure, but the photo is already at the default size: its one reading is
    // final, unsure symbols and all.
    let reading = reader_with_unsure_below(1.01)
        .read_bytes(&png, None)
        .expect("read");
    assert_eq!(reading.photo.rgb.dimensions(), (1600, 1200));
    assert!(reading.symbols.iter().all(|s| s.unsure));
}

#[test]
fn a_blank_phone_photo_says_no_arrows_after_both_looks() {
    let blank = image::RgbImage::from_pixel(4032, 3024, image::Rgb([235, 232, 228]));
    let mut jpeg = Vec::new();
    JpegEncoder::new_with_quality(&mut jpeg, 90)
        .encode_image(&blank)
        .expect("encode");
    match Reader::new(Model::shipped().unwrap()).read_bytes(&jpeg, None) {
        // The empty reading kept for the overlay is the second look's, at the default size.
        Err(ReadError::NoArrows(reading)) => {
            assert_eq!(reading.photo.rgb.dimensions(), (1600, 1200))
        }
        other => panic!("expected no arrows, got {other:?}"),
    }
}

#[test]
fn the_unsure_threshold_changes_the_flags_not_the_looks() {
    let (jpeg, _) = phone_photo();
    // Everything flagged unsure, but the classifier sure enough: one look, at 1008×756.
    let mut model = Model::shipped().expect("shipped model");
    model.unsure_below = 1.01;
    let mut reader = Reader::new(model);
    reader.look_again_below = 0.0;
    let reading = reader.read_bytes(jpeg, None).expect("read");
    assert_eq!(reading.photo.rgb.dimensions(), (1008, 756));
    assert!(reading.symbols.iter().all(|s| s.unsure));
}
