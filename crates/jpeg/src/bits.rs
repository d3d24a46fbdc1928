//! The entropy-coded bit stream: byte stuffing, markers, and running out of data.
//!
//! Bits are kept left-aligned in a 64-bit word, so the next code is always its top bits. A
//! stuffed `FF 00` is one `FF` byte; any other `FF xx` is a marker, where the stream stops and
//! zero bits are supplied instead (as libjpeg does), so a file cut short decodes to grey below
//! the cut instead of failing; [`BitReader::overrun`] says how far past the end it went.

/// Reads bits from entropy-coded data.
pub(crate) struct BitReader<'a> {
    data: &'a [u8],
    /// Next unread byte.
    pos: usize,
    /// Valid bits, left-aligned.
    bits: u64,
    /// How many of `bits` are valid.
    count: u32,
    /// Whether a marker (or the end of the data) stopped the stream.
    stopped: bool,
    /// Zero bytes supplied after the stream stopped.
    padded: usize,
}

impl<'a> BitReader<'a> {
    /// Starts reading at `pos`.
    pub(crate) fn new(data: &'a [u8], pos: usize) -> Self {
        BitReader {
            data,
            pos,
            bits: 0,
            count: 0,
            stopped: false,
            padded: 0,
        }
    }

    /// Makes at least 56 bits valid.
    ///
    /// The usual case has no branch that depends on the data: when the next eight bytes hold
    /// no 0xFF, the whole word is set below the valid bits and the bytes that fit whole are
    /// counted as read (none when 56 bits or more are valid already). The bits of the bytes
    /// after them are set too, at the places the next refill sets them again from the same
    /// bytes, so setting them twice changes nothing: the bits below the valid ones are always
    /// zero or the stream's own next bits (a test checks this against reading bit by bit).
    #[inline(always)]
    pub(crate) fn refill(&mut self) {
        if self.pos + 8 <= self.data.len() && !self.stopped {
            let word = u64::from_be_bytes(
                self.data[self.pos..self.pos + 8]
                    .try_into()
                    .expect("8 bytes"),
            );
            // A byte is 0xFF exactly when its complement is 0.
            let inv = !word;
            let has_ff = inv.wrapping_sub(0x0101_0101_0101_0101) & !inv & 0x8080_8080_8080_8080;
            if has_ff == 0 {
                self.bits |= word >> self.count;
                let take = (63 - self.count) / 8;
                self.pos += take as usize;
                self.count += 8 * take;
                return;
            }
        }
        while self.count < 56 {
            let byte = self.next_byte();
            self.bits |= (byte as u64) << (56 - self.count);
            self.count += 8;
        }
    }

    fn next_byte(&mut self) -> u8 {
        if !self.stopped {
            if let Some(&b) = self.data.get(self.pos) {
                if b != 0xFF {
                    self.pos += 1;
                    return b;
                }
                if self.data.get(self.pos + 1) == Some(&0) {
                    self.pos += 2;
                    return 0xFF;
                }
            }
            self.stopped = true;
        }
        self.padded += 1;
        0
    }

    /// The next 32 bits, without consuming them (valid after [`refill`](Self::refill)).
    #[inline(always)]
    pub(crate) fn peek32(&self) -> u32 {
        (self.bits >> 32) as u32
    }

    /// Drops `n` bits (at most the valid count).
    #[inline(always)]
    pub(crate) fn consume(&mut self, n: u32) {
        self.bits <<= n;
        self.count -= n;
    }

    /// Reads `n` bits, 0–16, as an unsigned value (without a branch: shifted in two steps,
    /// `n` = 0 gives 0).
    #[inline(always)]
    pub(crate) fn take(&mut self, n: u32) -> u32 {
        let v = ((self.bits >> 1) >> (63 - n)) as u32;
        self.consume(n);
        v
    }

    /// Valid bits left.
    #[inline(always)]
    pub(crate) fn count(&self) -> u32 {
        self.count
    }

    /// Zero bytes past the stream's end that have been read (not just buffered).
    pub(crate) fn overrun(&self) -> usize {
        self.padded.saturating_sub(self.count as usize / 8)
    }

