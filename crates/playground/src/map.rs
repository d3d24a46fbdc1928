//! Playground maps: a small TOML format, its validation, and the ground it describes.
//!
//! # The format
//!
//! Units are centimetres, the origin is the bottom-left corner of the printed sheet, y points
//! up and angles are degrees counter-clockwise from +x (the Aseba playground's convention).
//! *Darkness* runs from 0 (white paper, cheap) to 1 (black ink, dearest): it is what the
//! robot's ground sensors see, and the energy rule ([`hpl_core::energy`]) charges by it.
//!
//! ```toml
//! name = "line"                 # identifier: a-z, 0-9, '_' and '-'
//! title = "A straight line"     # for people
//! description = "..."           # optional
//! size_cm = [88.0, 33.0]        # width, height of the sheet
//! background = 0.0              # darkness of the ground outside every path (default 0)
//!
//! [start]                       # either a location and a heading...
//! location = "home"
//! heading_deg = 0.0
//! # ...or a pose: x = 11.0, y = 16.5, theta_deg = 0.0
//!
//! [[locations]]                 # where the robot's centre stands; 11 cm apart
//! name = "home"                 # identifier (CLI, tasks)
//! label = "Home"                # optional name printed on the map (default: the identifier
//!                               # tidied: `st_gallen` prints as "St Gallen")
//! x = 11.0
//! y = 16.5
//! icon = "house"                # optional short name of a picture
//!
//! [[paths]]                     # a band of ink between two locations
//! from = "home"
//! to = "tree"
//! darkness = 0.1
//! width_cm = 4.0                # optional, default 4 cm
//! via = [[11.0, 27.5]]          # optional corner points (cm), for L-shaped roads
//!
//! [[decorations]]               # optional printed shapes; they are ground too
//! shape = "rect"                # "rect" (x, y = bottom-left, w, h), "disc" (x, y, r)
//! x = 16.5                      # or "label" (x, y, text: printed in a grey that the
//! y = 5.5                       # sensors read as white, so it costs nothing)
//! w = 11.0
//! h = 11.0
//! darkness = 0.9
//! ```
//!
//! # The ground
//!
//! [`Map::gray_at`] is the analytic ground, painted in order: the background, every path band
//! (a thick segment with round ends, so that bands join cleanly at locations) in file order,
//! every shape in file order, each over what lies below (so a light road can cross dark grass),
//! and last a faint ring around every location ([`LOCATION_RING_DARKNESS`], light enough that
//! the sensors read it as white; it only darkens lighter ground). Outside the sheet the ground is white, as in the Aseba playground
//! whose walls are white in the worlds written by [`crate::world`].
//!
//! The simulator does not call [`Map::gray_at`] per tick: it samples a [`Ground`] raster of the
//! same function at 10 px/cm, nearest pixel, which is exactly the texture image that
//! [`crate::world::playground`] gives the Aseba playground. Simulator and playground therefore
//! read the same pixels.
//!
//! # The edge
//!
//! The robot is on the map while its whole body ([`hpl_core::Body`], the Thymio II's hull) lies
//! on the sheet: [`Map::holds_body`]. It is the one rule for "on the map": the simulator checks
//! it after every tick of a run, the planner after every tick of every move it considers, and
//! so the task check, which runs both, agrees with them.
//!
//! Locations lie on the lattice the motion primitives reach (11 cm steps along the axes, and
//! quarter arcs ending 11 cm ahead and 11 cm aside), so every shipped map puts them on an 11 cm
//! grid and draws its roads along the grid lines.

