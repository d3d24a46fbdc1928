//! The class's data in SQLite: the class, its groups and their robots, the attempts (photo,
//! reading, corrections, results) and the glyphs read from each photo.
//!
//! The database is one file, `classroom.sqlite`, in the data folder; photos are files beside it
//! in `photos/`, named by the SHA-256 of their bytes (never by a name a phone sent). The schema
//! is versioned with SQLite's `user_version`: [`MIGRATIONS`] are applied in order, each in its
//! own transaction, so an older data folder is brought up to date when the server starts.
//!
//! rusqlite is synchronous; the server calls the store from blocking tasks.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};
use std::time::{SystemTime, UNIX_EPOCH};

use rusqlite::{Connection, OptionalExtension, params};
use serde::Serialize;
use sha2::{Digest, Sha256};

/// The schema, one migration per version (version = index + 1).
pub const MIGRATIONS: &[&str] = &[r#"
CREATE TABLE classes (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL,
    language TEXT NOT NULL,
    demo INTEGER NOT NULL DEFAULT 0,
    created INTEGER NOT NULL
);
CREATE TABLE groups (
    id INTEGER PRIMARY KEY,
    class_id INTEGER NOT NULL REFERENCES classes(id) ON DELETE CASCADE,
    position INTEGER NOT NULL,
    name TEXT NOT NULL,
    colour TEXT NOT NULL,
    code TEXT NOT NULL UNIQUE,
    language TEXT,
    task TEXT NOT NULL,
    robot TEXT
);
CREATE TABLE photos (
    hash TEXT PRIMARY KEY,
    format TEXT NOT NULL,
    bytes INTEGER NOT NULL,
    created INTEGER NOT NULL
);
CREATE TABLE attempts (
    id INTEGER PRIMARY KEY,
    group_id INTEGER NOT NULL REFERENCES groups(id) ON DELETE CASCADE,
    task TEXT NOT NULL,
    photo TEXT NOT NULL REFERENCES photos(hash),
    reading TEXT NOT NULL,
    program TEXT NOT NULL,
    state TEXT NOT NULL,
    robot TEXT,
    result TEXT,
    energy INTEGER,
    passed INTEGER,
    created INTEGER NOT NULL,
    finished INTEGER
);
CREATE INDEX attempts_by_group ON attempts(group_id, id);
CREATE TABLE corrections (
    id INTEGER PRIMARY KEY,
    attempt_id INTEGER NOT NULL REFERENCES attempts(id) ON DELETE CASCADE,
    position INTEGER NOT NULL,
    read_as TEXT NOT NULL,
    corrected_to TEXT,
    created INTEGER NOT NULL
);
CREATE TABLE glyphs (
    attempt_id INTEGER NOT NULL REFERENCES attempts(id) ON DELETE CASCADE,
    position INTEGER NOT NULL,
    read_as TEXT NOT NULL,
    confidence REAL NOT NULL,
    mask BLOB NOT NULL,
    PRIMARY KEY (attempt_id, position)
);
"#];

/// What can go wrong with the store.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StoreError {
    /// SQLite failed.
    #[error("the class database: {0}")]
    Sql(#[from] rusqlite::Error),
    /// A file of the data folder could not be read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        error: std::io::Error,
    },
    /// The database was written by a newer HPL.
    #[error("the class database is at version {found}, newer than this HPL knows ({known})")]
    TooNew {
        /// Its version.
        found: i64,
        /// The newest this build knows.
        known: i64,
    },
    /// A stored value does not parse (a bug or a hand-edited database).
    #[error("the class database holds a broken value: {0}")]
    Broken(String),
}

/// One class.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Class {
    /// Its id.
    pub id: i64,
    /// Its name.
    pub name: String,
    /// Its language's code (`en`, `fr`, `de`, `it`).
    pub language: String,
    /// A demo class (its robots are simulated).
    pub demo: bool,
}

/// One group of children.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Group {
    /// Its id.
    pub id: i64,
    /// The class it is in.
    pub class_id: i64,
    /// Its place on the teacher's board.
    pub position: i64,
    /// Its name.
    pub name: String,
    /// Its colour, `#rrggbb`.
    pub colour: String,
    /// The join code.
    pub code: String,
    /// Its own language, when not the class's.
    pub language: Option<String>,
    /// The task it is working on.
    pub task: String,
    /// The robot paired with it (a robot key, see `crate::robots`).
    pub robot: Option<String>,
}

