//! Baseline JPEG decoding at reduced scale, for phone photos.
//!
//! A 12-megapixel phone photo is far more than reading a dozen arrows needs, so HPL decodes it
//! at 1/2, 1/4 or 1/8 scale in the DCT domain ([`Scale`]): each 8×8 block becomes 4×4, 2×2 or
//! one pixel by an inverse DCT of its lowest frequencies only (see `idct`), which skips most of
//! the transform, the colour conversion and the memory traffic of a full-size decode.
//!
//! Why by hand: `jpeg-decoder` scales this way but its entropy decoding is slow, and that
//! decoding (every coefficient must be read, kept or not) is most of the time of a
//! reduced-scale decode (the `time_decode` example compares the two; figures in
//! docs/measurements.md). `zune-jpeg`, which `image` uses, is fast but decodes at full size
//! only.
//! Neither gives access to the coefficients or the scan position, which decoding only some
//! regions finely (the design that could beat a full-size decode) would need; this crate does
//! not do that yet either, but its scan loop is where it would go. The part of JPEG written
//! here is small and fixed by the standard (ITU-T T.81): sequential Huffman scans of 8-bit
//! grey or three-component images, any sampling factors, restart intervals, several scans.
//! Everything else — progressive, arithmetic-coded, lossless, 12-bit, CMYK — is
//! [`JpegError::Unsupported`], for the caller to hand to a general decoder.
//!
//! Modules, in the data's order: `markers` (segments and tables), `huffman` (code lookup),
//! `bits` (stuffing and markers in the bit stream), `scan` (entropy decoding and
//! dequantisation, block by block), `idct` (the scaled inverse transform), `colour` (chroma
//! upsampling, YCbCr → RGB).
//!
//! Hostile input: every length is checked before use, the pixel count is checked against the
//! caller's limit before any plane is allocated, and a stream that runs out decodes as grey below
//! the cut with [`Image::truncated`] set.

#![deny(missing_docs)]

mod bits;
mod colour;
mod error;
mod huffman;
mod idct;
mod markers;
mod scan;

pub use error::JpegError;
pub use markers::{Component, Header};

use colour::Colour;
use error::corrupt;
use huffman::HuffmanTable;
use idct::Basis;
use scan::{Plane, ScanGrid, ScanPart};

/// The scale to decode at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Full size.
    Full,
    /// Half width and height.
    Half,
    /// A quarter of the width and height.
    Quarter,
    /// An eighth: one pixel per 8×8 block.
    Eighth,
}

impl Scale {
    /// Output pixels per 8-pixel block side.
    pub fn block_side(self) -> usize {
        match self {
            Scale::Full => 8,
            Scale::Half => 4,
            Scale::Quarter => 2,
            Scale::Eighth => 1,
        }
    }

    /// The denominator: 1, 2, 4 or 8.
    pub fn denominator(self) -> u32 {
        8 / self.block_side() as u32
    }

    /// The output size for a `width × height` frame (rounded up, as libjpeg does).
    pub fn output_size(self, width: u32, height: u32) -> (u32, u32) {
        let d = self.denominator();
        (width.div_ceil(d), height.div_ceil(d))
    }
}

/// A decoded image.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// 1 (grey) or 3 (RGB).
    pub channels: u8,
    /// Rows of interleaved samples, top to bottom.
    pub pixels: Vec<u8>,
    /// Whether the entropy-coded data ended early (the rest is mid-grey).
    pub truncated: bool,
}

/// Reads the headers up to the frame: size, components, EXIF. Allocates nothing in proportion
/// to the image, so a huge claimed size can be refused before decoding.
pub fn read_header(bytes: &[u8]) -> Result<Header, JpegError> {
    let mut tables = Tables::default();
    walk(bytes, &mut tables, None)?;
    tables
        .header
        .ok_or(JpegError::Truncated("the data before the frame header"))
}

/// Decodes at `scale`, refusing frames of more than `max_pixels` pixels.
pub fn decode(bytes: &[u8], scale: Scale, max_pixels: u64) -> Result<(Header, Image), JpegError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let path = if cores < 2 {
        Path::Inline
    } else {
        Path::Threaded
    };
    decode_with(bytes, scale, max_pixels, path)
}

/// How the pixels of a picture are made from its coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Path {
    /// A picture of one scan is rendered band by band on a second thread, beside the decoding.
    Threaded,
    /// A picture of one scan is rendered band by band on the decoding thread, each band as
    /// soon as it is decoded: where the process may use only one core, the second thread only
    /// adds a switch between the two for every band, which makes the decode slower (see
    /// docs/measurements.md).
    Inline,
    /// Every picture takes the path of pictures of several scans: all coefficients kept, then
    /// rendered (for tests).
    Stored,
}

