//! From coefficients to interleaved RGB (or grey) pixels, a row of MCUs at a time.
//!
//! A band (one row of MCUs) is rendered by the inverse DCT into small buffers, one per
//! component, and converted at once into its output rows, so no full-size sample plane is ever
//! written. Two ways to feed bands:
//! - [`Pipe`], for the usual photo (one interleaved scan holding every component): the entropy
//!   decoder hands each finished band's coefficients to a second thread, which renders and
//!   converts it while the next band is decoded. The sequential entropy decoding and the rest
//!   thus overlap, and the coefficients stay in cache. Where the process may use only one
//!   core, the decoding thread renders each band itself as soon as it is finished instead: a
//!   second thread would then only add a switch between the two for every band.
//! - [`from_store`], for pictures of several scans: all coefficients are kept, then bands are
//!   rendered on every core.
//!
//! Subsampled chroma is upsampled by repetition: each output pixel takes the chroma sample whose
//! area covers it. libjpeg's default "fancy" upsampling interpolates instead; the difference is
//! at most the chroma step between two neighbouring samples, at colour edges, which the page
//! analysis (a colour-aware ink strength on a downscaled image) does not resolve. YCbCr is
//! converted with the JFIF equations in 16-bit fixed point.

use crate::idct::Basis;
use crate::scan::{CoefSink, Plane};
use rayon::prelude::*;
use std::sync::mpsc;

/// How three components are to be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Colour {
    /// One grey component.
    Grey,
    /// Y, Cb, Cr (JFIF).
    YCbCr,
    /// R, G, B stored as such (Adobe transform 0, or components named 'R', 'G', 'B').
    Rgb,
}

/// What rendering needs to know about the output.
pub(crate) struct Layout<'a> {
    pub planes: &'a [Plane],
    /// (horizontal, vertical) subsampling of each component relative to the largest factors.
    pub ratio: &'a [(usize, usize)],
    pub basis: &'a Basis,
    pub colour: Colour,
    pub width: usize,
    pub height: usize,
    /// Output rows per band: `n` times the largest vertical factor.
    pub band: usize,
}

impl Layout<'_> {
    fn channels(&self) -> usize {
        if self.colour == Colour::Grey { 1 } else { 3 }
    }

    /// Bytes of one band of output (the last may be shorter).
    fn band_bytes(&self) -> usize {
        self.width * self.channels() * self.band
    }

    /// A zeroed output of the right size.
    fn output(&self) -> Vec<u8> {
        vec![0u8; self.width * self.height * self.channels()]
    }

    /// Per-component sample buffers for one band.
    fn buffers(&self) -> Vec<Vec<u8>> {
        self.planes
            .iter()
            .map(|p| vec![0u8; p.stride * p.v * p.n])
            .collect()
    }

    /// Renders one band from each plane's coefficients for it into `rows`.
    fn render_band(&self, coefs: &[&[i16]], bufs: &mut [Vec<u8>], rows: &mut [u8]) {
        for ((p, c), buf) in self.planes.iter().zip(coefs).zip(bufs.iter_mut()) {
            p.render_rows(c, self.basis, buf);
        }
        let (width, channels) = (self.width, self.channels());
        let ratio = self.ratio;
        let same = ratio.iter().all(|&(rx, _)| rx == 1);
        for (y, row) in rows.chunks_exact_mut(width * channels).enumerate() {
            let line = |c: usize| {
                let s = self.planes[c].stride;
                &bufs[c][(y / ratio[c].1) * s..][..s]
            };
            match self.colour {
                Colour::Grey => row.copy_from_slice(&line(0)[..width]),
                Colour::Rgb | Colour::YCbCr => {
                    let (a, b, c) = (line(0), line(1), line(2));
                    let rgb = self.colour == Colour::Rgb;
                    if same {
                        let px = row.chunks_exact_mut(3);
                        for (((px, &s0), &s1), &s2) in px.zip(a).zip(b).zip(c) {
                            px.copy_from_slice(&convert(rgb, s0, s1, s2));
                        }
                    } else {
                        let (r1, r2) = (ratio[1].0, ratio[2].0);
                        for (x, px) in row.chunks_exact_mut(3).enumerate() {
                            let (s0, s1, s2) = (a[x / ratio[0].0], b[x / r1], c[x / r2]);
                            px.copy_from_slice(&convert(rgb, s0, s1, s2));
                        }
                    }
                }
            }
        }
    }
}