/// One photo of a group's program and what became of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Attempt {
    /// Its id.
    pub id: i64,
    /// The group.
    pub group_id: i64,
    /// The task it was made for.
    pub task: String,
    /// The photo's content hash.
    pub photo: String,
    /// The reading as `hpl read --json` gives it (JSON text).
    pub reading: String,
    /// The program after the children's corrections (symbol ids, space-separated).
    pub program: String,
    /// `read`, `running`, `done`, `stopped` or `failed`.
    pub state: String,
    /// The robot it ran on.
    pub robot: Option<String>,
    /// The run's verdict (JSON text), when it ran.
    pub result: Option<String>,
    /// Energy used, when it ran.
    pub energy: Option<i64>,
    /// Whether the task was passed, when it ran.
    pub passed: Option<bool>,
    /// When it was made, seconds since 1970.
    pub created: i64,
    /// When its run ended.
    pub finished: Option<i64>,
}

/// A child's correction of one symbol.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correction {
    /// The symbol's position (0-based, in the reading).
    pub position: i64,
    /// What the reader said.
    pub read_as: String,
    /// What the child chose; `None` for "not an arrow".
    pub corrected_to: Option<String>,
}

/// A glyph the class has labelled: read and then confirmed by running, or corrected.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledGlyph {
    /// The attempt it comes from.
    pub attempt_id: i64,
    /// Its position in the reading.
    pub position: i64,
    /// Its label: a symbol id.
    pub label: String,
    /// Whether a child corrected it (otherwise confirmed as read).
    pub corrected: bool,
    /// The glyph's mask as PNG (255 = ink).
    pub mask_png: Vec<u8>,
}

/// The class database and the photo folder.
#[derive(Debug)]
pub struct Store {
    connection: Mutex<Connection>,
    photos: PathBuf,
}

/// Seconds since 1970.
pub fn now() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0)
}

/// The SHA-256 of `bytes`, in lower-case hex.
pub fn content_hash(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |error| StoreError::Io {
        path: path.to_path_buf(),
        error,
    }
}

const GROUP_COLUMNS: &str = "id, class_id, position, name, colour, code, language, task, robot";
const ATTEMPT_COLUMNS: &str = "id, group_id, task, photo, reading, program, state, robot, result, \
                               energy, passed, created, finished";

fn group_row(row: &rusqlite::Row<'_>) -> rusqlite::Result<Group> {
    Ok(Group {
        id: row.get(0)?,
        class_id: row.get(1)?,
        position: row.get(2)?,
        name: row.get(3)?,
        colour: row.get(4)?,
        code: row.get(5)?,
        language: row.get(6)?,
        task: row.get(7)?,
        robot: row.get(8)?,
    })
}

fn attempt_row(row: &rusqlite::Row<'_>) -> rusqlite::Result<Attempt> {
    Ok(Attempt {
        id: row.get(0)?,
        group_id: row.get(1)?,
        task: row.get(2)?,
        photo: row.get(3)?,
        reading: row.get(4)?,
        program: row.get(5)?,
        state: row.get(6)?,
        robot: row.get(7)?,
        result: row.get(8)?,
        energy: row.get(9)?,
        passed: row.get::<_, Option<i64>>(10)?.map(|p| p != 0),
        created: row.get(11)?,
        finished: row.get(12)?,
    })
}

/// A new attempt, as the upload makes it.
#[derive(Debug, Clone)]
pub struct NewAttempt<'a> {
    /// The group.
    pub group_id: i64,
    /// Its task.
    pub task: &'a str,
    /// The photo's bytes (stored by their hash).
    pub photo: &'a [u8],
    /// `jpeg` or `png`.
    pub format: &'a str,
    /// The reading's JSON.
    pub reading: &'a str,
    /// The program as read.
    pub program: &'a str,
    /// The glyphs: (symbol id read, confidence, mask PNG).
    pub glyphs: Vec<(&'static str, f64, Vec<u8>)>,
}

