//! Reads the benchmark photo many times, for a profiler: `perf record ./profile_read 30`.
//! A second argument sets the working image's long side (`profile_read 30 1008`); without it
//! the photo is read as `hpl read` reads it (first look and all).
use hpl_core::LayoutMode;
use hpl_reader::{Model, Reader};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    // The benchmark's photo, cached so that a profile shows only the reading.
    let cache = std::env::temp_dir().join("hpl-bench-photo.jpg");
    let jpeg = std::fs::read(&cache).unwrap_or_else(|_| {
        let (jpeg, _truth) = hpl_synth::phone_jpeg(7, Some(LayoutMode::Sheet));
        std::fs::write(&cache, &jpeg).expect("cache the photo");
        jpeg
    });
    let t = std::time::Instant::now();
    let mut reader = Reader::new(Model::shipped().expect("model"));
    if let Some(px) = std::env::args().nth(2).and_then(|a| a.parse().ok()) {
        reader.load_options.working_long_side = px;
        reader.load_options.min_long_side = px;
    }
    eprintln!("model load {:.1} ms", t.elapsed().as_secs_f64() * 1000.0);
    let t = std::time::Instant::now();
    for _ in 0..n {
        let r = reader.read_bytes(&jpeg, None).expect("read");
        std::hint::black_box(r.symbols.len());
    }
    eprintln!(
        "{:.1} ms per read",
        t.elapsed().as_secs_f64() * 1000.0 / n as f64
    );
    // Stage by stage, one after the other, at the size the read above worked at (the first
    // look's, unless a size was given).
    let mut options = reader.load_options.clone();
    if let Some(m) = reader.first_look {
        options.min_long_side = options.min_long_side.min(m);
    }
    let ms = |t: std::time::Instant| t.elapsed().as_secs_f64() * 1000.0 / n as f64;
    let t = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(hpl_vision::load_photo(&jpeg, &options).expect("load"));
    }
    eprintln!("load {:.1} ms", ms(t));
    let photo = hpl_vision::load_photo(&jpeg, &options).expect("load");
    let t = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(hpl_vision::analyse(&photo, None).expect("analyse"));
    }
    eprintln!("analyse {:.1} ms", ms(t));
    let page = hpl_vision::analyse(&photo, None).expect("analyse");
    let t = std::time::Instant::now();
    for _ in 0..n {
        for g in &page.glyphs {
            std::hint::black_box(reader.classify_glyph(&photo.rgb, g).expect("classify"));
        }
    }
    eprintln!("{} glyphs, one by one {:.1} ms", page.glyphs.len(), ms(t));
    let t = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(
            reader
                .read_analysed(photo.clone(), page.clone())
                .expect("read"),
        );
    }
    eprintln!(
        "glyphs as `hpl read` does them (both cores) {:.1} ms",
        ms(t)
    );
}
