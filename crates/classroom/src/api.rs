//! The group's JSON endpoints (the contract scripts and the page rely on), and the pictures
//! they refer to.
//!
//! Every path holds the group's join code: knowing it is what lets a phone see and drive the
//! group's attempts and robot, and an attempt of another group answers 404 as if it did not
//! exist. Errors are `{"error": "…"}` with a status that says what kind.

use std::convert::Infallible;
use std::sync::Arc;
use std::time::Duration;

use axum::Json;
use axum::body::Bytes;
use axum::extract::multipart::{Multipart, MultipartRejection};
use axum::extract::{Path, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::sse::{Event as SseEvent, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use futures_util::stream::Stream;
use hpl_core::{Program, Symbol};
use hpl_reader::{ReadError, Reading};
use serde::Deserialize;
use serde_json::{Value, json};

use crate::app::AppState;
use crate::codes;
use crate::fleet::{FleetError, RunRequest};
use crate::store::{Attempt, Correction, Group, NewAttempt};

/// A JSON error answer.
pub fn error(status: StatusCode, message: impl Into<String>) -> Response {
    (status, Json(json!({"error": message.into()}))).into_response()
}

/// An upload's error: `{"error", "kind"}`, `kind` telling the page which words to show
/// (`busy`, `too_large`, `interrupted`, `no_photo`, `not_photo`, `unreadable`, `no_arrows`,
/// `sideways`, `queue_full`).
pub fn upload_error(status: StatusCode, kind: &str, message: impl Into<String>) -> Response {
    (status, Json(json!({"error": message.into(), "kind": kind}))).into_response()
}

/// What a handler answers when something fails: already a response.
pub type Answer = Result<Response, Response>;

fn internal(e: impl std::fmt::Display) -> Response {
    eprintln!("hpl serve: {e}");
    error(
        StatusCode::INTERNAL_SERVER_ERROR,
        format!("the server failed: {e}"),
    )
}

/// Runs a store call on a blocking thread.
pub async fn blocking<T: Send + 'static>(
    state: &Arc<AppState>,
    f: impl FnOnce(&AppState) -> Result<T, crate::store::StoreError> + Send + 'static,
) -> Result<T, Response> {
    let state = Arc::clone(state);
    match tokio::task::spawn_blocking(move || f(&state)).await {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(e)) => Err(internal(e)),
        Err(e) => Err(internal(e)),
    }
}

/// The group of `code` in the class being taught, or 404.
pub async fn group_of(state: &Arc<AppState>, code: &str) -> Result<Group, Response> {
    let unknown = || {
        error(
            StatusCode::NOT_FOUND,
            format!("no group has the code {code}"),
        )
    };
    let Some(code) = codes::normalise_code(code) else {
        return Err(unknown());
    };
    let class = state.class().id;
    match blocking(state, move |s| s.store.group_by_code(&code)).await? {
        Some(group) if group.class_id == class => Ok(group),
        _ => Err(unknown()),
    }
}

/// The attempt `id` of `group`, or 404.
async fn attempt_of(state: &Arc<AppState>, group: &Group, id: i64) -> Result<Attempt, Response> {
    match blocking(state, move |s| s.store.attempt(id)).await? {
        Some(a) if a.group_id == group.id => Ok(a),
        _ => Err(error(
            StatusCode::NOT_FOUND,
            format!("group {} has no attempt {id}", group.name),
        )),
    }
}

/// The photo formats read, by their first bytes.
fn photo_format(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("jpeg")
    } else if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("png")
    } else {
        None
    }
}

/// Takes the group's one upload place; `None` while another upload of the group is read.
struct Uploading {
    state: Arc<AppState>,
    group: i64,
}

impl Uploading {
    fn take(state: &Arc<AppState>, group: i64) -> Option<Uploading> {
        crate::lock(&state.uploading)
            .insert(group)
            .then(|| Uploading {
                state: Arc::clone(state),
                group,
            })
    }
}

impl Drop for Uploading {
    fn drop(&mut self) {
        crate::lock(&self.state.uploading).remove(&self.group);
    }
}

