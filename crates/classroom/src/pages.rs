//! The children's pages, rendered on the server: joining a group, and the group's page (the
//! task, the photo, what was read, the map, the robot). A little plain JavaScript
//! (`assets/group.js`) makes the page live; every picture and script is in the binary.

use std::sync::Arc;

use axum::Form;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Redirect, Response};
use hpl_core::Symbol;
use hpl_words::{Arg, Language};
use maud::{DOCTYPE, Markup, PreEscaped, html};
use serde::Deserialize;
use serde_json::json;

use crate::api::group_of;
use crate::app::AppState;
use crate::guard::{GROUP_COOKIE, cookie, cookie_value};
use crate::store::Group;
use crate::{codes, icons};

/// A message of the catalogue in `language`.
pub fn say(language: Language, id: &str) -> String {
    hpl_words::message(language, id, &[])
}

/// A message with variables.
pub fn say_with(language: Language, id: &str, args: &[(&str, Arg)]) -> String {
    hpl_words::message(language, id, args)
}

/// The frame of every page: no outside resource, the viewport of a phone.
pub fn layout(language: Language, title: &str, body: Markup, script: Option<&str>) -> Markup {
    html! {
        (DOCTYPE)
        html lang=(language.code()) {
            head {
                meta charset="utf-8";
                meta name="viewport" content="width=device-width, initial-scale=1";
                title { (title) }
                link rel="stylesheet" href="/assets/app.css";
                link rel="icon" href="data:,";
            }
            body {
                (body)
                @if let Some(script) = script {
                    script src=(format!("/assets/{script}")) {}
                }
            }
        }
    }
}

/// The embedded assets: (name, content type, bytes).
const ASSETS: [(&str, &str, &str); 3] = [
    ("app.css", "text/css", include_str!("../assets/app.css")),
    (
        "group.js",
        "text/javascript",
        include_str!("../assets/group.js"),
    ),
    (
        "teacher.js",
        "text/javascript",
        include_str!("../assets/teacher.js"),
    ),
];

/// `GET /assets/NAME`: a stylesheet or script of the binary (no other name reaches anything).
pub async fn asset(Path(name): Path<String>) -> Response {
    match ASSETS.iter().find(|(n, ..)| *n == name) {
        Some((_, kind, body)) => (
            [
                (header::CONTENT_TYPE, *kind),
                (header::CACHE_CONTROL, "no-cache"),
            ],
            *body,
        )
            .into_response(),
        None => not_found().await,
    }
}

/// Any other path.
pub async fn not_found() -> Response {
    crate::api::error(StatusCode::NOT_FOUND, "there is nothing here")
}

/// The teacher's page asked for without its token.
pub fn token_needed(state: &AppState) -> Markup {
    let language = state.class_language();
    layout(
        language,
        &say(language, "web-teacher-title"),
        html! { main { p.notice { (say(language, "web-token-needed")) } } },
        None,
    )
}

fn class_language(state: &AppState) -> Language {
    state.class_language()
}

fn join_page(language: Language, wrong: bool) -> Markup {
    layout(
        language,
        &say(language, "web-join-title"),
        html! {
            main.join {
                h1 { (say(language, "web-join-title")) }
                form method="post" action="/join" {
                    label for="code" { (say(language, "web-join-code")) }
                    input #code name="code" autocomplete="off" autocapitalize="characters"
                        inputmode="text" maxlength="12" required;
                    button.big type="submit" { (say(language, "web-join-button")) }
                }
                @if wrong { p.problem role="alert" { (say(language, "web-join-unknown")) } }
            }
        },
        None,
    )
}

/// `GET /`: the group's page when the phone has joined one, else the form to join.
pub async fn home(State(state): State<Arc<AppState>>, headers: HeaderMap) -> Response {
    if let Some(code) = cookie_value(&headers, GROUP_COOKIE)
        && let Ok(group) = group_of(&state, code).await
    {
        return group_page(&state, &group).into_response();
    }
    join_page(class_language(&state), false).into_response()
}

