//! Programs: ordered sequences of symbols, and their text form.

use crate::symbol::{Symbol, UnknownSymbol};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A program: the symbols in the order the robot executes them.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Program {
    /// The symbols, first to last.
    pub symbols: Vec<Symbol>,
}

/// Why a program text could not be parsed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ProgramParseError {
    /// A word at the given (1-based) position is not a symbol.
    #[error("word {position}: {source}")]
    Unknown {
        /// 1-based position of the offending word.
        position: usize,
        /// The word that was not understood.
        source: UnknownSymbol,
    },
}

impl Program {
    /// A program of the given symbols.
    pub fn new(symbols: Vec<Symbol>) -> Program {
        Program { symbols }
    }

    /// Parses program text: ids or arrows separated by spaces and/or commas.
    ///
    /// Arrows may also be written next to each other without separators (`↑↑↻`).
    pub fn parse(text: &str) -> Result<Program, ProgramParseError> {
        let mut symbols = Vec::new();
        let words = text
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|w| !w.is_empty());
        for (i, word) in words.enumerate() {
            let all_arrows = word
                .chars()
                .all(|c| Symbol::ALL.iter().any(|s| s.arrow() == c));
            if all_arrows {
                for c in word.chars() {
                    symbols.push(c.to_string().parse().expect("checked arrow"));
                }
            } else {
                let symbol =
                    word.parse::<Symbol>()
                        .map_err(|source| ProgramParseError::Unknown {
                            position: i + 1,
                            source,
                        })?;
                symbols.push(symbol);
            }
        }
        Ok(Program { symbols })
    }

    /// Number of symbols.
    pub fn len(&self) -> usize {
        self.symbols.len()
    }

    /// Whether the program has no symbols.
    pub fn is_empty(&self) -> bool {
        self.symbols.is_empty()
    }

    /// The program written with arrow characters, e.g. `↑ ↑ ↻`.
    pub fn to_arrows(&self) -> String {
        self.symbols
            .iter()
            .map(|s| s.arrow().to_string())
            .collect::<Vec<_>>()
            .join(" ")
    }
}

impl fmt::Display for Program {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let ids: Vec<&str> = self.symbols.iter().map(|s| s.id()).collect();
        f.write_str(&ids.join(" "))
    }
}

impl FromStr for Program {
    type Err = ProgramParseError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Program::parse(s)
    }
}

impl From<Vec<Symbol>> for Program {
    fn from(symbols: Vec<Symbol>) -> Self {
        Program { symbols }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_mixed_separators_and_arrows() {
        let p = Program::parse("up, up rotate_left  ↱,↻↻").unwrap();
        assert_eq!(
            p.symbols,
            vec![
                Symbol::Up,
                Symbol::Up,
                Symbol::RotateLeft,
                Symbol::ForwardRight,
                Symbol::RotateRight,
                Symbol::RotateRight
            ]
        );
        assert_eq!(
            p.to_string(),
            "up up rotate_left forward_right rotate_right rotate_right"
        );
        assert_eq!(p.to_arrows(), "↑ ↑ ↺ ↱ ↻ ↻");
    }

    #[test]
    fn reports_position_of_unknown_word() {
        let err = Program::parse("up jump down").unwrap_err();
        assert_eq!(err.to_string().split(':').next().unwrap(), "word 2");
    }

    #[test]
    fn empty_text_is_empty_program() {
        assert!(Program::parse("  , ").unwrap().is_empty());
    }

    #[test]
    fn display_round_trips() {
        let p = Program::parse("down forward_left rotate_right").unwrap();
        assert_eq!(Program::parse(&p.to_string()).unwrap(), p);
    }
}
