//! Decoding: bytes → upright, downscaled working image.
//!
//! Design choices:
//! - The format is guessed from the bytes (`ImageReader::with_guessed_format`), never from a file
//!   name, so a mislabelled upload still works and a non-image is refused with a clear message.
//! - The pixel count is read from the header and checked against [`LoadOptions::max_pixels`]
//!   *before* any pixel buffer is allocated (a "decompression bomb" costs nothing). The `image`
//!   decoders are also given an allocation limit as a second line of defence.
//! - The working size ([`working_long_side_for`]): a photo is halved as often as its long side
//!   stays at least [`LoadOptions::min_long_side`] (at most three times), then brought down to
//!   [`LoadOptions::working_long_side`] if it is still longer. JPEGs (the phone case) are halved
//!   in the DCT domain, which skips most of the IDCT and colour-conversion work and the memory
//!   traffic: with the defaults (both 1600) a 4032×3024 photo is decoded at 1/2 (2016×1512) and
//!   the rest done with an area filter (cheap, and exact enough for binarisation). Reduced
//!   scales go through `hpl-jpeg` (its entropy decoding is faster than `jpeg-decoder`'s, and it
//!   renders beside the decoding on the other core); full size, and anything `hpl-jpeg` does
//!   not read (progressive, CMYK, …) or finds damaged, through `jpeg-decoder`, then `image`.
//!
//!   A smaller working size (1008 px for that photo, decoded at 1/4 with no resampling) reads
//!   faster but misses more symbols, almost all on sheets, so it is not the default. It is the
//!   reader's *first look* at a large photo (`hpl_reader::Reader::first_look`), kept when the
//!   model is sure of every symbol; the photo is read again at the default size otherwise.
//! - EXIF orientation is honoured: for JPEGs the APP1 block is parsed by
//!   `image::metadata::Orientation::from_exif_chunk`; for other formats the `image` decoder
//!   reports it. The rotation is applied *after* downscaling (same result, less work).
//! - A JPEG whose data ends before its picture does is refused ([`VisionError::Incomplete`])
//!   when `hpl-jpeg` read it: a child's program with its last rows silently missing is worse
//!   than a request to send the photo again.
//! - Every decoder call runs under `catch_unwind`, so a decoder bug on hostile input becomes a
//!   [`VisionError::Decode`], never a panic in the caller.
use crate::error::VisionError;
use crate::photo::{LoadOptions, Photo, denominator, working_long_side_for};
use image::metadata::Orientation;
use image::{DynamicImage, ImageDecoder, ImageFormat, ImageReader, RgbImage};
use rayon::prelude::*;
use std::io::Cursor;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Decodes a photo from memory: format guessed from the bytes, size checked from the header
/// before decoding, EXIF orientation applied, downscaled to the working size.
pub fn load_photo(bytes: &[u8], options: &LoadOptions) -> Result<Photo, VisionError> {
    if bytes.is_empty() {
        return Err(VisionError::Empty);
    }
    if bytes.len() as u64 > options.max_bytes {
        return Err(VisionError::FileTooLarge {
            bytes: bytes.len() as u64,
            limit: options.max_bytes,
        });
    }
    let reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(VisionError::Io)?;
    let format = reader.format().ok_or_else(|| {
        VisionError::UnsupportedFormat(
            "the file is not a JPEG or PNG picture (unknown content)".to_string(),
        )
    })?;
    match format {
        ImageFormat::Jpeg => match decode_jpeg(bytes, options) {
            Ok(photo) => Ok(photo),
            // Too large and incomplete are final; other failures get a second chance with
            // `image`'s decoder, which accepts a few JPEG variants jpeg-decoder refuses.
            Err(e @ (VisionError::TooLarge { .. } | VisionError::Incomplete)) => Err(e),
            Err(first) => decode_generic(bytes, format, options).map_err(|_| first),
        },
        ImageFormat::Png => decode_generic(bytes, format, options),
        other => Err(VisionError::UnsupportedFormat(format!(
            "{other:?} pictures are not supported; please send a JPEG or PNG photo"
        ))),
    }
}

