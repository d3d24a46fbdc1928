//! Golden outputs of the `hpl` command: what it reads from the shipped examples and from a fixed
//! set of generated photos (sheets and cards, both stroke generators, phone-size photos), the
//! `.aesl` file of a fixed program, a simulated run and a plan, and the printed pictures (map
//! preview, map pages, PDF, calibration strip).
//!
//! Each output is compared with its file in `tests/golden/` at the top of the workspace: text
//! and PDF byte for byte, PNG pictures pixel for pixel (with their size). `BLESS=1 cargo test -p
//! hpl-cli --test golden` writes the files anew instead; a change to them is a change of what
//! HPL does and belongs in its own commit, with the reason.

use image::RgbaImage;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace's `tests/golden/` folder.
fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden")
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn blessing() -> bool {
    std::env::var_os("BLESS").is_some_and(|v| v == "1")
}

/// Runs `hpl` in `dir`; panics with its stderr unless it exits with one of `ok_codes`.
fn hpl_in(dir: &Path, args: &[&str], ok_codes: &[i32]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_hpl"))
        .current_dir(dir)
        .args(args)
        .env("LC_ALL", "C")
        .output()
        .expect("run hpl");
    let code = out.status.code().unwrap_or(-1);
    assert!(
        ok_codes.contains(&code),
        "hpl {args:?} exited {code}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Compares `actual` with the golden file `name` (or writes it under `BLESS=1`). On a
/// mismatch the actual output is left beside the test's temporary files and the first
/// differing line is shown.
fn check_bytes(name: &str, actual: &[u8]) {
    let path = golden_dir().join(name);
    if blessing() {
        std::fs::create_dir_all(golden_dir()).unwrap();
        std::fs::write(&path, actual).unwrap();
        return;
    }
    let expected = std::fs::read(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run `BLESS=1 cargo test -p hpl-cli --test golden` to make it",
            path.display()
        )
    });
    if expected != actual {
        let kept = std::env::temp_dir().join(format!("hpl-golden-{name}"));
        std::fs::write(&kept, actual).unwrap();
        let (e, a) = (
            String::from_utf8_lossy(&expected),
            String::from_utf8_lossy(actual),
        );
        let line = e
            .lines()
            .zip(a.lines())
            .position(|(x, y)| x != y)
            .unwrap_or(e.lines().count().min(a.lines().count()));
        panic!(
            "{name} differs from its golden file (first at line {}):\n  golden: {}\n  now:    {}\n\
             the new output is in {}; if the change is meant, run with BLESS=1",
            line + 1,
            e.lines().nth(line).unwrap_or("<end>"),
            a.lines().nth(line).unwrap_or("<end>"),
            kept.display()
        );
    }
}

/// Compares a PNG picture's size and pixels with the golden picture `name`.
fn check_png(name: &str, png: &Path) {
    let path = golden_dir().join(name);
    if blessing() {
        std::fs::create_dir_all(golden_dir()).unwrap();
        std::fs::copy(png, &path).unwrap();
        return;
    }
    let decode = |p: &Path| -> RgbaImage {
        image::open(p)
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
            .to_rgba8()
    };
    let (expected, actual) = (decode(&path), decode(png));
    assert_eq!(
        expected.dimensions(),
        actual.dimensions(),
        "{name}: the picture's size changed"
    );
    let differing = expected
        .pixels()
        .zip(actual.pixels())
        .filter(|(a, b)| a != b)
        .count();
    if differing > 0 {
        let kept = std::env::temp_dir().join(format!("hpl-golden-{name}"));
        std::fs::copy(png, &kept).unwrap();
        panic!(
            "{name}: {differing} pixels differ from the golden picture; the new one is in {}",
            kept.display()
        );
    }
}

