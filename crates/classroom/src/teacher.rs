//! The teacher's pages and endpoints, all behind the token: the live board of every group,
//! the robots and their pairings, tasks for one or all groups, STOP ALL, the class's
//! progress (a chart per task, a table, and CSV), the join sheet of QR codes, and deleting the class.

use std::sync::Arc;

use axum::extract::{Path, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Redirect, Response};
use axum::routing::{get, post};
use axum::{Form, Json, Router};
use hpl_core::Program;
use hpl_words::{Arg, Language};
use maud::{Markup, PreEscaped, html};
use serde::Deserialize;
use serde_json::{Value, json};

use crate::api::{Answer, blocking, error, events_stream};
use crate::app::{AppState, COLOURS, add_group};
use crate::chart;
use crate::events::Event;
use crate::guard::{TEACHER_COOKIE, Teacher, cookie};
use crate::pages::{layout, say, say_with};
use crate::store::{Attempt, Group};

/// The teacher's routes.
pub fn routes() -> Router<Arc<AppState>> {
    Router::new()
        .route("/teacher", get(board_page))
        .route("/teacher/groups", post(add_group_form))
        .route("/teacher/groups/{id}", post(update_group))
        .route("/teacher/assign-all", post(assign_all))
        .route("/teacher/language", post(set_language))
        .route("/teacher/delete-class", post(delete_class))
        .route("/teacher/join-sheet", get(join_sheet))
        .route("/teacher/progress", get(progress_page))
        .route("/teacher/progress.csv", get(progress_csv))
        .route("/teacher/attempts.csv", get(attempts_csv))
        .route("/teacher/print/{what}", get(print_pdf))
        .route("/api/teacher/board", get(board_json))
        .route("/api/teacher/stop-all", post(stop_all))
        .route("/api/teacher/events", get(teacher_events))
        .route("/api/teacher/robots/{key}/identify", post(identify))
        .route("/api/teacher/groups/{id}/robot", post(pair_json))
}

/// One row of the board.
struct Row {
    group: Group,
    attempts: Vec<Attempt>,
}

impl Row {
    fn last(&self) -> Option<&Attempt> {
        self.attempts.last()
    }

    /// The least energy of a passing run of the current task, and the task's best.
    fn energy(&self) -> Option<(Option<i64>, i64)> {
        let passed = self
            .attempts
            .iter()
            .filter(|a| a.task == self.group.task && a.passed == Some(true));
        let theirs = passed.clone().filter_map(|a| a.energy).min()?;
        let best = passed
            .filter_map(|a| a.result.as_deref())
            .filter_map(|r| serde_json::from_str::<Value>(r).ok())
            .find_map(|v| v["task"]["best_energy"].as_i64());
        Some((best, theirs))
    }
}

async fn rows(state: &Arc<AppState>) -> Result<Vec<Row>, Response> {
    let class = state.class().id;
    blocking(state, move |s| {
        s.store
            .groups(class)?
            .into_iter()
            .map(|group| {
                let attempts = s.store.attempts(group.id)?;
                Ok(Row { group, attempts })
            })
            .collect()
    })
    .await
}

fn arrows(program: &str) -> String {
    Program::parse(program)
        .map(|p| p.to_arrows())
        .unwrap_or_default()
}

/// The robot's check of an attempt's run (`as_predicted`, `differences`), when it ran on a
/// Thymio.
fn robot_check(attempt: Option<&Attempt>) -> Option<Value> {
    let result: Value = serde_json::from_str(attempt?.result.as_deref()?).ok()?;
    let robot = result.get("robot")?;
    robot.get("as_predicted")?;
    Some(json!({"as_predicted": robot["as_predicted"], "differences": robot["differences"]}))
}

fn state_word(language: Language, attempt: Option<&Attempt>) -> String {
    let state = attempt.map_or("none", |a| a.state.as_str());
    let mut word = say(language, &format!("web-state-{state}"));
    if attempt.and_then(|a| a.passed) == Some(true) {
        word = format!("{word} · {}", say(language, "web-passed"));
    }
    word
}