impl Store {
    /// Opens (or creates) the store in `dir` and brings its schema up to date.
    ///
    /// # Errors
    /// [`StoreError::Io`] when the folder cannot be made, [`StoreError::Sql`] when the
    /// database cannot be opened or migrated, [`StoreError::TooNew`] for a newer schema.
    pub fn open(dir: &Path) -> Result<Store, StoreError> {
        let photos = dir.join("photos");
        std::fs::create_dir_all(&photos).map_err(io(&photos))?;
        let connection = Connection::open(dir.join("classroom.sqlite"))?;
        connection.pragma_update(None, "foreign_keys", true)?;
        connection.pragma_update(None, "journal_mode", "WAL")?;
        connection.busy_timeout(std::time::Duration::from_secs(5))?;
        let store = Store {
            connection: Mutex::new(connection),
            photos,
        };
        store.migrate()?;
        Ok(store)
    }

    fn db(&self) -> MutexGuard<'_, Connection> {
        // A panic while the lock was held leaves SQLite consistent (each change is one
        // statement or one transaction), so a poisoned lock is taken over.
        self.connection
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The schema's version (the number of migrations applied).
    pub fn version(&self) -> Result<i64, StoreError> {
        Ok(self
            .db()
            .pragma_query_value(None, "user_version", |r| r.get(0))?)
    }

    fn migrate(&self) -> Result<(), StoreError> {
        let mut db = self.db();
        let found: i64 = db.pragma_query_value(None, "user_version", |r| r.get(0))?;
        let known = MIGRATIONS.len() as i64;
        if found > known {
            return Err(StoreError::TooNew { found, known });
        }
        for (i, migration) in MIGRATIONS.iter().enumerate().skip(found as usize) {
            let tx = db.transaction()?;
            tx.execute_batch(migration)?;
            tx.pragma_update(None, "user_version", i as i64 + 1)?;
            tx.commit()?;
        }
        Ok(())
    }

    /// Every class, oldest first.
    pub fn classes(&self) -> Result<Vec<Class>, StoreError> {
        let db = self.db();
        let mut statement =
            db.prepare("SELECT id, name, language, demo FROM classes ORDER BY id")?;
        let rows = statement.query_map([], |row| {
            Ok(Class {
                id: row.get(0)?,
                name: row.get(1)?,
                language: row.get(2)?,
                demo: row.get::<_, i64>(3)? != 0,
            })
        })?;
        Ok(rows.collect::<Result<_, _>>()?)
    }

    /// Makes a class.
    pub fn add_class(&self, name: &str, language: &str, demo: bool) -> Result<Class, StoreError> {
        let db = self.db();
        db.execute(
            "INSERT INTO classes (name, language, demo, created) VALUES (?1, ?2, ?3, ?4)",
            params![name, language, demo as i64, now()],
        )?;
        Ok(Class {
            id: db.last_insert_rowid(),
            name: name.to_string(),
            language: language.to_string(),
            demo,
        })
    }

    /// Sets a class's language.
    pub fn set_class_language(&self, class_id: i64, language: &str) -> Result<(), StoreError> {
        self.db().execute(
            "UPDATE classes SET language = ?2 WHERE id = ?1",
            params![class_id, language],
        )?;
        Ok(())
    }

    /// Deletes a class, its groups and attempts, and the photos no other class uses.
    pub fn delete_class(&self, class_id: i64) -> Result<usize, StoreError> {
        let orphans: Vec<String> = {
            let mut db = self.db();
            let tx = db.transaction()?;
            tx.execute("DELETE FROM classes WHERE id = ?1", params![class_id])?;
            let orphans = {
                let mut statement = tx.prepare(
                    "SELECT hash FROM photos WHERE hash NOT IN (SELECT photo FROM attempts)",
                )?;
                statement
                    .query_map([], |r| r.get(0))?
                    .collect::<Result<Vec<String>, _>>()?
            };
            tx.execute(
                "DELETE FROM photos WHERE hash NOT IN (SELECT photo FROM attempts)",
                [],
            )?;
            tx.commit()?;
            orphans
        };
        for hash in &orphans {
            for path in [self.photo_path(hash), self.view_path(hash)] {
                match std::fs::remove_file(&path) {
                    Ok(()) => {}
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                    Err(e) => return Err(io(&path)(e)),
                }
            }
        }
        Ok(orphans.len())
    }

