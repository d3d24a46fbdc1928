//! A photo's reading as `hpl read --json` prints it.

use hpl_reader::{ReadSymbol, Reading};
use serde::Serialize;

/// One photo's reading: `{"path", "mode", "program", "symbols", "unsure"}`.
///
/// `program` is the symbols' ids in program order; `symbols` each symbol with its `class`,
/// `confidence`, `box` (photo pixels, upright), `unsure` and `row`; `unsure` the 0-based
/// positions of the symbols to check.
#[derive(Debug, Clone, Serialize)]
pub struct ReadReport<'a> {
    /// The photo as the caller names it (a path given on the command line, or the stored
    /// photo's name in the classroom server).
    pub path: String,
    /// `sheet` or `cards`.
    pub mode: &'static str,
    /// The symbol ids in program order.
    pub program: Vec<&'static str>,
    /// Every symbol read.
    pub symbols: &'a [ReadSymbol],
    /// Positions (0-based) of the symbols the model is not sure of.
    pub unsure: Vec<usize>,
}

impl<'a> ReadReport<'a> {
    /// The report of `reading`, the photo named `path`.
    pub fn new(path: impl Into<String>, reading: &'a Reading) -> ReadReport<'a> {
        ReadReport {
            path: path.into(),
            mode: reading.mode.id(),
            program: reading.symbols.iter().map(|s| s.class.id()).collect(),
            symbols: &reading.symbols,
            unsure: reading.unsure_positions(),
        }
    }

    /// The report as a JSON value, its keys in alphabetical order at every level (the order
    /// `hpl read --json` has always printed).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }
}
