//! Marker segments: the frame, quantisation and Huffman tables, restart interval, scans, EXIF.
//!
//! Only what a baseline (SOF0) or extended-sequential Huffman (SOF1) 8-bit JPEG needs is kept;
//! any other frame type is [`JpegError::Unsupported`] so that the caller can hand the file to a
//! more general decoder. Lengths are checked against the bytes before anything is read, so a
//! segment that claims to run past the end is [`JpegError::Truncated`], never a panic.

use crate::error::{JpegError, corrupt};
use crate::huffman::HuffmanTable;

/// One colour component of the frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Component {
    /// The component identifier the scans refer to.
    pub id: u8,
    /// Horizontal sampling factor, 1–4.
    pub h: u8,
    /// Vertical sampling factor, 1–4.
    pub v: u8,
    /// Index of its quantisation table, 0–3.
    pub table: u8,
}

/// The frame header and what was read around it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The components, in frame order (1 for grey, 3 for colour).
    pub components: Vec<Component>,
    /// The EXIF block (APP1 after `Exif\0\0`, starting at the TIFF header), if any.
    pub exif: Option<Vec<u8>>,
    /// The Adobe APP14 colour transform flag, if the segment is present.
    pub adobe_transform: Option<u8>,
}

/// A scan header: which components, with which tables.
#[derive(Debug, Clone)]
pub(crate) struct ScanHeader {
    /// (index into the frame's components, DC table, AC table).
    pub parts: Vec<(usize, usize, usize)>,
}

/// Big-endian 16-bit value at `at`.
pub(crate) fn be16(bytes: &[u8], at: usize) -> Result<u16, JpegError> {
    match bytes.get(at..at + 2) {
        Some(b) => Ok(u16::from_be_bytes([b[0], b[1]])),
        None => Err(JpegError::Truncated("a marker segment")),
    }
}

/// The body of the segment whose marker ends at `at` (its 2-byte length first), and the
/// position after it.
pub(crate) fn segment(bytes: &[u8], at: usize) -> Result<(&[u8], usize), JpegError> {
    let len = be16(bytes, at)? as usize;
    if len < 2 {
        return Err(corrupt(
            "a marker segment shorter than its own length field",
        ));
    }
    let body = bytes
        .get(at + 2..at + len)
        .ok_or(JpegError::Truncated("a marker segment"))?;
    Ok((body, at + len))
}

/// Reads the next marker at or after `at`, skipping fill bytes (`0xFF` repeated). Returns the
/// marker code and the position after it.
pub(crate) fn next_marker(bytes: &[u8], mut at: usize) -> Result<(u8, usize), JpegError> {
    if at >= bytes.len() {
        return Err(JpegError::Truncated("a marker"));
    }
    if bytes[at] != 0xFF {
        return Err(corrupt("a marker was expected"));
    }
    while bytes.get(at) == Some(&0xFF) {
        at += 1;
    }
    let code = *bytes.get(at).ok_or(JpegError::Truncated("a marker"))?;
    if code == 0 {
        return Err(corrupt("a stuffed zero where a marker was expected"));
    }
    Ok((code, at + 1))
}

/// Parses a start-of-frame body.
pub(crate) fn frame(body: &[u8]) -> Result<(u32, u32, Vec<Component>), JpegError> {
    if body.len() < 6 {
        return Err(JpegError::Truncated("the frame header"));
    }
    if body[0] != 8 {
        return Err(JpegError::Unsupported(format!(
            "{}-bit samples (only 8-bit is read here)",
            body[0]
        )));
    }
    let height = u16::from_be_bytes([body[1], body[2]]) as u32;
    let width = u16::from_be_bytes([body[3], body[4]]) as u32;
    let n = body[5] as usize;
    if height == 0 {
        return Err(JpegError::Unsupported(
            "the height is given after the scan (DNL marker)".to_string(),
        ));
    }
    if width == 0 {
        return Err(corrupt("the frame is 0 pixels wide"));
    }
    if n != 1 && n != 3 {
        return Err(JpegError::Unsupported(format!(
            "{n} colour components (only grey and three-component colour are read here)"
        )));
    }
    if body.len() < 6 + 3 * n {
        return Err(JpegError::Truncated("the frame header"));
    }
    let mut components = Vec::with_capacity(n);
    for c in body[6..6 + 3 * n].chunks_exact(3) {
        let (h, v) = (c[1] >> 4, c[1] & 15);
        if !(1..=4).contains(&h) || !(1..=4).contains(&v) {
            return Err(corrupt(format!("sampling factors {h}×{v}")));
        }
        if c[2] > 3 {
            return Err(corrupt(format!("quantisation table {}", c[2])));
        }
        if components.iter().any(|k: &Component| k.id == c[0]) {
            return Err(corrupt("two components with the same identifier"));
        }
        components.push(Component {
            id: c[0],
            h,
            v,
            table: c[2],
        });
    }
    if n == 1 {
        // A lone component is one block per MCU whatever its factors say (T.81 A.2.2).
        components[0].h = 1;
        components[0].v = 1;
    }
    Ok((width, height, components))
}