/// `GET /join`: the form to type a code.
pub async fn join_form(State(state): State<Arc<AppState>>) -> Response {
    join_page(class_language(&state), false).into_response()
}

/// The typed code.
#[derive(Debug, Deserialize)]
pub struct JoinForm {
    code: String,
}

/// `POST /join`: to the group's page, or the form again saying the code is unknown.
pub async fn join(State(state): State<Arc<AppState>>, Form(form): Form<JoinForm>) -> Response {
    match codes::normalise_code(&form.code) {
        Some(code) if group_of(&state, &code).await.is_ok() => {
            Redirect::to(&format!("/g/{code}")).into_response()
        }
        _ => (
            StatusCode::NOT_FOUND,
            join_page(class_language(&state), true),
        )
            .into_response(),
    }
}

/// `GET /g/CODE` (the QR code's link): the group's page, remembered by the phone.
pub async fn group_by_link(
    State(state): State<Arc<AppState>>,
    Path(code): Path<String>,
) -> Response {
    match group_of(&state, &code).await {
        Ok(group) => (
            [(header::SET_COOKIE, cookie(GROUP_COOKIE, &group.code))],
            group_page(&state, &group),
        )
            .into_response(),
        Err(_) => (
            StatusCode::NOT_FOUND,
            join_page(class_language(&state), true),
        )
            .into_response(),
    }
}

/// The words the page's script shows, in the group's language.
const SCRIPT_WORDS: &[&str] = &[
    "web-uploading",
    "web-reading",
    "web-retrying",
    "web-upload-failed",
    "web-too-large",
    "web-not-photo",
    "web-no-arrows",
    "web-sideways",
    "web-busy-table",
    "web-cards-touch",
    "web-card-without-arrow",
    "web-card-not-found",
    "web-unsure",
    "web-ignored",
    "web-choose-title",
    "web-not-an-arrow",
    "web-cancel",
    "web-stopped",
    "web-failed",
    "web-robot-offline",
    "web-no-robot",
    "web-robot-busy",
    "web-next-task",
    "web-check-first",
    "web-all-tasks-done",
    "web-another-photo",
    "web-tap-to-change",
];

/// A camera, drawn (no emoji font is needed).
fn camera() -> Markup {
    PreEscaped(
        r##"<svg class="icon" viewBox="0 0 24 24" aria-hidden="true"><path d="M4 7h3l2-3h6l2 3h3a1 1 0 0 1 1 1v11a1 1 0 0 1-1 1H4a1 1 0 0 1-1-1V8a1 1 0 0 1 1-1z" fill="none" stroke="currentColor" stroke-width="2" stroke-linejoin="round"/><circle cx="12" cy="13" r="4" fill="none" stroke="currentColor" stroke-width="2"/></svg>"##
            .to_owned(),
    )
}

