//! The printed program sheet and card page, read back by `hpl read`: blank, their guides,
//! numbers and captions are not taken for arrows; with arrows drawn in the sheet's rows, the
//! program comes back in reading order (row by row, each left to right).

use hpl_print::cards::{self, sheet_rows};
use hpl_print::drawing::Drawing;
use std::path::Path;
use std::process::Command;

fn read(png: &Path) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_hpl"))
        .args(["read", "--json"])
        .arg(png)
        .output()
        .expect("run hpl");
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{e}: {} {}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

fn write_png(page: &Drawing, path: &Path) {
    let image = hpl_print::raster::render(page, 100.0 / 2.54).unwrap();
    std::fs::write(path, hpl_print::png::encode(&image, Some(100.0)).unwrap()).unwrap();
}

#[test]
fn blank_pages_read_as_no_arrows() {
    let dir = tempfile::tempdir().unwrap();
    let pages = [
        cards::sheet_page("Program sheet: draw your arrows in the boxes, row by row.").unwrap(),
        cards::card_page("Cards: draw one arrow on each card, then cut them out.").unwrap(),
    ];
    for (i, page) in pages.iter().enumerate() {
        let path = dir.path().join(format!("blank-{i}.png"));
        write_png(page, &path);
        let json = read(&path);
        assert_eq!(
            json["error"], "no arrows found in the photo",
            "page {i}: {json}"
        );
    }
}

#[test]
fn arrows_in_the_sheet_s_rows_read_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let mut page = cards::sheet_page("Program sheet: draw your arrows in the boxes.").unwrap();
    let rows = sheet_rows();
    let program = [["↑", "↱", "↑"], ["↰", "↓", "↑"]];
    for (row, arrows) in rows.iter().zip(program) {
        for (k, arrow) in arrows.iter().enumerate() {
            let x = row.x0 + 1.0 + k as f64 * 5.0;
            page.text((x, row.y0 + 0.5), 3.5, arrow, 0.0);
        }
    }
    let path = dir.path().join("drawn.png");
    write_png(&page, &path);
    let json = read(&path);
    let got: Vec<&str> = json["program"]
        .as_array()
        .unwrap_or_else(|| panic!("{json}"))
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(
        got,
        ["up", "forward_right", "up", "forward_left", "down", "up"],
        "{json}"
    );
}
