//! The class's robots by name: a small TOML file, so that a class says "robot blue" instead of
//! `tcp:192.168.1.20:33334#2`, and each robot's measured profile is found by its name.
//!
//! ```toml
//! # robots.toml: one table per robot
//! [blue]
//! address = "serial:/dev/ttyACM0"
//!
//! [red]
//! address = "tcp:127.0.0.1:33334#2"
//! profile = "profiles/red.json"   # optional; this is the default
//! ```
//!
//! The file is `$HPL_ROBOTS`, else `hpl/robots.toml` in `$XDG_CONFIG_HOME` (else
//! `~/.config`); a missing file is an empty roster. A robot's profile is the file its entry
//! names, else `profiles/NAME.json` next to the robots file, which is where `hpl calibrate`
//! writes it. The CLI and the web app read the same file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::address::NodeAddress;
use crate::error::{Error, Result};

/// The environment variable that names the robots file.
pub const ROBOTS_ENV: &str = "HPL_ROBOTS";

/// One robot of the roster.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RosterRobot {
    /// Its name, as the class calls it.
    pub name: String,
    /// Where it is.
    pub address: NodeAddress,
    /// Its profile file, as the entry gives it (relative to the robots file's folder).
    pub profile: Option<PathBuf>,
}

/// The robots file, read. See the [module docs](self).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Roster {
    /// The file it was read from (or would be).
    pub path: Option<PathBuf>,
    /// The robots, by name.
    pub robots: BTreeMap<String, RosterRobot>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    address: String,
    profile: Option<PathBuf>,
}

impl Roster {
    /// Where the robots file is looked for: `$HPL_ROBOTS`, else
    /// `$XDG_CONFIG_HOME/hpl/robots.toml`, else `~/.config/hpl/robots.toml`.
    pub fn default_path() -> Option<PathBuf> {
        if let Some(p) = std::env::var_os(ROBOTS_ENV) {
            return Some(PathBuf::from(p));
        }
        let config = std::env::var_os("XDG_CONFIG_HOME")
            .map(PathBuf::from)
            .filter(|p| p.is_absolute())
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")))?;
        Some(config.join("hpl").join("robots.toml"))
    }

    /// The roster at [`default_path`](Self::default_path); empty when there is no such file.
    ///
    /// # Errors
    /// As [`load`](Self::load).
    pub fn load_default() -> Result<Roster> {
        match Roster::default_path() {
            Some(path) if path.exists() => Roster::load(&path),
            path => Ok(Roster {
                path,
                robots: BTreeMap::new(),
            }),
        }
    }

