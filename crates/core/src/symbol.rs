//! The six hand-drawn symbols.
//!
//! The order of [`Symbol::ALL`] is the class index used by every model and confusion matrix;
//! changing it invalidates saved models, so it is fixed here and tested.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Number of symbol classes.
pub const SYMBOL_COUNT: usize = 6;

/// One hand-drawn arrow and the command it stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Symbol {
    /// ↑ — forward one step.
    Up,
    /// ↓ — backward one step, still facing the same way.
    Down,
    /// ↱ — quarter-circle arc forward and to the right.
    ForwardRight,
    /// ↰ — quarter-circle arc forward and to the left.
    ForwardLeft,
    /// ↻ — rotate 45° clockwise on the spot.
    RotateRight,
    /// ↺ — rotate 45° counter-clockwise on the spot.
    RotateLeft,
}

/// A word that is neither a symbol id nor one of the arrow characters.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown symbol `{0}`: expected one of up, down, forward_right, forward_left, rotate_right, rotate_left (or ↑ ↓ ↱ ↰ ↻ ↺)"
)]
pub struct UnknownSymbol(pub String);

impl Symbol {
    /// All symbols in class-index order.
    pub const ALL: [Symbol; SYMBOL_COUNT] = [
        Symbol::Up,
        Symbol::Down,
        Symbol::ForwardRight,
        Symbol::ForwardLeft,
        Symbol::RotateRight,
        Symbol::RotateLeft,
    ];

    /// The project-wide identifier, e.g. `forward_right`.
    pub fn id(self) -> &'static str {
        match self {
            Symbol::Up => "up",
            Symbol::Down => "down",
            Symbol::ForwardRight => "forward_right",
            Symbol::ForwardLeft => "forward_left",
            Symbol::RotateRight => "rotate_right",
            Symbol::RotateLeft => "rotate_left",
        }
    }

    /// The Unicode arrow that children's drawings resemble.
    pub fn arrow(self) -> char {
        match self {
            Symbol::Up => '↑',
            Symbol::Down => '↓',
            Symbol::ForwardRight => '↱',
            Symbol::ForwardLeft => '↰',
            Symbol::RotateRight => '↻',
            Symbol::RotateLeft => '↺',
        }
    }

    /// Class index (position in [`Symbol::ALL`]).
    pub fn index(self) -> usize {
        self as usize
    }

    /// The symbol with the given class index.
    pub fn from_index(index: usize) -> Option<Symbol> {
        Symbol::ALL.get(index).copied()
    }

    /// The symbol a drawing of `self` becomes when mirrored left–right.
    ///
    /// Used to augment training data without inventing labels: ↱ mirrors to ↰ and ↻ to ↺,
    /// while ↑ and ↓ are their own mirror images.
    pub fn mirrored(self) -> Symbol {
        match self {
            Symbol::Up => Symbol::Up,
            Symbol::Down => Symbol::Down,
            Symbol::ForwardRight => Symbol::ForwardLeft,
            Symbol::ForwardLeft => Symbol::ForwardRight,
            Symbol::RotateRight => Symbol::RotateLeft,
            Symbol::RotateLeft => Symbol::RotateRight,
        }
    }
}

impl fmt::Display for Symbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

impl FromStr for Symbol {
    type Err = UnknownSymbol;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let word = s.trim();
        Symbol::ALL
            .into_iter()
            .find(|symbol| {
                symbol.id().eq_ignore_ascii_case(word) || {
                    let mut chars = word.chars();
                    chars.next() == Some(symbol.arrow()) && chars.next().is_none()
                }
            })
            .ok_or_else(|| UnknownSymbol(word.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_indices_are_stable() {
        let ids: Vec<_> = Symbol::ALL.iter().map(|s| s.id()).collect();
        assert_eq!(
            ids,
            [
                "up",
                "down",
                "forward_right",
                "forward_left",
                "rotate_right",
                "rotate_left"
            ]
        );
        for (i, s) in Symbol::ALL.iter().enumerate() {
            assert_eq!(s.index(), i);
            assert_eq!(Symbol::from_index(i), Some(*s));
        }
        assert_eq!(Symbol::from_index(6), None);
    }

    #[test]
    fn parses_ids_and_arrows() {
        for s in Symbol::ALL {
            assert_eq!(s.id().parse::<Symbol>().unwrap(), s);
            assert_eq!(s.arrow().to_string().parse::<Symbol>().unwrap(), s);
        }
        assert!("sideways".parse::<Symbol>().is_err());
        assert!("↑↑".parse::<Symbol>().is_err());
    }

    #[test]
    fn mirroring_is_an_involution() {
        for s in Symbol::ALL {
            assert_eq!(s.mirrored().mirrored(), s);
        }
        assert_eq!(Symbol::RotateRight.mirrored(), Symbol::RotateLeft);
    }

    #[test]
    fn serde_uses_ids() {
        let json = serde_json::to_string(&Symbol::ForwardLeft).unwrap();
        assert_eq!(json, "\"forward_left\"");
        let back: Symbol = serde_json::from_str(&json).unwrap();
        assert_eq!(back, Symbol::ForwardLeft);
    }
}
