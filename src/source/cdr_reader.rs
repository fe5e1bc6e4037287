//! A little-endian CDR (XCDR1, as used by ROS 2) read cursor.
//!
//! This file owns the byte-level decoding rules: the 4-byte encapsulation header, alignment of
//! primitives to their size relative to the end of that header, strings as `u32` length
//! (including the NUL) + bytes + NUL, and sequences as `u32` count + elements. Each read names the
//! field, so a failure says which field at which byte offset (counted from the start of the
//! payload, header included) went wrong.

use super::error::SourceError;

/// Encapsulation header of little-endian plain CDR.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A read cursor over one CDR payload.
pub struct CdrReader<'a> {
    buf: &'a [u8],
    pos: usize,
    context: &'a str,
}

impl<'a> CdrReader<'a> {
    /// Checks the encapsulation header (little-endian CDR only) and positions after it.
    /// `context` names the message in errors (e.g. `topic /imu/data, sequence 7`).
    pub fn new(buf: &'a [u8], context: &'a str) -> Result<Self, SourceError> {
        let r = CdrReader { buf, pos: 0, context };
        if buf.len() < 4 {
            return Err(r.err("encapsulation header", "payload shorter than 4 bytes".into()));
        }
        if buf[0..2] != CDR_LE_HEADER[0..2] {
            return Err(r.err(
                "encapsulation header",
                format!(
                    "representation id {:02x} {:02x} is not little-endian CDR (00 01)",
                    buf[0], buf[1]
                ),
            ));
        }
        Ok(CdrReader { pos: 4, ..r })
    }

    /// Byte offset of the next read.
    pub fn position(&self) -> usize {
        self.pos
    }

    fn err(&self, field: &'static str, reason: String) -> SourceError {
        SourceError::Cdr { context: self.context.to_string(), field, offset: self.pos, reason }
    }

    fn align(&mut self, n: usize) {
        let rel = self.pos - 4.min(self.pos);
        let pad = (n - rel % n) % n;
        self.pos += pad;
    }

    fn take(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], SourceError> {
        if self.pos + n > self.buf.len() {
            return Err(self.err(
                field,
                format!("needs {n} bytes but the payload ends at byte {}", self.buf.len()),
            ));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], SourceError> {
        self.align(N);
        let s = self.take(N, field)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    pub fn u32(&mut self, field: &'static str) -> Result<u32, SourceError> {
        self.array::<4>(field).map(u32::from_le_bytes)
    }
    pub fn i32(&mut self, field: &'static str) -> Result<i32, SourceError> {
        self.array::<4>(field).map(i32::from_le_bytes)
    }
    pub fn u64(&mut self, field: &'static str) -> Result<u64, SourceError> {
        self.array::<8>(field).map(u64::from_le_bytes)
    }
    pub fn f64(&mut self, field: &'static str) -> Result<f64, SourceError> {
        self.array::<8>(field).map(f64::from_le_bytes)
    }

    /// A CDR string; must be NUL-terminated UTF-8.
    pub fn string(&mut self, field: &'static str) -> Result<String, SourceError> {
        let start = self.pos;
        let len = self.u32(field)? as usize;
        if len == 0 {
            // Some writers encode the empty string as length 0 without a NUL.
            return Ok(String::new());
        }
        let bytes = self.take(len, field)?;
        let (body, nul) = bytes.split_at(len - 1);
        if nul != [0] {
            self.pos = start;
            return Err(self.err(field, "string is not NUL-terminated".into()));
        }
        match std::str::from_utf8(body) {
            Ok(s) => Ok(s.to_string()),
            Err(e) => {
                self.pos = start;
                Err(self.err(field, format!("string is not UTF-8: {e}")))
            }
        }
    }

    /// A `float32[]` sequence.
    pub fn f32_seq(&mut self, field: &'static str) -> Result<Vec<f32>, SourceError> {
        let n = self.u32(field)? as usize;
        let bytes = n
            .checked_mul(4)
            .ok_or_else(|| self.err(field, format!("sequence length {n} overflows")))?;
        let s = self.take(bytes, field).map_err(|_| {
            self.err(
                field,
                format!(
                    "sequence of {n} float32 needs {bytes} bytes but the payload ends at byte {}",
                    self.buf.len()
                ),
            )
        })?;
        Ok(s.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
    }

    /// `n` consecutive float64 (a fixed-size array such as a covariance).
    pub fn f64_array<const N: usize>(
        &mut self,
        field: &'static str,
    ) -> Result<[f64; N], SourceError> {
        let mut out = [0.0; N];
        for v in out.iter_mut() {
            *v = self.f64(field)?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alignment_is_relative_to_the_header_and_errors_name_offsets() {
        // header, u32 7, pad 4, f64 1.5
        let mut b = CDR_LE_HEADER.to_vec();
        b.extend_from_slice(&7u32.to_le_bytes());
        b.extend_from_slice(&[0; 4]);
        b.extend_from_slice(&1.5f64.to_le_bytes());
        let mut r = CdrReader::new(&b, "test").unwrap();
        assert_eq!(r.u32("a").unwrap(), 7);
        assert_eq!(r.f64("b").unwrap(), 1.5);
        let e = r.u32("c").unwrap_err().to_string();
        assert!(e.contains("`c` at byte offset 20"), "{e}");
        assert!(CdrReader::new(&[1, 0, 0, 0], "x").is_err());
    }
}