/// [`decode`], with the path for single-scan pictures given.
fn decode_with(
    bytes: &[u8],
    scale: Scale,
    max_pixels: u64,
    path: Path,
) -> Result<(Header, Image), JpegError> {
    let mut tables = Tables::default();
    let mut state = None;
    walk(
        bytes,
        &mut tables,
        Some((scale, max_pixels, &mut state, path)),
    )?;
    let header = tables
        .header
        .ok_or(JpegError::Truncated("the data before the frame header"))?;
    let mut state: Decoding = state.ok_or_else(|| corrupt("no scan"))?;
    if !state.scanned.iter().any(|&s| s) {
        return Err(JpegError::Truncated("the data before the first scan"));
    }
    let (w, h) = scale.output_size(header.width, header.height);
    let pixels = match state.output.take() {
        Some(pixels) => pixels,
        None => colour::from_store(&state.layout(&header), &state.store),
    };
    let image = Image {
        width: w,
        height: h,
        channels: if state.colour == Colour::Grey { 1 } else { 3 },
        pixels,
        truncated: state.truncated || !state.complete(),
    };
    Ok((header, image))
}

#[derive(Default)]
struct Tables {
    header: Option<Header>,
    quant: [Option<[u16; 64]>; 4],
    huffman: [Option<HuffmanTable>; 8],
    restart_interval: usize,
    exif: Option<Vec<u8>>,
    adobe: Option<u8>,
}

/// The planes being filled, and which components have had a scan.
struct Decoding {
    scale: Scale,
    basis: Basis,
    planes: Vec<Plane>,
    ratio: Vec<(usize, usize)>,
    colour: Colour,
    scanned: Vec<bool>,
    truncated: bool,
    /// MCUs across and down in the frame.
    mcus: (usize, usize),
    max: (usize, usize),
    /// Whole-picture coefficients, per plane (pictures of several scans only).
    store: Vec<Vec<i16>>,
    /// The pixels, once a scan of every component has been decoded through the pipeline.
    output: Option<Vec<u8>>,
    /// Whether the pipeline renders on the decoding thread ([`Path::Inline`]).
    inline: bool,
}

impl Decoding {
    /// Keeps every coefficient: the path of pictures of several scans.
    fn allocate_store(&mut self) {
        self.store = self
            .planes
            .iter()
            .map(|p| vec![0i16; p.blocks_w * p.blocks_h * p.block_len()])
            .collect();
    }

    fn complete(&self) -> bool {
        self.scanned.iter().all(|&s| s)
    }

    fn layout<'a>(&'a self, header: &Header) -> colour::Layout<'a> {
        let (w, h) = self.scale.output_size(header.width, header.height);
        colour::Layout {
            planes: &self.planes,
            ratio: &self.ratio,
            basis: &self.basis,
            colour: self.colour,
            width: w as usize,
            height: h as usize,
            band: self.basis.n() * self.max.1,
        }
    }
}

/// The scale, the pixel limit, the decoding once started, and the path to its pixels.
type Job<'a> = (Scale, u64, &'a mut Option<Decoding>, Path);

