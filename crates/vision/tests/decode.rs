//! Decoding tests: orientation, limits, damaged input.

use hpl_vision::*;
use image::codecs::jpeg::JpegEncoder;
use image::{Rgb, RgbImage};

fn jpeg(img: &RgbImage) -> Vec<u8> {
    let mut out = Vec::new();
    JpegEncoder::new_with_quality(&mut out, 90)
        .encode_image(img)
        .unwrap();
    out
}

/// Splices an APP1 Exif segment with the given orientation right after SOI.
fn with_orientation(jpeg: &[u8], orientation: u16) -> Vec<u8> {
    let mut tiff = Vec::new();
    tiff.extend_from_slice(b"II*\0");
    tiff.extend_from_slice(&8u32.to_le_bytes()); // IFD offset
    tiff.extend_from_slice(&1u16.to_le_bytes()); // one entry
    tiff.extend_from_slice(&0x0112u16.to_le_bytes()); // Orientation
    tiff.extend_from_slice(&3u16.to_le_bytes()); // SHORT
    tiff.extend_from_slice(&1u32.to_le_bytes()); // count
    tiff.extend_from_slice(&orientation.to_le_bytes());
    tiff.extend_from_slice(&[0, 0]);
    tiff.extend_from_slice(&0u32.to_le_bytes()); // next IFD
    let mut payload = b"Exif\0\0".to_vec();
    payload.extend_from_slice(&tiff);
    let mut out = jpeg[..2].to_vec();
    out.extend_from_slice(&[0xFF, 0xE1]);
    out.extend_from_slice(&((payload.len() + 2) as u16).to_be_bytes());
    out.extend_from_slice(&payload);
    out.extend_from_slice(&jpeg[2..]);
    out
}

fn marked(w: u32, h: u32) -> RgbImage {
    // White with a dark block in the top-left corner.
    let mut img = RgbImage::from_pixel(w, h, Rgb([250, 250, 250]));
    for y in 0..h / 4 {
        for x in 0..w / 4 {
            img.put_pixel(x, y, Rgb([0, 0, 0]));
        }
    }
    img
}

#[test]
fn exif_orientation_6_rotates() {
    let bytes = with_orientation(&jpeg(&marked(400, 200)), 6);
    let p = load_photo(&bytes, &LoadOptions::default()).unwrap();
    assert_eq!((p.rgb.width(), p.rgb.height()), (200, 400));
    assert_eq!((p.original_width, p.original_height), (200, 400));
    // Rotated 90° clockwise: the dark corner moves to the top-right.
    assert!(p.rgb.get_pixel(190, 10).0[0] < 60);
    assert!(p.rgb.get_pixel(10, 10).0[0] > 200);
}

/// The same through the reduced-scale decoder (`hpl-jpeg`, at 1/2 here).
#[test]
fn exif_orientation_6_rotates_at_reduced_scale() {
    let bytes = with_orientation(&jpeg(&marked(400, 200)), 6);
    let opts = LoadOptions {
        working_long_side: 200,
        ..LoadOptions::default()
    };
    let p = load_photo(&bytes, &opts).unwrap();
    assert_eq!((p.rgb.width(), p.rgb.height()), (100, 200));
    assert_eq!((p.original_width, p.original_height), (200, 400));
    assert!(p.rgb.get_pixel(95, 5).0[0] < 60);
    assert!(p.rgb.get_pixel(5, 5).0[0] > 200);
}

/// A progressive JPEG (which `hpl-jpeg` leaves to others) is still read, at reduced scale.
#[test]
fn progressive_jpegs_are_read_by_the_fallback_decoder() {
    let img = marked(800, 400);
    let mut bytes = Vec::new();
    let mut enc = jpeg_encoder::Encoder::new(&mut bytes, 90);
    enc.set_progressive(true);
    enc.encode(img.as_raw(), 800, 400, jpeg_encoder::ColorType::Rgb)
        .unwrap();
    let opts = LoadOptions {
        working_long_side: 200,
        ..LoadOptions::default()
    };
    let p = load_photo(&bytes, &opts).unwrap();
    assert_eq!((p.rgb.width(), p.rgb.height()), (200, 100));
    assert!(p.rgb.get_pixel(10, 10).0[0] < 60);
    assert!(p.rgb.get_pixel(150, 80).0[0] > 200);
}

