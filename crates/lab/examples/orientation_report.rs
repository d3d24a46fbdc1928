//! Photos taken sideways or upside down with no EXIF tag: reads each photo of a folder of
//! synthetic pages turned by 0, 90, 180 and 270 degrees (re-encoded as JPEG, quality 88), with
//! the orientation check and without it, and counts per turn the photos read exactly, those
//! wrong but flagged or refused (the child is told), and those wrong with nothing flagged:
//! `cargo run --release -p hpl-lab --example orientation_report -- DIR [--model M]`.
use hpl_core::GroundTruth;
use hpl_reader::orientation::Turn;
use hpl_reader::{Model, Reader};
use rayon::prelude::*;

/// What became of one photo.
#[derive(Clone, Copy, PartialEq)]
enum Outcome {
    Exact,
    Told,
    WrongUnflagged,
}

/// One photo read at one turn: the turn (quarter turns clockwise), the outcome without the
/// check and with it, and the turn it was read at with it (`None`: refused as sideways).
type Row = (usize, Outcome, Outcome, Option<Turn>);

/// The outcome of reading `jpeg`, and the turn it was read at (`None`: refused as sideways).
fn outcome(reader: &Reader, jpeg: &[u8], truth: &GroundTruth) -> (Outcome, Option<Turn>) {
    match reader.read_bytes(jpeg, None) {
        Ok(r) if r.program() == truth.program() => (Outcome::Exact, Some(r.turned)),
        Ok(r) if r.symbols.iter().any(|s| s.unsure) => (Outcome::Told, Some(r.turned)),
        Ok(r) => (Outcome::WrongUnflagged, Some(r.turned)),
        // Refused as sideways (`None`), or no arrows found or unreadable: the child is told.
        Err(hpl_reader::ReadError::Sideways) => (Outcome::Told, None),
        Err(_) => (Outcome::Told, Some(Turn::None)),
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().expect("DIR"));
    let model_path = (args.next().as_deref() == Some("--model"))
        .then(|| std::path::PathBuf::from(args.next().expect("--model M")));
    let with = Reader::new(Model::load_or_shipped(model_path.as_deref()).expect("model"));
    let without = Reader {
        check_orientation: false,
        ..with.clone()
    };
    let pages = hpl_lab::dataset::load_pages(&dir).expect("a folder of pages");
    let results: Vec<Row> = pages
        .par_iter()
        .flat_map(|page| {
            let truth = &page.truth;
            let img = image::open(&page.image).expect("photo").to_rgb8();
            Turn::ALL
                .into_iter()
                .map(|turn| {
                    let mut jpeg = Vec::new();
                    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 88)
                        .encode_image(&turn.apply(&img))
                        .expect("encoding into memory");
                    let (before, _) = outcome(&without, &jpeg, truth);
                    let (after, chose) = outcome(&with, &jpeg, truth);
                    (turn.quarters(), before, after, chose)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    println!(
        "turned   photos   without the check: exact / told / wrong unflagged   with it: exact / told / wrong unflagged   refused as sideways  turned back   wrong unflagged at the right way up"
    );
    for turn in Turn::ALL {
        let of: Vec<_> = results.iter().filter(|r| r.0 == turn.quarters()).collect();
        let count = |f: &dyn Fn(&Row) -> bool| of.iter().filter(|r| f(r)).count();
        let undo = Turn::ALL[(4 - turn.quarters()) % 4];
        println!(
            "{:4}°   {:6}   {:>5} / {:>4} / {:>4}{:>37} / {:>4} / {:>4}{:>10}{:>24}{:>36}",
            turn.degrees(),
            of.len(),
            count(&|r| r.1 == Outcome::Exact),
            count(&|r| r.1 == Outcome::Told),
            count(&|r| r.1 == Outcome::WrongUnflagged),
            count(&|r| r.2 == Outcome::Exact),
            count(&|r| r.2 == Outcome::Told),
            count(&|r| r.2 == Outcome::WrongUnflagged),
            count(&|r| r.3.is_none()),
            count(&|r| r.3 == Some(undo) && undo != Turn::None),
            count(&|r| r.2 == Outcome::WrongUnflagged && r.3 == Some(undo)),
        );
    }
}
