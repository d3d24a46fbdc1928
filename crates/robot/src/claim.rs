//! One program per robot at a time: a [`Claim`] on a robot, held for the length of a run by
//! an `hpl` process or the web app.
//!
//! A claim is an advisory lock ([`File::try_lock`], `flock` on Unix) on a file named after
//! the robot in a folder every `hpl` process on this computer shares ([`claims_dir`]). The
//! kernel drops the lock when its process ends, however it ends, so a crashed owner never
//! holds a robot. The file says who holds it (process id, what it does, since when), for the
//! refusal to quote; it is only believed while the lock is held.
//!
//! A claim only binds the processes of one computer. A run from elsewhere shows on the robot
//! itself: [`crate::runner::running_program`] sees the step program running, and a run that
//! finds it refuses to start too.
//!
//! The robot is named by [`claim_key`]: the link's address with its host resolved (so that
//! `localhost` and `127.0.0.1` are one robot) or its device path made canonical, and the node
//! id.

use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::net::ToSocketAddrs;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use crate::address::RobotAddress;
use crate::error::{Error, Result};

/// The environment variable that names the claims folder instead of the default.
pub const CLAIMS_DIR_ENV: &str = "HPL_CLAIMS_DIR";

/// The folder of claim files: `$HPL_CLAIMS_DIR`, else `hpl-claims` in the system's temporary
/// folder, shared by every user of the computer (the web app may run as another user than a
/// teacher's terminal).
pub fn claims_dir() -> PathBuf {
    std::env::var_os(CLAIMS_DIR_ENV)
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("hpl-claims"))
}

/// The name a robot is claimed by: `tcp:IP:PORT#N` with the host resolved, or
/// `serial:CANONICAL_PATH#N`.
pub fn claim_key(link: &RobotAddress, node: u16) -> String {
    let link = match link {
        RobotAddress::Tcp { host, port } => (host.as_str(), *port)
            .to_socket_addrs()
            .ok()
            .and_then(|mut addrs| addrs.next())
            .map(|a| match a {
                std::net::SocketAddr::V4(v4) => format!("tcp:{}:{}", v4.ip(), v4.port()),
                std::net::SocketAddr::V6(v6) => format!("tcp:[{}]:{}", v6.ip(), v6.port()),
            })
            .unwrap_or_else(|| link.to_string()),
        RobotAddress::Serial { path } => match fs::canonicalize(path) {
            Ok(p) => format!("serial:{}", p.display()),
            Err(_) => link.to_string(),
        },
    };
    format!("{link}#{node}")
}

/// Who holds a robot, as its claim file says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Holder {
    /// The holding process's id.
    pub pid: u32,
    /// What it does with the robot (`hpl run`, `hpl calibrate`, the web app, …).
    pub doing: String,
    /// When it took the robot, in seconds since 1970.
    pub since_unix: u64,
}

impl Holder {
    /// The holder in words: `hpl run (process 1234) for 12 s`.
    pub fn describe(&self) -> String {
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        format!(
            "{} (process {}) holds it, for {} s",
            self.doing,
            self.pid,
            now.saturating_sub(self.since_unix)
        )
    }

    fn to_text(&self) -> String {
        format!("{}\n{}\n{}\n", self.pid, self.since_unix, self.doing)
    }

    fn from_text(text: &str) -> Option<Holder> {
        let mut lines = text.lines();
        Some(Holder {
            pid: lines.next()?.trim().parse().ok()?,
            since_unix: lines.next()?.trim().parse().ok()?,
            doing: lines.next()?.trim().to_owned(),
        })
    }
}

/// A robot held by this process until the claim is dropped. See the [module docs](self).
#[derive(Debug)]
pub struct Claim {
    key: String,
    path: PathBuf,
    // Holds the lock; closing the file releases it.
    _file: File,
}

