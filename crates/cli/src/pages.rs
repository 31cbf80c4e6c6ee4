//! Parquet page checksums: the CRC-32 that parquet-format defines for a page
//! (`PageHeader.crc`, field 4: the CRC-32 of zlib, ISO-HDLC polynomial, of the page's
//! bytes as stored, after compression, the header excluded), written into every page of
//! every map we write, and every page of a file checked before it is read.
//!
//! - **Writing.** parquet-rs 60 writes no checksum, and its page header type is private to
//!   it. [`insert_crc`] therefore adds the field to a header it serialised: in Thrift's
//!   compact protocol a header starts with its three required fields (`type`,
//!   `uncompressed_page_size`, `compressed_page_size`: each a field byte `0x15`, delta 1
//!   and type i32, and a zig-zag varint), then the page-type header (field 5, 7 or 8, its
//!   field byte holding the delta from field 3). The CRC goes between them as field 4 (`0x15`
//!   and its varint) and the next field byte's delta drops by one. Only exactly that layout
//!   is patched; anything else is an error, never a file without checksums (a test reads the
//!   checksums back with parquet-rs's reader, which verifies them, and pyarrow's
//!   `page_checksum_verification` does so in the Python tests).
//! - **Reading.** parquet-rs's reader checks a page's CRC (its `crc` feature) only on the
//!   pages it decodes, so a damaged column that a reader does not ask for would go unseen,
//!   and it passes a page without a CRC. [`verify`] walks every page of every column chunk
//!   from the footer's offsets: each page header parsed, each page's bytes checked against
//!   its CRC (a page without one is an error), the pages tiling the chunk exactly, their
//!   values adding up to the chunk's. It reads the file once and decompresses nothing.

use std::fmt;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};

use parquet::file::metadata::ParquetMetaData;

/// Compact-protocol type ids.
const I32: u8 = 5;
const STRUCT: u8 = 12;
/// Nesting deeper than this in a page header is damage (parquet-format nests three deep).
const MAX_DEPTH: u32 = 16;

/// `header` (a page header as parquet-rs serialised it, without a CRC) with `crc` as its
/// field 4, appended to `out`. An error if the header is not laid out as expected.
pub(crate) fn insert_crc(header: &[u8], crc: u32, out: &mut Vec<u8>) -> Result<(), String> {
    let mut r = Compact { b: header, pos: 0 };
    for field in 1..=3 {
        let b = r.byte()?;
        if b != (1 << 4) | I32 {
            return Err(format!("page header field {field}: byte 0x{b:02x}, not an i32 field one after the last"));
        }
        r.varint()?;
    }
    let split = r.pos;
    let next = r.byte()?;
    if next >> 4 < 2 {
        return Err(format!("page header after field 3: byte 0x{next:02x}, not a field after field 4"));
    }
    out.extend_from_slice(&header[..split]);
    out.push((1 << 4) | I32);
    #[allow(clippy::cast_possible_wrap, reason = "the CRC's bits as Thrift's i32")]
    push_varint(out, zigzag(crc as i32));
    out.push(next - (1 << 4));
    out.extend_from_slice(&header[split + 1..]);
    Ok(())
}

/// The zig-zag encoding of an i32 (0, −1, 1, −2 … → 0, 1, 2, 3 …).
#[allow(clippy::cast_sign_loss, reason = "zig-zag: the bits")]
fn zigzag(n: i32) -> u64 {
    u64::from(((n << 1) ^ (n >> 31)) as u32)
}

fn push_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8 & 0x7F) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// A reader of Thrift's compact protocol over a byte slice: only what a page header needs,
/// every read bounded by the slice (damage is an error, never a panic or a long loop).
struct Compact<'a> {
    b: &'a [u8],
    pos: usize,
}