    /// Adds a group to a class, last on the board.
    pub fn add_group(
        &self,
        class_id: i64,
        name: &str,
        colour: &str,
        code: &str,
        task: &str,
    ) -> Result<Group, StoreError> {
        let db = self.db();
        let position: i64 = db.query_row(
            "SELECT COALESCE(MAX(position), 0) + 1 FROM groups WHERE class_id = ?1",
            params![class_id],
            |r| r.get(0),
        )?;
        db.execute(
            "INSERT INTO groups (class_id, position, name, colour, code, task) \
             VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
            params![class_id, position, name, colour, code, task],
        )?;
        let id = db.last_insert_rowid();
        drop(db);
        self.group(id)?
            .ok_or_else(|| StoreError::Broken(format!("group {id} vanished")))
    }

    /// The groups of a class, in board order.
    pub fn groups(&self, class_id: i64) -> Result<Vec<Group>, StoreError> {
        let db = self.db();
        let mut statement = db.prepare(&format!(
            "SELECT {GROUP_COLUMNS} FROM groups WHERE class_id = ?1 ORDER BY position, id"
        ))?;
        let rows = statement.query_map(params![class_id], group_row)?;
        Ok(rows.collect::<Result<_, _>>()?)
    }

    /// A group by id.
    pub fn group(&self, id: i64) -> Result<Option<Group>, StoreError> {
        Ok(self
            .db()
            .query_row(
                &format!("SELECT {GROUP_COLUMNS} FROM groups WHERE id = ?1"),
                params![id],
                group_row,
            )
            .optional()?)
    }

    /// A group by its join code.
    pub fn group_by_code(&self, code: &str) -> Result<Option<Group>, StoreError> {
        Ok(self
            .db()
            .query_row(
                &format!("SELECT {GROUP_COLUMNS} FROM groups WHERE code = ?1"),
                params![code],
                group_row,
            )
            .optional()?)
    }

    /// Sets a group's task.
    pub fn set_task(&self, group_id: i64, task: &str) -> Result<(), StoreError> {
        self.db().execute(
            "UPDATE groups SET task = ?2 WHERE id = ?1",
            params![group_id, task],
        )?;
        Ok(())
    }

    /// Pairs a group with a robot (or none); a robot is paired with one group at most, so it
    /// is taken from any other group.
    pub fn pair(&self, group_id: i64, robot: Option<&str>) -> Result<(), StoreError> {
        let mut db = self.db();
        let tx = db.transaction()?;
        if let Some(robot) = robot {
            tx.execute(
                "UPDATE groups SET robot = NULL WHERE robot = ?1",
                params![robot],
            )?;
        }
        tx.execute(
            "UPDATE groups SET robot = ?2 WHERE id = ?1",
            params![group_id, robot],
        )?;
        tx.commit()?;
        Ok(())
    }

    /// The group a robot is paired with.
    pub fn paired_group(&self, robot: &str) -> Result<Option<i64>, StoreError> {
        Ok(self
            .db()
            .query_row(
                "SELECT id FROM groups WHERE robot = ?1",
                params![robot],
                |r| r.get(0),
            )
            .optional()?)
    }

    /// Sets a group's own language (`None`: the class's).
    pub fn set_group_language(
        &self,
        group_id: i64,
        language: Option<&str>,
    ) -> Result<(), StoreError> {
        self.db().execute(
            "UPDATE groups SET language = ?2 WHERE id = ?1",
            params![group_id, language],
        )?;
        Ok(())
    }

    /// Renames a group and sets its colour.
    pub fn rename_group(&self, group_id: i64, name: &str, colour: &str) -> Result<(), StoreError> {
        self.db().execute(
            "UPDATE groups SET name = ?2, colour = ?3 WHERE id = ?1",
            params![group_id, name, colour],
        )?;
        Ok(())
    }

    /// Where a photo's file is.
    pub fn photo_path(&self, hash: &str) -> PathBuf {
        self.photos.join(hash)
    }

    /// Where the picture of a photo that the pages show is (the reader's working copy, JPEG).
    pub fn view_path(&self, hash: &str) -> PathBuf {
        self.photos.join(format!("{hash}.view.jpg"))
    }

    /// Keeps the picture the pages show of the photo `hash`.
    pub fn save_view(&self, hash: &str, jpeg: &[u8]) -> Result<(), StoreError> {
        let path = self.view_path(hash);
        std::fs::write(&path, jpeg).map_err(io(&path))
    }

