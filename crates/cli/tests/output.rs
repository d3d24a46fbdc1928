//! Where `hpl` writes: a stdout closed by its reader ends a command quietly, and the overlays of
//! several photos never share a file.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The exit status of a command whose stdout was closed: 128 + SIGPIPE, as a shell reports
/// for `ls` in `ls | head`.
const CLOSED_STDOUT: i32 = 141;

fn hpl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hpl"))
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
        .canonicalize()
        .unwrap()
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// What a run of `hpl` said on stderr, checked for a panic.
fn assert_quiet(args: &[&str], code: Option<i32>, stderr: &[u8]) {
    let stderr = String::from_utf8_lossy(stderr);
    assert!(
        !stderr.contains("panicked") && !stderr.contains("Broken pipe"),
        "hpl {args:?}: {stderr}"
    );
    assert_eq!(code, Some(CLOSED_STDOUT), "hpl {args:?}: {stderr}");
}

#[test]
fn reading_into_a_pipe_closed_early_ends_quietly() {
    // As `hpl read … | head -n 1`: the reader takes one line and goes; the photos after it
    // are still to be read when it does.
    let photo = example("sheet.jpg");
    let mut args = vec!["read"];
    args.extend(std::iter::repeat_n(path_str(&photo), 12));
    let mut child = hpl()
        .args(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(
        first.starts_with(&format!("{}: ", photo.display())),
        "{first}"
    );
    // The reader is dropped here: the pipe has no reader left.
    let out = child.wait_with_output().unwrap();
    assert_quiet(&args, out.status.code(), &out.stderr);
}

#[test]
fn every_command_that_prints_ends_quietly_on_a_closed_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let sheet = example("sheet.jpg");
    let aesl = dir.path().join("p.aesl");
    let preview = dir.path().join("preview.png");
    let commands: Vec<Vec<&str>> = vec![
        vec!["read", path_str(&sheet)],
        vec!["read", "--json", path_str(&sheet)],
        vec!["classify", path_str(&sheet)],
        vec!["sim", "--map", "line", "--program", "up up rotate_left"],
        vec!["sim", "--map", "line", "--program", "up", "--json"],
        vec!["plan", "--map", "justhink", "--to", "bern"],
        vec!["run", "--program", "up up"],
        vec!["map", "list"],
        vec!["map", "show", "grid"],
        vec!["map", "render", "line", "--preview", path_str(&preview)],
        vec!["tasks", "list", "--json"],
        vec!["tasks", "show", "first-steps"],
        vec!["tasks", "check", "first-steps", "--program", "up"],
        vec!["export-aesl", "--program", "up", "--out", path_str(&aesl)],
    ];
    for args in &commands {
        // A pipe whose reader is gone before `hpl` starts: its first line fails.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = hpl().args(args).stdout(writer).output().unwrap();
        assert_quiet(args, out.status.code(), &out.stderr);
    }
}

#[test]
fn same_named_photos_from_two_folders_get_overlays_of_their_own() {
    let dir = tempfile::tempdir().unwrap();
    let photos = [
        dir.path().join("a/IMG_0001.jpg"),
        dir.path().join("b/IMG_0001.jpg"),
    ];
    for (photo, original) in photos.iter().zip(["sheet.jpg", "cards.jpg"]) {
        std::fs::create_dir_all(photo.parent().unwrap()).unwrap();
        std::fs::copy(example(original), photo).unwrap();
    }
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let base = out_dir.join("check.png");
    let o = hpl()
        .args(["read", "--overlay", path_str(&base)])
        .args(&photos)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut written: Vec<_> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    written.sort();
    assert_eq!(written, ["check-a-IMG_0001.png", "check-b-IMG_0001.png"]);
    // Each is the overlay of its own photo: the same bytes as the photo read alone.
    for (photo, name) in photos.iter().zip(&written) {
        let alone = dir.path().join("alone.png");
        let o = hpl()
            .args(["read", "--overlay", path_str(&alone), path_str(photo)])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            std::fs::read(&alone).unwrap() == std::fs::read(out_dir.join(name)).unwrap(),
            "{name} is not the overlay of {}",
            photo.display()
        );
    }
}
