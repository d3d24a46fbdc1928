//! The `hpl` command as a user runs it: generated photos and glyphs in, programs and tables out,
//! and every kind of bad input answered with a clear message while the other files still go
//! through.

use image::{Rgb, RgbImage};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn hpl(args: &[&str]) -> Output {
    // The words are English whatever the machine's locale (`--lang` tests the others).
    Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args(args)
        .env("LC_ALL", "C")
        .output()
        .expect("run hpl")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json_lines(o: &Output) -> Vec<Value> {
    stdout(o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("bad JSON line {l}: {e}")))
        .collect()
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

fn synth_pages(dir: &Path, count: usize, seed: u64, mode: &str) -> Vec<PathBuf> {
    let o = hpl(&[
        "synth",
        "sheets",
        "--out",
        path_str(dir),
        "--count",
        &count.to_string(),
        "--seed",
        &seed.to_string(),
        "--mode",
        mode,
    ]);
    assert!(o.status.success(), "synth failed: {}", stderr(&o));
    let mut photos: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "jpg"))
        .collect();
    photos.sort();
    assert_eq!(photos.len(), count);
    photos
}

fn truth_program(photo: &Path) -> Vec<String> {
    let truth: Value =
        serde_json::from_str(&std::fs::read_to_string(photo.with_extension("json")).unwrap())
            .unwrap();
    truth["symbols"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["class"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn reads_generated_sheets_and_cards_with_the_shipped_model() {
    let dir = tempfile::tempdir().unwrap();
    let mut photos = synth_pages(&dir.path().join("sheets"), 4, 901, "sheet");
    photos.extend(synth_pages(&dir.path().join("cards"), 4, 902, "cards"));
    let mut args = vec!["read", "--json"];
    args.extend(photos.iter().map(|p| path_str(p)));
    let o = hpl(&args);
    let lines = json_lines(&o);
    assert_eq!(lines.len(), photos.len(), "one JSON object per photo");
    let mut exact = 0;
    let mut symbols_right = 0;
    let mut symbols_total = 0;
    for (line, photo) in lines.iter().zip(&photos) {
        assert_eq!(line["path"].as_str().unwrap(), path_str(photo));
        let truth = truth_program(photo);
        let Some(program) = line["program"].as_array() else {
            panic!("{} not read: {line}", photo.display())
        };
        let program: Vec<String> = program
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect();
        let symbols = line["symbols"].as_array().unwrap();
        assert_eq!(symbols.len(), program.len());
        for s in symbols {
            let c = s["confidence"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&c));
            let b: Vec<u64> = s["box"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap())
                .collect();
            assert!(b[0] < b[2] && b[1] < b[3], "box {b:?} is ordered");
        }
        symbols_total += truth.len();
        symbols_right += truth.iter().zip(&program).filter(|(a, b)| a == b).count();
        exact += (program == truth) as usize;
    }
    eprintln!(
        "exact programs {exact}/{}; symbols in place {symbols_right}/{symbols_total}",
        photos.len()
    );
    // Bounds well below what the shipped model reads on these seeds (the line above prints it):
    // a regression in any stage shows here.
    assert!(exact >= 3, "only {exact} of 8 programs read exactly");
    assert!(
        symbols_right * 10 >= symbols_total * 7,
        "only {symbols_right} of {symbols_total} symbols in place"
    );
}

#[test]
fn overlay_and_text_output() {
    let dir = tempfile::tempdir().unwrap();
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sheet.jpg");
    let photos = [example.canonicalize().unwrap()];
    let overlay = dir.path().join("overlay.png");
    let o = hpl(&[
        "read",
        path_str(&photos[0]),
        "--overlay",
        path_str(&overlay),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let (path, program) = out.trim().split_once(": ").expect("PATH: program");
    assert_eq!(path, path_str(&photos[0]));
    assert!(!program.is_empty());
    let picture = image::open(&overlay)
        .expect("overlay is an image")
        .to_rgb8();
    let original = image::open(&photos[0]).unwrap();
    let ratio = original.width() as f64 / picture.width() as f64;
    assert!(
        (ratio - original.height() as f64 / picture.height() as f64).abs() < 0.01,
        "overlay keeps the photo's proportions"
    );
    // The overlay draws green boxes for confident symbols or orange ones for unsure symbols.
    let coloured = picture
        .pixels()
        .filter(|p| p.0 == [20, 160, 60] || p.0 == [240, 130, 0])
        .count();
    assert!(coloured > 100, "boxes drawn on the overlay");
}

/// A PNG whose header claims 100000 × 100000 pixels and holds no image data.
fn enormous_png() -> Vec<u8> {
    let mut png = vec![0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    let mut chunk = b"IHDR".to_vec();
    chunk.extend(100_000u32.to_be_bytes());
    chunk.extend(100_000u32.to_be_bytes());
    chunk.extend([8, 2, 0, 0, 0]);
    png.extend(13u32.to_be_bytes());
    png.extend(&chunk);
    png.extend(crc32fast::hash(&chunk).to_be_bytes());
    png
}

#[test]
fn bad_inputs_get_clear_errors_and_the_good_photo_is_still_read() {
    let dir = tempfile::tempdir().unwrap();
    // The good photo is the committed example sheet (its program is known), so that this test
    // is about bad inputs, not about how well one synthetic page happens to read.
    let good = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/sheet.jpg")
        .canonicalize()
        .unwrap();
    let jpeg = std::fs::read(&good).unwrap();
    let files: Vec<(&str, Vec<u8>, &str)> = vec![
        ("zero.jpg", vec![], "empty"),
        (
            "noise.jpg",
            (0..5000u32).map(|i| (i * 7919 % 251) as u8).collect(),
            "format",
        ),
        ("notes.txt", b"up up rotate_left\n".to_vec(), "format"),
        ("huge.png", enormous_png(), "100000"),
        // A truncated JPEG may decode partly (grey below the cut): an error or a reading are both
        // fine, a panic is not.
        ("truncated.jpg", jpeg[..jpeg.len() / 3].to_vec(), ""),
    ];
    let mut paths = Vec::new();
    for (name, bytes, _) in &files {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        paths.push(p);
    }
    let blank = dir.path().join("blank.png");
    RgbImage::from_pixel(800, 600, Rgb([250, 250, 247]))
        .save(&blank)
        .unwrap();
    paths.push(blank.clone());
    paths.push(good.clone());
    paths.push(dir.path().join("missing.jpg"));

    let mut args = vec!["read", "--json"];
    args.extend(paths.iter().map(|p| path_str(p)));
    let o = hpl(&args);
    assert!(
        !o.status.success(),
        "bad files make the exit status non-zero"
    );
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "no panic: {err}");
    let lines = json_lines(&o);
    assert_eq!(
        lines.len(),
        paths.len(),
        "every file answered: {}",
        stdout(&o)
    );
    for ((name, _, phrase), line) in files.iter().zip(&lines) {
        if phrase.is_empty() {
            assert!(
                line["error"].is_string() || line["program"].is_array(),
                "{name}: {line}"
            );
            continue;
        }
        let message = line["error"]
            .as_str()
            .unwrap_or_else(|| panic!("{name}: {line}"));
        assert!(
            message.to_lowercase().contains(phrase),
            "{name}: message `{message}` should mention `{phrase}`"
        );
    }
    let blank_line = &lines[files.len()];
    assert_eq!(blank_line["error"], "no arrows found in the photo");
    let good_line = &lines[files.len() + 1];
    assert!(
        good_line["program"].is_array(),
        "good photo read: {good_line}"
    );
    assert!(lines[files.len() + 2]["error"].is_string());
}

#[test]
fn a_page_without_arrows_still_gets_its_overlay() {
    let dir = tempfile::tempdir().unwrap();
    let blank = dir.path().join("blank.png");
    let mut page = RgbImage::from_pixel(800, 600, Rgb([250, 250, 247]));
    // One smudge, which is seen and ignored.
    for y in 300..306 {
        for x in 400..406 {
            page.put_pixel(x, y, Rgb([60, 60, 60]));
        }
    }
    page.save(&blank).unwrap();
    let overlay = dir.path().join("read.png");
    let o = hpl(&["read", path_str(&blank), "--overlay", path_str(&overlay)]);
    assert!(!o.status.success(), "no arrows is a failure for that photo");
    assert!(stderr(&o).contains("no arrows found"), "{}", stderr(&o));
    let img = image::open(&overlay).expect("overlay written").to_rgb8();
    assert_eq!(img.dimensions(), (800, 600));
    // The banner (dark, top left) says so; the paper elsewhere is untouched.
    assert!(
        img.get_pixel(2, 2).0.iter().all(|&c| c < 80),
        "banner drawn"
    );
    assert_eq!(img.get_pixel(700, 500).0, [250, 250, 247]);
}

#[test]
fn classify_prints_one_tab_separated_line_per_image() {
    let dir = tempfile::tempdir().unwrap();
    let o = hpl(&[
        "synth",
        "glyphs",
        "--out",
        path_str(dir.path()),
        "--count",
        "12",
        "--seed",
        "3",
        "--hand",
        "both",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut images = Vec::new();
    for id in ["up", "rotate_left"] {
        for e in std::fs::read_dir(dir.path().join(id)).unwrap() {
            images.push(e.unwrap().path());
        }
    }
    images.sort();
    let mut args = vec!["classify"];
    args.extend(images.iter().map(|p| path_str(p)));
    let o = hpl(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), images.len());
    for (line, image) in lines.iter().zip(&images) {
        let fields: Vec<&str> = line.split('\t').collect();
        assert_eq!(fields.len(), 3, "{line}");
        assert_eq!(fields[0], path_str(image));
        assert!(fields[1].parse::<hpl_core::Symbol>().is_ok());
        let c: f64 = fields[2].parse().unwrap();
        assert!((0.0..=1.0).contains(&c));
    }
    let o = hpl(&["classify", "--json", path_str(&images[0])]);
    let v = &json_lines(&o)[0];
    assert!(v["class"].is_string() && v["confidence"].is_f64());
}

#[test]
fn a_model_trained_with_calibration_keeps_its_temperature_and_threshold() {
    let dir = tempfile::tempdir().unwrap();
    let (train, held_out) = (dir.path().join("train"), dir.path().join("second"));
    for (out, hand, seed) in [(&train, "first", "12"), (&held_out, "second", "13")] {
        let o = hpl(&[
            "synth",
            "glyphs",
            "--out",
            path_str(out),
            "--count",
            "120",
            "--seed",
            seed,
            "--hand",
            hand,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let model = dir.path().join("model.safetensors");
    let train_args = |extra: &[&str]| {
        let mut args = vec![
            "train",
            path_str(&train),
            "--out",
            path_str(&model),
            "--cnn-epochs",
            "0",
        ];
        args.extend_from_slice(extra);
        hpl(&args)
    };
    let o = train_args(&["--calibrate-on", path_str(&held_out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("calibrated on"), "{}", stderr(&o));
    let m = hpl_reader::Model::load(&model).unwrap();
    assert!(
        m.temperature > 0.0 && m.temperature != 1.0,
        "{}",
        m.temperature
    );
    assert_eq!(m.unsure_below, hpl_reader::CALIBRATED_UNSURE_BELOW);
    // Without calibration: the classifier's own confidence and the old threshold.
    let o = train_args(&["--unsure-below", "0.7"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let m = hpl_reader::Model::load(&model).unwrap();
    assert_eq!((m.temperature, m.unsure_below), (1.0, 0.7));
    // A threshold that is no probability is refused before any work, the model kept.
    let o = train_args(&["--unsure-below", "1.5"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("probability"), "{}", stderr(&o));
    assert_eq!(hpl_reader::Model::load(&model).unwrap().unsure_below, 0.7);
}

#[test]
fn train_eval_and_compare_on_a_small_set_with_missing_classes() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("glyphs");
    let o = hpl(&[
        "synth",
        "glyphs",
        "--out",
        path_str(&data),
        "--count",
        "240",
        "--seed",
        "11",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Only four classes: the arcs are left out on purpose.
    std::fs::remove_dir_all(data.join("forward_right")).unwrap();
    std::fs::remove_dir_all(data.join("forward_left")).unwrap();
    std::fs::create_dir(data.join("not_a_symbol")).unwrap();
    let model = dir.path().join("model.safetensors");
    let o = hpl(&[
        "train",
        path_str(&data),
        "--out",
        path_str(&model),
        "--classifier",
        "forest",
        "--cnn-epochs",
        "3",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("not_a_symbol"),
        "unknown folder reported"
    );
    assert!(stderr(&o).contains("forest+cnn"), "{}", stderr(&o));

    let plot = dir.path().join("matrix.png");
    let o = hpl(&[
        "eval",
        path_str(&data),
        "--model",
        path_str(&model),
        "--json",
        "--plot",
        path_str(&plot),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = &json_lines(&o)[0];
    assert_eq!(v["classifier"], "forest+cnn");
    let accuracy = v["confusion"]["accuracy"].as_f64().unwrap();
    assert!(accuracy > 0.8, "training-set accuracy {accuracy}");
    let counts = v["confusion"]["counts"].as_array().unwrap();
    for (row, id) in counts.iter().zip(hpl_core::Symbol::ALL) {
        let predicted_arcs = row[2].as_u64().unwrap() + row[3].as_u64().unwrap();
        assert_eq!(
            predicted_arcs, 0,
            "{id}: absent classes are never predicted"
        );
    }
    assert!(image::open(&plot).is_ok(), "plot written");

    let o = hpl(&["eval", path_str(&data), "--model", path_str(&model)]);
    let table = stdout(&o);
    assert!(
        table.contains("rotate_left") && table.to_lowercase().contains("f1"),
        "{table}"
    );

    let o = hpl(&["compare", path_str(&data), "--json", "--cnn-epochs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = json_lines(&o).remove(0);
    let names: Vec<&str> = rows
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["classifier"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "tree",
            "svm",
            "mlp",
            "knn",
            "forest",
            "adaboost",
            "bayes",
            "cnn",
            "forest+cnn"
        ]
    );
}

#[test]
fn a_page_of_one_hundred_arrows() {
    use hpl_synth::render::{Canvas, Ink, InkKind, composite, rasterize};
    // Ten rows of ten arrows drawn by the stroke model with one ballpoint pen on plain paper,
    // each glyph fitted to 70 % of a 150 px cell (about 5 px per mm).
    let cell = 150.0f32;
    let mut canvas = Canvas::new(1500, 1500, [0.96, 0.955, 0.94]);
    let ink = Ink {
        kind: InkKind::Ballpoint,
        color: [0.1, 0.15, 0.45],
        width_mm: 0.5,
        opacity: 0.95,
        grain: 0.0,
        pressure_width: 0.3,
        seed: 7,
    };
    let mut truth = Vec::new();
    for i in 0..100u32 {
        let symbol = hpl_core::Symbol::ALL[(i as usize * 5 + i as usize / 7) % 6];
        truth.push(symbol.id().to_string());
        let glyph = hpl_synth::strokes::glyph(symbol, 1000 + i as u64);
        let (x0, y0, x1, y1) = glyph.bounds();
        let s = 0.7 * cell / (x1 - x0).max(y1 - y0);
        let (cx, cy) = (
            (i % 10) as f32 * cell + cell / 2.0,
            (i / 10) as f32 * cell + cell / 2.0,
        );
        let (mx, my) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let cov = rasterize(
            &glyph,
            |x, y| (cx + (x - mx) * s, cy + (y - my) * s),
            5.0,
            &ink,
        );
        composite(&mut canvas, &cov, &ink);
    }
    let page = canvas.to_image();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hundred.png");
    page.save(&path).unwrap();
    let o = hpl(&["read", "--json", "--mode", "sheet", path_str(&path)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = &json_lines(&o)[0];
    let program: Vec<&str> = v["program"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(program.len(), 100, "all hundred arrows found");
    let right = program.iter().zip(&truth).filter(|(a, b)| *a == b).count();
    eprintln!("100-arrow page: {right}/100 in place");
    assert!(right >= 80, "only {right}/100 read in place");
}

/// A TCP port on the loopback that nobody listens on (bound, then released).
fn dead_robot() -> String {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind a free port");
    let port = listener.local_addr().unwrap().port();
    drop(listener);
    format!("tcp:127.0.0.1:{port}")
}

#[test]
fn robot_commands_without_a_robot_fail_clearly() {
    let robot = dead_robot();
    for args in [
        vec!["robot", "list", "--robot", &robot, "--timeout", "2"],
        vec!["stop", "--robot", &robot, "--timeout", "2"],
        vec![
            "run",
            "--program",
            "up",
            "--robot",
            &robot,
            "--timeout",
            "2",
        ],
    ] {
        let o = hpl(&args);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?} succeeded: {}", stdout(&o));
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(&format!("no robot answers at {robot}")) && err.contains("cannot connect"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(stdout(&o).is_empty(), "{args:?}: {}", stdout(&o));
    }
    let o = hpl(&["stop", "--robot", "udp:1.2.3.4:5"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("invalid robot address"),
        "{}",
        stderr(&o)
    );
    // `--robot` is required for stop.
    let o = hpl(&["stop"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--robot"), "{}", stderr(&o));
}

/// `hpl` with the robots file `roster` (its text) and a claims folder of its own.
fn hpl_with_robots(roster: &str, args: &[&str]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("robots.toml");
    std::fs::write(&file, roster).unwrap();
    Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args(args)
        .env("LC_ALL", "C")
        .env("HPL_ROBOTS", &file)
        .env("HPL_CLAIMS_DIR", dir.path().join("claims"))
        .output()
        .expect("run hpl")
}

#[test]
fn robots_by_name_and_node_fail_clearly() {
    let robot = dead_robot();
    let roster = format!("[blue]\naddress = \"{robot}#2\"\n");
    for (args, want) in [
        (
            vec!["run", "--program", "up", "--robot", "green"],
            "names only blue",
        ),
        (
            vec!["run", "--program", "up", "--robot", "tcp:127.0.0.1:1#x"],
            "after '#' comes a node id",
        ),
        (
            vec![
                "run",
                "--program",
                "up",
                "--robot",
                "blue",
                "--timeout",
                "1",
            ],
            &format!("no robot answers at {robot}#2"),
        ),
        (
            vec!["run", "--program", "up", "--robot", "blue", "--node", "3"],
            "--node 3 disagrees",
        ),
        (vec!["robot", "identify", "nobody"], "names only blue"),
        (
            vec!["stop", "blue", "--timeout", "1"],
            &format!("no robot answers at {robot}#2"),
        ),
    ] {
        let o = hpl_with_robots(&roster, &args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).is_empty(), "{args:?}: {}", stdout(&o));
    }
    // A robots file that is not one says what is wrong with it, and nothing runs.
    let o = hpl_with_robots(
        "[blue]\nadress = \"tcp:a:1\"\n",
        &["robot", "list", "--json"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("unknown field"), "{}", stderr(&o));
    // Listing one dead address: nothing found, said on stderr; the JSON is an empty array.
    let o = hpl_with_robots(&roster, &["robot", "list", "--json", "--robot", &robot]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(stdout(&o).trim(), "[]");
    assert!(stderr(&o).contains("cannot connect"), "{}", stderr(&o));
}

#[test]
fn run_without_a_robot_simulates_it_on_a_map() {
    let dir = tempfile::tempdir().unwrap();
    let render = dir.path().join("path.png");
    let o = hpl(&[
        "run",
        "--program",
        "up up",
        "--map",
        "line",
        "--render",
        path_str(&render),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = &json_lines(&o)[0];
    // The line map starts at home (11, 16.5) facing +x; places every 11 cm.
    let x = v["pose"]["x"].as_f64().unwrap();
    assert!((x - 33.0).abs() < 0.05, "{v}");
    assert_eq!(v["visited"], serde_json::json!(["tree", "well"]));
    assert_eq!(v["reached"], "well");
    let used = v["energy_used"].as_i64().unwrap();
    assert!(
        used > 1500 && used + v["energy_left"].as_i64().unwrap() == 16_000,
        "{v}"
    );
    assert!(image::open(&render).unwrap().width() > 100);

    // In text: one line per step and a summary.
    let o = hpl(&["run", "--program", "↑ ↺", "--map", "line"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("1. ↑ up") && out.contains("2. ↺ rotate_left"),
        "{out}"
    );
    assert!(out.contains("energy used"), "{out}");
    assert!(stderr(&o).contains("no --robot given"), "{}", stderr(&o));

    // Sixty turns on the spot are more than the energy allows: exit 3, out of energy.
    let long = vec!["rotate_left"; 60].join(" ");
    let o = hpl(&["run", "--program", &long, "--map", "line", "--json"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let v = &json_lines(&o)[0];
    assert_eq!(v["verdict"], "out_of_energy");
    assert_eq!(v["energy_left"], 0);
    // Without a target the child is still told, in words, at which step the energy ran out.
    let step = v["steps"].as_array().unwrap().len();
    assert_eq!(v["outcome"]["kind"], "out_of_energy", "{v}");
    assert_eq!(v["outcome"]["step"], step, "{v}");
    let o = hpl(&["run", "--program", &long, "--map", "line"]);
    let out = stdout(&o);
    assert!(
        out.contains(&format!("The robot ran out of energy at step {step} (↺).")),
        "{out}"
    );
}

#[test]
fn maps_sim_and_plan_follow_the_json_contracts() {
    let o = hpl(&["map", "list", "--json"]);
    assert!(o.status.success());
    let names = &json_lines(&o)[0];
    let names: Vec<&str> = names
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert!(names.len() >= 3 && names.contains(&"line"), "{names:?}");
    for name in &names {
        let o = hpl(&["map", "show", name, "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v = &json_lines(&o)[0];
        assert_eq!(v["name"], *name);
        assert_eq!(v["size_cm"].as_array().unwrap().len(), 2);
        assert!(v["locations"][0]["x"].is_number() && v["locations"][0]["name"].is_string());
        assert!(v["start"]["theta_deg"].is_number());
    }
    // The least-energy plan, simulated, reaches its target with the energy it claims.
    let o = hpl(&["plan", "--map", "justhink", "--to", "st_gallen", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan = &json_lines(&o)[0];
    let program: Vec<&str> = plan["program"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(plan["steps"], program.len());
    let text = program.join(" ");
    let o = hpl(&[
        "sim",
        "--map",
        "justhink",
        "--program",
        &text,
        "--to",
        "st_gallen",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sim = &json_lines(&o)[0];
    assert_eq!(sim["reached"], "st_gallen");
    assert_eq!(sim["verdict"], "reached_target");
    assert_eq!(sim["energy_used"], plan["energy"]);
    // A detour costs more, and the feedback says how much.
    let o = hpl(&[
        "sim",
        "--map",
        "justhink",
        "--program",
        &format!("rotate_left rotate_right {text}"),
        "--to",
        "st_gallen",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The child reads words and a gauge, the teacher the figures.
    let out = stdout(&o);
    assert!(out.contains("more energy than the best way"), "{out}");
    assert!(out.contains("■"), "{out}");
    let more = json_lines(&hpl(&[
        "sim",
        "--map",
        "justhink",
        "--program",
        &format!("rotate_left rotate_right {text}"),
        "--to",
        "st_gallen",
        "--json",
    ]))[0]
        .clone();
    assert_eq!(more["outcome"]["kind"], "reached_more", "{more}");
    let extra = more["energy_used"].as_i64().unwrap() - plan["energy"].as_i64().unwrap();
    assert!(extra > 0, "{more}");
    assert!(
        more["teacher"]["lines"][0]
            .as_str()
            .unwrap()
            .contains(&extra.to_string()),
        "{more}"
    );
    // Unknown maps and places are clear errors.
    let o = hpl(&["map", "show", "atlantis"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("atlantis"), "{}", stderr(&o));
    let o = hpl(&["plan", "--map", "line", "--to", "moon"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("moon"), "{}", stderr(&o));
    // A printable PDF, tiled on A4.
    let pdf = tempfile::tempdir().unwrap();
    let out = pdf.path().join("justhink.pdf");
    let o = hpl(&[
        "map",
        "render",
        "justhink",
        "--print",
        path_str(&out),
        "--dpi",
        "40",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(b"%PDF-"));
    assert!(stdout(&o).contains("A4 pages"), "{}", stdout(&o));
    // The world for the Aseba playground.
    let dir = tempfile::tempdir().unwrap();
    let o = hpl(&["map", "world", "line", path_str(dir.path())]);
    assert!(o.status.success(), "{}", stderr(&o));
    let world = std::fs::read_to_string(dir.path().join("line.playground")).unwrap();
    assert!(world.contains("groundTexture=\"line.png\""), "{world}");
    assert!(dir.path().join("line.png").exists());
}

#[test]
fn run_refuses_bad_programs_clearly() {
    for (args, want) in [
        (vec!["run", "--program", "up jump"], "word 2"),
        (vec!["run", "--program", " , "], "empty"),
        (vec!["run"], "give a photo"),
        (vec!["run", "no-such-photo.jpg"], "no-such-photo.jpg"),
        (
            vec!["run", "--program", "up", "--overlay", "x.png"],
            "give a photo instead of --program",
        ),
    ] {
        let o = hpl(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
    let o = hpl(&["run", "photo.jpg", "--program", "up"]);
    assert!(!o.status.success());
    let dir = tempfile::tempdir().unwrap();
    let profile = dir.path().join("profile.json");
    std::fs::write(&profile, r#"{"mm_per_s_per_unit": -3}"#).unwrap();
    let o = hpl(&["run", "--program", "up", "--profile", path_str(&profile)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("mm_per_s_per_unit"), "{}", stderr(&o));
}

#[test]
fn tasks_are_listed_shown_and_checked() {
    let o = hpl(&["tasks", "list", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let tasks = json_lines(&o)[0].as_array().unwrap().clone();
    assert!(tasks.len() >= 10);
    assert_eq!(tasks[0]["id"], "first-steps");
    let o = hpl(&["tasks", "show", "first-steps"]);
    assert!(stdout(&o).contains("For the teacher"), "{}", stdout(&o));
    // Right and wrong answers to the first task.
    let o = hpl(&[
        "tasks",
        "check",
        "first-steps",
        "--program",
        "up up",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(json_lines(&o)[0]["passed"], true);
    let o = hpl(&["tasks", "check", "first-steps", "--program", "up up up"]);
    assert_eq!(o.status.code(), Some(6), "{}", stderr(&o));
    assert!(stdout(&o).contains("Not yet"), "{}", stdout(&o));
    // `hpl run --task` without a robot checks the run in the simulator.
    let o = hpl(&["run", "--task", "first-steps", "--program", "↑ ↑"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("Well done"), "{}", stdout(&o));
    // The planner starts where the task does, and says so; its program passes the check.
    let o = hpl(&["plan", "--task", "luzern-cheap", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan = json_lines(&o)[0].clone();
    assert_eq!(plan["start"]["location"], "geneve", "{plan}");
    assert_eq!(plan["start"]["heading_deg"], 0.0, "{plan}");
    let by_hand = hpl(&[
        "plan",
        "--map",
        "justhink",
        "--from",
        "geneve",
        "--heading",
        "0",
        "--to",
        "luzern",
        "--json",
    ]);
    assert_eq!(json_lines(&by_hand)[0], plan);
    let program: Vec<&str> = plan["program"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    let o = hpl(&[
        "tasks",
        "check",
        "luzern-cheap",
        "--program",
        &program.join(" "),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stdout(&o));
    let check = json_lines(&o)[0].clone();
    for field in [
        "task",
        "passed",
        "verdict",
        "energy_used",
        "best_energy",
        "steps",
        "reasons",
        "message",
    ] {
        assert!(check.get(field).is_some(), "{field}: {check}");
    }
    assert_eq!(check["outcome"]["kind"], "reached_best", "{check}");
    // `hpl sim --task` runs from the same start, and says it.
    let o = hpl(&[
        "sim",
        "--task",
        "luzern-cheap",
        "--program",
        &program.join(" "),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("from geneve facing 0°"),
        "{}",
        stdout(&o)
    );
    // In French, without figures for the child: the reasons name what is missing.
    let o = hpl(&[
        "tasks",
        "check",
        "zigzag",
        "--program",
        "forward_left up forward_right up",
        "--lang",
        "fr",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(6), "{}", stderr(&o));
    let check = json_lines(&o)[0].clone();
    assert_eq!(check["language"], "fr");
    assert_eq!(check["unmet"][0]["kind"], "too_many_arrows", "{check}");
    let reasons = check["reasons"].as_array().unwrap();
    assert!(
        !reasons.is_empty()
            && reasons
                .iter()
                .any(|r| r.as_str().unwrap().contains("flèches")),
        "{check}"
    );
    let o = hpl(&[
        "tasks",
        "check",
        "zigzag",
        "--program",
        "up",
        "--lang",
        "xx",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("xx"), "{}", stderr(&o));
    let o = hpl(&["tasks", "show", "no-such-task"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("first-steps"), "{}", stderr(&o));
}

#[test]
fn export_aesl_writes_a_studio_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("prog.aesl");
    let o = hpl(&[
        "export-aesl",
        "--program",
        "up rotate_left forward_right",
        "--out",
        path_str(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("<!DOCTYPE aesl-source>"), "{text}");
    assert!(text.contains("up rotate_left forward_right"));
    assert!(text.contains("onevent motor"));
    // 200 steps do not fit the robot's table.
    let long = vec!["up"; 200].join(" ");
    let o = hpl(&["export-aesl", "--program", &long, "--out", path_str(&out)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("128"), "{}", stderr(&o));
}

/// Every file under `dir`, sorted, with its bytes.
fn files_under(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                let bytes = std::fs::read(&p).unwrap();
                files.push((p, bytes));
            }
        }
    }
    files.sort();
    files
}

/// `hpl collect PHOTOS --program PROGRAM --out OUT`.
fn collect(photos: &[&Path], program: &str, out: &Path) -> Output {
    let mut args = vec!["collect"];
    args.extend(photos.iter().map(|p| path_str(p)));
    args.extend(["--program", program, "--out", path_str(out)]);
    hpl(&args)
}

#[test]
fn collect_files_a_photos_glyphs_under_its_program_and_loses_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("collected");
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sheet.jpg");
    let truth = truth_program(&example);
    let program = truth.join(" ");

    // The wrong number of symbols: nothing is written, and the message says what to do.
    let short = truth[1..].join(" ");
    let o = collect(&[&example], &short, &out);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains(&format!(
            "found {} arrows but the program has {}",
            truth.len(),
            truth.len() - 1
        )),
        "{}",
        stderr(&o)
    );
    assert!(files_under(&out).is_empty(), "nothing saved on a mismatch");

    // Files already there under the photo's name are left alone: the photo is saved as
    // `sheet-2`.
    let unrelated = [
        out.join("pages").join("sheet.jpg"),
        out.join("glyphs").join(&truth[2]).join("sheet_02.png"),
    ];
    for file in &unrelated {
        std::fs::create_dir_all(file.parent().unwrap()).unwrap();
        std::fs::write(file, b"somebody else's file").unwrap();
    }

    let o = collect(&[&example], &program, &out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains(&format!("saved {} glyphs", truth.len())));
    let first = files_under(&out);
    // One glyph per symbol, filed under the program's symbol, plus the photo and its truth.
    for (k, id) in truth.iter().enumerate() {
        let glyph = out
            .join("glyphs")
            .join(id)
            .join(format!("sheet-2_{k:02}.png"));
        assert!(glyph.exists(), "{} missing", glyph.display());
        let o = hpl(&["classify", path_str(&glyph)]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(first.len(), truth.len() + 2 + unrelated.len());
    for file in &unrelated {
        assert_eq!(std::fs::read(file).unwrap(), b"somebody else's file");
    }
    let page: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("pages").join("sheet-2.json")).unwrap(),
    )
    .unwrap();
    let classes: Vec<&str> = page["symbols"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["class"].as_str().unwrap())
        .collect();
    assert_eq!(
        classes,
        truth.iter().map(String::as_str).collect::<Vec<_>>()
    );

    // A second collection of the same photo adds files and overwrites none.
    let o = collect(&[&example], &program, &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let second = files_under(&out);
    let per_photo = truth.len() + 2;
    assert_eq!(second.len(), first.len() + per_photo);
    for file in &first {
        assert!(second.contains(file), "{} changed", file.0.display());
    }

    // A damaged photo is refused; the good one beside it is still collected.
    let empty = dir.path().join("empty.jpg");
    std::fs::write(&empty, b"").unwrap();
    let o = collect(&[&empty, &example], &program, &out);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("empty.jpg: the file is empty"),
        "{}",
        stderr(&o)
    );
    assert_eq!(files_under(&out).len(), first.len() + 2 * per_photo);

    // The pages are a ground-truth folder for `hpl eval`, the glyphs a training folder.
    let o = hpl(&["eval", path_str(&out.join("pages")), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = &json_lines(&o)[0];
    assert_eq!(report["kind"], "pages");
    assert_eq!(
        report["exact"], 3,
        "the shipped model reads the example exactly"
    );
    let model = dir.path().join("model.safetensors");
    let o = hpl(&[
        "train",
        path_str(&out.join("glyphs")),
        "--out",
        path_str(&model),
        "--cnn-epochs",
        "0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(model.exists());
}

#[test]
fn serve_prints_its_links_answers_an_upload_and_stops_on_sigterm() {
    use std::io::{BufRead, BufReader, Read, Write};
    let data = tempfile::tempdir().unwrap();
    let mut server = Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args(["serve", "--demo", "2", "--addr", "127.0.0.1:0", "--data"])
        .arg(data.path())
        .env("LC_ALL", "C")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("hpl serve");
    let mut lines = BufReader::new(server.stdout.take().unwrap()).lines();
    let teacher = lines.next().unwrap().unwrap();
    let url = teacher
        .strip_prefix("teacher: ")
        .expect("`teacher: URL` first");
    assert!(
        url.starts_with("http://127.0.0.1:") && url.contains("/teacher?token="),
        "{url}"
    );
    let host = url["http://".len()..].split('/').next().unwrap().to_owned();
    let groups: Vec<Vec<String>> = (0..2)
        .map(|_| {
            let line = lines.next().unwrap().unwrap();
            line.split_whitespace().map(str::to_owned).collect()
        })
        .collect();
    for g in &groups {
        // group NAME CODE URL
        assert_eq!(g.len(), 4, "{g:?}");
        assert_eq!(g[0], "group");
        assert_eq!(g[3], format!("http://{host}/g/{}", g[2]));
    }
    assert_eq!(groups[0][1], "Red");
    // One upload over HTTP, as a script would send it.
    let photo =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sheet.jpg"))
            .unwrap();
    let mut body =
        b"--b\r\nContent-Disposition: form-data; name=\"photo\"; filename=\"a.jpg\"\r\n\r\n"
            .to_vec();
    body.extend(&photo);
    body.extend(b"\r\n--b--\r\n");
    let mut stream = std::net::TcpStream::connect(&host).unwrap();
    write!(
        stream,
        "POST /api/groups/{}/photos HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\nContent-Type: multipart/form-data; boundary=b\r\nContent-Length: {}\r\n\r\n",
        groups[0][2],
        body.len()
    )
    .unwrap();
    stream.write_all(&body).unwrap();
    let mut answer = String::new();
    stream.read_to_string(&mut answer).unwrap();
    assert!(answer.starts_with("HTTP/1.1 200"), "{answer}");
    let json: Value = serde_json::from_str(answer.split_once("\r\n\r\n").unwrap().1).unwrap();
    assert_eq!(json["attempt"], 1);
    assert_eq!(json["program"].as_array().unwrap().len(), 8);
    // SIGTERM ends it.
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(server.id() as i32),
        nix::sys::signal::Signal::SIGTERM,
    )
    .unwrap();
    let start = std::time::Instant::now();
    loop {
        if let Some(status) = server.try_wait().unwrap() {
            assert!(status.success(), "{status}");
            break;
        }
        assert!(
            start.elapsed() < std::time::Duration::from_secs(10),
            "still serving after SIGTERM"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(data.path().join("classroom.sqlite").exists());
}
