//! Drawings as one PDF of vector pages, each page the size of its drawing in points, so that
//! it prints at true scale at 100 %.
//!
//! Every page's content is drawn in cm with y down under one transformation (1 cm =
//! 72 / 2.54 pt, flipped), exactly as [`crate::raster`] draws it. A drawing placed on several
//! pages ([`crate::drawing::Item::Place`], a map on its tiles) is written once, as a form
//! XObject, and each page shows it through its own clip. Content streams are deflated. Vector
//! pages rather than page images: a map is a few dozen shapes, so the file is small, sharp at
//! any printer's resolution and written in milliseconds. Darkening
//! ([`crate::drawing::Blend::Darken`]) is the PDF blend mode `Darken` (PDF 1.4).

use crate::drawing::{Blend, Cap, Drawing, Item, Paint, Path, Segment};
use pdf_writer::types::{BlendMode, LineCapStyle, LineJoinStyle};
use pdf_writer::{Content, Filter, Finish, Name, Pdf, Rect as PdfRect, Ref};
use std::collections::HashMap;
use std::sync::Arc;

/// Points per cm.
pub const PT_PER_CM: f64 = 72.0 / 2.54;

/// The graphics state that darkens.
const DARKEN: Name<'static> = Name(b"Dk");

/// The forms of a document: one per distinct placed drawing.
struct Forms {
    refs: HashMap<*const Drawing, (Ref, String)>,
    order: Vec<Arc<Drawing>>,
}

impl Forms {
    fn collect(&mut self, drawing: &Drawing, next: &mut i32) {
        for item in drawing.items() {
            if let Item::Place { drawing: inner, .. } = item {
                let key = Arc::as_ptr(inner);
                if !self.refs.contains_key(&key) {
                    let name = format!("F{}", self.order.len());
                    self.refs.insert(key, (Ref::new(*next), name));
                    *next += 1;
                    self.order.push(inner.clone());
                    self.collect(inner, next);
                }
            }
        }
    }
}

/// One PDF holding `pages` in order, each a page of its drawing's size.
pub fn write(pages: &[Drawing]) -> Vec<u8> {
    let mut pdf = Pdf::new();
    let catalog = Ref::new(1);
    let tree = Ref::new(2);
    let darken = Ref::new(3);
    let mut next = 4;
    let mut forms = Forms {
        refs: HashMap::new(),
        order: Vec::new(),
    };
    for page in pages {
        forms.collect(page, &mut next);
    }
    // Two objects per page: the page and its content stream.
    let page_ids: Vec<(Ref, Ref)> = (0..pages.len())
        .map(|i| {
            let base = next + 2 * i as i32;
            (Ref::new(base), Ref::new(base + 1))
        })
        .collect();
    pdf.catalog(catalog).pages(tree);
    pdf.pages(tree)
        .kids(page_ids.iter().map(|p| p.0))
        .count(pages.len() as i32);
    pdf.ext_graphics(darken).blend_mode(BlendMode::Darken);
    for form in &forms.order {
        let (id, _) = forms.refs[&Arc::as_ptr(form)];
        let mut content = Content::new();
        emit(&mut content, form, &forms);
        let data = deflate(&content.finish());
        let (w, h) = form.size_cm();
        let mut x = pdf.form_xobject(id, &data);
        x.filter(Filter::FlateDecode);
        x.bbox(PdfRect::new(0.0, 0.0, w as f32, h as f32));
        let mut resources = x.resources();
        resources.ext_g_states().pair(DARKEN, darken);
        add_forms(&mut resources, form, &forms);
        resources.finish();
        x.finish();
    }
    for (page, &(page_id, content_id)) in pages.iter().zip(&page_ids) {
        let (w, h) = page.size_cm();
        let (w_pt, h_pt) = ((w * PT_PER_CM) as f32, (h * PT_PER_CM) as f32);
        let mut p = pdf.page(page_id);
        p.media_box(PdfRect::new(0.0, 0.0, w_pt, h_pt));
        p.parent(tree);
        p.contents(content_id);
        let mut resources = p.resources();
        resources.ext_g_states().pair(DARKEN, darken);
        add_forms(&mut resources, page, &forms);
        resources.finish();
        p.finish();
        let mut content = Content::new();
        let k = PT_PER_CM as f32;
        content.transform([k, 0.0, 0.0, -k, 0.0, h_pt]);
        emit(&mut content, page, &forms);
        let data = deflate(&content.finish());
        pdf.stream(content_id, &data).filter(Filter::FlateDecode);
    }
    pdf.finish()
}

