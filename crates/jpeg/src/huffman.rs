//! Huffman tables: canonical codes (T.81 Annex C) and the lookups that decode them.
//!
//! Decoding reads the next [`FAST_BITS`] bits once and looks them up: codes no longer than that
//! (almost all of them in photos) are found in one step. For an AC table a second lookup goes
//! further: when the code *and* the coefficient's extra bits both fit in those bits, the entry
//! holds the zero run, the coefficient's value and the total length, so the commonest
//! coefficients cost one lookup and one shift. Longer codes are found by comparing the next
//! 16 bits with each length's upper bound, as in T.81 F.2.2.3.

use crate::error::{JpegError, corrupt};

/// The run of a [`HuffmanTable::fast_ac`] entry that stands for the end of the block (real
/// runs are 0–15).
pub(crate) const END_OF_BLOCK: u32 = 255;

/// Bits looked up at once.
pub(crate) const FAST_BITS: u32 = 9;
const FAST_SIZE: usize = 1 << FAST_BITS;

/// One decoding table.
#[derive(Debug, Clone)]
pub(crate) struct HuffmanTable {
    /// For each `FAST_BITS`-bit prefix: `length << 8 | symbol`, or 0 when the code is longer.
    fast: Box<[u16; FAST_SIZE]>,
    /// AC tables only: `value << 16 | run << 8 | total length`, `END_OF_BLOCK << 8 | length`
    /// for the end of a block, or 0.
    fast_ac: Box<[i32; FAST_SIZE]>,
    /// For lengths 1–16: one past the largest code of that length, left-aligned in 16 bits
    /// (entry 17 is a sentinel above every 16-bit value).
    bound: [u32; 18],
    /// For lengths 1–16: index of the first symbol of that length minus its first code.
    offset: [i32; 17],
    symbols: [u8; 256],
}

impl HuffmanTable {
    /// Builds the table from the DHT counts (codes of each length 1–16) and symbols.
    pub(crate) fn new(counts: &[u8; 16], symbols: &[u8], ac: bool) -> Result<Self, JpegError> {
        if symbols.len() > 256 {
            return Err(corrupt("a Huffman table of more than 256 symbols"));
        }
        let mut table = HuffmanTable {
            fast: Box::new([0; FAST_SIZE]),
            fast_ac: Box::new([0; FAST_SIZE]),
            bound: [0; 18],
            offset: [0; 17],
            symbols: [0; 256],
        };
        table.symbols[..symbols.len()].copy_from_slice(symbols);
        let mut code = 0u32;
        let mut index = 0usize;
        for len in 1..=16u32 {
            let count = counts[len as usize - 1] as usize;
            table.offset[len as usize] = index as i32 - code as i32;
            for _ in 0..count {
                if code >= 1 << len {
                    return Err(corrupt("a Huffman table with more codes than fit"));
                }
                if len <= FAST_BITS {
                    let shift = FAST_BITS - len;
                    let first = (code << shift) as usize;
                    for e in &mut table.fast[first..first + (1 << shift)] {
                        *e = (len as u16) << 8 | symbols[index] as u16;
                    }
                }
                code += 1;
                index += 1;
            }
            table.bound[len as usize] = code << (16 - len);
            code <<= 1;
        }
        table.bound[17] = u32::MAX;
        if ac {
            for (prefix, &e) in table.fast.iter().enumerate() {
                if e == 0 {
                    continue;
                }
                let (len, rs) = ((e >> 8) as u32, (e & 255) as u32);
                let (run, size) = (rs >> 4, rs & 15);
                if rs == 0 {
                    // End of block: found in the same lookup as a coefficient, so a block's
                    // last symbol costs no second one.
                    table.fast_ac[prefix] = (END_OF_BLOCK << 8) as i32 | len as i32;
                    continue;
                }
                if size == 0 || len + size > FAST_BITS {
                    continue;
                }
                let bits = (prefix as u32 >> (FAST_BITS - len - size)) & ((1 << size) - 1);
                let value = extend(bits, size);
                table.fast_ac[prefix] = value << 16 | (run << 8) as i32 | (len + size) as i32;
            }
        }
        Ok(table)
    }