impl Compact<'_> {
    fn byte(&mut self) -> Result<u8, String> {
        let b = *self.b.get(self.pos).ok_or("the page header ends early")?;
        self.pos += 1;
        Ok(b)
    }

    fn varint(&mut self) -> Result<u64, String> {
        let mut v = 0u64;
        for shift in (0..70).step_by(7) {
            let b = self.byte()?;
            v |= u64::from(b & 0x7F) << shift.min(63);
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err("a varint of more than 10 bytes in the page header".into())
    }

    /// A zig-zag varint as an i64 (i16, i32 and i64 fields alike).
    #[allow(clippy::cast_possible_wrap, reason = "zig-zag: the bits")]
    fn int(&mut self) -> Result<i64, String> {
        let v = self.varint()?;
        Ok((v >> 1) as i64 ^ -((v & 1) as i64))
    }

    /// The next field's id and type, `None` at the struct's end; `last` is the previous id.
    fn field(&mut self, last: &mut i64) -> Result<Option<(i64, u8)>, String> {
        let b = self.byte()?;
        let ty = b & 0x0F;
        if ty == 0 {
            return Ok(None);
        }
        let id = if b >> 4 == 0 { self.int()? } else { last.saturating_add(i64::from(b >> 4)) };
        *last = id;
        Ok(Some((id, ty)))
    }

    fn skip_bytes(&mut self, n: u64) -> Result<(), String> {
        let n = usize::try_from(n).map_err(|_| "a length beyond memory in the page header")?;
        if n > self.b.len() - self.pos {
            return Err("the page header ends early".into());
        }
        self.pos += n;
        Ok(())
    }

    /// Skip a value of type `ty`.
    fn skip(&mut self, ty: u8, depth: u32) -> Result<(), String> {
        if depth > MAX_DEPTH {
            return Err("the page header nests too deep".into());
        }
        match ty {
            1 | 2 => Ok(()),
            3 => self.skip_bytes(1),
            4..=6 => self.varint().map(|_| ()),
            7 => self.skip_bytes(8),
            8 => {
                let n = self.varint()?;
                self.skip_bytes(n)
            }
            9 | 10 => {
                let h = self.byte()?;
                let n = if h >> 4 == 15 { self.varint()? } else { u64::from(h >> 4) };
                for _ in 0..n {
                    self.skip_element(h & 0x0F, depth + 1)?;
                }
                Ok(())
            }
            11 => {
                let n = self.varint()?;
                if n == 0 {
                    return Ok(());
                }
                let kv = self.byte()?;
                for _ in 0..n {
                    self.skip_element(kv >> 4, depth + 1)?;
                    self.skip_element(kv & 0x0F, depth + 1)?;
                }
                Ok(())
            }
            STRUCT => {
                let mut last = 0;
                while let Some((_, t)) = self.field(&mut last)? {
                    self.skip(t, depth + 1)?;
                }
                Ok(())
            }
            13 => self.skip_bytes(16),
            t => Err(format!("unknown Thrift type {t} in the page header")),
        }
    }

    /// Skip a list, set or map element (a boolean element is a byte of its own).
    fn skip_element(&mut self, ty: u8, depth: u32) -> Result<(), String> {
        if ty == 1 || ty == 2 { self.skip_bytes(1) } else { self.skip(ty, depth) }
    }

    /// A page-type header's value count and encodings (the rest skipped): `v1` for a data
    /// page (fields 1 `num_values`, 2 `encoding`, 3 and 4 the levels' encodings), a
    /// dictionary page's too (fields 1 and 2), `v2` for a data page v2 (1 `num_values`,
    /// 4 `encoding`).
    fn page_header(&mut self, v2: bool) -> Result<PageTypeHeader, String> {
        let (mut last, mut n, mut encoding, mut levels) = (0, None, None, Vec::new());
        while let Some((id, ty)) = self.field(&mut last)? {
            match (id, ty, v2) {
                (1, I32, _) => n = Some(self.int()?),
                (2, I32, false) | (4, I32, true) => encoding = Some(self.int()?),
                (3 | 4, I32, false) => levels.push(self.int()?),
                _ => self.skip(ty, 1)?,
            }
        }
        Ok((n, encoding, levels))
    }
}

/// A page-type header's value count, value encoding and level encodings.
type PageTypeHeader = (Option<i64>, Option<i64>, Vec<i64>);