use hpl_core::{Body, GroundResponse, Pose, RobotProfile};
use image::GrayImage;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Darkness of the ring printed around every location: visible on paper, read as white by the
/// ground sensors (the default rule's darkness is 0 below about 0.25).
pub const LOCATION_RING_DARKNESS: f64 = 0.15;
/// Radius of the location ring, cm.
pub const LOCATION_RING_RADIUS_CM: f64 = 3.0;
/// Line width of the location ring, cm.
pub const LOCATION_RING_WIDTH_CM: f64 = 0.3;
/// Default width of a path band, cm.
pub const DEFAULT_PATH_WIDTH_CM: f64 = 4.0;
/// Resolution of the [`Ground`] raster the simulator samples and of the world texture, px/cm.
pub const GROUND_PX_PER_CM: f64 = 10.0;
/// Largest sheet side accepted, cm (a wall-sized map; larger is surely a unit mistake).
pub const MAX_SIDE_CM: f64 = 500.0;

/// A named place on the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Location {
    /// Identifier, unique on the map.
    pub name: String,
    /// The name printed on the map, when it is not the identifier tidied ([`Location::label`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// x of the centre, cm.
    pub x: f64,
    /// y of the centre, cm.
    pub y: f64,
    /// Short name of the picture printed there (free text, may be empty).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub icon: String,
}

impl Location {
    /// The name printed on the map: its `label`, or else the identifier with `_` and `-` as
    /// spaces and each word capitalised (`st_gallen` → "St Gallen", `a1` → "A1").
    pub fn label(&self) -> String {
        match &self.label {
            Some(l) => l.clone(),
            None => tidy(&self.name),
        }
    }
}

/// An identifier as a name: `_` and `-` as spaces, each word's first letter a capital.
pub fn tidy(id: &str) -> String {
    id.split(['_', '-'])
        .filter(|w| !w.is_empty())
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map(|f| f.to_uppercase().chain(c).collect::<String>())
                .unwrap_or_default()
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn default_width() -> f64 {
    DEFAULT_PATH_WIDTH_CM
}

/// A band of ink between two locations: the roads of the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathBand {
    /// Location the band starts at.
    pub from: String,
    /// Location the band ends at.
    pub to: String,
    /// Darkness 0 (white) ..= 1 (black).
    pub darkness: f64,
    /// Width, cm.
    #[serde(default = "default_width")]
    pub width_cm: f64,
    /// Corner points between `from` and `to`, cm.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub via: Vec<[f64; 2]>,
}

/// A printed shape that is not a road.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Decoration {
    /// An axis-aligned rectangle; (x, y) is its bottom-left corner.
    Rect {
        /// Left edge, cm.
        x: f64,
        /// Bottom edge, cm.
        y: f64,
        /// Width, cm.
        w: f64,
        /// Height, cm.
        h: f64,
        /// Darkness 0..=1.
        darkness: f64,
    },
    /// A filled disc.
    Disc {
        /// Centre x, cm.
        x: f64,
        /// Centre y, cm.
        y: f64,
        /// Radius, cm.
        r: f64,
        /// Darkness 0..=1.
        darkness: f64,
    },
    /// Text printed at (x, y) (its bottom-left), in a light grey that costs no energy; not part
    /// of [`Map::gray_at`].
    Label {
        /// Left, cm.
        x: f64,
        /// Baseline, cm.
        y: f64,
        /// The text.
        text: String,
    },
}

/// Where and how the robot starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Start {
    /// At a location, facing a heading.
    At {
        /// Location name.
        location: String,
        /// Heading in degrees, counter-clockwise from +x.
        #[serde(default)]
        heading_deg: f64,
    },
    /// At an explicit pose.
    Pose {
        /// x, cm.
        x: f64,
        /// y, cm.
        y: f64,
        /// Heading in degrees.
        #[serde(default)]
        theta_deg: f64,
    },
}

/// A playground map. Build one with [`Map::from_toml_str`], [`Map::load`] or
/// [`Map::builtin`]: they validate it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Map {
    /// Identifier (file names, CLI).
    pub name: String,
    /// Title for people.
    #[serde(default)]
    pub title: String,
    /// Longer description.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Width and height of the sheet, cm.
    pub size_cm: [f64; 2],
    /// Darkness outside every path and shape.
    #[serde(default)]
    pub background: f64,
    /// The robot's start.
    pub start: Start,
    /// Named places.
    #[serde(default)]
    pub locations: Vec<Location>,
    /// Roads.
    #[serde(default)]
    pub paths: Vec<PathBand>,
    /// Other printed shapes.
    #[serde(default)]
    pub decorations: Vec<Decoration>,
}