    /// Stores the photo (once per content) and the attempt with its glyphs; the new attempt.
    pub fn add_attempt(&self, new: &NewAttempt<'_>) -> Result<Attempt, StoreError> {
        let hash = content_hash(new.photo);
        let path = self.photo_path(&hash);
        if !path.exists() {
            // Written whole under a temporary name, then renamed: a crash leaves no half photo.
            let partial = self.photos.join(format!("{hash}.partial"));
            std::fs::write(&partial, new.photo).map_err(io(&partial))?;
            std::fs::rename(&partial, &path).map_err(io(&path))?;
        }
        let id = {
            let mut db = self.db();
            let tx = db.transaction()?;
            tx.execute(
                "INSERT OR IGNORE INTO photos (hash, format, bytes, created) VALUES (?1, ?2, ?3, ?4)",
                params![hash, new.format, new.photo.len() as i64, now()],
            )?;
            tx.execute(
                "INSERT INTO attempts (group_id, task, photo, reading, program, state, created) \
                 VALUES (?1, ?2, ?3, ?4, ?5, 'read', ?6)",
                params![
                    new.group_id,
                    new.task,
                    hash,
                    new.reading,
                    new.program,
                    now()
                ],
            )?;
            let id = tx.last_insert_rowid();
            for (position, (read_as, confidence, mask)) in new.glyphs.iter().enumerate() {
                tx.execute(
                    "INSERT INTO glyphs (attempt_id, position, read_as, confidence, mask) \
                     VALUES (?1, ?2, ?3, ?4, ?5)",
                    params![id, position as i64, read_as, confidence, mask],
                )?;
            }
            tx.commit()?;
            id
        };
        self.attempt(id)?
            .ok_or_else(|| StoreError::Broken(format!("attempt {id} vanished")))
    }

    /// An attempt by id.
    pub fn attempt(&self, id: i64) -> Result<Option<Attempt>, StoreError> {
        Ok(self
            .db()
            .query_row(
                &format!("SELECT {ATTEMPT_COLUMNS} FROM attempts WHERE id = ?1"),
                params![id],
                attempt_row,
            )
            .optional()?)
    }

    /// A group's attempts, oldest first.
    pub fn attempts(&self, group_id: i64) -> Result<Vec<Attempt>, StoreError> {
        let db = self.db();
        let mut statement = db.prepare(&format!(
            "SELECT {ATTEMPT_COLUMNS} FROM attempts WHERE group_id = ?1 ORDER BY id"
        ))?;
        let rows = statement.query_map(params![group_id], attempt_row)?;
        Ok(rows.collect::<Result<_, _>>()?)
    }

    /// Keeps a child's correction and the program it gives.
    pub fn correct(
        &self,
        attempt_id: i64,
        correction: &Correction,
        program: &str,
    ) -> Result<(), StoreError> {
        let mut db = self.db();
        let tx = db.transaction()?;
        tx.execute(
            "INSERT INTO corrections (attempt_id, position, read_as, corrected_to, created) \
             VALUES (?1, ?2, ?3, ?4, ?5)",
            params![
                attempt_id,
                correction.position,
                correction.read_as,
                correction.corrected_to,
                now()
            ],
        )?;
        tx.execute(
            "UPDATE attempts SET program = ?2 WHERE id = ?1",
            params![attempt_id, program],
        )?;
        tx.commit()?;
        Ok(())
    }

    /// The latest correction of each corrected position of an attempt.
    pub fn corrections(&self, attempt_id: i64) -> Result<Vec<Correction>, StoreError> {
        let db = self.db();
        let mut statement = db.prepare(
            "SELECT position, read_as, corrected_to FROM corrections c WHERE attempt_id = ?1 \
             AND id = (SELECT MAX(id) FROM corrections d WHERE d.attempt_id = c.attempt_id \
                       AND d.position = c.position) ORDER BY position",
        )?;
        let rows = statement.query_map(params![attempt_id], |row| {
            Ok(Correction {
                position: row.get(0)?,
                read_as: row.get(1)?,
                corrected_to: row.get(2)?,
            })
        })?;
        Ok(rows.collect::<Result<_, _>>()?)
    }

