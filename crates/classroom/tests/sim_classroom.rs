//! The classroom server driving real Thymio VMs in the Aseba playground: three groups, each
//! paired with its own robot in one world, photograph, correct and run their programs at
//! once, and each robot's ground-truth end pose matches its own group's program; the group's
//! Stop stops its robot; a robot whose switch goes away is shown offline, and picked up again
//! when the switch comes back; a run the robot does not confirm (its energy, its odometry) is
//! told on the teacher's board.
//!
//! `#[ignore]`d like the other simulator tests; `scripts/sim/run-tests.sh` runs them inside a
//! private network namespace with `HPL_SIM=1`.

#![cfg(target_os = "linux")]

use std::time::{Duration, Instant};

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode};
use hpl_classroom::{App, Config};
use hpl_core::{Program, RobotProfile};
use hpl_reader::{Model, Reader};
use hpl_robot_testkit::helpers::{off_ideal, pose_of, time_until_still, wait_until_moved};
use hpl_robot_testkit::{Playground, PlaygroundConfig, Pose, World};
use serde_json::{Value, json};

mod common;

use common::{groups_on_robots, json_of, multipart, post, thymio, upload_request};

fn playground(robots: usize) -> Playground {
    if std::env::var("HPL_SIM").as_deref() != Ok("1") {
        panic!("run `bash scripts/sim/run-tests.sh` (it sets HPL_SIM=1)");
    }
    let pose = |i: usize| Pose {
        x: 30.0,
        y: 40.0 + 40.0 * i as f64,
        angle: 0.0,
    };
    let world = World {
        width: 200.0,
        height: 40.0 + 40.0 * robots as f64,
        robot: pose(0),
        more_robots: (1..robots).map(pose).collect(),
        ground_png: None,
    };
    Playground::start_with(&PlaygroundConfig {
        world,
        ..PlaygroundConfig::default()
    })
    .unwrap_or_else(|e| panic!("cannot start the playground: {e}"))
}

struct Class {
    _data: tempfile::TempDir,
    _claims: tempfile::TempDir,
    app: App,
    router: Router,
    codes: Vec<String>,
}

/// A class of `n` groups, group i paired with node i + 1 of `sim`.
fn class(sim: &Playground, n: usize) -> Class {
    let claims = tempfile::tempdir().unwrap();
    // SAFETY: the simulator tests run one at a time (--test-threads=1), and nothing else
    // reads the environment while this is set.
    unsafe { std::env::set_var("HPL_CLAIMS_DIR", claims.path()) };
    let data = tempfile::tempdir().unwrap();
    let mut config = Config::new(data.path().to_path_buf(), "http://127.0.0.1:9".into());
    config.robots = (0..n)
        .map(|i| thymio(&sim.address(), i as u16 + 1))
        .collect();
    let app = App::start(config, Reader::new(Model::shipped().unwrap())).unwrap();
    let codes = groups_on_robots(&app, &sim.address(), n)
        .into_iter()
        .map(|g| g.code)
        .collect();
    let router = app.router();
    Class {
        _data: data,
        _claims: claims,
        app,
        router,
        codes,
    }
}

/// Uploads `examples/sheet.jpg` for the group and corrects its reading into `program` (the
/// first symbols become the program's, the rest "not an arrow"): the attempt's id.
async fn attempt_with(class: &Class, code: &str, program: &str) -> i64 {
    let request = upload_request(code, multipart("photo", &common::example("sheet.jpg")));
    let (status, answer) = json_of(&class.router, request).await;
    assert_eq!(status, StatusCode::OK, "{answer}");
    let id = answer["attempt"].as_i64().unwrap();
    let read = answer["program"].as_array().unwrap().len();
    let wanted: Vec<&str> = program.split_whitespace().collect();
    for position in 0..read {
        let symbol = wanted
            .get(position)
            .map(|s| json!(s))
            .unwrap_or(Value::Null);
        let (status, _) = json_of(
            &class.router,
            post(
                &format!("/api/groups/{code}/attempts/{id}/corrections"),
                Some(json!({"position": position + 1, "symbol": symbol})),
            ),
        )
        .await;
        assert_eq!(status, StatusCode::OK);
    }
    id
}

async fn attempt(class: &Class, code: &str, id: i64) -> Value {
    let request = Request::get(format!("/api/groups/{code}/attempts/{id}"))
        .body(Body::empty())
        .unwrap();
    json_of(&class.router, request).await.1
}

