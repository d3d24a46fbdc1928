//! What the `hpl` command and the classroom server both do, as data each of them presents.
//!
//! The command line prints these values (as text or as JSON); the classroom server sends the
//! same JSON to phones and draws the same values as pictures. Keeping them here means a photo,
//! a simulated run or a task's verdict can never read one way on the laptop and another way on
//! a phone.
//!
//! - [`mod@read`]: a photo's reading as `hpl read --json` prints it ([`ReadReport`]).
//! - [`mod@simulate`]: a program run in the simulator, with the child's and the teacher's words
//!   when it has a target ([`SimReport`], the object of `hpl sim --json`).
//! - [`mod@task`]: a program checked against a task ([`TaskReport`], the object of
//!   `hpl tasks check --json`, and the run behind it).
//! - [`mod@robot_check`]: a run on a robot against what the program should have done (the
//!   robot's odometry, its energy and how it ended).
//! - [`mod@print`]: the class's printed materials with their words in a language.

#![deny(missing_docs)]

pub mod print;
pub mod read;
pub mod robot_check;
pub mod simulate;
pub mod task;

pub use read::ReadReport;
pub use simulate::{SimReport, SimRequest, simulate};
pub use task::{TaskCheckJson, TaskReport, check_task, task_words};

/// Why a run or a check could not be made (the map, a location, the profile).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AppError {
    /// The map is unknown or broken.
    #[error(transparent)]
    Map(#[from] hpl_playground::map::MapError),
    /// The start is not on the map, or the profile or energy rule do not validate.
    #[error(transparent)]
    Sim(#[from] hpl_playground::sim::SimError),
    /// The best way could not be worked out.
    #[error(transparent)]
    Plan(#[from] hpl_playground::planner::PlanError),
    /// The task is unknown or its map is broken.
    #[error(transparent)]
    Task(#[from] hpl_playground::tasks::TaskError),
    /// A map or a printed page could not be drawn or laid out.
    #[error(transparent)]
    Print(#[from] hpl_print::PrintError),
    /// A printed page lacks something it needs (a task's place).
    #[error("{0}")]
    Printing(String),
}
