//! Decoding checked against `jpeg-decoder` (an independent implementation of the same standard)
//! on pictures written by two encoders, and on damaged input.

use hpl_jpeg::{JpegError, Scale, decode, read_header};
use proptest::prelude::*;

/// A test picture: smooth light, dark strokes, coloured patches and a little noise.
fn picture(w: usize, h: usize, seed: u32) -> Vec<u8> {
    let mut state = seed.wrapping_mul(2_654_435_761).wrapping_add(1);
    let mut noise = || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        (state % 9) as i32 - 4
    };
    let mut rgb = Vec::with_capacity(w * h * 3);
    for y in 0..h {
        for x in 0..w {
            let base = 170 + (60 * x / w.max(1)) as i32 - (40 * y / h.max(1)) as i32;
            let stroke = (x as i32 - 2 * y as i32).rem_euclid(23) < 3 || (x / 9 + y / 13) % 7 == 0;
            let patch = x > w / 2 && y > h / 2;
            let v = if stroke { 40 } else { base };
            let px = if patch {
                [v + 40, v - 30, v - 60]
            } else {
                [v, v, v + 5]
            };
            for c in px {
                rgb.push((c + noise()).clamp(0, 255) as u8);
            }
        }
    }
    rgb
}

/// `jpeg-decoder` at the same scale, as RGB (grey expanded).
fn reference(bytes: &[u8], scale: Scale) -> (u32, u32, Vec<u8>) {
    let mut d = jpeg_decoder::Decoder::new(bytes);
    d.read_info().unwrap();
    let info = d.info().unwrap();
    let (w, h) = scale.output_size(info.width as u32, info.height as u32);
    if scale != Scale::Full {
        d.scale(w as u16, h as u16).unwrap();
    }
    let px = d.decode().unwrap();
    let info = d.info().unwrap();
    let rgb = match info.pixel_format {
        jpeg_decoder::PixelFormat::L8 => px.iter().flat_map(|&v| [v, v, v]).collect(),
        _ => px,
    };
    (info.width as u32, info.height as u32, rgb)
}

/// Mean and largest absolute difference of two sample vectors.
fn difference(a: &[u8], b: &[u8]) -> (f64, u8) {
    assert_eq!(a.len(), b.len());
    let mut sum = 0u64;
    let mut max = 0u8;
    for (&x, &y) in a.iter().zip(b) {
        let d = x.abs_diff(y);
        sum += d as u64;
        max = max.max(d);
    }
    (sum as f64 / a.len().max(1) as f64, max)
}

fn ours_rgb(bytes: &[u8], scale: Scale) -> (u32, u32, Vec<u8>) {
    let (_, img) = decode(bytes, scale, u64::MAX).expect("decode");
    assert!(!img.truncated);
    let rgb = if img.channels == 1 {
        img.pixels.iter().flat_map(|&v| [v, v, v]).collect()
    } else {
        img.pixels
    };
    (img.width, img.height, rgb)
}

const SCALES: [Scale; 4] = [Scale::Full, Scale::Half, Scale::Quarter, Scale::Eighth];

fn with_image_crate(w: usize, h: usize, quality: u8, grey: bool) -> Vec<u8> {
    use image::ImageEncoder;
    let rgb = picture(w, h, (w * 31 + h) as u32);
    let mut out = Vec::new();
    let enc = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, quality);
    if grey {
        let g: Vec<u8> = rgb.chunks_exact(3).map(|p| p[1]).collect();
        enc.write_image(&g, w as u32, h as u32, image::ExtendedColorType::L8)
            .unwrap();
    } else {
        enc.write_image(&rgb, w as u32, h as u32, image::ExtendedColorType::Rgb8)
            .unwrap();
    }
    out
}

fn with_jpeg_encoder(
    w: usize,
    h: usize,
    sampling: jpeg_encoder::SamplingFactor,
    restart: Option<u16>,
) -> Vec<u8> {
    let rgb = picture(w, h, (w * 7 + h) as u32);
    let mut out = Vec::new();
    let mut enc = jpeg_encoder::Encoder::new(&mut out, 85);
    enc.set_sampling_factor(sampling);
    if let Some(r) = restart {
        enc.set_restart_interval(r);
    }
    enc.encode(&rgb, w as u16, h as u16, jpeg_encoder::ColorType::Rgb)
        .unwrap();
    out
}

/// Sizes that exercise partial blocks and MCUs, and a one-pixel picture.
const SIZES: [(usize, usize); 5] = [(1, 1), (7, 5), (37, 23), (64, 64), (333, 217)];