/// Reads and decodes a photo file; the file size is checked before reading.
pub fn load_photo_file(
    path: &std::path::Path,
    options: &LoadOptions,
) -> Result<Photo, VisionError> {
    load_photo(&read_photo_bytes(path, options)?, options)
}

/// Reads a photo file's bytes, undecoded; the file size is checked (against
/// [`LoadOptions::max_bytes`]) before reading.
pub fn read_photo_bytes(
    path: &std::path::Path,
    options: &LoadOptions,
) -> Result<Vec<u8>, VisionError> {
    let meta = std::fs::metadata(path)?;
    if meta.len() > options.max_bytes {
        return Err(VisionError::FileTooLarge {
            bytes: meta.len(),
            limit: options.max_bytes,
        });
    }
    Ok(std::fs::read(path)?)
}

fn check_pixels(width: u32, height: u32, options: &LoadOptions) -> Result<(), VisionError> {
    if width == 0 || height == 0 {
        return Err(VisionError::Decode("the picture has no pixels".to_string()));
    }
    if width as u64 * height as u64 > options.max_pixels {
        return Err(VisionError::TooLarge {
            width,
            height,
            limit: options.max_pixels,
        });
    }
    Ok(())
}

fn guarded<T>(f: impl FnOnce() -> Result<T, VisionError>) -> Result<T, VisionError> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(_) => Err(VisionError::Decode(
            "the picture is damaged and could not be read".to_string(),
        )),
    }
}

/// The DCT scale denominator for a JPEG of this size (see [`denominator`]).
fn jpeg_denominator(width: u32, height: u32, options: &LoadOptions) -> u32 {
    denominator(width.max(height), options)
}

/// Reduced-scale JPEGs through `hpl-jpeg`, everything else through `jpeg-decoder`.
fn decode_jpeg(bytes: &[u8], options: &LoadOptions) -> Result<Photo, VisionError> {
    let header = match guarded(|| {
        hpl_jpeg::read_header(bytes).map_err(|e| VisionError::Decode(e.to_string()))
    }) {
        Ok(header) => header,
        Err(_) => return decode_jpeg_decoder(bytes, options),
    };
    check_pixels(header.width, header.height, options)?;
    let scale = match jpeg_denominator(header.width, header.height, options) {
        8 => hpl_jpeg::Scale::Eighth,
        4 => hpl_jpeg::Scale::Quarter,
        2 => hpl_jpeg::Scale::Half,
        _ => return decode_jpeg_decoder(bytes, options),
    };
    let decoded = guarded(|| {
        hpl_jpeg::decode(bytes, scale, options.max_pixels)
            .map_err(|e| VisionError::Decode(e.to_string()))
    });
    let Ok((header, image)) = decoded else {
        return decode_jpeg_decoder(bytes, options);
    };
    // `hpl-jpeg` knows when the data ran out (the rest would be grey): refused, not read in
    // part. (`jpeg-decoder`, for full-size and progressive JPEGs, does not say.)
    if image.truncated {
        return Err(VisionError::Incomplete);
    }
    let rgb = if image.channels == 1 {
        image.pixels.iter().flat_map(|&v| [v, v, v]).collect()
    } else {
        image.pixels
    };
    let img = RgbImage::from_raw(image.width, image.height, rgb)
        .ok_or_else(|| VisionError::Decode("damaged JPEG data".to_string()))?;
    let orientation = header
        .exif
        .as_deref()
        .and_then(Orientation::from_exif_chunk)
        .unwrap_or(Orientation::NoTransforms);
    Ok(finish(
        img,
        header.width,
        header.height,
        orientation,
        options,
    ))
}

