//! Times loading the shipped model: `cargo run --release -p hpl-reader --example load_model -- [RUNS]`.
//!
//! Prints the fastest, median and slowest of `RUNS` loads (default 20), each from the embedded
//! bytes to a ready [`hpl_reader::Model`].
use std::time::Instant;

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("RUNS is a number"))
        .unwrap_or(20);
    let mut times: Vec<f64> = (0..runs.max(1))
        .map(|_| {
            let start = Instant::now();
            let model = hpl_reader::Model::shipped().expect("the shipped model loads");
            let ms = start.elapsed().as_secs_f64() * 1e3;
            std::hint::black_box(model);
            ms
        })
        .collect();
    times.sort_by(f64::total_cmp);
    println!(
        "Model::shipped(), {} loads: fastest {:.2} ms, median {:.2} ms, slowest {:.2} ms",
        times.len(),
        times[0],
        times[times.len() / 2],
        times[times.len() - 1]
    );
}
