//! The classroom app end to end in a real headless Chromium at a phone's size (390×844),
//! driven through WebDriver (chromedriver), with two Thymio VMs in the Aseba playground: a
//! group joins from its QR link, photographs `examples/sheet.jpg`, sees the arrows boxed and
//! the strip, corrects an arrow, tries the program on the map, runs its robot and sees the
//! verdict; the teacher's board (a laptop's window) follows, STOP ALL stops the other group's
//! running robot, and the class's language turns the group's page French.
//!
//! Needs `chromium` and `chromium-driver` (Debian) and the playground, and runs inside a
//! private network namespace (Chromium reaches out to services of its own at start; no test
//! may send traffic off the machine): `scripts/sim/run-tests.sh`, which sets `HPL_SIM=1`.
//! Screenshots go to `$HPL_SCREENSHOTS` (default `target/screenshots`).

use std::net::TcpListener as StdListener;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;

use fantoccini::{Client, ClientBuilder, Locator};
use hpl_classroom::{App, Config};
use hpl_reader::{Model, Reader};
use hpl_robot_testkit::helpers::time_until_still;
use hpl_robot_testkit::{Playground, PlaygroundConfig, Pose, World};
use serde_json::{Value, json};

/// chromedriver in its own process group, killed with everything it started.
struct Chromedriver {
    child: Child,
    port: u16,
    _home: tempfile::TempDir,
}

