//! What happens in the class, as it happens: a run's steps, its end, a robot's link. The
//! group's page and the teacher's board follow these through Server-Sent Events.

use serde::Serialize;
use tokio::sync::broadcast;

/// Events kept for a page that reads slowly; one that falls further behind reloads its state.
const BACKLOG: usize = 256;

/// One thing that happened.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// A run started on the group's robot.
    Started {
        /// The group.
        group: i64,
        /// The attempt.
        attempt: i64,
        /// Steps in the program.
        steps: usize,
    },
    /// The robot is driving step `step` (1-based) of the attempt.
    Step {
        /// The group.
        group: i64,
        /// The attempt.
        attempt: i64,
        /// The step being driven, from 1.
        step: usize,
        /// Steps in the program.
        steps: usize,
        /// Energy left, as a share of the full battery (0–1).
        energy: f64,
    },
    /// The run ended: `done`, `stopped` or `failed`.
    Ended {
        /// The group.
        group: i64,
        /// The attempt.
        attempt: i64,
        /// Its state now.
        state: String,
    },
    /// A new photo was read.
    Read {
        /// The group.
        group: i64,
        /// The attempt.
        attempt: i64,
    },
    /// A robot's link came or went, or it became busy or free.
    Robot {
        /// The robot's key.
        robot: String,
        /// Whether it answers.
        online: bool,
        /// The group it is paired with, if any.
        group: Option<i64>,
    },
    /// The teacher changed a group (its task, robot, name, language), or with no group the
    /// whole class.
    Class {
        /// The group changed; `None` for the class.
        group: Option<i64>,
    },
}

impl Event {
    /// The group it concerns, if one.
    pub fn group(&self) -> Option<i64> {
        match self {
            Event::Started { group, .. }
            | Event::Step { group, .. }
            | Event::Ended { group, .. }
            | Event::Read { group, .. } => Some(*group),
            Event::Robot { group, .. } | Event::Class { group } => *group,
        }
    }
}

/// Where events are announced; every page subscribes.
#[derive(Debug, Clone)]
pub struct Events {
    sender: broadcast::Sender<Event>,
}

impl Default for Events {
    fn default() -> Self {
        Events {
            sender: broadcast::channel(BACKLOG).0,
        }
    }
}

impl Events {
    /// Announces `event` (to no one when no page listens).
    pub fn send(&self, event: Event) {
        let _ = self.sender.send(event);
    }

    /// Every event from now on.
    pub fn subscribe(&self) -> broadcast::Receiver<Event> {
        self.sender.subscribe()
    }
}
