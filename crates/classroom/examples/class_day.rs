//! A class's day with the app, played from synthetic sheets, to make the labelled glyphs a real
//! class would leave behind: each photo of a folder made by `hpl synth sheets` is uploaded by a
//! group of a demo class, every arrow read wrong is corrected to what the sheet's ground truth
//! says (as a child taps the right symbol; a mark that matches no drawn arrow becomes "not an
//! arrow"), and the attempt is run on the group's demo robot, which confirms its reading. The
//! requests go through the server's own router in-process, the same handlers `hpl serve` runs.
//!
//! ```sh
//! hpl synth sheets --hand second --out data/class21 --count 60 --seed 21
//! cargo run --release -p hpl-classroom --example class_day -- data/class21 data/class-day
//! hpl export-glyphs data/retrain --data data/class-day
//! ```
//!
//! It prints how many arrows were read, how many were corrected and how many attempts ran.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use hpl_classroom::{App, Config};
use hpl_reader::{Model, Reader};
use http_body_util::BodyExt;
use serde_json::{Value, json};
use tower::ServiceExt;

const BOUNDARY: &str = "hplclassdayboundary";
const GROUPS: usize = 6;

/// One drawn arrow of a sheet's ground truth.
struct Drawn {
    class: String,
    area: [f64; 4],
}

fn truth(json_path: &Path) -> (PathBuf, Vec<Drawn>) {
    let text = std::fs::read_to_string(json_path).expect("the sheet's ground truth");
    let value: Value = serde_json::from_str(&text).expect("ground truth JSON");
    let photo = json_path.with_file_name(value["image"].as_str().expect("image"));
    let drawn = value["symbols"]
        .as_array()
        .expect("symbols")
        .iter()
        .map(|s| Drawn {
            class: s["class"].as_str().expect("class").to_owned(),
            area: corners(&s["box"]),
        })
        .collect();
    (photo, drawn)
}

fn corners(value: &Value) -> [f64; 4] {
    let v: Vec<f64> = value
        .as_array()
        .expect("box")
        .iter()
        .map(|x| x.as_f64().expect("box corner"))
        .collect();
    [v[0], v[1], v[2], v[3]]
}

