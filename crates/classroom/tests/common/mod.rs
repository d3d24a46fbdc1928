//! What the classroom's test files share: requests of the contract in-process, the example
//! photo, and a class whose groups are paired with playground robots.

// Each test file uses its own part of this module.
#![allow(dead_code)]

use std::path::Path;

use axum::Router;
use axum::body::Body;
use axum::http::{HeaderMap, Request, StatusCode, header};
use hpl_classroom::store::Group;
use hpl_classroom::{App, RobotKind, RobotSpec};
use hpl_core::RobotProfile;
use hpl_robot::{NodeAddress, RobotAddress};
use http_body_util::BodyExt;
use serde_json::Value;
use tower::ServiceExt;

/// The multipart boundary of the uploads.
pub const BOUNDARY: &str = "hplboundary7d3a";

/// A file of `examples/`.
pub fn example(name: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A multipart body with one file field.
pub fn multipart(field: &str, bytes: &[u8]) -> Vec<u8> {
    let mut body = format!(
        "--{BOUNDARY}\r\nContent-Disposition: form-data; name=\"{field}\"; filename=\"IMG_1234.jpg\"\r\nContent-Type: image/jpeg\r\n\r\n"
    )
    .into_bytes();
    body.extend_from_slice(bytes);
    body.extend_from_slice(format!("\r\n--{BOUNDARY}--\r\n").as_bytes());
    body
}

/// `POST /api/groups/CODE/photos` with `body`.
pub fn upload_request(code: &str, body: Vec<u8>) -> Request<Body> {
    Request::post(format!("/api/groups/{code}/photos"))
        .header(
            header::CONTENT_TYPE,
            format!("multipart/form-data; boundary={BOUNDARY}"),
        )
        .header(header::CONTENT_LENGTH, body.len())
        .body(Body::from(body))
        .unwrap()
}

/// A GET.
pub fn get(path: &str) -> Request<Body> {
    Request::get(path).body(Body::empty()).unwrap()
}

/// A POST, with a JSON body when given.
pub fn post(path: &str, body: Option<Value>) -> Request<Body> {
    let builder = Request::post(path);
    match body {
        Some(v) => builder
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(v.to_string()))
            .unwrap(),
        None => builder.body(Body::empty()).unwrap(),
    }
}

/// The router's answer: status, headers, body.
pub async fn send(router: &Router, request: Request<Body>) -> (StatusCode, HeaderMap, Vec<u8>) {
    let response = router.clone().oneshot(request).await.unwrap();
    let status = response.status();
    let headers = response.headers().clone();
    let body = response
        .into_body()
        .collect()
        .await
        .unwrap()
        .to_bytes()
        .to_vec();
    (status, headers, body)
}

/// The router's JSON answer (panics when it is not JSON).
pub async fn json_of(router: &Router, request: Request<Body>) -> (StatusCode, Value) {
    let (status, _, body) = send(router, request).await;
    let value = serde_json::from_slice(&body).unwrap_or_else(|e| {
        panic!(
            "{status}: not JSON ({e}): {}",
            String::from_utf8_lossy(&body)
        )
    });
    (status, value)
}

/// The playground robot `node` behind `link`, with the default profile.
pub fn thymio(link: &RobotAddress, node: u16) -> RobotSpec {
    let address = NodeAddress {
        link: link.clone(),
        node: Some(node),
    };
    RobotSpec {
        key: address.to_string(),
        label: format!("Thymio {node}"),
        kind: RobotKind::Thymio {
            address,
            profile: Box::new(RobotProfile::default()),
        },
    }
}

/// Adds `n` groups to the app's class on the first task, group i paired with node i + 1
/// behind `link`, and waits until every robot answers.
pub fn groups_on_robots(app: &App, link: &RobotAddress, n: usize) -> Vec<Group> {
    let state = app.state();
    let class = state.class();
    let groups = (0..n)
        .map(|i| {
            let group = hpl_classroom::app::add_group(
                &state.store,
                &class,
                i,
                "first-steps",
                hpl_words::Language::En,
            )
            .unwrap();
            let key = format!("{link}#{}", i + 1);
            state.store.pair(group.id, Some(&key)).unwrap();
            group
        })
        .collect();
    let start = std::time::Instant::now();
    while !state.fleet.statuses().iter().all(|r| r.online) {
        assert!(
            start.elapsed() < std::time::Duration::from_secs(15),
            "robots do not answer: {:?}",
            state.fleet.statuses()
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    groups
}