impl Chromedriver {
    fn start() -> Chromedriver {
        let port = StdListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let home = tempfile::tempdir().unwrap();
        let child = Command::new("chromedriver")
            .arg(format!("--port={port}"))
            .env("TMPDIR", home.path())
            .env("HOME", home.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .process_group(0)
            .spawn()
            .expect("chromedriver (Debian's chromium-driver): run scripts/web/run-tests.sh");
        let start = Instant::now();
        while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "chromedriver did not start"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        Chromedriver {
            child,
            port,
            _home: home,
        }
    }

    /// A phone: 390×844 CSS pixels, touch, a mobile user agent.
    async fn phone(&self, profile: &Path) -> Client {
        self.session(profile, true).await
    }

    /// The teacher's laptop: a 1280×900 window.
    async fn laptop(&self, profile: &Path) -> Client {
        self.session(profile, false).await
    }

    async fn session(&self, profile: &Path, phone: bool) -> Client {
        let mut caps = serde_json::Map::new();
        let mut options = json!({
                "args": [
                    "--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                    "--disable-gpu", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync", "--disable-quic",
                    "--no-first-run", "--disable-default-apps",
                    "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
                    format!("--user-data-dir={}", profile.display()),
                    "--window-size=1280,900",
                ],
        });
        if phone {
            options["mobileEmulation"] = json!({
                "deviceMetrics": {"width": 390, "height": 844, "pixelRatio": 2, "touch": true, "mobile": true},
                "userAgent": "Mozilla/5.0 (Linux; Android 14) AppleWebKit/537.36 (KHTML, like Gecko) Chrome/156.0 Mobile Safari/537.36"
            });
        }
        caps.insert("goog:chromeOptions".into(), options);
        let connector = hyper_util::client::legacy::connect::HttpConnector::new();
        ClientBuilder::new(connector)
            .capabilities(caps)
            .connect(&format!("http://127.0.0.1:{}", self.port))
            .await
            .expect("a Chromium session")
    }
}

impl Drop for Chromedriver {
    fn drop(&mut self) {
        let group = nix::unistd::Pid::from_raw(-(self.child.id() as i32));
        let _ = nix::sys::signal::kill(group, nix::sys::signal::Signal::SIGKILL);
        let _ = self.child.wait();
    }
}

fn screenshots() -> PathBuf {
    let dir = std::env::var_os("HPL_SCREENSHOTS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/screenshots"));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

async fn shot(client: &Client, name: &str) {
    let png = client.screenshot().await.unwrap();
    let path = screenshots().join(format!("{name}.png"));
    std::fs::write(&path, png).unwrap();
    eprintln!("screenshot: {}", path.display());
}

/// Evaluates `script` until it returns something truthy, for up to `seconds`.
async fn until(client: &Client, script: &str, seconds: u64) -> Value {
    let start = Instant::now();
    loop {
        let value = client.execute(script, vec![]).await.unwrap();
        let truthy = match &value {
            Value::Null => false,
            Value::Bool(b) => *b,
            Value::Number(n) => n.as_f64() != Some(0.0),
            Value::String(s) => !s.is_empty(),
            _ => true,
        };
        if truthy {
            return value;
        }
        if start.elapsed() > Duration::from_secs(seconds) {
            let html = client.source().await.unwrap_or_default();
            panic!("waited {seconds} s for `{script}`; the page:\n{html}");
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Taps the element `css` as a child would: scrolled to the middle of the screen first (the
/// Stop bar covers the bottom edge), then clicked.
async fn tap(client: &Client, css: &str) {
    let element = client.find(Locator::Css(css)).await.unwrap();
    client
        .execute(
            "arguments[0].scrollIntoView({block: 'center'})",
            vec![serde_json::to_value(&element).unwrap()],
        )
        .await
        .unwrap();
    element.click().await.unwrap();
}

/// Gives the photo to the page's camera input and waits for the strip: how many arrows.
async fn photograph(phone: &Client, photo: &Path) -> u64 {
    phone
        .find(Locator::Id("photo-input"))
        .await
        .unwrap()
        .send_keys(&photo.display().to_string())
        .await
        .unwrap();
    until(
        phone,
        "return document.querySelectorAll('#strip li').length",
        60,
    )
    .await
    .as_u64()
    .unwrap()
}

async fn post_json(url: &str, body: &Value) -> Value {
    http("POST", url, Some(body)).await
}

async fn get_json(url: &str) -> Value {
    http("GET", url, None).await
}

async fn http(method: &'static str, url: &str, body: Option<&Value>) -> Value {
    // A tiny HTTP/1.1 request over the loopback, to read and change the server's state beside
    // the browser.
    use std::io::{Read, Write};
    let rest = url.strip_prefix("http://").unwrap().to_owned();
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let response = tokio::task::spawn_blocking(move || {
        let (host, path) = rest.split_once('/').unwrap();
        let mut stream = std::net::TcpStream::connect(host).unwrap();
        let request = format!(
            "{method} /{path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\
             Content-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
            body.len()
        );
        stream.write_all(request.as_bytes()).unwrap();
        let mut response = Vec::new();
        stream.read_to_end(&mut response).unwrap();
        response
    })
    .await
    .unwrap();
    let text = String::from_utf8_lossy(&response);
    let body = text.split_once("\r\n\r\n").unwrap().1;
    serde_json::from_str(body).unwrap_or(Value::Null)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs chromium, chromedriver and the playground: scripts/sim/run-tests.sh"]
async fn a_group_photographs_corrects_previews_and_runs_and_the_teacher_stops_all() {
    if std::env::var("HPL_SIM").as_deref() != Ok("1") {
        panic!("run `bash scripts/sim/run-tests.sh` (it sets HPL_SIM=1)");
    }
    let at = |y: f64| Pose {
        x: 30.0,
        y,
        angle: 0.0,
    };
    let sim = Playground::start_with(&PlaygroundConfig {
        world: World {
            width: 200.0,
            height: 160.0,
            robot: at(50.0),
            more_robots: vec![at(110.0)],
            ground_png: None,
        },
        ..PlaygroundConfig::default()
    })
    .expect("the playground");
    let claims = tempfile::tempdir().unwrap();
    // SAFETY: the simulator tests run one at a time, and nothing else reads the environment
    // while this is set.
    unsafe { std::env::set_var("HPL_CLAIMS_DIR", claims.path()) };
    let data = tempfile::tempdir().unwrap();
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let base = format!("http://{}", listener.local_addr().unwrap());
    let mut config = Config::new(data.path().to_path_buf(), base.clone());
    config.robots = vec![
        common::thymio(&sim.address(), 1),
        common::thymio(&sim.address(), 2),
    ];
    let reader = Reader::new(Model::shipped().unwrap());
    let app = App::start(config, reader).unwrap();
    common::groups_on_robots(&app, &sim.address(), 2);
    let groups = app.groups().unwrap();
    let teacher_url = app.teacher_url();
    let (stop_server, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(app.clone().serve(listener, async {
        let _ = stopped.await;
    }));

    let driver = Chromedriver::start();
    let profile = tempfile::tempdir().unwrap();
    let phone = driver.phone(profile.path()).await;

    // 1. Join from the QR code's link.
    let (red, red_url) = &groups[0];
    phone.goto(red_url).await.unwrap();
    let heading = phone
        .find(Locator::Css("header h1"))
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(heading.contains(&red.name), "{heading}");
    let width = phone
        .execute("return window.innerWidth", vec![])
        .await
        .unwrap();
    assert_eq!(width, json!(390), "a phone's viewport");
    shot(&phone, "1-group-task").await;

    // 2. Photograph the sheet: the file goes to the camera input.
    let sheet = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sheet.jpg");
    let sheet = sheet.canonicalize().unwrap();
    assert_eq!(photograph(&phone, &sheet).await, 8);
    let boxes = until(
        &phone,
        "return document.querySelectorAll('#photo-boxes g.box').length",
        5,
    )
    .await;
    assert_eq!(boxes, json!(8));
    until(&phone, "return document.getElementById('photo-picture').complete && document.getElementById('photo-picture').naturalWidth", 10).await;
    phone
        .execute(
            "document.getElementById('reading').scrollIntoView()",
            vec![],
        )
        .await
        .unwrap();
    shot(&phone, "2-read").await;

    // 3. Correct the first arrow: tap it, choose ↑.
    tap(&phone, "#strip li").await;
    until(&phone, "return document.getElementById('chooser').open", 5).await;
    shot(&phone, "3-chooser").await;
    tap(&phone, ".choice[data-symbol='up']").await;
    until(
        &phone,
        "return document.querySelector('#strip li').getAttribute('data-symbol') === 'up'",
        10,
    )
    .await;
    let attempt_id = until(
        &phone,
        "return document.querySelector('#photo-picture').src.match(/attempts\\/(\\d+)/)[1]",
        5,
    )
    .await;
    let attempt_id = attempt_id.as_str().unwrap().to_owned();
    let stored = get_json(&format!(
        "{base}/api/groups/{}/attempts/{attempt_id}",
        red.code
    ))
    .await;
    assert_eq!(
        stored["program"][0], "up",
        "the correction is kept: {stored}"
    );
    assert_eq!(stored["corrections"].as_array().unwrap().len(), 1);
    // The rest of the sheet is taken as "not an arrow" (through the API: the robot's run
    // stays short), and the page reloads the attempt.
    for position in 3..=8 {
        post_json(
            &format!(
                "{base}/api/groups/{}/attempts/{attempt_id}/corrections",
                red.code
            ),
            &json!({"position": position, "symbol": null}),
        )
        .await;
    }
    phone.refresh().await.unwrap();
    let kept = until(
        &phone,
        "return document.querySelectorAll('#strip li[data-symbol]').length === 2",
        20,
    )
    .await;
    assert_eq!(kept, json!(true));

    // 4. Try it on the map: the path is drawn and the words come.
    tap(&phone, "#try-map").await;
    until(
        &phone,
        "return !document.getElementById('verdict').hidden",
        30,
    )
    .await;
    let points = phone
        .execute("return document.querySelector('#map-path polyline').getAttribute('points').split(' ').length", vec![])
        .await
        .unwrap();
    assert!(points.as_u64().unwrap() >= 2, "a path on the map: {points}");
    phone
        .execute("document.getElementById('map').scrollIntoView()", vec![])
        .await
        .unwrap();
    shot(&phone, "4-preview").await;

    // 5. Run the robot: the step is highlighted live, then the verdict.
    tap(&phone, "#run-robot").await;
    until(&phone, "return document.querySelector('#strip li.now')", 10).await;
    shot(&phone, "5-running").await;
    until(&phone, "return !document.getElementById('verdict').hidden && !document.querySelector('#strip li.now')", 30).await;
    let verdict = phone
        .find(Locator::Id("verdict"))
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(!verdict.trim().is_empty());
    let done = get_json(&format!(
        "{base}/api/groups/{}/attempts/{attempt_id}",
        red.code
    ))
    .await;
    assert_eq!(done["state"], "done", "{done}");
    shot(&phone, "6-verdict").await;

    // 6. The teacher's board, and STOP ALL while the other group's robot runs.
    let (blue, _) = &groups[1];
    let teacher_profile = tempfile::tempdir().unwrap();
    let teacher = driver.laptop(teacher_profile.path()).await;
    teacher.goto(&teacher_url).await.unwrap();
    let board = teacher
        .find(Locator::Css("table.board"))
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(
        board.contains(&red.code) && board.contains(&blue.code),
        "{board}"
    );
    phone.goto(&groups[1].1).await.unwrap();
    photograph(&phone, &sheet).await;
    tap(&phone, "#run-robot").await;
    until(&phone, "return document.querySelector('#strip li.now')", 10).await;
    let asked = Instant::now();
    tap(&teacher, "#stop-all").await;
    let said = until(
        &teacher,
        "return document.getElementById('teacher-status').textContent",
        10,
    )
    .await;
    let one = hpl_words::message(
        hpl_words::Language::En,
        "web-stopped-all",
        &[("count", hpl_words::Arg::from(1))],
    );
    assert_eq!(said, json!(one));
    let stopped_words = hpl_words::message(hpl_words::Language::En, "web-stopped", &[]);
    until(
        &phone,
        &format!(
            "return document.getElementById('run-status').textContent === {}",
            json!(stopped_words)
        ),
        10,
    )
    .await;
    let blue_attempt = get_json(&format!("{base}/api/groups/{}", blue.code)).await;
    let id = blue_attempt["last_attempt"].as_i64().unwrap();
    let stopped_attempt = get_json(&format!("{base}/api/groups/{}/attempts/{id}", blue.code)).await;
    assert_eq!(stopped_attempt["state"], "stopped");
    let still = time_until_still(&sim, 1, asked);
    eprintln!(
        "STOP ALL in the browser: robot 2 still {} ms after the tap",
        still.as_millis()
    );
    shot(&phone, "7-stopped").await;
    teacher.refresh().await.unwrap();
    shot(&teacher, "8-teacher-board").await;

    // 7. The class in French: the teacher's form, then the group's page.
    teacher
        .execute(
            "document.querySelector(\"form[action='/teacher/language'] select\").value = 'fr'",
            vec![],
        )
        .await
        .unwrap();
    tap(&teacher, "form[action='/teacher/language'] button").await;
    until(
        &teacher,
        "return document.documentElement.lang === 'fr'",
        10,
    )
    .await;
    phone.goto(red_url).await.unwrap();
    let lang = phone
        .execute("return document.documentElement.lang", vec![])
        .await
        .unwrap();
    assert_eq!(lang, json!("fr"));
    let button = phone
        .find(Locator::Css("label.camera"))
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert_eq!(
        button,
        hpl_words::message(hpl_words::Language::Fr, "web-take-photo", &[])
    );
    shot(&phone, "9-group-french").await;
    // Cards on a checked tablecloth: the page says some may be hidden, in French (after
    // naming the cards found that gave no arrow).
    let (cards, _) = hpl_synth::render_page_by(
        hpl_synth::Hand::First,
        hpl_synth::page_seed(43, 1),
        Some(hpl_core::LayoutMode::Cards),
    );
    let tablecloth = data.path().join("tablecloth.jpg");
    cards.save(&tablecloth).unwrap();
    assert!(photograph(&phone, &tablecloth).await > 0);
    let busy = hpl_words::message(hpl_words::Language::Fr, "web-busy-table", &[]);
    // The strip of the last reading may still be there: wait for this one's note.
    until(
        &phone,
        &format!(
            "return document.getElementById('reading-note').textContent.includes({})",
            json!(busy)
        ),
        60,
    )
    .await;
    shot(&phone, "9b-tablecloth").await;
    // Cards pushed together (as `hpl synth sheets --mode cards --spacing crowded --seed 8`
    // writes its page 3): the page asks, in French, to lay them apart.
    let seed = hpl_synth::page_seed(8, 3);
    let (crowded, _) = hpl_synth::render_page_spaced(
        hpl_synth::Hand::First,
        seed,
        Some(hpl_core::LayoutMode::Cards),
        hpl_synth::CardSpacing::Crowded,
    );
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, hpl_synth::page_quality(seed))
        .encode_image(&crowded)
        .unwrap();
    let pushed = data.path().join("pushed-together.jpg");
    std::fs::write(&pushed, &jpeg).unwrap();
    assert!(photograph(&phone, &pushed).await > 0);
    let touch = hpl_words::message(hpl_words::Language::Fr, "web-cards-touch", &[]);
    until(
        &phone,
        &format!(
            "return document.getElementById('reading-note').textContent.includes({})",
            json!(touch)
        ),
        60,
    )
    .await;
    shot(&phone, "9b-cards-touch").await;
    // A card whose arrow is rubbed out: the page boxes the card with a `?` and asks, in
    // French, to draw its arrow darker and bigger.
    let (mut cards, truth) =
        hpl_synth::render_page_by(hpl_synth::Hand::First, 5, Some(hpl_core::LayoutMode::Cards));
    let gone = truth.symbols[1].bbox;
    let paper = *cards.get_pixel(gone.x0.saturating_sub(8), gone.y0.saturating_sub(8));
    for y in gone.y0.saturating_sub(6)..(gone.y1 + 6).min(cards.height()) {
        for x in gone.x0.saturating_sub(6)..(gone.x1 + 6).min(cards.width()) {
            cards.put_pixel(x, y, paper);
        }
    }
    let rubbed = data.path().join("rubbed-out.jpg");
    cards.save(&rubbed).unwrap();
    assert!(photograph(&phone, &rubbed).await > 0);
    let blank = hpl_words::message(hpl_words::Language::Fr, "web-card-without-arrow", &[]);
    until(
        &phone,
        &format!(
            "return document.getElementById('reading-note').textContent.startsWith({}) \
             && document.querySelectorAll('#photo-boxes rect.card-to-check').length === 1",
            json!(blank)
        ),
        60,
    )
    .await;
    shot(&phone, "9c-card-without-arrow").await;
    // A yellow card on light wood the layout does not find (as `hpl synth sheets --seed 6`
    // writes its page 116): the page boxes its place with a `?` and asks, in French, to lay
    // the cards on a darker table.
    let seed = hpl_synth::page_seed(6, 116);
    let (unseen, _) = hpl_synth::render_page_spaced(
        hpl_synth::Hand::First,
        seed,
        None,
        hpl_synth::CardSpacing::Apart,
    );
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, hpl_synth::page_quality(seed))
        .encode_image(&unseen)
        .unwrap();
    let unseen_path = data.path().join("yellow-on-wood.jpg");
    std::fs::write(&unseen_path, &jpeg).unwrap();
    assert!(photograph(&phone, &unseen_path).await > 0);
    let not_found = hpl_words::message(hpl_words::Language::Fr, "web-card-not-found", &[]);
    until(
        &phone,
        &format!(
            "return document.getElementById('reading-note').textContent.startsWith({}) \
             && document.querySelectorAll('#photo-boxes rect.card-to-check').length === 1",
            json!(not_found)
        ),
        60,
    )
    .await;
    shot(&phone, "9d-card-not-found").await;

    // 8. Progress over time: red's run is a dot of the first task's chart.
    teacher
        .goto(&format!("{base}/teacher/progress"))
        .await
        .unwrap();
    let dots = teacher
        .execute(
            "return document.querySelectorAll('figure.chart circle').length",
            vec![],
        )
        .await
        .unwrap();
    assert_eq!(dots, json!(1), "red's one run that ended");
    shot(&teacher, "10-progress").await;

    teacher.close().await.unwrap();
    phone.close().await.unwrap();
    drop(driver);
    let _ = stop_server.send(());
    server.await.unwrap().unwrap();
}