    /// At a restart interval: drops the partial byte and skips the RSTn marker, searching
    /// forward for it if the data before it is damaged. Returns whether one was found (false:
    /// the data ended, or another marker came first; the scan is over).
    pub(crate) fn restart(&mut self) -> bool {
        // Zero bytes buffered but not read are dropped with the bits; those read stay counted,
        // so a stream that ran out keeps its overrun across intervals.
        self.padded = self.overrun();
        self.bits = 0;
        self.count = 0;
        self.stopped = false;
        let mut at = self.pos;
        while at + 1 < self.data.len() {
            if self.data[at] == 0xFF && (0xD0..=0xD7).contains(&self.data[at + 1]) {
                self.pos = at + 2;
                return true;
            }
            if self.data[at] == 0xFF && self.data[at + 1] != 0 && self.data[at + 1] != 0xFF {
                // Another marker: the scan ended early; read no further.
                self.pos = at;
                self.stopped = true;
                return false;
            }
            at += 1;
        }
        self.pos = self.data.len();
        self.stopped = true;
        false
    }

    /// The position of the first marker after the bits read so far (where the scan ends).
    pub(crate) fn end_of_scan(&self) -> usize {
        let mut at = self.pos.min(self.data.len());
        while at + 1 < self.data.len() {
            if self.data[at] == 0xFF {
                let next = self.data[at + 1];
                if next != 0 && next != 0xFF && !(0xD0..=0xD7).contains(&next) {
                    return at;
                }
            }
            at += 1;
        }
        self.data.len()
    }
}

#[cfg(test)]
mod tests {
    use super::BitReader;

    #[test]
    fn stuffed_bytes_and_markers() {
        let data = [0xAB, 0xFF, 0x00, 0x12, 0xFF, 0xD9];
        let mut r = BitReader::new(&data, 0);
        r.refill();
        assert_eq!(r.take(8), 0xAB);
        assert_eq!(r.take(8), 0xFF);
        assert_eq!(r.take(4), 0x1);
        assert_eq!(r.take(4), 0x2);
        // After the marker, zeros.
        assert_eq!(r.overrun(), 0, "zeros buffered but not yet read");
        assert_eq!(r.take(16), 0);
        r.refill();
        assert_eq!(r.take(32), 0);
        assert!(r.overrun() > 0);
        assert_eq!(r.end_of_scan(), 4);
    }

    #[test]
    fn the_fast_refill_matches_the_bytewise_one() {
        let data: Vec<u8> = (0..40u32).map(|i| (i * 37 + 11) as u8).collect();
        assert!(!data.contains(&0xFF));
        let mut r = BitReader::new(&data, 0);
        let mut got = Vec::new();
        for n in [3u32, 13, 7, 16, 1, 9, 11, 16, 16, 5] {
            r.refill();
            got.push(r.take(n));
        }
        // The same bits read one at a time from the bytes.
        let bit = |i: usize| (data[i / 8] >> (7 - i % 8)) & 1;
        let mut at = 0;
        for (n, v) in [3u32, 13, 7, 16, 1, 9, 11, 16, 16, 5].iter().zip(got) {
            let mut want = 0u32;
            for _ in 0..*n {
                want = want << 1 | bit(at) as u32;
                at += 1;
            }
            assert_eq!(v, want);
        }
    }

    /// Reads of every length, with refills whenever fewer bits are valid than the next read
    /// needs (as the decoder does) or at every read, through stuffed bytes, give the stream's
    /// bits in order: the bits the fast refill sets ahead of the valid ones never disturb a
    /// later refill.
    #[test]
    fn reads_and_refills_in_any_pattern_give_the_stream_in_order() {
        // Data bytes with 0xFF (stuffed as FF 00) now and then, then a marker.
        let mut state = 0x2545_F491u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state
        };
        let plain: Vec<u8> = (0..3000)
            .map(|_| {
                let v = next();
                if v % 23 == 0 { 0xFF } else { (v >> 8) as u8 }
            })
            .collect();
        let mut data = Vec::new();
        for &b in &plain {
            data.push(b);
            if b == 0xFF {
                data.push(0);
            }
        }
        data.extend_from_slice(&[0xFF, 0xD9]);
        let bit = |i: usize| (plain[i / 8] >> (7 - i % 8)) & 1;
        for always in [false, true] {
            let mut r = BitReader::new(&data, 0);
            let mut at = 0usize;
            while at + 16 <= plain.len() * 8 {
                let n = next() % 17;
                if always || r.count() < n.max(1) {
                    r.refill();
                }
                let got = r.take(n);
                let mut want = 0u32;
                for _ in 0..n {
                    want = want << 1 | bit(at) as u32;
                    at += 1;
                }
                assert_eq!(got, want, "{n} bits at bit {}", at - n as usize);
            }
        }
    }

    #[test]
    fn restart_skips_the_marker() {
        let data = [0x80, 0xFF, 0xD0, 0xC0, 0xFF, 0xD9];
        let mut r = BitReader::new(&data, 0);
        r.refill();
        assert_eq!(r.take(1), 1);
        assert!(r.restart());
        r.refill();
        assert_eq!(r.take(2), 0b11);
    }
}