/// Renders every band from whole-picture coefficients, on every core.
pub(crate) fn from_store(layout: &Layout<'_>, coefs: &[Vec<i16>]) -> Vec<u8> {
    let mut out = layout.output();
    if out.is_empty() {
        return out;
    }
    out.par_chunks_mut(layout.band_bytes())
        .enumerate()
        .for_each_init(
            || layout.buffers(),
            |bufs, (band, rows)| {
                let slices: Vec<&[i16]> = layout
                    .planes
                    .iter()
                    .zip(coefs)
                    .map(|(p, c)| {
                        let len = p.band_len();
                        c.get(band * len..(band + 1) * len).unwrap_or(&[])
                    })
                    .collect();
                layout.render_band(&slices, bufs, rows);
            },
        );
    out
}

/// A band's coefficients, one buffer per plane.
type Band = Vec<Vec<i16>>;

/// The entropy decoder's side of the pipeline: fills one band at a time and hands it on to
/// be rendered.
pub(crate) struct Pipe<'p> {
    planes: &'p [Plane],
    current: Band,
    first_row: Vec<usize>,
    render: Render<'p>,
}

/// Where a finished band goes.
enum Render<'p> {
    /// To the rendering thread, which sends emptied buffers back.
    Thread {
        to_render: mpsc::SyncSender<(usize, Band)>,
        spare: mpsc::Receiver<Band>,
    },
    /// Rendered at once, on the decoding thread, into the next rows of the output: with one
    /// core, a second thread only adds a switch between the two for every band.
    Inline {
        layout: &'p Layout<'p>,
        bufs: Vec<Vec<u8>>,
        rows: std::slice::ChunksMut<'p, u8>,
    },
}

impl CoefSink for Pipe<'_> {
    #[inline(always)]
    fn slot(&mut self, plane: usize, row: usize, col: usize) -> Option<&mut [i16]> {
        let p = &self.planes[plane];
        let r = row.checked_sub(self.first_row[plane])?;
        if r >= p.v || col >= p.blocks_w {
            return None;
        }
        let nn = p.block_len();
        let at = (r * p.blocks_w + col) * nn;
        Some(&mut self.current[plane][at..at + nn])
    }

    fn band(&mut self, _mcu_row: usize) -> Option<&mut [Vec<i16>]> {
        // `current` is always the band of the MCU row being decoded.
        Some(&mut self.current)
    }

    fn row_done(&mut self, mcu_row: usize) -> bool {
        for (first, p) in self.first_row.iter_mut().zip(self.planes) {
            *first = (mcu_row + 1) * p.v;
        }
        match &mut self.render {
            Render::Thread { to_render, spare } => {
                let next = match spare.try_recv() {
                    Ok(mut band) => {
                        band.iter_mut().for_each(|b| b.fill(0));
                        band
                    }
                    Err(_) => self.planes.iter().map(|p| vec![0; p.band_len()]).collect(),
                };
                let done = std::mem::replace(&mut self.current, next);
                to_render.send((mcu_row, done)).is_ok()
            }
            Render::Inline { layout, bufs, rows } => {
                if let Some(rows) = rows.next() {
                    let slices: Vec<&[i16]> = self.current.iter().map(|c| c.as_slice()).collect();
                    layout.render_band(&slices, bufs, rows);
                }
                self.current.iter_mut().for_each(|b| b.fill(0));
                true
            }
        }
    }
}