    /// Reads a robots file.
    ///
    /// # Errors
    /// [`Error::Roster`] when it cannot be read, is not TOML of this shape, has a bad address
    /// or name, or names one robot twice.
    pub fn load(path: &Path) -> Result<Roster> {
        let bad = |reason: String| Error::Roster {
            path: path.display().to_string(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
        Roster::parse(&text, Some(path.to_owned())).map_err(bad)
    }

    /// A roster from the text of a robots file; `path` is where it came from.
    ///
    /// # Errors
    /// What is wrong with the text, in words.
    pub fn parse(text: &str, path: Option<PathBuf>) -> std::result::Result<Roster, String> {
        let entries: BTreeMap<String, Entry> =
            toml::from_str(text).map_err(|e| e.message().to_owned())?;
        let mut robots = BTreeMap::new();
        for (name, entry) in entries {
            if name.is_empty()
                || !name
                    .chars()
                    .all(|c| c.is_alphanumeric() || c == '-' || c == '_')
            {
                return Err(format!(
                    "robot name {name:?}: use letters, digits, '-' and '_'"
                ));
            }
            let address: NodeAddress = entry
                .address
                .parse()
                .map_err(|e: Error| format!("robot {name:?}: {e}"))?;
            if let Some(other) = robots
                .values()
                .find(|r: &&RosterRobot| r.address == address)
            {
                return Err(format!(
                    "robots {:?} and {name:?} have the same address {address}",
                    other.name
                ));
            }
            robots.insert(
                name.clone(),
                RosterRobot {
                    name,
                    address,
                    profile: entry.profile,
                },
            );
        }
        Ok(Roster { path, robots })
    }

    /// The robot called `name` (names are compared without regard to case).
    pub fn get(&self, name: &str) -> Option<&RosterRobot> {
        self.robots
            .values()
            .find(|r| r.name.eq_ignore_ascii_case(name))
    }

    /// The robot at `address`: the entry with that address, or, for an address without a
    /// node, the entry of the same link without one.
    pub fn at(&self, address: &NodeAddress) -> Option<&RosterRobot> {
        self.robots.values().find(|r| {
            r.address == *address || (r.address.link == address.link && r.address.node.is_none())
        })
    }

    /// Where `robot`'s profile is kept: its entry's file, else `profiles/NAME.json`, relative
    /// to the robots file's folder.
    pub fn profile_path(&self, robot: &RosterRobot) -> PathBuf {
        let dir = self
            .path
            .as_deref()
            .and_then(Path::parent)
            .unwrap_or_else(|| Path::new("."));
        let file = robot
            .profile
            .clone()
            .unwrap_or_else(|| PathBuf::from("profiles").join(format!("{}.json", robot.name)));
        dir.join(file)
    }

    /// What the user typed after `--robot`: an address, or the name of a robot of the roster.
    ///
    /// # Errors
    /// [`Error::InvalidAddress`] for text that is neither, saying which names there are.
    pub fn resolve(&self, text: &str) -> Result<(NodeAddress, Option<&RosterRobot>)> {
        if let Some(robot) = self.get(text) {
            return Ok((robot.address.clone(), Some(robot)));
        }
        match text.parse::<NodeAddress>() {
            Ok(address) => {
                let robot = self.at(&address);
                Ok((address, robot))
            }
            Err(e) if text.contains(':') => Err(e),
            Err(_) => Err(Error::InvalidAddress {
                input: text.to_owned(),
                reason: self.no_such_name(),
            }),
        }
    }

    fn no_such_name(&self) -> String {
        let file = self
            .path
            .as_deref()
            .map_or_else(|| "no robots file".to_owned(), |p| p.display().to_string());
        if self.robots.is_empty() {
            format!("it is no address, and there is no robot of that name ({file} names none)")
        } else {
            let names: Vec<&str> = self.robots.keys().map(String::as_str).collect();
            format!(
                "it is no address, and {file} names only {}",
                names.join(", ")
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = r#"
        [blue]
        address = "serial:/dev/ttyACM0"

        [red]
        address = "tcp:127.0.0.1:33334#2"
        profile = "red-profile.json"
    "#;

    #[test]
    fn names_resolve_to_addresses_and_profiles() {
        let roster = Roster::parse(FILE, Some("/class/robots.toml".into())).unwrap();
        let (address, robot) = roster.resolve("Red").unwrap();
        assert_eq!(address.to_string(), "tcp:127.0.0.1:33334#2");
        let robot = robot.unwrap();
        assert_eq!(
            roster.profile_path(robot),
            Path::new("/class/red-profile.json")
        );
        let blue = roster.get("blue").unwrap();
        assert_eq!(
            roster.profile_path(blue),
            Path::new("/class/profiles/blue.json")
        );
        // An address finds its robot's name; a node behind blue's port is blue too.
        let (_, robot) = roster.resolve("serial:/dev/ttyACM0#3").unwrap();
        assert_eq!(robot.unwrap().name, "blue");
        let (_, robot) = roster.resolve("tcp:127.0.0.1:33334#1").unwrap();
        assert!(robot.is_none());
        let err = roster.resolve("green").unwrap_err().to_string();
        assert!(err.contains("names only blue, red"), "{err}");
        let err = roster.resolve("tcp:nope").unwrap_err().to_string();
        assert!(err.contains("missing ':PORT'"), "{err}");
    }

    #[test]
    fn bad_files_say_what_is_wrong() {
        for (text, reason) in [
            ("[blue]\naddress = \"usb:1\"", "unknown scheme"),
            ("[blue]\nadress = \"tcp:a:1\"", "unknown field"),
            ("[\"a b\"]\naddress = \"tcp:a:1\"", "robot name"),
            (
                "[a]\naddress = \"tcp:a:1\"\n[b]\naddress = \"tcp:a:1\"",
                "same address",
            ),
            ("blue = 3", "invalid type"),
        ] {
            let err = Roster::parse(text, None).unwrap_err();
            assert!(err.contains(reason), "{text:?}: {err}");
        }
        assert!(Roster::parse("", None).unwrap().robots.is_empty());
    }
}