/// Photos made by `hpl synth sheets` in `dir`, sorted by name.
fn synth_pages(dir: &Path, seed: u64, count: usize, mode: &str, hand: &str) -> Vec<String> {
    let count_s = count.to_string();
    let seed_s = seed.to_string();
    hpl_in(
        dir,
        &[
            "synth", "sheets", "--out", ".", "--count", &count_s, "--seed", &seed_s, "--mode",
            mode, "--hand", hand,
        ],
        &[0],
    );
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".jpg"))
        .collect();
    names.sort();
    assert_eq!(names.len(), count);
    names
}

/// Checks `hpl read --json` of `photos` (relative to `dir`, so the paths in the output are the
/// same on every machine) against `NAME.json` (stdout) and `NAME.stderr` (what the child is told
/// to redraw).
fn check_read(name: &str, dir: &Path, photos: &[String], extra: &[&str]) {
    let mut args = vec!["read", "--json"];
    args.extend_from_slice(extra);
    args.extend(photos.iter().map(String::as_str));
    // 1: some photo could not be read (its error is part of the output).
    let out = hpl_in(dir, &args, &[0, 1]);
    check_bytes(&format!("{name}.json"), &out.stdout);
    check_bytes(&format!("{name}.stderr"), &out.stderr);
}

#[test]
fn reading_the_shipped_examples() {
    let photos = [
        "examples/sheet.jpg".to_string(),
        "examples/cards.jpg".into(),
    ];
    check_read("read-examples", &workspace(), &photos, &[]);
}

#[test]
fn reading_generated_sheets_and_cards_of_both_hands() {
    for (mode, hand, seed) in [
        ("sheet", "first", 41),
        ("sheet", "second", 42),
        ("cards", "first", 43),
        ("cards", "second", 44),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let photos = synth_pages(dir.path(), seed, 4, mode, hand);
        check_read(
            &format!("read-{mode}-{hand}"),
            dir.path(),
            &photos,
            &["--mode", mode],
        );
    }
}

#[test]
fn reading_phone_size_photos() {
    // 4032 × 3024 JPEGs, landscape and portrait: read first at a quarter of their size, and
    // again at the default size where that first look is unsure.
    let dir = tempfile::tempdir().unwrap();
    let mut photos = vec![];
    for i in 0..3 {
        let seed = hpl_synth::page_seed(45, i);
        let (w, h) = if i % 2 == 1 {
            (3024, 4032)
        } else {
            (4032, 3024)
        };
        let (img, _) = hpl_synth::render_page_sized(seed, None, w, h);
        let name = format!("phone_{i}.jpg");
        let file = std::fs::File::create(dir.path().join(&name)).unwrap();
        image::codecs::jpeg::JpegEncoder::new_with_quality(
            std::io::BufWriter::new(file),
            hpl_synth::page_quality(seed),
        )
        .encode_image(&img)
        .unwrap();
        photos.push(name);
    }
    check_read("read-phone", dir.path(), &photos, &[]);
}

/// The program of the exports: every symbol, arcs both ways, turns both ways.
const PROGRAM: &str = "up forward_right rotate_left down forward_left rotate_right up up";

#[test]
fn exported_aesl_program() {
    let dir = tempfile::tempdir().unwrap();
    hpl_in(
        dir.path(),
        &["export-aesl", "--program", PROGRAM, "--out", "program.aesl"],
        &[0],
    );
    check_bytes(
        "program.aesl",
        &std::fs::read(dir.path().join("program.aesl")).unwrap(),
    );
}

#[test]
fn simulated_run_and_plan() {
    let dir = tempfile::tempdir().unwrap();
    let sim = hpl_in(
        dir.path(),
        &[
            "sim",
            "--map",
            "justhink",
            "--program",
            "up up forward_left up",
            "--to",
            "luzern",
            "--json",
        ],
        &[0, 3, 5],
    );
    check_bytes("sim-justhink.json", &sim.stdout);
    let plan = hpl_in(
        dir.path(),
        &["plan", "--map", "grid", "--to", "e1", "--json"],
        &[0],
    );
    check_bytes("plan-grid.json", &plan.stdout);
}