fn board_markup(state: &AppState, rows: &[Row]) -> Markup {
    let language = state.class_language();
    let robots = state.fleet.statuses();
    let stopped: Vec<String> = (0..=robots.len().max(1))
        .map(|n| {
            say_with(language, "web-stopped-all", &[("count", Arg::from(n))])
                .replace(&n.to_string(), "{count}")
        })
        .collect();
    let setup = json!({ "stopped": stopped })
        .to_string()
        .replace("</", "<\\/");
    html! {
        script #teacher-setup type="application/json" { (PreEscaped(setup)) }
        header.teacher {
            h1 { (say(language, "web-board")) }
            form #stop-all-form method="post" action="/api/teacher/stop-all" {
                button #stop-all.stop type="submit" { (say(language, "web-stop-all")) }
            }
        }
        main.teacher {
            p #teacher-status.status role="status" {}
            table.board {
                thead { tr {
                    th { (say(language, "web-col-group")) " (" (say(language, "web-language")) ")" }
                    th { (say(language, "web-col-code")) }
                    th { (say(language, "web-col-task")) }
                    th { (say(language, "web-col-robot")) }
                    th { (say(language, "web-col-state")) }
                    th { (say(language, "web-col-attempts")) }
                    th { (say(language, "web-col-energy")) }
                    th { (say(language, "web-col-program")) }
                } }
                tbody {
                    @for row in rows {
                        @let g = &row.group;
                        tr data-group=(g.id) {
                            td {
                                form.inline method="post" action=(format!("/teacher/groups/{}", g.id)) {
                                    input type="color" name="colour" value=(g.colour) aria-label=(say(language, "web-group-colour"));
                                    input type="text" name="name" value=(g.name) size="8" maxlength="40" aria-label=(say(language, "web-group-name"));
                                    select name="language" aria-label=(say(language, "web-language")) {
                                        option value="" selected[g.language.is_none()] { "–" }
                                        @for l in Language::ALL {
                                            option value=(l.code()) selected[g.language.as_deref() == Some(l.code())] { (l.code()) }
                                        }
                                    }
                                    button type="submit" { (say(language, "web-save")) }
                                }
                            }
                            td.code { (g.code) }
                            td {
                                form.inline method="post" action=(format!("/teacher/groups/{}", g.id)) {
                                    select name="task" {
                                        @for t in &state.tasks {
                                            option value=(t.id) selected[t.id == g.task] {
                                                (hpl_words::task_title(language, &t.id).unwrap_or_else(|| t.title.clone()))
                                            }
                                        }
                                    }
                                    button type="submit" { (say(language, "web-assign")) }
                                }
                            }
                            td {
                                form.inline method="post" action=(format!("/teacher/groups/{}", g.id)) {
                                    select name="robot" {
                                        option value="" selected[g.robot.is_none()] { (say(language, "web-robot-none")) }
                                        @for r in &robots {
                                            option value=(r.key) selected[g.robot.as_deref() == Some(r.key.as_str())] {
                                                (r.label) " — " (if r.online { say(language, "web-online") } else { say(language, "web-offline") })
                                            }
                                        }
                                    }
                                    button type="submit" { (say(language, "web-pair")) }
                                }
                            }
                            td.state {
                                (state_word(language, row.last()))
                                @if let Some(check) = robot_check(row.last()).filter(|c| c["as_predicted"] == false) {
                                    p.warn {
                                        (say(language, "web-robot-disagrees"))
                                        @for d in check["differences"].as_array().into_iter().flatten() {
                                            br; small { (d.as_str().unwrap_or_default()) }
                                        }
                                    }
                                }
                            }
                            td { (row.attempts.len()) }
                            td { @if let Some((best, theirs)) = row.energy() {
                                (best.map_or_else(|| "–".to_owned(), |b| b.to_string())) " / " (theirs)
                            } }
                            td.program { (row.last().map(|a| arrows(&a.program)).unwrap_or_default()) }
                        }
                    }
                }
            }
            section.setup {
                h2 { (say(language, "web-robots")) }
                ul.robots {
                    @for r in &robots {
                        li {
                            (r.label) " — " (if r.online { say(language, "web-online") } else { say(language, "web-offline") })
                            @if let Some(problem) = &r.problem { " (" (problem) ")" }
                            " "
                            button.identify type="button" data-robot=(r.key) { (say(language, "web-identify")) }
                        }
                    }
                }
                form.inline method="post" action="/teacher/assign-all" {
                    select name="task" {
                        @for t in &state.tasks {
                            option value=(t.id) { (hpl_words::task_title(language, &t.id).unwrap_or_else(|| t.title.clone())) }
                        }
                    }
                    button type="submit" { (say(language, "web-assign-all")) }
                }
                form.inline method="post" action="/teacher/groups" {
                    button type="submit" { (say(language, "web-add-group")) }
                }
                form.inline method="post" action="/teacher/language" {
                    label { (say(language, "web-class-language")) " "
                        select name="language" {
                            @for l in Language::ALL {
                                option value=(l.code()) selected[l == language] { (l.own_name()) }
                            }
                        }
                    }
                    button type="submit" { (say(language, "web-save")) }
                }
                p.print {
                    (say(language, "web-print-centre")) ": "
                    a href="/teacher/join-sheet" { (say(language, "web-join-sheet")) }
                    @for (file, id) in PRINTS {
                        " · " a href=(format!("/teacher/print/{file}")) { (say(language, id)) }
                    }
                }
                p {
                    " · "
                    a href="/teacher/progress" { (say(language, "web-progress")) }
                    " · "
                    a href="/teacher/progress.csv" { (say(language, "web-progress-csv")) }
                }
                form.inline method="post" action="/teacher/delete-class"
                    data-confirm=(say(language, "web-delete-confirm")) {
                    button.danger type="submit" { (say(language, "web-delete-class")) }
                }
            }
        }
    }
}