    /// Marks an attempt running on `robot`.
    pub fn start_run(&self, attempt_id: i64, robot: &str) -> Result<(), StoreError> {
        self.db().execute(
            "UPDATE attempts SET state = 'running', robot = ?2, result = NULL, energy = NULL, \
             passed = NULL, finished = NULL WHERE id = ?1",
            params![attempt_id, robot],
        )?;
        Ok(())
    }

    /// Records how an attempt's run ended.
    pub fn finish_run(
        &self,
        attempt_id: i64,
        state: &str,
        result: Option<&str>,
        energy: Option<i64>,
        passed: Option<bool>,
    ) -> Result<(), StoreError> {
        self.db().execute(
            "UPDATE attempts SET state = ?2, result = ?3, energy = ?4, passed = ?5, finished = ?6 \
             WHERE id = ?1",
            params![
                attempt_id,
                state,
                result,
                energy,
                passed.map(i64::from),
                now()
            ],
        )?;
        Ok(())
    }

    /// Runs left `running` by a server that stopped: they are `stopped` now (the robot's
    /// watchdog stopped the motors). How many there were.
    pub fn end_interrupted_runs(&self) -> Result<usize, StoreError> {
        Ok(self.db().execute(
            "UPDATE attempts SET state = 'stopped', finished = ?1 WHERE state = 'running'",
            params![now()],
        )?)
    }