/// The upload's field `photo`, or the answer to send.
async fn photo_field(multipart: Result<Multipart, MultipartRejection>) -> Result<Bytes, Response> {
    let mut multipart = multipart.map_err(|e| {
        upload_error(
            StatusCode::BAD_REQUEST,
            "no_photo",
            format!("the upload is not a form with a photo: {e}"),
        )
    })?;
    let broken = |e: axum::extract::multipart::MultipartError| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            upload_error(
                StatusCode::PAYLOAD_TOO_LARGE,
                "too_large",
                format!(
                    "the photo is larger than {} MB",
                    crate::app::UPLOAD_LIMIT / (1024 * 1024)
                ),
            )
        } else {
            upload_error(
                StatusCode::BAD_REQUEST,
                "interrupted",
                "the photo did not arrive whole: send it again",
            )
        }
    };
    loop {
        match multipart.next_field().await.map_err(broken)? {
            None => {
                return Err(upload_error(
                    StatusCode::BAD_REQUEST,
                    "no_photo",
                    "the upload has no field `photo`",
                ));
            }
            Some(field) if field.name() == Some("photo") => {
                return field.bytes().await.map_err(broken);
            }
            Some(_) => {}
        }
    }
}

/// What is kept of a reading besides `hpl read --json`: the photo's size.
fn stored_reading(report: &hpl_app::ReadReport<'_>, reading: &Reading) -> Value {
    let mut value = report.to_json();
    value["size"] = json!([reading.photo.original_width, reading.photo.original_height]);
    value
}

/// The picture of the photo the page shows under the boxes: the working copy as JPEG.
fn view_jpeg(reading: &Reading) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    let encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 85);
    match reading.photo.rgb.write_with_encoder(encoder) {
        Ok(()) => out.into_inner(),
        Err(_) => Vec::new(),
    }
}

fn mask_png(mask: &image::GrayImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    match mask.write_to(&mut out, image::ImageFormat::Png) {
        Ok(()) => out.into_inner(),
        Err(_) => Vec::new(),
    }
}

/// `POST /api/groups/CODE/photos`: reads the photo (multipart field `photo`) into a new
/// attempt. 200 with the reading and `"attempt"`; 404 unknown code; 409 another upload of the
/// group is being read; 413 over 20 MB; 415 not a JPEG or PNG; 400 an interrupted upload, a
/// photo that does not decode, holds no arrows or is sideways with nothing telling which way;
/// 503 with `Retry-After` when the reading queue is full.
pub async fn upload_photo(
    State(state): State<Arc<AppState>>,
    Path(code): Path<String>,
    multipart: Result<Multipart, MultipartRejection>,
) -> Answer {
    let group = group_of(&state, &code).await?;
    let Some(_uploading) = Uploading::take(&state, group.id) else {
        return Err(upload_error(
            StatusCode::CONFLICT,
            "busy",
            "another photo of this group is being read: wait for it",
        ));
    };
    let bytes = photo_field(multipart).await?;
    if bytes.is_empty() {
        return Err(upload_error(
            StatusCode::BAD_REQUEST,
            "interrupted",
            "the photo is empty: send it again",
        ));
    }
    let Some(format) = photo_format(&bytes) else {
        return Err(upload_error(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "not_photo",
            "this file is not a photo: send a JPEG or PNG photo of the arrows",
        ));
    };
    let place = state.queue.enter().map_err(|e| {
        let mut response =
            upload_error(StatusCode::SERVICE_UNAVAILABLE, "queue_full", e.to_string());
        response
            .headers_mut()
            .insert(header::RETRY_AFTER, HeaderValue::from_static("2"));
        response
    })?;
    let bytes = Arc::new(bytes.to_vec());
    let reading = match place
        .read(Arc::clone(&state.reader), Arc::clone(&bytes), None)
        .await
    {
        Ok(reading) => reading,
        Err(ReadError::NoArrows(_)) => {
            return Err(upload_error(
                StatusCode::BAD_REQUEST,
                "no_arrows",
                "no arrows found in the photo: is the whole drawing in it?",
            ));
        }
        Err(ReadError::Sideways) => {
            return Err(upload_error(
                StatusCode::BAD_REQUEST,
                "sideways",
                "the photo is sideways: take it again with the arrows pointing up",
            ));
        }
        Err(e) => {
            return Err(upload_error(
                StatusCode::BAD_REQUEST,
                "unreadable",
                e.to_string(),
            ));
        }
    };
    let hash = crate::store::content_hash(&bytes);
    let report = hpl_app::ReadReport::new(format!("{hash}.{format}"), &reading);
    let stored = stored_reading(&report, &reading).to_string();
    let program = report.program.join(" ");
    let glyphs = reading
        .symbols
        .iter()
        .map(|s| (s.class.id(), s.confidence, mask_png(&s.mask)))
        .collect();
    let view = view_jpeg(&reading);
    let task = group.task.clone();
    let group_id = group.id;
    let attempt = blocking(&state, move |s| {
        let attempt = s.store.add_attempt(&NewAttempt {
            group_id,
            task: &task,
            photo: &bytes,
            format,
            reading: &stored,
            program: &program,
            glyphs,
        })?;
        s.store.save_view(&attempt.photo, &view)?;
        Ok(attempt)
    })
    .await?;
    state.events.send(crate::events::Event::Read {
        group: group.id,
        attempt: attempt.id,
    });
    // The reading as `hpl read --json` prints it, and the attempt's id.
    let mut answer = report.to_json();
    answer["attempt"] = json!(attempt.id);
    Ok(Json(answer).into_response())
}

