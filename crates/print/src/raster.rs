//! A [`Drawing`] as pixels: anti-aliased, 8-bit grey, rendered with tiny-skia in bands of
//! rows so that a wall-sized poster at 300 dpi needs its grey image and one band, not four
//! bytes a pixel for the whole.

use crate::canvas::Rect;
use crate::drawing::{Blend, Cap, Drawing, Item, Paint, Path, Segment};
use crate::{PrintError, check_size};
use image::{GrayImage, Luma};
use tiny_skia as sk;

/// Rows rendered at a time.
const BAND_ROWS: u32 = 1024;

/// The size in whole pixels of `drawing` at `px_per_cm` (at least one each way).
///
/// # Errors
/// [`PrintError::BadResolution`] or [`PrintError::TooLarge`].
pub fn size_px(drawing: &Drawing, px_per_cm: f64) -> Result<(u32, u32), PrintError> {
    let (w, h) = drawing.size_cm();
    check_size(w, h, px_per_cm)?;
    Ok((
        (w * px_per_cm).round().max(1.0) as u32,
        (h * px_per_cm).round().max(1.0) as u32,
    ))
}

/// `drawing` at `px_per_cm` on white.
///
/// # Errors
/// [`PrintError::BadResolution`] or [`PrintError::TooLarge`].
pub fn render(drawing: &Drawing, px_per_cm: f64) -> Result<GrayImage, PrintError> {
    let (w, h) = size_px(drawing, px_per_cm)?;
    let mut out = GrayImage::from_pixel(w, h, Luma([255]));
    let mut y0 = 0;
    while y0 < h {
        let rows = BAND_ROWS.min(h - y0);
        let band = render_band(drawing, px_per_cm, w, y0, rows);
        let start = y0 as usize * w as usize;
        let dst = &mut out.as_mut()[start..start + rows as usize * w as usize];
        for (d, px) in dst.iter_mut().zip(band.pixels()) {
            *d = px.red();
        }
        y0 += rows;
    }
    Ok(out)
}

/// Rows `y0 .. y0 + rows` of the picture, `w` pixels wide.
fn render_band(drawing: &Drawing, px_per_cm: f64, w: u32, y0: u32, rows: u32) -> sk::Pixmap {
    let mut pixmap = sk::Pixmap::new(w, rows).expect("a band has a positive size");
    pixmap.fill(sk::Color::WHITE);
    let s = px_per_cm as f32;
    let transform = sk::Transform::from_row(s, 0.0, 0.0, s, 0.0, -(y0 as f32));
    let visible = Rect {
        x0: 0.0,
        y0: f64::from(y0) / px_per_cm,
        x1: f64::from(w) / px_per_cm,
        y1: f64::from(y0 + rows) / px_per_cm,
    };
    let mut painter = Painter {
        pixmap: &mut pixmap,
    };
    painter.draw(drawing, transform, None, visible);
    pixmap
}

struct Painter<'a> {
    pixmap: &'a mut sk::Pixmap,
}

