//! The server's endpoints in-process (tower's `oneshot`), against a real data folder (SQLite
//! and photo files in a temporary folder), the shipped model and demo robots: every endpoint
//! of the contract and every refusal.

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use hpl_classroom::{App, Config};
use hpl_reader::{Model, Reader};
use serde_json::{Value, json};

mod common;

use common::{BOUNDARY, example, get, json_of, multipart, post, send, upload_request};

struct Class {
    _dir: tempfile::TempDir,
    app: App,
    router: Router,
    codes: Vec<String>,
}

fn reader() -> Reader {
    Reader::new(Model::shipped().expect("the shipped model"))
}

fn class_with(groups: usize, configure: impl FnOnce(&mut Config)) -> Class {
    let dir = tempfile::tempdir().unwrap();
    let mut config = Config::new(dir.path().to_path_buf(), "http://127.0.0.1:9".into());
    config.demo_groups = Some(groups);
    config.demo_step = Duration::from_millis(20);
    config.token = Some("0123456789abcdef0123456789abcdef".into());
    configure(&mut config);
    let app = App::start(config, reader()).unwrap();
    let codes = app
        .groups()
        .unwrap()
        .into_iter()
        .map(|(g, _)| g.code)
        .collect();
    let router = app.router();
    Class {
        _dir: dir,
        app,
        router,
        codes,
    }
}

fn class(groups: usize) -> Class {
    class_with(groups, |_| {})
}

/// A GET with the teacher's token.
fn teacher_get(path: &str) -> Request<Body> {
    Request::get(path)
        .header(
            header::AUTHORIZATION,
            "Bearer 0123456789abcdef0123456789abcdef",
        )
        .body(Body::empty())
        .unwrap()
}

/// A teacher's CSV download: its lines, after checking that it is one.
async fn teacher_csv(class: &Class, path: &str) -> Vec<String> {
    let (status, headers, body) = send(&class.router, teacher_get(path)).await;
    assert_eq!(status, StatusCode::OK, "{path}");
    assert!(
        headers[header::CONTENT_TYPE]
            .to_str()
            .unwrap()
            .starts_with("text/csv")
    );
    assert!(
        headers[header::CONTENT_DISPOSITION]
            .to_str()
            .unwrap()
            .starts_with("attachment")
    );
    let csv = String::from_utf8(body).unwrap();
    csv.lines().map(str::to_owned).collect()
}

async fn upload(class: &Class, code: &str, photo: &[u8]) -> (StatusCode, Value) {
    json_of(
        &class.router,
        upload_request(code, multipart("photo", photo)),
    )
    .await
}

/// Uploads the example sheet for the group and starts its run: the attempt's id.
async fn upload_and_run(class: &Class, code: &str) -> i64 {
    let (_, answer) = upload(class, code, &example("sheet.jpg")).await;
    let id = answer["attempt"].as_i64().unwrap();
    let (status, _) = json_of(
        &class.router,
        post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
    )
    .await;
    assert_eq!(status, StatusCode::ACCEPTED);
    id
}