    /// The fast entry for a prefix: `length << 8 | symbol`, 0 when longer.
    #[inline(always)]
    pub(crate) fn fast(&self, prefix: usize) -> u16 {
        self.fast[prefix]
    }

    /// The combined AC entry for a prefix, 0 when not available.
    #[inline(always)]
    pub(crate) fn fast_ac(&self, prefix: usize) -> i32 {
        self.fast_ac[prefix]
    }

    /// The symbol and code length for a code longer than [`FAST_BITS`], from the next 16 bits;
    /// `None` for a bit pattern that is no code.
    #[inline(never)]
    pub(crate) fn slow(&self, next16: u32) -> Option<(u8, u32)> {
        let mut len = FAST_BITS + 1;
        while next16 >= self.bound[len as usize] {
            len += 1;
        }
        if len > 16 {
            return None;
        }
        let code = (next16 >> (16 - len)) as i32;
        let index = code + self.offset[len as usize];
        if !(0..256).contains(&index) {
            return None;
        }
        Some((self.symbols[index as usize], len))
    }
}

/// Sign extension of a coefficient's `size` extra bits (T.81 F.2.2.1), `size` 0–16 with
/// `bits < 1 << size`. Without a branch: values below half the range are negative.
#[inline(always)]
pub(crate) fn extend(bits: u32, size: u32) -> i32 {
    let (v, range) = (bits as i32, 1i32 << size);
    // For size 0 (bits 0) the half range is 0 and the value stays 0.
    let negative = i32::from(v < range >> 1);
    v - negative * (range - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extension_matches_its_definition_for_every_size() {
        for size in 0..=16u32 {
            for bits in 0..1u32 << size {
                let want = if size == 0 {
                    0
                } else if bits < 1 << (size - 1) {
                    bits as i32 - (1 << size) + 1
                } else {
                    bits as i32
                };
                assert_eq!(extend(bits, size), want, "{bits} of {size} bits");
            }
        }
    }

    #[test]
    fn extension_follows_the_standard() {
        assert_eq!(extend(0, 1), -1);
        assert_eq!(extend(1, 1), 1);
        assert_eq!(extend(0b00, 2), -3);
        assert_eq!(extend(0b01, 2), -2);
        assert_eq!(extend(0b10, 2), 2);
        assert_eq!(extend(0b11, 2), 3);
        assert_eq!(extend(0, 11), -2047);
    }

    #[test]
    fn canonical_codes_of_a_small_table() {
        // Two codes of length 2 (00, 01), one of length 3 (100), one of length 12.
        let mut counts = [0u8; 16];
        counts[1] = 2;
        counts[2] = 1;
        counts[11] = 1;
        let t = HuffmanTable::new(&counts, &[7, 8, 9, 0x21], true).unwrap();
        assert_eq!(t.fast(0b00_0000000), 2 << 8 | 7);
        assert_eq!(t.fast(0b01_1111111), 2 << 8 | 8);
        assert_eq!(t.fast(0b100_000000), 3 << 8 | 9);
        // The 12-bit code is 1010 0000 0000 (after 101 come the longer codes, shifted).
        assert_eq!(t.fast(0b101_000000), 0);
        assert_eq!(t.slow(0b1010_0000_0000_0000), Some((0x21, 12)));
        assert_eq!(t.slow(0b1111_1111_1111_1111), None);
        // Symbol 7 read as an AC symbol: run 0, size 7, extra bits 0000000 → −127.
        assert_eq!(t.fast_ac(0b00_0000000), (-127 << 16) | 9);
        // Symbol 0 as an AC symbol is the end of the block, whatever follows its code.
        let t = HuffmanTable::new(&counts, &[0, 8, 9, 0x21], true).unwrap();
        assert_eq!(t.fast_ac(0b00_1010101), (END_OF_BLOCK << 8) as i32 | 2);
        assert_eq!(t.fast_ac(0b00_0000000), (END_OF_BLOCK << 8) as i32 | 2);
    }

    #[test]
    fn too_many_codes_are_refused() {
        let mut counts = [0u8; 16];
        counts[0] = 3; // three 1-bit codes cannot exist
        assert!(HuffmanTable::new(&counts, &[1, 2, 3], false).is_err());
    }
}