/// Walks the marker segments. Without a job, stops after the frame header; with one, decodes
/// every scan into the job's planes.
fn walk(bytes: &[u8], tables: &mut Tables, mut job: Option<Job<'_>>) -> Result<(), JpegError> {
    if bytes.len() < 2 || bytes[0] != 0xFF || bytes[1] != 0xD8 {
        return Err(corrupt("no start-of-image marker"));
    }
    let mut at = 2;
    loop {
        let (code, after) = match markers::next_marker(bytes, at) {
            Ok(m) => m,
            // After a scan, running out of bytes before EOI is common and harmless.
            Err(JpegError::Truncated(_))
                if job
                    .as_ref()
                    .and_then(|j| j.2.as_ref())
                    .is_some_and(|d| d.scanned.iter().any(|&s| s)) =>
            {
                return Ok(());
            }
            Err(e) => return Err(e),
        };
        match code {
            0xD9 => return Ok(()),
            0xD0..=0xD7 | 0x01 => {
                at = after;
                continue;
            }
            _ => {}
        }
        let (body, next) = markers::segment(bytes, after)?;
        match code {
            0xE1 if body.starts_with(b"Exif\0\0") => tables.exif = Some(body[6..].to_vec()),
            0xEE if body.starts_with(b"Adobe") && body.len() >= 12 => tables.adobe = Some(body[11]),
            0xDB => markers::quant_tables(body, &mut tables.quant)?,
            0xC4 => markers::huffman_tables(body, &mut tables.huffman)?,
            0xDD => {
                tables.restart_interval = markers::be16(body, 0)? as usize;
            }
            0xC0 | 0xC1 => {
                if tables.header.is_some() {
                    return Err(corrupt("two frame headers"));
                }
                let (width, height, components) = markers::frame(body)?;
                tables.header = Some(Header {
                    width,
                    height,
                    components,
                    exif: tables.exif.clone(),
                    adobe_transform: tables.adobe,
                });
                let Some((scale, max_pixels, state, path)) = job.as_mut() else {
                    return Ok(());
                };
                let header = tables.header.as_ref().expect("just set");
                let hmax = header.components.iter().map(|c| c.h).max().unwrap_or(1);
                let vmax = header.components.iter().map(|c| c.v).max().unwrap_or(1);
                if header
                    .components
                    .iter()
                    .any(|c| hmax % c.h != 0 || vmax % c.v != 0)
                {
                    return Err(JpegError::Unsupported(
                        "sampling factors that do not divide each other".to_string(),
                    ));
                }
                if width as u64 * height as u64 > *max_pixels {
                    return Err(JpegError::TooLarge {
                        width,
                        height,
                        limit: *max_pixels,
                    });
                }
                let decoding = state.insert(start(header, *scale));
                decoding.inline = *path == Path::Inline;
                if *path == Path::Stored {
                    decoding.allocate_store();
                }
            }
            0xC2 | 0xC3 | 0xC5..=0xC7 | 0xC9..=0xCB | 0xCD..=0xCF => {
                let kind = match code {
                    0xC2 => "progressive",
                    0xC3 => "lossless",
                    0xC9..=0xCB => "arithmetic-coded",
                    _ => "hierarchical",
                };
                return Err(JpegError::Unsupported(format!("a {kind} JPEG")));
            }
            0xDA => {
                let Some((_, _, state, _)) = job.as_mut() else {
                    return Err(JpegError::Truncated("the data before the frame header"));
                };
                let header = tables
                    .header
                    .as_ref()
                    .ok_or_else(|| corrupt("a scan before the frame header"))?;
                let decoding = state.as_mut().expect("frame header started the decoding");
                let end = scan(bytes, body, next, header, tables, decoding)?;
                at = end;
                continue;
            }
            _ => {}
        }
        at = next;
    }
}

/// Allocates the planes for a frame (pixel count already checked).
fn start(header: &Header, scale: Scale) -> Decoding {
    let n = scale.block_side();
    let hmax = header.components.iter().map(|c| c.h).max().unwrap_or(1) as usize;
    let vmax = header.components.iter().map(|c| c.v).max().unwrap_or(1) as usize;
    let mcus = (
        (header.width as usize).div_ceil(8 * hmax),
        (header.height as usize).div_ceil(8 * vmax),
    );
    let planes = header
        .components
        .iter()
        .map(|c| {
            Plane::new(
                mcus.0 * c.h as usize,
                mcus.1 * c.v as usize,
                c.v as usize,
                n,
            )
        })
        .collect();
    let ratio = header
        .components
        .iter()
        .map(|c| (hmax / c.h as usize, vmax / c.v as usize))
        .collect();
    let colour = if header.components.len() == 1 {
        Colour::Grey
    } else if header.adobe_transform == Some(0)
        || header.components.iter().map(|c| c.id).eq(*b"RGB")
    {
        Colour::Rgb
    } else {
        Colour::YCbCr
    };
    Decoding {
        scale,
        basis: Basis::new(n),
        planes,
        ratio,
        colour,
        scanned: vec![false; header.components.len()],
        truncated: false,
        mcus,
        max: (hmax, vmax),
        store: Vec::new(),
        output: None,
        inline: false,
    }
}

