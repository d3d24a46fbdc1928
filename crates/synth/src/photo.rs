//! Phone-photo effects applied to a rendered scene.
//!
//! The order follows a camera pipeline: the scene's light falls unevenly on the paper
//! (a smooth linear gradient of up to ±25 %, vignetting of up to 35 % at the corners, and in
//! 35 % of photos a soft-edged shadow of a hand or phone darkening a half-plane or an ellipse
//! by 15–45 %), the lens blurs slightly (Gaussian, σ 0.3–1.3 px at 1600 px, scaled with the
//! image), the white balance is off (warm or cool cast with ~5 % s.d. per channel, exposure
//! 0.8–1.1, a mild tone curve), the sensor adds noise (luminance 0.4–3 % plus weaker chroma
//! noise, stronger in dark areas), and the phone compresses to JPEG (re-encoded in memory at
//! quality 35–92). Perspective is not applied here: pages are rendered directly through a
//! homography (see [`crate::page`]), so glyph boxes stay exact and nothing is resampled twice.

use crate::render::Canvas;
use crate::util::{Rng, chance, clamped_normal, hash2, uni};
use image::RgbImage;

/// Parameters of the lighting and camera effects, drawn once per photo.
#[derive(Debug, Clone)]
pub struct Effects {
    /// Linear light gradient per unit of normalised x and y.
    pub gradient: (f32, f32),
    /// Corner darkening of the vignette.
    pub vignette: f32,
    /// Optional soft shadow: (centre x, centre y, normal angle, softness, darkness, elliptical?)
    pub shadow: Option<(f32, f32, f32, f32, f32, bool)>,
    /// Per-channel white-balance multipliers (including exposure).
    pub cast: [f32; 3],
    /// Tone-curve exponent.
    pub gamma: f32,
    /// Blur σ in pixels.
    pub blur: f32,
    /// Luminance noise σ.
    pub noise: f32,
    /// Noise seed.
    pub seed: u32,
}

impl Effects {
    /// Random effects; `scale` is the image's size relative to a 1600-px photo (blur grows with
    /// it).
    pub fn random(rng: &mut Rng, scale: f32) -> Effects {
        let exposure = uni(rng, 0.8, 1.1);
        let temp = clamped_normal(rng, 0.05, 0.12);
        let tint = clamped_normal(rng, 0.015, 0.04);
        let shadow = if chance(rng, 0.35) {
            Some((
                uni(rng, 0.0, 1.0),
                uni(rng, 0.0, 1.0),
                uni(rng, 0.0, std::f32::consts::TAU),
                uni(rng, 0.03, 0.25),
                uni(rng, 0.15, 0.45),
                chance(rng, 0.4),
            ))
        } else {
            None
        };
        Effects {
            gradient: (
                clamped_normal(rng, 0.12, 0.25),
                clamped_normal(rng, 0.12, 0.25),
            ),
            vignette: uni(rng, 0.0, 0.35),
            shadow,
            cast: [
                exposure * (1.0 + temp),
                exposure * (1.0 + tint),
                exposure * (1.0 - temp),
            ],
            gamma: uni(rng, 0.85, 1.2),
            blur: uni(rng, 0.3, 1.3) * scale.max(0.25),
            noise: uni(rng, 0.004, 0.03),
            seed: rand::RngExt::random(rng),
        }
    }