/// The program of an attempt after its corrections (ids, space-separated).
fn program_of(attempt: &Attempt) -> Result<Program, Response> {
    Program::parse(&attempt.program).map_err(internal)
}

/// An attempt as the page and scripts read it. Positions count from 1, as in the reading's
/// `unsure` (the store counts from 0).
fn attempt_json(attempt: &Attempt, corrections: &[Correction], code: &str) -> Value {
    let reading: Value = serde_json::from_str(&attempt.reading).unwrap_or(Value::Null);
    let program: Vec<&str> = attempt.program.split_whitespace().collect();
    let corrections: Vec<Value> = corrections
        .iter()
        .map(|c| {
            json!({
                "position": c.position + 1,
                "read_as": c.read_as,
                "corrected_to": c.corrected_to,
            })
        })
        .collect();
    let mut value = json!({
        "attempt": attempt.id,
        "state": attempt.state,
        "task": attempt.task,
        "program": program,
        "reading": reading,
        "corrections": corrections,
        "photo": format!("/api/groups/{code}/attempts/{}/photo", attempt.id),
        "created": attempt.created,
    });
    if let Some(result) = attempt
        .result
        .as_deref()
        .and_then(|r| serde_json::from_str::<Value>(r).ok())
    {
        value["verdict"] = result["verdict"].clone();
        value["task_check"] = result["task"].clone();
        if let Some(robot) = result.get("robot") {
            value["robot"] = robot.clone();
        }
    }
    value
}

/// `GET /api/groups/CODE/attempts/ID`: the attempt with its `state` (`read`, `running`,
/// `done`, `stopped`, `failed`), the program after corrections, the reading, and when done
/// `verdict` (as `hpl sim --json` gives it) and `task_check` (as `hpl tasks check --json`).
pub async fn attempt(
    State(state): State<Arc<AppState>>,
    Path((code, id)): Path<(String, i64)>,
) -> Answer {
    let group = group_of(&state, &code).await?;
    let attempt = attempt_of(&state, &group, id).await?;
    let corrections = blocking(&state, move |s| s.store.corrections(id)).await?;
    Ok(Json(attempt_json(&attempt, &corrections, &group.code)).into_response())
}

/// `GET /api/groups/CODE`: the group, its task, its robot and its latest attempt.
pub async fn group(State(state): State<Arc<AppState>>, Path(code): Path<String>) -> Answer {
    let group = group_of(&state, &code).await?;
    let group_id = group.id;
    let attempts = blocking(&state, move |s| s.store.attempts(group_id)).await?;
    let robot = group.robot.as_deref().and_then(|k| state.fleet.status(k));
    Ok(Json(json!({
        "name": group.name,
        "colour": group.colour,
        "code": group.code,
        "task": group.task,
        "language": state.language_of(&group).code(),
        "robot": robot,
        "attempts": attempts.len(),
        "last_attempt": attempts.last().map(|a| a.id),
    }))
    .into_response())
}

/// A child's correction: the symbol at `position` (counting from 1, as `unsure` does) is
/// `symbol`, or not an arrow (`null`).
#[derive(Debug, Deserialize)]
pub struct CorrectionRequest {
    /// The position in the reading, from 1.
    pub position: usize,
    /// The symbol's id, or `null` for "not an arrow".
    pub symbol: Option<String>,
}