/// Without subsampling both decoders compute the same transform and differ by rounding only
/// (measured: mean under 0.04 and at most 3 levels at 1/1–1/4; at 1/8, where `jpeg-decoder`
/// rounds the block mean differently, and for a one-pixel picture, mean under 1.7 and at most 3).
#[test]
fn matches_jpeg_decoder_without_subsampling() {
    for (w, h) in SIZES {
        for grey in [false, true] {
            let bytes = with_image_crate(w, h, 90, grey);
            for scale in SCALES {
                let (ow, oh, ours) = ours_rgb(&bytes, scale);
                let (tw, th, theirs) = reference(&bytes, scale);
                assert_eq!((ow, oh), (tw, th), "{w}×{h} {scale:?}");
                let (mean, max) = difference(&ours, &theirs);
                let mean_limit = if scale == Scale::Eighth || w * h < 64 {
                    1.7
                } else {
                    0.1
                };
                assert!(
                    mean <= mean_limit && max <= 4,
                    "{w}×{h} grey {grey} {scale:?}: mean {mean}, max {max}"
                );
            }
        }
    }
}

/// With subsampled chroma the upsampling differs (repetition here, interpolation there), so
/// colour edges differ by up to a chroma step (measured: at most 22 levels, mean under 1.5).
#[test]
fn matches_jpeg_decoder_with_subsampled_chroma() {
    use jpeg_encoder::SamplingFactor as F;
    for sampling in [F::R_4_2_0, F::R_4_2_2, F::R_4_4_0, F::F_1_1] {
        let bytes = with_jpeg_encoder(333, 217, sampling, None);
        for scale in SCALES {
            let (ow, oh, ours) = ours_rgb(&bytes, scale);
            let (tw, th, theirs) = reference(&bytes, scale);
            assert_eq!((ow, oh), (tw, th), "{sampling:?} {scale:?}");
            let (mean, max) = difference(&ours, &theirs);
            assert!(
                mean <= 2.0 && max <= 32,
                "{sampling:?} {scale:?}: mean {mean}, max {max}"
            );
        }
    }
}

#[test]
fn restart_markers_change_nothing() {
    use jpeg_encoder::SamplingFactor as F;
    for sampling in [F::R_4_2_0, F::F_1_1] {
        let plain = with_jpeg_encoder(333, 217, sampling, None);
        for interval in [1u16, 3, 50] {
            let restarted = with_jpeg_encoder(333, 217, sampling, Some(interval));
            assert_ne!(plain, restarted);
            for scale in SCALES {
                assert_eq!(
                    ours_rgb(&plain, scale),
                    ours_rgb(&restarted, scale),
                    "{sampling:?}, every {interval} MCUs, {scale:?}"
                );
            }
        }
    }
}

/// Scaling in the DCT domain is exact for the mean: each pixel at 1/8 is its block's mean at
/// full size (up to rounding and clipping).
#[test]
fn an_eighth_is_the_mean_of_each_block() {
    let bytes = with_image_crate(333, 217, 90, false);
    let (fw, _, full) = ours_rgb(&bytes, Scale::Full);
    let (ew, eh, eighth) = ours_rgb(&bytes, Scale::Eighth);
    let (fw, fh) = (fw as usize, 217usize);
    for by in 0..eh as usize {
        for bx in 0..ew as usize {
            for c in 0..3 {
                let (mut sum, mut count) = (0u32, 0u32);
                for y in by * 8..(by * 8 + 8).min(fh) {
                    for x in bx * 8..(bx * 8 + 8).min(fw) {
                        sum += full[(y * fw + x) * 3 + c] as u32;
                        count += 1;
                    }
                }
                // Edge blocks hold pixels beyond the picture, which the mean includes there, and
                // clipped pixels (a dark stroke on a saturated patch) raise the full-size mean.
                let clipped = (by * 8..by * 8 + 8).any(|y| {
                    (bx * 8..bx * 8 + 8)
                        .any(|x| y < fh && x < fw && matches!(full[(y * fw + x) * 3 + c], 0 | 255))
                });
                if count < 64 || clipped {
                    continue;
                }
                let mean = sum as f64 / 64.0;
                let got = eighth[(by * ew as usize + bx) * 3 + c] as f64;
                assert!(
                    (got - mean).abs() <= 2.0,
                    "block ({bx},{by}) channel {c}: {got} vs {mean}"
                );
            }
        }
    }
}

#[test]
fn progressive_pictures_are_left_to_another_decoder() {
    let rgb = picture(64, 48, 5);
    let mut bytes = Vec::new();
    let mut enc = jpeg_encoder::Encoder::new(&mut bytes, 85);
    enc.set_progressive(true);
    enc.encode(&rgb, 64, 48, jpeg_encoder::ColorType::Rgb)
        .unwrap();
    let err = decode(&bytes, Scale::Half, u64::MAX).unwrap_err();
    assert!(
        matches!(err, JpegError::Unsupported(ref m) if m.contains("progressive")),
        "{err}"
    );
}

#[test]
fn a_picture_cut_short_is_grey_below_the_cut() {
    let bytes = with_image_crate(333, 217, 90, false);
    let cut = &bytes[..bytes.len() / 2];
    let (_, img) = decode(cut, Scale::Half, u64::MAX).expect("a cut picture still decodes");
    assert!(img.truncated);
    let last_row = &img.pixels[(img.height as usize - 1) * img.width as usize * 3..];
    assert!(last_row.iter().all(|&v| v == 128), "the last row is grey");
    let first_row = &img.pixels[..img.width as usize * 3];
    assert!(
        first_row.iter().any(|&v| v != 128),
        "the first row was decoded"
    );
    // Cut inside the headers: an error, not a picture.
    for at in [2, 20, 100] {
        assert!(
            decode(&bytes[..at], Scale::Half, u64::MAX).is_err(),
            "cut at {at}"
        );
    }
}