/// Parses a DQT body into the tables it defines (values in zigzag order).
pub(crate) fn quant_tables(
    body: &[u8],
    tables: &mut [Option<[u16; 64]>; 4],
) -> Result<(), JpegError> {
    let mut at = 0;
    while at < body.len() {
        let (precision, id) = (body[at] >> 4, (body[at] & 15) as usize);
        at += 1;
        if id > 3 {
            return Err(corrupt(format!("quantisation table {id}")));
        }
        let mut q = [0u16; 64];
        match precision {
            0 => {
                let v = body
                    .get(at..at + 64)
                    .ok_or(JpegError::Truncated("a quantisation table"))?;
                q.iter_mut().zip(v).for_each(|(q, &v)| *q = v as u16);
                at += 64;
            }
            1 => {
                let v = body
                    .get(at..at + 128)
                    .ok_or(JpegError::Truncated("a quantisation table"))?;
                q.iter_mut()
                    .zip(v.chunks_exact(2))
                    .for_each(|(q, v)| *q = u16::from_be_bytes([v[0], v[1]]));
                at += 128;
            }
            p => return Err(corrupt(format!("quantisation precision {p}"))),
        }
        tables[id] = Some(q);
    }
    Ok(())
}

/// Parses a DHT body into the tables it defines: index 0–3 DC, 4–7 AC.
pub(crate) fn huffman_tables(
    body: &[u8],
    tables: &mut [Option<HuffmanTable>; 8],
) -> Result<(), JpegError> {
    let mut at = 0;
    while at < body.len() {
        let (class, id) = (body[at] >> 4, (body[at] & 15) as usize);
        if class > 1 || id > 3 {
            return Err(corrupt(format!("Huffman table class {class}, id {id}")));
        }
        let counts: [u8; 16] = body
            .get(at + 1..at + 17)
            .ok_or(JpegError::Truncated("a Huffman table"))?
            .try_into()
            .expect("16 bytes");
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        let symbols = body
            .get(at + 17..at + 17 + total)
            .ok_or(JpegError::Truncated("a Huffman table"))?;
        tables[class as usize * 4 + id] = Some(HuffmanTable::new(&counts, symbols, class == 1)?);
        at += 17 + total;
    }
    Ok(())
}

/// Parses a scan header against the frame's components.
pub(crate) fn scan_header(body: &[u8], components: &[Component]) -> Result<ScanHeader, JpegError> {
    let n = *body.first().ok_or(JpegError::Truncated("a scan header"))? as usize;
    if n == 0 || n > 4 {
        return Err(corrupt(format!("a scan of {n} components")));
    }
    if body.len() < 1 + 2 * n + 3 {
        return Err(JpegError::Truncated("a scan header"));
    }
    let mut parts = Vec::with_capacity(n);
    for s in body[1..1 + 2 * n].chunks_exact(2) {
        let index = components
            .iter()
            .position(|c| c.id == s[0])
            .ok_or_else(|| corrupt(format!("a scan of the unknown component {}", s[0])))?;
        if parts.iter().any(|p: &(usize, usize, usize)| p.0 == index) {
            return Err(corrupt("a component twice in one scan"));
        }
        let (dc, ac) = ((s[1] >> 4) as usize, (s[1] & 15) as usize);
        if dc > 3 || ac > 3 {
            return Err(corrupt(format!("Huffman tables {dc}/{ac}")));
        }
        parts.push((index, dc, ac));
    }
    let tail = &body[1 + 2 * n..];
    if tail[0] != 0 || tail[1] != 63 || tail[2] != 0 {
        return Err(corrupt("spectral selection in a sequential scan"));
    }
    Ok(ScanHeader { parts })
}