/// `POST /api/groups/CODE/attempts/ID/corrections` with `{"position", "symbol"}`: keeps the
/// correction and answers the attempt with its new program. 400 for a position or symbol that
/// does not exist, 409 while the attempt runs.
pub async fn correct(
    State(state): State<Arc<AppState>>,
    Path((code, id)): Path<(String, i64)>,
    body: Result<Json<CorrectionRequest>, axum::extract::rejection::JsonRejection>,
) -> Answer {
    let group = group_of(&state, &code).await?;
    let attempt = attempt_of(&state, &group, id).await?;
    let Json(request) = body.map_err(|e| error(StatusCode::BAD_REQUEST, e.body_text()))?;
    if attempt.state == "running" {
        return Err(error(
            StatusCode::CONFLICT,
            "the robot is running this program: stop it first",
        ));
    }
    let reading: Value = serde_json::from_str(&attempt.reading).map_err(internal)?;
    let read: Vec<String> = reading["program"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_str().map(str::to_owned))
                .collect()
        })
        .unwrap_or_default();
    let Some(read_as) = request
        .position
        .checked_sub(1)
        .and_then(|i| read.get(i))
        .cloned()
    else {
        return Err(error(
            StatusCode::BAD_REQUEST,
            format!(
                "there is no symbol at position {} (positions count from 1; the photo has {})",
                request.position,
                read.len()
            ),
        ));
    };
    if let Some(symbol) = &request.symbol
        && symbol.parse::<Symbol>().is_err()
    {
        return Err(error(
            StatusCode::BAD_REQUEST,
            format!("unknown symbol `{symbol}`"),
        ));
    }
    let correction = Correction {
        position: request.position as i64 - 1,
        read_as,
        corrected_to: request.symbol.clone(),
    };
    let (attempt, corrections) = blocking(&state, move |s| {
        let mut latest = s.store.corrections(id)?;
        latest.retain(|c| c.position != correction.position);
        latest.push(correction.clone());
        let program: Vec<String> = read
            .iter()
            .enumerate()
            .filter_map(
                |(i, symbol)| match latest.iter().find(|c| c.position == i as i64) {
                    Some(c) => c.corrected_to.clone(),
                    None => Some(symbol.clone()),
                },
            )
            .collect();
        s.store.correct(id, &correction, &program.join(" "))?;
        let attempt = s.store.attempt(id)?;
        Ok((attempt, s.store.corrections(id)?))
    })
    .await?;
    let attempt = attempt.ok_or_else(|| internal("the attempt vanished"))?;
    Ok(Json(attempt_json(&attempt, &corrections, &group.code)).into_response())
}

/// `GET /api/groups/CODE/attempts/ID/photo`: the photo as the page shows it (the reader's
/// working copy, JPEG).
pub async fn photo(
    State(state): State<Arc<AppState>>,
    Path((code, id)): Path<(String, i64)>,
) -> Answer {
    let group = group_of(&state, &code).await?;
    let attempt = attempt_of(&state, &group, id).await?;
    let path = state.store.view_path(&attempt.photo);
    let bytes = tokio::fs::read(&path)
        .await
        .map_err(|_| error(StatusCode::NOT_FOUND, "this attempt's picture is gone"))?;
    Ok(([(header::CONTENT_TYPE, "image/jpeg")], bytes).into_response())
}

/// `GET /api/groups/CODE/attempts/ID/preview`: the program on the task's map in the
/// simulator, for "try it on the map": `verdict` (as `hpl sim --json`), `task_check`, and the
/// path to draw: `trace` (`[x, y, heading°, energy left]` in cm from the map's bottom-left)
/// with `step_ends` (the trace index where each step ends), and the map's `size_cm` and the
/// battery's `capacity`.
pub async fn preview(
    State(state): State<Arc<AppState>>,
    Path((code, id)): Path<(String, i64)>,
) -> Answer {
    let group = group_of(&state, &code).await?;
    let attempt = attempt_of(&state, &group, id).await?;
    let program = program_of(&attempt)?;
    let task = state.task(&attempt.task).clone();
    let language = state.language_of(&group);
    let profile = hpl_core::RobotProfile::default();
    let value =
        tokio::task::spawn_blocking(move || preview_json(&task, &program, &profile, language))
            .await
            .map_err(internal)?
            .map_err(|e| error(StatusCode::BAD_REQUEST, e))?;
    Ok(Json(value).into_response())
}