/// The group's page: the task, the photo button, what was read, the map, the robot.
pub fn group_page(state: &AppState, group: &Group) -> Markup {
    let language = state.language_of(group);
    let task = state.task(&group.task);
    let title = hpl_words::task_title(language, &task.id).unwrap_or_else(|| task.title.clone());
    let text = hpl_words::task_text(language, &task.id).unwrap_or_else(|| task.text.clone());
    let start = hpl_words::place_name(language, &task.map, &task.from);
    let goal = hpl_words::place_name(language, &task.map, &task.to);
    let mut words = serde_json::Map::new();
    for id in SCRIPT_WORDS {
        words.insert((*id).to_owned(), json!(say(language, id)));
    }
    for step in [1usize, 2, 3] {
        words.insert(
            format!("web-stars-{step}"),
            json!(say_with(
                language,
                "web-stars",
                &[("stars", Arg::from(step))]
            )),
        );
    }
    let arrow_names: serde_json::Map<String, serde_json::Value> = Symbol::ALL
        .iter()
        .map(|s| {
            (
                s.id().to_owned(),
                json!(hpl_words::arrow_name(language, *s)),
            )
        })
        .collect();
    let capacity = hpl_core::RobotProfile::default().energy_rule().capacity;
    // Where the start and the goal are on the map picture (cm from its bottom-left).
    let places = task.load_map().ok().map(|map| {
        let at = |name: &str| map.location(name).map(|l| [l.x, l.y]);
        json!({"size_cm": map.size_cm, "start": at(&task.from), "goal": at(&task.to)})
    });
    let setup = json!({
        "code": group.code,
        "task": task.id,
        "words": words,
        "arrows": icons::all(),
        "arrow_names": arrow_names,
        "step_words": say_with(language, "web-running-step", &[("step", Arg::Text("{step}".into())), ("steps", Arg::Text("{steps}".into()))]),
        "capacity": capacity,
        "budget": task.budget,
        "map": places,
    });
    // `</` cannot end the script element early inside JSON text.
    let setup = setup.to_string().replace("</", "<\\/");
    let budget_share = task
        .budget
        .map(|b| (f64::from(b) / f64::from(capacity.max(1))).clamp(0.0, 1.0));
    layout(
        language,
        &say_with(
            language,
            "web-group-heading",
            &[("name", Arg::Text(group.name.clone()))],
        ),
        html! {
            header.group style=(format!("--group: {}", group.colour)) {
                span.badge {}
                h1 { (say_with(language, "web-group-heading", &[("name", Arg::Text(group.name.clone()))])) }
            }
            main.group {
                section #task {
                    h2 { (say(language, "web-task-heading")) ": " (title) }
                    p.story { (text) }
                    p.places {
                        span.start { (say_with(language, "web-task-start", &[("place", Arg::Text(start))])) }
                        " · "
                        span.goal { (say_with(language, "web-task-goal", &[("place", Arg::Text(goal))])) }
                    }
                    @if let Some(share) = budget_share {
                        div.energy-label { (say(language, "web-task-energy")) }
                        div.energy.bar role="img" aria-label=(say(language, "web-task-energy")) {
                            div.fill style=(format!("width: {:.0}%", share * 100.0)) {}
                        }
                    }
                    div #map.map {
                        img #map-picture src=(format!("/maps/{}.png", task.id)) alt=(title);
                        svg #map-path viewBox="0 0 100 100" preserveAspectRatio="none" {}
                    }
                }
                section #photo {
                    label.big.camera for="photo-input" { (camera()) (say(language, "web-take-photo")) }
                    input #photo-input type="file" accept="image/*" capture="environment" hidden;
                    progress #upload-progress max="100" value="0" hidden {}
                    p #photo-status.status role="status" {}
                }
                section #reading hidden {
                    h2 { (say(language, "web-read-heading")) }
                    div #overlay.overlay {
                        img #photo-picture alt="";
                        svg #photo-boxes {}
                    }
                    p #reading-note.note {}
                    ol #strip.strip {}
                    div.actions {
                        button #try-map.big type="button" { (say(language, "web-try-map")) }
                        button #run-robot.big.go type="button" { (say(language, "web-run-robot")) }
                    }
                    div #energy-now.energy.bar hidden role="img" aria-label=(say(language, "web-energy")) { div.fill {} }
                    p #run-status.status role="status" {}
                    div #verdict.verdict hidden {}
                }
                dialog #chooser {
                    h2 { (say(language, "web-choose-title")) }
                    div.choices {
                        @for symbol in Symbol::ALL {
                            button.choice type="button" data-symbol=(symbol.id())
                                aria-label=(hpl_words::arrow_name(language, symbol)) {
                                (icons::arrow(symbol))
                                span { (hpl_words::arrow_name(language, symbol)) }
                            }
                        }
                        button.choice.not-arrow type="button" data-symbol="" { (say(language, "web-not-an-arrow")) }
                    }
                    button #chooser-cancel type="button" { (say(language, "web-cancel")) }
                }
                div.stopbar {
                    button #stop.stop type="button" { (say(language, "web-stop")) }
                }
                script #setup type="application/json" { (PreEscaped(setup)) }
            }
        },
        Some("group.js"),
    )
}