    /// The glyphs a class labelled: every glyph of an attempt that ran (its reading
    /// confirmed), with the children's corrections applied; "not an arrow" is left out.
    pub fn labelled_glyphs(&self, class_id: i64) -> Result<Vec<LabelledGlyph>, StoreError> {
        let db = self.db();
        let mut statement = db.prepare(
            "SELECT g.attempt_id, g.position, g.read_as, g.mask, \
                    (SELECT c.corrected_to FROM corrections c WHERE c.attempt_id = g.attempt_id \
                     AND c.position = g.position ORDER BY c.id DESC LIMIT 1), \
                    (SELECT COUNT(*) FROM corrections c WHERE c.attempt_id = g.attempt_id \
                     AND c.position = g.position) \
             FROM glyphs g JOIN attempts a ON a.id = g.attempt_id \
             JOIN groups r ON r.id = a.group_id \
             WHERE r.class_id = ?1 AND a.state IN ('running', 'done', 'stopped') \
             ORDER BY g.attempt_id, g.position",
        )?;
        let rows = statement.query_map(params![class_id], |row| {
            let read_as: String = row.get(2)?;
            let corrected_to: Option<String> = row.get(4)?;
            let corrections: i64 = row.get(5)?;
            Ok((
                row.get::<_, i64>(0)?,
                row.get::<_, i64>(1)?,
                read_as,
                row.get::<_, Vec<u8>>(3)?,
                corrected_to,
                corrections,
            ))
        })?;
        let mut glyphs = Vec::new();
        for row in rows {
            let (attempt_id, position, read_as, mask_png, corrected_to, corrections) = row?;
            let (label, corrected) = if corrections == 0 {
                (read_as, false)
            } else {
                match corrected_to {
                    Some(label) => (label, true),
                    None => continue,
                }
            };
            glyphs.push(LabelledGlyph {
                attempt_id,
                position,
                label,
                corrected,
                mask_png,
            });
        }
        Ok(glyphs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn store() -> (tempfile::TempDir, Store) {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        (dir, store)
    }

    #[test]
    fn a_new_folder_gets_the_whole_schema_and_reopening_keeps_it() {
        let (dir, store) = store();
        assert_eq!(store.version().unwrap(), MIGRATIONS.len() as i64);
        let class = store.add_class("4b", "fr", false).unwrap();
        drop(store);
        let again = Store::open(dir.path()).unwrap();
        assert_eq!(again.classes().unwrap(), vec![class]);
    }

    #[test]
    fn a_newer_schema_is_refused() {
        let (dir, store) = store();
        store.db().pragma_update(None, "user_version", 99).unwrap();
        drop(store);
        let err = Store::open(dir.path()).unwrap_err();
        assert!(matches!(err, StoreError::TooNew { found: 99, .. }), "{err}");
    }

    fn attempt(store: &Store, group: &Group, photo: &[u8]) -> Attempt {
        store
            .add_attempt(&NewAttempt {
                group_id: group.id,
                task: &group.task,
                photo,
                format: "png",
                reading: "{}",
                program: "up rotate_left",
                glyphs: vec![("up", 0.99, vec![1, 2]), ("rotate_left", 0.6, vec![3])],
            })
            .unwrap()
    }

    #[test]
    fn a_photo_is_kept_once_by_its_content_and_deleted_with_its_class() {
        let (_dir, store) = store();
        let class = store.add_class("4b", "en", false).unwrap();
        let group = store
            .add_group(class.id, "Red", "#d62728", "ABC234", "first-steps")
            .unwrap();
        let a = attempt(&store, &group, b"same bytes");
        let b = attempt(&store, &group, b"same bytes");
        assert_eq!(a.photo, b.photo);
        assert_eq!(a.photo, content_hash(b"same bytes"));
        let files = std::fs::read_dir(&store.photos).unwrap().count();
        assert_eq!(files, 1);
        assert_eq!(store.attempts(group.id).unwrap().len(), 2);
        assert_eq!(store.delete_class(class.id).unwrap(), 1);
        assert!(store.group(group.id).unwrap().is_none());
        assert!(store.attempt(a.id).unwrap().is_none());
        assert_eq!(std::fs::read_dir(&store.photos).unwrap().count(), 0);
    }

    #[test]
    fn labelled_glyphs_are_those_of_runs_with_the_latest_corrections() {
        let (_dir, store) = store();
        let class = store.add_class("4b", "en", false).unwrap();
        let group = store
            .add_group(class.id, "Red", "#d62728", "ABC234", "first-steps")
            .unwrap();
        let read_only = attempt(&store, &group, b"one");
        let ran = attempt(&store, &group, b"two");
        store
            .correct(
                ran.id,
                &Correction {
                    position: 1,
                    read_as: "rotate_left".into(),
                    corrected_to: None,
                },
                "up",
            )
            .unwrap();
        store
            .correct(
                ran.id,
                &Correction {
                    position: 1,
                    read_as: "rotate_left".into(),
                    corrected_to: Some("rotate_right".into()),
                },
                "up rotate_right",
            )
            .unwrap();
        store.start_run(ran.id, "demo:1").unwrap();
        store
            .finish_run(ran.id, "done", Some("{}"), Some(120), Some(true))
            .unwrap();
        let glyphs = store.labelled_glyphs(class.id).unwrap();
        let labels: Vec<(i64, &str, bool)> = glyphs
            .iter()
            .map(|g| (g.attempt_id, g.label.as_str(), g.corrected))
            .collect();
        assert_eq!(
            labels,
            vec![(ran.id, "up", false), (ran.id, "rotate_right", true)]
        );
        assert!(glyphs.iter().all(|g| g.attempt_id != read_only.id));
        assert_eq!(
            store.attempt(ran.id).unwrap().unwrap().program,
            "up rotate_right"
        );
    }

    #[test]
    fn a_robot_is_paired_with_one_group_at_most() {
        let (_dir, store) = store();
        let class = store.add_class("4b", "en", false).unwrap();
        let red = store
            .add_group(class.id, "Red", "#d62728", "AAA222", "t")
            .unwrap();
        let blue = store
            .add_group(class.id, "Blue", "#1f77b4", "BBB333", "t")
            .unwrap();
        store.pair(red.id, Some("demo:1")).unwrap();
        store.pair(blue.id, Some("demo:1")).unwrap();
        assert_eq!(store.group(red.id).unwrap().unwrap().robot, None);
        assert_eq!(
            store.group(blue.id).unwrap().unwrap().robot.as_deref(),
            Some("demo:1")
        );
        assert_eq!(blue.position, 2);
    }

    #[test]
    fn runs_left_running_end_as_stopped() {
        let (_dir, store) = store();
        let class = store.add_class("4b", "en", false).unwrap();
        let group = store
            .add_group(class.id, "Red", "#d62728", "AAA222", "t")
            .unwrap();
        let a = attempt(&store, &group, b"x");
        store.start_run(a.id, "demo:1").unwrap();
        assert_eq!(store.end_interrupted_runs().unwrap(), 1);
        assert_eq!(store.attempt(a.id).unwrap().unwrap().state, "stopped");
    }
}
