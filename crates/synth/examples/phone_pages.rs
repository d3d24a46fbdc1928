//! Test photos at a phone's resolution: `phone_pages OUT COUNT SEED`.
//!
//! `hpl synth sheets` renders 1600 × 1200 pages (the working size), which the reader decodes at
//! full size. A phone photo is 4032 × 3024 and is decoded at reduced scale (1/4 for the first
//! look, 1/2 when that look is unsure), a different decoding path; these pages (first hand,
//! with the page seeds and JPEG qualities `write_pages` uses; landscape and portrait in turn)
//! check that path. Same file layout as `hpl synth sheets`.
use rayon::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out, count, seed] = &args[..] else {
        eprintln!("usage: phone_pages OUT COUNT SEED");
        std::process::exit(2);
    };
    let out = std::path::Path::new(out);
    let count: usize = count.parse().expect("COUNT is a number");
    let seed: u64 = seed.parse().expect("SEED is a number");
    std::fs::create_dir_all(out).expect("create OUT");
    (0..count).into_par_iter().for_each(|i| {
        let page_seed = hpl_synth::page_seed(seed, i);
        // Landscape and portrait in turn.
        let portrait = i % 2 == 1;
        let (w, h) = if portrait { (3024, 4032) } else { (4032, 3024) };
        let (img, mut truth) = hpl_synth::render_page_sized(page_seed, None, w, h);
        let name = format!("page_{i:05}.jpg");
        truth.image = name.clone();
        let file = std::io::BufWriter::new(std::fs::File::create(out.join(&name)).expect("create"));
        image::codecs::jpeg::JpegEncoder::new_with_quality(
            file,
            hpl_synth::page_quality(page_seed),
        )
        .encode_image(&img)
        .expect("encode");
        let json = std::fs::File::create(out.join(format!("page_{i:05}.json"))).expect("create");
        serde_json::to_writer_pretty(json, &truth).expect("write truth");
    });
}