/// A file that ends (or says EOI) after its frame header has no picture in it: refused, not
/// decoded as a blank.
#[test]
fn a_frame_without_a_scan_is_refused() {
    let bytes = with_image_crate(64, 48, 90, false);
    let sos = bytes.windows(2).position(|w| w == [0xFF, 0xDA]).unwrap();
    for tail in [&[][..], &[0xFF, 0xD9][..]] {
        let mut cut = bytes[..sos].to_vec();
        cut.extend_from_slice(tail);
        let err = decode(&cut, Scale::Half, u64::MAX).unwrap_err();
        assert!(matches!(err, JpegError::Truncated(_)), "{err}");
    }
}

/// With restart markers, a cut picture is still marked truncated (the zeros read past the end
/// are counted across intervals, and a missing marker ends the scan), and a scan repeated for a
/// component already decoded is refused.
#[test]
fn restarts_do_not_hide_a_cut_and_scans_are_not_repeated() {
    let bytes = with_jpeg_encoder(333, 217, jpeg_encoder::SamplingFactor::R_4_2_0, Some(1));
    let (_, img) = decode(&bytes[..bytes.len() / 2], Scale::Half, u64::MAX).unwrap();
    assert!(img.truncated);
    let last_row = &img.pixels[(img.height as usize - 1) * img.width as usize * 3..];
    assert!(last_row.iter().all(|&v| v == 128), "the last row is grey");
    // The scan (SOS to EOI) twice.
    let sos = bytes.windows(2).position(|w| w == [0xFF, 0xDA]).unwrap();
    let eoi = bytes.len() - 2;
    let mut twice = bytes[..eoi].to_vec();
    twice.extend_from_slice(&bytes[sos..]);
    assert!(decode(&twice, Scale::Half, u64::MAX).is_err());
}

#[test]
fn an_enormous_claimed_size_is_refused_before_decoding() {
    let mut bytes = with_image_crate(64, 64, 90, false);
    // Patch the frame header's height and width to 60000 × 60000.
    let sof = bytes.windows(2).position(|w| w == [0xFF, 0xC0]).unwrap();
    bytes[sof + 5..sof + 9].copy_from_slice(&[0xEA, 0x60, 0xEA, 0x60]);
    let header = read_header(&bytes).unwrap();
    assert_eq!((header.width, header.height), (60_000, 60_000));
    let err = decode(&bytes, Scale::Eighth, 100_000_000).unwrap_err();
    assert!(
        matches!(err, JpegError::TooLarge { width: 60_000, .. }),
        "{err}"
    );
}

#[test]
fn exif_is_read_from_app1() {
    let rgb = picture(16, 16, 1);
    let exif = b"MM\0*\0\0\0\x08\0\x01\x01\x12\0\x03\0\0\0\x01\0\x06\0\0\0\0\0\0";
    let mut bytes = Vec::new();
    let mut enc = jpeg_encoder::Encoder::new(&mut bytes, 85);
    enc.add_exif_metadata(exif).unwrap();
    enc.encode(&rgb, 16, 16, jpeg_encoder::ColorType::Rgb)
        .unwrap();
    let header = read_header(&bytes).unwrap();
    assert_eq!(header.exif.as_deref(), Some(&exif[..]));
}

#[test]
fn what_is_not_a_jpeg_is_refused() {
    assert!(matches!(
        decode(b"", Scale::Half, 1 << 30),
        Err(JpegError::Corrupt(_))
    ));
    assert!(matches!(
        decode(b"\x89PNG\r\n\x1a\n", Scale::Half, 1 << 30),
        Err(JpegError::Corrupt(_))
    ));
    assert!(decode(&[0xFF, 0xD8, 0xFF, 0xD9], Scale::Half, 1 << 30).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Damaged data never panics or hangs: it decodes to something or is refused.
    #[test]
    fn damaged_data_is_decoded_or_refused(
        flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..12),
        cut in any::<prop::sample::Index>(),
        subsampled in any::<bool>(),
    ) {
        let mut bytes = if subsampled {
            with_jpeg_encoder(61, 43, jpeg_encoder::SamplingFactor::R_4_2_0, Some(2))
        } else {
            with_image_crate(61, 43, 80, false)
        };
        for (at, v) in flips {
            let i = at.index(bytes.len());
            bytes[i] = v;
        }
        let len = cut.index(bytes.len()) + 1;
        for scale in SCALES {
            if let Ok((_, img)) = decode(&bytes[..len], scale, 1 << 24) {
                prop_assert_eq!(
                    img.pixels.len(),
                    img.width as usize * img.height as usize * img.channels as usize
                );
            }
        }
    }
}