fn decode_jpeg_decoder(bytes: &[u8], options: &LoadOptions) -> Result<Photo, VisionError> {
    guarded(|| {
        let mut dec = jpeg_decoder::Decoder::new(Cursor::new(bytes));
        dec.read_info()
            .map_err(|e| VisionError::Decode(format!("damaged JPEG: {e}")))?;
        let info = dec
            .info()
            .ok_or_else(|| VisionError::Decode("damaged JPEG header".to_string()))?;
        let (fw, fh) = (info.width as u32, info.height as u32);
        check_pixels(fw, fh, options)?;
        let denom = jpeg_denominator(fw, fh, options);
        if denom > 1 {
            let rw = fw.div_ceil(denom).min(u16::MAX as u32) as u16;
            let rh = fh.div_ceil(denom).min(u16::MAX as u32) as u16;
            dec.scale(rw, rh)
                .map_err(|e| VisionError::Decode(format!("damaged JPEG: {e}")))?;
        }
        let info = dec
            .info()
            .ok_or_else(|| VisionError::Decode("damaged JPEG header".to_string()))?;
        let pixels = dec
            .decode()
            .map_err(|e| VisionError::Decode(format!("damaged or truncated JPEG: {e}")))?;
        let (w, h) = (info.width as u32, info.height as u32);
        let n = w as usize * h as usize;
        let rgb = rgb_of(pixels, info.pixel_format);
        if rgb.len() < n * 3 {
            return Err(VisionError::Decode("damaged JPEG data".to_string()));
        }
        let mut rgb = rgb;
        rgb.truncate(n * 3);
        let img = RgbImage::from_raw(w, h, rgb)
            .ok_or_else(|| VisionError::Decode("damaged JPEG data".to_string()))?;
        let orientation = dec
            .exif_data()
            .and_then(Orientation::from_exif_chunk)
            .unwrap_or(Orientation::NoTransforms);
        Ok(finish(img, fw, fh, orientation, options))
    })
}

/// `jpeg-decoder`'s pixels of `format` as RGB bytes.
fn rgb_of(pixels: Vec<u8>, format: jpeg_decoder::PixelFormat) -> Vec<u8> {
    match format {
        jpeg_decoder::PixelFormat::RGB24 => pixels,
        jpeg_decoder::PixelFormat::L8 => pixels.iter().flat_map(|&v| [v, v, v]).collect(),
        jpeg_decoder::PixelFormat::L16 => pixels
            .chunks_exact(2)
            .flat_map(|c| {
                let v = c[0];
                [v, v, v]
            })
            .collect(),
        jpeg_decoder::PixelFormat::CMYK32 => pixels
            .chunks_exact(4)
            .flat_map(|c| {
                let k = c[3] as u32;
                [
                    (c[0] as u32 * k / 255) as u8,
                    (c[1] as u32 * k / 255) as u8,
                    (c[2] as u32 * k / 255) as u8,
                ]
            })
            .collect(),
    }
}

fn decode_generic(
    bytes: &[u8],
    format: ImageFormat,
    options: &LoadOptions,
) -> Result<Photo, VisionError> {
    // PNG: the IHDR chunk is always first; its dimensions are checked straight from the bytes,
    // so even a file cut right after the header is refused as too large, not as damaged.
    if format == ImageFormat::Png && bytes.len() >= 24 && &bytes[12..16] == b"IHDR" {
        let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
        let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
        check_pixels(w, h, options)?;
    }
    guarded(|| {
        let mut reader = ImageReader::with_format(Cursor::new(bytes), format);
        let mut limits = image::Limits::default();
        limits.max_alloc = Some(options.max_pixels.saturating_mul(8).max(1 << 20));
        reader.limits(limits.clone());
        let (w, h) = reader
            .into_dimensions()
            .map_err(|e| VisionError::Decode(format!("damaged picture header: {e}")))?;
        check_pixels(w, h, options)?;
        let mut reader = ImageReader::with_format(Cursor::new(bytes), format);
        reader.limits(limits);
        let mut decoder = reader
            .into_decoder()
            .map_err(|e| VisionError::Decode(format!("damaged picture: {e}")))?;
        let orientation = decoder.orientation().unwrap_or(Orientation::NoTransforms);
        let img = DynamicImage::from_decoder(decoder)
            .map_err(|e| VisionError::Decode(format!("damaged or truncated picture: {e}")))?;
        let rgb = img.to_rgb8();
        Ok(finish(rgb, w, h, orientation, options))
    })
}