/// Intersection over union of two `[x0, y0, x1, y1]` boxes.
fn overlap(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let w = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let h = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = w * h;
    let union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

async fn send(router: &Router, request: Request<Body>) -> (StatusCode, Value) {
    let response = router.clone().oneshot(request).await.expect("the router");
    let status = response.status();
    let body = response
        .into_body()
        .collect()
        .await
        .expect("the body")
        .to_bytes();
    let value = serde_json::from_slice(&body).unwrap_or(Value::Null);
    (status, value)
}

fn post_json(path: &str, body: Option<Value>) -> Request<Body> {
    let builder = Request::post(path).header(header::CONTENT_TYPE, "application/json");
    builder
        .body(Body::from(body.map(|b| b.to_string()).unwrap_or_default()))
        .expect("a request")
}

/// What one group's share of the sheets came to.
#[derive(Default)]
struct Tally {
    arrows: usize,
    corrected: usize,
    not_arrows: usize,
    ran: usize,
    refused: usize,
}

async fn group_day(router: Router, code: String, sheets: Vec<PathBuf>) -> Tally {
    let mut tally = Tally::default();
    for json_path in sheets {
        let (photo, drawn) = truth(&json_path);
        let bytes = std::fs::read(&photo).expect("the photo");
        let mut body = format!(
            "--{BOUNDARY}\r\nContent-Disposition: form-data; name=\"photo\"; filename=\"IMG.jpg\"\r\n\
             Content-Type: image/jpeg\r\n\r\n"
        )
        .into_bytes();
        body.extend_from_slice(&bytes);
        body.extend_from_slice(format!("\r\n--{BOUNDARY}--\r\n").as_bytes());
        let request = Request::post(format!("/api/groups/{code}/photos"))
            .header(
                header::CONTENT_TYPE,
                format!("multipart/form-data; boundary={BOUNDARY}"),
            )
            .body(Body::from(body))
            .expect("a request");
        let (status, reading) = send(&router, request).await;
        if status != StatusCode::OK {
            eprintln!("{}: {status} {reading}", photo.display());
            tally.refused += 1;
            continue;
        }
        let id = reading["attempt"].as_i64().expect("attempt");
        let symbols = reading["symbols"].as_array().cloned().unwrap_or_default();
        tally.arrows += symbols.len();
        for (position, symbol) in symbols.iter().enumerate() {
            let area = corners(&symbol["box"]);
            let best = drawn
                .iter()
                .map(|d| (overlap(&area, &d.area), d))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let wanted = match best {
                Some((iou, d)) if iou >= 0.3 => Some(d.class.clone()),
                _ => None,
            };
            if wanted.as_deref() == symbol["class"].as_str() {
                continue;
            }
            if wanted.is_none() {
                tally.not_arrows += 1;
            } else {
                tally.corrected += 1;
            }
            let (status, answer) = send(
                &router,
                post_json(
                    &format!("/api/groups/{code}/attempts/{id}/corrections"),
                    Some(json!({ "position": position + 1, "symbol": wanted })),
                ),
            )
            .await;
            assert_eq!(status, StatusCode::OK, "a correction: {answer}");
        }
        let (status, answer) = send(
            &router,
            post_json(&format!("/api/groups/{code}/attempts/{id}/run"), None),
        )
        .await;
        if status != StatusCode::ACCEPTED {
            eprintln!("{}: run refused {status} {answer}", photo.display());
            tally.refused += 1;
            continue;
        }
        let start = Instant::now();
        loop {
            let request = Request::get(format!("/api/groups/{code}/attempts/{id}"))
                .body(Body::empty())
                .expect("a request");
            let (_, attempt) = send(&router, request).await;
            if attempt["state"] != "running" {
                tally.ran += 1;
                break;
            }
            assert!(
                start.elapsed() < Duration::from_secs(120),
                "the run does not end"
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }
    tally
}

#[tokio::main]
async fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [sheets_dir, data_dir] = args.as_slice() else {
        eprintln!("usage: class_day SHEETS_DIR DATA_DIR");
        std::process::exit(2);
    };
    let mut sheets: Vec<PathBuf> = std::fs::read_dir(sheets_dir)
        .expect("the sheets folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    sheets.sort();

    let mut config = Config::new(PathBuf::from(data_dir), "http://127.0.0.1:9".into());
    config.demo_groups = Some(GROUPS);
    config.demo_step = Duration::from_millis(10);
    let reader = Reader::new(Model::shipped().expect("the shipped model"));
    let app = tokio::task::spawn_blocking(move || App::start(config, reader))
        .await
        .expect("start")
        .expect("the classroom app");
    let codes: Vec<String> = app
        .groups()
        .expect("the groups")
        .into_iter()
        .map(|(g, _)| g.code)
        .collect();
    let router = app.router();

    let mut shares: Vec<Vec<PathBuf>> = vec![Vec::new(); codes.len()];
    for (i, sheet) in sheets.iter().enumerate() {
        shares[i % codes.len()].push(sheet.clone());
    }
    let days: Vec<_> = codes
        .iter()
        .cloned()
        .zip(shares)
        .map(|(code, share)| tokio::spawn(group_day(router.clone(), code, share)))
        .collect();
    let mut total = Tally::default();
    for day in days {
        let t = day.await.expect("a group's day");
        total.arrows += t.arrows;
        total.corrected += t.corrected;
        total.not_arrows += t.not_arrows;
        total.ran += t.ran;
        total.refused += t.refused;
    }
    println!(
        "class day: {} sheets, {} groups; {} arrows read, {} corrected to another symbol, \
         {} marked not an arrow; {} attempts ran, {} refused",
        sheets.len(),
        codes.len(),
        total.arrows,
        total.corrected,
        total.not_arrows,
        total.ran,
        total.refused
    );
}
