//! Speed of reading a phone photo, stage by stage.
//!
//! The photo is a synthetic 4032×3024 sheet encoded as a quality-90 JPEG, the size a phone takes.
//! `decode_full_size` is the floor: decoding that JPEG at full resolution with the
//! `image` crate. The pipeline instead decodes at reduced scale in the DCT domain (`hpl-jpeg`).
//! Run with `cargo bench -p hpl-reader`.

use hpl_core::LayoutMode;
use hpl_reader::{Model, Reader};
use std::sync::OnceLock;

fn main() {
    divan::main();
}

struct Fixture {
    jpeg: Vec<u8>,
    reader: Reader,
    /// What the reader's first look decodes with (the stage entries time that path).
    first_look: hpl_vision::LoadOptions,
}

fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let (jpeg, truth) = hpl_synth::phone_jpeg(7, Some(LayoutMode::Sheet));
        let reader = Reader::new(Model::shipped().expect("shipped model"));
        // A fast reading is only worth timing if it is right.
        let read = reader
            .read_bytes(&jpeg, None)
            .expect("read the benchmark photo");
        assert_eq!(
            read.program(),
            truth.program(),
            "the benchmark photo is read wrong"
        );
        let first_look = hpl_vision::LoadOptions {
            min_long_side: reader.first_look.expect("a first look by default"),
            ..reader.load_options.clone()
        };
        // Say which path `read_whole_photo` times: the first look alone, or both looks (the
        // reading is then at the default working size).
        let working = read.photo.rgb.width().max(read.photo.rgb.height());
        let default = hpl_vision::working_long_side_for(4032, &reader.load_options);
        eprintln!(
            "benchmark photo: {}",
            if working < default {
                "read at its first look"
            } else {
                "read twice (the first look was unsure)"
            }
        );
        Fixture {
            jpeg,
            reader,
            first_look,
        }
    })
}

/// The floor: a full-size decode of the phone JPEG. (30 samples here and for the read, whose
/// time varies more: it uses both cores, and on a shared host the second one is not always
/// there.)
#[divan::bench(sample_count = 30)]
fn decode_full_size() -> image::DynamicImage {
    image::load_from_memory(divan::black_box(&fixture().jpeg)).expect("decode")
}

/// Entropy decoding alone sets a floor under any reduced-scale decode: at 1/8 scale
/// `jpeg-decoder` still reads every Huffman-coded coefficient and only skips most of the IDCT.
/// This is that decode at 1/8 (504×378), with nothing else.
#[divan::bench(sample_count = 10)]
fn decode_eighth_scale() -> usize {
    let mut decoder = jpeg_decoder::Decoder::new(divan::black_box(&fixture().jpeg[..]));
    decoder.read_info().expect("header");
    decoder.scale(504, 378).expect("scale");
    decoder.decode().expect("decode").len()
}

/// The phone JPEG decoded by `hpl-jpeg` at `scale`: the number of pixel bytes.
fn decode_with_hpl_jpeg(scale: hpl_jpeg::Scale) -> usize {
    hpl_jpeg::decode(divan::black_box(&fixture().jpeg), scale, u64::MAX)
        .expect("decode")
        .1
        .pixels
        .len()
}

/// `hpl-jpeg` at 1/4 (1008×756), the decode of the first look.
#[divan::bench(sample_count = 10)]
fn decode_quarter_scale() -> usize {
    decode_with_hpl_jpeg(hpl_jpeg::Scale::Quarter)
}

/// `hpl-jpeg` at 1/2 (2016×1512), the decode at the default working size.
#[divan::bench(sample_count = 10)]
fn decode_half_scale() -> usize {
    decode_with_hpl_jpeg(hpl_jpeg::Scale::Half)
}

/// `hpl-jpeg` at 1/8: little more than its entropy decoding, the floor under its other scales.
#[divan::bench(sample_count = 10)]
fn decode_eighth_scale_hpl_jpeg() -> usize {
    decode_with_hpl_jpeg(hpl_jpeg::Scale::Eighth)
}

/// Stage 1 of the first look: decoding at reduced scale, EXIF orientation, downscaling to the
/// working size.
#[divan::bench(sample_count = 10)]
fn load_photo() -> hpl_vision::Photo {
    hpl_vision::load_photo(divan::black_box(&fixture().jpeg), &fixture().first_look).expect("load")
}

/// Stage 2 of the first look: preprocessing, segmentation and reading order.
#[divan::bench(sample_count = 10)]
fn analyse(bencher: divan::Bencher) {
    let photo = hpl_vision::load_photo(&fixture().jpeg, &fixture().first_look).expect("load");
    bencher.bench(|| hpl_vision::analyse(divan::black_box(&photo), None).expect("analyse"));
}

/// Stage 3 of the first look: masking, features and classification of every glyph, one
/// after the other.
#[divan::bench(sample_count = 10)]
fn classify_glyphs(bencher: divan::Bencher) {
    let reader = &fixture().reader;
    let photo = hpl_vision::load_photo(&fixture().jpeg, &fixture().first_look).expect("load");
    let page = hpl_vision::analyse(&photo, None).expect("analyse");
    bencher.bench(|| {
        page.glyphs
            .iter()
            .map(|g| {
                reader
                    .classify_glyph(&photo.rgb, divan::black_box(g))
                    .expect("classify")
            })
            .collect::<Vec<_>>()
    });
}

/// One glyph: masking, features and classification.
#[divan::bench(sample_count = 50)]
fn classify_one_glyph(bencher: divan::Bencher) {
    let reader = &fixture().reader;
    let photo = hpl_vision::load_photo(&fixture().jpeg, &fixture().first_look).expect("load");
    let page = hpl_vision::analyse(&photo, None).expect("analyse");
    let glyph = &page.glyphs[0];
    bencher.bench(|| {
        reader
            .classify_glyph(&photo.rgb, divan::black_box(glyph))
            .expect("classify")
    });
}

/// The whole of `hpl read` on the phone JPEG, bytes to program.
#[divan::bench(sample_count = 30)]
fn read_whole_photo() -> usize {
    fixture()
        .reader
        .read_bytes(divan::black_box(&fixture().jpeg), None)
        .expect("read")
        .symbols
        .len()
}

/// The same read, once, at the default working size (1600×1200: decoded at 1/2, then
/// resampled), as `hpl read` does when its first look is unsure.
#[divan::bench(sample_count = 10)]
fn read_whole_photo_at_1600() -> usize {
    let mut reader = fixture().reader.clone();
    reader.first_look = None;
    reader
        .read_bytes(divan::black_box(&fixture().jpeg), None)
        .expect("read")
        .symbols
        .len()
}