/// Makes a [`Photo`] from an already decoded upright image (downscaled like [`load_photo`]).
pub fn photo_from_rgb(img: RgbImage, options: &LoadOptions) -> Photo {
    let (w, h) = img.dimensions();
    finish(img, w, h, Orientation::NoTransforms, options)
}

/// Downscales to the working size, then applies the orientation.
fn finish(
    img: RgbImage,
    full_w: u32,
    full_h: u32,
    orientation: Orientation,
    options: &LoadOptions,
) -> Photo {
    let target = working_long_side_for(full_w.max(full_h), options);
    let long = img.width().max(img.height());
    let img = if long > target {
        let f = target as f64 / long as f64;
        let nw = ((img.width() as f64 * f).round() as u32).max(1);
        let nh = ((img.height() as f64 * f).round() as u32).max(1);
        downscale(&img, nw, nh)
    } else {
        img
    };
    let mut dynimg = DynamicImage::ImageRgb8(img);
    dynimg.apply_orientation(orientation);
    let rgb = dynimg.into_rgb8();
    let swapped = matches!(
        orientation,
        Orientation::Rotate90
            | Orientation::Rotate270
            | Orientation::Rotate90FlipH
            | Orientation::Rotate270FlipH
    );
    let (ow, oh) = if swapped {
        (full_h, full_w)
    } else {
        (full_w, full_h)
    };
    let scale = (ow as f64 / rgb.width() as f64).max(1.0);
    Photo {
        rgb,
        scale,
        original_width: ow,
        original_height: oh,
    }
}

/// Area-average downscale (each output pixel = mean of the source pixels it covers, with
/// fractional edge weights done per axis on integer bounds). Fast and alias-free enough.
///
/// The mean is rounded as `(sum + n / 2) / n`, with the division done as a multiplication by
/// a reciprocal from a table (one per pixel count `n`; exact while `n < 4096`, see
/// [`Reciprocal`]): three integer divisions per output pixel would be most of this step's time.
pub(crate) fn downscale(src: &RgbImage, nw: u32, nh: u32) -> RgbImage {
    let (sw, sh) = (src.width() as usize, src.height() as usize);
    let (nw_u, nh_u) = (nw as usize, nh as usize);
    let sx: Vec<(usize, usize)> = (0..nw_u)
        .map(|x| {
            let a = x * sw / nw_u;
            let b = ((x + 1) * sw / nw_u).max(a + 1).min(sw);
            (a, b)
        })
        .collect();
    let widest = sx.iter().map(|&(a, b)| b - a).max().unwrap_or(1);
    let tallest = sh.div_ceil(nh_u.max(1)) + 1;
    let recip: Vec<Reciprocal> = (0..=widest * tallest).map(Reciprocal::new).collect();
    let data = src.as_raw();
    let mut out = vec![0u8; nw_u * nh_u * 3];
    // Rows are summed first, over the whole width (a plain element-wise add that the compiler
    // vectorises), then each output pixel sums its one or few columns of that row sum: the
    // same integer sums as adding each output pixel's rectangle, in far fewer steps. Output
    // rows are independent and shared out between threads.
    out.par_chunks_mut((nw_u * 3).max(1))
        .enumerate()
        .for_each_init(
            || vec![0u32; sw * 3],
            |rows_sum, (y, orow)| {
                let y0 = y * sh / nh_u;
                let y1 = ((y + 1) * sh / nh_u).max(y0 + 1).min(sh);
                // The first row is copied in (no zeroing pass), the others added.
                let row = |yy: usize| &data[yy * sw * 3..(yy + 1) * sw * 3];
                for (sum, &v) in rows_sum.iter_mut().zip(row(y0)) {
                    *sum = v as u32;
                }
                for yy in y0 + 1..y1 {
                    for (sum, &v) in rows_sum.iter_mut().zip(row(yy)) {
                        *sum += v as u32;
                    }
                }
                let rows = y1 - y0;
                for (o, &(a, b)) in orow.chunks_exact_mut(3).zip(&sx) {
                    let mut sum = [0u32; 3];
                    for p in rows_sum[a * 3..b * 3].chunks_exact(3) {
                        sum[0] += p[0];
                        sum[1] += p[1];
                        sum[2] += p[2];
                    }
                    let r = &recip[rows * (b - a)];
                    for c in 0..3 {
                        o[c] = r.rounded_mean(sum[c]) as u8;
                    }
                }
            },
        );
    RgbImage::from_raw(nw, nh, out).expect("buffer size matches")
}

