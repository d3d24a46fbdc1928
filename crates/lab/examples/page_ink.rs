//! Debugging aid: the ink the page analysis kept (white) over the photo at working size, as a
//! PNG: `cargo run --release -p hpl-lab --example page_ink -- PHOTO OUT.png`.
fn main() {
    let mut args = std::env::args().skip(1);
    let photo_path = args.next().expect("PHOTO");
    let out = args.next().expect("OUT.png");
    let photo = hpl_vision::load_photo_file(std::path::Path::new(&photo_path), &Default::default())
        .expect("photo");
    let page = hpl_vision::analyse(&photo, None).expect("analysis");
    let mut rgb = photo.rgb.clone();
    for (p, ink) in rgb.pixels_mut().zip(page.ink.pixels()) {
        if ink[0] != 0 {
            *p = image::Rgb([255, 255, 255]);
        } else {
            p.0 = p.0.map(|v| v / 3);
        }
    }
    rgb.save(out).expect("write");
}
