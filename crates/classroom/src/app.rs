//! The server: its configuration, its state, its routes, and serving them until shutdown.

use std::collections::{BTreeMap, HashSet};
use std::future::Future;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::routing::{get, post};
use hpl_playground::tasks::{self, Task};
use hpl_reader::Reader;
use hpl_words::Language;
use tokio::net::TcpListener;
use tower_http::limit::RequestBodyLimitLayer;

use crate::codes;
use crate::events::Events;
use crate::fleet::{Fleet, RobotSpec};
use crate::queue::ReadingQueue;
use crate::store::{Class, Group, Store, StoreError};
use crate::{api, pages, teacher};

/// The largest upload accepted: a phone photo is 2–8 MB.
pub const UPLOAD_LIMIT: usize = 20 * 1024 * 1024;

/// The group colours, in the order new groups get them: (catalogue word, `#rrggbb`).
pub const COLOURS: [(&str, &str); 8] = [
    ("red", "#d62728"),
    ("blue", "#1f77b4"),
    ("green", "#2ca02c"),
    ("orange", "#ff7f0e"),
    ("purple", "#9467bd"),
    ("yellow", "#e0b000"),
    ("pink", "#e377c2"),
    ("brown", "#8c564b"),
];

/// How the server is set up.
#[derive(Debug, Clone)]
pub struct Config {
    /// The data folder (database and photos).
    pub data_dir: PathBuf,
    /// A demo class of this many groups, each with a simulated robot.
    pub demo_groups: Option<usize>,
    /// The Thymios to drive (besides any demo robots).
    pub robots: Vec<RobotSpec>,
    /// How long a demo robot takes over a step.
    pub demo_step: Duration,
    /// Photos read at once.
    pub reading_workers: usize,
    /// Photos accepted for reading at once (being read or waiting); one more is answered 503.
    pub reading_queue: usize,
    /// The language of a new class.
    pub language: Language,
    /// The start of the URLs printed and put in QR codes (`http://192.168.1.20:8080`); the
    /// phones must reach the server there.
    pub public_url: String,
    /// The teacher's token; a new random one when `None`.
    pub token: Option<String>,
}

impl Config {
    /// A configuration with the defaults, serving from `data_dir` at `public_url`.
    pub fn new(data_dir: PathBuf, public_url: String) -> Config {
        Config {
            data_dir,
            demo_groups: None,
            robots: Vec::new(),
            demo_step: crate::fleet::DEMO_STEP,
            reading_workers: std::thread::available_parallelism().map_or(2, |n| n.get()),
            reading_queue: 64,
            language: Language::En,
            public_url,
            token: None,
        }
    }
}

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ServeError {
    /// The data folder's store failed.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The embedded tasks are broken (a bug the tests catch).
    #[error(transparent)]
    Tasks(#[from] tasks::TaskError),
}

/// What every request handler shares.
pub struct AppState {
    /// The class database.
    pub store: Arc<Store>,
    /// The robots.
    pub fleet: Fleet,
    /// What happens, for live pages.
    pub events: Events,
    /// The photo reader (the one the CLI uses).
    pub reader: Arc<Reader>,
    /// The reading queue.
    pub queue: ReadingQueue,
    /// The teacher's token.
    pub token: String,
    /// The class being taught.
    pub class: Mutex<Class>,
    /// Groups with an upload being read (one at a time per group).
    pub uploading: Mutex<HashSet<i64>>,
    /// The tasks, in teaching order.
    pub tasks: Vec<Task>,
    /// See [`Config::public_url`].
    pub public_url: String,
    /// Rendered map pictures by task id (PNG), made once.
    pub map_pictures: Mutex<BTreeMap<String, Arc<Vec<u8>>>>,
    /// Becomes `true` when the server shuts down: the live pages' streams end, so that the
    /// server does not wait for phones to close them.
    pub closing: tokio::sync::watch::Sender<bool>,
}

impl std::fmt::Debug for AppState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AppState").finish_non_exhaustive()
    }
}

