//! The classroom app behind `hpl serve`: served from the teacher's laptop, where the robots
//! are attached, to the phones and tablets of the class on the local network.
//!
//! A group joins by its QR code (or a short code); its page shows the task, takes a photo of
//! the drawing, shows what was read (each arrow boxed and numbered, the program as a strip of
//! big arrows, unsure ones to redraw or choose), tries the program on the map, and runs it on
//! the group's own robot with the step highlighted live, a Stop button always there, and the
//! verdict. The teacher's board (behind a token printed at start) sets up the class, pairs
//! robots, assigns tasks, follows every group live, stops every robot at once, and shows and
//! exports the class's progress.
//!
//! Layers, one module each:
//! - [`store`]: the class's data in SQLite (versioned migrations), photos by content hash.
//! - [`codes`]: join codes and the teacher's token.
//! - [`queue`]: the bounded reading queue in front of the one reading path
//!   ([`hpl_reader::Reader::read_bytes`]).
//! - [`fleet`]: one driver per robot (simulated demo robots, Thymios through `hpl-robot`),
//!   Stop and STOP ALL that never wait.
//! - [`events`]: what happens, for the live pages (Server-Sent Events).
//! - [`api`]: the group's JSON endpoints (the contract), [`pages`]: the children's pages,
//!   [`teacher`]: the teacher's, [`guard`]: origin checks, cookies and the token,
//!   [`icons`]: the arrows as pictures, [`chart`]: progress over time as a picture.
//! - [`export`]: the class's confirmed and corrected glyphs as a training folder.
//! - [`app`]: configuration, state, routes, and serving until a shutdown signal.
//!
//! The server binds no port itself: [`App::serve`] takes a listener and a shutdown future, so
//! tests bind port 0 and stop it when they are done. Nothing loads from the internet: the
//! stylesheet, scripts, pictures and QR codes are made by the binary.

#![deny(missing_docs)]

pub mod api;
pub mod app;
pub mod chart;
pub mod codes;
pub mod events;
pub mod export;
pub mod fleet;
pub mod guard;
pub mod icons;
pub mod pages;
pub mod queue;
pub mod store;
pub mod teacher;

pub use app::{App, Config, ServeError, UPLOAD_LIMIT};
pub use fleet::{RobotKind, RobotSpec};

/// Takes a lock whose holder panicked: every value behind these locks stays consistent
/// between statements.
pub(crate) fn lock<T>(m: &std::sync::Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}
