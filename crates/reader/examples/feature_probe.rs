//! Prints, per class, the mean and sign balance of named features on synthetic glyphs, and the
//! time split between masking and describing:
//! `cargo run --release -p hpl-reader --example feature_probe -- N NAME...`
use hpl_core::Symbol;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args[0].parse().unwrap();
    let names = hpl_features::feature_names();
    let wanted: Vec<usize> = args[1..]
        .iter()
        .map(|a| {
            names
                .iter()
                .position(|n| n == a)
                .unwrap_or_else(|| panic!("no feature {a}"))
        })
        .collect();
    let centroids = hpl_features::ClassCentroids::fit(std::iter::empty());
    let (mut t_mask, mut t_feat) = (0.0, 0.0);
    for symbol in [
        Symbol::Up,
        Symbol::Down,
        Symbol::RotateRight,
        Symbol::RotateLeft,
    ] {
        let mut sums = vec![0.0; wanted.len()];
        let mut pos = vec![0usize; wanted.len()];
        let mut count = 0;
        for i in 0..n {
            let crop = hpl_synth::render_glyph(symbol, 5000 + i as u64);
            let t = std::time::Instant::now();
            let Ok(mask) = hpl_vision::glyph_mask_in_crop(&crop, None) else {
                continue;
            };
            t_mask += t.elapsed().as_secs_f64();
            let t = std::time::Instant::now();
            let f = hpl_features::describe(&mask).unwrap();
            t_feat += t.elapsed().as_secs_f64();
            let v = hpl_features::feature_vector(&f, &centroids);
            if symbol == Symbol::RotateRight
                && v[wanted[0]] > 0.0
                && std::env::var_os("HPL_DUMP_WRONG").is_some()
            {
                std::fs::create_dir_all("/tmp/hpl/wrong").unwrap();
                crop.save(format!("/tmp/hpl/wrong/{i:04}.png")).unwrap();
            }
            for (k, &j) in wanted.iter().enumerate() {
                sums[k] += v[j];
                pos[k] += (v[j] > 0.0) as usize;
            }
            count += 1;
        }
        for (k, a) in args[1..].iter().enumerate() {
            println!(
                "{:>13} {a:>28}: mean {:+.4}  positive {}/{count}",
                symbol.id(),
                sums[k] / count as f64,
                pos[k]
            );
        }
    }
    println!(
        "mask {:.1} ms/glyph, describe {:.1} ms/glyph",
        t_mask * 1000.0 / (4 * n) as f64,
        t_feat * 1000.0 / (4 * n) as f64
    );
}
