//! Join codes and the teacher's token, drawn from the operating system's randomness.
//!
//! A join code is what a child types when the QR code cannot be scanned: six characters from
//! an alphabet without look-alikes (no 0/O/Q, 1/I/L, 5/S, 6/G, 8/B, 2/Z), about 2^27 codes, so that a
//! class of six groups cannot guess another group's code by trying. The teacher's token is 128
//! bits in hex, as Jupyter's.

use rand::RngExt;

/// The characters of a join code.
pub const CODE_ALPHABET: &[u8] = b"ACDEFHJKMNPRTUVWXY34679";

/// Characters in a join code.
pub const CODE_LENGTH: usize = 6;

/// A new random join code.
pub fn join_code() -> String {
    let mut rng = rand::rng();
    (0..CODE_LENGTH)
        .map(|_| CODE_ALPHABET[rng.random_range(0..CODE_ALPHABET.len())] as char)
        .collect()
}

/// A join code as a child may type it (lower case, spaces, dashes), in its stored form;
/// `None` when it cannot be one.
pub fn normalise_code(typed: &str) -> Option<String> {
    let code: String = typed
        .chars()
        .filter(|c| !c.is_whitespace() && *c != '-')
        .map(|c| c.to_ascii_uppercase())
        .collect();
    (code.len() == CODE_LENGTH && code.bytes().all(|b| CODE_ALPHABET.contains(&b))).then_some(code)
}

/// A new teacher token: 32 hex digits.
pub fn token() -> String {
    let bytes: [u8; 16] = rand::rng().random();
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Compares two secrets in time that does not depend on where they differ.
pub fn same_secret(a: &str, b: &str) -> bool {
    a.len() == b.len()
        && a.bytes()
            .zip(b.bytes())
            .fold(0u8, |acc, (x, y)| acc | (x ^ y))
            == 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn codes_use_the_alphabet_and_differ() {
        let codes: HashSet<String> = (0..1000).map(|_| join_code()).collect();
        assert!(codes.len() > 990, "{} distinct of 1000", codes.len());
        for code in &codes {
            assert_eq!(code.len(), CODE_LENGTH);
            assert_eq!(normalise_code(code).as_deref(), Some(code.as_str()));
        }
    }

    #[test]
    fn typed_codes_are_tidied_or_refused() {
        assert_eq!(normalise_code(" ac-d 3 4 6 ").as_deref(), Some("ACD346"));
        assert_eq!(normalise_code("ACD34"), None);
        assert_eq!(normalise_code("ACD340"), None);
        assert_eq!(normalise_code("../etc"), None);
    }

    #[test]
    fn tokens_are_long_and_compared_whole() {
        let t = token();
        assert_eq!(t.len(), 32);
        assert!(same_secret(&t, &t.clone()));
        assert!(!same_secret(&t, &token()));
        assert!(!same_secret(&t, &t[..31]));
    }
}