async fn until_ended(class: &Class, code: &str, id: i64, limit: Duration) -> Value {
    let start = Instant::now();
    loop {
        let a = attempt(class, code, id).await;
        if a["state"] != "running" {
            return a;
        }
        assert!(
            start.elapsed() < limit,
            "still running after {limit:?}: {a}"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// Waits until every robot of the class answers (the drivers look when they start).
async fn until_online(class: &Class) {
    let start = Instant::now();
    while !class.app.state().fleet.statuses().iter().all(|r| r.online) {
        assert!(
            start.elapsed() < Duration::from_secs(15),
            "robots offline: {:?}",
            class.app.state().fleet.statuses()
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs the Aseba playground: scripts/sim/run-tests.sh"]
async fn three_groups_run_at_once_and_each_robot_follows_its_own_groups_program() {
    let sim = playground(3);
    let class = class(&sim, 3);
    until_online(&class).await;
    let programs = ["up up", "rotate_left up", "up rotate_right up"];
    // Robot 1's program alone first, for how long it takes without the others.
    let alone = attempt_with(&class, &class.codes[0], programs[0]).await;
    let (status, _) = json_of(
        &class.router,
        post(
            &format!("/api/groups/{}/attempts/{alone}/run", class.codes[0]),
            None,
        ),
    )
    .await;
    assert_eq!(status, StatusCode::ACCEPTED);
    let alone = until_ended(&class, &class.codes[0], alone, Duration::from_secs(60)).await;
    let alone_seconds = alone["robot"]["seconds"].as_f64().unwrap();
    let mut ids = Vec::new();
    for (code, program) in class.codes.iter().zip(programs) {
        ids.push(attempt_with(&class, code, program).await);
    }
    let starts: Vec<_> = (0..3).map(|i| pose_of(&sim, i)).collect();
    let started = Instant::now();
    for (code, id) in class.codes.iter().zip(&ids) {
        let (status, body) = json_of(
            &class.router,
            post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
        )
        .await;
        assert_eq!(status, StatusCode::ACCEPTED, "{body}");
    }
    let mut walls = Vec::new();
    for (code, id) in class.codes.iter().zip(&ids) {
        let done = until_ended(&class, code, *id, Duration::from_secs(60)).await;
        assert_eq!(done["state"], "done", "{done}");
        walls.push(done["robot"]["seconds"].as_f64().unwrap());
        // The robot's own estimate of its end (odometry) agrees with the program's prediction;
        // the energy may not, the playground's ground being white and the task's map not.
        let robot = &done["robot"];
        let (cm, deg) = (
            robot["estimate_off_cm"].as_f64().unwrap(),
            robot["estimate_off_deg"].as_f64().unwrap(),
        );
        eprintln!(
            "group {code}: the robot's estimate {cm:.2} cm / {deg:.2}° from the prediction; as predicted: {}, {}",
            robot["as_predicted"], robot["differences"]
        );
        assert!(cm < 2.2 && deg < 5.0, "{robot}");
    }
    eprintln!(
        "three runs at once: all ended {:.2} s after the first started; each took {walls:.2?} s on its robot \
         (robot 1's alone: {alone_seconds:.2} s)",
        started.elapsed().as_secs_f64()
    );
    let profile = RobotProfile::default();
    for (i, program) in programs.iter().enumerate() {
        let symbols = Program::parse(program).unwrap().symbols;
        let end = pose_of(&sim, i);
        let (cm, deg) = off_ideal(starts[i], &symbols, &profile, end);
        eprintln!(
            "robot {} ({program}): {cm:.2} cm / {deg:.2}° off its ideal end",
            i + 1
        );
        assert!(
            cm < 1.5 && deg < 4.0,
            "robot {} ended {cm:.2} cm / {deg:.2}° off",
            i + 1
        );
        for (j, other) in programs.iter().enumerate() {
            if j != i && other != program {
                let other = Program::parse(other).unwrap().symbols;
                let (cm, _) = off_ideal(starts[i], &other, &profile, end);
                assert!(
                    cm > 3.0,
                    "robot {} also fits group {}'s program",
                    i + 1,
                    j + 1
                );
            }
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs the Aseba playground: scripts/sim/run-tests.sh"]
async fn the_groups_stop_stops_its_robot_and_a_lost_switch_shows_offline_until_it_is_back() {
    let mut sim = playground(1);
    let class = class(&sim, 1);
    until_online(&class).await;
    let code = &class.codes[0];
    let id = attempt_with(&class, code, "up up up up up").await;
    let (status, _) = json_of(
        &class.router,
        post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
    )
    .await;
    assert_eq!(status, StatusCode::ACCEPTED);
    wait_until_moved(&sim, 0, 3.0);
    let asked = Instant::now();
    let (status, stop) = json_of(
        &class.router,
        post(&format!("/api/groups/{code}/stop"), None),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(stop["stopped"], true);
    let still = time_until_still(&sim, 0, asked);
    eprintln!(
        "Stop on the group's page: the robot was still {} ms later",
        still.as_millis()
    );
    let ended = until_ended(&class, code, id, Duration::from_secs(10)).await;
    assert_eq!(ended["state"], "stopped", "{ended}");
    // The switch goes away: the robot is shown offline, and a run is refused.
    sim.stop_switch(0);
    let start = Instant::now();
    while class.app.state().fleet.statuses()[0].online {
        assert!(
            start.elapsed() < Duration::from_secs(15),
            "still shown online"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    eprintln!(
        "switch gone: shown offline after {} ms",
        start.elapsed().as_millis()
    );
    let (status, body) = json_of(
        &class.router,
        post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
    )
    .await;
    assert_eq!(status, StatusCode::CONFLICT, "{body}");

    // The switch comes back (the cable plugged in again): the robot is picked up again and
    // drives the group's next run to the end.
    sim.restart_switch(0).expect("the switch starts again");
    let start = Instant::now();
    while !class.app.state().fleet.statuses()[0].online {
        assert!(
            start.elapsed() < Duration::from_secs(15),
            "not picked up again: {:?}",
            class.app.state().fleet.statuses()
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    eprintln!(
        "switch back: shown online again after {} ms",
        start.elapsed().as_millis()
    );
    let before = pose_of(&sim, 0);
    let id = attempt_with(&class, code, "up").await;
    let (status, body) = json_of(
        &class.router,
        post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
    )
    .await;
    assert_eq!(status, StatusCode::ACCEPTED, "{body}");
    let ended = until_ended(&class, code, id, Duration::from_secs(20)).await;
    assert_eq!(ended["state"], "done", "{ended}");
    let moved = pose_of(&sim, 0).distance(&before);
    assert!(
        moved > 5.0,
        "the robot drove {moved:.1} cm after coming back"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs the Aseba playground: scripts/sim/run-tests.sh"]
async fn a_run_the_robot_does_not_confirm_is_told_to_the_teacher() {
    // luzern-cheap's answer crosses dark ground: on the printed map the robot's energy is
    // what the program predicts; on white paper (the wrong sheet) it is not, and the board
    // says so with the figures.
    let program = "up up forward_left up";
    for white in [false, true] {
        let task = hpl_playground::tasks::find("luzern-cheap").unwrap();
        let map = task.load_map().unwrap();
        let world = hpl_robot_testkit::helpers::world(
            map.width(),
            map.height(),
            task.start(&map).unwrap(),
            (!white).then(|| hpl_playground::world::texture_png(&map).unwrap()),
        );
        let sim = Playground::start(&world)
            .unwrap_or_else(|e| panic!("cannot start the playground: {e}"));
        let class = class(&sim, 1);
        until_online(&class).await;
        let code = &class.codes[0];
        let store = &class.app.state().store;
        let group = store.group_by_code(code).unwrap().unwrap();
        store.set_task(group.id, "luzern-cheap").unwrap();
        let id = attempt_with(&class, code, program).await;
        let (status, body) = json_of(
            &class.router,
            post(&format!("/api/groups/{code}/attempts/{id}/run"), None),
        )
        .await;
        assert_eq!(status, StatusCode::ACCEPTED, "{body}");
        let done = until_ended(&class, code, id, Duration::from_secs(60)).await;
        assert_eq!(done["state"], "done", "{done}");
        let robot = &done["robot"];
        eprintln!(
            "luzern-cheap on {}: energy {} vs {} predicted; as predicted: {}, {}",
            if white { "white paper" } else { "the map" },
            robot["energy_used"],
            done["verdict"]["energy_used"],
            robot["as_predicted"],
            robot["differences"]
        );
        assert_eq!(robot["as_predicted"], json!(!white), "{robot}");

        let token = class
            .app
            .teacher_url()
            .split_once("token=")
            .map(|(_, t)| t.to_owned())
            .unwrap();
        let request = Request::get("/teacher")
            .header("authorization", format!("Bearer {token}"))
            .body(Body::empty())
            .unwrap();
        let (status, _, page) = common::send(&class.router, request).await;
        assert_eq!(status, StatusCode::OK);
        let page = String::from_utf8_lossy(&page);
        let warning = hpl_words::message(hpl_words::Language::En, "web-robot-disagrees", &[]);
        let shown = page.contains(&maud::html! { (warning) }.into_string());
        assert_eq!(shown, white, "the board's warning");
        if white {
            assert!(page.contains("energy"), "the figures are on the board");
        }
    }
}