#[test]
fn printed_maps_and_strip() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    hpl_in(
        d,
        &["map", "render", "line", "--preview", "preview.png"],
        &[0],
    );
    check_png("map-line-preview.png", &d.join("preview.png"));
    hpl_in(
        d,
        &[
            "map", "render", "line", "--print", "line.png", "--dpi", "30",
        ],
        &[0],
    );
    let mut pages: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("line-") && n.ends_with(".png"))
        .collect();
    pages.sort();
    assert!(pages.len() > 1, "the line map spans several A4 pages");
    for page in &pages {
        check_png(&format!("map-{page}"), &d.join(page));
    }
    hpl_in(
        d,
        &[
            "map", "render", "line", "--print", "line.pdf", "--dpi", "30",
        ],
        &[0],
    );
    check_bytes("map-line.pdf", &std::fs::read(d.join("line.pdf")).unwrap());
    hpl_in(d, &["calibrate", "--print", "strip.png"], &[0]);
    check_png("calibration-strip.png", &d.join("strip.png"));
}

/// PNG pages `stem-1.png` … in `dir`, in page order.
fn numbered_pages(dir: &Path, stem: &str) -> Vec<String> {
    let mut pages: Vec<(usize, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter_map(|n| {
            let number = n.strip_prefix(&format!("{stem}-"))?.strip_suffix(".png")?;
            Some((number.parse().ok()?, n.clone()))
        })
        .collect();
    pages.sort();
    pages.into_iter().map(|(_, n)| n).collect()
}

#[test]
fn printed_materials() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The Swiss map on A4 tiles (the assembly sheet first), as a poster, and with the ink saver.
    let runs: [(&str, &[&str]); 3] = [
        ("justhink-a4", &["--paper", "a4", "--lang", "de"]),
        ("justhink-poster", &["--paper", "poster", "--lang", "en"]),
        (
            "justhink-ink",
            &["--paper", "poster", "--ink-saver", "--lang", "en"],
        ),
    ];
    for (stem, extra) in runs {
        let out = format!("{stem}.png");
        let mut args = vec!["print", "map", "justhink", &out, "--dpi", "12"];
        args.extend_from_slice(extra);
        hpl_in(d, &args, &[0]);
        let pages = numbered_pages(d, stem);
        // Of the tiles, the assembly sheet, the first tile and the last stand for all.
        let pages = match pages.len() {
            0 => vec![out.clone()],
            n => vec![pages[0].clone(), pages[1].clone(), pages[n - 1].clone()],
        };
        for page in &pages {
            check_png(&format!("print-{page}"), &d.join(page));
        }
    }
    assert_eq!(
        numbered_pages(d, "justhink-a4").len(),
        19,
        "18 A4 tiles (6 × 3) and the assembly sheet"
    );
    for what in ["tasks", "cards", "sheet", "rules"] {
        let out = format!("{what}.png");
        hpl_in(
            d,
            &["print", what, &out, "--dpi", "30", "--lang", "en"],
            &[0],
        );
        let pages = numbered_pages(d, what);
        let pages = if pages.is_empty() {
            vec![out.clone()]
        } else {
            pages
        };
        for page in &pages {
            check_png(&format!("print-{page}"), &d.join(page));
        }
    }
    hpl_in(d, &["print", "rules", "rules.pdf", "--lang", "fr"], &[0]);
    check_bytes(
        "print-rules-fr.pdf",
        &std::fs::read(d.join("rules.pdf")).unwrap(),
    );
    // An extension that is neither PDF nor PNG is refused, naming those accepted.
    let refused = hpl_in(d, &["print", "map", "line", "line.svg"], &[1, 2]);
    let said = String::from_utf8_lossy(&refused.stderr);
    assert!(said.contains(".pdf") && said.contains(".png"), "{said}");
    assert!(!d.join("line.svg").exists());
}