/// What a page header says.
#[derive(Debug, Default)]
struct Header {
    page_type: Option<i64>,
    compressed: Option<i64>,
    crc: Option<i64>,
    /// The page's values.
    values: Option<i64>,
    /// The encoding of its values, and of its levels (a data page v1).
    encoding: Option<i64>,
    levels: Vec<i64>,
    /// The header's length in bytes.
    len: usize,
}

/// Parse the page header at the start of `b`.
fn header(b: &[u8]) -> Result<Header, String> {
    let mut r = Compact { b, pos: 0 };
    let mut h = Header::default();
    let mut last = 0;
    while let Some((id, ty)) = r.field(&mut last)? {
        match (id, ty) {
            (1, I32) => h.page_type = Some(r.int()?),
            (3, I32) => h.compressed = Some(r.int()?),
            (4, I32) => h.crc = Some(r.int()?),
            (5 | 7 | 8, STRUCT) => (h.values, h.encoding, h.levels) = r.page_header(id == 8)?,
            _ => r.skip(ty, 0)?,
        }
    }
    h.len = r.pos;
    Ok(h)
}

/// Damage found by [`verify`]: where, and what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Damage {
    /// The column's name (its path in the schema).
    pub(crate) column: String,
    /// The row group, from 0.
    pub(crate) row_group: usize,
    pub(crate) what: String,
}

impl fmt::Display for Damage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "column {}, row group {}: {}", self.column, self.row_group, self.what)
    }
}

/// What [`verify`] checked.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Checked {
    pub(crate) pages: u64,
    pub(crate) bytes: u64,
}

/// Check every page of `file`, whose footer is `meta`: see the module doc.
pub(crate) fn verify(file: &File, meta: &ParquetMetaData) -> Result<Checked, Damage> {
    let size = file.metadata().map_or(u64::MAX, |m| m.len());
    let mut checked = Checked::default();
    let mut buf = Vec::new();
    let mut reader = file;
    for (g, group) in meta.row_groups().iter().enumerate() {
        for chunk in group.columns() {
            let damage = |what: String| Damage { column: chunk.column_path().string(), row_group: g, what };
            let start = chunk.dictionary_page_offset().unwrap_or(chunk.data_page_offset());
            let (Ok(start), Ok(len)) = (u64::try_from(start), u64::try_from(chunk.compressed_size())) else {
                return Err(damage(format!("the footer gives offset {start} and length {}", chunk.compressed_size())));
            };
            if start.checked_add(len).is_none_or(|end| end > size) {
                return Err(damage(format!(
                    "the footer puts it at bytes {start}..{} of a file of {size} bytes (truncated?)",
                    start.saturating_add(len)
                )));
            }
            buf.clear();
            reader.seek(SeekFrom::Start(start)).map_err(|e| damage(format!("could not seek: {e}")))?;
            reader.take(len).read_to_end(&mut buf).map_err(|e| damage(format!("could not read it: {e}")))?;
            if buf.len() as u64 != len {
                return Err(damage(format!("the file ends at byte {} inside it", start + buf.len() as u64)));
            }
            let encodings: Vec<i64> = chunk.encodings().map(|e| i64::from(e as i32)).collect();
            let values = verify_chunk(&buf, &encodings).map_err(damage)?;
            checked.pages += values.1;
            if values.0 != chunk.num_values() {
                return Err(damage(format!(
                    "its pages hold {} values, the footer says {}",
                    values.0,
                    chunk.num_values()
                )));
            }
            checked.bytes += len;
        }
    }
    Ok(checked)
}