fn deflate(bytes: &[u8]) -> Vec<u8> {
    miniz_oxide::deflate::compress_to_vec_zlib(bytes, 6)
}

/// The forms that `drawing` places directly, named in its resources.
fn add_forms(resources: &mut pdf_writer::writers::Resources<'_>, drawing: &Drawing, forms: &Forms) {
    let mut names: Vec<(&String, Ref)> = Vec::new();
    for item in drawing.items() {
        if let Item::Place { drawing: inner, .. } = item {
            let (id, name) = &forms.refs[&Arc::as_ptr(inner)];
            if !names.iter().any(|(n, _)| *n == name) {
                names.push((name, *id));
            }
        }
    }
    if !names.is_empty() {
        let mut x = resources.x_objects();
        for (name, id) in names {
            x.pair(Name(name.as_bytes()), id);
        }
    }
}

/// The content of `drawing` in its own cm (y down).
fn emit(c: &mut Content, drawing: &Drawing, forms: &Forms) {
    for item in drawing.items() {
        match item {
            Item::Fill { path, paint, blend } => {
                if path.is_empty() {
                    continue;
                }
                c.save_state();
                if *blend == Blend::Darken {
                    c.set_parameters(DARKEN);
                }
                match paint {
                    Paint::Grey(g) => {
                        c.set_fill_gray(*g as f32);
                        trace(c, path);
                        c.fill_nonzero();
                    }
                    Paint::Hatch(hatch) => {
                        trace(c, path);
                        c.clip_nonzero();
                        c.end_path();
                        if let Some(b) = path.bounds() {
                            c.set_fill_gray(1.0);
                            c.rect(
                                b.x0 as f32,
                                b.y0 as f32,
                                b.width() as f32,
                                b.height() as f32,
                            );
                            c.fill_nonzero();
                            c.set_stroke_gray(0.0);
                            c.set_line_width(hatch.line_width_cm() as f32);
                            c.set_line_cap(LineCapStyle::ButtCap);
                            for (a, e) in hatch.lines(b) {
                                c.move_to(a.0 as f32, a.1 as f32);
                                c.line_to(e.0 as f32, e.1 as f32);
                            }
                            c.stroke();
                        }
                    }
                }
                c.restore_state();
            }
            Item::Stroke {
                path,
                width_cm,
                grey,
                cap,
                blend,
            } => {
                if path.is_empty() {
                    continue;
                }
                c.save_state();
                if *blend == Blend::Darken {
                    c.set_parameters(DARKEN);
                }
                c.set_stroke_gray(*grey as f32);
                c.set_line_width(*width_cm as f32);
                c.set_line_cap(match cap {
                    Cap::Butt => LineCapStyle::ButtCap,
                    Cap::Round => LineCapStyle::RoundCap,
                });
                c.set_line_join(LineJoinStyle::RoundJoin);
                trace(c, path);
                c.stroke();
                c.restore_state();
            }
            Item::Place {
                drawing: inner,
                at,
                scale,
                clip,
            } => {
                let (_, name) = &forms.refs[&Arc::as_ptr(inner)];
                c.save_state();
                c.rect(
                    clip.x0 as f32,
                    clip.y0 as f32,
                    clip.width() as f32,
                    clip.height() as f32,
                );
                c.clip_nonzero();
                c.end_path();
                let k = *scale as f32;
                c.transform([k, 0.0, 0.0, k, at.0 as f32, at.1 as f32]);
                c.x_object(Name(name.as_bytes()));
                c.restore_state();
            }
        }
    }
}