impl AppState {
    /// The class, as it is now.
    pub fn class(&self) -> Class {
        crate::lock(&self.class).clone()
    }

    /// The class's language.
    pub fn class_language(&self) -> Language {
        self.class().language.parse().unwrap_or(Language::En)
    }

    /// The language a group's pages use: its own, else the class's.
    pub fn language_of(&self, group: &Group) -> Language {
        group
            .language
            .as_deref()
            .or(Some(self.class().language.as_str()))
            .and_then(|code| code.parse().ok())
            .unwrap_or(Language::En)
    }

    /// The task `id`, or the first when it is unknown (a task removed from the list).
    pub fn task(&self, id: &str) -> &Task {
        self.tasks
            .iter()
            .find(|t| t.id == id)
            .unwrap_or(&self.tasks[0])
    }

    /// The task after `id` in teaching order.
    pub fn next_task(&self, id: &str) -> Option<&Task> {
        let i = self.tasks.iter().position(|t| t.id == id)?;
        self.tasks.get(i + 1)
    }

    /// A group's page, for QR codes.
    pub fn join_url(&self, group: &Group) -> String {
        format!("{}/g/{}", self.public_url, group.code)
    }

    /// The teacher's page with the token.
    pub fn teacher_url(&self) -> String {
        format!("{}/teacher?token={}", self.public_url, self.token)
    }
}

/// The classroom server, ready to serve.
#[derive(Debug, Clone)]
pub struct App {
    state: Arc<AppState>,
}

impl App {
    /// Opens the data folder, sets up the class (the demo class with `demo_groups`), starts a
    /// driver for every robot. Must be called within a tokio runtime.
    ///
    /// # Errors
    /// [`ServeError`] when the store cannot be opened.
    pub fn start(config: Config, reader: Reader) -> Result<App, ServeError> {
        let store = Arc::new(Store::open(&config.data_dir)?);
        let interrupted = store.end_interrupted_runs()?;
        if interrupted > 0 {
            eprintln!(
                "hpl serve: {interrupted} run(s) were cut short when the server last stopped; they are marked stopped"
            );
        }
        let tasks = tasks::all()?;
        let first_task = tasks.first().map(|t| t.id.clone()).unwrap_or_default();
        let language = config.language;
        let mut specs = config.robots.clone();
        let class = match config.demo_groups {
            Some(n) => {
                let class = match store.classes()?.into_iter().rfind(|c| c.demo) {
                    Some(class) => class,
                    None => store.add_class("Demo", language.code(), true)?,
                };
                let groups = store.groups(class.id)?;
                for i in groups.len()..n {
                    add_group(&store, &class, i, &first_task, language)?;
                }
                for (i, group) in store.groups(class.id)?.iter().enumerate().take(n) {
                    let robot = RobotSpec::demo(i + 1);
                    if group.robot.as_deref() != Some(robot.key.as_str()) {
                        store.pair(group.id, Some(&robot.key))?;
                    }
                    specs.push(robot);
                }
                class
            }
            None => match store.classes()?.into_iter().rfind(|c| !c.demo) {
                Some(class) => class,
                None => store.add_class("Class", language.code(), false)?,
            },
        };
        let events = Events::default();
        let fleet = Fleet::start(specs, Arc::clone(&store), events.clone(), config.demo_step);
        let state = AppState {
            store,
            fleet,
            events,
            reader: Arc::new(reader),
            queue: ReadingQueue::new(config.reading_workers, config.reading_queue),
            token: config.token.clone().unwrap_or_else(codes::token),
            class: Mutex::new(class),
            uploading: Mutex::new(HashSet::new()),
            tasks,
            public_url: config.public_url.trim_end_matches('/').to_owned(),
            map_pictures: Mutex::new(BTreeMap::new()),
            closing: tokio::sync::watch::channel(false).0,
        };
        Ok(App {
            state: Arc::new(state),
        })
    }