fn preview_json(
    task: &hpl_playground::tasks::Task,
    program: &Program,
    profile: &hpl_core::RobotProfile,
    language: hpl_words::Language,
) -> Result<Value, String> {
    let rule = profile.energy_rule();
    let report =
        hpl_app::check_task(task, program, profile, &rule, language).map_err(|e| e.to_string())?;
    let start = task.start(&report.map).map_err(|e| e.to_string())?;
    let sim = hpl_app::simulate(
        program,
        profile,
        &rule,
        &hpl_app::SimRequest {
            map: &report.map,
            from: start,
            to: Some(&task.to),
            language,
        },
    )
    .map_err(|e| e.to_string())?;
    let trace: Vec<[f64; 4]> = sim
        .result
        .trajectory
        .iter()
        .map(|t| {
            [
                t.pose.x,
                t.pose.y,
                t.pose.theta_deg(),
                f64::from(t.energy_left),
            ]
        })
        .collect();
    // A step ends at the first trace point after the previous step's end that has its pose.
    let mut step_ends = Vec::new();
    let mut from = 0;
    for step in &sim.result.steps {
        let end = sim.result.trajectory[from..]
            .iter()
            .position(|t| {
                (t.pose.x - step.pose.x).abs() < 1e-6 && (t.pose.y - step.pose.y).abs() < 1e-6
            })
            .map_or(trace.len().saturating_sub(1), |i| from + i);
        step_ends.push(end);
        from = end;
    }
    Ok(json!({
        "verdict": &sim,
        "task_check": report.json(),
        "trace": trace,
        "step_ends": step_ends,
        "size_cm": report.map.size_cm,
        "capacity": rule.capacity,
    }))
}

/// `POST /api/groups/CODE/attempts/ID/run`: runs the attempt's program on the group's own
/// robot: 202, then follow `GET …/attempts/ID` or the group's events. 409 when the group has
/// no robot, its robot is offline or busy, or the attempt runs already.
pub async fn run(
    State(state): State<Arc<AppState>>,
    Path((code, id)): Path<(String, i64)>,
) -> Answer {
    let group = group_of(&state, &code).await?;
    let attempt = attempt_of(&state, &group, id).await?;
    let Some(robot) = group.robot.clone() else {
        return Err(run_error("no_robot", "this group has no robot yet"));
    };
    let program = program_of(&attempt)?;
    if program.is_empty() {
        return Err(error(StatusCode::BAD_REQUEST, "the program has no arrows"));
    }
    let request = RunRequest {
        attempt: attempt.id,
        group: group.id,
        program,
        task: state.task(&attempt.task).clone(),
        language: state.language_of(&group),
    };
    let fleet_state = Arc::clone(&state);
    let started = tokio::task::spawn_blocking(move || fleet_state.fleet.run(&robot, request))
        .await
        .map_err(internal)?;
    match started {
        Ok(()) => Ok((
            StatusCode::ACCEPTED,
            Json(json!({"attempt": attempt.id, "state": "running"})),
        )
            .into_response()),
        Err(e @ FleetError::Busy) => Err(run_error("busy", e.to_string())),
        Err(e @ (FleetError::Offline | FleetError::Unknown(_))) => {
            Err(run_error("offline", e.to_string()))
        }
    }
}

/// A run that cannot start: 409 `{"error", "kind"}`, `kind` one of `no_robot`, `busy`,
/// `offline`.
fn run_error(kind: &str, message: impl Into<String>) -> Response {
    (
        StatusCode::CONFLICT,
        Json(json!({"error": message.into(), "kind": kind})),
    )
        .into_response()
}

/// `POST /api/groups/CODE/stop`: stops the group's robot at once. `{"stopped": true}` when
/// it was running.
pub async fn stop(State(state): State<Arc<AppState>>, Path(code): Path<String>) -> Answer {
    let group = group_of(&state, &code).await?;
    let stopped = group
        .robot
        .as_deref()
        .is_some_and(|robot| state.fleet.stop(robot));
    Ok(Json(json!({"stopped": stopped})).into_response())
}