/// `GET /teacher`: the board. With `?token=` (the link `hpl serve` prints) the token is kept
/// in an `HttpOnly` cookie, so the links of the page need no token.
async fn board_page(State(state): State<Arc<AppState>>, _: Teacher) -> Answer {
    let rows = rows(&state).await?;
    let language = state.class_language();
    let page = layout(
        language,
        &say(language, "web-teacher-title"),
        board_markup(&state, &rows),
        Some("teacher.js"),
    );
    Ok((
        [(header::SET_COOKIE, cookie(TEACHER_COOKIE, &state.token))],
        page,
    )
        .into_response())
}

/// `GET /api/teacher/board`: every group with its latest attempt, and every robot.
async fn board_json(State(state): State<Arc<AppState>>, _: Teacher) -> Answer {
    let rows = rows(&state).await?;
    let groups: Vec<Value> = rows
        .iter()
        .map(|row| {
            let last = row.last();
            json!({
                "id": row.group.id,
                "name": row.group.name,
                "colour": row.group.colour,
                "code": row.group.code,
                "url": state.join_url(&row.group),
                "task": row.group.task,
                "robot": row.group.robot,
                "attempts": row.attempts.len(),
                "state": last.map(|a| a.state.clone()),
                "last_attempt": last.map(|a| a.id),
                "program": last.map(|a| a.program.split_whitespace().collect::<Vec<_>>()),
                "passed": last.and_then(|a| a.passed),
                "robot_check": robot_check(last),
                "energy": row.energy().map(|(best, theirs)| json!({"best": best, "theirs": theirs})),
            })
        })
        .collect();
    Ok(Json(json!({
        "class": state.class(),
        "groups": groups,
        "robots": state.fleet.statuses(),
    }))
    .into_response())
}