/// Why a map could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The file could not be read.
    #[error("cannot read map {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Not TOML, or not the map schema.
    #[error("map is not valid TOML: {0}")]
    Toml(#[from] toml::de::Error),
    /// No shipped map of that name.
    #[error("no built-in map `{name}`: the built-in maps are {known}")]
    UnknownBuiltin {
        /// The name asked for.
        name: String,
        /// The names there are, comma-separated.
        known: String,
    },
    /// The map's name is empty or has characters other than a-z, 0-9, '_' and '-'.
    #[error("map name `{0}` must be non-empty and use only a-z, 0-9, '_' and '-'")]
    BadName(String),
    /// The sheet size is not positive or too large.
    #[error("size_cm must be two positive numbers up to {MAX_SIDE_CM} cm, not {0:?}")]
    BadSize([f64; 2]),
    /// A number is not finite.
    #[error("{0} is not a finite number")]
    NotFinite(String),
    /// A darkness outside 0..=1.
    #[error("darkness of {what} must lie within 0..=1, not {value}")]
    Darkness {
        /// Which element.
        what: String,
        /// The value found.
        value: f64,
    },
    /// A location name is empty or used twice.
    #[error("location name `{0}` is empty or used twice")]
    DuplicateLocation(String),
    /// A location's label is given but blank.
    #[error("the label of location `{0}` is blank: give a name or leave the label out")]
    EmptyLabel(String),
    /// A location, corner or start lies off the sheet.
    #[error("{what} at ({x}, {y}) lies outside the {w} × {h} cm sheet")]
    Outside {
        /// Which element.
        what: String,
        /// x, cm.
        x: f64,
        /// y, cm.
        y: f64,
        /// Sheet width.
        w: f64,
        /// Sheet height.
        h: f64,
    },
    /// A path or the start names a location the map does not have.
    #[error("{what} names location `{name}`, which the map does not have")]
    UnknownLocation {
        /// Which element.
        what: String,
        /// The name.
        name: String,
    },
    /// A width or radius is not positive.
    #[error("{what} must be positive, not {value}")]
    NotPositive {
        /// Which element.
        what: String,
        /// The value found.
        value: f64,
    },
}

/// The summary that `hpl map show --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapSummary {
    /// Identifier.
    pub name: String,
    /// Title.
    pub title: String,
    /// Width and height, cm.
    pub size_cm: [f64; 2],
    /// The locations.
    pub locations: Vec<LocationSummary>,
    /// The start pose.
    pub start: PoseDeg,
}

/// A location in a [`MapSummary`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocationSummary {
    /// Name.
    pub name: String,
    /// x, cm.
    pub x: f64,
    /// y, cm.
    pub y: f64,
}

/// A pose in cm and degrees, as the CLI prints it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseDeg {
    /// x, cm.
    pub x: f64,
    /// y, cm.
    pub y: f64,
    /// Heading, degrees in (−180, 180].
    pub theta_deg: f64,
}

impl From<Pose> for PoseDeg {
    fn from(p: Pose) -> PoseDeg {
        PoseDeg {
            x: p.x,
            y: p.y,
            theta_deg: p.theta_deg(),
        }
    }
}

impl From<PoseDeg> for Pose {
    fn from(p: PoseDeg) -> Pose {
        Pose::new_deg(p.x, p.y, p.theta_deg)
    }
}

/// Where a run starts, as every output states it: the location the robot's centre stands on
/// (within the simulator's visit radius), if any, and the pose. Serialises to the `start` object
/// of `hpl sim --json` and `hpl plan --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartPose {
    /// The location the robot starts on, if any.
    pub location: Option<String>,
    /// x, cm.
    pub x: f64,
    /// y, cm.
    pub y: f64,
    /// Heading, degrees counter-clockwise from +x, in (−180, 180].
    pub heading_deg: f64,
}