/// `POST /api/groups/CODE/next-task`: moves the group to the next task once its latest run
/// passed the current one. 409 otherwise.
pub async fn next_task(State(state): State<Arc<AppState>>, Path(code): Path<String>) -> Answer {
    let group = group_of(&state, &code).await?;
    let group_id = group.id;
    let attempts = blocking(&state, move |s| s.store.attempts(group_id)).await?;
    let passed = attempts
        .iter()
        .any(|a| a.task == group.task && a.passed == Some(true));
    if !passed {
        return Err(error(
            StatusCode::CONFLICT,
            "the current task is not passed yet",
        ));
    }
    let Some(next) = state.next_task(&group.task).map(|t| t.id.clone()) else {
        return Ok(Json(json!({"task": null})).into_response());
    };
    let task = next.clone();
    blocking(&state, move |s| s.store.set_task(group_id, &task)).await?;
    state.events.send(crate::events::Event::Class {
        group: Some(group_id),
    });
    Ok(Json(json!({"task": next})).into_response())
}

/// `GET /api/groups/CODE/events`: the group's events as Server-Sent Events (JSON data).
pub async fn group_events(
    State(state): State<Arc<AppState>>,
    Path(code): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<SseEvent, Infallible>>>, Response> {
    let group = group_of(&state, &code).await?;
    Ok(events_stream(&state, Some(group.id)))
}

/// The class's events as SSE: those of one group (with the class's), or all.
pub fn events_stream(
    state: &AppState,
    group: Option<i64>,
) -> Sse<impl Stream<Item = Result<SseEvent, Infallible>> + use<>> {
    let receiver = state.events.subscribe();
    let mut closing = state.closing.subscribe();
    let closed = async move {
        let _ = closing.wait_for(|&c| c).await;
    };
    let stream = futures_util::stream::unfold(receiver, move |mut receiver| async move {
        loop {
            match receiver.recv().await {
                Ok(event) => {
                    let wanted = match group {
                        None => true,
                        Some(g) => event.group().is_none_or(|e| e == g),
                    };
                    if wanted {
                        let data = serde_json::to_string(&event).unwrap_or_default();
                        return Some((Ok(SseEvent::default().data(data)), receiver));
                    }
                }
                // A page that fell behind reloads its state.
                Err(tokio::sync::broadcast::error::RecvError::Lagged(_)) => {
                    return Some((
                        Ok(SseEvent::default().data(r#"{"event":"reload"}"#)),
                        receiver,
                    ));
                }
                Err(tokio::sync::broadcast::error::RecvError::Closed) => return None,
            }
        }
    });
    let stream = futures_util::StreamExt::take_until(stream, closed);
    Sse::new(stream).keep_alive(KeepAlive::new().interval(Duration::from_secs(15)))
}

/// `GET /maps/TASK`: the task's map with its places named in the class's language and the
/// start marked (PNG, made once per task and language).
pub async fn task_map(State(state): State<Arc<AppState>>, Path(task): Path<String>) -> Answer {
    let task_id = task.trim_end_matches(".png").to_owned();
    let Some(task) = state.tasks.iter().find(|t| t.id == task_id).cloned() else {
        return Err(error(StatusCode::NOT_FOUND, format!("no task {task_id}")));
    };
    let language = state.class_language();
    let key = format!("{}/{}", task.id, language.code());
    if let Some(png) = crate::lock(&state.map_pictures).get(&key).cloned() {
        return Ok(png_response(png));
    }
    let png = tokio::task::spawn_blocking(move || -> Result<Vec<u8>, String> {
        let map = task.load_map().map_err(|e| e.to_string())?;
        let start = task.start(&map).map_err(|e| e.to_string())?;
        let legend = hpl_words::run_legend(language, &map);
        hpl_playground::render::preview_png(&map, &[start], &legend.places)
            .map_err(|e| e.to_string())
    })
    .await
    .map_err(internal)?
    .map_err(internal)?;
    let png = Arc::new(png);
    crate::lock(&state.map_pictures).insert(key, Arc::clone(&png));
    Ok(png_response(png))
}

fn png_response(png: Arc<Vec<u8>>) -> Response {
    (
        [
            (header::CONTENT_TYPE, "image/png"),
            (header::CACHE_CONTROL, "max-age=3600"),
        ],
        (*png).clone(),
    )
        .into_response()
}
