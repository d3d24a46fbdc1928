//! `collect` files what `hpl read` sees: the same reading path, so the same symbols.
use hpl_core::GroundTruth;
use hpl_reader::{Model, Reader};

#[test]
fn collect_and_read_see_the_same_symbols_on_a_phone_photo() {
    // A phone-size photo that the reader reads at its first look (a quarter of its size); at
    // the default working size alone the page shows another number of glyphs, so a collector
    // reading it some other way would file other glyphs, or refuse the program.
    let (image, _) = hpl_synth::render_page_sized(hpl_synth::page_seed(45, 27), None, 4032, 3024);
    let dir = tempfile::tempdir().unwrap();
    let photo = dir.path().join("phone.jpg");
    image.save(&photo).unwrap();
    let reader = Reader::new(Model::shipped().unwrap());
    let reading = reader.read_file(&photo, None).unwrap();
    assert!(
        reading.photo.rgb.width() < 1600,
        "the photo is read at its first look"
    );

    let out = dir.path().join("collected");
    let collected = hpl_lab::collect::collect(&reader, &photo, &reading.program(), None, &out)
        .expect("the program read is the program collected");
    assert_eq!(collected.glyphs.len(), reading.symbols.len());
    assert!(collected.disagreements.is_empty());
    let truth: GroundTruth =
        serde_json::from_str(&std::fs::read_to_string(&collected.page).unwrap()).unwrap();
    let boxes: Vec<_> = truth.symbols.iter().map(|s| (s.class, s.bbox)).collect();
    let read: Vec<_> = reading.symbols.iter().map(|s| (s.class, s.bbox)).collect();
    assert_eq!(boxes, read);
    for (file, symbol) in collected.glyphs.iter().zip(&reading.symbols) {
        let filed = image::open(file).unwrap().to_luma8();
        let ink = filed.pixels().filter(|p| p[0] < 128).count();
        let mask = symbol.mask.pixels().filter(|p| p[0] > 127).count();
        assert_eq!(ink, mask, "{} is the mask that was read", file.display());
    }
}