impl StartPose {
    /// The pose.
    pub fn pose(&self) -> Pose {
        Pose::new_deg(self.x, self.y, self.heading_deg)
    }
}

impl std::fmt::Display for StartPose {
    /// `from geneve facing 0°`, or `from (12.0, 30.5) facing 90°` between places.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let heading = format!("{:.0}", self.heading_deg);
        // "-0" reads oddly; a heading that rounds to zero is 0°.
        let heading = if heading == "-0" { "0" } else { &heading };
        match &self.location {
            Some(l) => write!(f, "from {l} facing {heading}°"),
            None => write!(f, "from ({:.1}, {:.1}) facing {heading}°", self.x, self.y),
        }
    }
}

const BUILTIN: [(&str, &str); 3] = [
    ("line", include_str!("../maps/line.toml")),
    ("grid", include_str!("../maps/grid.toml")),
    ("justhink", include_str!("../maps/justhink.toml")),
];

/// Distance from (px, py) to the segment a–b.
fn distance_to_segment(px: f64, py: f64, a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((px - a[0]) * dx + (py - a[1]) * dy) / len2).clamp(0.0, 1.0)
    };
    (px - a[0] - t * dx).hypot(py - a[1] - t * dy)
}

impl Map {
    /// Parses and validates a map.
    ///
    /// # Errors
    /// [`MapError::Toml`] for syntax or schema errors, the other variants for invalid content.
    pub fn from_toml_str(text: &str) -> Result<Map, MapError> {
        let map: Map = toml::from_str(text)?;
        map.validate()?;
        Ok(map)
    }