/// Runs `decode` (the entropy decoding of one scan into the [`Pipe`] it is given) beside a
/// thread that renders the bands it finishes, or, when `inline`, rendering each band on its
/// own thread as soon as it is finished. Bands never finished stay mid-grey.
pub(crate) fn pipelined<T>(
    layout: &Layout<'_>,
    inline: bool,
    decode: impl FnOnce(&mut Pipe<'_>) -> T,
) -> (T, Vec<u8>) {
    let mut out = layout.output();
    let band_bytes = layout.band_bytes().max(1);
    let current = || -> Band {
        layout
            .planes
            .iter()
            .map(|p| vec![0; p.band_len()])
            .collect()
    };
    if inline {
        let mut pipe = Pipe {
            planes: layout.planes,
            current: current(),
            first_row: vec![0; layout.planes.len()],
            render: Render::Inline {
                layout,
                bufs: layout.buffers(),
                rows: out.chunks_mut(band_bytes),
            },
        };
        let result = decode(&mut pipe);
        if let Render::Inline { rows, .. } = pipe.render {
            for rows in rows {
                rows.fill(128);
            }
        }
        return (result, out);
    }
    let (to_render, bands) = mpsc::sync_channel::<(usize, Band)>(4);
    let (give_back, spare) = mpsc::channel::<Band>();
    let mut pipe = Pipe {
        planes: layout.planes,
        current: current(),
        first_row: vec![0; layout.planes.len()],
        render: Render::Thread { to_render, spare },
    };
    let result = std::thread::scope(|scope| {
        let out = &mut out;
        scope.spawn(move || {
            let mut bufs = layout.buffers();
            let mut rendered = 0usize;
            let mut chunks = out.chunks_mut(band_bytes);
            for (band, coefs) in bands {
                // Bands arrive in order; any skipped (never, in practice) stay grey.
                while rendered < band {
                    if let Some(rows) = chunks.next() {
                        rows.fill(128);
                    }
                    rendered += 1;
                }
                if let Some(rows) = chunks.next() {
                    let slices: Vec<&[i16]> = coefs.iter().map(|c| c.as_slice()).collect();
                    layout.render_band(&slices, &mut bufs, rows);
                }
                rendered += 1;
                let _ = give_back.send(coefs);
            }
            for rows in chunks {
                rows.fill(128);
            }
        });
        let result = decode(&mut pipe);
        // Closing the channel lets the rendering thread finish.
        drop(pipe);
        result
    });
    (result, out)
}

#[inline(always)]
fn convert(rgb: bool, s0: u8, s1: u8, s2: u8) -> [u8; 3] {
    if rgb {
        [s0, s1, s2]
    } else {
        ycbcr_to_rgb(s0, s1, s2)
    }
}

/// JFIF YCbCr → RGB, rounded, in 16-bit fixed point.
#[inline(always)]
pub(crate) fn ycbcr_to_rgb(y: u8, cb: u8, cr: u8) -> [u8; 3] {
    let y = (y as i32) << 16;
    let cb = cb as i32 - 128;
    let cr = cr as i32 - 128;
    const HALF: i32 = 1 << 15;
    let r = (y + 91_881 * cr + HALF) >> 16;
    let g = (y - 22_554 * cb - 46_802 * cr + HALF) >> 16;
    let b = (y + 116_130 * cb + HALF) >> 16;
    [
        r.clamp(0, 255) as u8,
        g.clamp(0, 255) as u8,
        b.clamp(0, 255) as u8,
    ]
}

#[cfg(test)]
mod tests {
    use super::ycbcr_to_rgb;

    #[test]
    fn conversion_matches_the_jfif_equations() {
        for &(y, cb, cr) in &[
            (0u8, 128u8, 128u8),
            (255, 128, 128),
            (120, 40, 200),
            (30, 250, 10),
        ] {
            let (yf, cbf, crf) = (y as f64, cb as f64 - 128.0, cr as f64 - 128.0);
            let want = [
                yf + 1.402 * crf,
                yf - 0.344_136 * cbf - 0.714_136 * crf,
                yf + 1.772 * cbf,
            ];
            let got = ycbcr_to_rgb(y, cb, cr);
            for c in 0..3 {
                assert!(
                    (got[c] as f64 - want[c].round().clamp(0.0, 255.0)).abs() <= 1.0,
                    "{y} {cb} {cr}: {got:?} vs {want:?}"
                );
            }
        }
    }
}
