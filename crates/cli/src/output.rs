//! What the commands print: results on stdout through `out!`, notes on stderr through
//! `note!`.
//!
//! `println!` panics when stdout is a pipe whose reader has gone (`hpl read … | head`). `out!`
//! returns that as a [`StdoutClosed`] error instead, which ends the command at once and quietly
//! with the status [`CLOSED_STDOUT`], as `ls | head` ends `ls`. Notes on stderr are best effort:
//! a closed stderr is no reason to stop, least of all while a robot is moving.

use std::fmt;
use std::io::{self, Write};
use std::process::ExitCode;

/// Prints one line of a command's result on stdout (like `println!`), as an
/// `anyhow::Result<()>` to pass on with `?`.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::line(format_args!($($arg)*))
    };
}

/// Prints one line on stderr (like `eprintln!`), ignoring a failed write.
macro_rules! note {
    ($($arg:tt)*) => {
        $crate::output::note_line(format_args!($($arg)*))
    };
}

/// The exit status when stdout is closed before the command is done: 128 + SIGPIPE, what a
/// shell reports for `ls` in `ls | head`.
pub const CLOSED_STDOUT: u8 = 141;

/// Stdout's reader went away (a broken pipe).
#[derive(Debug)]
pub struct StdoutClosed;

impl fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("stdout was closed")
    }
}

impl std::error::Error for StdoutClosed {}

/// Writes `args` and a newline to stdout (see `out!`).
pub fn line(args: fmt::Arguments<'_>) -> anyhow::Result<()> {
    writeln!(io::stdout().lock(), "{args}").map_err(|e| {
        if e.kind() == io::ErrorKind::BrokenPipe {
            anyhow::Error::new(StdoutClosed)
        } else {
            anyhow::Error::new(e).context("cannot write to stdout")
        }
    })
}

/// Writes `args` and a newline to stderr (see `note!`).
pub fn note_line(args: fmt::Arguments<'_>) {
    // A note that cannot be written has nowhere else to go.
    let _ = writeln!(io::stderr().lock(), "{args}");
}

/// The exit status of a command's error: quiet when stdout was closed, otherwise the error's
/// message on stderr and status 1.
pub fn failure(error: &anyhow::Error) -> ExitCode {
    if error.is::<StdoutClosed>() {
        return ExitCode::from(CLOSED_STDOUT);
    }
    note!("hpl: {error:#}");
    ExitCode::FAILURE
}

/// The exit status of a command over several files: 1 when any of them failed.
pub fn status_of(failed: usize) -> ExitCode {
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