    /// Reads, parses and validates a map file.
    ///
    /// # Errors
    /// [`MapError::Io`] if the file cannot be read, else as [`Map::from_toml_str`].
    pub fn load(path: impl AsRef<Path>) -> Result<Map, MapError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| MapError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Map::from_toml_str(&text)
    }

    /// A shipped map by name (see [`Map::builtin_names`]).
    ///
    /// # Errors
    /// [`MapError::UnknownBuiltin`] naming the maps there are.
    pub fn builtin(name: &str) -> Result<Map, MapError> {
        let text = BUILTIN
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| *t)
            .ok_or_else(|| MapError::UnknownBuiltin {
                name: name.to_string(),
                known: Map::builtin_names().join(", "),
            })?;
        Map::from_toml_str(text)
    }

    /// The shipped maps, simplest first.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTIN.iter().map(|(n, _)| *n).collect()
    }

    /// A built-in map's name or a path to a map file: the CLI's `--map` argument.
    ///
    /// # Errors
    /// As [`Map::builtin`] when `spec` has no `.toml` ending and no path separator, else as
    /// [`Map::load`].
    pub fn resolve(spec: &str) -> Result<Map, MapError> {
        if spec.ends_with(".toml") || spec.contains('/') || spec.contains('\\') {
            Map::load(spec)
        } else {
            Map::builtin(spec)
        }
    }

    /// Checks the map's content; [`Map::from_toml_str`] calls it.
    ///
    /// # Errors
    /// The first problem found.
    pub fn validate(&self) -> Result<(), MapError> {
        let ok_name = !self.name.is_empty()
            && self
                .name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-');
        if !ok_name {
            return Err(MapError::BadName(self.name.clone()));
        }
        let [w, h] = self.size_cm;
        let side_ok = |v: f64| v.is_finite() && v > 0.0 && v <= MAX_SIDE_CM;
        if !(side_ok(w) && side_ok(h)) {
            return Err(MapError::BadSize(self.size_cm));
        }
        let finite = |what: String, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(MapError::NotFinite(what))
            }
        };
        let darkness = |what: String, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(MapError::Darkness { what, value: v })
            }
        };
        let inside = |what: String, x: f64, y: f64| {
            finite(format!("{what} x"), x)?;
            finite(format!("{what} y"), y)?;
            if (0.0..=w).contains(&x) && (0.0..=h).contains(&y) {
                Ok(())
            } else {
                Err(MapError::Outside { what, x, y, w, h })
            }
        };
        let positive = |what: String, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(MapError::NotPositive { what, value: v })
            }
        };
        darkness("the background".into(), self.background)?;
        for (i, loc) in self.locations.iter().enumerate() {
            if loc.name.trim().is_empty() || self.locations[..i].iter().any(|l| l.name == loc.name)
            {
                return Err(MapError::DuplicateLocation(loc.name.clone()));
            }
            inside(format!("location `{}`", loc.name), loc.x, loc.y)?;
            if loc.label.as_deref().is_some_and(|l| l.trim().is_empty()) {
                return Err(MapError::EmptyLabel(loc.name.clone()));
            }
        }
        for (i, p) in self.paths.iter().enumerate() {
            let what = format!("path {} ({} → {})", i + 1, p.from, p.to);
            for end in [&p.from, &p.to] {
                if self.location(end).is_none() {
                    return Err(MapError::UnknownLocation {
                        what: what.clone(),
                        name: end.clone(),
                    });
                }
            }
            darkness(what.clone(), p.darkness)?;
            positive(format!("width_cm of {what}"), p.width_cm)?;
            for v in &p.via {
                inside(format!("a corner of {what}"), v[0], v[1])?;
            }
        }
        for (i, d) in self.decorations.iter().enumerate() {
            let what = format!("decoration {}", i + 1);
            match d {
                Decoration::Rect {
                    x,
                    y,
                    w: rw,
                    h: rh,
                    darkness: k,
                } => {
                    finite(format!("{what} x"), *x)?;
                    finite(format!("{what} y"), *y)?;
                    positive(format!("w of {what}"), *rw)?;
                    positive(format!("h of {what}"), *rh)?;
                    darkness(what, *k)?;
                }
                Decoration::Disc {
                    x,
                    y,
                    r,
                    darkness: k,
                } => {
                    finite(format!("{what} x"), *x)?;
                    finite(format!("{what} y"), *y)?;
                    positive(format!("r of {what}"), *r)?;
                    darkness(what, *k)?;
                }
                Decoration::Label { x, y, .. } => inside(what, *x, *y)?,
            }
        }
        match &self.start {
            Start::At {
                location,
                heading_deg,
            } => {
                finite("start heading_deg".into(), *heading_deg)?;
                if self.location(location).is_none() {
                    return Err(MapError::UnknownLocation {
                        what: "the start".into(),
                        name: location.clone(),
                    });
                }
            }
            Start::Pose { x, y, theta_deg } => {
                finite("start theta_deg".into(), *theta_deg)?;
                inside("the start".into(), *x, *y)?;
            }
        }
        Ok(())
    }

    /// Width of the sheet, cm.
    pub fn width(&self) -> f64 {
        self.size_cm[0]
    }

    /// Height of the sheet, cm.
    pub fn height(&self) -> f64 {
        self.size_cm[1]
    }

    /// Whether (x, y) lies on the sheet.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (0.0..=self.width()).contains(&x) && (0.0..=self.height()).contains(&y)
    }

    /// Whether the robot's whole body ([`RobotProfile::body`]) lies on the sheet at `pose`: the
    /// one rule for "on the map" (module notes).
    pub fn holds_body(&self, pose: &Pose, profile: &RobotProfile) -> bool {
        let body = &profile.body;
        self.clear_of_edges(pose.x, pose.y, body.reach_cm()) || self.holds_bounds(pose, body)
    }

    /// Whether the point (x, y) is at least `reach` from every edge: then a body of that reach
    /// is on the sheet in any heading. The quick accept of [`Map::holds_body`].
    #[inline]
    pub(crate) fn clear_of_edges(&self, x: f64, y: f64, reach: f64) -> bool {
        x >= reach && y >= reach && x <= self.width() - reach && y <= self.height() - reach
    }

    /// Whether the body's bounding box at `pose` lies on the sheet (exact for a convex body on
    /// a rectangular sheet).
    fn holds_bounds(&self, pose: &Pose, body: &Body) -> bool {
        let b = body.bounds(pose);
        b.min_x >= 0.0 && b.min_y >= 0.0 && b.max_x <= self.width() && b.max_y <= self.height()
    }

    /// The location of that name.
    pub fn location(&self, name: &str) -> Option<&Location> {
        self.locations.iter().find(|l| l.name == name)
    }

    /// The start pose.
    pub fn start_pose(&self) -> Pose {
        match &self.start {
            Start::At {
                location,
                heading_deg,
            } => {
                let (x, y) = self.location(location).map_or((0.0, 0.0), |l| (l.x, l.y));
                Pose::new_deg(x, y, *heading_deg)
            }
            Start::Pose { x, y, theta_deg } => Pose::new_deg(*x, *y, *theta_deg),
        }
    }

    /// The start pose at `location` (default: the map's start position) facing `heading_deg`
    /// (default: the map's start heading): the CLI's `--from LOC` and `--heading DEG`.
    ///
    /// # Errors
    /// [`MapError::UnknownLocation`] if there is no such location, [`MapError::NotFinite`] for
    /// a heading that is not a number.
    pub fn start_at(
        &self,
        location: Option<&str>,
        heading_deg: Option<f64>,
    ) -> Result<Pose, MapError> {
        let at = match location {
            Some(l) => self.pose_at(l)?,
            None => self.start_pose(),
        };
        match heading_deg {
            None => Ok(at),
            Some(h) if h.is_finite() => Ok(Pose::new_deg(at.x, at.y, h)),
            Some(_) => Err(MapError::NotFinite("the start heading".into())),
        }
    }

    /// The pose at a location with the start's heading (the CLI's `--from LOC`).
    ///
    /// # Errors
    /// [`MapError::UnknownLocation`] if there is no such location.
    pub fn pose_at(&self, location: &str) -> Result<Pose, MapError> {
        let loc = self
            .location(location)
            .ok_or_else(|| MapError::UnknownLocation {
                what: "the start".into(),
                name: location.to_string(),
            })?;
        Ok(Pose {
            x: loc.x,
            y: loc.y,
            theta: self.start_pose().theta,
        })
    }

    /// The location whose centre is within `radius_cm` of (x, y), the nearest if several.
    pub fn location_near(&self, x: f64, y: f64, radius_cm: f64) -> Option<&Location> {
        self.locations
            .iter()
            .map(|l| ((l.x - x).hypot(l.y - y), l))
            .filter(|(d, _)| *d <= radius_cm)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, l)| l)
    }

    /// The summary `hpl map show --json` prints.
    pub fn summary(&self) -> MapSummary {
        MapSummary {
            name: self.name.clone(),
            title: self.title.clone(),
            size_cm: self.size_cm,
            locations: self
                .locations
                .iter()
                .map(|l| LocationSummary {
                    name: l.name.clone(),
                    x: l.x,
                    y: l.y,
                })
                .collect(),
            start: self.start_pose().into(),
        }
    }

    /// The corner points of a path band, from its first location to its last.
    fn path_points(&self, p: &PathBand) -> Vec<[f64; 2]> {
        let at = |name: &str| self.location(name).map(|l| [l.x, l.y]);
        let mut pts = Vec::with_capacity(p.via.len() + 2);
        pts.extend(at(&p.from));
        pts.extend(p.via.iter().copied());
        pts.extend(at(&p.to));
        pts
    }

    /// Darkness of the ground at (x, y): 0 white … 1 black. Off the sheet, 0.
    ///
    /// Painted in order: the background, the paths in file order, then the shapes in file
    /// order, each over what lies below; last the location rings, which only darken.
    pub fn darkness_at(&self, x: f64, y: f64) -> f64 {
        if !self.contains(x, y) {
            return 0.0;
        }
        let d = self.painted_darkness(x, y);
        let on_ring = self.locations.iter().any(|l| {
            ((l.x - x).hypot(l.y - y) - LOCATION_RING_RADIUS_CM).abs()
                <= LOCATION_RING_WIDTH_CM / 2.0
        });
        if on_ring {
            d.max(LOCATION_RING_DARKNESS)
        } else {
            d
        }
    }

    /// The topmost painted layer at (x, y), without the rings.
    fn painted_darkness(&self, x: f64, y: f64) -> f64 {
        for deco in self.decorations.iter().rev() {
            match *deco {
                Decoration::Rect {
                    x: rx,
                    y: ry,
                    w,
                    h,
                    darkness,
                } => {
                    if x >= rx && x <= rx + w && y >= ry && y <= ry + h {
                        return darkness;
                    }
                }
                Decoration::Disc {
                    x: cx,
                    y: cy,
                    r,
                    darkness,
                } => {
                    if (x - cx).hypot(y - cy) <= r {
                        return darkness;
                    }
                }
                Decoration::Label { .. } => {}
            }
        }
        for p in self.paths.iter().rev() {
            let half = p.width_cm / 2.0;
            let pts = self.path_points(p);
            if pts
                .windows(2)
                .any(|s| distance_to_segment(x, y, s[0], s[1]) <= half)
            {
                return p.darkness;
            }
        }
        self.background
    }

    /// Grey level of the ground at (x, y): 1 white … 0 black (`1 − darkness`).
    pub fn gray_at(&self, x_cm: f64, y_cm: f64) -> f64 {
        1.0 - self.darkness_at(x_cm, y_cm)
    }

    /// The ground as an 8-bit grey image at `px_per_cm`; row 0 is the top of the sheet
    /// (y = height), each pixel the ground at its centre.
    pub fn ground_image(&self, px_per_cm: f64) -> GrayImage {
        let w = (self.width() * px_per_cm).round().max(1.0) as u32;
        let h = (self.height() * px_per_cm).round().max(1.0) as u32;
        // Rows are independent: one map per row keeps this simple and fast enough.
        let sx = self.width() / f64::from(w);
        let sy = self.height() / f64::from(h);
        GrayImage::from_fn(w, h, |i, j| {
            let x = (f64::from(i) + 0.5) * sx;
            let y = self.height() - (f64::from(j) + 0.5) * sy;
            image::Luma([(self.gray_at(x, y) * 255.0).round() as u8])
        })
    }
}

