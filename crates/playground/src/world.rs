//! An Aseba playground world of a map: `<name>.playground` and its ground texture `<name>.png`.
//!
//! The texture is the very raster the simulator samples ([`crate::map::Ground`] at
//! [`GROUND_PX_PER_CM`]), so the playground's robot and the simulator read the same pixels. The
//! playground stretches the texture over the world's `w × h` cm with image row 0 at the top
//! (y = h), as [`crate::Map::ground_image`] draws it. The world colour, which the playground
//! shows outside the texture, is white, as the simulator assumes off the sheet. One Thymio
//! stands at the map's start pose; the camera looks straight down at the middle of the sheet.

use crate::map::{GROUND_PX_PER_CM, Map};
use crate::render::RenderError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// TCP port of the first robot in the world (the playground's default).
pub const ROBOT_PORT: u16 = 33333;

/// Why a world could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The texture could not be encoded.
    #[error(transparent)]
    Render(#[from] RenderError),
}

/// The files written by [`playground`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WorldFiles {
    /// The `.playground` file.
    pub playground: PathBuf,
    /// The ground texture.
    pub texture: PathBuf,
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The `.playground` XML of a map, with `texture` as the ground texture's file name.
pub fn playground_xml(map: &Map, texture: &str) -> String {
    let start = map.start_pose();
    let [w, h] = map.size_cm;
    let mut s = String::new();
    s.push_str("<!DOCTYPE aseba-playground>\n");
    let _ = writeln!(
        s,
        "<!-- HPL map `{}`: {} × {} cm, origin bottom-left, units cm, angles radians. Written by hpl-playground. -->",
        xml_escape(&map.name),
        w,
        h
    );
    s.push_str("<aseba-playground>\n");
    s.push_str("\t<color name=\"white\" r=\"1.0\" g=\"1.0\" b=\"1.0\" />\n");
    let _ = writeln!(
        s,
        "\t<world w=\"{w}\" h=\"{h}\" color=\"white\" groundTexture=\"{}\" />",
        xml_escape(texture)
    );
    let _ = writeln!(
        s,
        "\t<camera x=\"{}\" y=\"{}\" altitude=\"{}\" yaw=\"1.5708\" pitch=\"-1.5707\" />",
        w / 2.0,
        h / 2.0,
        (w.max(h) * 1.2).round()
    );
    let _ = writeln!(
        s,
        "\t<robot type=\"thymio2\" x=\"{}\" y=\"{}\" angle=\"{}\" port=\"{ROBOT_PORT}\" name=\"T0\" nodeId=\"1\" />",
        start.x, start.y, start.theta
    );
    s.push_str("</aseba-playground>\n");
    s
}

/// The ground texture as PNG bytes (8-bit grey, [`GROUND_PX_PER_CM`]).
///
/// # Errors
/// [`WorldError::Render`] if encoding fails.
pub fn texture_png(map: &Map) -> Result<Vec<u8>, WorldError> {
    let img = map.ground_image(GROUND_PX_PER_CM);
    Ok(hpl_print::png::encode(&img, Some(GROUND_PX_PER_CM * 2.54))?)
}

/// Writes `dir/<name>.playground` and `dir/<name>.png` (creating `dir` if needed).
///
/// # Errors
/// [`WorldError::Io`] naming the file that could not be written.
pub fn playground(map: &Map, dir: impl AsRef<Path>) -> Result<WorldFiles, WorldError> {
    let dir = dir.as_ref();
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| WorldError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let texture_name = format!("{}.png", map.name);
    let texture = dir.join(&texture_name);
    std::fs::write(&texture, texture_png(map)?).map_err(io(&texture))?;
    let playground = dir.join(format!("{}.playground", map.name));
    std::fs::write(&playground, playground_xml(map, &texture_name)).map_err(io(&playground))?;
    Ok(WorldFiles {
        playground,
        texture,
    })
}