    /// Applies lighting, blur, colour cast and noise in place.
    pub fn apply(&self, c: &mut Canvas) {
        let (w, h) = (c.width as usize, c.height as usize);
        if w == 0 || h == 0 {
            return;
        }
        let (fw, fh) = (w as f32, h as f32);
        for y in 0..h {
            let ny = y as f32 / fh;
            for x in 0..w {
                let nx = x as f32 / fw;
                let mut l = 1.0 + self.gradient.0 * (nx - 0.5) + self.gradient.1 * (ny - 0.5);
                let r2 = (nx - 0.5).powi(2) + (ny - 0.5).powi(2);
                l *= 1.0 - self.vignette * r2 * 2.0;
                if let Some((sx, sy, ang, soft, dark, ellipse)) = self.shadow {
                    let d = if ellipse {
                        let dx = (nx - sx) / 0.45;
                        let dy = (ny - sy) / 0.3;
                        (dx * dx + dy * dy).sqrt() - 1.0
                    } else {
                        (nx - sx) * ang.cos() + (ny - sy) * ang.sin()
                    };
                    let t = (0.5 - d / (2.0 * soft)).clamp(0.0, 1.0);
                    let t = t * t * (3.0 - 2.0 * t);
                    l *= 1.0 - dark * t;
                }
                let i = 3 * (y * w + x);
                for k in 0..3 {
                    c.data[i + k] *= l.max(0.05);
                }
            }
        }
        gaussian_blur(c, self.blur);
        for y in 0..h {
            for x in 0..w {
                let i = 3 * (y * w + x);
                let (xi, yi) = (x as i32, y as i32);
                let lum_n =
                    (hash2(xi, yi, self.seed) + hash2(xi, yi, self.seed ^ 0xabc) - 1.0) * 1.7;
                let luma = (c.data[i] + c.data[i + 1] + c.data[i + 2]) / 3.0;
                let sigma = self.noise * (1.5 - luma.clamp(0.0, 1.0));
                for k in 0..3 {
                    let chroma =
                        (hash2(xi, yi, self.seed.wrapping_add(k as u32 * 101)) - 0.5) * 0.9;
                    let v = c.data[i + k] * self.cast[k];
                    let v = v.clamp(0.0, 1.0).powf(self.gamma);
                    c.data[i + k] = v + sigma * (lum_n + chroma);
                }
            }
        }
    }
}

/// Separable Gaussian blur with clamped edges.
pub fn gaussian_blur(c: &mut Canvas, sigma: f32) {
    if sigma < 0.2 || c.width == 0 || c.height == 0 {
        return;
    }
    let r = (sigma * 2.5).ceil() as i32;
    let mut k: Vec<f32> = (-r..=r)
        .map(|i| (-(i * i) as f32 / (2.0 * sigma * sigma)).exp())
        .collect();
    let s: f32 = k.iter().sum();
    k.iter_mut().for_each(|v| *v /= s);
    let (w, h) = (c.width as i32, c.height as i32);
    let mut tmp = vec![0.0f32; c.data.len()];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0f32; 3];
            for (j, kv) in k.iter().enumerate() {
                let xx = (x + j as i32 - r).clamp(0, w - 1);
                let i = 3 * (y * w + xx) as usize;
                for ch in 0..3 {
                    acc[ch] += kv * c.data[i + ch];
                }
            }
            let o = 3 * (y * w + x) as usize;
            tmp[o..o + 3].copy_from_slice(&acc);
        }
    }
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0f32; 3];
            for (j, kv) in k.iter().enumerate() {
                let yy = (y + j as i32 - r).clamp(0, h - 1);
                let i = 3 * (yy * w + x) as usize;
                for ch in 0..3 {
                    acc[ch] += kv * tmp[i + ch];
                }
            }
            let o = 3 * (y * w + x) as usize;
            c.data[o..o + 3].copy_from_slice(&acc);
        }
    }
}

/// Encodes to JPEG at `quality` and decodes again (compression artefacts).
pub fn jpeg_roundtrip(img: &RgbImage, quality: u8) -> Result<RgbImage, image::ImageError> {
    let mut buf = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut buf, quality.clamp(1, 100))
        .encode_image(img)?;
    Ok(image::load_from_memory_with_format(&buf, image::ImageFormat::Jpeg)?.to_rgb8())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn effects_keep_size_and_range() {
        let mut rng = Rng::seed_from_u64(5);
        let mut c = Canvas::new(64, 48, [0.9, 0.9, 0.85]);
        Effects::random(&mut rng, 1.0).apply(&mut c);
        let img = c.to_image();
        let j = jpeg_roundtrip(&img, 60).unwrap();
        assert_eq!(j.dimensions(), (64, 48));
        assert!(c.data.iter().all(|v| v.is_finite()));
    }
}