/// The ground as the simulator samples it: a raster of [`Map::gray_at`] (the world texture)
/// and the noise-free sensor reading of every grey level: the playground's sensor model unless
/// a robot's [`GroundResponse`] is given ([`Ground::with_response`]; the simulator gives its
/// profile's).
#[derive(Debug, Clone)]
pub struct Ground {
    image: GrayImage,
    px_per_cm_x: f64,
    px_per_cm_y: f64,
    height_cm: f64,
    readings: [i16; 256],
}

impl Ground {
    /// The raster of `map` at `px_per_cm`.
    pub fn new(map: &Map, px_per_cm: f64) -> Ground {
        Ground::from_image(map, map.ground_image(px_per_cm))
    }

    /// A ground from an image already rendered by [`Map::ground_image`] (or a texture file
    /// loaded back), stretched over the map's sheet as the playground does.
    pub fn from_image(map: &Map, image: GrayImage) -> Ground {
        let readings = readings_of(&GroundResponse::default());
        Ground {
            px_per_cm_x: f64::from(image.width()) / map.width(),
            px_per_cm_y: f64::from(image.height()) / map.height(),
            height_cm: map.height(),
            image,
            readings,
        }
    }

    /// This ground as the robot whose ground sensors respond as `response` reads it.
    pub fn with_response(mut self, response: &GroundResponse) -> Ground {
        self.readings = readings_of(response);
        self
    }