/// Decodes one scan whose header is `body` and whose data starts at `data_at`; returns where
/// the next marker is.
fn scan(
    bytes: &[u8],
    body: &[u8],
    data_at: usize,
    header: &Header,
    tables: &Tables,
    decoding: &mut Decoding,
) -> Result<usize, JpegError> {
    let sh = markers::scan_header(body, &header.components)?;
    let mut parts = Vec::with_capacity(sh.parts.len());
    for &(index, dc, ac) in &sh.parts {
        let c = &header.components[index];
        let dc = tables.huffman[dc]
            .as_ref()
            .ok_or_else(|| corrupt(format!("a scan uses the missing DC table {dc}")))?;
        let ac = tables.huffman[4 + ac]
            .as_ref()
            .ok_or_else(|| corrupt(format!("a scan uses the missing AC table {ac}")))?;
        let quant = tables.quant[c.table as usize].as_ref().ok_or_else(|| {
            corrupt(format!(
                "a component uses the missing quantisation table {}",
                c.table
            ))
        })?;
        decoding.planes[index].set_quant(quant);
        let (h, v) = if sh.parts.len() == 1 {
            (1, 1)
        } else {
            (c.h as usize, c.v as usize)
        };
        parts.push(ScanPart {
            plane: index,
            h,
            v,
            dc,
            ac,
            blocks_w: decoding.planes[index].blocks_w,
            plane_v: decoding.planes[index].v,
        });
        if decoding.scanned[index] {
            // A sequential JPEG codes each component in exactly one scan (T.81 B.2.3); more
            // would only repeat the work (a small file could ask for thousands of passes).
            return Err(corrupt("a component in two scans"));
        }
        decoding.scanned[index] = true;
    }
    let grid = if sh.parts.len() == 1 {
        // A scan of one component: its own blocks, in raster order (T.81 A.2.2).
        let c = &header.components[sh.parts[0].0];
        let cw = (header.width as usize * c.h as usize).div_ceil(decoding.max.0);
        let ch = (header.height as usize * c.v as usize).div_ceil(decoding.max.1);
        ScanGrid {
            mcus_w: cw.div_ceil(8),
            mcus_h: ch.div_ceil(8),
            restart_interval: tables.restart_interval,
        }
    } else {
        if parts.iter().map(|p| p.h * p.v).sum::<usize>() > 10 {
            return Err(corrupt("more than 10 blocks in an MCU"));
        }
        ScanGrid {
            mcus_w: decoding.mcus.0,
            mcus_h: decoding.mcus.1,
            restart_interval: tables.restart_interval,
        }
    };
    if decoding.output.is_some() {
        return Err(corrupt("a scan after every component was decoded"));
    }
    let n = decoding.basis.n();
    let whole = sh.parts.len() == header.components.len() && decoding.store.is_empty();
    let (end, truncated) = if whole {
        // The usual photo: one scan of everything, rendered band by band beside the decoding.
        let layout = decoding.layout(header);
        let (result, pixels) = colour::pipelined(&layout, decoding.inline, |pipe| {
            scan::decode_scan(bytes, data_at, &parts, &grid, pipe, n)
        });
        let result = result?;
        decoding.output = Some(pixels);
        result
    } else {
        if decoding.store.is_empty() {
            decoding.allocate_store();
        }
        let mut store = scan::Store {
            planes: &decoding.planes,
            coefs: &mut decoding.store,
        };
        scan::decode_scan(bytes, data_at, &parts, &grid, &mut store, n)?
    };
    decoding.truncated |= truncated;
    Ok(end)
}

#[cfg(test)]
mod tests {
    use super::{Path, Scale, decode_with};

    /// The pipelined paths (one scan, rendered beside the decoding or on its thread) and the
    /// stored path (all coefficients kept, rendered on every core) give the same pixels.
    #[test]
    fn pipelined_and_stored_paths_agree() {
        use image::ImageEncoder;
        let (w, h) = (203usize, 131usize);
        let rgb: Vec<u8> = (0..w * h * 3)
            .map(|i| ((i * 7919) % 251) as u8 / 2 + ((i / (3 * w)) % 64) as u8)
            .collect();
        let mut bytes = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 80)
            .write_image(&rgb, w as u32, h as u32, image::ExtendedColorType::Rgb8)
            .unwrap();
        for scale in [Scale::Full, Scale::Half, Scale::Quarter, Scale::Eighth] {
            // The whole file, and one cut short (grey below the cut).
            for data in [&bytes[..], &bytes[..bytes.len() * 2 / 3]] {
                let stored = decode_with(data, scale, u64::MAX, Path::Stored).unwrap().1;
                for path in [Path::Threaded, Path::Inline] {
                    let piped = decode_with(data, scale, u64::MAX, path).unwrap().1;
                    assert_eq!(piped, stored, "{scale:?} {path:?} {} bytes", data.len());
                }
            }
        }
    }
}
