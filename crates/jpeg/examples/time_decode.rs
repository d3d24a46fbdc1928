//! Times a decode of one JPEG at each scale, against `jpeg-decoder`: `time_decode PHOTO [N] [SCALE]`.
fn main() {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .expect("usage: time_decode PHOTO [N] [Full|Half|Quarter|Eighth]");
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(10);
    let bytes = std::fs::read(&path).expect("read the photo");
    let only = args.next();
    for scale in [
        hpl_jpeg::Scale::Full,
        hpl_jpeg::Scale::Half,
        hpl_jpeg::Scale::Quarter,
        hpl_jpeg::Scale::Eighth,
    ] {
        if only.as_deref().is_some_and(|o| o != format!("{scale:?}")) {
            continue;
        }
        let t = std::time::Instant::now();
        for _ in 0..n {
            std::hint::black_box(hpl_jpeg::decode(&bytes, scale, u64::MAX).expect("decode"));
        }
        let ours = t.elapsed().as_secs_f64() * 1000.0 / n as f64;
        let (w, h) = {
            let hd = hpl_jpeg::read_header(&bytes).expect("header");
            scale.output_size(hd.width, hd.height)
        };
        let t = std::time::Instant::now();
        for _ in 0..n {
            let mut d = jpeg_decoder::Decoder::new(&bytes[..]);
            d.read_info().expect("header");
            d.scale(w as u16, h as u16).expect("scale");
            std::hint::black_box(d.decode().expect("decode"));
        }
        let theirs = t.elapsed().as_secs_f64() * 1000.0 / n as f64;
        println!("{scale:?} {w}x{h}: hpl-jpeg {ours:.1} ms, jpeg-decoder {theirs:.1} ms");
    }
}