/// Check the pages of one column chunk's bytes, whose footer lists `encodings`: their data
/// values and their count. (The checksum covers a page's bytes, not its header: a header is
/// checked to name a known page type, a value encoding the footer lists and RLE levels,
/// and the pages to tile the chunk and to hold its values.)
fn verify_chunk(buf: &[u8], encodings: &[i64]) -> Result<(i64, u64), String> {
    let (mut pos, mut values, mut page) = (0usize, 0i64, 0u64);
    while pos < buf.len() {
        let at = |what: &str| format!("page {page} (at byte {pos} of the chunk): {what}");
        let h = header(&buf[pos..]).map_err(|e| at(&e))?;
        let Some(size) = h.compressed.and_then(|c| usize::try_from(c).ok()) else {
            return Err(at("its header gives no page size"));
        };
        let body = pos + h.len;
        if size > buf.len() - body {
            return Err(at(&format!("its {size} bytes run past the chunk's end")));
        }
        let Some(stored) = h.crc else {
            return Err(at(
                "it has no checksum (a file written by an older stewart-sweep, or by another writer without page checksums)",
            ));
        };
        let computed = crc32fast::hash(&buf[body..body + size]);
        #[allow(clippy::cast_sign_loss, clippy::cast_possible_truncation, reason = "the i32's bits")]
        let stored = stored as i32 as u32;
        if stored != computed {
            return Err(at(&format!("checksum mismatch (stored 0x{stored:08x}, computed 0x{computed:08x})")));
        }
        if let Some(e) = h.encoding.filter(|e| !encodings.contains(e)) {
            return Err(at(&format!("its header names encoding {e}, which the footer does not list")));
        }
        // RLE or the old BIT_PACKED
        if let Some(e) = h.levels.iter().find(|e| !matches!(e, 3 | 4)) {
            return Err(at(&format!("its header names encoding {e} for levels, not RLE")));
        }
        match h.page_type {
            Some(0 | 3) => values += h.values.ok_or_else(|| at("a data page whose header gives no value count"))?,
            Some(2) => {}
            t => return Err(at(&format!("its header gives page type {t:?}, not a data or dictionary page"))),
        }
        pos = body + size;
        page += 1;
    }
    Ok((values, page))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crc_goes_in_as_field_four_and_reads_back() {
        // type DATA_PAGE, sizes 300 and 200, then field 5 (a data page header: num_values 7,
        // encodings PLAIN, RLE, RLE) and the end
        let plain = [0x15, 0x00, 0x15, 0xd8, 0x04, 0x15, 0x90, 0x03, 0x2c, 0x15, 0x0e, 0x15, 0, 0x15, 6, 0x15, 6, 0, 0];
        let h = header(&plain).unwrap();
        assert_eq!(
            (h.page_type, h.compressed, h.crc, h.values, h.len),
            (Some(0), Some(200), None, Some(7), plain.len())
        );
        for crc in [0, 1, 0x7fff_ffff, 0x8000_0000, 0xdead_beef, u32::MAX] {
            let mut out = Vec::new();
            insert_crc(&plain, crc, &mut out).unwrap();
            let h = header(&out).unwrap();
            #[allow(clippy::cast_sign_loss, clippy::cast_possible_truncation)]
            let back = h.crc.map(|c| c as i32 as u32);
            assert_eq!(
                (h.page_type, h.compressed, back, h.values, h.len),
                (Some(0), Some(200), Some(crc), Some(7), out.len())
            );
        }
        // a header laid out otherwise is refused
        let mut out = Vec::new();
        assert!(insert_crc(&plain[2..], 1, &mut out).is_err());
        assert!(insert_crc(&[0x15, 0, 0x15, 2, 0x15, 2, 0x15, 9], 1, &mut out).is_err(), "a CRC already there");
    }

    #[test]
    fn damaged_headers_are_errors_not_panics() {
        let plain = [0x15, 0x00, 0x15, 0xd8, 0x04, 0x15, 0x90, 0x03, 0x2c, 0x15, 0x0e, 0x15, 0, 0x15, 6, 0x15, 6, 0, 0];
        for cut in 0..plain.len() {
            assert!(header(&plain[..cut]).is_err(), "cut at {cut}");
        }
        // every single-byte value at every position: an error or a header, never a panic
        for i in 0..plain.len() {
            for v in 0..=255u8 {
                let mut b = plain;
                b[i] = v;
                let _ = header(&b);
                let _ = verify_chunk(&b, &[0, 3]);
            }
        }
        // nesting without end
        assert!(header(&[0x1c; 64]).is_err());
    }
}