impl Claim {
    /// Takes the robot `key` ([`claim_key`]) for `doing` (`"hpl run"`), or says who holds it.
    ///
    /// # Errors
    /// [`Error::Busy`] when another process holds it, [`Error::Claim`] when the claims folder
    /// or file cannot be used.
    pub fn acquire(key: &str, doing: &str) -> Result<Claim> {
        let path = claim_path(key)?;
        let mut file = open_claim_file(&path)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(Error::Busy {
                    robot: key.to_owned(),
                    holder: holder_words(read_holder(&mut file)),
                });
            }
            Err(TryLockError::Error(source)) => {
                return Err(claim_error(&path, source));
            }
        }
        let holder = Holder {
            pid: std::process::id(),
            doing: doing.to_owned(),
            since_unix: SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        };
        let written = file
            .set_len(0)
            .and_then(|()| file.seek(SeekFrom::Start(0)))
            .and_then(|_| file.write_all(holder.to_text().as_bytes()))
            .and_then(|()| file.flush());
        written.map_err(|e| claim_error(&path, e))?;
        Ok(Claim {
            key: key.to_owned(),
            path,
            _file: file,
        })
    }

    /// Who holds the robot `key`, if anyone does (without taking it).
    ///
    /// # Errors
    /// [`Error::Claim`] when the claims folder or file cannot be used.
    pub fn holder(key: &str) -> Result<Option<String>> {
        let path = claim_path(key)?;
        if !path.exists() {
            return Ok(None);
        }
        let mut file = open_claim_file(&path)?;
        match file.try_lock() {
            Ok(()) => Ok(None), // released when `file` closes
            Err(TryLockError::WouldBlock) => Ok(Some(holder_words(read_holder(&mut file)))),
            Err(TryLockError::Error(source)) => Err(claim_error(&path, source)),
        }
    }

    /// The robot held.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The claim file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

fn holder_words(holder: Option<Holder>) -> String {
    holder.map_or_else(|| "another process holds it".to_owned(), |h| h.describe())
}

fn read_holder(file: &mut File) -> Option<Holder> {
    let mut text = String::new();
    file.seek(SeekFrom::Start(0)).ok()?;
    file.read_to_string(&mut text).ok()?;
    Holder::from_text(&text)
}

/// The claim file of `key`, its folder created (shared, sticky) if needed.
fn claim_path(key: &str) -> Result<PathBuf> {
    let dir = claims_dir();
    if !dir.is_dir() {
        fs::create_dir_all(&dir).map_err(|e| claim_error(&dir, e))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            // Every user may claim, nobody may remove another's file (as /tmp).
            let _ = fs::set_permissions(&dir, fs::Permissions::from_mode(0o1777));
        }
    }
    let name: String = key
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    Ok(dir.join(format!("{name}.claim")))
}

fn open_claim_file(path: &Path) -> Result<File> {
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| claim_error(path, e))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = file.set_permissions(fs::Permissions::from_mode(0o666));
    }
    Ok(file)
}

fn claim_error(path: &Path, source: std::io::Error) -> Error {
    Error::Claim {
        path: path.display().to_string(),
        source,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_claim_is_refused_and_names_the_holder() {
        let dir = std::env::temp_dir().join(format!("hpl-claims-test-{}", std::process::id()));
        // SAFETY of the test: the variable is read only by this crate's claim functions, and
        // this is the only test that sets it.
        unsafe { std::env::set_var(CLAIMS_DIR_ENV, &dir) };
        let key = claim_key(&"tcp:localhost:33334".parse().unwrap(), 2);
        assert_eq!(key, "tcp:127.0.0.1:33334#2");
        assert_eq!(Claim::holder(&key).unwrap(), None);
        let first = Claim::acquire(&key, "hpl run").unwrap();
        // A second open file description of the same file: flock refuses it, as it would
        // another process.
        let err = Claim::acquire(&key, "hpl run").unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, Error::Busy { .. }), "{msg}");
        assert!(
            msg.contains(&format!("hpl run (process {})", std::process::id())),
            "{msg}"
        );
        assert!(msg.contains("hpl stop tcp:127.0.0.1:33334#2"), "{msg}");
        assert!(Claim::holder(&key).unwrap().unwrap().contains("hpl run"));
        drop(first);
        assert_eq!(Claim::holder(&key).unwrap(), None);
        let again = Claim::acquire(&key, "hpl calibrate").unwrap();
        assert_eq!(again.key(), key);
        drop(again);
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn holder_text_round_trips() {
        let h = Holder {
            pid: 7,
            doing: "hpl run".into(),
            since_unix: 1_700_000_000,
        };
        assert_eq!(Holder::from_text(&h.to_text()), Some(h));
        assert_eq!(Holder::from_text("garbage"), None);
    }
}