impl Painter<'_> {
    /// Paints `drawing` under `transform` (cm of the drawing → pixels of the band), within
    /// `mask`; `visible` is the part of the drawing that can reach the band, in its cm.
    fn draw(
        &mut self,
        drawing: &Drawing,
        transform: sk::Transform,
        mask: Option<&sk::Mask>,
        visible: Rect,
    ) {
        for item in drawing.items() {
            match item {
                Item::Fill { path, paint, blend } => {
                    let Some(p) = sk_path(path) else { continue };
                    if !overlaps(path.bounds(), visible) {
                        continue;
                    }
                    match paint {
                        Paint::Grey(g) => {
                            let paint = solid(*g, *blend);
                            self.pixmap.fill_path(
                                &p,
                                &paint,
                                sk::FillRule::Winding,
                                transform,
                                mask,
                            );
                        }
                        Paint::Hatch(hatch) => {
                            let white = solid(1.0, *blend);
                            self.pixmap.fill_path(
                                &p,
                                &white,
                                sk::FillRule::Winding,
                                transform,
                                mask,
                            );
                            let Some(area) = path.bounds().and_then(|b| intersect(b, visible))
                            else {
                                continue;
                            };
                            let inside = self.mask_of(&p, transform, mask);
                            let mut lines = Path::new();
                            for (a, b) in hatch.lines(area) {
                                lines.move_to(a).line_to(b);
                            }
                            if let Some(l) = sk_path(&lines) {
                                let stroke = sk::Stroke {
                                    width: hatch.line_width_cm() as f32,
                                    line_cap: sk::LineCap::Butt,
                                    ..sk::Stroke::default()
                                };
                                self.pixmap.stroke_path(
                                    &l,
                                    &solid(0.0, *blend),
                                    &stroke,
                                    transform,
                                    Some(&inside),
                                );
                            }
                        }
                    }
                }
                Item::Stroke {
                    path,
                    width_cm,
                    grey,
                    cap,
                    blend,
                } => {
                    let Some(p) = sk_path(path) else { continue };
                    let reach = path.bounds().map(|b| grow(b, width_cm / 2.0));
                    if !overlaps(reach, visible) {
                        continue;
                    }
                    let stroke = sk::Stroke {
                        width: *width_cm as f32,
                        line_cap: match cap {
                            Cap::Butt => sk::LineCap::Butt,
                            Cap::Round => sk::LineCap::Round,
                        },
                        line_join: sk::LineJoin::Round,
                        ..sk::Stroke::default()
                    };
                    self.pixmap
                        .stroke_path(&p, &solid(*grey, *blend), &stroke, transform, mask);
                }
                Item::Place {
                    drawing,
                    at,
                    scale,
                    clip,
                } => {
                    let Some(shown) = intersect(*clip, visible) else {
                        continue;
                    };
                    let Some(clip_path) = sk_path(&Path::rect(*clip)) else {
                        continue;
                    };
                    let inner = self.mask_of(&clip_path, transform, mask);
                    let t = transform
                        .pre_translate(at.0 as f32, at.1 as f32)
                        .pre_scale(*scale as f32, *scale as f32);
                    let seen = Rect {
                        x0: (shown.x0 - at.0) / scale,
                        y0: (shown.y0 - at.1) / scale,
                        x1: (shown.x1 - at.0) / scale,
                        y1: (shown.y1 - at.1) / scale,
                    };
                    self.draw(drawing, t, Some(&inner), seen);
                }
            }
        }
    }

    /// The mask of `path` within `outer` (anti-aliased).
    fn mask_of(
        &self,
        path: &sk::Path,
        transform: sk::Transform,
        outer: Option<&sk::Mask>,
    ) -> sk::Mask {
        let mut m = match outer {
            Some(o) => o.clone(),
            None => {
                let mut m = sk::Mask::new(self.pixmap.width(), self.pixmap.height())
                    .expect("a band has a positive size");
                m.data_mut().fill(255);
                m
            }
        };
        m.intersect_path(path, sk::FillRule::Winding, true, transform);
        m
    }
}

fn solid(grey: f64, blend: Blend) -> sk::Paint<'static> {
    let v = (grey.clamp(0.0, 1.0) * 255.0).round() as u8;
    let mut paint = sk::Paint::default();
    paint.set_color_rgba8(v, v, v, 255);
    paint.anti_alias = true;
    paint.blend_mode = match blend {
        Blend::Normal => sk::BlendMode::SourceOver,
        Blend::Darken => sk::BlendMode::Darken,
    };
    paint
}

fn sk_path(path: &Path) -> Option<sk::Path> {
    let mut b = sk::PathBuilder::new();
    let f = |v: f64| v as f32;
    for s in path.segments() {
        match *s {
            Segment::MoveTo(p) => b.move_to(f(p.0), f(p.1)),
            Segment::LineTo(p) => b.line_to(f(p.0), f(p.1)),
            Segment::QuadTo(c, p) => b.quad_to(f(c.0), f(c.1), f(p.0), f(p.1)),
            Segment::CubicTo(c1, c2, p) => {
                b.cubic_to(f(c1.0), f(c1.1), f(c2.0), f(c2.1), f(p.0), f(p.1));
            }
            Segment::Close => b.close(),
        }
    }
    b.finish()
}

fn grow(r: Rect, by: f64) -> Rect {
    Rect {
        x0: r.x0 - by,
        y0: r.y0 - by,
        x1: r.x1 + by,
        y1: r.y1 + by,
    }
}

fn intersect(a: Rect, b: Rect) -> Option<Rect> {
    let r = Rect {
        x0: a.x0.max(b.x0),
        y0: a.y0.max(b.y0),
        x1: a.x1.min(b.x1),
        y1: a.y1.min(b.y1),
    };
    (r.x0 < r.x1 && r.y0 < r.y1).then_some(r)
}