/// `(sum + n / 2) / n` by a multiplication: with `m = ⌊2³² / n⌋ + 1`, `(s · m) >> 32` is
/// `⌊s / n + ε⌋` with `0 < ε ≤ s / 2³²`, which is `⌊s / n⌋` as long as `ε < 1 / n`; for sums
/// of `n` bytes that holds while `n < 4096`. Larger counts divide.
#[derive(Debug, Clone, Copy)]
struct Reciprocal {
    n: u32,
    m: u64,
}

impl Reciprocal {
    fn new(n: usize) -> Reciprocal {
        let n = n.max(1) as u32;
        Reciprocal {
            n,
            m: (1u64 << 32) / n as u64 + 1,
        }
    }

    fn rounded_mean(&self, sum: u32) -> u32 {
        let s = sum + self.n / 2;
        if self.n < 4096 {
            ((s as u64 * self.m) >> 32) as u32
        } else {
            s / self.n
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Reciprocal, downscale};
    use image::RgbImage;
    use proptest::prelude::*;

    /// Naive reference: each output pixel's source rectangle summed and divided.
    fn naive(src: &RgbImage, nw: usize, nh: usize) -> Vec<u8> {
        let (sw, sh) = (src.width() as usize, src.height() as usize);
        let mut out = Vec::new();
        for y in 0..nh {
            let y0 = y * sh / nh;
            let y1 = ((y + 1) * sh / nh).max(y0 + 1).min(sh);
            for x in 0..nw {
                let x0 = x * sw / nw;
                let x1 = ((x + 1) * sw / nw).max(x0 + 1).min(sw);
                let n = ((y1 - y0) * (x1 - x0)) as u32;
                for c in 0..3 {
                    let mut sum = 0u32;
                    for yy in y0..y1 {
                        for xx in x0..x1 {
                            sum += src.get_pixel(xx as u32, yy as u32)[c] as u32;
                        }
                    }
                    out.push(((sum + n / 2) / n) as u8);
                }
            }
        }
        out
    }

    proptest! {
        #[test]
        fn matches_the_naive_area_mean(
            sw in 1u32..40, sh in 1u32..40, nw in 1u32..40, nh in 1u32..40,
            data in proptest::collection::vec(any::<u8>(), 40 * 40 * 3)
        ) {
            let (nw, nh) = (nw.min(sw), nh.min(sh));
            let src = RgbImage::from_raw(sw, sh, data[..(sw * sh * 3) as usize].to_vec()).unwrap();
            let got = downscale(&src, nw, nh);
            prop_assert_eq!(got.as_raw(), &naive(&src, nw as usize, nh as usize));
        }
    }

    #[test]
    fn reciprocal_is_exact_up_to_its_limit() {
        for n in (1..4096).step_by(7).chain([4095, 4096, 5000]) {
            let r = Reciprocal::new(n);
            for sum in [
                0,
                1,
                n as u32 - 1,
                n as u32,
                255 * n as u32 / 2,
                255 * n as u32,
            ] {
                let s = sum + n as u32 / 2;
                assert_eq!(r.rounded_mean(sum), s / n as u32, "n {n}, sum {sum}");
            }
        }
    }
}
