//! Reads a folder of synthetic photos (`hpl synth sheets`) and compares each reading with its
//! ground truth: `cargo run --release -p hpl-lab --example page_report -- DIR [--verbose] [--model M]`.
//!
//! Prints the exact-program rate, missed and extra symbols (boxes matched at IoU ≥ 0.5), layout
//! mode, and the share of matched symbols classified right, overall and per mode. With
//! `--verbose` it lists every photo that was not read exactly, with what went wrong. Photos from
//! `hpl synth sheets` carry scene tags (ink, paper, table, shadow…): the figures are repeated per
//! tag, so the conditions that fail stand out. `--working PX` reads every photo once at that
//! long side; `--no-first-look` once at the default size (no first look at a smaller one).
use hpl_core::{BBox, GroundTruth, LayoutMode};
use hpl_reader::{Model, Reader};
use rayon::prelude::*;
use std::path::PathBuf;

#[derive(Default, Clone, Copy)]
struct Tally {
    photos: usize,
    exact: usize,
    mode_ok: usize,
    truth: usize,
    found: usize,
    matched: usize,
    class_ok: usize,
    unreadable: usize,
}

impl Tally {
    fn add(&mut self, o: &Tally) {
        self.photos += o.photos;
        self.exact += o.exact;
        self.mode_ok += o.mode_ok;
        self.truth += o.truth;
        self.found += o.found;
        self.matched += o.matched;
        self.class_ok += o.class_ok;
        self.unreadable += o.unreadable;
    }

    fn print(&self, label: &str) {
        println!(
            "{label:14} photos {:3}  exact {:3} ({:.1} %)  mode ok {:3}  missed {:4}/{:4}  extra {:4}  classified {:.1} %  unreadable {}",
            self.photos,
            self.exact,
            100.0 * self.exact as f64 / self.photos.max(1) as f64,
            self.mode_ok,
            self.truth - self.matched,
            self.truth,
            self.found - self.matched,
            100.0 * self.class_ok as f64 / self.matched.max(1) as f64,
            self.unreadable,
        );
    }
}

/// Greedy one-to-one matching of found boxes to truth boxes, best IoU first per truth box.
fn matches(truth: &[BBox], found: &[BBox]) -> Vec<Option<usize>> {
    let mut used = vec![false; found.len()];
    truth
        .iter()
        .map(|t| {
            let best = found
                .iter()
                .enumerate()
                .filter(|(j, b)| !used[*j] && b.iou(t) >= 0.5)
                .max_by(|a, b| a.1.iou(t).total_cmp(&b.1.iou(t)))
                .map(|(j, _)| j);
            if let Some(j) = best {
                used[j] = true;
            }
            best
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = PathBuf::from(
        args.first()
            .ok_or("usage: DIR [--verbose] [--model M] [--working PX] [--no-first-look]")?,
    );
    let verbose = args.iter().any(|a| a == "--verbose");
    let model = match args.iter().position(|a| a == "--model") {
        Some(i) => Model::load(std::path::Path::new(
            args.get(i + 1).ok_or("--model needs a path")?,
        ))?,
        None => Model::shipped()?,
    };
    let mut reader = Reader::new(model);
    if let Some(i) = args.iter().position(|a| a == "--working") {
        // Read at that long side (or as near as the photo's DCT scales allow), whatever the
        // photo's size: the minimum is set to it too.
        let px = args
            .get(i + 1)
            .and_then(|v| v.parse().ok())
            .ok_or("--working needs a long side in pixels")?;
        reader.load_options.working_long_side = px;
        reader.load_options.min_long_side = px;
        reader.first_look = None;
    }
    if args.iter().any(|a| a == "--no-first-look") {
        // Every photo read once, at the default working size.
        reader.first_look = None;
    }
    let mut truths: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    truths.sort();
    let rows: Vec<(LayoutMode, Tally, String, Vec<String>)> = truths
        .par_iter()
        .map(|path| {
            let truth: GroundTruth =
                serde_json::from_str(&std::fs::read_to_string(path).expect("truth readable"))
                    .expect("truth parses");
            let photo = path.with_file_name(&truth.image);
            let mut t = Tally {
                photos: 1,
                truth: truth.symbols.len(),
                ..Tally::default()
            };
            let reading = match reader.read_file(&photo, None) {
                Ok(r) => r,
                Err(e) => {
                    t.unreadable = 1;
                    return (truth.mode, t, format!("{}: {e}", truth.image), truth.tags);
                }
            };
            t.mode_ok = usize::from(reading.mode == truth.mode);
            t.found = reading.symbols.len();
            t.exact = usize::from(reading.program() == truth.program());
            let boxes: Vec<BBox> = reading.symbols.iter().map(|s| s.bbox).collect();
            let truth_boxes: Vec<BBox> = truth.symbols.iter().map(|s| s.bbox).collect();
            let m = matches(&truth_boxes, &boxes);
            let mut wrong = Vec::new();
            let mut missed = Vec::new();
            for (k, (ts, mj)) in truth.symbols.iter().zip(&m).enumerate() {
                match mj {
                    Some(j) => {
                        t.matched += 1;
                        if reading.symbols[*j].class == ts.class {
                            t.class_ok += 1;
                        } else {
                            wrong.push(format!(
                                "#{k} {}→{}",
                                ts.class.arrow(),
                                reading.symbols[*j].class.arrow()
                            ));
                        }
                    }
                    None => missed.push(format!("#{k} {} {:?}", ts.class.arrow(), ts.bbox)),
                }
            }
            let line = format!(
                "{} [{}{}] found {}/{}  missed [{}]  wrong [{}]  extra {}",
                truth.image,
                truth.mode.id(),
                if t.mode_ok == 1 { "" } else { " MODE WRONG" },
                t.found,
                t.truth,
                missed.join(", "),
                wrong.join(", "),
                t.found - t.matched,
            );
            (
                truth.mode,
                t,
                if t.exact == 1 { String::new() } else { line },
                truth.tags,
            )
        })
        .collect();
    let mut all = Tally::default();
    let mut sheet = Tally::default();
    let mut cards = Tally::default();
    let mut by_tag: std::collections::BTreeMap<&str, Tally> = Default::default();
    // Photos taken in easy conditions: none of the hard tags.
    const HARD: [&str; 5] = ["shadow", "noisy", "distractors", "jpeg", "table:patterned"];
    let mut easy = Tally::default();
    for (mode, t, line, tags) in &rows {
        all.add(t);
        if !tags.is_empty() && !tags.iter().any(|g| HARD.contains(&g.as_str())) {
            easy.add(t);
        }
        for tag in tags {
            by_tag.entry(tag).or_default().add(t);
        }
        match mode {
            LayoutMode::Sheet => sheet.add(t),
            LayoutMode::Cards => cards.add(t),
        }
        if verbose && !line.is_empty() {
            println!("{line}");
        }
    }
    all.print("all");
    sheet.print("sheet");
    cards.print("cards");
    if !by_tag.is_empty() {
        println!("by scene tag (a photo counts under each of its tags):");
        for (tag, t) in &by_tag {
            t.print(tag);
        }
        println!("photos with none of {}:", HARD.join(", "));
        easy.print("easy");
    }
    Ok(())
}