    /// The image (row 0 = top of the sheet).
    pub fn image(&self) -> &GrayImage {
        &self.image
    }

    /// The grey value (0..=255) of the pixel under (x, y); off the sheet, white.
    #[inline]
    pub fn value_at(&self, x: f64, y: f64) -> u8 {
        let i = (x * self.px_per_cm_x).floor();
        let j = ((self.height_cm - y) * self.px_per_cm_y).floor();
        if i < 0.0 || j < 0.0 {
            return 255;
        }
        let (i, j) = (i as u32, j as u32);
        if i >= self.image.width() || j >= self.image.height() {
            return 255;
        }
        self.image.get_pixel(i, j).0[0]
    }

    /// The ground sensor's reading over (x, y), without noise.
    #[inline]
    pub fn reading_at(&self, x: f64, y: f64) -> i16 {
        self.readings[usize::from(self.value_at(x, y))]
    }
}

/// The reading of each of the 256 grey levels of a texture.
fn readings_of(response: &GroundResponse) -> [i16; 256] {
    std::array::from_fn(|v| response.reading_i16(v as f64 / 255.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load() {
        for name in Map::builtin_names() {
            let m = Map::builtin(name).unwrap();
            assert_eq!(m.name, name);
        }
        let e = Map::builtin("nope").unwrap_err().to_string();
        assert!(e.contains("line, grid, justhink"), "{e}");
    }

    #[test]
    fn labels_default_to_the_tidied_identifier() {
        let m = Map::builtin("justhink").unwrap();
        let label = |n: &str| m.location(n).unwrap().label();
        assert_eq!(label("geneve"), "Genève");
        assert_eq!(label("bern"), "Bern");
        assert_eq!(tidy("st_gallen"), "St Gallen");
        assert_eq!(tidy("a1"), "A1");
        assert_eq!(tidy("old-mill_2"), "Old Mill 2");
        let blank = r#"
name = "t"
size_cm = [10.0, 10.0]
start = { x = 5.0, y = 5.0 }
locations = [{ name = "a", label = " ", x = 5.0, y = 5.0 }]
"#;
        assert!(matches!(
            Map::from_toml_str(blank),
            Err(MapError::EmptyLabel(_))
        ));
    }

    #[test]
    fn bands_are_thick_segments() {
        let m = Map::builtin("line").unwrap();
        let a = &m.locations[0];
        let b = &m.locations[1];
        let mid = ((a.x + b.x) / 2.0, a.y);
        let p = &m.paths[0];
        assert_eq!(m.darkness_at(mid.0, mid.1), p.darkness);
        assert_eq!(m.darkness_at(mid.0, mid.1 + 1.9), p.darkness);
        assert_eq!(m.darkness_at(mid.0, mid.1 + 2.1), m.background);
        assert_eq!(m.darkness_at(-1.0, mid.1), 0.0);
        assert_eq!(m.darkness_at(a.x + 3.0, a.y + 3.0), m.background);
        assert_eq!(m.darkness_at(a.x, a.y + 3.0), LOCATION_RING_DARKNESS);
    }

    #[test]
    fn ground_rows_start_at_the_top() {
        let m = Map::from_toml_str(
            r#"
name = "t"
size_cm = [10.0, 10.0]
start = { x = 5.0, y = 5.0 }
decorations = [{ shape = "rect", x = 0.0, y = 8.0, w = 10.0, h = 2.0, darkness = 1.0 }]
"#,
        )
        .unwrap();
        let g = Ground::new(&m, 10.0);
        assert_eq!(g.image().get_pixel(5, 0).0[0], 0);
        assert_eq!(g.image().get_pixel(5, 99).0[0], 255);
        assert_eq!(g.value_at(5.0, 9.5), 0);
        assert_eq!(g.value_at(5.0, 1.0), 255);
        assert_eq!(g.reading_at(5.0, 9.5), 77);
        assert_eq!(g.reading_at(50.0, 9.5), g.reading_at(5.0, 1.0));
    }
}