#[test]
fn jpeg_is_downscaled_in_dct_domain() {
    let bytes = jpeg(&marked(2000, 1000));
    let opts = LoadOptions {
        working_long_side: 400,
        ..LoadOptions::default()
    };
    let p = load_photo(&bytes, &opts).unwrap();
    assert_eq!((p.rgb.width(), p.rgb.height()), (400, 200));
    assert!((p.scale - 5.0).abs() < 1e-9);
    assert!(p.rgb.get_pixel(20, 20).0[0] < 60);
    assert!(p.rgb.get_pixel(300, 150).0[0] > 200);
}

#[test]
fn png_works_and_small_images_are_not_upscaled() {
    let img = marked(300, 200);
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .unwrap();
    let p = load_photo(&bytes, &LoadOptions::default()).unwrap();
    assert_eq!(p.rgb, img);
    assert_eq!(p.scale, 1.0);
}

#[test]
fn huge_png_header_is_refused_before_decoding() {
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut chunk = b"IHDR".to_vec();
    chunk.extend_from_slice(&100_000u32.to_be_bytes());
    chunk.extend_from_slice(&100_000u32.to_be_bytes());
    chunk.extend_from_slice(&[8, 2, 0, 0, 0]);
    png.extend_from_slice(&13u32.to_be_bytes());
    png.extend_from_slice(&chunk);
    png.extend_from_slice(&crc32fast::hash(&chunk).to_be_bytes());
    match load_photo(&png, &LoadOptions::default()) {
        Err(VisionError::TooLarge { width, height, .. }) => {
            assert_eq!((width, height), (100_000, 100_000))
        }
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

#[test]
fn huge_jpeg_header_is_refused() {
    // A real small JPEG whose SOF dimensions are patched to 60000 × 60000.
    let mut bytes = jpeg(&marked(64, 64));
    let sof = bytes.windows(2).position(|w| w == [0xFF, 0xC0]).unwrap();
    bytes[sof + 5..sof + 7].copy_from_slice(&60000u16.to_be_bytes());
    bytes[sof + 7..sof + 9].copy_from_slice(&60000u16.to_be_bytes());
    assert!(matches!(
        load_photo(&bytes, &LoadOptions::default()),
        Err(VisionError::TooLarge { .. })
    ));
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let opts = LoadOptions::default();
    assert!(matches!(load_photo(&[], &opts), Err(VisionError::Empty)));
    let random: Vec<u8> = (0..5000u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    assert!(matches!(
        load_photo(&random, &opts),
        Err(VisionError::UnsupportedFormat(_))
    ));
    assert!(load_photo(b"just some text, not a picture", &opts).is_err());
    let full = jpeg(&marked(640, 480));
    for cut in [3, 20, 200, full.len() / 2, full.len() - 10] {
        // Truncated: an error or a (partly grey) picture are both fine; no panic.
        let _ = load_photo(&full[..cut], &opts);
    }
    // A PNG cut in the middle.
    let mut png = Vec::new();
    marked(300, 200)
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let _ = load_photo(&png[..png.len() / 2], &opts);
    let _ = load_photo(&png[..30], &opts);
    // Garbage after a JPEG SOI marker.
    let mut fake = vec![0xFF, 0xD8, 0xFF];
    fake.extend_from_slice(&random[..500]);
    assert!(load_photo(&fake, &opts).is_err());
    let small = LoadOptions {
        max_bytes: 10,
        ..LoadOptions::default()
    };
    assert!(matches!(
        load_photo(&full, &small),
        Err(VisionError::FileTooLarge { .. })
    ));
}

/// Through the reduced-scale decoder: a photo cut in half is refused as incomplete (not read
/// in part), and cuts anywhere else neither panic nor hang.
#[test]
fn a_cut_photo_at_reduced_scale_is_refused_as_incomplete() {
    let opts = LoadOptions {
        working_long_side: 200,
        ..LoadOptions::default()
    };
    let full = jpeg(&marked(640, 480));
    assert!(load_photo(&full, &opts).is_ok());
    let err = load_photo(&full[..full.len() / 2], &opts).unwrap_err();
    assert!(matches!(err, VisionError::Incomplete), "{err}");
    assert!(err.to_string().contains("send the photo again"));
    for cut in (1..full.len()).step_by(97) {
        let _ = load_photo(&full[..cut], &opts);
    }
}

#[test]
fn file_size_checked_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("photo.jpg");
    std::fs::write(&path, jpeg(&marked(100, 80))).unwrap();
    let ok = load_photo_file(&path, &LoadOptions::default()).unwrap();
    assert_eq!(ok.rgb.dimensions(), (100, 80));
    let small = LoadOptions {
        max_bytes: 100,
        ..LoadOptions::default()
    };
    assert!(matches!(
        load_photo_file(&path, &small),
        Err(VisionError::FileTooLarge { .. })
    ));
    assert!(matches!(
        load_photo_file(&dir.path().join("missing.jpg"), &small),
        Err(VisionError::Io(_))
    ));
}

/// The working size: halved while the long side stays at least `min_long_side` (at most three
/// times), then no longer than `working_long_side`.
#[test]
fn large_photos_are_halved_while_they_stay_long_enough() {
    let default = LoadOptions::default();
    let phone = LoadOptions {
        min_long_side: 1000,
        ..LoadOptions::default()
    };
    for (long, by_default, at_1000) in [
        (4032, 1600, 1008),  // a 12-megapixel phone photo: 1/2 and resampled, or 1/4
        (4624, 1600, 1156),  // 16 megapixels
        (8160, 1600, 1020),  // 50 megapixels: 1/8 at 1000
        (16000, 1600, 1600), // still 2000 px at 1/8: brought down to 1600
        (3264, 1600, 1600),  // 8 megapixels: 1632 at 1/2, then 1600
        (2100, 1600, 1050),
        (1900, 1600, 1600), // 950 at 1/2 is too small: 1900, brought down to 1600
        (1600, 1600, 1600), // kept as it is
        (1200, 1200, 1200),
        (640, 640, 640), // never enlarged
    ] {
        assert_eq!(working_long_side_for(long, &default), by_default, "{long}");
        assert_eq!(
            working_long_side_for(long, &phone),
            at_1000,
            "{long} at 1000"
        );
    }
    // A working size below the minimum wins: read at most that long, halved as before.
    let small = LoadOptions {
        working_long_side: 400,
        ..LoadOptions::default()
    };
    assert_eq!(working_long_side_for(2000, &small), 400);
    assert_eq!(working_long_side_for(4032, &small), 400);
}

/// A JPEG that halves to the working size is decoded at that scale with nothing resampled after;
/// a PNG of the same size ends up at the same size.
#[test]
fn a_large_jpeg_is_read_at_a_dct_scale_and_a_png_at_the_same_size() {
    let opts = LoadOptions {
        min_long_side: 1000,
        ..LoadOptions::default()
    };
    let img = marked(2048, 1536);
    let p = load_photo(&jpeg(&img), &opts).unwrap();
    assert_eq!((p.rgb.width(), p.rgb.height()), (1024, 768));
    assert!((p.scale - 2.0).abs() < 1e-9);
    assert!(p.rgb.get_pixel(20, 20).0[0] < 60);
    assert!(p.rgb.get_pixel(900, 700).0[0] > 200);
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let p = load_photo(&png, &opts).unwrap();
    assert_eq!((p.rgb.width(), p.rgb.height()), (1024, 768));
    // With the defaults the same photo is read at 1600 px.
    let p = load_photo(&jpeg(&img), &LoadOptions::default()).unwrap();
    assert_eq!((p.rgb.width(), p.rgb.height()), (1600, 1200));
}