/// `POST /api/teacher/stop-all`: stops every robot at once. `{"stopped": N}` running ones.
/// From the board's form, back to the board.
async fn stop_all(
    State(state): State<Arc<AppState>>,
    _: Teacher,
    headers: axum::http::HeaderMap,
) -> Response {
    let stopped = state.fleet.stop_all();
    let from_form = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/x-www-form-urlencoded"));
    if from_form {
        return Redirect::to("/teacher").into_response();
    }
    Json(json!({"stopped": stopped})).into_response()
}

async fn teacher_events(State(state): State<Arc<AppState>>, _: Teacher) -> Response {
    events_stream(&state, None).into_response()
}

/// `POST /api/teacher/robots/KEY/identify`: the robot lights up and beeps. 202.
async fn identify(
    State(state): State<Arc<AppState>>,
    _: Teacher,
    Path(key): Path<String>,
) -> Answer {
    let fleet_state = Arc::clone(&state);
    let key_for_fleet = key.clone();
    let result = tokio::task::spawn_blocking(move || fleet_state.fleet.identify(&key_for_fleet))
        .await
        .map_err(|e| error(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
    match result {
        Ok(()) => Ok((StatusCode::ACCEPTED, Json(json!({"robot": key}))).into_response()),
        Err(e @ crate::fleet::FleetError::Unknown(_)) => {
            Err(error(StatusCode::NOT_FOUND, e.to_string()))
        }
        Err(e) => Err(error(StatusCode::CONFLICT, e.to_string())),
    }
}

/// What the board's forms change on a group; a field left out is left as it is.
#[derive(Debug, Deserialize)]
struct GroupForm {
    task: Option<String>,
    robot: Option<String>,
    name: Option<String>,
    colour: Option<String>,
    language: Option<String>,
}

async fn group_in_class(state: &Arc<AppState>, id: i64) -> Result<Group, Response> {
    let class = state.class().id;
    match blocking(state, move |s| s.store.group(id)).await? {
        Some(g) if g.class_id == class => Ok(g),
        _ => Err(error(StatusCode::NOT_FOUND, format!("no group {id}"))),
    }
}

fn valid_colour(colour: &str) -> bool {
    colour.len() == 7
        && colour.starts_with('#')
        && colour[1..].bytes().all(|b| b.is_ascii_hexdigit())
}

async fn change_group(state: &Arc<AppState>, id: i64, form: GroupForm) -> Result<(), Response> {
    let group = group_in_class(state, id).await?;
    if let Some(task) = &form.task
        && !state.tasks.iter().any(|t| &t.id == task)
    {
        return Err(error(StatusCode::BAD_REQUEST, format!("no task {task}")));
    }
    let robot = match form.robot.as_deref() {
        None => None,
        Some("") => Some(None),
        Some(key) if state.fleet.status(key).is_some() => Some(Some(key.to_owned())),
        Some(key) => return Err(error(StatusCode::BAD_REQUEST, format!("no robot {key}"))),
    };
    if let Some(colour) = &form.colour
        && !valid_colour(colour)
    {
        return Err(error(StatusCode::BAD_REQUEST, "a colour is #rrggbb"));
    }
    if let Some(language) = form.language.as_deref().filter(|l| !l.is_empty())
        && language.parse::<Language>().is_err()
    {
        return Err(error(
            StatusCode::BAD_REQUEST,
            format!("unknown language {language}"),
        ));
    }
    if let Some(Some(_)) = &robot
        && let Some(old) = &group.robot
        && state.fleet.status(old).is_some_and(|s| s.running.is_some())
    {
        return Err(error(
            StatusCode::CONFLICT,
            "the group's robot is running: stop it first",
        ));
    }
    blocking(state, move |s| {
        if let Some(task) = &form.task {
            s.store.set_task(id, task)?;
        }
        if let Some(robot) = &robot {
            s.store.pair(id, robot.as_deref())?;
        }
        if form.name.is_some() || form.colour.is_some() {
            let name = form
                .name
                .as_deref()
                .map(str::trim)
                .filter(|n| !n.is_empty())
                .unwrap_or(&group.name)
                .chars()
                .take(40)
                .collect::<String>();
            let colour = form.colour.as_deref().unwrap_or(&group.colour);
            s.store.rename_group(id, &name, colour)?;
        }
        if let Some(language) = &form.language {
            s.store
                .set_group_language(id, Some(language.as_str()).filter(|l| !l.is_empty()))?;
        }
        Ok(())
    })
    .await?;
    state.events.send(Event::Class { group: Some(id) });
    Ok(())
}

/// `POST /teacher/groups/ID` (a form): a group's task, robot, name, colour or language.
async fn update_group(
    State(state): State<Arc<AppState>>,
    _: Teacher,
    Path(id): Path<i64>,
    Form(form): Form<GroupForm>,
) -> Answer {
    change_group(&state, id, form).await?;
    Ok(Redirect::to("/teacher").into_response())
}

/// `POST /api/teacher/groups/ID/robot` with `{"robot": KEY | null}`: pairs a robot.
async fn pair_json(
    State(state): State<Arc<AppState>>,
    _: Teacher,
    Path(id): Path<i64>,
    Json(body): Json<Value>,
) -> Answer {
    let robot = match &body["robot"] {
        Value::Null => String::new(),
        Value::String(key) => key.clone(),
        _ => {
            return Err(error(
                StatusCode::BAD_REQUEST,
                "`robot` is a robot's key or null",
            ));
        }
    };
    change_group(
        &state,
        id,
        GroupForm {
            task: None,
            robot: Some(robot),
            name: None,
            colour: None,
            language: None,
        },
    )
    .await?;
    Ok(Json(json!({"group": id, "robot": body["robot"]})).into_response())
}

/// `POST /teacher/groups`: one more group, named by its colour.
async fn add_group_form(State(state): State<Arc<AppState>>, _: Teacher) -> Answer {
    let class = state.class();
    let task = state.tasks[0].id.clone();
    let language: Language = class.language.parse().unwrap_or(Language::En);
    let group = blocking(&state, move |s| {
        let n = s.store.groups(class.id)?.len();
        add_group(&s.store, &class, n, &task, language)
    })
    .await?;
    state.events.send(Event::Class {
        group: Some(group.id),
    });
    Ok(Redirect::to("/teacher").into_response())
}

#[derive(Debug, Deserialize)]
struct TaskForm {
    task: String,
}

/// `POST /teacher/assign-all`: every group gets the task.
async fn assign_all(
    State(state): State<Arc<AppState>>,
    _: Teacher,
    Form(form): Form<TaskForm>,
) -> Answer {
    if !state.tasks.iter().any(|t| t.id == form.task) {
        return Err(error(
            StatusCode::BAD_REQUEST,
            format!("no task {}", form.task),
        ));
    }
    let class = state.class().id;
    blocking(&state, move |s| {
        for g in s.store.groups(class)? {
            s.store.set_task(g.id, &form.task)?;
        }
        Ok(())
    })
    .await?;
    state.events.send(Event::Class { group: None });
    Ok(Redirect::to("/teacher").into_response())
}

#[derive(Debug, Deserialize)]
struct LanguageForm {
    language: String,
}

/// `POST /teacher/language`: the class's language.
async fn set_language(
    State(state): State<Arc<AppState>>,
    _: Teacher,
    Form(form): Form<LanguageForm>,
) -> Answer {
    let language: Language = form
        .language
        .parse()
        .map_err(|_| error(StatusCode::BAD_REQUEST, "unknown language"))?;
    let class = state.class().id;
    blocking(&state, move |s| {
        s.store.set_class_language(class, language.code())
    })
    .await?;
    crate::lock(&state.class).language = language.code().to_owned();
    state.events.send(Event::Class { group: None });
    Ok(Redirect::to("/teacher").into_response())
}

/// `POST /teacher/delete-class`: deletes the class, its groups, attempts and photos, and
/// starts an empty class in its place (a demo class gets its groups again at the next start).
async fn delete_class(State(state): State<Arc<AppState>>, _: Teacher) -> Answer {
    state.fleet.stop_all();
    let old = state.class();
    let new = blocking(&state, move |s| {
        s.store.delete_class(old.id)?;
        s.store.add_class(&old.name, &old.language, old.demo)
    })
    .await?;
    *crate::lock(&state.class) = new;
    state.events.send(Event::Class { group: None });
    Ok(Redirect::to("/teacher").into_response())
}

fn qr_svg(url: &str) -> String {
    match qrcode::QrCode::new(url.as_bytes()) {
        Ok(code) => code
            .render::<qrcode::render::svg::Color<'_>>()
            .min_dimensions(220, 220)
            .quiet_zone(true)
            .build(),
        Err(_) => String::new(),
    }
}

/// `GET /teacher/join-sheet`: one QR code per group with its name and code, to print.
async fn join_sheet(State(state): State<Arc<AppState>>, _: Teacher) -> Answer {
    let rows = rows(&state).await?;
    let language = state.class_language();
    let page = layout(
        language,
        &say(language, "web-join-sheet"),
        html! {
            main.sheet {
                h1 { (say(language, "web-join-sheet-title")) }
                div.cards {
                    @for row in &rows {
                        @let url = state.join_url(&row.group);
                        figure.join-card style=(format!("--group: {}", row.group.colour)) {
                            (PreEscaped(qr_svg(&url)))
                            figcaption {
                                strong { (say_with(language, "web-group-heading", &[("name", Arg::Text(row.group.name.clone()))])) }
                                br;
                                span.code { (row.group.code) }
                                br;
                                span.url { (url) }
                            }
                        }
                    }
                }
            }
        },
        None,
    );
    Ok(page.into_response())
}

/// The print centre's documents: (file name, catalogue word).
const PRINTS: [(&str, &str); 7] = [
    ("tasks.pdf", "web-print-tasks"),
    ("cards.pdf", "web-print-cards"),
    ("sheet.pdf", "web-print-sheet"),
    ("rules.pdf", "web-print-rules"),
    ("map-line.pdf", "web-print-map-line"),
    ("map-grid.pdf", "web-print-map-grid"),
    ("map-justhink.pdf", "web-print-map-justhink"),
];

/// `GET /teacher/print/WHAT.pdf`: a printed material in the class's language, as `hpl print`
/// makes it (the maps on A4 tiles with their assembly sheet).
async fn print_pdf(
    State(state): State<Arc<AppState>>,
    _: Teacher,
    Path(what): Path<String>,
) -> Answer {
    if !PRINTS.iter().any(|(file, _)| *file == what) {
        return Err(error(StatusCode::NOT_FOUND, format!("no print {what}")));
    }
    let language = state.class_language();
    let name = what.clone();
    let pages = tokio::task::spawn_blocking(move || -> Result<_, String> {
        let e = |e: hpl_app::AppError| e.to_string();
        Ok(match name.as_str() {
            "tasks.pdf" => hpl_app::print::task_pages(language).map_err(e)?,
            "cards.pdf" => vec![hpl_app::print::blank_cards(language).map_err(e)?],
            "sheet.pdf" => vec![hpl_app::print::program_sheet(language).map_err(e)?],
            "rules.pdf" => vec![hpl_app::print::rule_page(language).map_err(e)?],
            map => {
                let map = map.trim_start_matches("map-").trim_end_matches(".pdf");
                let map = hpl_playground::Map::builtin(map).map_err(|e| e.to_string())?;
                let layout =
                    hpl_playground::render::Layout::Sheets(hpl_playground::render::Paper::A4);
                hpl_app::print::map_print(&map, layout, false, language)
                    .map_err(e)?
                    .0
            }
        })
    })
    .await
    .map_err(|e| error(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?
    .map_err(|e| error(StatusCode::INTERNAL_SERVER_ERROR, e))?;
    let pdf = hpl_print::pdf::write(&pages);
    Ok((
        [
            (header::CONTENT_TYPE, "application/pdf".to_owned()),
            (
                header::CONTENT_DISPOSITION,
                format!("inline; filename=\"{what}\""),
            ),
        ],
        pdf,
    )
        .into_response())
}

/// Progress rows: group, task, attempts, passed, first passed, best energy, theirs.
fn progress(state: &AppState, rows: &[Row]) -> Vec<[String; 8]> {
    let mut out = Vec::new();
    for row in rows {
        for task in &state.tasks {
            let attempts: Vec<&Attempt> =
                row.attempts.iter().filter(|a| a.task == task.id).collect();
            if attempts.is_empty() {
                continue;
            }
            let runs = attempts.iter().filter(|a| a.state == "done").count();
            let passed: Vec<&&Attempt> =
                attempts.iter().filter(|a| a.passed == Some(true)).collect();
            let first_passed = passed
                .first()
                .and_then(|a| a.finished)
                .map(|t| t.to_string())
                .unwrap_or_default();
            let theirs = passed.iter().filter_map(|a| a.energy).min();
            let best = passed
                .iter()
                .filter_map(|a| a.result.as_deref())
                .filter_map(|r| serde_json::from_str::<Value>(r).ok())
                .find_map(|v| v["task"]["best_energy"].as_i64());
            out.push([
                row.group.name.clone(),
                task.id.clone(),
                attempts.len().to_string(),
                runs.to_string(),
                (!passed.is_empty()).to_string(),
                first_passed,
                best.map(|b| b.to_string()).unwrap_or_default(),
                theirs.map(|b| b.to_string()).unwrap_or_default(),
            ]);
        }
    }
    out
}

/// Every group's runs of `task` that ended (in the order they ended, minutes since the first
/// of them in the class) and the task's least energy, for the progress chart.
fn task_series(rows: &[Row], task: &str) -> (Vec<chart::Series>, Option<i64>) {
    let ended = |a: &&Attempt| a.task == task && a.state == "done" && a.energy.is_some();
    let start = rows
        .iter()
        .flat_map(|r| r.attempts.iter().filter(ended))
        .filter_map(|a| a.finished)
        .min();
    let Some(start) = start else {
        return (Vec::new(), None);
    };
    let mut best = None;
    let series = rows
        .iter()
        .map(|row| {
            let mut runs: Vec<&Attempt> = row.attempts.iter().filter(ended).collect();
            runs.sort_by_key(|a| (a.finished, a.id));
            best = best.or_else(|| {
                runs.iter()
                    .filter_map(|a| a.result.as_deref())
                    .filter_map(|r| serde_json::from_str::<Value>(r).ok())
                    .find_map(|v| v["task"]["best_energy"].as_i64())
            });
            chart::Series {
                name: row.group.name.clone(),
                colour: row.group.colour.clone(),
                runs: runs
                    .iter()
                    .map(|a| chart::Run {
                        minutes: (a.finished.unwrap_or(start) - start) as f64 / 60.0,
                        energy: a.energy.unwrap_or(0),
                        passed: a.passed == Some(true),
                    })
                    .collect(),
            }
        })
        .collect();
    (series, best)
}

const ATTEMPTS_HEADER: [&str; 8] = [
    "group",
    "task",
    "attempt",
    "created_unix",
    "finished_unix",
    "state",
    "passed",
    "energy",
];

/// `GET /teacher/attempts.csv`: every attempt of the class, a line each, in the order they
/// were made: progress over time.
async fn attempts_csv(State(state): State<Arc<AppState>>, _: Teacher) -> Answer {
    let rows = rows(&state).await?;
    let mut lines: Vec<(i64, i64, [String; 8])> = rows
        .iter()
        .flat_map(|row| {
            row.attempts.iter().map(|a| {
                (
                    a.created,
                    a.id,
                    [
                        row.group.name.clone(),
                        a.task.clone(),
                        a.id.to_string(),
                        a.created.to_string(),
                        a.finished.map(|t| t.to_string()).unwrap_or_default(),
                        a.state.clone(),
                        a.passed.map(|p| p.to_string()).unwrap_or_default(),
                        a.energy.map(|e| e.to_string()).unwrap_or_default(),
                    ],
                )
            })
        })
        .collect();
    lines.sort_by_key(|(created, id, _)| (*created, *id));
    let table: Vec<[String; 8]> = lines.into_iter().map(|(_, _, l)| l).collect();
    Ok(csv_answer(&ATTEMPTS_HEADER, &table, "hpl-attempts.csv"))
}

const PROGRESS_HEADER: [&str; 8] = [
    "group",
    "task",
    "photos",
    "runs",
    "passed",
    "first_passed_unix",
    "best_energy",
    "their_least_energy",
];

/// `GET /teacher/progress`: per group and task, photos, runs, passed, energy.
async fn progress_page(State(state): State<Arc<AppState>>, _: Teacher) -> Answer {
    let rows = rows(&state).await?;
    let language = state.class_language();
    let table = progress(&state, &rows);
    let charts: Vec<Markup> = state
        .tasks
        .iter()
        .map(|task| {
            let (series, best) = task_series(&rows, &task.id);
            let labels = chart::Labels {
                title: hpl_words::task_title(language, &task.id)
                    .unwrap_or_else(|| task.title.clone()),
                minutes: say(language, "web-chart-minutes"),
                energy: say(language, "web-chart-energy"),
                best: say(language, "web-chart-best"),
            };
            chart::task_chart(&series, best, &labels)
        })
        .collect();
    Ok(layout(
        language,
        &say(language, "web-progress"),
        html! {
            main.teacher {
                h1 { (say(language, "web-progress")) }
                p { (say(language, "web-progress-chart-intro")) }
                @for chart in &charts { (chart) }
                table.board {
                    thead { tr { @for h in PROGRESS_HEADER { th { (h) } } } }
                    tbody { @for r in &table { tr { @for cell in r { td { (cell) } } } } }
                }
                p {
                    a href="/teacher/progress.csv" { (say(language, "web-progress-csv")) }
                    " · "
                    a href="/teacher/attempts.csv" { (say(language, "web-attempts-csv")) }
                }
            }
        },
        None,
    )
    .into_response())
}

fn csv_field(field: &str) -> String {
    // A leading = + - @ would be a formula in a spreadsheet: quoted with a '.
    let field = if field.starts_with(['=', '+', '-', '@']) {
        format!("'{field}")
    } else {
        field.to_owned()
    };
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field
    }
}

/// `GET /teacher/progress.csv`: the progress table as CSV.
async fn progress_csv(State(state): State<Arc<AppState>>, _: Teacher) -> Answer {
    let rows = rows(&state).await?;
    Ok(csv_answer(
        &PROGRESS_HEADER,
        &progress(&state, &rows),
        "hpl-progress.csv",
    ))
}

/// A CSV download of `table` under `header`.
fn csv_answer(columns: &[&str], table: &[[String; 8]], file: &str) -> Response {
    let mut csv = columns.join(",");
    csv.push('\n');
    for r in table {
        let line: Vec<String> = r.iter().map(|f| csv_field(f)).collect();
        csv.push_str(&line.join(","));
        csv.push('\n');
    }
    (
        [
            (header::CONTENT_TYPE, "text/csv; charset=utf-8".to_owned()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{file}\""),
            ),
        ],
        csv,
    )
        .into_response()
}

/// The default colours, for the tests.
pub fn default_colours() -> impl Iterator<Item = &'static str> {
    COLOURS.iter().map(|(_, c)| *c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_are_quoted_and_defused() {
        assert_eq!(csv_field("Red"), "Red");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(csv_field("=1+1"), "'=1+1");
    }

    #[test]
    fn colours_are_checked() {
        assert!(default_colours().all(valid_colour));
        assert!(!valid_colour("red"));
        assert!(!valid_colour("#12345g"));
    }
}