fn overlaps(bounds: Option<Rect>, visible: Rect) -> bool {
    // A path may reach a pixel's edge without covering its centre: a pixel's slack each way.
    bounds.is_some_and(|b| {
        b.x0 <= visible.x1 + 0.05
            && b.x1 >= visible.x0 - 0.05
            && b.y0 <= visible.y1 + 0.05
            && b.y1 >= visible.y0 - 0.05
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drawing::Hatch;
    use std::sync::Arc;

    fn mean(img: &GrayImage, r: (u32, u32, u32, u32)) -> f64 {
        let mut sum = 0.0;
        let mut n = 0.0;
        for y in r.1..r.3 {
            for x in r.0..r.2 {
                sum += f64::from(img.get_pixel(x, y).0[0]);
                n += 1.0;
            }
        }
        sum / n
    }

    #[test]
    fn shapes_land_where_their_cm_say() {
        let mut d = Drawing::new(4.0, 3.0).unwrap();
        d.fill_rect(Rect::new(1.0, 1.0, 2.0, 1.0), 0.0);
        let img = render(&d, 10.0).unwrap();
        assert_eq!(img.dimensions(), (40, 30));
        assert_eq!(img.get_pixel(10, 10).0[0], 0);
        assert_eq!(img.get_pixel(29, 19).0[0], 0);
        assert_eq!(img.get_pixel(9, 10).0[0], 255);
        assert_eq!(img.get_pixel(30, 19).0[0], 255);
        let dark = img.pixels().filter(|p| p.0[0] < 128).count();
        assert_eq!(dark, 200);
    }

    #[test]
    fn bands_join_without_a_seam() {
        // 30 cm at 100 px/cm: three bands of 1024 rows.
        let mut d = Drawing::new(1.0, 30.0).unwrap();
        d.stroke(
            Path::polyline(&[(0.5, 0.5), (0.5, 29.5)]),
            0.4,
            0.2,
            Cap::Round,
        );
        let img = render(&d, 100.0).unwrap();
        for y in [1023, 1024, 2047, 2048] {
            assert_eq!(img.get_pixel(50, y).0[0], 51, "row {y}");
        }
        assert_eq!(img.get_pixel(50, 2990).0[0], 255);
    }

    #[test]
    fn darken_keeps_the_darker_grey_and_placing_clips() {
        let mut inner = Drawing::new(2.0, 2.0).unwrap();
        inner.fill_rect(Rect::new(0.0, 0.0, 2.0, 2.0), 0.3);
        let inner = Arc::new(inner);
        let mut d = Drawing::new(8.0, 2.0).unwrap();
        d.fill_rect(Rect::new(0.0, 0.0, 3.0, 2.0), 0.6);
        d.push(Item::Fill {
            path: Path::rect(Rect::new(0.0, 0.0, 6.0, 1.0)),
            paint: Paint::Grey(0.8),
            blend: Blend::Darken,
        });
        d.place(inner, (4.0, 0.0), Rect::new(4.0, 1.0, 5.0, 1.0));
        let img = render(&d, 10.0).unwrap();
        // Darker below stays, lighter below is darkened.
        assert_eq!(img.get_pixel(5, 5).0[0], 153);
        assert_eq!(img.get_pixel(35, 5).0[0], 204);
        // The placed drawing shows only inside its clip.
        assert_eq!(img.get_pixel(45, 15).0[0], 77);
        assert_eq!(img.get_pixel(45, 5).0[0], 204);
        assert_eq!(img.get_pixel(55, 15).0[0], 77);
        assert_eq!(img.get_pixel(65, 15).0[0], 255);
    }

    #[test]
    fn a_hatch_inks_its_share_inside_its_shape_only() {
        let mut d = Drawing::new(4.0, 4.0).unwrap();
        d.fill(
            Path::rect(Rect::new(1.0, 1.0, 2.0, 2.0)),
            Paint::Hatch(Hatch {
                ink: 0.6,
                period_cm: 0.1,
                angle_deg: 45.0,
            }),
        );
        let img = render(&d, 100.0).unwrap();
        let inside = mean(&img, (110, 110, 290, 290));
        assert!((inside - 0.4 * 255.0).abs() < 8.0, "{inside}");
        assert_eq!(mean(&img, (0, 0, 400, 95)), 255.0);
        assert_eq!(mean(&img, (305, 0, 400, 400)), 255.0);
    }
}