/// Waits until the attempt leaves `running` (demo robots step every 20 ms).
async fn until_ended(class: &Class, code: &str, id: i64) -> Value {
    let start = Instant::now();
    loop {
        let (status, attempt) = json_of(
            &class.router,
            get(&format!("/api/groups/{code}/attempts/{id}")),
        )
        .await;
        assert_eq!(status, StatusCode::OK);
        if attempt["state"] != "running" {
            return attempt;
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "still running: {attempt}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_photo_is_read_as_hpl_read_reads_it_and_kept_by_its_content() {
    let class = class(2);
    let photo = example("sheet.jpg");
    let (status, answer) = upload(&class, &class.codes[0], &photo).await;
    assert_eq!(status, StatusCode::OK, "{answer}");
    // The same reading path as the CLI: the reader on the same bytes.
    let reading = reader().read_bytes(&photo, None).unwrap();
    let hash = answer["path"]
        .as_str()
        .unwrap()
        .trim_end_matches(".jpeg")
        .to_owned();
    let expected = serde_json::to_value(hpl_app::ReadReport::new(
        answer["path"].as_str().unwrap(),
        &reading,
    ))
    .unwrap();
    for key in [
        "path",
        "mode",
        "program",
        "unsure",
        "ignored",
        "turned",
        "busy_table",
        "blank_cards",
        "cards_touch",
        "unfound_cards",
    ] {
        assert_eq!(answer[key], expected[key], "{key}");
    }
    assert_eq!(answer["busy_table"], false, "a sheet on a plain table");
    assert_eq!(answer["cards_touch"], false, "a sheet has no cards");
    assert_eq!(
        answer["unfound_cards"],
        serde_json::json!([]),
        "a sheet has no cards"
    );
    assert_eq!(
        answer["blank_cards"],
        serde_json::json!([]),
        "a sheet has no cards"
    );
    // The same symbols; confidences agree to rounding (the reader sums in parallel).
    let (got, want) = (
        answer["symbols"].as_array().unwrap(),
        expected["symbols"].as_array().unwrap(),
    );
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        for key in ["class", "box", "unsure", "row"] {
            assert_eq!(g[key], w[key], "{key}");
        }
        let (a, b) = (
            g["confidence"].as_f64().unwrap(),
            w["confidence"].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    assert_eq!(answer["program"].as_array().unwrap().len(), 8);
    let id = answer["attempt"].as_i64().unwrap();
    // Stored by the SHA-256 of its bytes, never by the name the phone sent.
    let store = &class.app.state().store;
    let stored = store.photo_path(&hash);
    assert_eq!(std::fs::read(&stored).unwrap(), photo);
    assert!(!stored.to_string_lossy().contains("IMG_1234"));
    let (status, attempt) = json_of(
        &class.router,
        get(&format!("/api/groups/{}/attempts/{id}", class.codes[0])),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(attempt["state"], "read");
    assert_eq!(attempt["program"], answer["program"]);
    assert_eq!(attempt["reading"]["size"], json!([1600, 1200]));
    let (status, headers, body) = send(
        &class.router,
        get(&format!(
            "/api/groups/{}/attempts/{id}/photo",
            class.codes[0]
        )),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(headers[header::CONTENT_TYPE], "image/jpeg");
    assert!(body.starts_with(&[0xFF, 0xD8]));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cards_on_a_checked_tablecloth_are_read_with_a_warning() {
    // Cards on a pink-and-white checked tablecloth (generated, first hand).
    let class = class(1);
    let (cards, truth) = hpl_synth::render_page_by(
        hpl_synth::Hand::First,
        hpl_synth::page_seed(43, 1),
        Some(hpl_core::LayoutMode::Cards),
    );
    assert!(
        truth.tags.iter().any(|t| t == "table:patterned"),
        "{:?}",
        truth.tags
    );
    let mut jpeg = std::io::Cursor::new(Vec::new());
    cards.write_to(&mut jpeg, image::ImageFormat::Jpeg).unwrap();
    let (status, answer) = upload(&class, &class.codes[0], jpeg.get_ref()).await;
    assert_eq!(status, StatusCode::OK, "{answer}");
    assert_eq!(answer["mode"], "cards");
    assert_eq!(answer["busy_table"], true, "{answer}");
    assert_eq!(answer["cards_touch"], false, "{answer}");
}

/// A generated page encoded as `hpl synth sheets` writes it (its seed's JPEG quality).
fn as_generated(seed: u64, page: &image::RgbImage) -> Vec<u8> {
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, hpl_synth::page_quality(seed))
        .encode_image(page)
        .unwrap();
    jpeg
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cards_pushed_together_are_read_with_a_warning() {
    // Cards edge to edge and overlapping on a small table (generated, first hand, as `hpl
    // synth sheets --mode cards --spacing crowded --seed 8` writes its page 3).
    let class = class(1);
    let seed = hpl_synth::page_seed(8, 3);
    let (cards, truth) = hpl_synth::render_page_spaced(
        hpl_synth::Hand::First,
        seed,
        Some(hpl_core::LayoutMode::Cards),
        hpl_synth::CardSpacing::Crowded,
    );
    assert!(
        truth.tags.iter().any(|t| t == "cards:crowded"),
        "{:?}",
        truth.tags
    );
    let jpeg = as_generated(seed, &cards);
    let (status, answer) = upload(&class, &class.codes[0], &jpeg).await;
    assert_eq!(status, StatusCode::OK, "{answer}");
    assert_eq!(answer["mode"], "cards");
    assert_eq!(answer["cards_touch"], true, "{answer}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_card_that_barely_stands_out_from_the_table_is_pointed_at() {
    // A yellow card on light wood beside white ones (generated, first hand, as `hpl synth
    // sheets --seed 6` writes its page 116): the layout does not find it.
    let class = class(1);
    let seed = hpl_synth::page_seed(6, 116);
    let (cards, truth) = hpl_synth::render_page_spaced(
        hpl_synth::Hand::First,
        seed,
        None,
        hpl_synth::CardSpacing::Apart,
    );
    assert_eq!(truth.mode, hpl_core::LayoutMode::Cards);
    let jpeg = as_generated(seed, &cards);
    let (status, answer) = upload(&class, &class.codes[0], &jpeg).await;
    assert_eq!(status, StatusCode::OK, "{answer}");
    assert_eq!(answer["mode"], "cards");
    assert_eq!(
        answer["unfound_cards"].as_array().map(Vec::len),
        Some(1),
        "{answer}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_uploads_get_clear_errors_and_leave_nothing_behind() {
    let class = class(1);
    let code = &class.codes[0];
    let cases: Vec<(&str, Request<Body>, StatusCode, &str)> = vec![
        (
            "unknown code",
            upload_request("AAAAAA", multipart("photo", &example("sheet.jpg"))),
            StatusCode::NOT_FOUND,
            "",
        ),
        (
            "over 20 MB",
            upload_request(code, multipart("photo", &vec![0xFF; 21 * 1024 * 1024])),
            StatusCode::PAYLOAD_TOO_LARGE,
            "",
        ),
        (
            "not an image",
            upload_request(code, multipart("photo", b"%PDF-1.7 this is a document")),
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "not_photo",
        ),
        (
            "a JPEG that is broken",
            upload_request(
                code,
                multipart("photo", &[0xFF, 0xD8, 0xFF, 0xE0, 0, 16, 1, 2, 3]),
            ),
            StatusCode::BAD_REQUEST,
            "unreadable",
        ),
        (
            "no field photo",
            upload_request(code, multipart("picture", &example("sheet.jpg"))),
            StatusCode::BAD_REQUEST,
            "no_photo",
        ),
        (
            "an empty photo",
            upload_request(code, multipart("photo", b"")),
            StatusCode::BAD_REQUEST,
            "interrupted",
        ),
    ];
    for (what, request, expected, kind) in cases {
        let (status, body) = json_of(&class.router, request).await;
        assert_eq!(status, expected, "{what}: {body}");
        assert!(
            body["error"].as_str().is_some_and(|e| !e.is_empty()),
            "{what}: {body}"
        );
        if !kind.is_empty() {
            assert_eq!(body["kind"], kind, "{what}");
        }
    }
    // An upload cut off in the middle (the body ends inside the photo).
    let mut cut = multipart("photo", &example("sheet.jpg"));
    cut.truncate(cut.len() / 2);
    let request = Request::post(format!("/api/groups/{code}/photos"))
        .header(
            header::CONTENT_TYPE,
            format!("multipart/form-data; boundary={BOUNDARY}"),
        )
        .body(Body::from(cut))
        .unwrap();
    let (status, body) = json_of(&class.router, request).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
    assert_eq!(body["kind"], "interrupted");
    assert!(body["error"].as_str().unwrap().contains("send it again"));
    // A PNG whose header claims 100000 × 100000 pixels: refused by the pixel limit, not
    // decoded.
    let mut png = vec![0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    let mut chunk = b"IHDR".to_vec();
    chunk.extend(100_000u32.to_be_bytes());
    chunk.extend(100_000u32.to_be_bytes());
    chunk.extend([8, 2, 0, 0, 0]);
    png.extend(13u32.to_be_bytes());
    png.extend(&chunk);
    png.extend(crc32fast::hash(&chunk).to_be_bytes());
    let (status, body) = upload(&class, code, &png).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
    assert_eq!(body["kind"], "unreadable");
    assert!(
        body["error"].as_str().unwrap().contains("too large"),
        "{body}"
    );
    // A page with no arrows.
    let white = image::RgbImage::from_pixel(800, 600, image::Rgb([250, 250, 250]));
    let mut png = std::io::Cursor::new(Vec::new());
    white.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let (status, body) = upload(&class, code, png.get_ref()).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
    assert_eq!(body["kind"], "no_arrows");
    // A page photographed sideways whose arrows (↑ ↓ ↺) do not say which way.
    let (cards, _) = hpl_synth::render_page_by(
        hpl_synth::Hand::First,
        27,
        Some(hpl_core::LayoutMode::Cards),
    );
    let mut jpeg = std::io::Cursor::new(Vec::new());
    image::imageops::rotate90(&cards)
        .write_to(&mut jpeg, image::ImageFormat::Jpeg)
        .unwrap();
    let (status, body) = upload(&class, code, jpeg.get_ref()).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
    assert_eq!(body["kind"], "sideways");
    // None of these made an attempt or kept a photo.
    let group = class
        .app
        .state()
        .store
        .group_by_code(code)
        .unwrap()
        .unwrap();
    assert!(
        class
            .app
            .state()
            .store
            .attempts(group.id)
            .unwrap()
            .is_empty()
    );
    // And the group can upload at once afterwards.
    let (status, body) = upload(&class, code, &example("sheet.jpg")).await;
    assert_eq!(status, StatusCode::OK, "{body}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_queue_answers_503_with_retry_after_and_one_upload_per_group() {
    let class = class_with(2, |c| c.reading_queue = 1);
    let place = class.app.state().queue.enter().unwrap();
    let (status, headers, body) = send(
        &class.router,
        upload_request(&class.codes[0], multipart("photo", &example("sheet.jpg"))),
    )
    .await;
    assert_eq!(
        status,
        StatusCode::SERVICE_UNAVAILABLE,
        "{}",
        String::from_utf8_lossy(&body)
    );
    assert_eq!(headers[header::RETRY_AFTER], "2");
    drop(place);
    // A group whose photo is being read: its second upload waits its turn.
    let group = class
        .app
        .state()
        .store
        .group_by_code(&class.codes[1])
        .unwrap()
        .unwrap();
    class.app.state().uploading.lock().unwrap().insert(group.id);
    let (status, body) = upload(&class, &class.codes[1], &example("sheet.jpg")).await;
    assert_eq!(status, StatusCode::CONFLICT, "{body}");
    assert_eq!(body["kind"], "busy");
    // The other group is not held up.
    let (status, body) = upload(&class, &class.codes[0], &example("sheet.jpg")).await;
    assert_eq!(status, StatusCode::OK, "{body}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_group_sees_and_drives_only_its_own_attempts_and_robot() {
    let class = class(2);
    let (red, blue) = (&class.codes[0], &class.codes[1]);
    let (_, answer) = upload(&class, red, &example("sheet.jpg")).await;
    let id = answer["attempt"].as_i64().unwrap();
    for request in [
        get(&format!("/api/groups/{blue}/attempts/{id}")),
        get(&format!("/api/groups/{blue}/attempts/{id}/photo")),
        get(&format!("/api/groups/{blue}/attempts/{id}/preview")),
        post(&format!("/api/groups/{blue}/attempts/{id}/run"), None),
        post(
            &format!("/api/groups/{blue}/attempts/{id}/corrections"),
            Some(json!({"position": 1, "symbol": "up"})),
        ),
        get(&format!("/api/groups/ZZZZZZ/attempts/{id}")),
        get("/api/groups/..%2F..%2Fetc/attempts/1"),
    ] {
        let path = request.uri().to_string();
        let (status, body) = json_of(&class.router, request).await;
        assert_eq!(status, StatusCode::NOT_FOUND, "{path}: {body}");
    }
    // Nothing outside the binary is served.
    for path in [
        "/assets/../Cargo.toml",
        "/assets/app.css.bak",
        "/maps/..%2F..%2Fetc%2Fpasswd",
    ] {
        let (status, _, _) = send(&class.router, get(path)).await;
        assert_eq!(status, StatusCode::NOT_FOUND, "{path}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn corrections_change_the_program_and_are_kept() {
    let class = class(1);
    let code = &class.codes[0];
    let (_, answer) = upload(&class, code, &example("sheet.jpg")).await;
    let id = answer["attempt"].as_i64().unwrap();
    let path = format!("/api/groups/{code}/attempts/{id}/corrections");
    for (body, what) in [
        (json!({"position": 99, "symbol": "up"}), "no such position"),
        (
            json!({"position": 0, "symbol": "up"}),
            "positions count from 1",
        ),
        (
            json!({"position": 1, "symbol": "sideways"}),
            "unknown symbol",
        ),
        (json!({"symbol": "up"}), "no position"),
    ] {
        let (status, answer) = json_of(&class.router, post(&path, Some(body))).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{what}: {answer}");
    }
    let (status, attempt) = json_of(
        &class.router,
        post(&path, Some(json!({"position": 1, "symbol": "up"}))),
    )
    .await;
    assert_eq!(status, StatusCode::OK, "{attempt}");
    assert_eq!(attempt["program"][0], "up");
    assert_eq!(attempt["corrections"][0]["position"], 1, "{attempt}");
    let (_, attempt) = json_of(
        &class.router,
        post(&path, Some(json!({"position": 2, "symbol": null}))),
    )
    .await;
    assert_eq!(
        attempt["program"].as_array().unwrap().len(),
        7,
        "not an arrow is left out"
    );
    assert_eq!(attempt["corrections"].as_array().unwrap().len(), 2);
    // The reading itself is kept as read.
    assert_eq!(attempt["reading"]["program"], answer["program"]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_on_the_groups_robot_ends_with_the_simulators_verdict_and_stop_stops_it() {
    let class = class_with(1, |c| c.demo_step = Duration::from_millis(30));
    let code = &class.codes[0];
    let (_, answer) = upload(&class, code, &example("sheet.jpg")).await;
    let id = answer["attempt"].as_i64().unwrap();
    let (status, preview) = json_of(
        &class.router,
        get(&format!("/api/groups/{code}/attempts/{id}/preview")),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    let steps = preview["verdict"]["steps"].as_array().unwrap().len();
    assert!(steps >= 1);
    assert_eq!(preview["step_ends"].as_array().unwrap().len(), steps);
    let (status, started) = json_of(
        &class.router,
        post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
    )
    .await;
    assert_eq!(status, StatusCode::ACCEPTED, "{started}");
    let (status, again) = json_of(
        &class.router,
        post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
    )
    .await;
    assert_eq!(
        status,
        StatusCode::CONFLICT,
        "a second run on a busy robot: {again}"
    );
    let done = until_ended(&class, code, id).await;
    assert_eq!(done["state"], "done");
    // The verdict is what `hpl sim --json` says for the task.
    assert_eq!(done["verdict"], preview["verdict"]);
    assert_eq!(done["task_check"]["task"], done["task"]);
    // Stop: a run stopped at once ends `stopped`.
    let (status, _) = json_of(
        &class.router,
        post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
    )
    .await;
    assert_eq!(status, StatusCode::ACCEPTED);
    let (status, stop) = json_of(
        &class.router,
        post(&format!("/api/groups/{code}/stop"), None),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(stop["stopped"], true);
    let stopped = until_ended(&class, code, id).await;
    assert_eq!(stopped["state"], "stopped");
    assert!(stopped.get("verdict").is_none());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn posts_from_another_sites_page_are_refused() {
    let class = class(1);
    let code = &class.codes[0];
    let request = Request::post(format!("/api/groups/{code}/stop"))
        .header(header::HOST, "192.168.1.20:8080")
        .header(header::ORIGIN, "http://evil.example")
        .body(Body::empty())
        .unwrap();
    let (status, _) = json_of(&class.router, request).await;
    assert_eq!(status, StatusCode::FORBIDDEN);
    let request = Request::post(format!("/api/groups/{code}/stop"))
        .header(header::HOST, "192.168.1.20:8080")
        .header(header::ORIGIN, "http://192.168.1.20:8080")
        .body(Body::empty())
        .unwrap();
    let (status, _) = json_of(&class.router, request).await;
    assert_eq!(status, StatusCode::OK);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_teachers_pages_need_the_token_and_cookies_are_strict() {
    let class = class(2);
    let token = "0123456789abcdef0123456789abcdef";
    for path in [
        "/api/teacher/board",
        "/teacher",
        "/teacher/progress.csv",
        "/teacher/progress",
        "/teacher/attempts.csv",
        "/teacher/join-sheet",
    ] {
        let (status, _, _) = send(&class.router, get(path)).await;
        assert_eq!(status, StatusCode::UNAUTHORIZED, "{path}");
        let (status, _, _) = send(&class.router, get(&format!("{path}?token=wrong"))).await;
        assert_eq!(
            status,
            StatusCode::UNAUTHORIZED,
            "{path} with a wrong token"
        );
    }
    let (status, _) = json_of(&class.router, post("/api/teacher/stop-all", None)).await;
    assert_eq!(status, StatusCode::UNAUTHORIZED);
    let (status, headers, body) =
        send(&class.router, get(&format!("/teacher?token={token}"))).await;
    assert_eq!(status, StatusCode::OK);
    let cookie = headers[header::SET_COOKIE].to_str().unwrap();
    assert!(
        cookie.contains("HttpOnly") && cookie.contains("SameSite=Strict"),
        "{cookie}"
    );
    let html = String::from_utf8(body).unwrap();
    for code in &class.codes {
        assert!(html.contains(code.as_str()), "the board shows {code}");
    }
    let request = Request::get("/api/teacher/board")
        .header(header::COOKIE, format!("hpl_teacher={token}"))
        .body(Body::empty())
        .unwrap();
    let (status, board) = json_of(&class.router, request).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(board["groups"].as_array().unwrap().len(), 2);
    assert_eq!(board["robots"].as_array().unwrap().len(), 2);
    let (status, headers, _) = send(&class.router, get(&format!("/g/{}", class.codes[0]))).await;
    assert_eq!(status, StatusCode::OK);
    let cookie = headers[header::SET_COOKIE].to_str().unwrap();
    assert!(
        cookie.contains("HttpOnly") && cookie.contains("SameSite=Strict"),
        "{cookie}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stop_all_stops_every_running_robot_and_progress_is_exported() {
    let class = class_with(3, |c| c.demo_step = Duration::from_secs(5));
    let bearer = "Bearer 0123456789abcdef0123456789abcdef";
    let mut ids = Vec::new();
    for code in &class.codes {
        let id = upload_and_run(&class, code).await;
        ids.push(id);
    }
    let request = Request::post("/api/teacher/stop-all")
        .header(header::AUTHORIZATION, bearer)
        .body(Body::empty())
        .unwrap();
    let (status, answer) = json_of(&class.router, request).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(answer["stopped"], 3);
    for (code, id) in class.codes.iter().zip(&ids) {
        assert_eq!(until_ended(&class, code, *id).await["state"], "stopped");
    }
    let lines = teacher_csv(&class, "/teacher/progress.csv").await;
    assert_eq!(
        lines[0],
        "group,task,photos,runs,passed,first_passed_unix,best_energy,their_least_energy"
    );
    assert_eq!(lines.len(), 4, "{lines:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn progress_over_time_is_a_chart_per_task_and_a_csv_of_every_attempt() {
    let class = class(2);
    let code = &class.codes[0];
    for _ in 0..2 {
        let id = upload_and_run(&class, code).await;
        assert_eq!(until_ended(&class, code, id).await["state"], "done");
    }
    // The other group has a photo it did not run: a line of the CSV, not a dot of the chart.
    let (status, _) = upload(&class, &class.codes[1], &example("sheet.jpg")).await;
    assert_eq!(status, StatusCode::OK);

    let (status, _, body) = send(&class.router, teacher_get("/teacher/progress")).await;
    assert_eq!(status, StatusCode::OK);
    let page = String::from_utf8(body).unwrap();
    assert_eq!(page.matches("<svg").count(), 1, "one task was run: {page}");
    assert_eq!(page.matches("<circle").count(), 2, "two runs");
    assert!(
        page.contains("stroke-dasharray"),
        "the least energy is drawn"
    );

    let lines = teacher_csv(&class, "/teacher/attempts.csv").await;
    assert_eq!(
        lines[0],
        "group,task,attempt,created_unix,finished_unix,state,passed,energy"
    );
    assert_eq!(lines.len(), 4, "{lines:?}");
    assert_eq!(lines.iter().filter(|l| l.contains(",done,")).count(), 2);
    assert_eq!(lines.iter().filter(|l| l.contains(",read,")).count(), 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_typed_code_joins_and_a_wrong_one_is_told() {
    let class = class(1);
    let typed = class.codes[0].to_lowercase();
    let request = Request::post("/join")
        .header(header::CONTENT_TYPE, "application/x-www-form-urlencoded")
        .body(Body::from(format!("code={typed}")))
        .unwrap();
    let (status, headers, _) = send(&class.router, request).await;
    assert!(status.is_redirection(), "{status}");
    assert_eq!(headers[header::LOCATION], format!("/g/{}", class.codes[0]));
    let request = Request::post("/join")
        .header(header::CONTENT_TYPE, "application/x-www-form-urlencoded")
        .body(Body::from("code=WRONG1"))
        .unwrap();
    let (status, _, body) = send(&class.router, request).await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert!(
        String::from_utf8(body)
            .unwrap()
            .contains("No group has this code")
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_group_page_speaks_the_classs_language() {
    let class = class_with(1, |c| c.language = hpl_words::Language::Fr);
    let (status, _, body) = send(&class.router, get(&format!("/g/{}", class.codes[0]))).await;
    assert_eq!(status, StatusCode::OK);
    let html = String::from_utf8(body).unwrap();
    assert!(html.contains("lang=\"fr\""));
    assert!(html.contains(&hpl_words::message(
        hpl_words::Language::Fr,
        "web-take-photo",
        &[]
    )));
    for outside in ["src=\"http", "href=\"http", "src=\"//", "href=\"//"] {
        assert!(!html.contains(outside), "an outside resource: {outside}");
    }
    let (status, headers, body) = send(&class.router, get("/maps/first-steps.png")).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(headers[header::CONTENT_TYPE], "image/png");
    assert!(body.starts_with(b"\x89PNG"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_restart_marks_runs_cut_short_as_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let start = |dir: &Path| {
        let mut config = Config::new(dir.to_path_buf(), "http://127.0.0.1:9".into());
        config.demo_groups = Some(1);
        config.demo_step = Duration::from_secs(30);
        App::start(config, reader()).unwrap()
    };
    let app = start(dir.path());
    let router = app.router();
    let code = app.groups().unwrap()[0].0.code.clone();
    let (_, answer) = json_of(
        &router,
        upload_request(&code, multipart("photo", &example("sheet.jpg"))),
    )
    .await;
    let id = answer["attempt"].as_i64().unwrap();
    let (status, _) = json_of(
        &router,
        post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
    )
    .await;
    assert_eq!(status, StatusCode::ACCEPTED);
    drop(router);
    drop(app);
    let again = start(dir.path());
    let state = Arc::clone(again.state());
    assert_eq!(state.store.attempt(id).unwrap().unwrap().state, "stopped");
    assert_eq!(again.groups().unwrap()[0].0.code, code, "the class is kept");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_glyphs_of_runs_export_as_a_training_folder_with_the_corrections() {
    let class = class(1);
    let code = &class.codes[0];
    let (_, answer) = upload(&class, code, &example("sheet.jpg")).await;
    let id = answer["attempt"].as_i64().unwrap();
    let corrections = format!("/api/groups/{code}/attempts/{id}/corrections");
    let (status, _) = json_of(
        &class.router,
        post(&corrections, Some(json!({"position": 1, "symbol": "up"}))),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    let (status, _) = json_of(
        &class.router,
        post(&corrections, Some(json!({"position": 8, "symbol": null}))),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    let out = tempfile::tempdir().unwrap();
    // Read but never run: nothing is confirmed yet.
    let none = hpl_classroom::export::glyphs(&class.app.state().store, out.path()).unwrap();
    assert!(none.written.is_empty());
    let (status, _) = json_of(
        &class.router,
        post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
    )
    .await;
    assert_eq!(status, StatusCode::ACCEPTED);
    until_ended(&class, code, id).await;
    let exported = hpl_classroom::export::glyphs(&class.app.state().store, out.path()).unwrap();
    let total: usize = exported.written.values().sum();
    assert_eq!(total, 7, "eight read, one not an arrow: {exported:?}");
    assert_eq!(exported.corrected, 1);
    let ups = std::fs::read_dir(out.path().join("up")).unwrap().count();
    assert_eq!(ups, exported.written["up"]);
    // Written as a glyph crop looks (what `hpl train` reads): black ink on white, with a
    // white margin all round, not the stored white-on-black mask.
    let crop = image::open(out.path().join("up").join(format!("class-{id}-0.png")))
        .unwrap()
        .to_luma8();
    let (w, h) = crop.dimensions();
    let mut border = (0..w)
        .flat_map(|x| [(x, 0), (x, h - 1)])
        .chain((0..h).flat_map(|y| [(0, y), (w - 1, y)]));
    assert!(border.all(|(x, y)| crop.get_pixel(x, y)[0] == 255));
    let ink = crop.pixels().filter(|p| p[0] == 0).count();
    assert!(ink > 0 && ink < (w * h / 2) as usize, "{ink} of {w}×{h}");
    // Again: every file is kept as it is.
    let again = hpl_classroom::export::glyphs(&class.app.state().store, out.path()).unwrap();
    assert!(again.written.is_empty());
    assert_eq!(again.kept, 7);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutting_down_stops_the_robots_and_does_not_wait_for_the_live_pages() {
    use std::io::{Read, Write};
    let class = class_with(1, |c| c.demo_step = Duration::from_secs(30));
    let code = class.codes[0].clone();
    let id = upload_and_run(&class, &code).await;
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let address = listener.local_addr().unwrap();
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(class.app.clone().serve(listener, async {
        let _ = stopped.await;
    }));
    // A phone follows the group's events and never closes the stream.
    let path = format!("/api/groups/{code}/events");
    let phone = tokio::task::spawn_blocking(move || {
        let mut stream = std::net::TcpStream::connect(address).unwrap();
        let request = format!("GET {path} HTTP/1.1\r\nHost: {address}\r\n\r\n");
        stream.write_all(request.as_bytes()).unwrap();
        let mut head = [0u8; 256];
        let n = stream.read(&mut head).unwrap();
        assert!(String::from_utf8_lossy(&head[..n]).contains("text/event-stream"));
        stream
    })
    .await
    .unwrap();
    let asked = Instant::now();
    stop.send(()).unwrap();
    let served = tokio::time::timeout(Duration::from_secs(5), server)
        .await
        .expect("the server waited for the phone's stream to close");
    served.unwrap().unwrap();
    assert!(asked.elapsed() < Duration::from_secs(3));
    let attempt = class.app.state().store.attempt(id).unwrap().unwrap();
    assert_eq!(
        attempt.state, "stopped",
        "the robot was stopped at shutdown"
    );
    drop(phone);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_print_centre_sends_the_materials_as_pdf() {
    let class = class(1);
    let bearer = "Bearer 0123456789abcdef0123456789abcdef";
    for (what, expected) in [
        ("cards.pdf", StatusCode::OK),
        ("map-line.pdf", StatusCode::OK),
        ("tasks.pdf", StatusCode::OK),
        ("../Cargo.toml", StatusCode::NOT_FOUND),
        ("map-elsewhere.pdf", StatusCode::NOT_FOUND),
    ] {
        let request = Request::get(format!("/teacher/print/{what}"))
            .header(header::AUTHORIZATION, bearer)
            .body(Body::empty())
            .unwrap();
        let (status, headers, body) = send(&class.router, request).await;
        assert_eq!(status, expected, "{what}");
        if status == StatusCode::OK {
            assert_eq!(headers[header::CONTENT_TYPE], "application/pdf");
            assert!(body.starts_with(b"%PDF"), "{what}");
        }
    }
    let (status, _, _) = send(&class.router, get("/teacher/print/cards.pdf")).await;
    assert_eq!(status, StatusCode::UNAUTHORIZED);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn deleting_the_class_deletes_its_photos_and_groups() {
    let class = class(2);
    let bearer = "Bearer 0123456789abcdef0123456789abcdef";
    let (status, _) = upload(&class, &class.codes[0], &example("sheet.jpg")).await;
    assert_eq!(status, StatusCode::OK);
    let photos = class
        .app
        .state()
        .store
        .photo_path("x")
        .parent()
        .unwrap()
        .to_path_buf();
    assert!(std::fs::read_dir(&photos).unwrap().count() >= 1);
    let request = Request::post("/teacher/delete-class")
        .header(header::AUTHORIZATION, bearer)
        .body(Body::empty())
        .unwrap();
    let (status, _, _) = send(&class.router, request).await;
    assert!(status.is_redirection(), "{status}");
    let left: Vec<_> = std::fs::read_dir(&photos).unwrap().collect();
    assert!(left.is_empty(), "photos left: {left:?}");
    let (status, _) = upload(&class, &class.codes[0], &example("sheet.jpg")).await;
    assert_eq!(status, StatusCode::NOT_FOUND, "the group is gone");
    let request = Request::get("/api/teacher/board")
        .header(header::AUTHORIZATION, bearer)
        .body(Body::empty())
        .unwrap();
    let (_, board) = json_of(&class.router, request).await;
    assert_eq!(board["groups"].as_array().unwrap().len(), 0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_groups_name_and_colour_change_and_a_bad_colour_changes_nothing() {
    let class = class(1);
    let bearer = "Bearer 0123456789abcdef0123456789abcdef";
    let board = |router: Router| async move {
        let request = Request::get("/api/teacher/board")
            .header(header::AUTHORIZATION, bearer)
            .body(Body::empty())
            .unwrap();
        json_of(&router, request).await.1["groups"][0].clone()
    };
    let group = board(class.router.clone()).await;
    let id = group["id"].as_i64().unwrap();
    let form = |body: &str| {
        Request::post(format!("/teacher/groups/{id}"))
            .header(header::AUTHORIZATION, bearer)
            .header(header::CONTENT_TYPE, "application/x-www-form-urlencoded")
            .body(Body::from(body.to_owned()))
            .unwrap()
    };
    let (status, _, _) = send(&class.router, form("name=Foxes&colour=%23123abc")).await;
    assert!(status.is_redirection(), "{status}");
    let group = board(class.router.clone()).await;
    assert_eq!(group["name"], "Foxes");
    assert_eq!(group["colour"], "#123abc");
    // Not a colour (it would go into the pages' styles): refused, and nothing changes.
    let (status, _, body) = send(
        &class.router,
        form("name=Owls&colour=red%3Bbackground%3Aurl(x)"),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(String::from_utf8_lossy(&body).contains("#rrggbb"));
    let group = board(class.router.clone()).await;
    assert_eq!(group["name"], "Foxes");
    assert_eq!(group["colour"], "#123abc");
}