/// The path's segments as PDF path operators (quadratic curves raised to cubic ones).
fn trace(c: &mut Content, path: &Path) {
    let f = |v: f64| v as f32;
    let mut current = (0.0, 0.0);
    let mut start = (0.0, 0.0);
    for s in path.segments() {
        match *s {
            Segment::MoveTo(p) => {
                c.move_to(f(p.0), f(p.1));
                current = p;
                start = p;
            }
            Segment::LineTo(p) => {
                c.line_to(f(p.0), f(p.1));
                current = p;
            }
            Segment::QuadTo(q, p) => {
                let c1 = (
                    current.0 + 2.0 / 3.0 * (q.0 - current.0),
                    current.1 + 2.0 / 3.0 * (q.1 - current.1),
                );
                let c2 = (p.0 + 2.0 / 3.0 * (q.0 - p.0), p.1 + 2.0 / 3.0 * (q.1 - p.1));
                c.cubic_to(f(c1.0), f(c1.1), f(c2.0), f(c2.1), f(p.0), f(p.1));
                current = p;
            }
            Segment::CubicTo(c1, c2, p) => {
                c.cubic_to(f(c1.0), f(c1.1), f(c2.0), f(c2.1), f(p.0), f(p.1));
                current = p;
            }
            Segment::Close => {
                c.close_path();
                current = start;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::canvas::Rect;

    fn count(pdf: &[u8], needle: &[u8]) -> usize {
        pdf.windows(needle.len()).filter(|w| *w == needle).count()
    }

    /// The numbers of every `/MediaBox [...]`.
    fn media_boxes(pdf: &[u8]) -> Vec<Vec<f64>> {
        let text = String::from_utf8_lossy(pdf);
        text.match_indices("/MediaBox [")
            .map(|(at, m)| {
                text[at + m.len()..]
                    .split(']')
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .map(|n| n.parse().unwrap())
                    .collect()
            })
            .collect()
    }

    /// Every stream's bytes, inflated.
    fn streams(pdf: &[u8]) -> Vec<String> {
        let mut out = Vec::new();
        let mut from = 0;
        while let Some(at) = pdf[from..].windows(7).position(|w| w == b"stream\n") {
            let start = from + at + 7;
            let end = start
                + pdf[start..]
                    .windows(9)
                    .position(|w| w == b"endstream")
                    .unwrap();
            let bytes = miniz_oxide::inflate::decompress_to_vec_zlib(&pdf[start..end - 1])
                .or_else(|_| miniz_oxide::inflate::decompress_to_vec_zlib(&pdf[start..end]))
                .unwrap();
            out.push(String::from_utf8_lossy(&bytes).into_owned());
            // Past "endstream", which itself ends in "stream".
            from = end + 9;
        }
        out
    }

    #[test]
    fn pages_are_their_size_in_points_and_drawn_in_flipped_cm() {
        let mut a4 = Drawing::new(21.0, 29.7).unwrap();
        a4.fill_rect(Rect::new(1.0, 2.0, 3.0, 4.0), 0.25);
        let small = Drawing::new(2.54, 1.27).unwrap();
        let pdf = write(&[a4, small]);
        assert!(pdf.starts_with(b"%PDF-"));
        let boxes = media_boxes(&pdf);
        assert_eq!(boxes.len(), 2);
        assert!((boxes[0][2] - 595.28).abs() < 0.01 && (boxes[0][3] - 841.89).abs() < 0.01);
        assert!((boxes[1][2] - 72.0).abs() < 0.01 && (boxes[1][3] - 36.0).abs() < 0.01);
        let content = &streams(&pdf)[0];
        assert!(
            content.contains("28.34") && content.contains("-28.34"),
            "{content}"
        );
        assert!(content.contains("0.25 g"), "{content}");
    }

    #[test]
    fn a_drawing_placed_on_many_pages_is_written_once() {
        let mut map = Drawing::new(50.0, 30.0).unwrap();
        map.fill(Path::circle((25.0, 15.0), 10.0), Paint::Grey(0.2));
        let map = Arc::new(map);
        let pages: Vec<Drawing> = (0..4)
            .map(|i| {
                let mut p = Drawing::new(21.0, 29.7).unwrap();
                p.place(
                    map.clone(),
                    (1.0 - 19.0 * f64::from(i), 1.0),
                    Rect::new(1.0, 1.0, 19.0, 27.7),
                );
                p
            })
            .collect();
        let pdf = write(&pages);
        assert_eq!(count(&pdf, b"/Subtype /Form"), 1);
        assert_eq!(count(&pdf, b"/Type /Page\n"), 4);
        assert_eq!(count(&pdf, b"/BM /Darken"), 1);
        let s = streams(&pdf);
        assert!(s.iter().filter(|c| c.contains("/F0 Do")).count() == 4);
        // The circle's curves are written once, in the form.
        assert_eq!(s.iter().filter(|c| c.contains(" c\n")).count(), 1);
    }
}