    /// The shared state (for tests and the command that prints the URLs).
    pub fn state(&self) -> &Arc<AppState> {
        &self.state
    }

    /// The teacher's URL with the token.
    pub fn teacher_url(&self) -> String {
        self.state.teacher_url()
    }

    /// The class's groups with their join URLs, in board order.
    ///
    /// # Errors
    /// The store's errors.
    pub fn groups(&self) -> Result<Vec<(Group, String)>, StoreError> {
        let class = self.state.class();
        Ok(self
            .state
            .store
            .groups(class.id)?
            .into_iter()
            .map(|g| {
                let url = self.state.join_url(&g);
                (g, url)
            })
            .collect())
    }

    /// Every route.
    pub fn router(&self) -> Router {
        let upload = Router::new()
            .route("/api/groups/{code}/photos", post(api::upload_photo))
            .layer(DefaultBodyLimit::disable())
            .layer(RequestBodyLimitLayer::new(UPLOAD_LIMIT))
            .layer(axum::middleware::map_response(
                crate::guard::too_large_as_json,
            ));
        Router::new()
            .merge(upload)
            .route("/", get(pages::home))
            .route("/join", get(pages::join_form).post(pages::join))
            .route("/g/{code}", get(pages::group_by_link))
            .route("/assets/{name}", get(pages::asset))
            .route("/maps/{task}", get(api::task_map))
            .route("/api/groups/{code}", get(api::group))
            .route("/api/groups/{code}/events", get(api::group_events))
            .route("/api/groups/{code}/stop", post(api::stop))
            .route("/api/groups/{code}/next-task", post(api::next_task))
            .route("/api/groups/{code}/attempts/{id}", get(api::attempt))
            .route("/api/groups/{code}/attempts/{id}/photo", get(api::photo))
            .route(
                "/api/groups/{code}/attempts/{id}/preview",
                get(api::preview),
            )
            .route("/api/groups/{code}/attempts/{id}/run", post(api::run))
            .route(
                "/api/groups/{code}/attempts/{id}/corrections",
                post(api::correct),
            )
            .merge(teacher::routes())
            .fallback(pages::not_found)
            .layer(axum::middleware::from_fn(crate::guard::check_origin))
            .layer(tower_http::catch_panic::CatchPanicLayer::custom(
                crate::guard::panic_response,
            ))
            .with_state(Arc::clone(&self.state))
    }

    /// Serves on `listener` until `shutdown` resolves. Then every robot is stopped at once,
    /// the live pages' streams end, requests under way are answered, and the drivers are
    /// waited for up to two seconds to confirm their robots stopped.
    ///
    /// # Errors
    /// The listener's I/O errors.
    pub async fn serve(
        self,
        listener: TcpListener,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> std::io::Result<()> {
        let router = self.router();
        let state = Arc::clone(&self.state);
        let served = axum::serve(listener, router)
            .with_graceful_shutdown(async move {
                shutdown.await;
                state.fleet.stop_all();
                state.closing.send_replace(true);
            })
            .await;
        self.state.fleet.shut_down(Duration::from_secs(2)).await;
        served
    }
}

/// Adds the `i`-th group (from 0) of a class, named by its colour in `language`.
pub fn add_group(
    store: &Store,
    class: &Class,
    i: usize,
    task: &str,
    language: Language,
) -> Result<Group, StoreError> {
    let (word, colour) = COLOURS[i % COLOURS.len()];
    let mut name = hpl_words::message(language, &format!("web-colour-{word}"), &[]);
    if i >= COLOURS.len() {
        name = format!("{name}-{}", i / COLOURS.len() + 1);
    }
    // A drawn code that is taken already is drawn again.
    loop {
        match store.add_group(class.id, &name, colour, &codes::join_code(), task) {
            Err(StoreError::Sql(rusqlite::Error::SqliteFailure(e, _)))
                if e.code == rusqlite::ErrorCode::ConstraintViolation => {}
            other => return other,
        }
    }
}
